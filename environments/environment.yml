# conda environment matching pyproject.toml: `conda env create -f environments/environment.yml`
name: fowt-hullshape
channels:
  - conda-forge
dependencies:
  - python=3.11
  - numpy>=1.26,<3
  - scipy>=1.11,<2
  - xarray>=2025.6
  - dask>=2024.8
  - distributed>=2024.8
  - zarr>=3.1,<3.2
  - python-control>=0.10,<0.11
  - capytaine>=3.0,<3.1
  - matplotlib>=3.8,<4
  - pytest>=8,<10
  - pytest-xdist>=3.5,<4
  - pip
  - pip:
      - moorpy>=1.3,<2
      - rainflow>=3.2,<4
      - FLife>=2.3,<3
      - -e ..
