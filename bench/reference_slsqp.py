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
Reference solver: scipy SLSQP with finite-difference gradients on *our* transcription.

This is what MATLAB's fmincon does by default (SQP with forward-difference gradients), which is
how the thesis solved the problem. It evaluates exactly the same NLP (objective, defects,
lifting rows, clearance rows and bounds) as the IPOPT path, from the same initial guess, through
the CasADi functions' numeric values only; every derivative is a finite difference.
"""

from __future__ import annotations

from dataclasses import dataclass
import time
from typing import Optional, Sequence

import numpy as np
from scipy.optimize import minimize
from ugv_ps_planner.core.datatypes import Goal, Workspace
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.ocp.solver import OCPResult, WarmStart
from ugv_ps_planner.planning.problem import UGVTrajectoryOptimizer


@dataclass
class ReferenceResult:
    """Outcome of one SLSQP solve."""

    success: bool
    status: str
    cost: float
    tf: float
    iterations: int
    solve_time: float
    min_clearance: float
    max_violation: float


def solve_slsqp(
    optimizer: UGVTrajectoryOptimizer,
    start: np.ndarray,
    goal: Goal,
    obstacles: Sequence[CircleObstacle],
    workspace: Optional[Workspace] = None,
    max_iter: int = 500,
    ftol: float = 1e-6,
) -> ReferenceResult:
    """Solve the optimiser's NLP with SLSQP from the optimiser's own cold-start guess."""
    # The ladder size the optimiser itself solves these obstacles with (no corridor rows).
    optimizer = optimizer.variant(len(obstacles), corridor=False)
    ocp = optimizer.ocp
    x0 = np.asarray(start, dtype=float)
    xf = optimizer.unwrapped_goal(x0, goal)
    bounds = optimizer.bounds(x0, xf, workspace)
    p = optimizer.parameters(list(obstacles))
    lbx, ubx, lbg, ubg = ocp.bounds_vectors(bounds)
    guess = optimizer.initial_guess(x0, xf, list(obstacles))
    z0 = np.clip(ocp.pack(guess.tf, guess.x, guess.u), lbx, ubx)
    eq = np.flatnonzero(lbg == ubg)
    lo = np.flatnonzero((lbg != ubg) & np.isfinite(lbg))
    hi = np.flatnonzero((lbg != ubg) & np.isfinite(ubg))
    fixed = lbx == ubx
    free = ~fixed
    z_fixed = lbx[fixed]

    def full(zf: np.ndarray) -> np.ndarray:
        z = np.empty(ocp.n_z)
        z[free] = zf
        z[fixed] = z_fixed
        return z

    def g(zf: np.ndarray) -> np.ndarray:
        return ocp.constraint_values(full(zf), p)

    constraints = [
        {"type": "eq", "fun": lambda zf: g(zf)[eq] - lbg[eq]},
        {
            "type": "ineq",
            "fun": lambda zf: np.concatenate([g(zf)[lo] - lbg[lo], ubg[hi] - g(zf)[hi]]),
        },
    ]
    box = list(
        zip(
            np.where(np.isfinite(lbx[free]), lbx[free], None),
            np.where(np.isfinite(ubx[free]), ubx[free], None),
        )
    )
    t0 = time.perf_counter()
    res = minimize(
        lambda zf: ocp.objective_value(full(zf), p),
        z0[free],
        method="SLSQP",
        bounds=box,
        constraints=constraints,
        options={"maxiter": max_iter, "ftol": ftol},
    )
    elapsed = time.perf_counter() - t0
    z = full(res.x)
    gv = ocp.constraint_values(z, p)
    violation = float(max(np.max(np.maximum(lbg - gv, 0)), np.max(np.maximum(gv - ubg, 0))))
    tf, xs, us = ocp.unpack(z)
    result = OCPResult(
        success=bool(res.success),
        status=str(res.message),
        tf=tf,
        cost=float(res.fun),
        iterations=int(res.nit),
        solve_time=elapsed,
        tau=ocp.tau.copy(),
        x=xs,
        u=us,
        warm=WarmStart(z, np.zeros(ocp.n_z), np.zeros(ocp.n_g)),
        p=p,
        max_violation=violation,
    )
    clearance, _ = optimizer._dense_clearance(result, list(obstacles))
    return ReferenceResult(
        success=bool(res.success) and violation < 1e-4,
        status=str(res.message),
        cost=float(res.fun),
        tf=tf,
        iterations=int(res.nit),
        solve_time=elapsed,
        min_clearance=clearance,
        max_violation=violation,
    )
