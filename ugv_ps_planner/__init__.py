"""ugv_ps_planner: Chebyshev pseudospectral minimum-time planning for differential-drive UGVs.

The numerical core (:mod:`chebyshev`, :mod:`ocp`, :mod:`ugv_problem`, :mod:`obstacles`, ...)
imports no ROS. The solver's linear algebra (MUMPS over OpenBLAS) gains nothing from BLAS
threads on problems this small, and idle BLAS threads spin on the vehicle computer's cores, so
BLAS is pinned to one thread unless the user has set ``OPENBLAS_NUM_THREADS`` already.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"
