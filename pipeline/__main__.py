import os
import sys

# One BLAS thread before numpy loads: the low-order model's small dense algebra is ~6x slower
# when BLAS threads oversubscribe the cores. OpenMP is left alone: it is Capytaine's panel solve
# (a single-design command's hydrodynamics), 1.9x faster on both cores than on one
# (docs/hydrodynamics.md, "Cost"). submit's local workers get 1 thread from submit itself
# (schedule.BLAS_ENV), a cluster's from its set-up (environments/cluster).
for _var in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from .cli import main  # noqa: E402

sys.exit(main())
