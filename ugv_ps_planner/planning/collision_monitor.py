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

* if the rollout keeps ``stop_margin`` for the whole horizon, the command passes;
* otherwise the speed is scaled down to the largest fraction (of ``steps`` tried) whose
  rollout keeps the margin until the vehicle could stop (``v^2 / 2a``), and the yaw rate with
  it;
* if none does, the command is a stop (zero speed; the yaw rate kept only when turning on the
  spot keeps the margin).

With scan perception it also limits the speed to what the vehicle has *seen* (``sight``): the
stop of the command -- held for ``reaction`` seconds, then braked at ``accel_max`` along the
same arc -- must stay in the space the last scans saw free (:func:`~ugv_ps_planner.perception.
visibility.seen_through`: the beams passed beyond every point of the stop's leading edge). A
post hidden behind another, a corner, or the space beyond ``range_max`` then bounds the speed
by what a stop needs, whatever the planner believes. The largest speed fraction (bisection)
whose stop is seen is sent (``monitor_sight_limits``); when none is, the vehicle stops
(``monitor_stops``; turning on the spot stays allowed).

Every intervention is counted (``monitor_slowdowns``, ``monitor_sight_limits``,
``monitor_stops`` in the planner's statistics and ``/diagnostics``). Commands never grow: the
monitor only scales them down.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Tuple

import numpy as np

from .protocol import PlannerStats
from ..core.datatypes import FloatArray
from ..core.settings import setting, validate_settings
from ..models.vehicle import VehicleParams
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
        0.1, "Sight limit: time a command is held before its stop brakes, s (a control period "
        "plus the actuation latency).", low=0.0, high=2.0,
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
    ) -> Tuple[float, float]:
        """
        Return the command to send from state ``x`` (``x, y, yaw``, ...).

        ``raw`` holds the latest raw observations. Movers (moving circles, or circles with a
        growth rate) are skipped (module docstring); everything else is taken as it is.
        ``sensed`` is the free-space evidence of the last scans (None without scan perception:
        no sight limit; empty before the first scan: only turning on the spot).
        """
        cfg = self.config
        v, omega = float(command[0]), float(command[1])
        if not cfg.enabled or not (math.isfinite(v) and math.isfinite(omega)):
            return v, omega
        obstacles = [ob for ob in raw if not _moving(ob)]
        if obstacles:
            v, omega = self._against_obstacles(x, v, omega, obstacles)
        if cfg.sight and sensed is not None and abs(v) > 1e-6:
            v, omega = self._within_sight(x, v, omega, sensed)
        return v, omega

    def _against_obstacles(
        self, x: FloatArray, v: float, omega: float, obstacles: Sequence[Obstacle]
    ) -> Tuple[float, float]:
        """Slow down or stop a command whose rollout comes within the stop margin."""
        cfg = self.config
        clear = self._rollout_clearance(x, v, omega, obstacles, cfg.horizon)
        self.last_clearance = clear
        if clear >= cfg.stop_margin or abs(v) < 1e-6:
            return v, omega
        for k in range(cfg.steps - 1, 0, -1):
            scale = k / cfg.steps
            vs = v * scale
            span = min(cfg.horizon, abs(vs) / self.vehicle.accel_max + 0.2)
            if self._rollout_clearance(x, vs, omega * scale, obstacles, span) >= cfg.stop_margin:
                self.stats.monitor_slowdowns += 1
                return vs, omega * scale
        self.stats.monitor_stops += 1
        turn = self._rollout_clearance(x, 0.0, omega, obstacles, cfg.horizon)
        return 0.0, (omega if turn >= cfg.stop_margin else 0.0)

    def _within_sight(
        self, x: FloatArray, v: float, omega: float, fans: Sequence[RayFan]
    ) -> Tuple[float, float]:
        """Scale a command down until its stop lies in the seen free space (or stop)."""
        if self.stop_seen(x, v, omega, fans):
            return v, omega
        lo, hi = 0.0, 1.0
        for _ in range(SIGHT_BISECTIONS):
            mid = 0.5 * (lo + hi)
            if self.stop_seen(x, v * mid, omega * mid, fans):
                lo = mid
            else:
                hi = mid
        if lo > 0.0:
            self.stats.monitor_sight_limits += 1
            return v * lo, omega * lo
        self.stats.monitor_stops += 1
        return 0.0, omega

    def stop_points(self, x: FloatArray, v: float, omega: float) -> FloatArray:
        """
        Return the leading-edge points of the stop of a command (the sight limit's test).

        The command is held for ``reaction`` s, then braked at ``accel_max`` along the same
        arc. At each sampled pose the footprint's edge (radius plus the stop margin) towards
        the travel direction is sampled at ``EDGE_BEARINGS``; points inside the footprint the
        vehicle occupies now are left out (it stands there).
        """
        veh, cfg = self.vehicle, self.config
        speed = abs(v)
        length = speed * cfg.reaction + speed * speed / (2.0 * veh.accel_max)
        # The stop follows the command's arc: its poses are those of the held command at the
        # times it takes to cover each arc length.
        arc = np.linspace(0.0, length, STOP_SAMPLES + 1)[1:]
        px, py, yaw = held_arc(x, v, omega, arc / max(speed, 1e-12))
        travel = yaw + (0.0 if v >= 0.0 else math.pi)
        reach = veh.radius + cfg.stop_margin
        bearings = travel[:, None] + EDGE_BEARINGS[None, :]
        pts = np.column_stack([(px[:, None] + reach * np.cos(bearings)).ravel(),
                               (py[:, None] + reach * np.sin(bearings)).ravel()])
        outside = np.hypot(pts[:, 0] - x[0], pts[:, 1] - x[1]) > reach - 1e-9
        return pts[outside]

    def stop_seen(
        self, x: FloatArray, v: float, omega: float, fans: Sequence[RayFan]
    ) -> bool:
        """Return True when the stop of the command lies in the space ``fans`` saw free."""
        return _all_seen(self.stop_points(x, v, omega), fans)

    def vetoes(
        self, states: FloatArray, sensed: Optional[Sequence[RayFan]], every: int = 5
    ) -> bool:
        """
        Return True when the sight limit would all but stop a manoeuvre along ``states``.

        ``states`` are sampled rows (``x, y, yaw, v, omega``). Every ``every``-th row that
        drives (moving, and not slowing down: a braking command that the monitor limits only
        stops sooner) is tested as the command the monitor would see, scaled to
        ``VETO_FRACTION``: when even that much of it leaves the seen free space
        (:meth:`stop_seen`), the monitor would cut the command to nearly nothing and the
        manoeuvre would not happen. Without scan perception (``sensed`` None) or with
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
        # One visibility query for the stops of every sampled command (as stop_seen each).
        pts = np.vstack([
            self.stop_points(row, VETO_FRACTION * float(row[3]), VETO_FRACTION * float(row[4]))
            for row in rows
        ])
        return not _all_seen(pts, sensed)

    def _rollout_clearance(
        self, x: FloatArray, v: float, omega: float, obstacles: Sequence[Obstacle], span: float
    ) -> float:
        """Return the smallest clearance of the footprint over ``span`` s at a held command."""
        times = np.linspace(0.0, span, max(int(math.ceil(span / 0.05)) + 1, 2))
        px, py, _ = held_arc(x, v, omega, times)
        states = np.column_stack([px, py])
        gaps = surface_clearance(states, times, list(obstacles), self.vehicle.radius)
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
