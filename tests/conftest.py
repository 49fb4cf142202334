"""Test-session set-up: one BLAS thread (set before numpy loads), as the pipeline's workers use.

The low-order model's dense algebra is small (12x12); BLAS threads oversubscribing the 2 cores
make it ~6x slower (measured), so tests and CLI run single-threaded BLAS."""

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
