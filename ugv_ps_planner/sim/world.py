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
The simulated world: the base, the true obstacles, and what the sensors report.

:class:`World` holds the true obstacles of a scenario: circles at constant velocity or on
piecewise-linear waypoint tracks (optionally appearing late), and static convex polygons.
:class:`DiffDriveBase` integrates ``(v, omega)`` commands through the vehicle model with the
commanded speeds reached at the acceleration limits, after an optional command latency.
:func:`observe` gives the noisy positions of the circles within the sensing range (never their
velocities or future waypoints) and the polygons as they are; :func:`odometry` a noisy state
estimate. Clearances use the true geometry, occupied map cells included; :meth:`World.scan`
ray-casts a simulated laser scan against all of it (:mod:`~ugv_ps_planner.sim.raycast`).
"""

from __future__ import annotations

import collections
import math
from typing import Any, Deque, List, Optional, Sequence, Tuple

import numpy as np

from .crowd import Crowd
from .raycast import ScanSpec, simulated_scan
from .scenario import ObstacleSpec
from ..core.datatypes import FloatArray, ObstacleObservation, StateEstimate
from ..models.vehicle import OMEGA, step_toward, V, VehicleParams, X, Y, YAW
from ..perception.occupancy import map_obstacle, OccupancyGrid, occupied_centres
from ..perception.scan import LaserScan


class DiffDriveBase:
    """The simulated base: rate-limited speeds, seed kinematics, optional command latency."""

    def __init__(self, start: FloatArray, vehicle: VehicleParams, latency: float = 0.0) -> None:
        self.x = np.asarray(start, dtype=float).copy()
        self.vehicle = vehicle
        self.latency = latency
        self._queue: Deque[Tuple[float, float, float]] = collections.deque()
        self._cmd = (float(self.x[V]), float(self.x[OMEGA]))

    def send(self, v: float, omega: float, now: float) -> None:
        """Queue a command; it takes effect ``latency`` seconds later."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise ValueError(f"non-finite command ({v}, {omega})")
        self._queue.append((now + self.latency, float(v), float(omega)))

    def step(self, now: float, dt: float) -> None:
        """Advance ``dt`` seconds (midpoint rule)."""
        while self._queue and self._queue[0][0] <= now + 1e-12:
            _, v, w = self._queue.popleft()
            veh = self.vehicle
            self._cmd = (
                float(np.clip(v, veh.speed_min, veh.v_max)),
                float(np.clip(w, -veh.omega_max, veh.omega_max)),
            )
        self.x = step_toward(self.x, self._cmd[0], self._cmd[1], dt, self.vehicle)


class World:
    """The true obstacles of a scenario (positions vectorised over the constant-velocity ones)."""

    def __init__(
        self, obstacles: Sequence[ObstacleSpec], grid: Optional[OccupancyGrid] = None,
        crowd: Optional[Crowd] = None,
    ) -> None:
        #: Reactive agents (:mod:`.crowd`), the last rows of :attr:`obstacles`.
        self.crowd = crowd
        agents = [] if crowd is None else [
            ObstacleSpec(float(p[0]), float(p[1]), float(r), 1e-9, 0.0, name=f"agent{i}")
            for i, (p, r) in enumerate(zip(crowd.pos, crowd.radii))
        ]
        self._first_agent = len(obstacles)
        self.obstacles = list(obstacles) + agents
        self.grid = grid
        self._occupied = None
        #: The map's occupied cells as one point set (None without a map), true geometry.
        self.map_cells = None
        if grid is not None:
            cells = np.asarray(grid.data).reshape(grid.height, grid.width)
            self._occupied = cells >= 65
            centres = occupied_centres(grid, 65, False)
            self.map_cells = map_obstacle(centres, grid.resolution) if len(centres) else None
        self.names = [o.name or f"#{i}" for i, o in enumerate(self.obstacles)]
        self._tracks = [i for i, o in enumerate(self.obstacles) if o.waypoints is not None]
        self._shapes = [(i, o.shape()) for i, o in enumerate(self.obstacles)
                        if o.static_shape is not None]
        self._circles = np.array([o.static_shape is None for o in self.obstacles], dtype=bool)
        self._base = np.array([[o.x, o.y, o.vx, o.vy] for o in self.obstacles]).reshape(-1, 4)
        self._radii = np.array([o.radius for o in self.obstacles], dtype=float)
        self._appear = np.array([o.appear_at for o in self.obstacles], dtype=float)

    def present(self, t: float) -> List[int]:
        """Return the indices of the obstacles that exist at ``t``."""
        return np.flatnonzero(self._appear <= t).tolist()

    def centres(self, t: float) -> FloatArray:
        """
        Centres of all obstacles at ``t`` (rows in obstacle order).

        Reactive agents are where the last :meth:`advance` left them (``t`` is the present).
        """
        out = self._base[:, :2] + self._base[:, 2:] * t
        for i in self._tracks:
            out[i] = self.obstacles[i].position(t)[0]
        if self.crowd is not None and len(self.crowd.pos):
            out[self._first_agent:] = self.crowd.pos
        return out

    def advance(self, dt: float, vehicle: FloatArray) -> None:
        """Move the reactive agents by one physics step, reacting to the vehicle's state."""
        if self.crowd is not None:
            self.crowd.advance(dt, np.asarray(vehicle, dtype=float)[:2])

    def clearance(self, position: FloatArray, t: float, vehicle_radius: float) -> float:
        """Minimum surface clearance of the vehicle at ``position`` to the present obstacles."""
        present = self._appear <= t
        best = math.inf
        circles = present & self._circles
        if circles.any():
            centres = self.centres(t)[circles]
            gaps = np.hypot(*(centres - position[:2]).T) - self._radii[circles]
            best = float(gaps.min())
        for i, shape in self._shapes:
            if present[i]:
                best = min(best, float(shape.clearance(position[None, :2], np.zeros(1))[0]))
        if self.map_cells is not None:
            best = min(best, float(self.map_cells.clearance(position[None, :2], np.zeros(1))[0]))
        return best - vehicle_radius

    def scan(
        self, spec: ScanSpec, x: FloatArray, t: float, rng: np.random.Generator
    ) -> LaserScan:
        """Return the scan the vehicle at ``x`` sees at ``t`` (true geometry, noisy ranges)."""
        present = self._appear <= t
        circles_mask = present & self._circles
        centres = self.centres(t)[circles_mask]
        circles = np.column_stack([centres, self._radii[circles_mask]]) if len(centres) else \
            np.zeros((0, 3))
        edges = []
        for i, shape in self._shapes:
            if present[i] and hasattr(shape, "vertices"):
                v = np.asarray(shape.vertices, dtype=float)
                edges.append(np.hstack([v, np.roll(v, -1, axis=0)]))
        edge_rows = np.vstack(edges) if edges else np.zeros((0, 4))
        grid = (self.grid, self._occupied) if self.grid is not None else None
        return simulated_scan(spec, spec.sensor_pose(x), t, circles, edge_rows, grid, rng)


def observe(
    world: World,
    x: FloatArray,
    t: float,
    sensing_range: float,
    noise: float,
    rng: np.random.Generator,
) -> List[ObstacleObservation]:
    """Noisy sightings of the present obstacles whose circle is within range of the vehicle."""
    out = []
    centres = world.centres(t)
    for i in world.present(t):
        ob = world.obstacles[i]
        cx, cy = centres[i]
        if math.hypot(cx - x[0], cy - x[1]) - ob.radius > sensing_range:
            continue
        if ob.static_shape is not None:  # a map-like static shape: reported exactly
            out.append(ObstacleObservation(world.names[i], float(cx), float(cy), ob.radius, t,
                                           ob.shape()))
            continue
        if noise > 0:
            cx, cy = cx + rng.normal(0.0, noise), cy + rng.normal(0.0, noise)
        out.append(ObstacleObservation(world.names[i], float(cx), float(cy), ob.radius, t))
    return out


def odometry(x: FloatArray, t: float, noise: Any, rng: np.random.Generator) -> StateEstimate:
    """Return a noisy state estimate (position and yaw noise; speeds exact, as from odometry)."""
    px, py, yaw = float(x[X]), float(x[Y]), float(x[YAW])
    if noise.odom_pos > 0:
        px += rng.normal(0.0, noise.odom_pos)
        py += rng.normal(0.0, noise.odom_pos)
    if noise.odom_yaw > 0:
        yaw += rng.normal(0.0, noise.odom_yaw)
    return StateEstimate(t, px, py, yaw, float(x[V]), float(x[OMEGA]))
