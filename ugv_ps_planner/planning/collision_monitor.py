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
An independent collision monitor: the last check of a command before it leaves the planner.

Like Nav2's ``collision_monitor`` it knows nothing of the optimiser or its predictions. It takes
the command about to be sent, rolls the vehicle forward at that command for ``horizon``
seconds (unicycle, the command held), and measures the clearance of the rolled-out footprint
to the latest *raw* observations of what stands still: tracks classified static where they
were last observed, static shapes, scan and map points (no velocity estimate, no prediction).
Movers are left to the planner, which anticipates them: a monitor that slows or stops in front
of a mover makes contact *more* likely, since the planner's plan passed before the mover
arrived. Measured: a first version that grew movers over its rollout stopped the vehicle in
front of a crossing walker, which walked into it (``thesis_moving_case2``); a second that took
movers where they were last seen slowed the vehicle into a mover's path on a random scenario
at slowdown 2 (contact; none without the monitor). Then, as Nav2's *approach* behaviour:

* if the rollout keeps ``stop_margin`` for the whole horizon, and the command's *stop* keeps
  it too (below), the command passes;
* otherwise the speed is scaled down to the largest fraction (of ``steps`` tried) whose
  rollout keeps the margin until the vehicle could stop (``v^2 / 2a``) and whose stop keeps
  it, and the yaw rate with it;
* if none does, the command is a stop (zero speed; the yaw rate kept only when turning on the
  spot keeps the margin). A stop whose own braking comes within the margin is counted as a
  late stop (``monitor_late_stops``): the monitor could not keep its promise, because
  something appeared inside the stopping distance or the vehicle was already there.

**The stop of a command** is what the vehicle does when it is sent this command and then, one
cycle later, nothing but a stop: the previous command acts for the actuation latency, this
one for ``reaction`` s, then ``(0, 0)`` brakes it to rest. It is rolled out twice, and both
must keep the margin: as the base drives it (from the vehicle's present speeds, at its
acceleration limits, :func:`~ugv_ps_planner.models.vehicle.step_toward`), and as if the base
took the command at once and braked along the command's arc (a base quicker than modelled).
A command that passes thus leaves a stop that keeps the margin from wherever it takes the
vehicle, so the next cycle can always stop: what the monitor lets through never drives the
vehicle into what it knows stands still, whatever the commands upstream ask (tested with
adversarial command streams). Measured on the first version, which rolled out only the held
command: a vehicle at 1.6 m/s curving round a post was sent a 3 m/s command whose held arc
cleared the post while the vehicle's lagging yaw rate did not; the next cycle's stop came
too late (contact at -3 cm, slowdown 4). Where the vehicle is already inside the margin
(after a contact or a late detection), a command passes when it does not bring the vehicle
closer than it is, so the monitor never pins it there.

With scan perception it also limits the speed to what the vehicle has *seen* (``sight``): the
stop of the command (above) must stay in the space the last scans saw free
(:func:`~ugv_ps_planner.perception.visibility.seen_through`: the beams passed beyond every
point of the stop's leading edge). A
post hidden behind another, a corner, or the space beyond ``range_max`` then bounds the speed
by what a stop needs, whatever the planner believes. The largest speed fraction (bisection)
whose stop is seen is sent (``monitor_sight_limits``); when none is, the vehicle stops
(``monitor_stops``; turning on the spot stays allowed).

Every intervention is counted (``monitor_slowdowns``, ``monitor_sight_limits``,
``monitor_stops``, ``monitor_late_stops`` in the planner's statistics and ``/diagnostics``).
Commands never grow: the monitor only scales them down.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import NamedTuple, Optional, Sequence, Tuple

import numpy as np

from .protocol import PlannerStats
from ..core.datatypes import FloatArray
from ..core.settings import setting, validate_settings
from ..models.vehicle import OMEGA, step_toward, V, VehicleParams
from ..obstacles.base import Obstacle
from ..obstacles.circle import CircleObstacle
from ..obstacles.queries import surface_clearance
from ..perception.visibility import RayFan, seen_through

#: Bearings of the stop's leading-edge points, relative to the direction of travel, rad.
EDGE_BEARINGS = np.radians([-60.0, -30.0, 0.0, 30.0, 60.0])
#: Poses sampled along a stop for the sight limit.
STOP_SAMPLES = 8
#: Bisection steps of the sight limit's speed fraction.
SIGHT_BISECTIONS = 6
#: By how much a beam must have passed a leading-edge point, m.
SIGHT_MARGIN = 0.05
#: Spacing of the held command's stop poses in clearance checks, m.
CLEARANCE_STEP = 0.03
#: Time step of the base-model rollout of a stop, s.
STOP_DT = 0.02
#: Longest base-model rollout of a stop, s (a stop from v_max at the weakest limits is shorter).
STOP_MAX_TIME = 10.0
#: A rollout that starts inside the margin may lose this much clearance (numerical slack), m.
CLOSER_SLACK = 1e-4


@dataclass
class MonitorConfig:
    """Settings of the collision monitor (ROS parameters ``monitor.*``)."""

    enabled: bool = setting(True, "Check every command against the raw obstacles.")
    horizon: float = setting(
        1.0, "Rollout of a command, s (Nav2's time_before_collision).", low=0.1, high=10.0
    )
    stop_margin: float = setting(
        0.02, "Clearance the rollout must keep, m (beyond the vehicle radius).", low=0.0,
        high=2.0,
    )
    steps: int = setting(5, "Speed fractions tried before a stop.", low=1, high=50)
    sight: bool = setting(
        True, "Scan perception: limit the speed so that the stop of every command stays in the "
        "space the last scans saw free (world.free_memory scans).",
    )
    reaction: float = setting(
        0.1, "Time a command is held before its stop brakes, s (at least a control period; "
        "the actuation latency, command_latency, comes on top).", low=0.0, high=2.0,
    )

    def __post_init__(self) -> None:
        validate_settings(self)


#: A manoeuvre is vetoed when the sight limit would cut its commands below this fraction.
VETO_FRACTION = 0.25


class CollisionMonitor:
    """Roll commands forward against raw obstacles; slow down or stop (module docstring)."""

    def __init__(self, vehicle: VehicleParams, config: Optional[MonitorConfig] = None,
                 stats: Optional[PlannerStats] = None) -> None:
        self.vehicle = vehicle
        self.config = config or MonitorConfig()
        #: Where interventions are counted (``monitor_slowdowns``, ``monitor_stops``).
        self.stats = stats if stats is not None else PlannerStats()
        self.last_clearance = math.inf

    def check(
        self,
        x: FloatArray,
        command: Tuple[float, float],
        raw: Sequence[Obstacle],
        sensed: Optional[Sequence[RayFan]] = None,
        previous: Optional[Tuple[float, float]] = None,
        latency: float = 0.0,
        hold: float = 0.0,
    ) -> Tuple[float, float]:
        """
        Return the command to send from state ``x`` (``x, y, yaw, v, omega``).

        ``raw`` holds the latest raw observations. Movers (moving circles, or circles with a
        growth rate) are skipped (module docstring); everything else is taken as it is.
        ``sensed`` is the free-space evidence of the last scans (None without scan perception:
        no sight limit; empty before the first scan: only turning on the spot).
        ``previous`` is the command the base is still executing during the actuation
        ``latency`` (s) before this one takes effect (None: this command itself); ``hold`` is
        the longest time a command has acted before the next one (the measured control
        period, s): the stop brakes after ``max(reaction, hold)``.
        """
        cfg = self.config
        v, omega = float(command[0]), float(command[1])
        if not cfg.enabled or not (math.isfinite(v) and math.isfinite(omega)):
            return v, omega
        lead = _Lead(_previous(previous, v, omega), _finite(latency),
                     max(cfg.reaction, _finite(hold)))
        obstacles = [ob for ob in raw if not _moving(ob)]
        if obstacles:
            v, omega = self._against_obstacles(_state(x), v, omega, obstacles, lead)
        if cfg.sight and sensed is not None and abs(v) > 1e-6:
            v, omega = self._within_sight(_state(x), v, omega, sensed, lead)
        return v, omega

    def _against_obstacles(
        self, x: FloatArray, v: float, omega: float, obstacles: Sequence[Obstacle], lead: "_Lead"
    ) -> Tuple[float, float]:
        """Slow down or stop a command whose rollout or stop comes within the stop margin."""
        cfg = self.config
        here = _clearance(x[None, :2], obstacles, self.vehicle.radius)
        # Inside the margin already (a contact, a late detection): do not come closer.
        floor = min(cfg.stop_margin, here - CLOSER_SLACK)
        clear = self._rollout_clearance(x, v, omega, obstacles, cfg.horizon)
        self.last_clearance = clear

        def stops_clear(vc: float, wc: float) -> bool:
            return self.stop_clearance(x, vc, wc, obstacles, lead) >= floor

        if clear >= floor and stops_clear(v, omega):
            return v, omega
        if abs(v) > 1e-6:
            for k in range(cfg.steps - 1, 0, -1):
                scale = k / cfg.steps
                vs, ws = v * scale, omega * scale
                span = min(cfg.horizon, abs(vs) / self.vehicle.accel_max + 0.2)
                if (self._rollout_clearance(x, vs, ws, obstacles, span) >= floor
                        and stops_clear(vs, ws)):
                    self.stats.monitor_slowdowns += 1
                    return vs, ws
        return self._stop(x, omega, obstacles, lead, floor, changed=abs(v) > 1e-6)

    def _stop(
        self, x: FloatArray, omega: float, obstacles: Sequence[Obstacle], lead: "_Lead",
        floor: float, changed: bool,
    ) -> Tuple[float, float]:
        """
        Return the stop to send, keeping the command's yaw rate where that keeps the margin.

        Else the stop turns no more; when neither keeps the margin, the one that keeps more is
        sent and counted as a late stop.
        """
        options = [omega, 0.0] if abs(omega) > 1e-9 else [0.0]
        # (A held turn on the spot does not move the footprint: only its stop can come closer.)
        clear = [self.stop_clearance(x, 0.0, w, obstacles, lead) for w in options]
        best = next((i for i, c in enumerate(clear) if c >= floor), None)
        if best is None:
            best = int(np.argmax(clear))
            self.stats.monitor_late_stops += 1
        if changed or best:
            self.stats.monitor_stops += 1
        return 0.0, options[best]

    def _within_sight(
        self, x: FloatArray, v: float, omega: float, fans: Sequence[RayFan], lead: "_Lead"
    ) -> Tuple[float, float]:
        """Scale a command down until its stop lies in the seen free space (or stop)."""
        if self.stop_seen(x, v, omega, fans, lead):
            return v, omega
        lo, hi = 0.0, 1.0
        for _ in range(SIGHT_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if self.stop_seen(x, v * mid, omega * mid, fans, lead):
                lo = mid
            else:
                hi = mid
        if lo > 0.0:
            self.stats.monitor_sight_limits += 1
            return v * lo, omega * lo
        self.stats.monitor_stops += 1
        return 0.0, omega

    def stop_poses(
        self, x: FloatArray, v: float, omega: float, lead: Optional["_Lead"] = None,
        samples: int = 0,
    ) -> FloatArray:
        """
        Return the poses of the stop of a command, rows ``(x, y, yaw, v)`` (module docstring).

        The union of two rollouts: the base model's (from the speeds in ``x``, at the
        acceleration limits) and the held command's (braked along its arc). ``samples``
        thins each to about that many poses (0: every pose, spaced for clearance checks).
        """
        lead = lead or _Lead((v, omega), 0.0, self.config.reaction)
        held = self._arc_stop(_state(x), v, omega, lead.latency + lead.hold, samples)
        based = self._base_stop(_state(x), v, omega, lead)
        if samples and len(based) > samples:
            based = based[np.unique(np.linspace(1, len(based) - 1, samples).round().astype(int))]
        return np.vstack([held, based])

    def _arc_stop(
        self, x: FloatArray, v: float, omega: float, held: float, samples: int
    ) -> FloatArray:
        """Return the held command's stop: held for ``held`` s, then braked along its arc."""
        speed = abs(v)
        length = speed * held + speed * speed / (2.0 * self.vehicle.accel_max)
        count = samples or max(STOP_SAMPLES, int(math.ceil(length / CLEARANCE_STEP)))
        arc = np.linspace(0.0, length, count + 1)[1:]
        px, py, yaw = held_arc(x, v, omega, arc / max(speed, 1e-12))
        return np.column_stack([px, py, yaw, np.full(len(arc), v)])

    def _base_stop(
        self, x: FloatArray, v: float, omega: float, lead: "_Lead"
    ) -> FloatArray:
        """Return the base model's stop: previous command, this one, then ``(0, 0)`` to rest."""
        veh = self.vehicle
        state = x.copy()
        rows = []
        for target, span in ((lead.previous, lead.latency), ((v, omega), lead.hold)):
            count = int(math.ceil(span / STOP_DT - 1e-9))
            for _ in range(count):
                state = step_toward(state, target[0], target[1], span / count, veh)
                rows.append(state[:4].copy())
        elapsed = 0.0
        while (state[V] != 0.0 or state[OMEGA] != 0.0) and elapsed < STOP_MAX_TIME:
            state = step_toward(state, 0.0, 0.0, STOP_DT, veh)
            rows.append(state[:4].copy())
            elapsed += STOP_DT
        return np.array(rows).reshape(-1, 4)

    def stop_clearance(
        self, x: FloatArray, v: float, omega: float, obstacles: Sequence[Obstacle],
        lead: Optional["_Lead"] = None,
    ) -> float:
        """Return the smallest clearance of the footprint over the stop of a command."""
        poses = self.stop_poses(x, v, omega, lead)
        return _clearance(poses[:, :2], obstacles, self.vehicle.radius)

    def stop_points(
        self, x: FloatArray, v: float, omega: float, lead: Optional["_Lead"] = None
    ) -> FloatArray:
        """
        Return the leading-edge points of the stop of a command (the sight limit's test).

        At each of about ``STOP_SAMPLES`` poses of each stop rollout (:meth:`stop_poses`) the
        footprint's edge (radius plus the stop margin) towards the travel direction is sampled
        at ``EDGE_BEARINGS``; points inside the footprint the vehicle occupies now are left
        out (it stands there).
        """
        veh, cfg = self.vehicle, self.config
        poses = self.stop_poses(x, v, omega, lead, STOP_SAMPLES)
        poses = poses[np.abs(poses[:, 3]) > 1e-9]
        travel = poses[:, 2] + np.where(poses[:, 3] >= 0.0, 0.0, math.pi)
        reach = veh.radius + cfg.stop_margin
        bearings = travel[:, None] + EDGE_BEARINGS[None, :]
        pts = np.column_stack([(poses[:, 0:1] + reach * np.cos(bearings)).ravel(),
                               (poses[:, 1:2] + reach * np.sin(bearings)).ravel()])
        outside = np.hypot(pts[:, 0] - x[0], pts[:, 1] - x[1]) > reach - 1e-9
        return pts[outside]

    def stop_seen(
        self, x: FloatArray, v: float, omega: float, fans: Sequence[RayFan],
        lead: Optional["_Lead"] = None,
    ) -> bool:
        """Return True when the stop of the command lies in the space ``fans`` saw free."""
        return _all_seen(self.stop_points(x, v, omega, lead), fans)

    def vetoes(
        self, states: FloatArray, sensed: Optional[Sequence[RayFan]], every: int = 5
    ) -> bool:
        """
        Return True when the sight limit would all but stop a manoeuvre along ``states``.

        ``states`` are sampled rows (``x, y, yaw, v, omega``). Every ``every``-th row that
        drives (moving, and not slowing down: a braking command that the monitor limits only
        stops sooner) is tested as the command the monitor would see, scaled to
        ``VETO_FRACTION`` (speeds and command both): when even that much of it leaves the seen
        free space (:meth:`stop_seen`), the monitor would cut the command to nearly nothing
        and the manoeuvre would not happen. Without scan perception (``sensed`` None) or with
        ``sight`` off nothing is vetoed.
        """
        if not (self.config.enabled and self.config.sight) or sensed is None:
            return False
        rows = np.asarray(states, dtype=float)
        speed = np.abs(rows[:, 3])
        driving = speed > 1e-3
        driving[:-1] &= speed[1:] >= speed[:-1] - 1e-9  # not slowing down toward the next
        rows = rows[driving][::every]
        if not len(rows):
            return False
        slow = rows.copy()
        slow[:, 3:5] *= VETO_FRACTION
        # One visibility query for the stops of every sampled command (as stop_seen each).
        pts = np.vstack([
            self.stop_points(row, float(row[3]), float(row[4])) for row in slow
        ])
        return not _all_seen(pts, sensed)

    def _rollout_clearance(
        self, x: FloatArray, v: float, omega: float, obstacles: Sequence[Obstacle], span: float
    ) -> float:
        """Return the smallest clearance of the footprint over ``span`` s at a held command."""
        times = np.linspace(0.0, span, max(int(math.ceil(span / 0.05)) + 1, 2))
        px, py, _ = held_arc(x, v, omega, times)
        return _clearance(np.column_stack([px, py]), obstacles, self.vehicle.radius)


class _Lead(NamedTuple):
    """When a command acts: after the ``previous`` one's ``latency`` s, for ``hold`` s."""

    previous: Tuple[float, float]
    latency: float
    hold: float


def _finite(value: float) -> float:
    """Return ``value`` when finite and positive, else zero (a time span, s)."""
    value = float(value)
    return value if math.isfinite(value) and value > 0.0 else 0.0


def _previous(
    previous: Optional[Tuple[float, float]], v: float, omega: float
) -> Tuple[float, float]:
    """Return the previous command as floats (the command itself when unknown or not finite)."""
    if previous is None:
        return v, omega
    pv, pw = float(previous[0]), float(previous[1])
    return (pv, pw) if math.isfinite(pv) and math.isfinite(pw) else (v, omega)


def _state(x: FloatArray) -> FloatArray:
    """Return ``x`` as a full state (``x, y, yaw, v, omega``; missing speeds are zero)."""
    full = np.zeros(5)
    xa = np.asarray(x, dtype=float).ravel()[:5]
    full[: len(xa)] = xa
    return full


def _clearance(positions: FloatArray, obstacles: Sequence[Obstacle], radius: float) -> float:
    """Return the smallest footprint clearance at ``positions`` to static ``obstacles``."""
    gaps = surface_clearance(positions, np.zeros(len(positions)), list(obstacles), radius)
    return float(gaps.min()) if gaps.size else math.inf


def held_arc(
    x: FloatArray, v: float, omega: float, times: FloatArray
) -> Tuple[FloatArray, FloatArray, FloatArray]:
    """Return the positions and headings of a unicycle from ``x`` at a held ``(v, omega)``."""
    yaw = x[2] + omega * times
    if abs(omega) > 1e-6:
        px = x[0] + v / omega * (np.sin(yaw) - math.sin(x[2]))
        py = x[1] - v / omega * (np.cos(yaw) - math.cos(x[2]))
    else:
        px = x[0] + v * math.cos(x[2]) * times
        py = x[1] + v * math.sin(x[2]) * times
    return px, py, yaw


def _all_seen(pts: FloatArray, fans: Sequence[RayFan]) -> bool:
    """Return True when every stop point lies in the space ``fans`` saw free (none: True)."""
    return not len(pts) or bool(np.all(seen_through(pts, fans, SIGHT_MARGIN)))


def _moving(ob: Obstacle) -> bool:
    """Whether a raw observation is of a mover (a circle with a growth rate, or moving)."""
    return isinstance(ob, CircleObstacle) and (ob.growth > 0.0 or ob.moving)
