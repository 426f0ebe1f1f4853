# Copyright 2026 ugv_ps_planner developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
ugv_ps_planner: Chebyshev pseudospectral minimum-time planning for differential-drive UGVs.

The numerical core (:mod:`chebyshev`, :mod:`ocp`, :mod:`ugv_problem`, :mod:`obstacles`, ...)
imports no ROS. The solver's linear algebra (MUMPS over OpenBLAS) gains nothing from BLAS
threads on problems this small, and idle BLAS threads spin on the vehicle computer's cores, so
BLAS is pinned to one thread unless the user has set ``OPENBLAS_NUM_THREADS`` already.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

__version__ = "0.1.0"
