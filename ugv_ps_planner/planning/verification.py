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
Verified solutions of the UGV trajectory problem.

:class:`UGVSolution` is what a solve returns: the PS result, evaluable at any time, with the
verdicts of its dense check (``verified``: clearance against the inflated predictions on a fine
grid, at the same times), of IPOPT (``success``) and of feasibility (``feasible``: every NLP
constraint within ``FEASIBLE_TOL``), the minimum dense clearance and the position error of
re-integrating its controls (CVODES). A budget-stopped but feasible and verified iterate is
``usable``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable, Dict, List, Tuple

from numpy.typing import ArrayLike

from ..core.datatypes import FloatArray
from ..models.vehicle import CONTROL_NAMES, STATE_NAMES
from ..obstacles.base import Obstacle
from ..ocp.solver import OCPResult

#: Largest constraint violation of a returned point that still counts as feasible.
FEASIBLE_TOL = 1e-4


@dataclass(frozen=True)
class _Known:
    """A computed value standing in for a deferred computation (picklable)."""

    value: float

    def __call__(self) -> float:
        """Return the value."""
        return self.value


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
    ``integration`` computes :attr:`integration_error` when it is first read.
    ``circle_slots`` is the circle-slot count of the NLP that produced it (the slot ladder's
    size; -1 when unknown), so a warm start from another size can map its multipliers;
    ``corridor`` whether that NLP had the corridor's rows.
    """

    result: OCPResult
    success: bool
    status: str
    min_clearance: float
    integration: Callable[[], float] = field(compare=False, repr=False)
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
    circle_slots: int = -1
    corridor: bool = False

    @cached_property
    def integration_error(self) -> float:
        """
        Max position error of re-integrating the controls (CVODES), m; NaN when not checked.

        Computed at the first read, not in the solve: nothing on the planning path needs it
        (it is telemetry of the transcription), and it costs about as much as the dense check.
        """
        return float(self.integration())

    def __getstate__(self) -> Dict[str, object]:
        """Pickle with the error computed: the callable holds the optimizer."""
        state = dict(self.__dict__)
        state["integration"] = _Known(self.integration_error)
        return state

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
