# dask-jobqueue SLURM configuration for `python -m pipeline submit --scheduler ...`.
# Copy to ~/.config/dask/jobqueue.yaml (or set DASK_CONFIG) and adapt queue/account/paths.
# Needs `pip install dask-jobqueue` (not a project dependency). See environments/cluster/README.md.
jobqueue:
  slurm:
    name: fowt-worker
    # one single-threaded worker per job; hydrodynamic solves need ~2-4 GB at the 2.5 m mesh
    cores: 1
    processes: 1
    memory: 4GB
    walltime: "02:00:00"
    queue: null            # e.g. "compute"
    account: null          # e.g. "my-project"
    interface: null        # e.g. "ib0" for the cluster network
    local-directory: $TMPDIR
    # numpy BLAS threads oversubscribe the cores (6x slower small linear algebra): pin them to 1
    job-script-prologue:
      - export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
      - export FOWT_HYDRO_CACHE=/shared/fowt-hullshape/hydro   # a directory every node sees
      - source /shared/fowt-hullshape/.venv/bin/activate
    worker-extra-args: ["--nthreads", "1"]
    job-extra-directives: []
