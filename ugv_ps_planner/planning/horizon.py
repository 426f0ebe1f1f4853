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
The horizon policy: what each solve plans toward, and which obstacles fill its slots.

A route to the goal around the static obstacles is kept on a grid
(:mod:`~ugv_ps_planner.planning.route`; recomputed only when the goal or the static map
changes). When the estimated time to go along it, ``L / v_max + v_max / a_max``, is at most
``max_free_time``, the NLP has a free final time and the goal as its terminal state (mode
``goal``). Beyond that it has a fixed ``horizon`` and a time-to-go cost toward a point on the
route ``v_max * horizon`` ahead (mode ``horizon``), so the solve size never grows with the
distance. When more obstacles come close to the expected path than a shape has slots, the
horizon is shortened to end before the first one that would not fit. The slots of each shape
are filled with the most relevant obstacles of that shape along the expected path.
"""

from __future__ import annotations

from dataclasses import replace
import math
from typing import Dict, Hashable, List, Optional, Sequence, Tuple

import numpy as np

from .config import PlannerConfig
from .freespace import build_corridor, Corridor
from .guide import GuidePath
from .plans import TimedPlan
from .problem_config import slot_counts
from .route import (
    GridRouter, polyline_arc, roomy_or_tight, Route, ROUTE_DETOUR, segment_clear, segments_clear,
)
from .setup import MAX_ROUTE_CELLS
from ..core.datatypes import FloatArray, Goal, Workspace
from ..models.vehicle import VehicleParams, X, Y
from ..obstacles.base import Obstacle, split_by_family
from ..obstacles.circle import CircleObstacle
from ..obstacles.points import POINT_SLOTS
from ..obstacles.queries import closest_approach, select_relevant

#: Obstacles whose closest approach to the expected path is within this gap (m) must all fit
#: in the NLP's slots; otherwise the horizon is shortened.
CROWD_DISTANCE = 1.5
#: Shortest bounded horizon, s.
MIN_HORIZON = 2.0


def has_point_sets(obstacles: Sequence[Obstacle]) -> bool:
    """Whether any of ``obstacles`` is a point set (scan returns, map cells: no NLP slots)."""
    return any(o.slot_family.name == POINT_SLOTS.name for o in obstacles)


def competing(predicted: Sequence[Obstacle], corridor: bool) -> List[Obstacle]:
    """
    Return the obstacles that compete for the NLP's slots.

    All of them; only the moving ones when the solve has a corridor, which holds the static
    structure.
    """
    if corridor:
        return [o for o in predicted if o.moving]
    return list(predicted)


#: Finest grid a route search is retried on when it finds no route, m.
FINEST_RETRY = 0.1
#: A cached route is kept while its legs keep the route clearance less this, m.
ROUTE_KEEP_SLACK = 0.05
#: The router's clearance beyond the NLP's pad (radius + margin), m.
ROUTER_EXTRA = 0.1
#: A route through gaps tighter than the router's clearance keeps at least the pad plus this,
#: m: room for the corridor's region round such a gap to hold its piece of the route.
TIGHT_ROOM = 0.02
#: The tight search refines its grid no finer than this many cells: it runs whenever the roomy
#: route is a detour, also where the detour is real (a wall with a far door), and a grid of
#: MAX_ROUTE_CELLS would cost half a second there.
TIGHT_MAX_CELLS = 40_000


def ellipse_box(
    a: FloatArray, b: FloatArray, length: float, within: Workspace, pad: float
) -> Workspace:
    """
    Return the box round every point whose distances to ``a`` and ``b`` add up to ``length``.

    The bounding box of that ellipse (foci ``a`` and ``b``), grown by ``pad`` and clipped to
    ``within``: every path from ``a`` to ``b`` no longer than ``length`` lies inside it.
    """
    centre = 0.5 * (a + b)
    half = 0.5 * float(np.hypot(*(b - a)))
    major = max(0.5 * float(length), half)
    minor = math.sqrt(max(major**2 - half**2, 0.0))
    u = (b - a) / (2.0 * half) if half > 0.0 else np.array([1.0, 0.0])
    hx = math.hypot(major * u[0], minor * u[1]) + pad
    hy = math.hypot(major * u[1], minor * u[0]) + pad
    return Workspace(max(within.x_min, centre[0] - hx), min(within.x_max, centre[0] + hx),
                     max(within.y_min, centre[1] - hy), min(within.y_max, centre[1] + hy))


class HorizonPolicy:
    """
    The horizon policy of one planner (see the module docstring).

    Parameters
    ----------
    vehicle : VehicleParams
        Geometry and limits.
    router : GridRouter
        The grid router of the workspace.

    """

    def __init__(self, vehicle: VehicleParams, router: GridRouter) -> None:
        self.vehicle = vehicle
        self.router = router
        self._route: Optional[Route] = None
        self._route_key: Optional[Hashable] = None
        self._corridor: Optional[Tuple[Tuple[float, float], Corridor]] = None
        #: The cell size each clearance's search needed so far (the next ones start there), m.
        self._fine_cells: Dict[float, float] = {}

    def forget_route(self) -> None:
        """Drop the cached route and corridor (new settings)."""
        self._corridor = None
        self._fine_cells = {}
        self._route_key = None

    def route(
        self, start: FloatArray, goal: Goal, statics: Sequence[Obstacle],
        guide: Optional[GuidePath] = None,
    ) -> Optional[Route]:
        """
        Return the grid route to the goal (recomputed when goal or static map change).

        None (no route: the goal is walled off) is remembered like a route, so a blocked goal
        costs one grid search per map change, not one per cycle. With a global path
        (``guide``) the route follows it instead, bypassing what blocks it
        (:meth:`GuidePath.route`; the bypasses are grid routes).
        """
        key = (round(goal.x, 2), round(goal.y, 2), tuple(sorted(o.signature() for o in statics)))
        if guide is not None:
            pad = self.router.clearance - ROUTER_EXTRA

            def search(a: FloatArray, b: FloatArray) -> Optional[Route]:
                return self.router.route(a, (float(b[0]), float(b[1])), statics)

            # The ends of a bypass must be free grid points for the search (its occupancy grows
            # the obstacles by the clearance plus half a cell diagonal).
            ends = self.router.clearance + self.router.resolution / math.sqrt(2.0)
            guided = guide.route(start, statics, pad, key[2], search, ends)
            if guided is not None:
                return guided
            # A blocked stretch of the path with no way round it: route to the goal alone.
        if key != self._route_key:
            kept = self._still_clear(start, goal, statics)
            self._route = kept if kept is not None else self._search(start, goal, statics)
            self._route_key = key
            if kept is not None:
                return self._anchored(start)
            return self._route
        if self._route is None:
            return None
        return self._anchored(start)

    def _still_clear(
        self, start: FloatArray, goal: Goal, statics: Sequence[Obstacle]
    ) -> Optional[Route]:
        """
        Return the cached route if it is still good for the new static map, else None.

        Good: it leads to the same goal and every leg ahead of the vehicle keeps the
        clearance, less ``ROUTE_KEEP_SLACK``, from the new static map (the same wall seen by the
        scanner is a little fatter than in the map it was searched on). A map that grows while the
        vehicle drives (scan memory) changes its signature at almost every scan; searching the grid
        again each time would cost the search's time per cycle and move the corridor around. The
        route is searched again only once new structure blocks it (or the goal moves).
        """
        route = self._route
        if route is None or self._route_key is None:
            return None
        if self._route_key[:2] != (round(goal.x, 2), round(goal.y, 2)):
            return None
        # The legs of the route itself, from the vehicle's projection on it on, keep the route
        # clearance. The link from the vehicle to its projection need only keep what the
        # vehicle has now (it may be nearer a jamb than the route clearance), but it must not
        # pass through anything: a vehicle that went round a post on the other side than the
        # route is joined to a far leg, through that post.
        pts, joined = self._anchor_points(start)
        searched = route.clearance if math.isfinite(route.clearance) else self.router.clearance
        keep = searched - ROUTE_KEEP_SLACK
        if joined:
            here = min((float(np.min(ob.segment_distance(pts[:1], pts[:1]))) for ob in statics),
                       default=math.inf)
            if not segment_clear(pts[0], pts[1], statics, min(keep, 0.999 * here)):
                return None
            pts = pts[1:]
        clear = segments_clear(pts[:-1], pts[1:], statics, keep)
        return route if bool(np.all(clear)) else None

    def _anchored(self, start: FloatArray) -> Route:
        """
        Return the cached route re-anchored at ``start``.

        The vehicle is joined to the nearest point of the route (its projection on the nearest
        leg), then the route goes on from there: the joining leg is the vehicle's offset from
        the route, not a chord that may cut a corner past a door jamb.
        """
        assert self._route is not None
        tail, _ = self._anchor_points(start)
        return Route(tail, float(np.hypot(*np.diff(tail, axis=0).T).sum()), self._route.blocked,
                     clearance=self._route.clearance)

    def _anchor_points(self, start: FloatArray) -> Tuple[FloatArray, bool]:
        """Return the re-anchored polyline, and whether a projection point was inserted."""
        assert self._route is not None
        pts = self._route.points
        if len(pts) < 2:
            return np.vstack([start[:2], pts]), False
        a, b = pts[:-1], pts[1:]
        d = b - a
        length2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-12)
        s = np.clip(np.einsum("ij,ij->i", start[None, :2] - a, d) / length2, 0.0, 1.0)
        foot = a + s[:, None] * d
        k = int(np.argmin(np.hypot(*(foot - start[None, :2]).T)))
        rest = pts[k + 1:]
        joint = foot[k]
        middle = [joint[None, :]] if np.hypot(*(joint - start[:2])) > 1e-3 and \
            np.hypot(*(joint - rest[0])) > 1e-3 else []
        return np.vstack([start[None, :2]] + middle + [rest]), bool(middle)

    def _search(
        self, start: FloatArray, goal: Goal, statics: Sequence[Obstacle]
    ) -> Optional[Route]:
        """
        Return the grid route: the roomy one, or through a tighter gap that saves a detour.

        The router's clearance keeps ``ROUTER_EXTRA`` more than the NLP's pad, so routes keep
        their distance from the structure. A gap the NLP can pass may be narrower than that;
        then the roomy route goes the long way round (or finds none), the corridor follows it,
        and every solve is pulled away from the plan through the gap. So when the roomy route
        is more than ``ROUTE_DETOUR`` times the straight line, the search is repeated with the
        pad plus ``TIGHT_ROOM``, and its route is taken if the roomy one is more than
        ``ROUTE_DETOUR`` times longer (:func:`~.route.roomy_or_tight`, the cold guess's rule
        too).
        """
        roomy = self._refined(self.router.clearance, start, goal, statics)
        straight = math.hypot(goal.x - start[X], goal.y - start[Y])

        def tight() -> Optional[Route]:
            # A tight route worth taking is shorter than the roomy one over ROUTE_DETOUR: it
            # lies in the ellipse with the start and the goal as foci and that length as its
            # major axis.
            box = (self.router.workspace if roomy is None else ellipse_box(
                start[:2], np.array([goal.x, goal.y]), roomy.length / ROUTE_DETOUR,
                self.router.workspace, self.router.resolution))
            clearance = self.router.clearance - ROUTER_EXTRA + TIGHT_ROOM
            return self._refined(clearance, start, goal, statics, ROUTE_DETOUR * straight,
                                 TIGHT_MAX_CELLS, box)

        return roomy_or_tight(roomy, straight, tight)

    def _refined(
        self, clearance: float, start: FloatArray, goal: Goal, statics: Sequence[Obstacle],
        good: float = math.inf, cells: int = MAX_ROUTE_CELLS, box: Optional[Workspace] = None,
    ) -> Optional[Route]:
        """
        Return the grid route at ``clearance``, refining the grid while it is not good enough.

        A door or a gap narrower than about two cells past the clearance can fall between the
        grid points: while the search finds no route, or one longer than ``good`` metres, it
        is repeated with cells of half the size (down to ``FINEST_RETRY`` m, within ``cells``
        cells); the shortest route found is returned (None: walled off). The cell size that
        gave a good route is where the next search at this clearance starts. ``box`` (default:
        the router's workspace) bounds the grid.
        """
        base = self.router
        box = base.workspace if box is None else box
        size = self._fine_cells.get(clearance, base.resolution)
        if GridRouter.cell_count(box, size) > cells:
            size = base.resolution  # a finer start than this box can afford
        same = box == base.workspace and size == base.resolution and clearance == base.clearance
        router = base if same else GridRouter(box, size, clearance)
        best: Optional[Route] = None
        while True:
            route = router.route(start[:2], (goal.x, goal.y), statics)
            if route is not None and (best is None or route.length < best.length):
                best = route
            if best is not None and best.length <= good:
                if router.resolution < base.resolution:
                    self._fine_cells[clearance] = router.resolution  # the next ones start here
                return best
            finer = router.resolution / 2.0
            if finer < FINEST_RETRY or GridRouter.cell_count(router.workspace, finer) > cells:
                return best
            router = GridRouter(box, finer, clearance)

    def choose(
        self,
        config: PlannerConfig,
        goal: Goal,
        x0: FloatArray,
        predicted: Sequence[Obstacle],
        route: Optional[Route],
        expected: "ExpectedPath",
        corridor: bool = False,
    ) -> Tuple[str, Optional[float], Optional[Tuple[float, float]]]:
        """
        Return ``(mode, horizon, target)``: free final time to the goal, or a bounded horizon.

        Free final time when the time to go along the route is within ``max_free_time`` and
        the obstacles near the expected path fit the slots; otherwise a horizon of ``horizon``
        seconds, shortened (to no less than 2 s) to end before the first obstacle of a shape
        whose slots it would overflow, so every obstacle the plan can reach is in the NLP
        (with ``corridor``, the static structure is in the corridor and only movers count).
        """
        veh = self.vehicle
        predicted = competing(predicted, corridor)
        length = route.length if route is not None else math.hypot(goal.x - x0[X], goal.y - x0[Y])
        time_to_go = length / veh.v_max + veh.v_max / veh.accel_max
        horizon = None if time_to_go <= config.max_free_time else config.horizon
        for shape, obstacles, slots in self._families(config, predicted):
            if len(obstacles) <= slots:
                continue
            times, path = expected(min(time_to_go, config.max_free_time))
            gaps, when = closest_approach(obstacles, times, path, veh.radius)
            near = np.sort(when[gaps < CROWD_DISTANCE])
            if near.size > slots:
                fit = max(0.9 * float(near[slots]), MIN_HORIZON)
                horizon = min(horizon, fit) if horizon is not None else fit
        reach = math.inf
        if route is not None and route.guided:
            # Follow the global path: aim no farther along it than its chord from the vehicle
            # stays within path_tolerance of it, over a horizon that gets there.
            # At least the distance of the shortest horizon: an aim a few decimetres ahead
            # (beside a bypass, at a corner) would make the NLP stop short.
            reach = max(route.chord_reach(config.path_tolerance),
                        min(route.length, veh.v_max * MIN_HORIZON))
            if reach < route.length - 1e-6:
                fit = max(reach / veh.v_max, MIN_HORIZON)
                horizon = fit if horizon is None else min(horizon, fit)
        if horizon is None:
            return "goal", None, None
        ahead = min(veh.v_max * horizon, reach)
        target = tuple(route.point_at(ahead)) if route is not None else (goal.x, goal.y)
        return "horizon", horizon, target

    def wants_corridor(self, config: PlannerConfig, predicted: Sequence[Obstacle]) -> bool:
        """
        Return whether this replan puts the static structure in a corridor.

        Only when the NLP has one (``corridor_planes`` > 0) and the slots cannot hold what
        there is: point sets (scan returns, map cells: no slots), or more obstacles of a shape
        than its slots. Otherwise every obstacle takes a slot: exact, and a smaller NLP. Once
        in use for a goal, the corridor stays while more than half the slots would be full,
        so a count that hovers at the slot count does not switch NLPs (and lose the warm
        start) at every replan.
        """
        if not config.problem.corridor_planes or all(o.moving for o in predicted):
            return False
        if has_point_sets([o for o in predicted if not o.moving]):
            return True
        kept = self._corridor is not None
        for _, obstacles, slots in self._families(config, predicted):
            if len(obstacles) > slots or (kept and 2 * len(obstacles) > slots):
                return True
        return False

    def forget_corridor(self) -> None:
        """Drop the kept corridor (the static structure went back into the slots)."""
        self._corridor = None

    def corridor(
        self,
        config: PlannerConfig,
        x0: FloatArray,
        goal: Goal,
        route: Optional[Route],
        statics: Sequence[Obstacle],
        span: float,
    ) -> Optional[Corridor]:
        """
        Return the convex free regions of the static structure along the route (or None).

        None when the NLP has no corridor (``corridor_planes`` 0), when there is no route, or
        when a region does not hold its own piece of the route (:meth:`Corridor.sound`). The
        regions follow the grid route for as far as the vehicle can drive in ``span`` seconds,
        plus one piece; the previous corridor is kept while it is still good
        (:meth:`Corridor.advanced`).
        """
        planes = config.problem.corridor_planes
        if not planes:
            return None
        reach = self.vehicle.v_max * span + config.corridor_piece
        pad = self.vehicle.radius + config.problem.margin
        key = (goal.x, goal.y)
        if self._corridor is not None and self._corridor[0] == key:
            previous = self._corridor[1]
            if previous.planes == planes:
                kept = previous.advanced(x0, statics, pad, config.corridor_box, reach)
                if kept is not None:
                    return kept
        if route is None:
            # Walled off (as far as the route grid sees): no corridor to build. The NLP then
            # ignores the static structure, and its plans fail verification against it.
            self._corridor = None
            return None
        built = build_corridor(route.points, statics, planes, pad, config.corridor_box,
                               config.corridor_piece, reach, start=x0[:2])
        if not built.sound():
            # The route passes nearer the structure than the pad somewhere: search it again
            # next time rather than keep a route no corridor can follow.
            self._corridor = None
            self._route = None
            return None
        self._corridor = (key, built)
        return built

    @staticmethod
    def corridor_route(corridor: Corridor, x0: FloatArray) -> FloatArray:
        """Return the corridor's route from the vehicle's projection on, starting at ``x0``."""
        pts = corridor.route
        arc = float(corridor.arc_of(np.asarray(x0)[None, :2])[0])
        lengths = polyline_arc(pts)
        ahead = pts[lengths > arc + 1e-6]
        if not len(ahead):
            ahead = pts[-1:]
        return np.vstack([np.asarray(x0)[:2], ahead])

    def select(
        self,
        config: PlannerConfig,
        predicted: Sequence[Obstacle],
        expected: "ExpectedPath",
        span: float,
        corridor: bool = False,
    ) -> List[Obstacle]:
        """
        Return the most relevant obstacles of each shape along the expected path.

        With a corridor (``corridor``), static obstacles are in it, and only the moving ones
        compete for slots.
        """
        predicted = competing(predicted, corridor)
        chosen: List[Obstacle] = []
        for _, obstacles, slots in self._families(config, predicted):
            if len(obstacles) <= slots:
                chosen.extend(obstacles)
                continue
            times, path = expected(span)
            chosen.extend(select_relevant(obstacles, times, path, slots, self.vehicle.radius))
        return chosen

    @staticmethod
    def _families(
        config: PlannerConfig, predicted: Sequence[Obstacle]
    ) -> List[Tuple[str, List[Obstacle], int]]:
        """
        Group obstacles by shape, with each shape's slot count.

        A shape without slots in the NLP is represented by its bounding circles in the circle
        slots (conservative), so it is still avoided.
        """
        counts = {family.name: n for family, n in slot_counts(config.problem)}
        groups = split_by_family(predicted)
        for name in [n for n in groups if n != "circle" and not counts.get(n, 0)]:
            groups.setdefault("circle", []).extend(o.bounding_circle() for o in groups.pop(name))
        return [(name, obs, counts.get(name, 0)) for name, obs in groups.items()]

    @staticmethod
    def guess_route(goal: Goal, x0: FloatArray, route: Optional[Route]) -> Optional[FloatArray]:
        """
        Return the route polyline for a cold-start guess, when the straight line will not do.

        Bending the straight line around each obstacle is the better guess (fewer IPOPT
        iterations: its corners are round) unless the route is substantially longer, which
        means the straight line is walled off. (With a corridor the guess follows the
        corridor's own route instead: :meth:`corridor_route`.)
        """
        if route is None or not route.blocked:
            return None
        straight = math.hypot(goal.x - x0[X], goal.y - x0[Y])
        return route.points if route.length > 1.2 * straight else None


class ExpectedPath:
    """
    Where the vehicle is expected to be over the next ``span`` seconds from ``t_apply``.

    The optimal plan in use where there is one, otherwise the route (or the straight line to
    the goal) driven at 80 % of top speed.
    """

    def __init__(
        self,
        plan: Optional[TimedPlan],
        t_apply: float,
        x0: FloatArray,
        goal: Goal,
        route: Optional[Route],
        v_max: float,
    ) -> None:
        self.plan, self.t_apply, self.x0, self.goal = plan, t_apply, x0, goal
        self.route, self.v_max = route, v_max

    def __call__(self, span: float) -> Tuple[FloatArray, FloatArray]:
        """Return ``(times from t_apply, positions)``, 60 samples over ``span`` seconds."""
        times = np.linspace(0.0, max(span, 1.0), 60)
        if self.plan is not None and self.plan.kind == "optimal":
            return times, self.plan.states(self.t_apply + times)[:, :2]
        points = (
            self.route.points
            if self.route is not None
            else np.array([self.x0[:2], [self.goal.x, self.goal.y]])
        )
        travelled = Route(points, float(np.hypot(*np.diff(points, axis=0).T).sum()), False)
        return times, np.array([travelled.point_at(0.8 * self.v_max * t) for t in times])


def soften(obstacles: Sequence[Obstacle], x0: FloatArray, need: float) -> List[Obstacle]:
    """
    Shrink circles that already reach the start (within ``need``) and let them regrow.

    A hard constraint violated at the first node makes the NLP infeasible; instead the radius
    starts just clear of the start and grows back to its value within one second. Other shapes
    are kept as they are.
    """
    out: List[Obstacle] = []
    for ob in obstacles:
        if isinstance(ob, CircleObstacle):
            gap = math.hypot(x0[X] - ob.x, x0[Y] - ob.y) - ob.radius - need
            if gap < 0.02:
                shrink = 0.02 - gap
                cap = ob.growth_cap + shrink if math.isfinite(ob.growth_cap) else math.inf
                ob = replace(ob, radius=max(ob.radius - shrink, 0.05),
                             growth=ob.growth + shrink, growth_cap=cap)
        out.append(ob)
    return out
