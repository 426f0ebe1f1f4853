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
Grid routes around static obstacles of any shape: a cost-to-go field and a shortest polyline.

The receding-horizon planner needs two things the local NLP cannot give it: a homotopy class to
start a cold solve in (a straight line through a cluttered field or along a corridor is a poor
guess), and a cost-to-go for a bounded horizon that does not lure the vehicle into a dead end
behind an obstacle. Both come from a Dijkstra distance field on an 8-connected occupancy grid
of the static obstacles (each rasterised by its own shape), grown by the vehicle radius and a
margin (the idea of Choi's route corridors). The route is the steepest descent of that field,
shortened by line-of-sight string pulling.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Callable, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from ..core.datatypes import FloatArray, Workspace
from ..obstacles.base import Obstacle
from ..obstacles.circle import CircleObstacle, segment_circle_gaps


def polyline_arc(points: FloatArray) -> FloatArray:
    """Return the cumulative length at each vertex of the polyline ``points``."""
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))])


@dataclass
class Route:
    """A polyline from the start to the goal and the field it came from."""

    points: FloatArray
    length: float
    blocked: bool
    #: The route follows a global path (:mod:`.guide`), not the grid router's own search.
    guided: bool = False
    #: The clearance its legs were searched with, m (NaN: not known, e.g. a global path).
    clearance: float = math.nan

    def chord_reach(self, tolerance: float) -> float:
        """
        Return the farthest distance along the route whose chord from the start stays close.

        Close: within ``tolerance`` of every vertex before it (the whole length when the route
        is that straight).
        """
        pts = self.points
        arc = polyline_arc(pts)
        for k in range(2, len(pts)):
            d = pts[k] - pts[0]
            norm = float(np.hypot(*d))
            if norm < 1e-9:
                continue
            inner = pts[1:k] - pts[0]
            off = np.abs(inner[:, 0] * d[1] - inner[:, 1] * d[0]) / norm
            if float(off.max()) > tolerance:
                return float(arc[k - 1])
        return float(arc[-1])

    def point_at(self, distance: float) -> FloatArray:
        """Return the point ``distance`` metres along the route (clamped to its ends)."""
        seg = np.hypot(*np.diff(self.points, axis=0).T)
        arc = np.concatenate([[0.0], np.cumsum(seg)])
        d = float(np.clip(distance, 0.0, arc[-1]))
        return np.array(
            [np.interp(d, arc, self.points[:, 0]), np.interp(d, arc, self.points[:, 1])]
        )

    def remaining_after(self, distance: float) -> float:
        """Route length left after ``distance`` metres."""
        return max(self.length - distance, 0.0)


#: Segments checked against the circles per batch (bounds the (segments, circles) arrays).
SEGMENT_BATCH = 4096
#: Shortcuts tested per call when a grid route is pulled tight.
PULL_BATCH = 8


#: A roomy route is preferred unless it is longer than this many times a tight one (and a
#: tight one is searched for only when the roomy one is longer than this many times the line).
ROUTE_DETOUR = 1.1


def roomy_or_tight(
    roomy: Optional["Route"], straight: float, tight: Callable[[], Optional["Route"]],
    detour: float = ROUTE_DETOUR,
) -> Optional["Route"]:
    """
    Return the roomy route, or the tight one where going round costs more than ``detour``.

    ``tight`` is searched only when ``roomy`` is missing or longer than ``detour`` times the
    ``straight`` line (no tight route can be shorter than the line): a narrow gap beats the
    way round a wall, while room is kept where it costs little.
    """
    if roomy is not None and roomy.length <= detour * straight:
        return roomy
    found = tight()
    if found is None or (roomy is not None and roomy.length <= detour * found.length):
        return roomy
    return found


def segments_clear(
    starts: FloatArray, ends: FloatArray, obstacles: Sequence[Obstacle], clearance: float
) -> NDArray[np.bool_]:
    """Return, per segment ``starts[k] -> ends[k]``, whether it keeps ``clearance`` from all."""
    p = np.asarray(starts, dtype=float).reshape(-1, 2)
    q = np.asarray(ends, dtype=float).reshape(-1, 2)
    ok = np.ones(len(p), dtype=bool)
    circles = [o for o in obstacles if isinstance(o, CircleObstacle)]
    if circles:
        centres = np.array([[o.x, o.y] for o in circles])
        radii = np.array([o.radius for o in circles])
        for k in range(0, len(p), SEGMENT_BATCH):
            gaps = segment_circle_gaps(
                p[k:k + SEGMENT_BATCH], q[k:k + SEGMENT_BATCH], centres, radii
            )
            ok[k:k + SEGMENT_BATCH] = np.all(gaps >= clearance, axis=1)
    for ob in obstacles:
        if not isinstance(ob, CircleObstacle) and ok.any():
            ok[ok] = np.asarray(ob.segment_distance(p[ok], q[ok], clearance)) >= clearance
    return ok


def segment_clear(
    p: FloatArray, q: FloatArray, obstacles: Sequence[Obstacle], clearance: float
) -> bool:
    """Return True when the segment ``p -> q`` keeps ``clearance`` from every obstacle."""
    return bool(segments_clear(p, q, obstacles, clearance)[0]) if obstacles else True


class GridRouter:
    """
    Shortest routes on an 8-connected occupancy grid of static obstacles.

    Every leg between two neighbouring grid points keeps the clearance, not only the grid
    points: legs near an obstacle (an end within ``clearance + resolution / sqrt(2)``) are
    checked exactly; farther legs are clear because each point of a leg is within half a
    diagonal of one of its ends.

    Parameters
    ----------
    workspace : Workspace
        Bounds of the grid.
    resolution : float
        Cell size, m.
    clearance : float
        Inflation of every circle (vehicle radius plus a margin), m.

    """

    def __init__(
        self, workspace: Workspace, resolution: float = 0.5, clearance: float = 0.6
    ) -> None:
        if resolution <= 0 or not math.isfinite(resolution):
            raise ValueError(f"resolution must be > 0, got {resolution}")
        self.workspace = workspace
        self.resolution = float(resolution)
        self.clearance = float(clearance)
        self.nx, self.ny = self.grid_shape(workspace, resolution)
        xs = workspace.x_min + np.arange(self.nx) * resolution
        ys = workspace.y_min + np.arange(self.ny) * resolution
        self._gx, self._gy = np.meshgrid(xs, ys, indexing="ij")

    @staticmethod
    def grid_shape(workspace: Workspace, resolution: float) -> Tuple[int, int]:
        """Return the number of grid points along x and y for a workspace and cell size."""
        nx = max(int(math.ceil((workspace.x_max - workspace.x_min) / resolution)) + 1, 2)
        ny = max(int(math.ceil((workspace.y_max - workspace.y_min) / resolution)) + 1, 2)
        return nx, ny

    @classmethod
    def cell_count(cls, workspace: Workspace, resolution: float) -> int:
        """Return how many cells the grid of a workspace has (its memory and time cost)."""
        nx, ny = cls.grid_shape(workspace, resolution)
        return nx * ny

    def _cell(self, point: Sequence[float]) -> Tuple[int, int]:
        i = int(round((point[0] - self.workspace.x_min) / self.resolution))
        j = int(round((point[1] - self.workspace.y_min) / self.resolution))
        return min(max(i, 0), self.nx - 1), min(max(j, 0), self.ny - 1)

    def occupancy(
        self,
        obstacles: Sequence[Obstacle],
        pad: Optional[float] = None,
        within: Optional[NDArray[np.bool_]] = None,
    ) -> NDArray[np.bool_]:
        """
        Boolean grid: True where a grid point is inside an obstacle grown by ``pad``.

        ``within``, the grid grown by a larger pad, limits the test to its True points (an
        obstacle grown less lies inside the same obstacle grown more): the same grid, with the
        grid points far from everything left out of the queries.
        """
        grow = self.clearance if pad is None else pad
        gx, gy = (self._gx, self._gy) if within is None else (self._gx[within], self._gy[within])
        inside = np.zeros(gx.shape, dtype=bool)
        for ob in obstacles:
            inside |= ob.occupancy(gx, gy, grow)
        if within is None:
            return inside
        occ = np.zeros((self.nx, self.ny), dtype=bool)
        occ[within] = inside
        return occ

    def _nearest_reachable(
        self, start: FloatArray, field: FloatArray
    ) -> Optional[Tuple[int, int]]:
        """
        Return the reachable grid point nearest ``start`` when the start is in the inflation.

        A start inside the grown obstacles (the vehicle closer than the clearance) routes from
        the nearest point that reaches the goal, if that point is within the inflation's reach
        (twice the clearance plus a diagonal). A start in free space whose region does not
        reach the goal (a wall across the workspace) gets None: there is no route.
        """
        reachable = np.argwhere(np.isfinite(field))
        if reachable.size == 0:
            return None
        points = np.column_stack([self._gx[tuple(reachable.T)], self._gy[tuple(reachable.T)]])
        gaps = np.hypot(*(points - start[None, :]).T)
        best = int(np.argmin(gaps))
        if gaps[best] > 2.0 * self.clearance + math.sqrt(2.0) * self.resolution:
            return None
        return int(reachable[best][0]), int(reachable[best][1])

    def distance_field(
        self,
        goal: Sequence[float],
        occupied: NDArray[np.bool_],
        near: Optional[NDArray[np.bool_]] = None,
        obstacles: Sequence[Obstacle] = (),
    ) -> FloatArray:
        """
        Geodesic distance to ``goal`` over free cells (inf where unreachable).

        A leg with an end in ``near`` is kept only if it keeps the clearance from
        ``obstacles`` (see the class docstring).
        """
        free = ~occupied
        gx, gy = self._gx.ravel(), self._gy.ravel()
        gi, gj = self._cell(goal)
        free[gi, gj] = True
        index = np.arange(self.nx * self.ny).reshape(self.nx, self.ny)
        rows, cols, weights = [], [], []
        for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
            i0, i1 = max(0, -di), self.nx - max(0, di)
            j0, j1 = max(0, -dj), self.ny - max(0, dj)
            a = index[i0:i1, j0:j1]
            b = index[i0 + di:i1 + di, j0 + dj:j1 + dj]
            fa = free.ravel()[a.ravel()]
            fb = free.ravel()[b.ravel()]
            ok = fa & fb
            if near is not None and obstacles:
                ia, ib = a.ravel(), b.ravel()
                check = ok & (near.ravel()[ia] | near.ravel()[ib])
                starts = np.column_stack([gx[ia[check]], gy[ia[check]]])
                ends = np.column_stack([gx[ib[check]], gy[ib[check]]])
                ok[check] = segments_clear(starts, ends, obstacles, self.clearance)
            rows.append(a.ravel()[ok])
            cols.append(b.ravel()[ok])
            weights.append(np.full(int(ok.sum()), self.resolution * math.hypot(di, dj)))
        r = np.concatenate(rows)
        c = np.concatenate(cols)
        w = np.concatenate(weights)
        graph = coo_matrix((w, (r, c)), shape=(self.nx * self.ny,) * 2).tocsr()
        dist = dijkstra(graph, directed=False, indices=index[gi, gj])
        return dist.reshape(self.nx, self.ny)

    def route(
        self, start: Sequence[float], goal: Sequence[float], obstacles: Sequence[Obstacle]
    ) -> Optional[Route]:
        """
        Shortest polyline from ``start`` to ``goal`` around ``obstacles`` (None if blocked).

        When the straight segment is clear it is returned as is, without building the grid.
        """
        p0 = np.asarray(start[:2], dtype=float)
        p1 = np.asarray(goal[:2], dtype=float)
        statics = [o for o in obstacles if not o.moving]
        if segment_clear(p0, p1, statics, self.clearance):
            return Route(np.array([p0, p1]), float(np.hypot(*(p1 - p0))), blocked=False,
                         clearance=self.clearance)
        near = self.occupancy(statics, self.clearance + self.resolution / math.sqrt(2.0))
        occupied = self.occupancy(statics, within=near)
        field = self.distance_field(p1, occupied, near, statics)
        cell = self._cell(p0)
        if not np.isfinite(field[cell]):
            cell = self._nearest_reachable(p0, field)
            if cell is None:
                return None
        cells = [cell]
        goal_cell = self._cell(p1)
        for _ in range(self.nx * self.ny):
            if cells[-1] == goal_cell:
                break
            i, j = cells[-1]
            best, best_val = None, field[i, j]
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    ni, nj = i + di, j + dj
                    if (
                        (di or dj)
                        and 0 <= ni < self.nx
                        and 0 <= nj < self.ny
                        and field[ni, nj] < best_val
                    ):
                        best, best_val = (ni, nj), field[ni, nj]
            if best is None:
                return None
            cells.append(best)
        pts = np.array([[self._gx[c], self._gy[c]] for c in cells])
        pts = np.vstack([p0, pts[1:-1], p1]) if len(pts) > 2 else np.array([p0, p1])
        pulled = self._string_pull(pts, statics)
        return Route(pulled, float(np.hypot(*np.diff(pulled, axis=0).T).sum()), blocked=True,
                     clearance=self.clearance)

    def _string_pull(self, pts: FloatArray, obstacles: Sequence[Obstacle]) -> FloatArray:
        """
        Drop intermediate points while the shortcut stays clear.

        From each kept point, the farthest later point it sees in a straight line (keeping
        the clearance) is kept next. The shortcuts are tested ``PULL_BATCH`` at a time, from
        the farthest, in one :func:`segments_clear` call each: the same points as one test per
        shortcut, with a fraction of the calls.
        """
        clearance = self.clearance * 0.999
        out = [pts[0]]
        i = 0
        while i < len(pts) - 1:
            j = i + 1
            for top in range(len(pts) - 1, i + 1, -PULL_BATCH):
                ends = np.arange(top, max(top - PULL_BATCH, i + 1), -1)
                clear = segments_clear(np.repeat(pts[i:i + 1], len(ends), axis=0), pts[ends],
                                       obstacles, clearance)
                if clear.any():
                    j = int(ends[int(np.argmax(clear))])
                    break
            out.append(pts[j])
            i = j
        return np.array(out)
