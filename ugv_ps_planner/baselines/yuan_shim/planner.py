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
The Yuan-Shim replanner: its settings (:class:`YuanShimConfig`) and :class:`YuanShimPlanner`.

The planner keeps a :class:`~.polynomials.PolynomialPlan` to the goal and, at sampling times,
keeps it, recomputes it (nominal quintics on a grid of horizons, free coefficients from
:func:`~.admissible.choose_free`) or brakes; between them it tracks the plan with the shared
tracking law (:mod:`ugv_ps_planner.planning.tracking_law`) on the flat feed-forward, or turns in
place. See :mod:`ugv_ps_planner.baselines.yuan_shim` for the method and its adaptation.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
import math
import time
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .admissible import choose_free, clearance_gaps, obstacle_geometry
from .polynomials import bump_coefficients, PolynomialPlan, quintic_coefficients
from .tracking import fixed_bandwidth_gains, reference_velocity, tracking_command
from ..base import BaselinePlanner
from ...core.angles import wrap_angle
from ...core.datatypes import FloatArray, ObstacleObservation, StateEstimate, Workspace
from ...core.validation import check_integer, check_number
from ...models.vehicle import VehicleParams
from ...obstacles.circle import CircleObstacle
from ...obstacles.tracking import TrackerConfig
from ...planning.tracking_law import offset_point

#: A kept plan may dip this far (m) below the required distance between the samples it was
#: chosen on (the samples of later checks fall elsewhere; the margin covers it).
_KEEP_SLACK = 0.01


# --------------------------------------------------------------------------- configuration
@dataclass
class YuanShimConfig:
    """
    Settings of :class:`YuanShimPlanner`.

    Attributes
    ----------
    replan_period : float
        Sampling period ``T_s`` of the re-selection, s (the paper used 1 s).
    margin : float
        Clearance kept beyond touching, m: ``R_i = vehicle radius + obstacle radius + margin``.
    goal_tolerance : float
        Position tolerance of the goal, m.
    yaw_tolerance : float
        Heading tolerance of the goal, rad.
    approach_speed : float
        Speed of the plan at the goal along the goal yaw, m/s (0: arrive at rest, then turn in
        place).
    limit_fraction : float
        Fraction of ``v_max``, ``accel_max`` and ``omega_max`` a plan may use (headroom for the
        tracking feedback), in (0, 1].
    horizon_min : float
        Shortest planning horizon ``T - t_k``, s.
    horizon_max : float
        Longest planning horizon, s (the grid stops there).
    horizon_ratio : float
        Ratio ``r > 1`` of the geometric grid of horizons (the stretch factor).
    horizon_steps : int
        Number of grid horizons tried per replan before giving up.
    check_dt : float
        Time step of the collision and limit samples along the plan, s.
    select_dt : float
        Time step of the samples whose circles start the ``(a, b)`` search, s (violations at
        the ``check_dt`` samples are added as found).
    select_rounds : int
        Rounds of that constraint generation before the horizon is given up.
    max_check_samples : int
        Cap on those samples per plan; must cover ``horizon_max / check_dt`` (checked), so the
        step never exceeds ``check_dt``.
    max_deviation : float
        Largest admissible ``|(a, b)|``, i.e. deviation from the nominal path, m.
    growth_horizon : float
        The tracker's radius inflation (velocity uncertainty, see ``CircleObstacle.radius_at``)
        is applied up to this prediction time and held beyond it, s (0 ignores it). The default,
        one sampling period, covers what the estimate can drift before the plan is checked again
        against fresh estimates; longer values make every freshly seen obstacle (inflated until
        the tracker has settled) close gaps such as a corridor, and the planner brakes.
    min_obstacle_speed : float
        Tracked obstacles estimated slower than this are predicted standing still, m/s (the
        velocity noise of a standing obstacle, extrapolated over a long plan, would otherwise
        close narrow gaps).
    velocity_sigma : float
        ... or slower than this many standard deviations of their speed estimate.
    boundary_points : int
        Extra candidate points per circle in the ``(a, b)`` search (the exact candidates are
        always included).
    exact_circles : int
        Cap on the circles whose pairwise intersections are candidates (the ones that reach
        nearest the origin); the search is exact while no more circles can be active.
    tracking_error_replan : float
        Position error from the plan that triggers a replan, m.
    k_x : float
        Longitudinal tracking gain, 1/s.
    track_bandwidth : float
        Natural frequency of the lateral tracking loop, rad/s (keep it well below what
        ``alpha_max`` lets the yaw rate follow).
    track_damping : float
        Damping ratio of the lateral tracking loop.
    k_position : float
        Position gain of the feedback-linearised law used when the reference point is offset
        (``d > 0``), 1/s.
    rotate_threshold : float
        At rest, a goal bearing more than this off the heading is first turned to in place, rad.
    rotate_speed : float
        "At rest" means ``|v|`` below this, m/s.
    align_tolerance : float
        The in-place turn toward the goal stops within this heading error, rad.
    k_rotate : float
        Gain of the in-place turns, 1/s.
    tracker : TrackerConfig
        Settings of the obstacle tracker.

    """

    replan_period: float = 0.2
    margin: float = 0.1
    goal_tolerance: float = 0.3
    yaw_tolerance: float = 0.35
    approach_speed: float = 0.2
    limit_fraction: float = 0.9
    horizon_min: float = 1.0
    horizon_max: float = 60.0
    horizon_ratio: float = 1.15
    horizon_steps: int = 30
    check_dt: float = 0.1
    select_dt: float = 0.3
    select_rounds: int = 4
    max_check_samples: int = 600
    max_deviation: float = 10.0
    growth_horizon: float = 0.2
    min_obstacle_speed: float = 0.2
    velocity_sigma: float = 2.0
    boundary_points: int = 16
    exact_circles: int = 60
    tracking_error_replan: float = 0.4
    k_x: float = 1.0
    track_bandwidth: float = 1.0
    track_damping: float = 0.8
    k_position: float = 2.0
    rotate_threshold: float = 1.2
    rotate_speed: float = 0.15
    align_tolerance: float = 0.1
    k_rotate: float = 3.0
    tracker: TrackerConfig = field(default_factory=TrackerConfig)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first invalid field."""
        positive = (
            "replan_period",
            "goal_tolerance",
            "yaw_tolerance",
            "horizon_min",
            "horizon_max",
            "check_dt",
            "select_dt",
            "max_deviation",
            "tracking_error_replan",
            "k_x",
            "track_bandwidth",
            "track_damping",
            "k_position",
            "rotate_threshold",
            "align_tolerance",
            "k_rotate",
        )
        for name in positive:
            check_number(name, getattr(self, name), low=0.0, strict=True)
        for name in (
            "margin",
            "approach_speed",
            "growth_horizon",
            "min_obstacle_speed",
            "velocity_sigma",
            "rotate_speed",
        ):
            check_number(name, getattr(self, name), low=0.0)
        check_number("limit_fraction", self.limit_fraction, 0.0, 1.0, strict=True)
        check_number("horizon_ratio", self.horizon_ratio, low=1.0, strict=True)
        for name, low in (
            ("horizon_steps", 1),
            ("max_check_samples", 4),
            ("boundary_points", 0),
            ("exact_circles", 2),
            ("select_rounds", 1),
        ):
            check_integer(name, getattr(self, name), low)
        if self.horizon_max < self.horizon_min:
            raise ValueError(
                f"horizon_max: must be >= horizon_min ({self.horizon_min}), got "
                f"{self.horizon_max!r}"
            )
        if self.max_check_samples * self.check_dt < self.horizon_max:
            raise ValueError(
                "max_check_samples: must be >= horizon_max / check_dt = "
                f"{self.horizon_max / self.check_dt:.0f}, "
                f"got {self.max_check_samples!r}"
            )
        if not isinstance(self.tracker, TrackerConfig):
            raise ValueError(f"tracker: must be a TrackerConfig, got {self.tracker!r}")


# --------------------------------------------------------------------------- the planner
class YuanShimPlanner(BaselinePlanner[YuanShimConfig]):
    """
    Parametric polynomial replanner (Yuan & Shim 2013) implementing ``LocalPlanner``.

    Parameters
    ----------
    vehicle : VehicleParams, optional
        Vehicle geometry and limits (defaults: the seed's).
    config : YuanShimConfig, optional
        Planner settings.
    workspace : Workspace, optional
        Bounds the planned reference point must stay inside (``vehicle.radius`` from the edges);
        None: unbounded.
    goal_tolerance, yaw_tolerance : float, optional
        Override the goal tolerances of ``config``.

    Attributes
    ----------
    name : str
        ``"yuan_shim"``.
    mode : str
        ``idle``, ``track``, ``rotate`` (turning toward the goal), ``align`` (turning to the goal
        yaw), ``done``, or ``hold`` (braking for faulted inputs).
    stats : PlannerStats
        Replans (recomputations only; a kept plan is not counted), their wall times, failures
        (no admissible plan), fallbacks and brakes (each failed computation brakes).
    tracker : ObstacleTracker
        The velocity estimator fed by :meth:`update`.
    limit_violations : int
        Plans used although they exceed the limits.

    """

    name = "yuan_shim"
    active_mode = "track"

    def __init__(
        self,
        vehicle: Optional[VehicleParams] = None,
        config: Optional[YuanShimConfig] = None,
        workspace: Optional[Workspace] = None,
        goal_tolerance: Optional[float] = None,
        yaw_tolerance: Optional[float] = None,
    ) -> None:
        super().__init__(
            vehicle, config or YuanShimConfig(), workspace, goal_tolerance, yaw_tolerance
        )
        self._plan: Optional[PolynomialPlan] = None
        self._arrival: Optional[float] = None
        self._last_sample = -math.inf
        self._braking = False
        #: Plans used although they exceed the limits (no horizon of the grid satisfied them).
        self.limit_violations = 0

    # ------------------------------------------------------------------ protocol
    @property
    def plan(self) -> Optional[PolynomialPlan]:
        """Return the current polynomial plan; None while turning in place, braking or idle."""
        return self._plan

    def update(
        self, state: StateEstimate, observations: Sequence[ObstacleObservation], now: float
    ) -> None:
        """Track the obstacles; at sampling times (or at once on a trigger) re-select the plan."""
        created = self._ingest(observations, now)
        if not state.is_finite():
            return
        self._resume()
        self._step(state, now, "new_obstacle" if created else None)

    def plan_samples(self, now: float, count: int = 40) -> Optional[FloatArray]:
        """Return the current plan from ``now`` to arrival as rows ``(t, x, y)``, or None."""
        if self._plan is None or self._goal is None or self._reached or count < 1:
            return None
        t_end = max(self._plan.t_end, now)
        times = np.linspace(now, t_end, count) if count > 1 else np.array([now])
        pos = self._plan.evaluate(times)[0]
        return np.column_stack([times, pos])

    def _drop_plan(self) -> None:
        """Forget the plan and its arrival time."""
        self._plan = None
        self._arrival = None

    def _control(self, state: StateEstimate, now: float) -> Tuple[float, float]:
        """Return the plan feed-forward + tracking feedback, an in-place turn or a brake."""
        if self._pending is not None:
            self._step(state, now, None)
        if self._reached or self._check_reached(state, now):
            return 0.0, 0.0
        assert self._goal is not None
        cfg, veh = self.config, self.vehicle
        if self._mode == "align":
            return self._clip(*self._turn_in_place(self._goal.yaw, state))
        if self._mode == "rotate":
            return self._clip(*self._turn_in_place(self._bearing(state), state))
        if self._plan is None:
            return self._brake(state)
        pos, vel, acc = (arr[0] for arr in self._plan.evaluate(now))
        if now >= self._plan.t_end:
            vel, acc = vel.copy(), np.zeros(2)
        if veh.offset_d > 0.0:
            v, w = offset_point(state, pos, vel, cfg.k_position, veh.offset_d)
        else:
            gains = fixed_bandwidth_gains(cfg.k_x, cfg.track_bandwidth, cfg.track_damping)
            v, w = tracking_command(state, pos, vel, acc, gains, veh.speed_min < 0.0)
        return self._clip(v, w)

    # ------------------------------------------------------------------ sampling-time logic
    def _step(self, state: StateEstimate, now: float, trigger: Optional[str]) -> None:
        """Decide to keep, recompute or suspend the plan (at a sampling time or on a trigger)."""
        if self._goal is None or self._reached:
            self._pending = None
            return
        reason = self._pending or trigger
        due = now - self._last_sample >= self.config.replan_period - 1e-9
        if reason is None and not due:
            return
        self._pending = None
        self._last_sample = now
        if self._check_reached(state, now):
            return
        cfg = self.config
        dist = math.hypot(self._goal.x - state.x, self._goal.y - state.y)
        ending = self._plan is None or now >= self._plan.t_end - cfg.replan_period
        if (dist <= cfg.goal_tolerance and ending) or (
            self._mode == "align" and dist <= 1.5 * cfg.goal_tolerance
        ):
            self._mode, self._plan = "align", None
            return
        if self._mode == "align":
            reason = reason or "left_goal"
        off = abs(float(wrap_angle(self._bearing(state) - state.yaw)))
        at_rest = abs(state.v) <= cfg.rotate_speed
        if self._mode == "rotate":
            if off > cfg.align_tolerance:
                return
            reason = "rotated"
        elif at_rest and off > cfg.rotate_threshold and dist > 2.0 * cfg.goal_tolerance:
            self._mode, self._plan, self._arrival = "rotate", None, None
            return
        self._mode = "track"
        if reason is None:
            reason = self._keep_or_replan_reason(state, now)
            if reason is None:
                return
        self._replan(state, now, reason)

    def _keep_or_replan_reason(self, state: StateEstimate, now: float) -> Optional[str]:
        """Why the current plan cannot be kept at this sampling time (None: keep it)."""
        plan = self._plan
        if plan is None:
            return "retry"
        if now >= plan.t_end:
            return "overrun"
        pos = plan.evaluate(now)[0][0]
        if math.hypot(pos[0] - state.x, pos[1] - state.y) > self.config.tracking_error_replan:
            return "tracking_error"
        if not self._plan_admissible(plan, state, now):
            return "predicted_collision"
        return None

    def _replan(self, state: StateEstimate, now: float, reason: str) -> None:
        """Recompute the plan from the measured state; brake when nothing admissible exists."""
        start = time.perf_counter()
        self.stats.replans += 1
        self.stats.count_reason(reason)
        plan = self._search(
            state, now, reset_arrival=reason in ("goal", "rotated", "overrun", "left_goal")
        )
        self.stats.solve_times.append(time.perf_counter() - start)
        if plan is None:
            self.stats.count_failure("no_admissible_plan")
            self.stats.fallbacks += 1
            self.stats.brakes += 1
            self._plan = None
            self._braking = True
            return
        if not self._within_limits(plan):
            self.limit_violations += 1
        self._plan = plan
        self._arrival = plan.t_end
        self._braking = False

    # ------------------------------------------------------------------ planning
    def _search(
        self, state: StateEstimate, now: float, reset_arrival: bool
    ) -> Optional[PolynomialPlan]:
        """
        Try the kept arrival time, then the horizon grid; return the first admissible plan.

        The grid runs ``h_0 r^k`` from
        ``h_0 = max(horizon_min, distance / (limit_fraction v_max))`` up to ``horizon_max``: the
        first horizon whose plan respects the limits and clears the obstacles wins, i.e. the
        arrival time is stretched just as far as needed. A collision-free plan that exceeds the
        limits on every horizon is returned as a last resort (the base saturates and the feedback
        copes); None when nothing is collision-free.
        """
        cfg, goal = self.config, self._goal
        assert goal is not None
        p0 = np.array([state.x, state.y])
        v0 = reference_velocity(state, self.vehicle.offset_d)
        a0 = np.zeros(2)
        if self._plan is not None and not self._braking and now <= self._plan.t_end:
            a0 = self._plan.evaluate(now)[2][0]
        dist = math.hypot(goal.x - p0[0], goal.y - p0[1])
        lower = min(
            max(cfg.horizon_min, dist / (cfg.limit_fraction * self.vehicle.v_max)), cfg.horizon_max
        )
        grid = [lower * cfg.horizon_ratio**k for k in range(cfg.horizon_steps)]
        horizons = [h for h in grid if h <= cfg.horizon_max * (1.0 + 1e-9)]
        if (
            not reset_arrival
            and self._arrival is not None
            and lower <= self._arrival - now <= cfg.horizon_max
        ):
            horizons.insert(0, self._arrival - now)
        vf = cfg.approach_speed * np.array([math.cos(goal.yaw), math.sin(goal.yaw)])
        obstacles = self._predict(now)
        backup: Optional[PolynomialPlan] = None
        for h in horizons:
            nominal = PolynomialPlan(
                now,
                h,
                quintic_coefficients(p0[0], v0[0], a0[0], goal.x, vf[0], 0.0, h),
                quintic_coefficients(p0[1], v0[1], a0[1], goal.y, vf[1], 0.0, h),
                bump_coefficients(h),
            )
            if not self._within_limits(nominal):
                continue
            plan = self._choose_free(nominal, obstacles, p0)
            if plan is None:
                continue
            if self._within_limits(plan):
                return plan
            backup = backup or plan
        return backup

    def _sample_times(self, plan: PolynomialPlan, start: float) -> FloatArray:
        """Absolute sample times from ``start`` to the arrival time."""
        return plan.sample_times(start, self.config.check_dt, self.config.max_check_samples)

    def _obstacle_geometry(
        self, obstacles: Sequence[CircleObstacle], times: FloatArray, now: float, p0: FloatArray
    ) -> Tuple[FloatArray, FloatArray]:
        """Return the centres and required distances at ``times`` (:func:`obstacle_geometry`)."""
        cfg = self.config
        return obstacle_geometry(
            obstacles, times, now, p0, self.vehicle.radius, cfg.margin, cfg.growth_horizon
        )

    def _choose_free(
        self, nominal: PolynomialPlan, obstacles: Sequence[CircleObstacle], p0: FloatArray
    ) -> Optional[PolynomialPlan]:
        """Return the nominal plan with the min-norm admissible ``(a, b)`` inside, or None."""
        if not obstacles:
            return self._first_inside(nominal, np.zeros((1, 2)))
        times = self._sample_times(nominal, nominal.t0)
        centres, required = self._obstacle_geometry(obstacles, times, nominal.t0, p0)
        return choose_free(nominal, times, centres, required, self.config, self._first_inside)

    def _first_inside(
        self, nominal: PolynomialPlan, cands: FloatArray
    ) -> Optional[PolynomialPlan]:
        """Return the nominal plan with the first candidate ``(a, b)`` that fits the workspace."""
        if self.workspace is None:
            return nominal.with_free(*cands[0]) if len(cands) else None
        for ab in cands[:50]:
            plan = nominal.with_free(*ab)
            if self._inside_workspace(plan):
                return plan
        return None

    def _inside_workspace(self, plan: PolynomialPlan) -> bool:
        """Return True when the sampled plan stays inside the workspace."""
        if self.workspace is None:
            return True
        pos = plan.evaluate(self._sample_times(plan, plan.t0))[0]
        return all(
            self.workspace.contains(float(x), float(y), self.vehicle.radius) for x, y in pos
        )

    def _within_limits(self, plan: PolynomialPlan) -> bool:
        """
        Return True when speed, tangential acceleration and yaw rate keep within the limits.

        Each must stay within the allowed fraction (``limit_fraction``) of its limit.
        """
        f, veh = self.config.limit_fraction, self.vehicle
        _, vel, acc = plan.evaluate(self._sample_times(plan, plan.t0))
        speed = np.hypot(vel[:, 0], vel[:, 1])
        if speed.max() > f * veh.v_max + 1e-9:
            return False
        moving = speed > 0.05
        if not np.any(moving):
            return bool(np.hypot(acc[:, 0], acc[:, 1]).max() <= f * veh.accel_max)
        vm, am, sm = vel[moving], acc[moving], speed[moving]
        tangential = (vm * am).sum(1) / sm
        omega = (vm[:, 0] * am[:, 1] - vm[:, 1] * am[:, 0]) / sm**2
        return bool(
            np.abs(tangential).max() <= f * veh.accel_max
            and np.abs(omega).max() <= f * veh.omega_max
        )

    def _plan_admissible(self, plan: PolynomialPlan, state: StateEstimate, now: float) -> bool:
        """Return True when the rest of the plan clears every obstacle as predicted now."""
        obstacles = self._predict(now)
        if not obstacles:
            return True
        times = self._sample_times(plan, now)
        pos = plan.evaluate(times)[0]
        centres, required = self._obstacle_geometry(
            obstacles, times, now, np.array([state.x, state.y])
        )
        return bool(clearance_gaps(pos, centres, required).min() >= -_KEEP_SLACK)

    # ------------------------------------------------------------------ helpers
    def _predict(self, now: float) -> List[CircleObstacle]:
        """
        Return the tracked obstacles described at ``now``, insignificant velocities zeroed.

        A speed below ``min_obstacle_speed`` or below ``velocity_sigma`` standard deviations of
        its estimate (a track seen only a few times) is taken as zero: the plan reaches tens of
        seconds ahead, where such a velocity would shift a standing obstacle by metres.
        """
        cfg = self.config
        out = []
        for ob in self.tracker.predict(now):
            ob = ob.bounding_circle()  # the method knows circles: a polygon by its enclosing one
            if ob.moving:
                track = self.tracker.tracks.get(ob.ident)
                sigma = track.speed_std() if track is not None else 0.0
                if math.hypot(ob.vx, ob.vy) < max(
                    cfg.min_obstacle_speed, cfg.velocity_sigma * sigma
                ):
                    ob = dataclasses.replace(ob, vx=0.0, vy=0.0)
            out.append(ob)
        return out

    def _bearing(self, state: StateEstimate) -> float:
        """Direction from the vehicle to the goal."""
        assert self._goal is not None
        return math.atan2(self._goal.y - state.y, self._goal.x - state.x)

    def _check_reached(self, state: StateEstimate, now: float) -> bool:
        """
        Latch ``goal_reached`` when both tolerances are met.

        While a plan is being tracked, only in its last sampling period: the plan ends at the goal
        with the goal heading, so the vehicle is not stopped at the edge of the tolerance circle
        while it is still turning in.
        """
        if self._goal is None:
            return False
        plan = self._plan
        if (
            self._mode == "track"
            and plan is not None
            and now < plan.t_end - self.config.replan_period
        ):
            return False
        dist = math.hypot(self._goal.x - state.x, self._goal.y - state.y)
        yaw_err = abs(float(wrap_angle(self._goal.yaw - state.yaw)))
        if dist <= self.config.goal_tolerance and yaw_err <= self.config.yaw_tolerance:
            self._reached = True
            self._mode = "done"
            self._plan = None
        return self._reached

    def _clip(self, v: float, omega: float) -> Tuple[float, float]:
        """Bound a command by the velocity limits; a non-finite one becomes a stop."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            return 0.0, 0.0
        veh = self.vehicle
        return float(np.clip(v, veh.speed_min, veh.v_max)), float(
            np.clip(omega, -veh.omega_max, veh.omega_max)
        )


__all__: List[str] = ["YuanShimConfig", "YuanShimPlanner"]
