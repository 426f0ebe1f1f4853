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
Occupancy grids (``nav_msgs/OccupancyGrid``, map_server maps): checks, bounds, occupied cells.

:class:`OccupancyGrid` is the ROS-free form. :func:`check_grid` refuses a grid that cannot be
used, with the reason: a resolution that is not positive, a data length that does not match
``width x height``, or more than ``MAX_MAP_CELLS`` cells (a 20,000 x 20,000 grid would need
400 M cells; the bound keeps a map's memory and decoding time to what a vehicle computer
spares). :func:`occupied_centres` returns the centres of the occupied cells in the planning
frame (``occupied`` at or above a threshold; unknown cells, ``-1``, as free or occupied), which
:func:`map_obstacle` turns into a point-set obstacle whose discs cover the cells.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional, Tuple

import numpy as np

from ..core.datatypes import FloatArray, Workspace
from ..obstacles.points import PointSetObstacle

#: Most cells a map may have (a 0.05 m map of 250 m x 250 m).
MAX_MAP_CELLS = 25_000_000


@dataclass(frozen=True)
class OccupancyGrid:
    """
    An occupancy grid: row-major cells, ``-1`` unknown, 0..100 occupancy.

    ``origin`` is the pose of cell (0, 0)'s corner in the map frame (x, y, yaw).
    """

    resolution: float
    width: int
    height: int
    origin: Tuple[float, float, float]
    data: np.ndarray
    stamp: float = 0.0
    frame_id: str = ""


def check_grid(grid: OccupancyGrid, max_cells: int = MAX_MAP_CELLS) -> Optional[str]:
    """Return why ``grid`` cannot be used, or None when it can."""
    if not (math.isfinite(grid.resolution) and grid.resolution > 0.0):
        return f"resolution must be > 0 (got {grid.resolution:g})"
    if grid.width <= 0 or grid.height <= 0:
        return f"empty grid ({grid.width} x {grid.height})"
    cells = int(grid.width) * int(grid.height)
    if cells > max_cells:
        return (f"{grid.width} x {grid.height} = {cells} cells is over the bound of "
                f"{max_cells} (MAX_MAP_CELLS)")
    if len(grid.data) != cells:
        return f"data has {len(grid.data)} cells, width x height is {cells}"
    if not all(math.isfinite(v) for v in grid.origin):
        return "non-finite origin"
    return None


def occupied_centres(
    grid: OccupancyGrid,
    threshold: int = 65,
    unknown_occupied: bool = False,
    offset: Tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> FloatArray:
    """
    Return the centres of the occupied cells in the planning frame, shape ``(n, 2)``.

    ``offset`` places the map frame in the planning frame (x, y, yaw).
    """
    cells = np.asarray(grid.data).reshape(grid.height, grid.width)
    occupied = cells >= threshold
    if unknown_occupied:
        occupied |= cells < 0
    rows, cols = np.nonzero(occupied)
    local = np.stack([(cols + 0.5) * grid.resolution, (rows + 0.5) * grid.resolution], axis=1)
    ox, oy, oyaw = grid.origin
    in_map = _transform(local, ox, oy, oyaw)
    return _transform(in_map, *offset)


def extent_of(
    grid: OccupancyGrid, offset: Tuple[float, float, float] = (0.0, 0.0, 0.0)
) -> Workspace:
    """
    Return the axis-aligned extent of ``grid`` in the planning frame.

    The grid's four corners are placed by its ``origin`` and then by ``offset`` (the map
    frame's pose in the planning frame, ``map.offset_*``).
    """
    w, h = grid.width * grid.resolution, grid.height * grid.resolution
    corners = np.array([[0.0, 0.0], [w, 0.0], [w, h], [0.0, h]])
    return Workspace.spanning(_transform(_transform(corners, *grid.origin), *offset))


def map_obstacle(centres: FloatArray, resolution: float, ident: str = "map") -> PointSetObstacle:
    """Return the point set of occupied cells (discs of half a cell diagonal cover them)."""
    return PointSetObstacle(centres, resolution / math.sqrt(2.0), ident=ident)


def _transform(points: FloatArray, x: float, y: float, yaw: float) -> FloatArray:
    """Return ``points`` rotated by ``yaw`` and moved by ``(x, y)``."""
    c, s = math.cos(yaw), math.sin(yaw)
    return points @ np.array([[c, s], [-s, c]]) + np.array([x, y])
