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

Every intervention is counted (``monitor_slowdowns``, ``monitor_stops`` in the planner's
statistics and ``/diagnostics``). Commands never grow: the monitor only scales them down.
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

    def __post_init__(self) -> None:
        validate_settings(self)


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
    ) -> Tuple[float, float]:
        """
        Return the command to send from state ``x`` (``x, y, yaw``, ...).

        ``raw`` holds the latest raw observations. Movers (moving circles, or circles with a
        growth rate) are skipped (module docstring); everything else is taken as it is.
        """
        cfg = self.config
        v, omega = float(command[0]), float(command[1])
        if not cfg.enabled or not raw or not (math.isfinite(v) and math.isfinite(omega)):
            return v, omega
        obstacles = [ob for ob in raw if not _moving(ob)]
        if not obstacles:
            return v, omega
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

    def _rollout_clearance(
        self, x: FloatArray, v: float, omega: float, obstacles: Sequence[Obstacle], span: float
    ) -> float:
        """Return the smallest clearance of the footprint over ``span`` s at a held command."""
        times = np.linspace(0.0, span, max(int(math.ceil(span / 0.05)) + 1, 2))
        yaw = x[2] + omega * times
        if abs(omega) > 1e-6:
            px = x[0] + v / omega * (np.sin(yaw) - math.sin(x[2]))
            py = x[1] - v / omega * (np.cos(yaw) - math.cos(x[2]))
        else:
            px = x[0] + v * math.cos(x[2]) * times
            py = x[1] + v * math.sin(x[2]) * times
        states = np.column_stack([px, py])
        gaps = surface_clearance(states, times, list(obstacles), self.vehicle.radius)
        return float(gaps.min()) if gaps.size else math.inf


def _moving(ob: Obstacle) -> bool:
    """Whether a raw observation is of a mover (a circle with a growth rate, or moving)."""
    return isinstance(ob, CircleObstacle) and (ob.growth > 0.0 or ob.moving)
