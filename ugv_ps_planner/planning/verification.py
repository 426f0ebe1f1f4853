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
The UGV minimum-time trajectory problem on top of the generic PS transcription.

:class:`UGVTrajectoryOptimizer` builds one NLP for a vehicle, a node count, a number of obstacle
slots and a check-point density, and then solves it for any start, goal, obstacle set and box
bounds without rebuilding. It adds to :mod:`ugv_ps_planner.ocp`:

* the offset-point kinematics of :mod:`ugv_ps_planner.model` and the seed limits;
* objectives ``time`` (J = tf), ``time_effort`` (J = integral of 1 + w_u |U|^2) and
  ``time_effort_clearance`` (plus w_c sum_i integral 1 / (d_i - r_i));
* optional fixed terminal controls and an optional lateral-acceleration limit ``|v omega| <=
  a_lat``;
* ``slots`` circular obstacles moving at constant velocity, each a block of runtime parameters
  ``(x, y, vx, vy, R, growth, active, cap)``. Unused slots are parked far away with ``active = 0``,
  which turns their constraint into the constant ``1 >= 0``;
* clearance ``|p(t) - o(t)| - R(t) >= 0`` at the nodes *and* at ``check_points`` interpolated
  points per node interval;
* dense verification of every solution: minimum surface clearance on a fine grid against the
  obstacles at the same times, and the position error of re-integrating the interpolated
  controls with RK45. When the dense check finds the trajectory cutting an obstacle between check
  points, the solve is repeated (warm) with the clearance raised by the deficit, so a reported
  solution never cuts a corner;
* a bounded-horizon mode (fixed ``tf``, free terminal state, cost-to-go ``w_terminal |p(tf) -
  target| / v_max`` toward a target point) for the receding-horizon planner.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Tuple

from numpy.typing import ArrayLike

from ..core.datatypes import FloatArray
from ..models.vehicle import CONTROL_NAMES, STATE_NAMES
from ..obstacles.base import Obstacle
from ..ocp.solver import OCPResult

#: Largest constraint violation of a returned point that still counts as feasible.
FEASIBLE_TOL = 1e-4


@dataclass
class UGVSolution:
    """
    A verified UGV trajectory.

    ``success`` requires IPOPT convergence *and* a passed dense check. ``verified`` is the dense
    check alone (clearance against the inflated circles at least ``verified_clearance``), and
    ``feasible`` says the returned point satisfies every NLP constraint to ``FEASIBLE_TOL``: a
    solve stopped by its time budget can still be a feasible, verified, merely suboptimal plan,
    which the receding-horizon planner may use (:meth:`usable`). ``solve_time`` is the total
    solver time (all tightening attempts); ``verify_time`` the time of the dense checks.
    """

    result: OCPResult
    success: bool
    status: str
    min_clearance: float
    integration_error: float
    solve_time: float
    verify_time: float
    iterations: int
    attempts: int
    extra_margin: float
    obstacles: Tuple[Obstacle, ...]
    vehicle_radius: float
    horizon: bool = False
    verified: bool = False
    feasible: bool = False

    @property
    def usable(self) -> bool:
        """Converged, or at least feasible and verified (e.g. stopped by the time budget)."""
        return self.success or (self.feasible and self.verified)

    @property
    def tf(self) -> float:
        """Return the final time, s."""
        return self.result.tf

    @property
    def cost(self) -> float:
        """Objective value."""
        return self.result.cost

    @property
    def n(self) -> int:
        """Polynomial degree."""
        return self.result.n

    @property
    def t(self) -> FloatArray:
        """Node times."""
        return self.result.t

    @property
    def x(self) -> FloatArray:
        """Node states ``(N+1, 5)``."""
        return self.result.x

    @property
    def u(self) -> FloatArray:
        """Node controls ``(N+1, 2)``."""
        return self.result.u

    def evaluate(self, t: ArrayLike) -> Tuple[FloatArray, FloatArray]:
        """States and controls at times ``t`` (clamped to ``[0, tf]``)."""
        return self.result.evaluate(t)

    def state(self, t: ArrayLike) -> FloatArray:
        """States at times ``t``."""
        return self.result.state(t)

    def control(self, t: ArrayLike) -> FloatArray:
        """Return the controls at times ``t``."""
        return self.result.control(t)

    def trajectory(self, count: int = 200) -> Dict[str, List[float]]:
        """Return the sampled trajectory as lists: ``t, x, y, yaw, v, omega, u1, u2``."""
        times, xs, us = self.result.sample(count)
        out: Dict[str, List[float]] = {"t": times.tolist()}
        for i, name in enumerate(STATE_NAMES):
            out[name] = xs[:, i].tolist()
        for i, name in enumerate(CONTROL_NAMES):
            out[name] = us[:, i].tolist()
        return out
