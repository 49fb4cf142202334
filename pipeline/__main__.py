import os
import sys

# One BLAS thread before numpy loads: the low-order model's small dense algebra is ~6x slower
# when BLAS threads oversubscribe the cores (the panel solves use their own parallelism).
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from .cli import main  # noqa: E402

sys.exit(main())
