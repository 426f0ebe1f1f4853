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

"""Grid routes: straight when clear, around circles and polygons, through doors, or none."""

import math

import numpy as np
import pytest
from ugv_ps_planner.core.datatypes import Workspace
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.obstacles.polygon import PolygonObstacle
from ugv_ps_planner.planning.route import GridRouter, Route, segment_clear

WORKSPACE = Workspace(-5.0, 25.0, -10.0, 10.0)
CLEARANCE = 0.6
START = (0.0, 0.0)
GOAL = (20.0, 0.0)
rect = PolygonObstacle.rectangle


def router(resolution=0.25):
    return GridRouter(WORKSPACE, resolution, CLEARANCE)


def check_legs(route, obstacles, clearance=CLEARANCE):
    pts = route.points
    np.testing.assert_array_equal(pts[0], START)
    np.testing.assert_array_equal(pts[-1], GOAL)
    for p, q in zip(pts[:-1], pts[1:]):
        assert segment_clear(p, q, obstacles, clearance), (p, q)
        for ob in obstacles:
            assert ob.segment_distance(p, q) >= clearance - 1e-9
    assert route.length == pytest.approx(float(np.hypot(*np.diff(pts, axis=0).T).sum()))


def test_a_clear_line_is_the_route():
    off_line = [CircleObstacle(10.0, 3.0, 1.0), rect(5.0, -3.0, 2.0, 1.0)]
    route = router().route(START, GOAL, off_line)
    assert not route.blocked
    np.testing.assert_array_equal(route.points, [START, GOAL])
    assert route.length == 20.0
    np.testing.assert_allclose(route.point_at(5.0), [5.0, 0.0])
    np.testing.assert_allclose(route.point_at(-1.0), [0.0, 0.0])
    np.testing.assert_allclose(route.point_at(99.0), [20.0, 0.0])
    assert route.remaining_after(15.0) == 5.0 and route.remaining_after(30.0) == 0.0
    # Start and goal may be full states: only (x, y) count.
    route = router().route(np.array([0.0, 0.0, 1.0, 2.0, 0.0]), (20.0, 0.0, 0.0), [])
    np.testing.assert_array_equal(route.points, [START, GOAL])


def test_a_route_around_a_circle_keeps_the_clearance():
    circle = CircleObstacle(10.0, 0.1, 2.0)
    route = router().route(START, GOAL, [circle])
    assert route.blocked and len(route.points) >= 3
    check_legs(route, [circle])
    # Not much longer than the tangent path around the inflated circle.
    assert 20.0 < route.length < 21.5


def test_a_route_around_a_polygon_wall_keeps_the_clearance():
    wall = rect(10.0, 0.0, 1.0, 8.0)
    route = router().route(START, GOAL, [wall])
    assert route.blocked
    check_legs(route, [wall])
    # Along the wall's width (x in [9.5, 10.5]) it is beyond the wall's end, |y| >= 4 + clearance.
    pts = route.points
    for x in np.linspace(9.5, 10.5, 11):
        y = np.interp(x, pts[:, 0], pts[:, 1])
        assert abs(y) >= 4.0 + CLEARANCE - 1e-9, (x, y)
    assert route.length < 2 * math.hypot(10.5, 4.8) + 1.0


def test_the_route_goes_through_a_door_between_two_polygons():
    lower = rect(10.0, -4.0, 0.4, 12.0)  # y from -10 to 2
    upper = rect(10.0, 7.8, 0.4, 4.4)  # y from 5.6 to 10
    walls = [lower, upper]
    route = router().route(START, GOAL, walls)
    assert route.blocked
    check_legs(route, walls)
    # Where the route crosses x = 10 it is inside the door, clear of both jambs.
    pts = route.points
    k = int(np.argmax(pts[:, 0] >= 10.0))
    a, b = pts[k - 1], pts[k]
    y = a[1] + (10.0 - a[0]) * (b[1] - a[1]) / (b[0] - a[0])
    assert 2.0 + CLEARANCE <= y <= 5.6 - CLEARANCE
    # The upper wall reaches the workspace edge: the door is the only way.
    assert not segment_clear(np.array(START), np.array(GOAL), walls, CLEARANCE)


def test_moving_obstacles_do_not_shape_the_route():
    mover = CircleObstacle(10.0, 0.0, 2.0, vx=1.0)
    route = router().route(START, GOAL, [mover])
    assert not route.blocked and len(route.points) == 2


def test_a_start_inside_the_clearance_still_gets_a_route():
    circle = CircleObstacle(2.0, 0.0, 1.5)  # the start is 0.5 m from its surface
    route = router().route(START, GOAL, [circle])
    assert route is not None and route.blocked
    np.testing.assert_array_equal(route.points[0], START)
    for p, q in zip(route.points[1:-1], route.points[2:]):
        assert segment_clear(p, q, [circle], CLEARANCE * 0.999)


@pytest.mark.parametrize(
    "obstacles",
    [
        [rect(10.0, 0.0, 1.0, 30.0)],  # a wall across the whole workspace
        [rect(20.0, 3.0, 6.0, 0.4), rect(20.0, -3.0, 6.0, 0.4), rect(17.0, 0.0, 0.4, 6.0),
         rect(23.0, 0.0, 0.4, 6.0)],  # the goal in a closed room
    ],
    ids=["wall", "room"],
)
def test_no_route_when_blocked(obstacles):
    assert router().route(START, GOAL, obstacles) is None


def test_every_leg_keeps_the_clearance_between_grid_points():
    # The grid points (10, 0) and (10.5, 0) are 1.718 m from the centre, outside the inflated
    # radius 1.71; the midpoint of their leg is 1.70 m from it, inside.
    circle = CircleObstacle(10.25, -1.7, 1.11)
    route = router(0.5).route(START, GOAL, [circle])
    check_legs(route, [circle], CLEARANCE * 0.999)


def test_random_fields_get_routes_whose_legs_keep_the_clearance():
    rng = np.random.default_rng(0)
    routed = 0
    for _ in range(60):
        obstacles = [CircleObstacle(*rng.uniform([3, -6], [17, 6]), rng.uniform(0.3, 2.0))
                     for _ in range(rng.integers(1, 6))]
        obstacles += [rect(*rng.uniform([3, -6], [17, 6]), *rng.uniform(0.3, 4.0, 2),
                           rng.uniform(0.0, 3.0)) for _ in range(rng.integers(0, 3))]
        if any(o.contains(*START, CLEARANCE) or o.contains(*GOAL, CLEARANCE) for o in obstacles):
            continue
        route = router(float(rng.choice([0.25, 0.5]))).route(START, GOAL, obstacles)
        if route is None:
            continue
        routed += 1
        check_legs(route, obstacles, CLEARANCE * 0.999)  # the router's own tolerance
    assert routed >= 40


def test_cell_count_and_grid_shape():
    assert GridRouter.cell_count(Workspace(), 0.5) == 201 * 201
    assert GridRouter.cell_count(Workspace(), 0.1) == 1001 * 1001
    assert GridRouter.grid_shape(WORKSPACE, 0.25) == (121, 81)
    assert GridRouter.grid_shape(Workspace(0.0, 10.2, 0.0, 1.0), 0.5) == (22, 3)
    assert GridRouter.cell_count(Workspace(0.0, 1.0, 0.0, 1.0), 10.0) == 4  # at least 2 x 2
    grid = router(0.5)
    assert (grid.nx, grid.ny) == GridRouter.grid_shape(WORKSPACE, 0.5) == (61, 41)
    for bad in (0.0, -1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="resolution must be > 0"):
            GridRouter(WORKSPACE, bad)


def test_occupancy_grows_each_shape_by_the_clearance():
    grid = GridRouter(Workspace(0.0, 10.0, 0.0, 10.0), 0.5, 0.5)
    occ = grid.occupancy([CircleObstacle(5.0, 5.0, 1.0)])
    # Grid points strictly within 1.5 m of (5, 5), on a 0.5 m lattice: 25 of them.
    ii, jj = np.meshgrid(np.arange(21), np.arange(21), indexing="ij")
    expected = np.hypot(ii * 0.5 - 5.0, jj * 0.5 - 5.0) < 1.5
    np.testing.assert_array_equal(occ, expected)
    assert occ.sum() == 25
    box = grid.occupancy([rect(5.0, 5.0, 2.0, 2.0)])  # [4, 6]^2 grown by 0.5, mitred
    assert box.sum() == 5 * 5 and box[8:13, 8:13].all()
    assert not grid.occupancy([]).any()


@pytest.mark.parametrize("seed", range(4))
def test_pulling_a_route_tight_keeps_the_farthest_visible_point_each_time(seed):
    # The shortcuts are tested in batches; the points kept must be those of one test per
    # shortcut, from the farthest down (the greedy string pull), on posts and a point set.
    from ugv_ps_planner.obstacles.points import PointSetObstacle

    rng = np.random.default_rng(seed)
    posts = [CircleObstacle(float(x), float(y), 0.3)
             for x, y in rng.uniform([1.0, -4.0], [19.0, 4.0], size=(25, 2))]
    cloud = PointSetObstacle(rng.uniform([2.0, -5.0], [18.0, 5.0], size=(300, 2)), 0.05)
    obstacles = [*posts, cloud]
    grid = GridRouter(Workspace(-2.0, 22.0, -8.0, 8.0), 0.25, CLEARANCE)
    walk = np.column_stack([np.linspace(0.0, 20.0, 41), 3.0 * np.sin(np.linspace(0, 6, 41))])

    def one_by_one(pts):
        out, i = [pts[0]], 0
        while i < len(pts) - 1:
            j = len(pts) - 1
            while j > i + 1 and not segment_clear(pts[i], pts[j], obstacles,
                                                  CLEARANCE * 0.999):
                j -= 1
            out.append(pts[j])
            i = j
        return np.array(out)

    expected = one_by_one(walk)
    assert len(expected) > 2  # the walk is not seen end to end: there is something to pull
    np.testing.assert_array_equal(grid._string_pull(walk, obstacles), expected)


def test_the_occupancy_within_a_larger_pad_is_the_same_grid():
    from ugv_ps_planner.obstacles.points import PointSetObstacle

    rng = np.random.default_rng(5)
    obstacles = [CircleObstacle(6.0, 1.0, 0.8), rect(12.0, -2.0, 2.0, 1.5),
                 PolygonObstacle(((15.0, 3.0), (18.0, 2.0), (17.0, 6.0))),
                 PointSetObstacle(rng.uniform([0.0, -8.0], [20.0, 8.0], size=(200, 2)), 0.05)]
    grid = router()
    near = grid.occupancy(obstacles, CLEARANCE + 0.25 / math.sqrt(2.0))
    full = grid.occupancy(obstacles)
    assert full.any() and (near & ~full).any()
    np.testing.assert_array_equal(grid.occupancy(obstacles, within=near), full)


def test_roomy_or_tight_searches_the_tight_route_only_for_a_detour_and_takes_it_if_it_saves():
    from ugv_ps_planner.planning.route import roomy_or_tight, ROUTE_DETOUR

    def route(length):
        return Route(np.array([[0.0, 0.0], [length, 0.0]]), length, blocked=True)

    def never():
        raise AssertionError("the tight route must not be searched")

    near = route(1.05 * 10.0)
    assert roomy_or_tight(near, 10.0, never) is near
    far, gap = route(30.0), route(10.2)
    assert roomy_or_tight(far, 10.0, lambda: gap) is gap
    close = route(ROUTE_DETOUR * 10.9 - 0.01)
    assert roomy_or_tight(close, 10.0, lambda: route(10.9)) is close
    assert roomy_or_tight(None, 10.0, lambda: gap) is gap
    assert roomy_or_tight(far, 10.0, lambda: None) is far
    assert roomy_or_tight(None, 10.0, lambda: None) is None
