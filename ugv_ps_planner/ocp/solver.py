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
Settings and results of the PS transcription's solves.

:class:`OCPBounds` (box bounds of one solve), :class:`SolverOptions` (IPOPT, with the warm-start
pushes and a passthrough of any further option), :class:`OCPGuess` and :class:`WarmStart`
(starting points) and :class:`OCPResult` (one solve, evaluable at any time).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Dict, Optional, Tuple

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from . import chebyshev as cheb
from ..core.datatypes import FloatArray
from ..core.settings import setting, validate_settings

#: IPOPT return statuses counted as a converged solve.
SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass
class OCPBounds:
    """
    Box bounds of one solve.

    ``None`` entries fall back to the general state/control bounds.

    Attributes
    ----------
    x_lb, x_ub : array_like
        State bounds at every node and check point.
    u_lb, u_ub : array_like
        Control bounds.
    tf_lb, tf_ub : float
        Final-time bounds; equal values fix the final time.
    x0_lb, x0_ub, xf_lb, xf_ub : array_like, optional
        Bounds on the first and last node states (boundary conditions: equal bounds fix them).
    u0_lb, u0_ub, uf_lb, uf_ub : array_like, optional
        Bounds on the first and last node controls (e.g. fixed terminal controls).
    path_lb, path_ub : array_like, optional
        Path-constraint bounds; default to the problem's.

    """

    x_lb: ArrayLike
    x_ub: ArrayLike
    u_lb: ArrayLike
    u_ub: ArrayLike
    tf_lb: float
    tf_ub: float
    x0_lb: Optional[ArrayLike] = None
    x0_ub: Optional[ArrayLike] = None
    xf_lb: Optional[ArrayLike] = None
    xf_ub: Optional[ArrayLike] = None
    u0_lb: Optional[ArrayLike] = None
    u0_ub: Optional[ArrayLike] = None
    uf_lb: Optional[ArrayLike] = None
    uf_ub: Optional[ArrayLike] = None
    path_lb: Optional[ArrayLike] = None
    path_ub: Optional[ArrayLike] = None


@dataclass
class SolverOptions:
    """
    IPOPT settings for cold and warm solves (see the field metadata).

    ``ipopt`` is a passthrough: any IPOPT option (``{"max_iter": 80, "mu_strategy":
    "monotone"}``, with or without the ``ipopt.`` prefix), merged last into the options of both
    solvers, so it overrides everything else here. Unknown options are refused when the
    settings are made (a throw-away one-variable NLP is built with them).
    """

    tol: float = setting(1e-6, "IPOPT convergence tolerance.", low=0.0, high=1.0, strict=True,
                         rebuild=True)
    constr_viol_tol: float = setting(
        1e-6, "Absolute constraint-violation tolerance at convergence.", low=0.0, high=1.0,
        strict=True, rebuild=True,
    )
    acceptable_tol: float = setting(
        1e-4, "Tolerance of IPOPT's 'solved to acceptable level'.", low=0.0, high=1.0,
        strict=True, rebuild=True,
    )
    max_iter: int = setting(500, "Iteration cap of a cold solve.", low=1, high=100000,
                            rebuild=True)
    warm_max_iter: int = setting(200, "Iteration cap of a warm-started solve.", low=1,
                                 high=100000, rebuild=True)
    max_wall_time: float = setting(
        math.inf, "Wall-clock cap of one solve, s (inf: none).", low=0.0, strict=True,
        finite=False, rebuild=True,
    )
    mu_strategy: str = setting("adaptive", "IPOPT barrier update.",
                               choices=("adaptive", "monotone"), rebuild=True)
    warm_mu_init: float = setting(1e-4, "Initial barrier parameter of a warm-started solve.",
                                  low=0.0, high=1.0, strict=True, rebuild=True)
    warm_bound_push: float = setting(
        1e-6, "IPOPT warm_start_bound_push (how far a warm start is pushed off its bounds).",
        low=0.0, high=1.0, strict=True, rebuild=True,
    )
    warm_bound_frac: float = setting(1e-6, "IPOPT warm_start_bound_frac.", low=0.0, high=0.5,
                                     strict=True, rebuild=True)
    warm_slack_bound_push: float = setting(1e-6, "IPOPT warm_start_slack_bound_push.", low=0.0,
                                           high=1.0, strict=True, rebuild=True)
    warm_slack_bound_frac: float = setting(1e-6, "IPOPT warm_start_slack_bound_frac.", low=0.0,
                                           high=0.5, strict=True, rebuild=True)
    warm_mult_bound_push: float = setting(1e-6, "IPOPT warm_start_mult_bound_push.", low=0.0,
                                          high=1.0, strict=True, rebuild=True)
    linear_solver: str = setting("mumps", "IPOPT linear solver (mumps ships with CasADi).",
                                 rebuild=True)
    mumps_pivot_order: int = setting(
        0, "MUMPS fill-reducing ordering (0 = AMD, the cheapest on these small systems).",
        low=0, high=7, rebuild=True,
    )
    mumps_scaling: bool = setting(
        False, "MUMPS scaling (off: 15-25 % faster at N = 20 with 8 slots, same iterates).",
        rebuild=True,
    )
    print_level: int = setting(0, "IPOPT verbosity.", low=0, high=12, rebuild=True)
    ipopt: Dict[str, Any] = setting(
        description="Any further IPOPT options, merged last (YAML mapping in a ROS parameter).",
        factory=dict,
        rebuild=True,
    )

    def __post_init__(self) -> None:
        validate_settings(self, "solver.")
        if self.ipopt:
            check_ipopt_options(self.ipopt)

    def ipopt_options(self, warm: bool) -> Dict[str, object]:
        """Return the ``nlpsol`` option dictionary for a cold or a warm solver."""
        opts: Dict[str, object] = {
            "ipopt.tol": self.tol,
            "ipopt.constr_viol_tol": self.constr_viol_tol,
            "ipopt.acceptable_tol": self.acceptable_tol,
            "ipopt.acceptable_iter": 5,
            "ipopt.max_iter": self.warm_max_iter if warm else self.max_iter,
            "ipopt.mu_strategy": self.mu_strategy,
            "ipopt.linear_solver": self.linear_solver,
            "ipopt.print_level": self.print_level,
            "ipopt.sb": "yes",
            "print_time": False,
            "error_on_fail": False,
        }
        if self.linear_solver == "mumps":
            opts["ipopt.mumps_pivot_order"] = int(self.mumps_pivot_order)
            if not self.mumps_scaling:
                opts["ipopt.mumps_scaling"] = 0
                opts["ipopt.mumps_permuting_scaling"] = 0
        if np.isfinite(self.max_wall_time):
            opts["ipopt.max_wall_time"] = float(self.max_wall_time)
        if warm:
            opts.update(
                {
                    "ipopt.warm_start_init_point": "yes",
                    "ipopt.mu_init": self.warm_mu_init,
                    "ipopt.warm_start_bound_push": self.warm_bound_push,
                    "ipopt.warm_start_slack_bound_push": self.warm_slack_bound_push,
                    "ipopt.warm_start_mult_bound_push": self.warm_mult_bound_push,
                    "ipopt.warm_start_bound_frac": self.warm_bound_frac,
                    "ipopt.warm_start_slack_bound_frac": self.warm_slack_bound_frac,
                }
            )
        opts.update(prefixed(self.ipopt))
        return opts


def prefixed(options: Dict[str, Any]) -> Dict[str, Any]:
    """Return IPOPT options with the ``ipopt.`` prefix nlpsol needs."""
    return {k if k.startswith("ipopt.") else f"ipopt.{k}": v for k, v in options.items()}


def check_ipopt_options(options: Dict[str, Any]) -> None:
    """
    Raise ``ValueError`` naming ``solver.ipopt`` when IPOPT refuses an option or a value.

    A one-variable NLP is created with the options (a few milliseconds).
    """
    x = ca.SX.sym("x")
    try:
        solver = ca.nlpsol(
            "check", "ipopt", {"x": x, "f": x * x},
            {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": False, **prefixed(options)},
        )
        solver(x0=1.0)
    except RuntimeError as exc:
        lines = [line for line in str(exc).splitlines() if line.strip()]
        raise ValueError(f"solver.ipopt: IPOPT refused {options!r}: {lines[-1][:160]}") from None


@dataclass
class OCPGuess:
    """Initial guess at the nodes: final time, states ``(n+1, n_x)``, controls ``(n+1, n_u)``."""

    tf: float
    x: FloatArray
    u: FloatArray


@dataclass
class WarmStart:
    """Primal and dual starting point of the NLP (decision vector and multipliers)."""

    z: FloatArray
    lam_x: FloatArray
    lam_g: FloatArray


@dataclass
class OCPResult:
    """
    The outcome of one solve, evaluable at any time.

    Attributes
    ----------
    success : bool
        IPOPT converged (to tolerance or acceptable level).
    status : str
        IPOPT's return status, e.g. ``"Solve_Succeeded"`` or ``"Infeasible_Problem_Detected"``.
    tf : float
        Final time.
    cost : float
        Objective value.
    iterations : int
        IPOPT iterations.
    solve_time : float
        Wall-clock seconds of the solver call.
    tau : numpy.ndarray
        CGL nodes, shape ``(n+1,)``.
    x, u : numpy.ndarray
        Node states ``(n+1, n_x)`` and controls ``(n+1, n_u)``.
    warm : WarmStart
        Primal-dual point for warm-starting a later solve.
    p : numpy.ndarray
        The parameter vector used.
    max_violation : float
        Largest constraint violation of the returned point (at nodes and check points).

    """

    success: bool
    status: str
    tf: float
    cost: float
    iterations: int
    solve_time: float
    tau: FloatArray
    x: FloatArray
    u: FloatArray
    warm: WarmStart
    p: FloatArray
    max_violation: float = 0.0

    @property
    def n(self) -> int:
        """Polynomial degree."""
        return self.tau.size - 1

    @property
    def t(self) -> FloatArray:
        """Node times in ``[0, tf]``."""
        return cheb.map_to_time(self.tau, 0.0, self.tf)

    def evaluate(self, t: ArrayLike) -> Tuple[FloatArray, FloatArray]:
        """
        Evaluate states and controls at times ``t`` (clamped to ``[0, tf]``).

        Returns arrays of shape ``(len(t), n_x)`` and ``(len(t), n_u)``.
        """
        times = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), 0.0, self.tf)
        mat = cheb.interpolation_matrix(self.n, cheb.map_to_tau(times, 0.0, self.tf))
        return mat @ self.x, mat @ self.u

    def state(self, t: ArrayLike) -> FloatArray:
        """States at times ``t``, shape ``(len(t), n_x)``."""
        return self.evaluate(t)[0]

    def control(self, t: ArrayLike) -> FloatArray:
        """Return the controls at times ``t``, shape ``(len(t), n_u)``."""
        return self.evaluate(t)[1]

    def sample(self, count: int = 200) -> Tuple[FloatArray, FloatArray, FloatArray]:
        """Return ``count`` equally spaced times with the states and controls there."""
        times = np.linspace(0.0, self.tf, max(int(count), 2))
        xs, us = self.evaluate(times)
        return times, xs, us
