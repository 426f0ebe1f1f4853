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
Scan-only perception in the ROS-free simulator: simulated scans through the world model.

Under ``perception: scan`` the planner sees nothing but what :class:`ScanPerception` gives it:
each sensing step ray-casts a scan from the true state (:meth:`World.scan`), places it with the
odometry pose (noisy, as the planner's estimate) and the scanner's mount, and passes it through
the same :class:`~ugv_ps_planner.perception.world_model.WorldModel` the ROS node runs; the map
of the scenario, if any, is given to it once, at the start, as map_server would latch it.
"""

from __future__ import annotations

from typing import Any, List, Optional

import numpy as np

from .raycast import ScanSpec
from .scenario import Scenario
from .world import odometry, World
from ..core.datatypes import FloatArray, ObstacleObservation
from ..perception.world_model import WorldModel, WorldModelConfig


class ScanPerception:
    """The simulated scanner and the world model (see the module docstring)."""

    def __init__(self, spec: ScanSpec, model: WorldModel, noise: Any) -> None:
        self.spec = spec
        self.model = model
        self.noise = noise
        #: The last simulated scan (None before the first), for recording.
        self.last_scan: Any = None

    @classmethod
    def for_scenario(cls, scenario: Scenario, config: Any = None) -> Optional["ScanPerception"]:
        """Return the perception of a ``perception: scan`` or map scenario, else None."""
        if scenario.perception != "scan" and scenario.map_grid is None:
            return None
        settings = getattr(config, "world", None) or WorldModelConfig()
        model = WorldModel(settings)
        if scenario.map_grid is not None:
            model.set_map(scenario.map_grid)
        return cls(scenario.scan, model, scenario.noise)

    def sense(
        self, world: World, x: FloatArray, t: float, rng: np.random.Generator,
        scanning: bool = True,
    ) -> List[ObstacleObservation]:
        """Return the planner's obstacles after this step's scan (or the map alone)."""
        if scanning:
            scan = world.scan(self.spec, x, t, rng)
            self.last_scan = scan
            est = odometry(x, t, self.noise, rng)
            pose = self.spec.sensor_pose(np.array([est.x, est.y, est.yaw]))
            self.model.add_scan(scan, pose, t)
        return self.model.observations(t)
