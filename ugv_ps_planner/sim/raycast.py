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
Simulated laser scans: rays cast against circles, convex polygons and an occupancy grid.

:class:`ScanSpec` is a scenario's ``scan:`` block (beams spread as a ROS driver reports them:
``angle_min = -fov/2``, ``angle_increment = fov / (beams - 1)``). :func:`cast_rays` returns the
range of the first surface along each ray (``inf`` for none within ``range_max``): circles in
closed form, polygon edges as ray-segment intersections, grid cells by marching at a quarter
cell. :func:`simulated_scan` adds Gaussian range noise and returns a
:class:`~ugv_ps_planner.perception.scan.LaserScan`, with ``+inf`` where nothing was hit
(REP 117).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Optional, Sequence, Tuple

import numpy as np

from ..core.datatypes import FloatArray
from ..perception.occupancy import OccupancyGrid
from ..perception.scan import LaserScan


@dataclass(frozen=True)
class ScanSpec:
    """A simulated scanner (the scenario's ``scan:`` block)."""

    beams: int = field(default=720, metadata={"doc": "Number of beams."})
    fov: float = field(default=4.71, metadata={"doc": "Field of view, rad."})
    range_max: float = field(default=10.0, metadata={"doc": "Largest range, m."})
    range_noise: float = field(default=0.01, metadata={"doc": "Range noise (1 sigma), m."})
    rate: float = field(default=10.0, metadata={"doc": "Scans per second, Hz."})
    mount: Tuple[float, float, float] = field(
        default=(0.0, 0.0, 0.0), metadata={"doc": "Sensor pose on the base (x, y, yaw)."}
    )
    range_min: float = field(default=0.05, metadata={"doc": "Smallest range, m."})

    @property
    def angle_increment(self) -> float:
        """Angle between beams, rad."""
        return self.fov / max(self.beams - 1, 1)

    def angles(self) -> FloatArray:
        """Beam angles in the sensor frame, rad."""
        return -self.fov / 2 + self.angle_increment * np.arange(self.beams)

    def sensor_pose(self, x: FloatArray) -> Tuple[float, float, float]:
        """Return the sensor's world pose for the vehicle state ``x``."""
        mx, my, myaw = self.mount
        c, s = math.cos(x[2]), math.sin(x[2])
        return (float(x[0] + c * mx - s * my), float(x[1] + s * mx + c * my),
                float(x[2] + myaw))


def cast_rays(
    origin: Sequence[float],
    angles: FloatArray,
    range_max: float,
    circles: FloatArray,
    edges: FloatArray,
    grid: Optional[Tuple[OccupancyGrid, np.ndarray]] = None,
) -> FloatArray:
    """
    Return the first-hit range of each ray, ``inf`` when nothing is within ``range_max``.

    Parameters
    ----------
    origin
        Ray origin (x, y).
    angles
        World angles of the rays, rad.
    range_max
        Largest range, m: anything farther is no return.
    circles
        ``(n, 3)`` rows ``x, y, radius``.
    edges
        ``(m, 4)`` rows ``x0, y0, x1, y1`` (polygon edges).
    grid
        An occupancy grid in the world frame (no rotation) and its boolean occupied mask
        ``(height, width)``.

    """
    ox, oy = float(origin[0]), float(origin[1])
    d = np.stack([np.cos(angles), np.sin(angles)], axis=1)
    best = np.full(len(angles), np.inf)
    if len(circles):
        rel = circles[:, :2] - np.array([ox, oy])
        b = d @ rel.T
        c = np.einsum("ij,ij->i", rel, rel) - circles[:, 2] ** 2
        disc = b * b - c[None, :]
        root = np.sqrt(np.maximum(disc, 0.0))
        t = np.where(c[None, :] < 0.0, 0.0, b - root)  # inside a circle: range 0
        t = np.where((disc >= 0.0) & (b + root >= 0.0) & (t >= 0.0), t, np.inf)
        best = np.minimum(best, t.min(axis=1))
    if len(edges):
        p = edges[:, :2] - np.array([ox, oy])
        e = edges[:, 2:] - edges[:, :2]
        denom = d[:, 0:1] * e[None, :, 1] - d[:, 1:2] * e[None, :, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (p[None, :, 0] * e[None, :, 1] - p[None, :, 1] * e[None, :, 0]) / denom
            u = (p[None, :, 0] * d[:, 1:2] - p[None, :, 1] * d[:, 0:1]) / denom
        ok = (np.abs(denom) > 1e-12) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
        best = np.minimum(best, np.where(ok, t, np.inf).min(axis=1))
    if grid is not None:
        best = np.minimum(best, _march(ox, oy, d, range_max, *grid))
    return np.where(best <= range_max, best, np.inf)


def _march(
    ox: float, oy: float, d: FloatArray, range_max: float, grid: OccupancyGrid,
    occupied: np.ndarray,
) -> FloatArray:
    """Return the range of the first occupied cell along each ray (quarter-cell steps)."""
    res = grid.resolution
    steps = np.arange(0.0, range_max + res, res / 4)
    xs = ox + d[:, 0:1] * steps[None, :] - grid.origin[0]
    ys = oy + d[:, 1:2] * steps[None, :] - grid.origin[1]
    cols = np.floor(xs / res).astype(np.int64)
    rows = np.floor(ys / res).astype(np.int64)
    inside = (cols >= 0) & (cols < grid.width) & (rows >= 0) & (rows < grid.height)
    hit = np.zeros_like(inside)
    hit[inside] = occupied[rows[inside], cols[inside]]
    first = np.argmax(hit, axis=1)
    return np.where(hit.any(axis=1), steps[first], np.inf)


def simulated_scan(
    spec: ScanSpec,
    pose: Tuple[float, float, float],
    stamp: float,
    circles: FloatArray,
    edges: FloatArray,
    grid: Optional[Tuple[OccupancyGrid, np.ndarray]],
    rng: np.random.Generator,
    frame_id: str = "laser",
) -> LaserScan:
    """Return a noisy scan seen from the sensor ``pose`` (``+inf`` for no return)."""
    angles = spec.angles()
    ranges = cast_rays(pose[:2], angles + pose[2], spec.range_max, circles, edges, grid)
    hit = np.isfinite(ranges)
    if spec.range_noise > 0.0:
        ranges[hit] = ranges[hit] + rng.normal(0.0, spec.range_noise, int(hit.sum()))
    ranges[hit] = np.clip(ranges[hit], spec.range_min, spec.range_max)
    return LaserScan(stamp, float(angles[0]), spec.angle_increment, spec.range_min,
                     spec.range_max, ranges, frame_id, float(angles[-1]))
