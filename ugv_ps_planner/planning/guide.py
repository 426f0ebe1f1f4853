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
A global path as route guidance: progress along it, and local bypasses of what blocks it.

A global planner (Nav2's planner server, a mission planner) gives a ``nav_msgs/Path`` that
can be hundreds of metres long and was planned on a map that did not have everything the
vehicle now sees. :class:`GuidePath` keeps it as guidance:

* **Progress.** The vehicle is projected on the path inside a window around the progress
  so far (so a path that loops back near itself is not short-cut), and the progress only moves
  forward. The distance to the path is the deviation (``/diagnostics``).
* **Bypasses.** Ahead of the vehicle (``LOOKAHEAD`` metres), every leg must keep ``pad`` from
  the static obstacles. A leg that does not is bypassed: a grid route (the planner's own
  router) from the last clear point before the blockage to the first clear point after it, and
  the path goes on from there. The bypasses are spliced into a working copy of the path, which
  is rebuilt when the static map changes.
* **The route.** :meth:`route` returns the working path from the vehicle's projection on, as
  the route the horizon policy follows (intermediate targets, the corridor, the initial guess).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Callable, Optional, Sequence, Tuple

import numpy as np
import shapely

from .route import polyline_arc, Route, segment_clear, segments_clear
from ..core.datatypes import FloatArray
from ..obstacles.base import Obstacle

#: How far ahead of the progress the path is checked and bypassed, m.
LOOKAHEAD = 40.0
#: The projection searches the path from this far behind the progress, m ...
BEHIND = 2.0
#: ... to this far ahead of it, m.
AHEAD = 30.0
#: Spacing of the points tried as the end of a bypass, m.
REJOIN_STEP = 0.25
#: Bypasses spliced per rebuild (each is one grid search).
MAX_BYPASSES = 4
#: Points of a path closer than this to the simplified line are dropped, m.
SIMPLIFY = 0.02


def point_on(points: FloatArray, arc: FloatArray, s: float) -> FloatArray:
    """Return the point at arc length ``s`` (clamped) of a polyline."""
    s = float(np.clip(s, 0.0, arc[-1]))
    return np.array([np.interp(s, arc, points[:, 0]), np.interp(s, arc, points[:, 1])])


def project(
    points: FloatArray, arc: FloatArray, p: FloatArray, lo: float, hi: float
) -> Tuple[float, FloatArray, float]:
    """
    Return ``(arc, point, distance)`` of the nearest point to ``p`` on the legs within [lo, hi].

    Legs that overlap the arc window are candidates; with none (a window past the end), the
    last leg is.
    """
    a, b = points[:-1], points[1:]
    keep = (arc[1:] >= lo) & (arc[:-1] <= hi)
    if not keep.any():
        keep[-1] = True
    idx = np.flatnonzero(keep)
    d = b[idx] - a[idx]
    length2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-18)
    length = np.sqrt(length2)
    # Only the part of each leg inside the window (a long leg is not all candidate).
    u_lo = np.clip((lo - arc[idx]) / length, 0.0, 1.0)
    u_hi = np.clip((hi - arc[idx]) / length, 0.0, 1.0)
    u_lo = np.where(keep[idx] & (u_lo <= u_hi), u_lo, 0.0)
    u = np.clip(np.einsum("ij,ij->i", p[None, :] - a[idx], d) / length2, u_lo,
                np.maximum(u_hi, u_lo))
    foot = a[idx] + u[:, None] * d
    dist = np.hypot(*(foot - p[None, :]).T)
    k = int(np.argmin(dist))
    s = float(arc[idx[k]] + u[k] * length[k])
    return s, foot[k], float(dist[k])


@dataclass
class GuidePath:
    """
    A global path being followed (see the module docstring).

    Parameters
    ----------
    points : ndarray, shape (n, 2)
        The path (simplified on construction; the goal is appended when it is not its end).

    """

    points: FloatArray
    progress: float = 0.0
    deviation: float = math.nan
    #: Blocked stretches bypassed so far (by where they start along the path, 1 m bins).
    bypassed: set = field(default_factory=set)
    _working: Optional[FloatArray] = field(default=None, repr=False)
    _work_progress: float = 0.0
    _key: object = None
    #: The last rebuild found a blocked stretch with no bypass.
    failed: bool = False

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=float).reshape(-1, 2)
        if len(pts) >= 2:
            line = shapely.simplify(shapely.LineString(pts), SIMPLIFY, preserve_topology=False)
            pts = np.asarray(line.coords, dtype=float)
        self.points = pts
        self.arc = polyline_arc(pts)
        #: The points as given (to recognise the same path sent again).
        self.source = pts

    @classmethod
    def to_goal(cls, points: FloatArray, goal_xy: Tuple[float, float]) -> "GuidePath":
        """Return the guide of ``points`` ending at the goal (``source`` keeps ``points``)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        source = pts.copy()
        guide = cls._ending(pts, goal_xy)
        guide.source = source
        return guide

    def start_at(self, xy: FloatArray) -> None:
        """Set the progress to the vehicle's projection anywhere on the path (a new path)."""
        s, _, dist = project(self.points, self.arc, np.asarray(xy, dtype=float), -math.inf,
                             math.inf)
        self.progress, self.deviation = s, dist

    @classmethod
    def _ending(cls, pts: FloatArray, goal_xy: Tuple[float, float]) -> "GuidePath":
        """Return the guide of ``pts`` with the goal appended when the path stops short."""
        end = np.array(goal_xy, dtype=float)
        if not len(pts) or np.hypot(*(pts[-1] - end)) > 1e-3:
            pts = np.vstack([pts, end[None, :]])
        if len(pts) < 2:
            pts = np.vstack([pts, pts])
        return cls(pts)

    @property
    def bypasses(self) -> int:
        """Blocked stretches bypassed so far."""
        return len(self.bypassed)

    @property
    def length(self) -> float:
        """Length of the path, m."""
        return float(self.arc[-1])

    def ahead(self, reach: float) -> FloatArray:
        """Return the path from the progress to ``reach`` metres beyond it (its vertices)."""
        lo = self.progress
        hi = min(lo + max(reach, 0.0), self.length)
        inner = self.points[(self.arc > lo) & (self.arc < hi)]
        ends = [np.array([np.interp(v, self.arc, self.points[:, k]) for k in (0, 1)])
                for v in (lo, hi)]
        return np.vstack([ends[0][None, :], inner, ends[1][None, :]])

    def update_progress(self, xy: FloatArray) -> None:
        """Project the vehicle on the path (inside the window); progress only moves forward."""
        s, _, dist = project(self.points, self.arc, xy, self.progress - BEHIND,
                             self.progress + AHEAD)
        self.progress = max(self.progress, s)
        self.deviation = dist

    def route(
        self, start: FloatArray, statics: Sequence[Obstacle], pad: float, key: object,
        search: Callable[[FloatArray, FloatArray], Optional[Route]],
        rejoin_pad: Optional[float] = None,
    ) -> Optional[Route]:
        """
        Return the route from ``start`` along the (bypassed) path, or None.

        ``key`` identifies the static map: when it changes, the working path is rebuilt and
        checked again against ``statics`` for ``LOOKAHEAD`` metres ahead: legs must keep
        ``pad``; ``search(a, b)`` is the grid search of a bypass between points that keep
        ``rejoin_pad`` (the search's own clearance; default ``pad``). None when a blocked
        stretch has no bypass (the caller then routes to the goal by itself).
        """
        xy = np.asarray(start, dtype=float)[:2]
        self.update_progress(xy)
        if key != self._key or self._working is None:
            self._key = key
            self._working = self._bypassed(
                xy, statics, pad, search, pad if rejoin_pad is None else rejoin_pad
            )
            self._work_progress = 0.0
        if self.failed:
            return None
        work = self._working
        arc = polyline_arc(work)
        s, foot, _ = project(work, arc, xy, self._work_progress - BEHIND,
                             self._work_progress + AHEAD)
        self._work_progress = max(self._work_progress, s)
        ahead = work[arc > s + 1e-6]
        pts = [xy[None, :]]
        apart = not len(ahead) or np.hypot(*(foot - ahead[0])) > 1e-3
        if np.hypot(*(foot - xy)) > 1e-3 and apart:
            pts.append(foot[None, :])
        pts.append(ahead if len(ahead) else work[-1:])
        tail = np.vstack(pts)
        length = float(polyline_arc(tail)[-1])
        return Route(tail, length, bool(self.bypassed), guided=True)

    def _bypassed(
        self, xy: FloatArray, statics: Sequence[Obstacle], pad: float,
        search: Callable[[FloatArray, FloatArray], Optional[Route]], rejoin_pad: float,
    ) -> FloatArray:
        """Return the path with a bypass spliced round every blocked stretch ahead."""
        pts, arc = self.points, self.arc
        self.failed = False
        start = self.progress
        out = [point_on(pts, arc, start)[None, :]]
        s = start
        end = min(start + LOOKAHEAD, arc[-1])
        count = 0
        while s < end and count < MAX_BYPASSES:
            blocked = self._first_blocked(pts, arc, s, end, statics, pad)
            if blocked is None:
                break
            entry, rejoin = self._around(pts, arc, blocked, statics, rejoin_pad)
            a, b = point_on(pts, arc, entry), point_on(pts, arc, rejoin)
            detour = search(a, b)
            inner = pts[(arc > s + 1e-9) & (arc < entry - 1e-9)]
            out += [inner, a[None, :]]
            if detour is None:
                self.failed = True  # no way round as far as the grid sees
                break
            out.append(detour.points[1:-1])
            out.append(b[None, :])
            count += 1
            self.bypassed.add(int(entry))
            s = rejoin
        out.append(pts[arc > s + 1e-9])
        work = np.vstack([o for o in out if len(o)])
        keep = np.r_[True, np.hypot(*np.diff(work, axis=0).T) > 1e-6]
        work = work[keep]
        return work if len(work) >= 2 else np.vstack([work, work])

    @staticmethod
    def _first_blocked(
        pts: FloatArray, arc: FloatArray, s: float, end: float,
        statics: Sequence[Obstacle], pad: float,
    ) -> Optional[float]:
        """Return the arc of the first sample between ``s`` and ``end`` closer than ``pad``."""
        if not statics:
            return None
        samples = np.arange(s, end + REJOIN_STEP, REJOIN_STEP)
        xy = np.array([point_on(pts, arc, v) for v in samples])
        clear = segments_clear(xy[:-1], xy[1:], statics, pad)
        bad = np.flatnonzero(~clear)
        return float(samples[bad[0]]) if len(bad) else None

    @staticmethod
    def _around(
        pts: FloatArray, arc: FloatArray, blocked: float, statics: Sequence[Obstacle],
        pad: float,
    ) -> Tuple[float, float]:
        """Return the arcs of the last clear point before and the first after ``blocked``."""
        def clear(v: float) -> bool:
            p = point_on(pts, arc, v)
            return segment_clear(p, p, statics, pad)

        entry = blocked
        while entry > 0.0 and not clear(entry):
            entry -= REJOIN_STEP
        rejoin = blocked + REJOIN_STEP
        while rejoin < arc[-1] and not (clear(rejoin) and clear(rejoin + REJOIN_STEP)):
            rejoin += REJOIN_STEP
        return max(entry, 0.0), min(rejoin, float(arc[-1]))
