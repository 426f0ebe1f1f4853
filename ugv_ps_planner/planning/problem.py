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

from dataclasses import dataclass, field, fields
import math
import time
from typing import List, Optional, Sequence, Tuple

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from .initial_guess import straight_guess
from .verification import FEASIBLE_TOL, UGVSolution
from ..core.angles import unwrap_near
from ..core.datatypes import FloatArray, Goal, Workspace
from ..core.validation import check_integer, check_number
from ..models.vehicle import (
    CONTROL_NAMES,
    kinematics_casadi,
    N_CONTROL,
    N_STATE,
    STATE_NAMES,
    VehicleParams,
)
from ..obstacles.circle import CircleObstacle
from ..obstacles.queries import surface_clearance
from ..ocp import chebyshev as cheb
from ..ocp.pseudospectral import OCPDefinition, PseudospectralOCP
from ..ocp.solver import OCPBounds, OCPGuess, OCPResult, SolverOptions, WarmStart

OBJECTIVES = ("time", "time_effort", "time_effort_clearance")
#: Parameters per obstacle slot: x, y, vx, vy, R (vehicle + obstacle + margin), growth, active,
#: growth cap.
SLOT_SIZE = 8
#: Stand-in for an infinite growth cap in the NLP (tanh(g t / cap) cap = g t to 1e-9 relative).
UNCAPPED = 1.0e4
#: Global parameters: d, w_effort, w_clearance, target x, target y, w_terminal.
N_GLOBAL = 6
#: Time over which a warm start's offset from the new start state is blended out, s.
BLEND_TIME = 1.0
#: Where unused slots are parked (m from the origin).
PARK_DISTANCE = 1.0e4
#: Smallest clearance at which the 1/(d - r) penalty is evaluated exactly; below it the penalty
#: is continued by its quadratic Taylor expansion so that intermediate infeasible iterates are
#: pushed outwards instead of rewarded.
PENALTY_EPS = 0.05
#: Bounds on the NLP size. Measured on this project's 2-core machine, an NLP at the bound takes
#: about 10-15 s and 250 MB to build; beyond it the build cost grows quadratically.
MAX_NLP_VARIABLES = 800
MAX_NLP_CONSTRAINTS = 6000


@dataclass
class UGVProblemConfig:
    """
    Settings of the UGV trajectory NLP (structural ones need a rebuild; see ``STRUCTURAL``).

    Attributes
    ----------
    nodes : int
        Polynomial degree N (the grid has N + 1 CGL points).
    objective : str
        ``time``, ``time_effort`` or ``time_effort_clearance``.
    w_effort : float
        Weight ``w_u`` of ``|U|^2`` (seed: 1).
    w_clearance : float
        Weight ``w_c`` of the ``1 / (d - r)`` clearance penalty.
    slots : int
        Number of obstacle slots in the NLP.
    check_points : int, optional
        Clearance check points strictly inside each node interval (0 = nodes only, as the
        seed). ``None`` (default) picks ``max(3, ceil(64 / nodes) - 1)``, so that a coarse grid
        still has about 64 constraint points and cannot jump over an obstacle between two of
        them; that is 3 at N = 20.
    margin : float
        Clearance the optimiser keeps at every node and check point beyond the touching
        distance, m. It also absorbs the sag of the trajectory between check points.
    verified_clearance : float
        Clearance the dense check guarantees everywhere (against the inflated predicted
        circles), m. A solution below it is re-solved with a raised margin, up to
        ``tighten_attempts`` times, and otherwise reported with ``success=False``.
    lateral_accel_limit : bool
        Build the ``|v omega| <= a_lat`` constraint (``a_lat`` from the vehicle).
    limits_between_nodes : bool
        Also enforce the control bounds at the check points. A minimum-time plan is bang-bang;
        bounded at the nodes only, its control polynomial overshoots the limits in between, and
        the plan then brakes later than the vehicle can. Off by default here (it makes the
        minimum-time answer conservative by about 1 % at N = 20); the receding-horizon planner
        turns it on.
    terminal_controls : tuple of float, optional
        Fix ``U(tf)`` to this value (the seed's "proposed" formulation); ``None`` leaves it free.
    tf_min, tf_max : float
        Final-time bounds, s.
    verify_samples : int
        Dense verification samples per node interval.
    verify_integration : bool
        Re-integrate the controls with RK45 and report the position error.
    tighten_attempts : int
        Re-solves allowed when the dense check finds a cut corner.
    tighten_limit : float
        Largest dense-check deficit (m) that is treated as sag between check points and fixed
        by raising the margin. A deeper violation means the path jumps over an obstacle between
        constraint points; raising the margin is no remedy, so the solve fails at once.
    solver : SolverOptions
        IPOPT settings.

    """

    nodes: int = 20
    objective: str = "time_effort"
    w_effort: float = 1.0
    w_clearance: float = 1.0
    slots: int = 8
    check_points: Optional[int] = None
    margin: float = 0.05
    verified_clearance: float = 0.0
    lateral_accel_limit: bool = False
    limits_between_nodes: bool = False
    terminal_controls: Optional[Tuple[float, float]] = None
    tf_min: float = 0.1
    tf_max: float = 100.0
    verify_samples: int = 25
    verify_integration: bool = True
    tighten_attempts: int = 3
    tighten_limit: float = 0.5
    solver: SolverOptions = field(default_factory=SolverOptions)

    #: Fields whose change requires rebuilding the NLP.
    STRUCTURAL = (
        "nodes",
        "objective",
        "slots",
        "check_points",
        "lateral_accel_limit",
        "limits_between_nodes",
        "solver",
    )

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first invalid field."""
        check_integer("nodes", self.nodes, 2, 200)
        if self.objective not in OBJECTIVES:
            raise ValueError(
                f"objective: must be one of {', '.join(OBJECTIVES)}, got {self.objective!r}"
            )
        for name in (
            "w_effort",
            "w_clearance",
            "margin",
            "verified_clearance",
            "tf_min",
            "tf_max",
            "tighten_limit",
        ):
            check_number(name, getattr(self, name), 0.0)
        for name, low in (
            ("slots", 0),
            ("check_points", 0),
            ("verify_samples", 2),
            ("tighten_attempts", 0),
        ):
            if not (name == "check_points" and getattr(self, name) is None):
                check_integer(name, getattr(self, name), low)
        if not 0 < self.tf_min < self.tf_max:
            raise ValueError(
                f"tf_min, tf_max: need 0 < tf_min < tf_max, got {self.tf_min}, {self.tf_max}"
            )
        if self.terminal_controls is not None:
            tc = tuple(self.terminal_controls)
            if len(tc) != 2 or not all(
                isinstance(v, (int, float)) and math.isfinite(v) for v in tc
            ):
                raise ValueError(
                    "terminal_controls: must be two finite numbers or null, got "
                    f"{self.terminal_controls!r}"
                )
            self.terminal_controls = (float(tc[0]), float(tc[1]))

    @property
    def effective_check_points(self) -> int:
        """Return the check-point density actually used (resolves the ``None`` default)."""
        if self.check_points is not None:
            return int(self.check_points)
        return max(3, math.ceil(64 / self.nodes) - 1)

    @classmethod
    def field_names(cls) -> List[str]:
        """Names of the configurable fields (excluding ``solver``)."""
        return [f.name for f in fields(cls) if f.name != "solver"]


def nlp_size(config: UGVProblemConfig) -> Tuple[int, int]:
    """
    Return ``(variables, constraints)`` of the NLP that ``config`` builds, without building it.

    Node states and controls, the lifted check-point values (positions, plus the controls when
    ``limits_between_nodes``, plus speeds with ``lateral_accel_limit``) and ``tf``; defects,
    lifting equalities, and one clearance row per slot at every node and check point.
    """
    n1 = config.nodes + 1
    lateral = 1 if config.lateral_accel_limit else 0
    n_path = config.slots + lateral
    lifted = (2 if config.slots else 0) + 2 * lateral
    lifted += N_CONTROL if config.limits_between_nodes else 0
    n_check = config.nodes * config.effective_check_points if lifted else 0
    variables = n1 * (N_STATE + N_CONTROL) + n_check * lifted + 1
    constraints = n1 * N_STATE + n_check * lifted + ((n1 + n_check) * n_path if n_path else 0)
    return variables, constraints


def check_nlp_size(config: UGVProblemConfig) -> None:
    """Raise ``ValueError`` when the NLP of ``config`` is beyond the stated size bounds."""
    variables, constraints = nlp_size(config)
    if variables > MAX_NLP_VARIABLES or constraints > MAX_NLP_CONSTRAINTS:
        raise ValueError(
            f"nodes, slots, check_points: N = {config.nodes}, {config.slots} slots and "
            f"{config.effective_check_points} check points give an NLP of {variables} variables "
            f"and {constraints} constraints, beyond the bounds of {MAX_NLP_VARIABLES} and "
            f"{MAX_NLP_CONSTRAINTS} (about 10-15 s and 250 MB to build); lower one of them"
        )


def _clearance_penalty(gap: ca.SX) -> ca.SX:
    """``1 / gap`` for ``gap >= PENALTY_EPS``, continued by its C2 quadratic Taylor expansion."""
    e = PENALTY_EPS
    quad = 1.0 / e - (gap - e) / e**2 + (gap - e) ** 2 / e**3
    return ca.if_else(gap >= e, 1.0 / ca.fmax(gap, e), quad)


class UGVTrajectoryOptimizer:
    """
    Build-once, solve-many minimum-time trajectory optimiser for a differential-drive UGV.

    Parameters
    ----------
    vehicle : VehicleParams
        Geometry and limits.
    config : UGVProblemConfig
        NLP settings.

    """

    def __init__(
        self, vehicle: Optional[VehicleParams] = None, config: Optional[UGVProblemConfig] = None
    ) -> None:
        self.vehicle = vehicle or VehicleParams()
        self.config = config or UGVProblemConfig()
        self.config.validate()
        if self.config.lateral_accel_limit and self.vehicle.a_lat is None:
            raise ValueError("lateral_accel_limit: needs vehicle.a_lat to be set")
        check_nlp_size(self.config)
        self.ocp = PseudospectralOCP(
            self._definition(),
            self.config.nodes,
            self._default_bounds(),
            check_points=self.config.effective_check_points,
            options=self.config.solver,
            bounded_between=((), (0, 1)) if self.config.limits_between_nodes else ((), ()),
        )
        samples = self.config.verify_samples * self.config.nodes + 1
        self._verify_tau = np.linspace(-1.0, 1.0, samples)
        self._verify_matrix = cheb.interpolation_matrix(self.config.nodes, self._verify_tau)

    # ------------------------------------------------------------------ NLP definition
    def _definition(self) -> OCPDefinition:
        """Return the continuous problem handed to the transcription."""
        cfg = self.config
        n_p = N_GLOBAL + SLOT_SIZE * cfg.slots

        def dynamics(x: ca.SX, u: ca.SX, p: ca.SX) -> ca.SX:
            return kinematics_casadi(x, u, p[0])

        def gaps(x: ca.SX, t: ca.SX, p: ca.SX) -> List[Tuple[ca.SX, ca.SX]]:
            """Per slot: (gated clearance constraint value, raw gap, active flag)."""
            out = []
            for i in range(cfg.slots):
                base = N_GLOBAL + SLOT_SIZE * i
                ox = p[base] + p[base + 2] * t
                oy = p[base + 1] + p[base + 3] * t
                cap = p[base + 7]
                radius = p[base + 4] + cap * ca.tanh(p[base + 5] * t / cap)
                active = p[base + 6]
                dist = ca.sqrt((x[0] - ox) ** 2 + (x[1] - oy) ** 2 + 1e-12)
                out.append((dist - radius, active))
            return out

        def lagrange(x: ca.SX, u: ca.SX, t: ca.SX, p: ca.SX) -> ca.SX:
            value = ca.SX(1.0)
            if cfg.objective in ("time_effort", "time_effort_clearance"):
                value += p[1] * (u[0] ** 2 + u[1] ** 2)
            if cfg.objective == "time_effort_clearance":
                for gap, active in gaps(x, t, p):
                    value += p[2] * active * _clearance_penalty(gap)
            return value

        v_max = self.vehicle.v_max
        accel = self.vehicle.accel_max

        def mayer(x0: ca.SX, xf: ca.SX, tf: ca.SX, p: ca.SX) -> ca.SX:
            # Time-to-go estimate from the horizon end: distance at top speed plus the time lost
            # re-accelerating from the terminal speed, (v_max - v)^2 / (2 a v_max).
            dist = ca.sqrt((xf[0] - p[3]) ** 2 + (xf[1] - p[4]) ** 2 + 1e-6)
            return p[5] * (dist / v_max + (v_max - xf[3]) ** 2 / (2.0 * accel * v_max))

        def path(x: ca.SX, u: ca.SX, t: ca.SX, tf: ca.SX, p: ca.SX) -> ca.SX:
            rows = [active * gap + (1.0 - active) for gap, active in gaps(x, t, p)]
            if cfg.lateral_accel_limit:
                rows.append(x[3] * x[4])
            return ca.vertcat(*rows) if rows else ca.SX.zeros(0)

        n_path = cfg.slots + (1 if cfg.lateral_accel_limit else 0)
        path_lb = np.zeros(n_path)
        path_ub = np.full(n_path, np.inf)
        if cfg.lateral_accel_limit:
            path_lb[-1] = -float(self.vehicle.a_lat)
            path_ub[-1] = float(self.vehicle.a_lat)
        return OCPDefinition(
            n_x=N_STATE,
            n_u=N_CONTROL,
            n_p=n_p,
            dynamics=dynamics,
            lagrange=lagrange,
            mayer=mayer,
            path=path if n_path else None,
            path_lb=path_lb,
            path_ub=path_ub,
            state_names=STATE_NAMES,
            control_names=CONTROL_NAMES,
        )

    def _default_bounds(self, workspace: Optional[Workspace] = None) -> OCPBounds:
        """State, control and final-time bounds from the vehicle limits and the workspace."""
        ws = workspace or Workspace()
        veh = self.vehicle
        (v_lo, w_lo), (v_hi, w_hi) = veh.velocity_bounds()
        u_lb, u_ub = veh.control_bounds()
        return OCPBounds(
            x_lb=[ws.x_min, ws.y_min, -np.inf, v_lo, w_lo],
            x_ub=[ws.x_max, ws.y_max, np.inf, v_hi, w_hi],
            u_lb=u_lb,
            u_ub=u_ub,
            tf_lb=self.config.tf_min,
            tf_ub=self.config.tf_max,
        )

    # ------------------------------------------------------------------ parameters
    def parameters(
        self,
        obstacles: Sequence[CircleObstacle],
        extra_margin: float = 0.0,
        target: Optional[Tuple[float, float]] = None,
        w_terminal: float = 0.0,
    ) -> FloatArray:
        """Pack the runtime parameter vector; parks unused slots."""
        cfg = self.config
        if len(obstacles) > cfg.slots:
            raise ValueError(
                f"{len(obstacles)} obstacles but only {cfg.slots} slots: raise config.slots or "
                "select the most relevant obstacles first"
            )
        p = np.zeros(N_GLOBAL + SLOT_SIZE * cfg.slots)
        tx, ty = target if target is not None else (0.0, 0.0)
        p[:N_GLOBAL] = [self.vehicle.offset_d, cfg.w_effort, cfg.w_clearance, tx, ty, w_terminal]
        for i in range(cfg.slots):
            base = N_GLOBAL + SLOT_SIZE * i
            if i < len(obstacles):
                ob = obstacles[i]
                radius = ob.radius + self.vehicle.radius + cfg.margin + extra_margin
                cap = ob.growth_cap if math.isfinite(ob.growth_cap) else UNCAPPED
                p[base:base + SLOT_SIZE] = [
                    ob.x,
                    ob.y,
                    ob.vx,
                    ob.vy,
                    radius,
                    ob.growth,
                    1.0,
                    cap,
                ]
            else:
                angle = 2.0 * math.pi * i / max(cfg.slots, 1)
                p[base:base + SLOT_SIZE] = [
                    PARK_DISTANCE * math.cos(angle),
                    PARK_DISTANCE * math.sin(angle),
                    0,
                    0,
                    1.0,
                    0,
                    0.0,
                    UNCAPPED,
                ]
        return p

    def bounds(
        self,
        start: FloatArray,
        goal: Optional[FloatArray],
        workspace: Optional[Workspace] = None,
        horizon: Optional[float] = None,
    ) -> OCPBounds:
        """
        Bounds of one solve: fixed start, fixed goal (or free end with a horizon), yaw window.

        The yaw window is ``[min(yaw0, yawf) - pi, max(yaw0, yawf) + pi]``: any turn of up to half
        a revolution beyond the end headings is allowed, and the seed's wrap at +-pi is not
        imposed (it would forbid turning through +-pi).
        """
        b = self._default_bounds(workspace)
        veh = self.vehicle
        b.x0_lb = b.x0_ub = np.asarray(start, dtype=float)
        yaw_ends = [start[2]] if goal is None else [start[2], goal[2]]
        yaw_lb, yaw_ub = min(yaw_ends) - math.pi, max(yaw_ends) + math.pi
        x_lb = np.array(b.x_lb, dtype=float)
        x_ub = np.array(b.x_ub, dtype=float)
        x_lb[2], x_ub[2] = yaw_lb, yaw_ub
        # Let the start sit outside the velocity box (e.g. a noisy odometry reading).
        b.x_lb, b.x_ub = x_lb, x_ub
        b.x0_lb = b.x0_ub = np.asarray(start, dtype=float)
        if horizon is None:
            if goal is None:
                raise ValueError("a goal is required unless a horizon is given")
            b.xf_lb = b.xf_ub = np.asarray(goal, dtype=float)
            if self.config.terminal_controls is not None:
                b.uf_lb = b.uf_ub = np.asarray(self.config.terminal_controls, dtype=float)
        else:
            b.tf_lb = b.tf_ub = float(horizon)
        del veh
        return b

    # ------------------------------------------------------------------ solving
    def solve(
        self,
        start: ArrayLike,
        goal: Optional[Goal | ArrayLike],
        obstacles: Sequence[CircleObstacle] = (),
        workspace: Optional[Workspace] = None,
        warm: Optional[UGVSolution] = None,
        shift: float = 0.0,
        horizon: Optional[float] = None,
        target: Optional[Tuple[float, float]] = None,
        w_terminal: float = 1.0,
        route: Optional[FloatArray] = None,
    ) -> UGVSolution:
        """
        Solve for a trajectory from ``start`` to ``goal`` and verify it densely.

        Parameters
        ----------
        start : array_like
            Initial state ``(x, y, yaw, v, omega)`` of the reference point at ``t = 0``.
        goal : Goal or array_like
            Goal state; its yaw is unwrapped toward the start's heading and bearing.
        obstacles : sequence of CircleObstacle
            Obstacles described at ``t = 0`` (at most ``config.slots``).
        workspace : Workspace, optional
            Bounds of the reference point.
        warm : UGVSolution, optional
            Previous solution; its primal-dual point, shifted by ``shift`` seconds, is the start.
        shift : float
            Time elapsed since ``warm`` was computed, s.
        horizon : float, optional
            Bounded-horizon mode: fixed ``tf = horizon``, free terminal state, time-to-go cost
            toward ``target`` weighted by ``w_terminal`` (see the module docstring).
        target : tuple of float, optional
            Cost-to-go target in horizon mode (defaults to the goal position).
        w_terminal : float
            Cost-to-go weight in horizon mode.
        route : numpy.ndarray, optional
            Polyline ``(k, 2)`` from the start toward the goal that a cold-start guess follows.

        Returns
        -------
        UGVSolution

        """
        x0 = np.asarray(start, dtype=float).ravel()
        if x0.size != N_STATE or not np.all(np.isfinite(x0)):
            raise ValueError(
                f"start must be 5 finite numbers (x, y, yaw, v, omega), got {start!r}"
            )
        xf = self.unwrapped_goal(x0, goal) if goal is not None else None
        if horizon is not None:
            if not (math.isfinite(horizon) and horizon > 0):
                raise ValueError(f"horizon must be a positive number of seconds, got {horizon!r}")
            if target is None:
                if xf is None:
                    raise ValueError("horizon mode needs a target or a goal")
                target = (float(xf[0]), float(xf[1]))
        obstacles = tuple(obstacles)
        bounds = self.bounds(x0, xf, workspace, horizon)
        p_weight = w_terminal if horizon is not None else 0.0
        extra = 0.0
        if (
            warm is not None
            and warm.n == self.config.nodes
            and warm.result.warm.z.size == self.ocp.n_z
        ):
            # Keep the tightening the previous solve needed: the same arc sags the same way.
            extra = warm.extra_margin
            tf_new = horizon if horizon is not None else None
            start_point = self.ocp.shift(warm.result, shift, tf_new)
            if horizon is None:
                start_point.z[-1] = float(
                    np.clip(start_point.z[-1], self.config.tf_min, self.config.tf_max)
                )
            start_point = self._blend_start(start_point, x0)
            guess = None
        else:
            start_point = None
            guess = self.initial_guess(
                x0,
                xf if xf is not None else np.r_[target, x0[2], 0.0, 0.0],
                obstacles,
                horizon,
                route,
            )
        return self._solve_verified(
            x0, obstacles, bounds, guess, start_point, target, p_weight, horizon is not None, extra
        )

    def _solve_verified(
        self,
        x0: FloatArray,
        obstacles: Tuple[CircleObstacle, ...],
        bounds: OCPBounds,
        guess: Optional[OCPGuess],
        start_point,
        target: Optional[Tuple[float, float]],
        w_terminal: float,
        horizon: bool,
        extra: float = 0.0,
    ) -> UGVSolution:
        """Solve, verify densely and re-solve with a raised clearance while a corner is cut."""
        total = 0.0
        verify_total = 0.0
        iterations = 0
        attempts = 0
        result: Optional[OCPResult] = None
        clearance = float("inf")
        inflated = float("inf")
        while True:
            attempts += 1
            p = self.parameters(obstacles, extra, target, w_terminal)
            result = self.ocp.solve(p, bounds, guess=guess, warm_start=start_point)
            total += result.solve_time
            iterations += result.iterations
            t0 = time.perf_counter()
            clearance, inflated = self._dense_clearance(result, obstacles)
            verify_total += time.perf_counter() - t0
            deficit = self.config.verified_clearance - inflated
            cut = result.success and deficit > self.config.solver.constr_viol_tol
            sag = deficit <= self.config.tighten_limit
            if not cut or not sag or attempts > self.config.tighten_attempts:
                break
            # The sag between check points does not depend on the margin, so raising the posed
            # radius by the deficit moves the whole arc out by that much.
            extra += deficit * 1.2 + 1e-4
            start_point = result.warm
            guess = None
        t0 = time.perf_counter()
        error = (
            self.integration_error(result)
            if self.config.verify_integration and result.success
            else float("nan")
        )
        verify_total += time.perf_counter() - t0
        status = result.status
        success = result.success
        verified = bool(
            inflated >= self.config.verified_clearance - self.config.solver.constr_viol_tol
        )
        if success and not verified:
            success = False
            status = "collision_between_nodes"
        return UGVSolution(
            result=result,
            success=success,
            status=status,
            min_clearance=clearance,
            integration_error=error,
            solve_time=total,
            verify_time=verify_total,
            iterations=iterations,
            attempts=attempts,
            extra_margin=extra,
            obstacles=obstacles,
            vehicle_radius=self.vehicle.radius,
            horizon=horizon,
            verified=verified,
            feasible=bool(
                np.isfinite(result.max_violation) and result.max_violation <= FEASIBLE_TOL
            ),
        )

    # ------------------------------------------------------------------ helpers
    def _blend_start(self, start_point: WarmStart, x0: FloatArray) -> WarmStart:
        """
        Make a shifted warm start begin exactly at ``x0``, smoothly.

        In closed loop the new start (a noisy, tracking-lagged estimate) is off the shifted plan
        by a few centimetres; pinning only the first node to it would make a kink that the
        clustered CGL nodes turn into large dynamics defects. Instead the offset is blended out
        over the first ``BLEND_TIME`` seconds, ``x_k + (x0 - x_0) (1 - t_k / T)^2``.
        """
        tf, xs, us = self.ocp.unpack(start_point.z)
        offset = x0 - xs[0]
        horizon = min(BLEND_TIME, 0.5 * tf)
        times = cheb.map_to_time(self.ocp.tau, 0.0, tf)
        weight = np.clip(1.0 - times / horizon, 0.0, 1.0) ** 2
        xs = xs + weight[:, None] * offset[None, :]
        return WarmStart(self.ocp.pack(tf, xs, us), start_point.lam_x, start_point.lam_g)

    @staticmethod
    def unwrapped_goal(start: FloatArray, goal: Goal | ArrayLike) -> FloatArray:
        """
        Goal state with its yaw unwrapped to the turn the vehicle would naturally make.

        The bearing to the goal is unwrapped near the start heading, and the goal yaw near that
        bearing, so a goal behind the vehicle is reached by the shorter turn.
        """
        xf = goal.state() if isinstance(goal, Goal) else np.asarray(goal, dtype=float).ravel()
        if xf.size == 3:
            xf = np.r_[xf, 0.0, 0.0]
        if xf.size != N_STATE or not np.all(np.isfinite(xf)):
            raise ValueError(f"goal must be (x, y, yaw[, v, omega]) finite numbers, got {goal!r}")
        xf = xf.copy()
        dx, dy = xf[0] - start[0], xf[1] - start[1]
        reference = start[2]
        if math.hypot(dx, dy) > 1e-6:
            reference = unwrap_near(math.atan2(dy, dx), start[2])
        xf[2] = unwrap_near(xf[2], reference)
        return xf

    def initial_guess(
        self,
        start: FloatArray,
        goal: FloatArray,
        obstacles: Sequence[CircleObstacle],
        horizon: Optional[float] = None,
        route: Optional[FloatArray] = None,
    ) -> OCPGuess:
        """
        Build a cold-start guess: the straight line (or ``route``) bent around the obstacles.

        The guess comes with a speed profile.
        """
        clearance = self.vehicle.radius + self.config.margin + 0.3
        tf, xs, us = straight_guess(
            start, goal, self.ocp.tau, self.vehicle, obstacles, clearance, tf=horizon, route=route
        )
        tf = float(np.clip(tf, self.config.tf_min, self.config.tf_max))
        return OCPGuess(tf, xs, us)

    def _dense_clearance(
        self, result: OCPResult, obstacles: Sequence[CircleObstacle]
    ) -> Tuple[float, float]:
        """
        Return the minima of the surface clearance on the dense grid, nominal and inflated.

        The clearance is taken against the nominal and against the inflated (growing) predicted
        circles.
        """
        if not obstacles:
            return float("inf"), float("inf")
        times = cheb.map_to_time(self._verify_tau, 0.0, result.tf)
        pos = self._verify_matrix @ result.x[:, :2]
        nominal = surface_clearance(pos, times, obstacles, self.vehicle.radius)
        inflated = surface_clearance(pos, times, obstacles, self.vehicle.radius, inflated=True)
        return float(nominal.min()), float(inflated.min())

    def integration_error(self, result: OCPResult) -> float:
        """
        Return the max position error of re-integrating the interpolated controls (CVODES).

        The controls are re-integrated from ``x(0)``.
        """
        integrated = self.ocp.reintegrate(result, self._verify_tau)
        interpolated = self._verify_matrix @ result.x
        return float(np.max(np.hypot(*(integrated[:, :2] - interpolated[:, :2]).T)))

    def clearance_profile(
        self, solution: UGVSolution, count: int = 400
    ) -> Tuple[FloatArray, FloatArray]:
        """Return times and minimum surface clearance along ``solution`` (for plots)."""
        times = np.linspace(0.0, solution.tf, count)
        pos = solution.state(times)
        if not solution.obstacles:
            return times, np.full(count, np.inf)
        return times, surface_clearance(pos, times, solution.obstacles, self.vehicle.radius).min(
            axis=1
        )
