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
The receding-horizon planner: repeated, warm-started PS solves, tracking, fallbacks, safety.

:class:`RecedingHorizonPlanner` is the one planner object the ROS node, the ROS-free simulator
and the benchmarks drive through :class:`~ugv_ps_planner.planning.protocol.LocalPlanner`. It
imports no ROS. Inputs: time-stamped state estimates of the reference point, a goal, raw
obstacle observations (the :class:`~ugv_ps_planner.obstacles.tracking.ObstacleTracker` turns
them into predictions). Outputs: the current plan and the command for any time (the plan's
feed-forward plus :mod:`~ugv_ps_planner.planning.tracking_law` feedback), and a frozen
:class:`~ugv_ps_planner.planning.plans.PlannerSnapshot` after every update.

**Replanning.** Every ``replan_period``, and at once on a new goal, a new obstacle, a predicted
contact, a tracking deviation or the end of the plan. Each solve plans from the state predicted
at the moment the plan takes effect (``now + budget + command_latency``, see
:meth:`~.config.PlannerConfig.budget`), and is warm
started from the previous solution shifted in time. What it plans toward and which obstacles
fill its slots is the :mod:`~ugv_ps_planner.planning.horizon` policy.

**Fallback and safety.** A failed solve keeps the previous plan while it stays collision-free
with a braking reserve, else the vehicle brakes straight (or evades, :mod:`~ugv_ps_planner.
planning.fallback`). A parked vehicle is protected too; faulted inputs make it :meth:`hold`
(a verified stop from the dead-reckoned state, :mod:`~ugv_ps_planner.planning.safety`). Every
failure, fallback, brake and evasion is counted in the stats. The goal is reached inside the
tolerances at rest.

This module is the one policy object (inputs, replan triggers, the replan itself, fallback
decisions, goal state); its helpers live in the modules named above, so it stays a little over
600 lines.
"""

from __future__ import annotations

from collections import deque
from dataclasses import replace
import math
import threading
import time
from typing import Deque, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .collision_monitor import CollisionMonitor
from .config import PlannerConfig
from .fallback import brake_plan, moving_stop_clearance, safe_continuation, turn_plan
from .freespace import Corridor
from .guide import GuidePath
from .horizon import ExpectedPath, has_point_sets, HorizonPolicy, ROUTER_EXTRA, soften
from .plans import FALLBACK_LOOKAHEAD, MOVING_SPEED, optimal_plan, PlannerSnapshot, TimedPlan
from .problem import UGVTrajectoryOptimizer
from .protocol import PlannerStats
from .route import GridRouter, Route
from .safety import dead_reckon, first_collision, RECKONING_STEP, standing_clearance
from .setup import build_optimizer, check_planner_setup
from .tracking_law import kanayama, offset_point, TrackingGains
from .verification import UGVSolution
from .workspace import largest_side, WorkspacePolicy
from ..core.angles import unwrap_near, wrap_angle
from ..core.datatypes import FloatArray, Goal, ObstacleObservation, StateEstimate, Workspace
from ..models.vehicle import OMEGA, step_toward, V, VehicleParams, YAW
from ..obstacles.base import Obstacle
from ..obstacles.circle import CircleObstacle
from ..obstacles.queries import (
    in_sensing_range,
    surface_clearance,
)
from ..obstacles.tracking import ObstacleTracker
from ..perception.visibility import RayFan

#: Obstacles whose closest approach to the expected path is within this gap (m) must all fit
#: in the NLP's slots; otherwise the horizon is shortened.
CROWD_DISTANCE = 1.5
#: Shortest bounded horizon, s.
MIN_HORIZON = 2.0
#: A predicted contact sooner than a stop plus this many seconds triggers an immediate replan;
#: later ones are left to the next periodic replan (young tracks' velocity estimates swing, and
#: replanning at every swing costs more than it buys).
URGENT_LOOKAHEAD = 2.0
#: Estimates stamped further than this from the planner's clock are ignored, s.
MAX_STATE_AGE = 1.0
#: A failed replan keeps the old plan if its first predicted contact is this much further away
#: than a full stop takes, s.
BRAKE_RESERVE = 1.5
#: A periodic replan that would reach the goal this much later than the (still safe) plan in
#: use is not taken, s.
ARRIVAL_SLIP = 1.0


# ---------------------------------------------------------------------------- plans


def first_sight_range(config: PlannerConfig, vehicle: VehicleParams) -> float:
    """
    Return the automatic first-sight range of the tracker, m.

    A track first seen farther away is held static until it shows motion (see
    ``tracker.first_sight_range``). The range is how far a mover at the fastest class speed
    and the vehicle at full speed close up while the motion is not yet certain (the track's
    ``static_age``, then one replan: its period, budget and the command latency), plus the
    vehicle's stopping distance, radius and margin: a mover first seen beyond it is known to
    move, and planned round, while the vehicle can still stop short of it.
    """
    tracker = config.tracker
    speeds = [tracker.reach_speed] + [speed for _, speed in tracker.class_limits().values()]
    top = max(abs(vehicle.v_max), abs(vehicle.speed_min))
    uncertain = (tracker.static_age + config.replan_period + config.budget()
                 + config.command_latency)
    stop = top * top / (2.0 * vehicle.accel_max)
    return (max(speeds) + top) * uncertain + stop + vehicle.radius + config.problem.margin


def _no_faster(value: float, last: float) -> float:
    """``value`` limited to the magnitude (and sign) of ``last``: a stop never speeds up."""
    if value * last <= 0.0:
        return 0.0
    return math.copysign(min(abs(value), abs(last)), value)


# ---------------------------------------------------------------------------- snapshots


#: Leaving the goal by this multiple of the tolerances un-latches "reached".
REACHED_HYSTERESIS = 2.0


#: Failed solves in a row at rest before a recovery turn is tried.
RECOVER_AFTER = 3
#: "At rest" for the recovery turn, m/s.
RECOVER_SPEED = 0.05
#: The recovery turn faces the route this far along it, m ...
RECOVER_AHEAD = 1.5
#: ... when that direction is more than this off the heading, rad.
RECOVER_ANGLE = 0.5

#: Room kept beyond the vehicle's radius round the vehicle and the goal in a map's extent, m.
BOUNDS_PAD = 1.0

#: Command calls whose median interval sets the automatic command lead.
LEAD_WINDOW = 21
#: The automatic lead before two commands were seen (half a 20 Hz period), s.
DEFAULT_LEAD = 0.025
#: Cap on the automatic lead, s.
MAX_AUTO_LEAD = 0.25
#: Cap on the measured hold of a command (the collision monitor's), s.
MAX_HOLD = 0.5
#: Cap on the update gap the stop guard allows for (a long idle pause is not a cadence), s.
MAX_UPDATE_GAP = 0.5
#: Speeds (fractions of the current one) the stop guard tries as its cap, largest first.
GUARD_FRACTIONS = (0.8, 0.6, 0.45, 0.3, 0.2, 0.1, 0.0)


class RecedingHorizonPlanner:
    """
    The receding-horizon PS planner (see the module docstring for the policy).

    Parameters
    ----------
    vehicle : VehicleParams
        Geometry and limits.
    config : PlannerConfig
        Settings.
    workspace : Workspace, optional
        A fixed box for the reference point (``bounds.*``); without one the workspace follows
        ``config.workspace`` (the map's extent, or a window that moves with the vehicle and the
        goal: :mod:`~ugv_ps_planner.planning.workspace`).

    """

    name = "ps"

    def __init__(
        self,
        vehicle: Optional[VehicleParams] = None,
        config: Optional[PlannerConfig] = None,
        workspace: Optional[Workspace] = None,
    ) -> None:
        self.vehicle = vehicle or VehicleParams()
        self.config = config or PlannerConfig()
        self.config.validate()
        #: How the workspace is chosen, and the one in use (:attr:`workspace`).
        self.workspace_policy = self._make_workspace_policy(self.config, workspace)
        self.workspace = self.workspace_policy.current
        check_planner_setup(self.config, self.vehicle, self.workspace)
        self.optimizer = build_optimizer(self.vehicle, self.config)
        self.tracker = ObstacleTracker(self.config.tracker)
        self.tracker.auto_first_sight = first_sight_range(self.config, self.vehicle)
        self.horizon = HorizonPolicy(self.vehicle, self._make_router(self.config))
        self.stats = PlannerStats()
        self.monitor = CollisionMonitor(self.vehicle, self.config.monitor, self.stats)
        self._raw: Tuple[Obstacle, ...] = ()
        self.goal: Optional[Goal] = None
        self._swap = threading.Lock()
        self.plan: Optional[TimedPlan] = None
        self.pending: Optional[TimedPlan] = None
        self.state: Optional[StateEstimate] = None
        self.last_solution: Optional[TimedPlan] = None
        self.last_replan = -math.inf
        #: When the last replan's computation started and until when it runs (modelled), s.
        self._busy = (math.inf, -math.inf)
        self.last_result: Optional[UGVSolution] = None
        self._goal_changed = False
        self._reached = False
        self._last_command = (0.0, 0.0)
        self._kept = False
        self._predicted: Tuple[float, List[CircleObstacle]] = (math.nan, [])
        self.rejected_states: Dict[str, int] = {}
        self.snapshot = PlannerSnapshot()
        self.late_solves = 0
        self._update_wall = time.perf_counter()
        self._command_times: Deque[float] = deque(maxlen=LEAD_WINDOW)
        self._update_times: Deque[float] = deque(maxlen=LEAD_WINDOW)
        #: The stop guard's speed cap until the next update (:meth:`_guard_standing`), m/s.
        self._speed_cap = math.inf
        self._last_route: Optional[Route] = None
        self._rest_failures = 0
        #: The global path being followed (None: the grid router's own route).
        self.guide: Optional[GuidePath] = None
        #: The free-space evidence of the last scans (None without scan perception).
        self.sensed: Optional[Tuple[RayFan, ...]] = None

    def _make_router(self, config: PlannerConfig) -> GridRouter:
        """Return the grid router for ``config`` (clearance: radius + margin + 0.1 m)."""
        return GridRouter(
            self.workspace,
            config.route_resolution,
            self.vehicle.radius + config.problem.margin + ROUTER_EXTRA,
        )

    def _make_workspace_policy(
        self, config: PlannerConfig, box: Optional[Workspace]
    ) -> WorkspacePolicy:
        """Return the workspace policy of ``config`` for a given box (None: none given)."""
        return WorkspacePolicy(config.workspace, box, config.route_resolution,
                               self.vehicle.radius + BOUNDS_PAD)

    def set_map_extent(self, extent: Optional[Workspace]) -> None:
        """
        Take the extent of the map in the planning frame (None: no map).

        In ``workspace.mode`` ``map`` (or ``auto`` without a ``bounds.*`` box) the workspace
        becomes that extent from the next update.
        """
        self.workspace_policy.set_map_extent(extent)

    def _workspace_inputs(
        self, policy: Optional[WorkspacePolicy] = None,
    ) -> Tuple[Tuple[float, float], Optional[Tuple[float, float]], Optional[FloatArray]]:
        """
        Return what the workspace must hold: the vehicle, the goal, the global path ahead.

        The path ahead reaches as far as one window of ``policy`` (default: the one in use).
        """
        assert self.state is not None
        policy = policy or self.workspace_policy
        goal = (self.goal.x, self.goal.y) if self.goal is not None else None
        path = None
        if self.guide is not None and self.goal is not None:
            # The path ahead, as far as one window reaches (the goal when it is that near).
            path = self.guide.ahead(largest_side(policy.resolution))
            goal = None
        return (self.state.x, self.state.y), goal, path

    def set_sensed_space(self, fans: Optional[Sequence[RayFan]]) -> None:
        """
        Take the free-space evidence of the last scans (None: no scan perception).

        The collision monitor then limits every command's speed so that its stop stays in
        that space (``monitor.sight``).
        """
        self.sensed = None if fans is None else tuple(fans)

    def _monitor_vetoes(self, states: FloatArray) -> bool:
        """Whether the collision monitor would stop an evasion along ``states`` (unseen space)."""
        return self.monitor.vetoes(states, self.sensed)

    def _follow_workspace(self) -> None:
        """Move the workspace with the vehicle, the goal and the global path (when it moves)."""
        ws = self.workspace_policy.update(*self._workspace_inputs())
        if ws is not None:
            self._use_workspace(ws)

    def _widen_workspace(self) -> bool:
        """Widen a moving window round a goal walled off inside it; False when it cannot."""
        ws = self.workspace_policy.widen(*self._workspace_inputs())
        if ws is None:
            return False
        self._use_workspace(ws)
        return True

    def _use_workspace(self, ws: Workspace) -> None:
        """Plan in ``ws`` from now on: a new route grid, the cached route dropped."""
        self.workspace = ws
        self.horizon = HorizonPolicy(self.vehicle, self._make_router(self.config))
        self._last_route = None
        self.stats.workspace_moves += 1

    # ------------------------------------------------------------------ inputs
    def needs_rebuild(self, config: PlannerConfig) -> bool:
        """Whether applying ``config`` needs a new NLP (see :meth:`prepare`)."""
        return config.rebuild_key() != self.config.rebuild_key()

    def prepare(self, config: PlannerConfig) -> UGVTrajectoryOptimizer:
        """Build the NLP ``config`` needs; pure, so it can run in another thread."""
        config.validate()
        check_planner_setup(config, self.vehicle, self.workspace)
        return build_optimizer(self.vehicle, config)

    def effective_config(self) -> PlannerConfig:
        """Return the settings in use: the NLP's from the optimizer, the tracker's from it."""
        return replace(self.config, problem=self.optimizer.config, tracker=self.tracker.config)

    def reset(self) -> None:
        """Forget the goal, the plans and every obstacle (a restart)."""
        self.clear_goal()
        self.tracker.reset()
        self._raw = ()
        if self.sensed is not None:
            self.sensed = ()  # still a scanning vehicle, that has seen nothing since
        self.state = None
        self._take_snapshot(self.snapshot.t)

    def reconfigure(
        self, config: PlannerConfig, prepared: Optional[UGVTrajectoryOptimizer] = None
    ) -> None:
        """
        Apply new settings; every field takes effect.

        A change of a ``rebuild`` field needs a new NLP: pass one built beforehand with
        :meth:`prepare` (the ROS node builds it in a background thread while this planner keeps
        planning), or it is built here.
        """
        optimizer = prepared
        config.validate()
        policy = self._make_workspace_policy(config, self.workspace_policy.box)
        policy.set_map_extent(self.workspace_policy.map_extent)
        policy.current = self._workspace_for(policy)
        check_planner_setup(config, self.vehicle, policy.current)
        rebuild = self.needs_rebuild(config)
        self.config = config
        self.workspace_policy = policy
        self.workspace = policy.current
        self.tracker.config = config.tracker
        self.tracker.auto_first_sight = first_sight_range(config, self.vehicle)
        self.monitor.config = config.monitor
        self.horizon = HorizonPolicy(self.vehicle, self._make_router(config))
        if rebuild:
            self.optimizer = optimizer or build_optimizer(self.vehicle, config)
            self.last_solution = None
        else:
            # Every problem setting that does not shape the NLP is read at solve time.
            self.optimizer.config = config.problem_config()

    def _workspace_for(self, policy: WorkspacePolicy) -> Workspace:
        """Return the workspace ``policy`` gives now (its current one before any state)."""
        if self.state is None:
            return policy.current
        return policy.propose(*self._workspace_inputs(policy))

    def set_goal(self, goal: Goal, now: float) -> None:
        """
        Set or change the goal; the next :meth:`update` replans at once.

        A global path that does not end at the new goal is dropped (:meth:`set_route`).
        """
        values = (goal.x, goal.y, goal.yaw, goal.v, goal.omega)
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"goal must be finite, got {goal}")
        guide = self.guide
        if guide is not None and float(np.hypot(*(guide.points[-1] - (goal.x, goal.y)))) > 1e-3:
            self.guide = None
        self.goal = goal
        self._goal_changed = True
        self._reached = False
        self.last_solution = None
        self.workspace_policy.reset_margin()

    def set_route(self, points: Optional[FloatArray]) -> None:
        """
        Follow a global path to the goal (:mod:`~ugv_ps_planner.planning.guide`); None clears it.

        The path is route guidance: the horizon's targets, the corridor and the initial guess
        follow it, blocked stretches are bypassed locally, progress is measured along it. It
        ends at the goal (set the goal first; the goal is appended when the path stops short).

        Raises
        ------
        ValueError
            For a non-finite point, or without a goal.

        """
        if points is None or not len(points):
            self.guide = None
            return
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        if not np.all(np.isfinite(pts)):
            raise ValueError("global path: every point must be finite")
        if self.goal is None:
            raise ValueError("global path: set the goal first")
        if self.guide is not None and self.guide.source.shape == pts.shape and np.array_equal(
                self.guide.source, pts):
            return  # the same path sent again (a planner server republishing): keep progress
        guide = GuidePath.to_goal(pts, (self.goal.x, self.goal.y))
        if self.state is not None:
            # A new path: progress starts where the vehicle is along it (anywhere on it).
            guide.start_at(np.array([self.state.x, self.state.y]))
        self.guide = guide
        self._goal_changed = True

    def clear_goal(self) -> None:
        """Forget the goal and the plan: the command becomes zero."""
        self.goal = None
        self._set_plans(None, None)
        self.last_solution = None
        self._reached = False

    def forget(self, ident: str) -> None:
        """Forget one obstacle track (and its duplicate twins), e.g. on a DELETE marker."""
        self.tracker.remove(ident)
        self._raw = tuple(o for o in self._raw if getattr(o, "ident", "") != ident)

    def forget_all(self) -> None:
        """Forget every obstacle track (a DELETEALL marker)."""
        self.tracker.reset()

    @property
    def goal_reached(self) -> bool:
        """
        Return True while parked at the goal.

        "Reached" latches inside the goal tolerances at rest and holds until a new goal. It is
        not reported while the vehicle is more than ``REACHED_HYSTERESIS`` times the tolerances
        off the goal, even while the evasion that moved it is still under way: whoever ends a
        mission on it must not end it metres away.
        """
        return self._reached and not self._displaced()

    def _displaced(self) -> bool:
        """Whether the vehicle is off the goal by more than the un-latching hysteresis."""
        if self.goal is None or self.state is None:
            return False
        return not self._at_goal(self.state, REACHED_HYSTERESIS)

    def observe(self, observations: Sequence[ObstacleObservation], now: float) -> List[str]:
        """
        Ingest obstacle observations without a state estimate (e.g. while odometry is stale).

        Returns the identities of new tracks; the snapshot is renewed.
        """
        created = self._ingest(observations, now)
        self._take_snapshot(now)
        return created

    def _ingest(self, observations: Sequence[ObstacleObservation], now: float) -> List[str]:
        """Feed valid observations within the sensing range to the tracker; new identities."""
        origin = (self.state.x, self.state.y) if self.state is not None else None
        seen = [o for o in observations if o.is_valid()]
        if math.isfinite(self.config.sensing_range) and origin is not None:
            seen = in_sensing_range(seen, origin[0], origin[1], self.config.sensing_range)
        created = self.tracker.update(seen, now, origin)
        self._predicted = (math.nan, [])
        # Frozen for the command path (another thread in the node): one tuple assignment.
        self._raw = tuple(self.tracker.raw())
        return created

    def update(
        self, state: StateEstimate, observations: Sequence[ObstacleObservation], now: float
    ) -> None:
        """
        Ingest the latest estimate and observations; replan when due or on an event.

        An estimate is ignored (and counted in :attr:`rejected_states`) when it is non-finite,
        stamped more than ``MAX_STATE_AGE`` seconds from ``now``, older than the last one, or
        faster than the vehicle can be (``state_limit_factor``). Observations are still
        ingested. A vehicle without a goal, or parked at it, is still protected: if standing
        still would be run into, it evades.
        """
        self._update_wall = time.perf_counter()  # where this update's computing began
        if not self._update_times or now > self._update_times[-1]:
            self._update_times.append(now)
        self._speed_cap = math.inf
        reason = self._state_fault(state, now)
        if reason:
            self.rejected_states[reason] = self.rejected_states.get(reason, 0) + 1
        else:
            self.state = state
        created = self._ingest(observations, now)
        self._activate_pending(now)
        if self.state is None or reason:
            self._take_snapshot(now)
            return
        self._follow_workspace()
        if self.goal is not None:
            self._update_reached(state)
        if self.goal is None or self._reached:
            self._protect_parked(now)
        else:
            why = self._replan_reason(now, created)
            if why:
                self._replan(now, why)
            self._guard_standing(now)
        self._take_snapshot(now)

    def _guard_standing(self, now: float) -> None:
        """
        Cap the speed so that a stop begun at the next update keeps clear of standing movers.

        A person who stopped is held still by the prediction, so no plan accounts for them
        setting off. At every update, while an optimal plan drives the vehicle, a straight
        stop begun when the next update could begin it (the longest recent gap between
        updates, :meth:`_update_gap`, plus ``command_latency``) is checked until the
        vehicle stands against what every standing mover can reach
        (:meth:`~ugv_ps_planner.obstacles.tracking.ObstacleTracker.standing_movers`), and so
        is the plan until then. When that could be run into while the vehicle still moves,
        the command's speed is capped (:meth:`command`, counted in ``standing_slowdowns``)
        at the largest of ``GUARD_FRACTIONS`` of the speed from which, slowing toward it
        until the next update and then stopping, the vehicle would stand before they could
        reach it (zero: slow to a stop); contact after that is something walking into a
        stopped vehicle. When even a stop begun now could be run into (already close, e.g.
        crawling past someone in a doorway), braking buys no passive safety and the guard
        leaves the plan be (the plan and the fallback keep the margin to the prediction).
        """
        assert self.state is not None
        commit = self._update_gap() + self.config.command_latency
        pending = self.pending
        # What drives the vehicle until the next update: the active plan, or the pending one
        # if it takes over before then.
        driver = pending if pending is not None and pending.t0 <= now + commit else self.plan
        if driver is None or driver.kind != "optimal" or abs(self.state.v) < MOVING_SPEED:
            return
        movers = self.tracker.standing_movers(now)
        if not movers:
            return
        x_now = (dead_reckon(self.state, driver, now, self.vehicle, 2 * MAX_STATE_AGE)
                 if self.state.t < now else self.state.vector())
        x_later = dead_reckon(self.state, driver, now + commit, self.vehicle, 2 * MAX_STATE_AGE)
        between = np.linspace(0.0, commit, 4)
        window = surface_clearance(driver.states(now + between), between, movers,
                                   self.vehicle.radius, inflated=True)
        later = moving_stop_clearance(x_later, commit, self.vehicle, movers)
        if min(float(window.min()), later) >= 0.0:
            return
        if moving_stop_clearance(x_now, 0.0, self.vehicle, movers) < 0.0:
            return  # too close already: a stop now cannot keep clear of them either
        speed = max(abs(float(x_now[V])), abs(float(x_later[V])))
        for fraction in GUARD_FRACTIONS:
            cap = fraction * speed
            if self._slowed_stop_clear(x_now, cap, fraction, commit, movers):
                break
        self._speed_cap = cap

    def _slowed_stop_clear(self, x_now: FloatArray, cap: float, fraction: float,
                           commit: float, movers: Sequence[CircleObstacle]) -> bool:
        """Whether slowing toward ``cap`` until ``commit``, then stopping, keeps clear."""
        x = np.asarray(x_now, dtype=float)
        v_cmd = math.copysign(cap, float(x[V]))
        w_cmd = float(x[OMEGA]) * fraction
        states, times = [x], [0.0]
        steps = max(int(math.ceil(commit / RECKONING_STEP)), 1)
        for k in range(steps):
            x = step_toward(x, v_cmd, w_cmd, commit / steps, self.vehicle)
            states.append(x)
            times.append(commit * (k + 1) / steps)
        window = surface_clearance(np.array(states), np.array(times), movers,
                                   self.vehicle.radius, inflated=True)
        return (float(window.min()) >= 0.0
                and moving_stop_clearance(x, commit, self.vehicle, movers) >= 0.0)

    def _update_gap(self) -> float:
        """
        Return the longest of the recent gaps between :meth:`update` calls, s.

        Measured on the planner's clock, so a solve that holds the planning thread (the ROS
        node, wall clock) counts in the gap after it. ``2 DEFAULT_LEAD`` until two updates
        have been seen; at most ``MAX_UPDATE_GAP``.
        """
        times = self._update_times
        if len(times) < 2:
            return 2.0 * DEFAULT_LEAD
        return float(min(np.max(np.diff(np.asarray(times))), MAX_UPDATE_GAP))

    def _state_fault(self, state: StateEstimate, now: float) -> str:
        """Why a state estimate cannot be used, or an empty string."""
        if not state.is_finite():
            return "non_finite"
        if abs(now - state.t) > MAX_STATE_AGE:
            return "stale_or_future"
        if self.state is not None and state.t < self.state.t:
            return "backwards"
        if not self.vehicle.plausible(state.v, state.omega, self.config.state_limit_factor):
            return "implausible"
        return ""

    def hold(self, now: float, reason: str) -> None:
        """
        Stop along a verified manoeuvre because an input is faulted (stale or bad odometry).

        The vehicle is dead-reckoned from the last good estimate through the commands of the
        plan in use, and the safest stop from there is started: the straight brake, or an
        evasion when the brake would be run into or end in an obstacle (:func:`brake_plan`).
        A stop already under way is kept. Without any estimate the command is zero.
        """
        current = self.pending or self.plan
        if current is not None and current.is_fallback:
            return
        self.last_solution = None
        if self.state is None:
            self._set_plans(None, None)
            return
        plan = brake_plan(
            self._predict_start(now),
            now,
            self.vehicle,
            self._predict_now(now),
            margin=self.config.problem.margin,
            workspace=self.workspace,
            vetoed=self._monitor_vetoes,
        )
        self._set_plans(plan, None)
        self.stats.count_reason(f"hold_{reason}")
        self.stats.brakes += 1
        if plan.kind == "evade":
            self.stats.evasions += 1
        self._take_snapshot(now)

    # ------------------------------------------------------------------ outputs
    def command_lead(self, now: float) -> float:
        """
        Return the command's further lead: ``feedforward_lead``, or half the control period.

        Automatic (``feedforward_lead`` None): half the median interval between the last
        ``LEAD_WINDOW`` calls of :meth:`command` (each command holds for one period), capped at
        ``MAX_AUTO_LEAD``; ``DEFAULT_LEAD`` until two calls have been seen.
        """
        times = self._command_times
        if not times or now > times[-1]:
            times.append(now)  # (a repeated call at the same instant is not a period)
        if self.config.feedforward_lead is not None:
            return float(self.config.feedforward_lead)
        if len(times) < 2:
            return DEFAULT_LEAD
        period = float(np.median(np.diff(np.asarray(times))))
        return float(np.clip(0.5 * period, 0.0, MAX_AUTO_LEAD))

    def command_hold(self) -> float:
        """
        Return how long a command may act before the next one, s (the monitor's hold).

        The longest of the last ``LEAD_WINDOW`` intervals between :meth:`command` calls (a
        loaded computer stretches some), capped at ``MAX_HOLD``; zero until two calls.
        """
        times = self._command_times
        if len(times) < 2:
            return 0.0
        return float(min(np.max(np.diff(np.asarray(times))), MAX_HOLD))

    def command(self, state: Optional[StateEstimate], now: float) -> Tuple[float, float]:
        """
        Return the ``(v, omega)`` command at ``now``: plan feed-forward + tracking feedback.

        Zero without a plan; feed-forward only without a usable ``state`` (e.g. stale
        odometry during :meth:`hold`). A stop (kind ``brake``) never commands more speed or yaw
        rate than the last command did, whatever the estimate says.
        """
        lead = self.command_lead(now)  # every call counts towards the measured period
        plan = self._activate_pending(now)
        if plan is None:
            self._last_command = (0.0, 0.0)
            return 0.0, 0.0
        # Lead the reference by the actuation delay, so the base arrives where the plan is.
        ref = plan.state(now + self.config.command_latency + lead)
        if plan.is_fallback or state is None or not state.is_finite():
            v, w = float(ref[V]), float(ref[OMEGA])
        else:
            v, w = self._track(ref, state)
        veh = self.vehicle
        v = float(np.clip(v, veh.speed_min, veh.v_max))
        w = float(np.clip(w, -veh.omega_max, veh.omega_max))
        cap = self._speed_cap
        if plan.kind == "optimal" and abs(v) > cap:
            # The stop guard's cap (standing people nearby): slow along the same curve.
            scale = cap / abs(v)
            v, w = v * scale, w * scale
            self.stats.standing_slowdowns += 1
        if plan.kind == "brake":
            v = _no_faster(v, self._last_command[0])
            w = _no_faster(w, self._last_command[1])
        if not (math.isfinite(v) and math.isfinite(w)):
            v, w = 0.0, 0.0
        raw, sensed = self._raw, self.sensed
        if (raw or sensed is not None) and state is not None and state.is_finite():
            v, w = self.monitor.check(
                state.vector(), (v, w), raw, sensed,
                previous=self._last_command, latency=self.config.command_latency,
                hold=self.command_hold(),
            )
        self._last_command = (v, w)
        return v, w

    def plan_samples(self, now: float, count: int = 40) -> Optional[FloatArray]:
        """Return the active plan from ``now`` as rows ``(t, x, y, yaw, v, omega)``, or None."""
        plan = self._activate_pending(now)
        if plan is None:
            return None
        times, states = plan.samples(now, count)
        return np.column_stack([times, states])

    # ------------------------------------------------------------------ internals
    def _activate_pending(self, now: float) -> Optional[TimedPlan]:
        """
        Switch to the pending plan once its start time has come; return the active plan.

        The switch is under a lock because :meth:`command` may run in another thread than
        :meth:`update` (the ROS node's control callbacks and its planning thread).
        """
        with self._swap:
            pending = self.pending
            if pending is not None and now >= pending.t0 - 1e-9:
                self.plan = pending
                self.pending = None
            return self.plan

    def _set_plans(self, plan: Optional[TimedPlan], pending: Optional[TimedPlan]) -> None:
        """Replace the active and the pending plan together (see :meth:`_activate_pending`)."""
        self._kept = False
        with self._swap:
            self.plan = plan
            self.pending = pending

    def _predict_now(self, now: float) -> List[CircleObstacle]:
        """Every track predicted at ``now`` (inflated), computed once per clock value."""
        if self._predicted[0] != now:
            self._predicted = (now, self.tracker.predict(now))
        return self._predicted[1]

    def _take_snapshot(self, now: float) -> None:
        """Publish what the planner knows now as one frozen object (see PlannerSnapshot)."""
        plan = self.pending or self.plan
        obstacles = self._predict_now(now)
        clearance = math.nan
        if plan is not None and obstacles:
            times, states = plan.samples(now, 50)
            clearance = float(
                surface_clearance(states, times - now, obstacles, self.vehicle.radius).min()
            )
        stats: Dict[str, object] = self.stats.metrics()
        last = self.last_result
        stats.update(
            solve_ms_last=self.stats.solve_times[-1] * 1e3 if self.stats.solve_times else math.nan,
            iterations=last.iterations if last is not None else 0,
            solver_status=last.status if last is not None else "none",
            last_usable=last.usable if last is not None else True,
        )
        self.snapshot = PlannerSnapshot(
            now,
            self.goal,
            self.goal_reached,
            plan,
            tuple(obstacles),
            clearance,
            self.tracker.counters.as_dict(),
            dict(self.rejected_states),
            stats,
            self.tracker.count,
            self.state.t if self.state is not None else math.nan,
            self._kept,
            *self._guide_status(),
            self.workspace,
            self.workspace_policy.mode,
        )

    def _guide_status(self) -> Tuple[float, float, float]:
        """Return ``(progress, deviation, length)`` along the global path (nan without one)."""
        guide = self.guide
        if guide is None:
            return math.nan, math.nan, math.nan
        if self.state is not None:
            guide.update_progress(np.array([self.state.x, self.state.y]))
        return guide.progress, guide.deviation, guide.length

    def _at_goal(self, state: StateEstimate, scale: float = 1.0) -> bool:
        """Goal tolerances (times ``scale``) on position and heading."""
        assert self.goal is not None
        cfg = self.config
        close = math.hypot(state.x - self.goal.x, state.y - self.goal.y) <= scale * (
            cfg.goal_tolerance
        )
        error = abs(float(wrap_angle(state.yaw - self.goal.yaw)))
        return close and error <= scale * cfg.yaw_tolerance

    def _update_reached(self, state: StateEstimate) -> None:
        """
        Latch "reached" inside the tolerances at rest; un-latch when pushed well off the goal.

        Passing through the tolerances at speed is not arriving: the plan goes on (and the
        vehicle comes back). A vehicle that reached the goal and was then moved off it (an
        evasion, a push) by more than ``REACHED_HYSTERESIS`` times the tolerances goes back.
        """
        cfg = self.config
        if not self._reached:
            at_rest = abs(state.v) <= cfg.rest_speed and abs(state.omega) <= cfg.rest_yaw_rate
            if self._at_goal(state) and at_rest:
                self._reached = True
                self._set_plans(None, None)
                self.last_solution = None
        elif self._displaced() and not self._plan_is_fallback():
            self._reached = False
            self.stats.count_reason("left_goal")

    def _plan_is_fallback(self) -> bool:
        """Whether a stop or an evasion is in progress."""
        current = self.pending or self.plan
        return current is not None and current.is_fallback

    def _protect_parked(self, now: float) -> None:
        """
        Keep a stopped vehicle (no goal, or at the goal) from being run into.

        While it stands still (no manoeuvre in progress), standing for ``FALLBACK_LOOKAHEAD``
        seconds is checked against the predicted obstacles; when that would come within the
        margin, the fallback manoeuvre is started (an evasion when it beats staying put).
        """
        assert self.state is not None
        current = self.pending or self.plan
        if current is not None and now < current.t_end:
            return
        if current is not None:
            self._set_plans(None, None)
        obstacles = self._predict_now(now)
        if not obstacles:
            return
        x = self.state.vector()
        clearance = standing_clearance(x, obstacles, self.vehicle.radius, FALLBACK_LOOKAHEAD)
        if clearance >= self.config.problem.margin:
            return
        plan = brake_plan(
            x,
            now,
            self.vehicle,
            obstacles,
            margin=self.config.problem.margin,
            workspace=self.workspace,
            vetoed=self._monitor_vetoes,
        )
        if plan.kind == "evade":
            self.stats.count_reason("parked_threat")
            self.stats.evasions += 1
            self._set_plans(plan, None)

    def _replan_reason(self, now: float, created: List[str]) -> str:
        """Why a replan is due now, or an empty string (none while the last one computes)."""
        if self._busy[0] <= now < self._busy[1] - 1e-9:
            # The computer is still on the last replan (its modelled or emulated time: with
            # timing: wall and no slowdown this never holds, as the solve itself took it).
            return ""
        if self._goal_changed:
            return "goal"
        current = self.pending or self.plan
        if current is None:
            return "no_plan"
        # A pending plan was computed from a recent estimate and takes over at its start time
        # (a solve budget ahead). Replacing it before then, cycle after cycle, would keep it
        # from ever taking over: while it waits, only its own predicted collision replans.
        waiting = self.pending is not None
        if created and not waiting:
            return "new_obstacle"
        if self.tracker.maneuvered and not waiting:
            return "maneuver"  # an observation left its predicted set: the plan is stale
        if current.kind == "optimal":
            hit = self._first_collision(current, now)
            speed = abs(self.state.v) if self.state is not None else 0.0
            urgent = speed / self.vehicle.accel_max + URGENT_LOOKAHEAD + self.config.budget()
            if hit - now <= urgent:
                return "predicted_collision"
            if waiting:
                return ""
            if math.isfinite(hit) and now - self.last_replan >= self.config.replan_period:
                return "periodic"
        if waiting:
            return ""
        active = self.plan
        if active is not None and self.state is not None and active.kind == "optimal":
            ref = active.state(now)
            if (
                math.hypot(ref[0] - self.state.x, ref[1] - self.state.y)
                > self.config.deviation_threshold
            ):
                return "deviation"
        if now >= current.t_end:
            return "plan_end"
        if now - self.last_replan >= self.config.replan_period:
            remaining = current.t_end - now
            if (
                current.is_fallback
                or current.mode == "horizon"
                or remaining > self.config.final_approach
            ):
                return "periodic"
        return ""

    def _slips(self, attempt: TimedPlan, now: float) -> bool:
        """
        Whether ``attempt`` would arrive at the goal ``ARRIVAL_SLIP`` later than the plan in use.

        Only a free-final-time plan to the same goal that is still collision-free under the
        current prediction is kept over a later-arriving new one.
        """
        current = self.pending or self.plan
        if (
            current is None
            or current.kind != "optimal"
            or current.mode != "goal"
            or attempt.mode != "goal"
            or now >= current.t_end
        ):
            return False
        if attempt.t_end <= current.t_end + ARRIVAL_SLIP:
            return False
        return not self._plan_collides(current, now)

    def _plan_collides(
        self, plan: TimedPlan, now: float, obstacles: Optional[List[CircleObstacle]] = None
    ) -> bool:
        """Whether ``plan`` from ``now`` on hits a predicted (inflated) obstacle."""
        return math.isfinite(self._first_collision(plan, now, obstacles))

    def _first_collision(
        self, plan: TimedPlan, now: float, obstacles: Optional[List[Obstacle]] = None
    ) -> float:
        """Absolute time at which ``plan`` first touches a predicted obstacle, or inf."""
        if obstacles is None:
            obstacles = self._predict_now(now) if self.tracker.count else []
        return first_collision(plan, now, obstacles, self.vehicle.radius)

    def _predict_start(self, t_apply: float) -> FloatArray:
        """Propagate the latest estimate to ``t_apply`` through the commands the plan issues."""
        assert self.state is not None
        plan = self.pending or self.plan
        return dead_reckon(self.state, plan, t_apply, self.vehicle, 2 * MAX_STATE_AGE)

    def _replan(self, now: float, reason: str) -> None:
        """One replan: predict, select, solve warm (or cold), verify, fall back if needed."""
        assert self.goal is not None and self.state is not None
        wall = time.perf_counter()
        cfg = self.config
        self.stats.replans += 1
        self.stats.count_reason(reason)
        t_apply = now + cfg.budget() + cfg.command_latency
        x0 = self._predict_start(t_apply)
        if self.last_solution is not None:
            # Estimates wrap at +-pi, plans do not: keep the heading continuous with the plan.
            x0[YAW] = unwrap_near(x0[YAW], float(self.last_solution.state(t_apply)[YAW]))
        predicted = self.tracker.predict(t_apply)
        statics = [o for o in predicted if not o.moving]
        route = self.horizon.route(x0, self.goal, statics, self.guide)
        while route is None and self._widen_workspace():
            # Walled off inside a moving window: the way round may lie beyond its margin.
            route = self.horizon.route(x0, self.goal, statics, self.guide)
        self._last_route = route
        expected = ExpectedPath(
            self.pending or self.plan, t_apply, x0, self.goal, route, self.vehicle.v_max
        )
        wanted = self.horizon.wants_corridor(cfg, predicted)
        mode, horizon, target = self.horizon.choose(
            cfg, self.goal, x0, predicted, route, expected, wanted
        )
        span = horizon or cfg.max_free_time
        corridor = None
        if wanted:
            corridor = self.horizon.corridor(cfg, x0, self.goal, route, statics, span)
        else:
            self.horizon.forget_corridor()
        # Without a sound corridor this time, the most relevant obstacles take the slots; point
        # sets have none (the plans then fail verification against them: the vehicle stops).
        obstacles = self.horizon.select(cfg, predicted, expected, span,
                                        corridor is not None or has_point_sets(statics))
        obstacles = soften(obstacles, x0, self.vehicle.radius + cfg.problem.margin)
        structure = statics if corridor is not None else []
        warm = self.last_solution
        if warm is None and corridor is not None:
            # With a corridor, a failed solve continues from the plan being executed (kept or
            # cut at its safe stop): it already lies in the corridor's regions, which a cold
            # guess along the route need not (measured in the README's perception section).
            current = self.pending or self.plan
            if current is not None and current.kind == "optimal":
                warm = current
        use_warm = (
            warm is not None
            and warm.mode == mode
            and not self._goal_changed
            and warm.solution is not None
        )
        try:
            solution = self._solve(
                x0, obstacles, mode, horizon, target, route, warm if use_warm else None, t_apply,
                corridor, structure,
            )
        except (ValueError, ArithmeticError, RuntimeError) as exc:
            # A solve must never take the planner down: count it as a failure and fall back.
            self._goal_changed = False
            self.last_replan = now
            self.last_solution = None
            self.stats.count_failure(f"error: {type(exc).__name__}: {exc}"[:120])
            self._fallback(now, t_apply)
            self.stats.solve_times.append(cfg.compute_time(time.perf_counter() - wall, 0))
            self.stats.solver_times.append(0.0)
            self._busy = (now, now + self.stats.solve_times[-1])
            return
        spent = solution.iterations
        if (
            not solution.usable
            and use_warm
            and cfg.compute_time(time.perf_counter() - wall, solution.iterations)
            < 0.3 * cfg.budget()
        ):
            try:
                solution = self._solve(
                    x0, obstacles, mode, horizon, target, route, None, t_apply, corridor,
                    structure,
                )
            except (ValueError, ArithmeticError, RuntimeError):
                pass
            else:
                spent += solution.iterations
        self.last_result = solution
        self._goal_changed = False
        self.last_replan = now
        attempt = optimal_plan(solution, t_apply, mode)
        status = solution.status
        usable = solution.usable
        if (
            usable
            and len(obstacles) < len(predicted)
            and self._plan_collides(attempt, t_apply, predicted)
        ):
            usable, status = False, "collides_with_unselected"
        # Ready when the whole update is done: ingesting a large obstacle array before the
        # solve counts as well (``timing: iterations`` charges the iterations only).
        ready = now + cfg.compute_time(time.perf_counter() - self._update_wall, spent)
        if usable and self._arrives_off_course(attempt, t_apply, ready):
            # The solve outlasted its budget: the plan starts from where the vehicle was to be
            # at t_apply, while the plan being executed has since taken it elsewhere. Adopted,
            # its reference would jump by more than the margin its clearance keeps for tracking
            # error (measured under load with a goal jumping at 10 Hz: plans 0.4-0.6 s late
            # and 0.4-1.0 m off, and a run ending in contact). The vehicle stays on the plan it
            # is on, which is still verified, and the next cycle replans from where it is.
            usable, status = False, "late_off_course"
            self.stats.late_off_course += 1
        if usable and reason == "periodic" and self._slips(attempt, now):
            # Keep the plan being tracked: it is still collision-free, and the new one would
            # arrive much later (a small tracking lag near the end of a minimum-time plan at
            # the limits makes the exact terminal state unreachable on time, and the re-solve
            # answers with a loop). Warm starts go on from the kept plan.
            self.stats.kept_plans += 1
        elif usable:
            self._rest_failures = 0
            attempt = self._continue_safely(attempt, t_apply) or attempt
            with self._swap:
                self.pending = attempt
            self.last_solution = attempt
            self._kept = False
        else:
            self.stats.count_failure(status)
            # The next solve starts cold. Continuing from an iterate stopped by the time budget
            # was measured worse: on 39 random scenarios it gave 4x the budget overruns (165 vs
            # 41) and a longer total time to goal, because a stuck iterate tends to stay stuck.
            # (Warm-starting from the plan still being executed was worse still: 273.)
            self.last_solution = None
            self._fallback(now, t_apply)
        elapsed = cfg.compute_time(time.perf_counter() - wall, spent)
        self.stats.solve_times.append(elapsed)
        self.stats.solver_times.append(solution.solve_time)
        self._busy = (now, now + elapsed)
        if elapsed > cfg.budget():
            self.late_solves += 1

    def _arrives_off_course(self, attempt: TimedPlan, t_apply: float, ready: float) -> bool:
        """
        Whether a plan that is ready only after its start would take over away from the vehicle.

        Parameters
        ----------
        attempt : TimedPlan
            The new plan, starting at ``t_apply``.
        t_apply : float
            When it was to take over (``now + budget + command_latency``).
        ready : float
            When it is ready (the end of the update, measured or modelled).

        Returns
        -------
        bool
            True when its first command would take effect (``ready + command_latency``) after
            ``t_apply`` and, then, the vehicle (dead-reckoned through the plan it is executing)
            is more than ``problem.margin`` from the new plan's position: the clearance the
            plan keeps would not cover the jump.

        """
        latency = self.config.command_latency
        if ready + latency <= t_apply or self.state is None:
            return False
        at = ready + latency
        driver = self.pending or self.plan
        x_then = dead_reckon(self.state, driver, at, self.vehicle, 2 * MAX_STATE_AGE)
        ref = attempt.state(at)
        gap = math.hypot(float(ref[0] - x_then[0]), float(ref[1] - x_then[1]))
        return gap > self.config.problem.margin

    def _solve(
        self,
        x0: FloatArray,
        obstacles: List[CircleObstacle],
        mode: str,
        horizon: Optional[float],
        target: Optional[Tuple[float, float]],
        route: Optional[Route],
        warm: Optional[TimedPlan],
        t_apply: float,
        corridor: Optional[Corridor] = None,
        structure: Sequence[Obstacle] = (),
    ) -> UGVSolution:
        """Call the optimiser (warm when ``warm`` is given; static structure via ``corridor``)."""
        assert self.goal is not None
        return self.optimizer.solve(
            x0,
            self.goal,
            obstacles,
            self.workspace,
            warm=warm.solution if warm is not None else None,
            shift=(t_apply - warm.t0) if warm is not None else 0.0,
            horizon=horizon,
            target=target,
            w_terminal=self.config.w_terminal,
            route=(self.horizon.corridor_route(corridor, x0) if corridor is not None
                   else self.horizon.guess_route(self.goal, x0, route)),
            corridor=corridor,
            statics=structure,
            free_heading=math.isinf(self.config.yaw_tolerance),
        )

    def _fallback(self, now: float, t_apply: float) -> None:
        """
        Keep the old plan while it is safe for long enough, else brake now.

        The old plan is kept if it is collision-free under the new prediction, or if its first
        predicted contact is further away than a stop takes plus ``BRAKE_RESERVE`` seconds: the
        next cycle's solve (continuing from this one's iterate) then has time to find a way
        round, instead of an emergency stop for an obstacle that is still far off.
        """
        self.stats.fallbacks += 1
        current = self.pending or self.plan
        assert self.state is not None
        if current is not None and current.kind == "optimal" and now < current.t_end:
            hit = self._first_collision(current, now)
            stop_time = abs(self.state.v) / self.vehicle.accel_max
            kept = self._continue_safely(current, now, hit)
            reserve = stop_time + BRAKE_RESERVE + self.config.budget()
            if kept is not None and (math.isinf(hit) or hit - now > reserve):
                if kept is not current:
                    with self._swap:
                        if current is self.pending:
                            self.pending = kept
                        else:
                            self.plan = kept
                self._kept = True
                return
        x_now = self._predict_start(now) if self.state.t < now else self.state.vector()
        plan = brake_plan(
            x_now,
            now,
            self.vehicle,
            self._predict_now(now),
            margin=self.config.problem.margin,
            workspace=self.workspace,
            vetoed=self._monitor_vetoes,
        )
        plan = self._recovery_turn(plan, x_now, now)
        self._set_plans(plan, None)
        if plan.kind == "turn":
            self.stats.recovery_turns += 1
            return
        self.stats.brakes += 1
        if plan.kind == "evade":
            self.stats.evasions += 1

    def _recovery_turn(self, brake: TimedPlan, x_now: FloatArray, now: float) -> TimedPlan:
        """
        Return a turn in place to face the route instead of ``brake`` when solves keep failing.

        At rest, after ``RECOVER_AFTER`` failed solves in a row, with the route's direction
        (``RECOVER_AHEAD`` metres along it) more than ``RECOVER_ANGLE`` off the heading: a
        vehicle stuck pointing away from its way (it went round a post on the other side)
        gives the NLP a hard cold start at every replan; facing the way, the next solve is an
        easy one. The turn is taken when it keeps at least the clearance of standing still
        (:func:`turn_plan`); otherwise the brake stays.
        """
        route = self._last_route
        at_rest = abs(float(x_now[V])) < RECOVER_SPEED
        self._rest_failures = self._rest_failures + 1 if at_rest else 0
        if self._rest_failures < RECOVER_AFTER or route is None or route.length < 0.5:
            return brake
        aim = route.point_at(min(RECOVER_AHEAD, route.length))
        heading = math.atan2(aim[1] - x_now[1], aim[0] - x_now[0])
        if abs(math.remainder(heading - float(x_now[YAW]), 2.0 * math.pi)) < RECOVER_ANGLE:
            return brake
        turn = turn_plan(x_now, now, heading, self.vehicle, self._predict_now(now),
                         workspace=self.workspace)
        floor = min(self.config.problem.margin, brake.clearance)
        return turn if turn.clearance >= floor - 1e-9 else brake

    def _continue_safely(
        self, plan: TimedPlan, now: float, hit: Optional[float] = None
    ) -> Optional[TimedPlan]:
        """
        Return ``plan`` cut at its last safe stopping point (see :func:`safe_continuation`).

        Counted in ``safe_stops`` when it is cut. None when no point of it is a safe stop.
        """
        obstacles = self._predict_now(now) if self.tracker.count else []
        if hit is None:
            hit = self._first_collision(plan, now, obstacles)
        kept = safe_continuation(
            plan, now, self.vehicle, obstacles, self.config.problem.margin, hit, self.workspace
        )
        if kept is not None and kept is not plan:
            self.stats.safe_stops += 1
        return kept

    def _track(self, ref: FloatArray, state: StateEstimate) -> Tuple[float, float]:
        """Feedback on the tracking error (:mod:`~ugv_ps_planner.planning.tracking_law`)."""
        cfg = self.config
        d = self.vehicle.offset_d
        yaw, v, omega = float(ref[YAW]), float(ref[V]), float(ref[OMEGA])
        if d > 1e-3:
            velocity = np.array(
                [v * math.cos(yaw) - d * omega * math.sin(yaw),
                 v * math.sin(yaw) + d * omega * math.cos(yaw)]
            )
            return offset_point(state, ref[:2], velocity, cfg.k_along, d)
        gains = TrackingGains(cfg.k_along, cfg.track_gain, cfg.track_bandwidth, cfg.track_damping)
        return kanayama(state, (float(ref[0]), float(ref[1])), yaw, v, omega, gains)
