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
Dynamic-window reactive planner (Fox, Burgard & Thrun 1997), in the manner of Nav2's DWB.

Every ``replan_period`` the planner samples ``(v, omega)`` pairs in the *dynamic window*: the
velocities the base can reach within one period under ``accel_max`` / ``alpha_max``, intersected
with the velocity limits (and, near the goal, with a slow-down cap ``sqrt(2 approach_decel
distance)``). Each pair is rolled out over ``sim_time`` with the reference-point kinematics of
:mod:`ugv_ps_planner.models.vehicle` (the velocities ramp from the current ones to the sample at
the
acceleration limits, then stay constant, as DWB's standard trajectory generator does), against the
tracked obstacles predicted *at the same times* at constant velocity.

A rollout is rejected when it comes closer than ``margin`` to a predicted circle, or when braking
at full deceleration after executing it for one period would not bring it to rest before contact
(contact after it has stopped is not counted: a mover can always run into a vehicle at rest).
The tracker's radius inflation for velocity uncertainty enters the clearance critic only (up to
``growth_horizon``): as a hard constraint it would make standing still next to any
not-yet-classified obstacle inadmissible. The admissible rollouts are scored by a weighted sum of
critics, each scaled to about [0, 1]:

* **progress** ``(|p_end - goal| - |p_0 - goal|) / (v_top sim_time)`` with ``v_top`` the window's
  top speed (at least ``v_max / 4``): DWB's goal-distance critic, with Euclidean distance instead
  of a costmap distance, scaled so that it keeps its weight when the window is small (from rest
  in front of an obstacle the clearance critic would otherwise make standing still cheapest);
* **heading** ``|angle from the end heading to the goal| / pi``, zero for a rollout that ends
  within ``goal_tolerance`` (the goal yaw is then reached by turning in place, as DWB's
  RotateToGoal critic does; penalising the yaw there would make stopping short of the goal
  the cheaper choice);
* **clearance** ``max(0, 1 - min clearance / clearance_scale)`` (Fox's "dist");
* **speed** ``(v_max - v) / v_max`` (Fox's "velocity").

The lowest cost wins. When no rollout is admissible the planner brakes: ``v`` and ``omega`` are
stepped toward zero at the full deceleration (counted as a solver failure, a fallback and a
brake). Within ``arrive_ratio * goal_tolerance`` of the goal it stops and turns in place to the
goal yaw (with an offset reference point, the point the turn will bring to the goal is what the
progress critic and this switch measure). The goal is reached when the position and heading
tolerances are both met and braking at once would stop within the position tolerance.

An obstacle already inside the margin is judged against its current clearance instead (so the
vehicle may move away from it but not closer).

Known limits (those of the method): the horizon is ``sim_time`` at constant ``(v, omega)``, so
there is no route around large or concave obstacles (no global path, unlike Nav2) and the vehicle
can stall in front of them; with ``min_speed = 0`` it cannot back away from a fast mover, and when
every rollout collides it brakes in place even if a mover is about to hit it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import time
from typing import List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from .base import BaselinePlanner
from ..core.angles import wrap_angle
from ..core.datatypes import FloatArray, ObstacleObservation, StateEstimate, Workspace
from ..core.validation import check_integer, check_number
from ..models.vehicle import VehicleParams
from ..obstacles.circle import CircleObstacle
from ..obstacles.tracking import TrackerConfig

#: Smallest speed (fraction of v_max) the progress critic is scaled by.
_PROGRESS_FLOOR = 0.25
#: Slack below the current clearance tolerated for an obstacle already inside the margin, m.
_ESCAPE_SLACK = 0.02


@dataclass
class DWAConfig:
    """
    Settings of :class:`DWAPlanner`.

    Attributes
    ----------
    replan_period : float
        Period of the window evaluation, s; also the time the window's reachable velocities refer
        to.
    sim_time : float
        Rollout length, s.
    sim_dt : float
        Rollout integration and clearance-check step, s.
    v_samples, omega_samples : int
        Samples of ``v`` and ``omega`` across the window (>= 2 each; ``omega = 0`` and the
        current ``omega`` are added when inside the window).
    min_speed : float
        Lowest sampled speed, m/s (0: forward only, as DWB's default; negative allows reversing,
        bounded by the vehicle's ``v_min``).
    w_progress, w_heading, w_clearance, w_speed : float
        Critic weights.
    clearance_scale : float
        Clearance beyond which the clearance critic is zero, m.
    margin : float
        Clearance below which a rollout is rejected, m.
    goal_tolerance : float
        Position tolerance of the goal, m.
    yaw_tolerance : float
        Heading tolerance of the goal, rad.
    arrive_ratio : float
        The vehicle stops and turns in place within ``arrive_ratio * goal_tolerance`` of the goal
        (and keeps turning while within ``goal_tolerance``), in (0, 1].
    approach_decel : float
        Deceleration of the slow-down cap near the goal, m/s^2.
    k_rotate : float
        Gain of the in-place turn, 1/s.
    growth_horizon : float
        The tracker's radius inflation (``CircleObstacle.radius_at``) is applied, in the clearance
        critic only, up to this prediction time and held beyond it, s (0 ignores it).
    tracker : TrackerConfig
        Settings of the obstacle tracker.

    """

    replan_period: float = 0.1
    sim_time: float = 2.5
    sim_dt: float = 0.1
    v_samples: int = 11
    omega_samples: int = 21
    min_speed: float = 0.0
    w_progress: float = 1.0
    w_heading: float = 0.3
    w_clearance: float = 0.3
    w_speed: float = 0.3
    clearance_scale: float = 1.0
    margin: float = 0.1
    goal_tolerance: float = 0.3
    yaw_tolerance: float = 0.35
    arrive_ratio: float = 0.5
    approach_decel: float = 1.0
    k_rotate: float = 3.0
    growth_horizon: float = 2.0
    tracker: TrackerConfig = field(default_factory=TrackerConfig)

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first invalid field."""
        for name in (
            "replan_period",
            "sim_time",
            "sim_dt",
            "clearance_scale",
            "goal_tolerance",
            "yaw_tolerance",
            "approach_decel",
            "k_rotate",
        ):
            check_number(name, getattr(self, name), 0.0, strict=True)
        for name in (
            "w_progress",
            "w_heading",
            "w_clearance",
            "w_speed",
            "margin",
            "growth_horizon",
        ):
            check_number(name, getattr(self, name), 0.0)
        check_number("min_speed", self.min_speed, -math.inf)
        check_number("arrive_ratio", self.arrive_ratio, 0.0, 1.0, strict=True)
        if self.sim_dt > self.sim_time:
            raise ValueError(
                f"sim_dt: must not exceed sim_time ({self.sim_time}), got {self.sim_dt!r}"
            )
        for name in ("v_samples", "omega_samples"):
            check_integer(name, getattr(self, name), 2)
        if not isinstance(self.tracker, TrackerConfig):
            raise ValueError(f"tracker: must be a TrackerConfig, got {self.tracker!r}")


# --------------------------------------------------------------------------- window and rollouts
def dynamic_window(
    v0: float, w0: float, vehicle: VehicleParams, period: float, v_low: float, v_high: float
) -> Tuple[float, float, float, float]:
    """
    Velocities reachable within ``period`` from ``(v0, w0)``, inside the speed bounds.

    Returns ``(v_lo, v_hi, w_lo, w_hi)``. When the current speed lies outside ``[v_low, v_high]``
    by more than one period's change, the window collapses to the speed nearest the bounds.
    """
    dv, dw = vehicle.accel_max * period, vehicle.alpha_max * period
    v_lo, v_hi = max(v0 - dv, v_low), min(v0 + dv, v_high)
    if v_lo > v_hi:  # cannot get inside the bounds in one period: go as close as possible
        v_lo = v_hi = v0 - dv if v0 - dv > v_high else v0 + dv
    w_lo, w_hi = max(w0 - dw, -vehicle.omega_max), min(w0 + dw, vehicle.omega_max)
    if w_lo > w_hi:
        w_lo = w_hi = w0 - dw if w0 > 0 else w0 + dw
    return v_lo, v_hi, w_lo, w_hi


def sample_window(
    window: Tuple[float, float, float, float], nv: int, nw: int, extra_w: Sequence[float]
) -> FloatArray:
    """
    Grid of ``(v, omega)`` samples over the window, shape ``(k, 2)``.

    ``extra_w`` values inside the window (e.g. 0 and the current yaw rate) are added to the
    ``omega`` grid.
    """
    v_lo, v_hi, w_lo, w_hi = window
    vs = np.unique(np.linspace(v_lo, v_hi, nv))
    ws = list(np.linspace(w_lo, w_hi, nw))
    ws += [w for w in extra_w if w_lo <= w <= w_hi]
    ws = np.unique(np.asarray(ws, dtype=float))
    grid_v, grid_w = np.meshgrid(vs, ws, indexing="ij")
    return np.stack([grid_v.ravel(), grid_w.ravel()], axis=1)


def ramp_profiles(
    start: float,
    targets: FloatArray,
    rate: float,
    steps: int,
    dt: float,
    brake_after: Optional[int] = None,
) -> FloatArray:
    """
    Rate-limited velocity profiles toward per-sample targets, shape ``(k, steps)``.

    Entry ``j`` is the velocity over step ``j``. With ``brake_after`` the target becomes 0 from
    that step on (a full-deceleration stop).
    """
    out = np.empty((len(targets), steps))
    cur = np.full(len(targets), float(start))
    for j in range(steps):
        goal = targets if brake_after is None or j < brake_after else np.zeros_like(targets)
        cur = cur + np.clip(goal - cur, -rate * dt, rate * dt)
        out[:, j] = cur
    return out


def integrate_rollouts(
    x0: float, y0: float, yaw0: float, v: FloatArray, w: FloatArray, dt: float, offset_d: float
) -> FloatArray:
    """
    Integrate the reference-point kinematics for velocity profiles ``v, w`` of shape (k, n).

    Returns poses ``(k, n + 1, 3)`` of ``(x, y, yaw)`` at ``0, dt, ..., n dt`` (midpoint heading
    per step).
    """
    k, n = v.shape
    out = np.empty((k, n + 1, 3))
    out[:, 0] = (x0, y0, yaw0)
    x = np.full(k, float(x0))
    y = np.full(k, float(y0))
    yaw = np.full(k, float(yaw0))
    for j in range(n):
        mid = yaw + 0.5 * w[:, j] * dt
        x = x + (v[:, j] * np.cos(mid) - offset_d * w[:, j] * np.sin(mid)) * dt
        y = y + (v[:, j] * np.sin(mid) + offset_d * w[:, j] * np.cos(mid)) * dt
        yaw = yaw + w[:, j] * dt
        out[:, j + 1, 0], out[:, j + 1, 1], out[:, j + 1, 2] = x, y, yaw
    return out


def rollout_clearance(
    poses: FloatArray,
    times: FloatArray,
    obstacles: Sequence[CircleObstacle],
    vehicle_radius: float,
    growth_horizon: float,
) -> FloatArray:
    """
    Surface clearance of every rollout pose from every obstacle at the same time.

    Returns shape ``(k, n, m)``; obstacles are described at ``times = 0``.
    """
    k, n = poses.shape[:2]
    if not obstacles:
        return np.full((k, n, 0), np.inf)
    centres = np.stack([ob.position(times) for ob in obstacles], axis=1)  # (n, m, 2)
    grow = np.minimum(times, growth_horizon)
    radii = np.stack([ob.radius_at(grow) for ob in obstacles], axis=1)  # (n, m)
    dx = poses[:, :, None, 0] - centres[None, :, :, 0]
    dy = poses[:, :, None, 1] - centres[None, :, :, 1]
    return np.hypot(dx, dy) - radii[None] - vehicle_radius


@dataclass
class Rollout:
    """The chosen sample: its command, its poses at ``t0 + times`` and its cost."""

    t0: float
    v: float
    omega: float
    times: FloatArray
    poses: FloatArray
    cost: float


# --------------------------------------------------------------------------- the planner
class DWAPlanner(BaselinePlanner[DWAConfig]):
    """
    Dynamic-window planner implementing ``LocalPlanner``.

    Parameters
    ----------
    vehicle : VehicleParams, optional
        Vehicle geometry and limits (defaults: the seed's).
    config : DWAConfig, optional
        Planner settings.
    workspace : Workspace, optional
        Rollouts leaving it (``vehicle.radius`` from the edges) are rejected; None: unbounded.
    goal_tolerance, yaw_tolerance : float, optional
        Override the goal tolerances of ``config``.

    Attributes
    ----------
    mode : str
        ``idle``, ``drive``, ``align`` (turning in place at the goal), ``brake``, ``done``, or
        ``hold`` (braking for faulted inputs).

    """

    name = "dwa"
    active_mode = "drive"

    def __init__(
        self,
        vehicle: Optional[VehicleParams] = None,
        config: Optional[DWAConfig] = None,
        workspace: Optional[Workspace] = None,
        goal_tolerance: Optional[float] = None,
        yaw_tolerance: Optional[float] = None,
    ) -> None:
        super().__init__(
            vehicle, config or DWAConfig(), workspace, goal_tolerance, yaw_tolerance
        )
        if not self.vehicle.speed_min <= self.config.min_speed < self.vehicle.v_max:
            raise ValueError(
                f"min_speed: must be in [{self.vehicle.speed_min}, {self.vehicle.v_max}) for "
                "this vehicle, "
                f"got {self.config.min_speed!r}"
            )
        self._last_eval = -math.inf
        self._best: Optional[Rollout] = None
        self._command: Tuple[float, float] = (0.0, 0.0)

    # ------------------------------------------------------------------ protocol
    def update(
        self, state: StateEstimate, observations: Sequence[ObstacleObservation], now: float
    ) -> None:
        """Track the obstacles; evaluate the window when due."""
        self.observe(observations, now)
        if state.is_finite():
            self._resume()
            self._step(state, now)

    def plan_samples(self, now: float, count: int = 40) -> Optional[FloatArray]:
        """Return the chosen rollout from ``now`` on as rows ``(t, x, y)``, or None."""
        best = self._best
        if best is None or self._goal is None or self._reached or count < 1:
            return None
        abs_t = best.t0 + best.times
        start = min(max(now, abs_t[0]), abs_t[-1])
        times = np.linspace(start, abs_t[-1], count) if count > 1 else np.array([start])
        x = np.interp(times, abs_t, best.poses[:, 0])
        y = np.interp(times, abs_t, best.poses[:, 1])
        return np.column_stack([times, x, y])

    def _drop_plan(self) -> None:
        """Forget the chosen rollout and its command."""
        self._best = None
        self._command = (0.0, 0.0)

    def _control(self, state: StateEstimate, now: float) -> Tuple[float, float]:
        """Return the last evaluation's best sample, or the in-place turn at the goal."""
        self._step(state, now)
        if self._reached:
            return 0.0, 0.0
        if self._mode == "align":
            assert self._goal is not None
            return self._turn_in_place(self._goal.yaw, state)
        return self._command

    # ------------------------------------------------------------------ evaluation
    def _step(self, state: StateEstimate, now: float) -> None:
        """Run the window evaluation when due (or on a trigger) and the goal checks."""
        if self._goal is None or self._reached:
            return
        reason = self._pending
        if reason is None and now - self._last_eval < self.config.replan_period - 1e-9:
            return
        self._pending = None
        self._last_eval = now
        cfg, goal = self.config, self._goal
        dist = math.hypot(goal.x - state.x, goal.y - state.y)
        yaw_err = abs(float(wrap_angle(goal.yaw - state.yaw)))
        if (
            dist <= cfg.goal_tolerance
            and yaw_err <= cfg.yaw_tolerance
            and self._stops_inside(state)
        ):
            self._reached, self._mode, self._best, self._command = True, "done", None, (0.0, 0.0)
            return
        ax, ay = self._arrival_point(
            np.array([state.x]), np.array([state.y]), np.array([state.yaw])
        )
        arrival = math.hypot(goal.x - float(ax[0]), goal.y - float(ay[0]))
        aligning = self._mode == "align" and arrival <= cfg.goal_tolerance
        if arrival <= cfg.arrive_ratio * cfg.goal_tolerance or aligning:
            self._mode, self._best = "align", None
            return
        self._evaluate(state, now, reason or "periodic")

    def _arrival_point(
        self, x: FloatArray, y: FloatArray, yaw: FloatArray
    ) -> Tuple[FloatArray, FloatArray]:
        """
        Where the reference point ends up after turning in place to the goal yaw.

        The reference point lies ``d`` ahead of the axle, so a turn in place moves it; the
        progress critic and the switch to the final turn aim this point at the goal (for
        ``d = 0`` it is the reference point itself).
        """
        assert self._goal is not None
        d = self.vehicle.offset_d
        if d == 0.0:
            return x, y
        gx, gy = math.cos(self._goal.yaw), math.sin(self._goal.yaw)
        return x - d * np.cos(yaw) + d * gx, y - d * np.sin(yaw) + d * gy

    def _stops_inside(self, state: StateEstimate) -> bool:
        """
        Return True when braking now ends within the goal's position tolerance.

        The braking is at full deceleration.
        """
        assert self._goal is not None
        run = state.v * abs(state.v) / (2.0 * self.vehicle.accel_max)
        x = state.x + run * math.cos(state.yaw)
        y = state.y + run * math.sin(state.yaw)
        return math.hypot(self._goal.x - x, self._goal.y - y) <= self.config.goal_tolerance

    def _evaluate(self, state: StateEstimate, now: float, reason: str) -> None:
        """Sample the window, roll out, score; keep the best command or brake."""
        start = time.perf_counter()
        self.stats.replans += 1
        self.stats.count_reason(reason)
        best = self._search(state, now)
        self.stats.solve_times.append(time.perf_counter() - start)
        if best is None:
            self.stats.count_failure("no_admissible_rollout")
            self.stats.fallbacks += 1
            self.stats.brakes += 1
            self._mode, self._best = "brake", None
            self._command = self._brake(state)
            return
        self._mode, self._best = "drive", best
        self._command = (best.v, best.omega)

    def _search(self, state: StateEstimate, now: float) -> Optional[Rollout]:
        """Score every admissible sample of the window; None when none is admissible."""
        cfg, veh, goal = self.config, self.vehicle, self._goal
        assert goal is not None
        ax, ay = self._arrival_point(
            np.array([state.x]), np.array([state.y]), np.array([state.yaw])
        )
        dist0 = math.hypot(goal.x - float(ax[0]), goal.y - float(ay[0]))
        v_cap = min(veh.v_max, math.sqrt(2.0 * cfg.approach_decel * dist0))
        window = dynamic_window(state.v, state.omega, veh, cfg.replan_period, cfg.min_speed, v_cap)
        samples = sample_window(window, cfg.v_samples, cfg.omega_samples, (0.0, state.omega))
        steps = max(int(math.ceil(cfg.sim_time / cfg.sim_dt - 1e-9)), 1)
        dt = cfg.sim_time / steps
        times = np.arange(steps + 1) * dt
        v_prof = ramp_profiles(state.v, samples[:, 0], veh.accel_max, steps, dt)
        w_prof = ramp_profiles(state.omega, samples[:, 1], veh.alpha_max, steps, dt)
        poses = integrate_rollouts(state.x, state.y, state.yaw, v_prof, w_prof, dt, veh.offset_d)
        obstacles = [ob.bounding_circle() for ob in self.tracker.predict(now)]  # circles only
        ok = np.ones(len(samples), dtype=bool)
        min_clear = np.full(len(samples), np.inf)
        if obstacles:
            # Rejection against the predicted circles (hard); the critic also sees the growth.
            clear = rollout_clearance(poses, times, obstacles, veh.radius, 0.0)
            current = clear[0, 0]  # every rollout starts at the current pose
            threshold = np.where(current >= cfg.margin, cfg.margin, current - _ESCAPE_SLACK)
            ok &= np.all(clear >= threshold[None, None, :], axis=(1, 2))
            if cfg.growth_horizon > 0.0:
                clear = rollout_clearance(poses, times, obstacles, veh.radius, cfg.growth_horizon)
            min_clear = clear.min(axis=(1, 2))
            ok &= self._can_stop(state, samples, steps, dt, times, obstacles, current)
        if self.workspace is not None:
            ws, pad = self.workspace, veh.radius
            inside = (
                (poses[..., 0] >= ws.x_min + pad)
                & (poses[..., 0] <= ws.x_max - pad)
                & (poses[..., 1] >= ws.y_min + pad)
                & (poses[..., 1] <= ws.y_max - pad)
            )
            if ws.contains(state.x, state.y, pad):  # (outside already: do not block the way back)
                ok &= inside.all(axis=1)
        if not np.any(ok):
            return None
        cost = self._score(samples, poses, min_clear, dist0)
        cost[~ok] = np.inf
        k = int(np.argmin(cost))
        return Rollout(
            now, float(samples[k, 0]), float(samples[k, 1]), times, poses[k], float(cost[k])
        )

    def _can_stop(
        self,
        state: StateEstimate,
        samples: FloatArray,
        steps: int,
        dt: float,
        times: FloatArray,
        obstacles: Sequence[CircleObstacle],
        current: FloatArray,
    ) -> NDArray[np.bool_]:
        """
        Flag the samples that come to rest before touching an obstacle.

        Each sample is executed for one period and then braked at full deceleration. Contact
        after the vehicle has stopped is not counted: a moving obstacle may still run into a
        vehicle at rest.
        """
        veh = self.vehicle
        after = max(int(round(self.config.replan_period / dt)), 1)
        vb = ramp_profiles(state.v, samples[:, 0], veh.accel_max, steps, dt, brake_after=after)
        wb = ramp_profiles(state.omega, samples[:, 1], veh.alpha_max, steps, dt, brake_after=after)
        poses = integrate_rollouts(state.x, state.y, state.yaw, vb, wb, dt, veh.offset_d)
        clear = rollout_clearance(poses, times, obstacles, veh.radius, 0.0)
        moving = np.concatenate(
            [np.ones((len(samples), 1), dtype=bool), (np.abs(vb) > 1e-9) | (np.abs(wb) > 1e-9)], 1
        )
        # Pose j is reached while moving when the step before it still moved.
        reached_moving = np.concatenate(
            [np.ones((len(samples), 1), dtype=bool), moving[:, :-1]], 1
        )
        contact = np.where(current >= 0.0, 0.0, current - _ESCAPE_SLACK)
        bad = (clear < contact[None, None, :]).any(axis=2) & reached_moving
        return ~bad.any(axis=1)

    def _score(
        self, samples: FloatArray, poses: FloatArray, min_clear: FloatArray, dist0: float
    ) -> FloatArray:
        """Weighted critic sum of every sample (lower is better)."""
        cfg, veh, goal = self.config, self.vehicle, self._goal
        assert goal is not None
        end = poses[:, -1]
        dx, dy = goal.x - end[:, 0], goal.y - end[:, 1]
        ax, ay = self._arrival_point(end[:, 0], end[:, 1], end[:, 2])
        dist_end = np.hypot(goal.x - ax, goal.y - ay)
        # Scaled by what the window's top speed covers, so that progress keeps its weight against
        # the clearance critic when the window is small (starting from rest near an obstacle).
        scale = max(float(samples[:, 0].max()), _PROGRESS_FLOOR * veh.v_max) * cfg.sim_time
        progress = (dist_end - dist0) / scale
        bearing_err = np.abs(wrap_angle(np.arctan2(dy, dx) - end[:, 2]))
        heading = np.where(dist_end <= cfg.goal_tolerance, 0.0, bearing_err) / math.pi
        clearance = np.clip(1.0 - min_clear / cfg.clearance_scale, 0.0, 1.0)
        speed = (veh.v_max - samples[:, 0]) / veh.v_max
        return (
            cfg.w_progress * progress
            + cfg.w_heading * heading
            + cfg.w_clearance * clearance
            + cfg.w_speed * speed
        )


__all__: List[str] = ["DWAConfig", "DWAPlanner", "Rollout", "dynamic_window", "sample_window"]
