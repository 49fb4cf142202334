"""Orchestration of FOWT hull-shape studies: study files, case cube, Dask scheduling, Zarr store, CLI.

No physics lives here; every number comes from :mod:`model`.
"""
