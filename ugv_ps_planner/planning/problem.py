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
bounds without rebuilding. It adds to :mod:`ugv_ps_planner.ocp.pseudospectral`:

* the offset-point kinematics of :mod:`ugv_ps_planner.models.vehicle` and the seed limits;
* objectives ``time`` (J = tf), ``time_effort`` (J = integral of 1 + w_u |U|^2) and
  ``time_effort_clearance`` (plus w_c sum_i integral 1 / (d_i - r_i));
* optional fixed terminal controls and an optional lateral-acceleration limit ``|v omega| <=
  a_lat``;
* obstacle slots of every shape (``slots`` circles, ``polygon_slots`` convex polygons): each
  shape's :class:`~ugv_ps_planner.obstacles.base.SlotFamily` writes its constraint and packs
  its runtime parameters, named in the :class:`~ugv_ps_planner.ocp.layout.ParameterLayout`.
  Unused slots are parked far away with ``active = 0``, which turns their constraint into the
  constant ``1 >= 0``;
* clearance ``|p(t) - o(t)| - R(t) >= 0`` at the nodes *and* at ``check_points`` interpolated
  points per node interval;
* dense verification of every solution: minimum surface clearance on a fine grid against the
  obstacles at the same times, and the position error of re-integrating the interpolated
  controls with CVODES. When the dense check finds the trajectory cutting an obstacle between check
  points, the solve is repeated (warm) with the clearance raised by the deficit, so a reported
  solution never cuts a corner;
* a bounded-horizon mode (fixed ``tf``, free terminal state, cost-to-go ``w_terminal |p(tf) -
  target| / v_max`` toward a target point) for the receding-horizon planner.
"""

from __future__ import annotations

from dataclasses import replace
import math
import time
from typing import Dict, List, Optional, Sequence, Tuple

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike

from .freespace import Corridor, UNUSED_PLANE
from .initial_guess import straight_guess
from .problem_config import check_nlp_size, slot_counts, UGVProblemConfig
from .route import GridRouter, roomy_or_tight, segment_clear, segments_clear
from .verification import FEASIBLE_TOL, UGVSolution
from ..core.angles import unwrap_near
from ..core.datatypes import FloatArray, Goal, Workspace
from ..models.vehicle import DiffDriveModel, N_STATE, VehicleParams, YAW
from ..obstacles.base import Obstacle, SlotFamily, split_by_family
from ..obstacles.circle import CIRCLE_SLOTS, CircleObstacle
from ..obstacles.queries import closing_rates, interval_bounds, surface_clearance
from ..ocp import chebyshev as cheb
from ..ocp.layout import ParameterLayout
from ..ocp.pseudospectral import OCPDefinition, PseudospectralOCP
from ..ocp.solver import OCPBounds, OCPGuess, OCPResult, WarmStart

#: Time over which a warm start's offset from the new start state is blended out, s.
BLEND_TIME = 1.0
#: Smallest clearance at which the 1/(d - r) penalty is evaluated exactly; below it the penalty
#: is continued by its quadratic Taylor expansion so that intermediate infeasible iterates are
#: pushed outwards instead of rewarded.
PENALTY_EPS = 0.05
#: The NLP's scalar runtime parameters (its obstacle slots follow, one block per shape).
SCALARS = ("offset_d", "w_effort", "w_clearance", "target_x", "target_y", "w_terminal")
#: The parameter block of the corridor: per NLP point, two sets of half-planes (nx, ny, b).
CORRIDOR_BLOCK = "corridor"
#: How many times the certified clearance may split an undecided interval in four.
CERTIFY_SPLITS = 6
#: Below the lowest sample, an interval bound within this is decided, m.
CERTIFY_TOL = 1e-3
#: A cold solve given no route, whose straight line is blocked by static obstacles, follows a
#: grid route round them: its finest cell, m, its most cells, and its padding round the start,
#: the goal and the obstacles, m.
GUESS_ROUTE_RESOLUTION = 0.2
GUESS_ROUTE_CELLS = 20_000
GUESS_ROUTE_PAD = 3.0
#: Room a cold guess keeps beyond the vehicle's radius and the margin, m (its route too, where
#: that costs at most ``route.ROUTE_DETOUR`` in length).
GUESS_ROOM = 0.3


def _clearance_penalty(gap: ca.SX) -> ca.SX:
    """``1 / gap`` for ``gap >= PENALTY_EPS``, continued by its C2 quadratic Taylor expansion."""
    e = PENALTY_EPS
    quad = 1.0 / e - (gap - e) / e**2 + (gap - e) ** 2 / e**3
    return ca.if_else(gap >= e, 1.0 / ca.fmax(gap, e), quad)


#: Each size of the slot ladder holds this many times the circles of the one below (1, 4, 16,
#: ..., then ``slots``): few NLPs to build, and most solves with a handful of movers use one
#: with a fraction of the rows.
LADDER_FACTOR = 4
#: The settings in which the ladder's sizes differ from their owner.
LADDER_KEYS = ("slots", "slot_ladder", "corridor_planes")

#: A ladder size: circle slots, and whether the NLP has the corridor's rows.
LadderKey = Tuple[int, bool]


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
        self.model = DiffDriveModel(self.vehicle)
        #: The NLPs of the slot ladder by circle-slot count and corridor (this one under its
        #: own; see :meth:`variant`).
        self._variants: Dict[LadderKey, UGVTrajectoryOptimizer] = {}
        self._owner = True
        self.config = config or UGVProblemConfig()
        self.config.validate()
        self._variants[self.key] = self
        blocks = tuple((f.name, f.size, n) for f, n in self.families)
        if self.config.corridor_planes:
            blocks += ((CORRIDOR_BLOCK, 6 * self.config.corridor_planes,
                        self.config.corridor_points),)
        self.layout = ParameterLayout(SCALARS, blocks)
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
        #: d/dtau at the nodes, and of the interpolant at the dense samples (x 2 / tf: d/dt).
        self._diff = cheb.differentiation_matrix(self.config.nodes)
        self._verify_speed_matrix = self._verify_matrix @ self._diff

    # ------------------------------------------------------------------ slot ladder
    @property
    def config(self) -> UGVProblemConfig:
        """Return the NLP settings (assigning them passes them on to the ladder's sizes)."""
        return self._config

    @config.setter
    def config(self, config: UGVProblemConfig) -> None:
        self._config = config
        if self._owner:  # the ladder's owner passes them on
            for key, other in self._variants.items():
                if other is not self:
                    other.config = self._size_config(key)

    @property
    def key(self) -> LadderKey:
        """Return this NLP's ladder size: ``(circle slots, has the corridor's rows)``."""
        return self._config.slots, bool(self._config.corridor_planes)

    def _size_config(self, key: LadderKey) -> UGVProblemConfig:
        """Return the owner's settings for the ladder size ``key``."""
        slots, corridor = key
        return replace(self._config, slots=slots, slot_ladder=False,
                       corridor_planes=self._config.corridor_planes if corridor else 0)

    @property
    def ladder_sizes(self) -> Tuple[int, ...]:
        """Return the circle-slot counts the ladder solves with: 1, 4, 16, ... below, and slots."""
        top = self.config.slots
        if not self.config.slot_ladder or top <= 1:
            return (top,)
        sizes = []
        size = 1
        while size < top:
            sizes.append(size)
            size *= LADDER_FACTOR
        return (*sizes, top)

    def variant(self, circles: int, corridor: Optional[bool] = None) -> "UGVTrajectoryOptimizer":
        """
        Return the optimizer of the smallest ladder size that holds ``circles`` circles.

        ``corridor`` says whether the solve has a corridor: without one, the NLP without the
        corridor's rows is used (fewer constraints: the static structure then takes slots);
        None: as this optimizer has. Its NLP is built on first use (:meth:`prepare` builds
        every size at once). More circles than ``slots`` get the largest size, which refuses
        them with the reason.
        """
        size = next((k for k in self.ladder_sizes if k >= circles), self.config.slots)
        rows = bool(self.config.corridor_planes) and (corridor is None or corridor)
        key = (size, rows)
        found = self._variants.get(key)
        if found is None:
            owner = self if self._owner else next(
                o for o in self._variants.values() if o._owner)
            found = UGVTrajectoryOptimizer(self.vehicle, owner._size_config(key))
            found._variants = self._variants  # one ladder: each size can read the others
            found._owner = False
            self._variants[key] = found
        return found

    def _sync(self, other: "UGVTrajectoryOptimizer") -> None:
        """Give a ladder size this one's settings again if they were changed in place."""
        mine = {k: v for k, v in vars(self._config).items() if k not in LADDER_KEYS}
        theirs = {k: v for k, v in vars(other._config).items() if k not in LADDER_KEYS}
        if mine != theirs:
            other.config = self._size_config(other.key)

    def prepare(self, ladder: bool = False) -> None:
        """
        Build the solvers now (not at the first solve).

        With ``ladder``, every size's: each circle-slot count, with and without the
        corridor's rows when the NLP has a corridor.
        """
        sizes = self.ladder_sizes if ladder else (self.config.slots,)
        corridors = (True, False) if ladder and self.config.corridor_planes else (None,)
        for size in sizes:
            for corridor in corridors:
                self.variant(size, corridor).ocp.prepare()

    def _adopt(self, warm: Optional[UGVSolution]) -> Optional[UGVSolution]:
        """
        Return ``warm`` with its multipliers mapped onto this NLP's circle-slot count.

        The sizes of the ladder differ only in the circle columns of the path block (circles
        come first at each point): slot ``i`` keeps its multipliers for ``i`` below both counts,
        new slots start at zero, and the other path components move with the circle count.
        A warm start from elsewhere (sizes that do not match) is returned as it is: the shift
        then starts its multipliers at zero.
        """
        if warm is None or warm.circle_slots == -1 or warm.corridor != self.key[1]:
            return warm  # another layout of rows: only the primal carries over
        if warm.circle_slots == self.config.slots:
            return warm
        source = self._variants.get((warm.circle_slots, warm.corridor))
        lam_g = warm.result.warm.lam_g
        if source is None or lam_g.size != source.ocp.n_g:
            return warm
        start, points, width = source.ocp.path_block
        start_b, points_b, width_b = self.ocp.path_block
        k_a, k_b = warm.circle_slots, self.config.slots
        if (start, points) != (start_b, points_b) or width - k_a != width_b - k_b:
            return warm
        block = lam_g[start:start + points * width].reshape(points, width)
        mapped = np.zeros((points, width_b))
        common = min(k_a, k_b)
        mapped[:, :common] = block[:, :common]
        mapped[:, k_b:] = block[:, k_a:]
        lam = np.concatenate([lam_g[:start], mapped.ravel(), lam_g[start + points * width:]])
        if lam.size != self.ocp.n_g:
            return warm
        result = replace(warm.result, warm=WarmStart(warm.result.warm.z, warm.result.warm.lam_x,
                                                     lam))
        return replace(warm, result=result, circle_slots=k_b)

    # ------------------------------------------------------------------ NLP definition
    @property
    def families(self) -> Tuple[Tuple[SlotFamily, int], ...]:
        """Return the obstacle slot families of the NLP and their slot counts (circles first)."""
        return slot_counts(self.config)

    def _definition(self) -> OCPDefinition:
        """Return the continuous problem handed to the transcription."""
        cfg = self.config
        layout = self.layout
        model = self.model

        def dynamics(x: ca.SX, u: ca.SX, p: ca.SX) -> ca.SX:
            return model.rhs(x, u, layout.scalar(p, "offset_d"))

        def gaps(x: ca.SX, t: ca.SX, p: ca.SX) -> List[Tuple[ca.SX, ca.SX]]:
            """Per slot of every family: (clearance constraint value, active flag)."""
            px, py = model.position(x)
            return [
                family.gap(px, py, t, layout.slot(p, family.name, i))
                for family, count in self.families
                for i in range(count)
            ]

        def lagrange(x: ca.SX, u: ca.SX, t: ca.SX, p: ca.SX) -> ca.SX:
            value = ca.SX(1.0)
            if cfg.objective in ("time_effort", "time_effort_clearance"):
                value += layout.scalar(p, "w_effort") * ca.sumsqr(u)
            if cfg.objective == "time_effort_clearance":
                for gap, active in gaps(x, t, p):
                    value += layout.scalar(p, "w_clearance") * active * _clearance_penalty(gap)
            return value

        v_max = self.vehicle.v_max
        accel = self.vehicle.accel_max

        def mayer(x0: ca.SX, xf: ca.SX, tf: ca.SX, p: ca.SX) -> ca.SX:
            # Time-to-go estimate from the horizon end: distance at top speed plus the time lost
            # re-accelerating from the terminal speed, (v_max - v)^2 / (2 a v_max).
            px, py = model.position(xf)
            dist = ca.sqrt(
                (px - layout.scalar(p, "target_x")) ** 2
                + (py - layout.scalar(p, "target_y")) ** 2
                + 1e-6
            )
            speed = model.speed(xf)
            return layout.scalar(p, "w_terminal") * (
                dist / v_max + (v_max - speed) ** 2 / (2.0 * accel * v_max)
            )

        def path(x: ca.SX, u: ca.SX, t: ca.SX, tf: ca.SX, p: ca.SX) -> ca.SX:
            rows = [active * gap + (1.0 - active) for gap, active in gaps(x, t, p)]
            if cfg.lateral_accel_limit:
                rows.append(model.lateral_acceleration(x))
            return ca.vertcat(*rows) if rows else ca.SX.zeros(0)

        def point(x: ca.SX, u: ca.SX, q: ca.SX) -> ca.SX:
            # This point's region half-planes (and its successor's): n . p - b <= 0.
            px, py = model.position(x)
            return ca.vertcat(*[
                q[3 * i] * px + q[3 * i + 1] * py - q[3 * i + 2]
                for i in range(2 * cfg.corridor_planes)
            ])

        n_path = sum(n for _, n in self.families) + (1 if cfg.lateral_accel_limit else 0)
        path_lb = np.zeros(n_path)
        path_ub = np.full(n_path, np.inf)
        if cfg.lateral_accel_limit:
            path_lb[-1] = -float(self.vehicle.a_lat)
            path_ub[-1] = float(self.vehicle.a_lat)
        return OCPDefinition(
            n_x=model.n_state,
            n_u=model.n_control,
            n_p=layout.size,
            dynamics=dynamics,
            lagrange=lagrange,
            mayer=mayer,
            path=path if n_path else None,
            path_lb=path_lb,
            path_ub=path_ub,
            point=point if cfg.corridor_planes else None,
            n_q=6 * cfg.corridor_planes,
            point_offset=layout.block_start(CORRIDOR_BLOCK) if cfg.corridor_planes else 0,
            state_names=model.state_names,
            control_names=model.control_names,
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
        obstacles: Sequence[Obstacle],
        extra_margin: float = 0.0,
        target: Optional[Tuple[float, float]] = None,
        w_terminal: float = 0.0,
        corridor_rows: Optional[FloatArray] = None,
    ) -> FloatArray:
        """
        Pack the runtime parameter vector (named, see :attr:`layout`); parks unused slots.

        ``corridor_rows`` is ``(points, 2 H, 3)`` half-planes for the vehicle centre (see
        :meth:`corridor_rows`); ``extra_margin`` moves every used one in. Without it, with a
        corridor in the NLP, every point's half-planes are unused.
        """
        cfg = self.config
        tx, ty = target if target is not None else (0.0, 0.0)
        scalars = {
            "offset_d": self.vehicle.offset_d,
            "w_effort": cfg.w_effort,
            "w_clearance": cfg.w_clearance,
            "target_x": tx,
            "target_y": ty,
            "w_terminal": w_terminal,
        }
        pad = self.vehicle.radius + cfg.margin + extra_margin
        by_family = split_by_family(obstacles)
        slots = {}
        for family, count in self.families:
            given = by_family.pop(family.name, [])
            if len(given) > count:
                raise ValueError(
                    f"{len(given)} {family.name} obstacles but only {count} {family.name} "
                    "slots: raise the slots or select the most relevant obstacles first"
                )
            slots[family.name] = [family.pack(ob, pad) for ob in given] + [
                family.park(i, count) for i in range(len(given), count)
            ]
        if by_family:
            raise ValueError(f"no NLP slots for obstacle shapes {', '.join(by_family)}")
        if cfg.corridor_planes:
            slots[CORRIDOR_BLOCK] = list(self._corridor_block(corridor_rows, extra_margin))
        return self.layout.pack(scalars, slots)

    def _corridor_block(self, rows: Optional[FloatArray], extra: float) -> FloatArray:
        """Return the corridor block, one flattened row set per point, tightened by ``extra``."""
        count, planes = self.config.corridor_points, 2 * self.config.corridor_planes
        if rows is None:
            out = np.tile(np.array(UNUSED_PLANE), (count, planes, 1))
        else:
            out = np.array(rows, dtype=float).reshape(count, planes, 3)
            used = np.any(out[:, :, :2] != 0.0, axis=2)
            out[:, :, 2] -= np.where(used, extra, 0.0)
        return out.reshape(count, planes * 3)

    def corridor_rows(self, corridor: Corridor, node_states: FloatArray) -> FloatArray:
        """
        Return each NLP point's half-planes from ``corridor``, assigned by the guessed path.

        ``node_states`` are the guess's node values; the first node (the fixed start) gets
        none.
        """
        taus = self.ocp.point_taus
        positions = self.ocp.point_matrix @ np.asarray(node_states)[:, :2]
        rows = corridor.point_rows(taus, positions)
        rows[0] = np.array(UNUSED_PLANE)
        return rows

    def bounds(
        self,
        start: FloatArray,
        goal: Optional[FloatArray],
        workspace: Optional[Workspace] = None,
        horizon: Optional[float] = None,
        free_heading: bool = False,
    ) -> OCPBounds:
        """
        Bounds of one solve: fixed start, fixed goal (or free end with a horizon), yaw window.

        With ``free_heading`` (a position-only goal) the final heading is left to the optimiser
        within the yaw window; position, speed and yaw rate stay fixed.

        The yaw window is ``[min(yaw0, yawf) - pi, max(yaw0, yawf) + pi]``: any turn of up to half
        a revolution beyond the end headings is allowed, and the seed's wrap at +-pi is not
        imposed (it would forbid turning through +-pi).
        """
        b = self._default_bounds(workspace)
        veh = self.vehicle
        b.x0_lb = b.x0_ub = np.asarray(start, dtype=float)
        yaw_ends = [start[YAW]] if goal is None else [start[YAW], goal[YAW]]
        yaw_lb, yaw_ub = min(yaw_ends) - math.pi, max(yaw_ends) + math.pi
        x_lb = np.array(b.x_lb, dtype=float)
        x_ub = np.array(b.x_ub, dtype=float)
        x_lb[YAW], x_ub[YAW] = yaw_lb, yaw_ub
        # Let the start sit outside the velocity box (e.g. a noisy odometry reading).
        b.x_lb, b.x_ub = x_lb, x_ub
        b.x0_lb = b.x0_ub = np.asarray(start, dtype=float)
        if horizon is None:
            if goal is None:
                raise ValueError("a goal is required unless a horizon is given")
            b.xf_lb = np.asarray(goal, dtype=float).copy()
            b.xf_ub = np.asarray(goal, dtype=float).copy()
            if free_heading:
                b.xf_lb[YAW], b.xf_ub[YAW] = yaw_lb, yaw_ub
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
        obstacles: Sequence[Obstacle] = (),
        workspace: Optional[Workspace] = None,
        warm: Optional[UGVSolution] = None,
        shift: float = 0.0,
        horizon: Optional[float] = None,
        target: Optional[Tuple[float, float]] = None,
        w_terminal: float = 1.0,
        route: Optional[FloatArray] = None,
        corridor: Optional[Corridor] = None,
        statics: Sequence[Obstacle] = (),
        free_heading: bool = False,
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
        corridor : Corridor, optional
            Convex free regions of the static structure (needs ``corridor_planes``); each NLP
            point is held in the region the guess assigns it to.
        statics : sequence of Obstacle
            Static structure behind ``corridor`` (point sets, posts, polygons): not in the
            slots, but in the dense verification, so a plan that leaves free space is never
            reported as a success.
        free_heading : bool
            A position-only goal: the final heading is free (see :meth:`bounds`).

        Returns
        -------
        UGVSolution

        """
        obstacles = tuple(obstacles)
        circles = len(split_by_family(obstacles).get(CIRCLE_SLOTS.name, ()))
        chosen = self.variant(circles, corridor is not None)
        if chosen is not self:
            self._sync(chosen)
            return chosen.solve(
                start, goal, obstacles, workspace, warm, shift, horizon, target,
                w_terminal, route, corridor, statics, free_heading,
            )
        warm = self._adopt(warm)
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
        bounds = self.bounds(x0, xf, workspace, horizon, free_heading)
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
            end = xf if xf is not None else np.r_[target, x0[YAW], 0.0, 0.0]
            guess = self.initial_guess(x0, end, obstacles, horizon, route)
            if route is None and not self._guess_clear(guess, obstacles):
                # The bent line is a good start round one obstacle, not through a wall.
                route = self.guess_route(x0, end, obstacles, workspace)
                if route is not None:
                    guess = self.initial_guess(x0, end, obstacles, horizon, route)
        rows = None
        if corridor is not None and self.config.corridor_planes:
            nodes = guess.x if guess is not None else self.ocp.unpack(start_point.z)[1]
            rows = self.corridor_rows(corridor, nodes)
        return self._solve_verified(
            x0, obstacles, bounds, guess, start_point, target, p_weight, horizon is not None,
            extra, rows, tuple(statics),
        )

    def _solve_verified(
        self,
        x0: FloatArray,
        obstacles: Tuple[Obstacle, ...],
        bounds: OCPBounds,
        guess: Optional[OCPGuess],
        start_point,
        target: Optional[Tuple[float, float]],
        w_terminal: float,
        horizon: bool,
        extra: float = 0.0,
        corridor_rows: Optional[FloatArray] = None,
        statics: Tuple[Obstacle, ...] = (),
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
            p = self.parameters(obstacles, extra, target, w_terminal, corridor_rows)
            result = self.ocp.solve(p, bounds, guess=guess, warm_start=start_point)
            total += result.solve_time
            iterations += result.iterations
            t0 = time.perf_counter()
            clearance, inflated = self._dense_clearance(result, obstacles + statics)
            verify_total += time.perf_counter() - t0
            deficit = self.config.verified_clearance - inflated
            cut = result.success and deficit > self.config.solver.constr_viol_tol
            sag = deficit <= self.config.tighten_limit
            # The budget covers every attempt: no re-solve that would not finish inside it
            # (one more attempt taken to cost what the last one did).
            over = total + result.solve_time > self.config.solver.max_wall_time
            if not cut or not sag or attempts > self.config.tighten_attempts or over:
                break
            # The sag between check points does not depend on the margin, so raising the posed
            # radius by the deficit moves the whole arc out by that much.
            extra += deficit * 1.2 + 1e-4
            start_point = result.warm
            guess = None
        checked = self.config.verify_integration and result.success

        def integration() -> float:
            """Return the re-integration error (telemetry: computed when first read)."""
            return self.integration_error(result) if checked else math.nan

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
            integration=integration,
            solve_time=total,
            verify_time=verify_total,
            iterations=iterations,
            attempts=attempts,
            extra_margin=extra,
            obstacles=obstacles + statics,
            vehicle_radius=self.vehicle.radius,
            horizon=horizon,
            verified=verified,
            feasible=bool(
                np.isfinite(result.max_violation) and result.max_violation <= FEASIBLE_TOL
            ),
            circle_slots=self.config.slots,
            corridor=self.key[1],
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
        reference = start[YAW]
        if math.hypot(dx, dy) > 1e-6:
            reference = unwrap_near(math.atan2(dy, dx), start[YAW])
        xf[YAW] = unwrap_near(xf[YAW], reference)
        return xf

    def _guess_clear(self, guess: OCPGuess, obstacles: Sequence[Obstacle]) -> bool:
        """Whether a guess's node polyline keeps the radius and margin from the statics."""
        statics = [o for o in obstacles if not o.moving]
        if not statics:
            return True
        xy = guess.x[:, :2]
        clearance = self.vehicle.radius + self.config.margin
        return bool(np.all(segments_clear(xy[:-1], xy[1:], statics, clearance)))

    def guess_route(
        self,
        start: FloatArray,
        goal: FloatArray,
        obstacles: Sequence[Obstacle],
        workspace: Optional[Workspace] = None,
    ) -> Optional[FloatArray]:
        """
        Return a grid route round the static obstacles for a cold guess, or None.

        :meth:`solve` asks for one when no route is given and the line bent round the
        obstacles still runs into one (round a single large obstacle the bent line is the
        better start: 10 iterations against 126 along a route). Bent round a wall of posts,
        the line puts its points on both sides of them and the solve stalls (a wall with one
        gap: 234 iterations and a failure, measured in the peer benchmark). The shortest
        8-connected route (:class:`~.route.GridRouter`) on a grid of at most
        ``GUESS_ROUTE_CELLS`` cells over the workspace (or the box round the start, the goal
        and the obstacles) goes through the gap instead. None when the straight line is
        clear, or no route exists.
        """
        statics = [o for o in obstacles if not o.moving]
        clearance = self.vehicle.radius + self.config.margin
        p0, p1 = np.asarray(start[:2], dtype=float), np.asarray(goal[:2], dtype=float)
        if not statics or segment_clear(p0, p1, statics, clearance):
            return None
        if workspace is None:
            corners = [p0, p1]
            for ob in statics:
                c = ob.bounding_circle()
                corners += [np.array([c.x - c.radius, c.y - c.radius]),
                            np.array([c.x + c.radius, c.y + c.radius])]
            workspace = Workspace.spanning(np.array(corners), GUESS_ROUTE_PAD)
        area = (workspace.x_max - workspace.x_min) * (workspace.y_max - workspace.y_min)
        resolution = max(GUESS_ROUTE_RESOLUTION, math.sqrt(area / GUESS_ROUTE_CELLS))
        # The route keeps as much room as it can (one that grazes the posts is smoothed into
        # them, and the sparse middle nodes cut its corners) unless that makes it longer than
        # ROUTE_DETOUR times the tightest: a narrow gap beats the way round the wall.
        roomy = GridRouter(workspace, resolution, clearance + GUESS_ROOM).route(p0, p1, statics)
        chosen = roomy_or_tight(
            roomy, float(np.hypot(*(p1 - p0))),
            lambda: GridRouter(workspace, resolution, clearance).route(p0, p1, statics),
        )
        return None if chosen is None else chosen.points

    def initial_guess(
        self,
        start: FloatArray,
        goal: FloatArray,
        obstacles: Sequence[Obstacle],
        horizon: Optional[float] = None,
        route: Optional[FloatArray] = None,
    ) -> OCPGuess:
        """
        Build a cold-start guess: the straight line (or ``route``) bent around the obstacles.

        The guess comes with a speed profile.
        """
        clearance = self.vehicle.radius + self.config.margin + GUESS_ROOM
        tf, xs, us = straight_guess(
            start, goal, self.ocp.tau, self.vehicle, obstacles, clearance, tf=horizon, route=route
        )
        tf = float(np.clip(tf, self.config.tf_min, self.config.tf_max))
        return OCPGuess(tf, xs, us)

    def _dense_clearance(
        self, result: OCPResult, obstacles: Sequence[Obstacle]
    ) -> Tuple[float, float]:
        """
        Return certified lower bounds of the surface clearance, nominal and inflated.

        The published trajectory (the interpolating polynomial) is sampled on the dense grid;
        between samples the clearance cannot drop faster than the vehicle's speed there plus the
        obstacle's (:func:`~ugv_ps_planner.obstacles.queries.interval_bounds`). Intervals whose
        bound falls below ``verified_clearance`` and more than ``CERTIFY_TOL`` below the lowest
        sample are split in four (up to ``CERTIFY_SPLITS`` times): the bound is tight where it
        decides, and costs nothing where the plan keeps its margin. Each bound holds over
        the whole duration: against the nominal and against the inflated (growing) circles.
        """
        if not obstacles:
            return float("inf"), float("inf")
        obs = list(obstacles)
        inflated = self._certify(result, obs, True)
        if not any(isinstance(o, CircleObstacle) and (o.growth or o.accel) for o in obs):
            return inflated, inflated  # nothing grows: the two bounds are the same numbers
        return self._certify(result, obs, False), inflated

    def _certify(self, result: OCPResult, obstacles: List[Obstacle], inflated: bool) -> float:
        """Return the certified minimum clearance of ``result`` (see :meth:`_dense_clearance`)."""
        veh = self.vehicle
        accel = veh.accel_max + veh.alpha_max * abs(veh.offset_d)
        rates = closing_rates(obstacles, inflated, result.tf)
        target = self.config.verified_clearance
        tau = self._verify_tau
        per, speed = self._sample(result, tau, self._verify_matrix, self._verify_speed_matrix,
                                  obstacles, inflated)
        level = 0
        while True:
            times = cheb.map_to_time(tau, 0.0, result.tf)
            speeds = np.maximum(speed[:-1], speed[1:]) + 0.5 * accel * np.diff(times)
            bounds = interval_bounds(per, times, speeds, rates)
            # Undecided: an interval whose bound lies below the target, and more than
            # CERTIFY_TOL below every sample (it may hide a lower minimum than they show).
            split = bounds < min(target, float(per.min()) - CERTIFY_TOL)
            if level == CERTIFY_SPLITS or not split.any():
                return float(bounds.min())
            # Split the undecided intervals in four; only the new points are evaluated.
            lo, hi = tau[:-1][split], tau[1:][split]
            new = (lo[:, None] + (hi - lo)[:, None] * np.array([0.25, 0.5, 0.75])).ravel()
            interp = cheb.interpolation_matrix(self.config.nodes, new)
            per_new, speed_new = self._sample(result, new, interp, interp @ self._diff,
                                              obstacles, inflated)
            order = np.argsort(np.concatenate([tau, new]), kind="stable")
            tau = np.concatenate([tau, new])[order]
            per = np.vstack([per, per_new])[order]
            speed = np.concatenate([speed, speed_new])[order]
            level += 1

    def _sample(
        self, result: OCPResult, tau: FloatArray, interp: FloatArray, slope: FloatArray,
        obstacles: List[Obstacle], inflated: bool,
    ) -> Tuple[FloatArray, FloatArray]:
        """
        Return the clearance per obstacle and the speed of the trajectory at ``tau``.

        ``interp`` evaluates the node values at ``tau`` and ``slope`` their d/dtau there.
        """
        times = cheb.map_to_time(tau, 0.0, result.tf)
        xy = result.x[:, :2]
        vel = slope @ xy * (2.0 / max(result.tf, 1e-9))
        gaps = surface_clearance(interp @ xy, times, obstacles, self.vehicle.radius, inflated)
        return gaps, np.hypot(vel[:, 0], vel[:, 1])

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
