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
The planner's workspace: a fixed box, the map's extent, or a window that moves with the vehicle.

The workspace bounds every plan (the NLP's position bounds, the fallbacks' manoeuvres) and is
the route grid's extent. :class:`WorkspacePolicy` decides it from ``workspace.mode``:

* ``fixed`` -- the ``bounds.*`` box, as given (default +-50 m);
* ``map`` -- the map's extent (its corners in the planning frame), grown to hold the vehicle
  and the goal; before a map arrives, and when the extent's route grid would exceed the cell
  bound, a window inside it;
* ``window`` -- the bounding box of the vehicle, the goal and the global path, padded by
  ``workspace.margin``. It moves when the vehicle or the goal comes within half the margin of
  its edge, or when it is more than four times the area it needs. A window whose route grid
  would exceed the cell bound is cut to the bound: it keeps the vehicle with the margin and
  reaches as far towards the goal (or along the global path) as it can;
* ``auto`` (the default) -- ``fixed`` when a box was given (``bounds.*`` set, a scenario's
  ``bounds:``), else ``map`` when a map is given, else ``window``.

A given box is also the outer limit of ``map`` and ``window``. The policy is pure geometry
(no ROS, no solver): the planner asks it for the workspace each cycle and rebuilds its route
grid only when the answer changes.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Tuple

import numpy as np

from .route import GridRouter
from ..core.datatypes import COORDINATE_RANGE, FloatArray, Workspace
from ..core.settings import setting, validate_settings

#: Workspace modes (``workspace.mode``).
WORKSPACE_MODES = ("auto", "fixed", "map", "window")
#: Bound on the route grid of the planner (cells): about 50 MB while it is built.
MAX_ROUTE_CELLS = 250_000
#: The box that stands for "no box given" (the outer limit of a window), m.
UNBOUNDED = Workspace(-COORDINATE_RANGE, COORDINATE_RANGE, -COORDINATE_RANGE, COORDINATE_RANGE)
#: A window is rebuilt when it is more than this multiple of the area it needs.
SHRINK_FACTOR = 4.0
#: A goal walled off inside the window widens its margin up to this factor (doubling).
MAX_WIDEN = 8.0


@dataclass
class WorkspaceSettings:
    """How the planner's workspace is chosen (ROS parameters ``workspace.*``)."""

    mode: str = setting(
        "auto",
        "Where plans may go: fixed (the bounds.* box), map (the map's extent), window (a box "
        "round the vehicle, the goal and the global path that moves with them) or auto (fixed "
        "when bounds.* are set, else map when a map is given, else window).",
        choices=WORKSPACE_MODES,
    )
    margin: float = setting(
        20.0,
        "Window: room kept round the vehicle, the goal and the global path, m (the window "
        "moves when one of them comes within half of it).",
        low=2.0,
        high=1000.0,
    )

    def __post_init__(self) -> None:
        validate_settings(self, "workspace.")


def intersect(a: Workspace, b: Workspace) -> Optional[Workspace]:
    """Return the intersection of two boxes, or None when they do not overlap."""
    x0, x1 = max(a.x_min, b.x_min), min(a.x_max, b.x_max)
    y0, y1 = max(a.y_min, b.y_min), min(a.y_max, b.y_max)
    if x0 >= x1 or y0 >= y1:
        return None
    return Workspace(x0, x1, y0, y1)


def covers(a: Workspace, b: Workspace) -> bool:
    """Return True when box ``a`` contains box ``b``."""
    return (a.x_min <= b.x_min and b.x_max <= a.x_max and a.y_min <= b.y_min
            and b.y_max <= a.y_max)


def area(box: Workspace) -> float:
    """Return the area of a box, m^2."""
    return (box.x_max - box.x_min) * (box.y_max - box.y_min)


def largest_side(resolution: float, other: float = math.inf) -> float:
    """
    Return the longest side a box may have within the cell bound, given its other side.

    With ``other`` infinite (or too long itself), the side of the largest square.
    """
    square = (math.isqrt(MAX_ROUTE_CELLS) - 2) * resolution
    if not math.isfinite(other) or other >= square:
        return square
    points_other = int(math.ceil(other / resolution)) + 1
    return (MAX_ROUTE_CELLS // points_other - 2) * resolution


def ahead_point(points: FloatArray, reach: float) -> FloatArray:
    """
    Return the point ``reach`` ahead of ``points[0]`` towards the first point beyond it.

    ``points[0]`` is the vehicle and the rest the goal or the path ahead, in order; when no
    point is that far, the last one.
    """
    start = points[0]
    gaps = np.hypot(*(points[1:] - start).T)
    far = np.flatnonzero(gaps >= reach)
    if not len(far):
        return points[-1]
    i = int(far[0]) + 1
    return start + reach * (points[i] - start) / max(float(gaps[i - 1]), 1e-12)


def _cut_axis(keep: float, aim: float, lo: float, hi: float, side: float, margin: float
              ) -> Tuple[float, float]:
    """Cut ``[lo, hi]`` to ``side``: keep ``keep`` with ``margin``, reach towards ``aim``."""
    if hi - lo <= side:
        return lo, hi
    if aim >= keep:
        start = max(lo, min(keep - margin, hi - side))
        return start, start + side
    end = min(hi, max(keep + margin, lo + side))
    return end - side, end


def window(
    vehicle: Sequence[float], points: FloatArray, margin: float, resolution: float,
    outer: Workspace = UNBOUNDED, aim: Optional[Sequence[float]] = None,
) -> Workspace:
    """
    Return the window round ``vehicle`` and ``points`` padded by ``margin``, within the bound.

    The window lies inside ``outer`` and its route grid at ``resolution`` has at most
    ``MAX_ROUTE_CELLS`` cells: when the padded box is larger, it is cut so that it keeps the
    vehicle with the margin and reaches as far towards ``aim`` (default: the last point) as
    it can.
    """
    v = np.asarray(vehicle, dtype=float)[:2]
    pts = np.vstack([v[None, :], np.asarray(points, dtype=float).reshape(-1, 2)])
    box = (intersect(Workspace.spanning(pts, margin), outer)
           or Workspace.spanning(v[None, :], margin))
    if GridRouter.cell_count(box, resolution) <= MAX_ROUTE_CELLS:
        return box
    target = np.asarray(aim if aim is not None else pts[-1], dtype=float)[:2]
    width, height = box.x_max - box.x_min, box.y_max - box.y_min
    # Cut the longer side first, keeping as much of the shorter one as the bound allows.
    if width >= height:
        y0, y1 = _cut_axis(v[1], target[1], box.y_min, box.y_max, largest_side(resolution),
                           margin)
        x0, x1 = _cut_axis(v[0], target[0], box.x_min, box.x_max,
                           largest_side(resolution, y1 - y0), margin)
    else:
        x0, x1 = _cut_axis(v[0], target[0], box.x_min, box.x_max, largest_side(resolution),
                           margin)
        y0, y1 = _cut_axis(v[1], target[1], box.y_min, box.y_max,
                           largest_side(resolution, x1 - x0), margin)
    return Workspace(x0, x1, y0, y1)


class WorkspacePolicy:
    """
    Decides the planner's workspace (see the module docstring).

    Parameters
    ----------
    settings : WorkspaceSettings
        Mode and window margin.
    box : Workspace or None
        The given ``bounds.*`` box; None when none was given.
    resolution : float
        The route grid's cell size, m (the window keeps its grid within the cell bound).
    pad : float
        Room kept round the vehicle and the goal in a map's extent, m.

    """

    def __init__(
        self, settings: WorkspaceSettings, box: Optional[Workspace], resolution: float,
        pad: float = 1.0,
    ) -> None:
        self.settings = settings
        self.box = box
        self.resolution = float(resolution)
        self.pad = float(pad)
        #: The map's extent in the planning frame (None: no map).
        self.map_extent: Optional[Workspace] = None
        #: How many times the workspace changed.
        self.moves = 0
        #: The window's margin factor (doubled by :meth:`widen`, reset by :meth:`reset_margin`).
        self.widening = 1.0
        #: The workspace in use is a moving window (not a fixed box or a map's extent).
        self.windowed = False
        self._placed = False
        #: The workspace in use (before the first update: the box, or a window at the origin).
        self.current: Workspace = box or Workspace()
        self.current = self.propose((0.0, 0.0), None)

    @property
    def mode(self) -> str:
        """Return the mode in effect: ``fixed``, ``map`` or ``window`` (``auto`` resolved)."""
        mode = self.settings.mode
        if mode == "auto":
            if self.box is not None:
                return "fixed"
            return "map" if self.map_extent is not None else "window"
        if mode == "map" and self.map_extent is None:
            return "window"  # until a map arrives
        return mode

    @property
    def outer(self) -> Workspace:
        """Return the limit every workspace stays in: the given box, or none."""
        return self.box or UNBOUNDED

    @property
    def limit(self) -> Optional[Workspace]:
        """Return the box a goal must lie in: the given one (+-50 m in ``fixed`` mode), or None."""
        if self.box is not None:
            return self.box
        return Workspace() if self.settings.mode == "fixed" else None

    def set_map_extent(self, extent: Optional[Workspace]) -> None:
        """Take the extent of a new map (None: no map)."""
        self.map_extent = extent

    def propose(
        self, vehicle: Sequence[float], goal: Optional[Sequence[float]],
        path: Optional[FloatArray] = None,
    ) -> Workspace:
        """Return the workspace for this cycle (a new one only when the current one must go)."""
        return self._choose(vehicle, goal, path)[0]

    def _choose(
        self, vehicle: Sequence[float], goal: Optional[Sequence[float]],
        path: Optional[FloatArray],
    ) -> Tuple[Workspace, bool]:
        """Return this cycle's workspace and whether it is a moving window (see propose)."""
        mode = self.mode
        if mode == "fixed":
            return self.box or Workspace(), False
        pts = [np.asarray(vehicle, dtype=float)[None, :2]]
        if path is not None and len(path):
            pts.append(np.asarray(path, dtype=float).reshape(-1, 2))
        if goal is not None:
            pts.append(np.asarray(goal, dtype=float)[None, :2])
        points = np.vstack(pts)
        if mode == "map":
            assert self.map_extent is not None
            # The extent, grown to hold the vehicle and the goal (a map smaller than the run).
            need = Workspace.spanning(np.vstack([points[:1], points[-1:]]), self.pad)
            extent = Workspace(
                min(self.map_extent.x_min, need.x_min), max(self.map_extent.x_max, need.x_max),
                min(self.map_extent.y_min, need.y_min), max(self.map_extent.y_max, need.y_max),
            )
            extent = intersect(extent, self.outer) or extent
            if GridRouter.cell_count(extent, self.resolution) <= MAX_ROUTE_CELLS:
                return extent, False
            return self._moving(points, extent), True
        return self._moving(points, self.outer), True

    @property
    def margin(self) -> float:
        """Return the window's margin now: ``workspace.margin`` times the widening."""
        return self.settings.margin * self.widening

    def widen(
        self, vehicle: Sequence[float], goal: Optional[Sequence[float]],
        path: Optional[FloatArray] = None,
    ) -> Optional[Workspace]:
        """
        Double the window's margin (a goal walled off inside it); return the new window.

        None when nothing changes: a fixed box or a map's extent, the widening at
        ``MAX_WIDEN``, or a window already at the cell bound or its outer box.
        """
        if not self.windowed or self.widening >= MAX_WIDEN:
            return None
        self.widening *= 2.0
        self._placed = False  # a new window, not the one the hysteresis would keep
        return self.update(vehicle, goal, path)

    def reset_margin(self) -> None:
        """Go back to ``workspace.margin`` (a new goal)."""
        self.widening = 1.0

    def _moving(self, points: FloatArray, outer: Workspace) -> Workspace:
        """
        Return the moving window in ``outer``: the current one while it still does.

        The current window stays while it covers the points padded by half the margin and is
        at most ``SHRINK_FACTOR`` times the area needed. A window cut to the cell bound stays
        while it covers, padded by half the margin, the vehicle and the point up to two margins
        ahead of it (towards the first point beyond that reach: the goal, or the path; less
        in a window too small for it).
        """
        margin = self.margin
        cur = self.current
        need = window(points[0], points[1:], margin, self.resolution, outer)
        if not self._placed:
            return need  # the first window (the one before stands for no position yet)
        padded = intersect(Workspace.spanning(points, margin), outer)
        if padded is not None and GridRouter.cell_count(padded, self.resolution) > MAX_ROUTE_CELLS:
            side = min(need.x_max - need.x_min, need.y_max - need.y_min)
            reach = float(np.clip(side - 2.5 * margin, 0.0, 2.0 * margin))
            keep = np.vstack([points[:1], ahead_point(points, reach)[None, :]])
            core = intersect(Workspace.spanning(keep, 0.5 * margin), outer)
            return cur if core is not None and covers(cur, core) and covers(outer, cur) else need
        core = window(points[0], points[1:], 0.5 * margin, self.resolution, outer)
        if covers(cur, core) and covers(outer, cur) and area(cur) <= SHRINK_FACTOR * area(need):
            return cur
        return need

    def update(
        self, vehicle: Sequence[float], goal: Optional[Sequence[float]],
        path: Optional[FloatArray] = None,
    ) -> Optional[Workspace]:
        """Move to this cycle's workspace; return it when it changed, else None."""
        ws, self.windowed = self._choose(vehicle, goal, path)
        self._placed = True
        if ws == self.current:
            return None
        self.current = ws
        self.moves += 1
        return ws

    def goal_warning(self, goal: Sequence[float], vehicle: Optional[Sequence[float]]) -> str:
        """
        Why a goal may not be reachable inside the workspace, with the numbers, or ``""``.

        ``fixed``: the goal lies within 1 m (``pad``) of the box's edge. ``map``: the goal is
        beyond the map's extent. ``window``: the goal is farther than one window holds (it is
        reached as the window moves, guided by the global path or the straight line).
        """
        gx, gy = float(goal[0]), float(goal[1])
        mode = self.mode
        if mode == "fixed":
            b = self.box or Workspace()
            gap = min(gx - b.x_min, b.x_max - gx, gy - b.y_min, b.y_max - gy)
            if gap < self.pad:
                return (f"goal ({gx:.2f}, {gy:.2f}) is {gap:.2f} m from the workspace edge "
                        f"(bounds x [{b.x_min:g}, {b.x_max:g}], y [{b.y_min:g}, {b.y_max:g}]; "
                        "plans stay inside it): set bounds.* if the vehicle must go farther")
            return ""
        if mode == "map":
            m = self.map_extent
            assert m is not None
            if not m.contains(gx, gy):
                return (f"goal ({gx:.2f}, {gy:.2f}) is beyond the map's extent x "
                        f"[{m.x_min:.4g}, {m.x_max:.4g}], y [{m.y_min:.4g}, {m.y_max:.4g}]: the "
                        "workspace grows to hold it, but nothing is known there")
            return ""
        if vehicle is not None:
            need = window(vehicle, np.array([[gx, gy]]), self.settings.margin, self.resolution,
                          self.outer)
            if not need.contains(gx, gy):
                far = math.hypot(gx - vehicle[0], gy - vehicle[1])
                return (f"goal ({gx:.2f}, {gy:.2f}) is {far:.0f} m "
                        f"away, beyond one workspace window ({need.x_max - need.x_min:.0f} x "
                        f"{need.y_max - need.y_min:.0f} m within {MAX_ROUTE_CELLS:,} route cells "
                        f"of {self.resolution:g} m): the window moves towards it; give a "
                        "global_plan for a route")
        return ""
