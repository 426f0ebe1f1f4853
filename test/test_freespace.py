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

"""Convex free regions and corridors: every region excludes its static structure."""

import numpy as np
import pytest
from shapely.geometry import box as shapely_box, Polygon
from ugv_ps_planner.core.datatypes import Goal, Workspace
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.obstacles.points import PointSetObstacle
from ugv_ps_planner.obstacles.polygon import PolygonObstacle
from ugv_ps_planner.obstacles.queries import surface_clearance
from ugv_ps_planner.planning.freespace import (
    build_corridor,
    free_region,
    FreeRegion,
    gather,
    UNUSED_PLANE,
)
from ugv_ps_planner.planning.problem import UGVProblemConfig, UGVTrajectoryOptimizer
from ugv_ps_planner.planning.route import GridRouter

PAD = 0.57


def region_polygon(region: FreeRegion) -> Polygon:
    """Return the region as a shapely polygon (clipped to a large square)."""
    poly = shapely_box(-1e3, -1e3, 1e3, 1e3)
    for n, b in zip(region.normals, region.offsets):
        if not n.any():
            continue
        t = np.array([-n[1], n[0]])
        c = n * b
        poly = poly.intersection(Polygon([c + 1e4 * t, c - 1e4 * t, c - 1e4 * t - 1e4 * n,
                                          c + 1e4 * t - 1e4 * n]))
    return poly


def post_field(seed: int, count: int = 60, spacing: float = 1.5):
    """Return random static posts of 5-10 cm radius in a 24 x 12 m field."""
    rng = np.random.default_rng(seed)
    posts = []
    for _ in range(20 * count):
        x, y = rng.uniform(3, 27), rng.uniform(-6, 6)
        if all(np.hypot(x - p.x, y - p.y) > spacing for p in posts) and np.hypot(x, y) > 2:
            posts.append(CircleObstacle(x, y, rng.uniform(0.05, 0.1)))
        if len(posts) == count:
            break
    return posts


def sample_inside(region: FreeRegion, count: int, rng) -> np.ndarray:
    """Return points sampled uniformly inside a (non-empty) region."""
    poly = region_polygon(region)
    if poly.is_empty:
        return np.zeros((0, 2))
    lo_x, lo_y, hi_x, hi_y = poly.bounds
    pts = rng.uniform([lo_x, lo_y], [hi_x, hi_y], size=(count * 20, 2))
    inside = region.contains(pts)
    return pts[inside][:count]


@pytest.mark.parametrize("seed", range(8))
def test_every_region_keeps_the_pad_from_every_post(seed):
    posts = post_field(seed)
    rng = np.random.default_rng(100 + seed)
    for _ in range(5):
        p = rng.uniform([0, -5], [28, 5])
        q = p + rng.uniform(-2, 2, 2)
        near = gather(posts, 0.5 * (p + q), 8.0)
        region = free_region(p, q, near, 8, PAD, 2.0)
        assert region.normals.shape == (8, 2) and region.offsets.shape == (8,)
        pts = sample_inside(region, 400, rng)
        if len(pts):
            gaps = surface_clearance(pts, np.zeros(len(pts)), posts, 0.0).min(axis=1)
            assert gaps.min() >= PAD - 1e-9


def test_a_clear_seed_lies_inside_its_region_and_unused_planes_are_trivial():
    posts = [CircleObstacle(5.0, 2.0, 0.3), CircleObstacle(5.0, -2.0, 0.3)]
    region = free_region(np.array([0.0, 0.0]), np.array([10.0, 0.0]),
                         gather(posts, np.array([5.0, 0.0]), 20.0), 8, PAD, 3.0)
    assert region.contains(np.linspace([0.0, 0.0], [10.0, 0.0], 50)).all()
    assert (region.rows()[-2:] == np.array(UNUSED_PLANE)).all()  # 4 box + 2 posts used
    # The posts' sides are moved in by the pad: y in [-2 + 0.3 + PAD, 2 - 0.3 - PAD] at x = 5.
    assert region.contains(np.array([[5.0, 2.0 - 0.3 - PAD - 1e-6]]))[0]
    assert not region.contains(np.array([[5.0, 2.0 - 0.3 - PAD + 1e-3]]))[0]


def test_polygons_and_point_sets_are_excluded_too():
    wall = PolygonObstacle.rectangle(5.0, 1.5, 6.0, 0.4)
    cloud = PointSetObstacle(np.column_stack([np.linspace(2, 8, 60), np.full(60, -1.2)]), 0.0)
    region = free_region(np.array([0.0, 0.0]), np.array([10.0, 0.0]),
                         gather([wall, cloud], np.array([5.0, 0.0]), 20.0), 8, PAD, 3.0)
    pts = sample_inside(region, 500, np.random.default_rng(0))
    assert len(pts) > 100
    assert surface_clearance(pts, np.zeros(len(pts)), [wall, cloud], 0.0).min() >= PAD - 1e-9


def test_dense_clutter_with_a_channel_gives_a_region_holding_the_seed():
    rng = np.random.default_rng(4)
    pts = rng.uniform([-3, -3], [3, 3], size=(600, 2))
    pts = pts[np.abs(pts[:, 1]) > 0.35]  # a clear channel along the seed
    cloud = PointSetObstacle(pts, 0.02)
    seed = np.array([[-0.5, 0.0], [0.5, 0.0]])
    region = free_region(seed[0], seed[1], gather([cloud], np.zeros(2), 10.0), 6, 0.1, 2.0)
    assert region.normals.shape == (6, 2)
    assert region.contains(np.linspace(seed[0], seed[1], 20)).all()
    inside = sample_inside(region, 300, rng)
    assert len(inside) > 50
    assert cloud.distances(inside).min() >= 0.1 - 1e-9


def test_the_corridor_assigns_points_in_time_order_and_doubles_at_transitions():
    posts = post_field(1)
    route = np.array([[0.0, 0.0], [30.0, 0.0]])
    corridor = build_corridor(route, posts, 8, PAD, 1.5, 2.0, 40.0, start=np.zeros(2))
    assert len(corridor.regions) == 15
    taus = np.linspace(-1.0, 1.0, 31)
    points = np.column_stack([np.linspace(0, 30, 31), np.zeros(31)])
    index = corridor.assign(taus[::-1], points[::-1])[::-1]
    assert np.all(np.diff(index) >= 0) and index[0] == 0 and index[-1] == 14
    rows = corridor.point_rows(taus, points)
    assert rows.shape == (31, 16, 3)
    changes = np.flatnonzero(np.diff(index))
    for j in range(30):
        second_used = np.any(rows[j, 8:, :2] != 0.0)
        assert second_used == (j in changes)


def test_the_nlp_holds_every_point_in_its_region_and_verifies_against_the_posts():
    vehicle = VehicleParams()
    posts = post_field(2, count=50)
    workspace = Workspace(-5, 35, -10, 10)
    route = GridRouter(workspace, 0.2, PAD).route((0, 0), (30, 0), posts)
    corridor = build_corridor(route.points, posts, 8, PAD, 1.5, 1.5, 40.0, start=np.zeros(2))
    config = UGVProblemConfig(nodes=30, slots=0, corridor_planes=8, check_points=2,
                              margin=0.15, objective="time", verify_integration=False)
    opt = UGVTrajectoryOptimizer(vehicle, config)
    sol = opt.solve([0, 0, 0, 0, 0], Goal(30, 0, 0), [], workspace, route=route.points,
                    corridor=corridor, statics=posts)
    assert sol.success, sol.status
    assert sol.min_clearance >= 0.15 - 1e-3  # the margin, verified densely against the posts
    assert sol.tf < 12.5  # 30 m at 3 m/s is 10 s plus the accelerations
    # Without the corridor the same NLP ignores the posts and the dense check catches it.
    blind = opt.solve([0, 0, 0, 0, 0], Goal(30, 0, 0), [], workspace, statics=posts)
    assert not blind.success or blind.min_clearance >= 0.0


def test_a_corridor_is_kept_while_clear_and_dropped_when_structure_appears_in_it():
    posts = post_field(3)
    route = np.array([[0.0, 0.0], [30.0, 0.0]])
    router = GridRouter(Workspace(-5, 35, -10, 10), 0.25, PAD + 0.1)
    found = router.route((0.0, 0.0), (30.0, 0.0), posts)
    assert found is not None
    route = found.points
    corridor = build_corridor(route, posts, 8, PAD, 1.5, 1.5, 40.0, start=route[0])
    assert corridor.sound()
    start = np.array([0.3, 0.0])
    kept = corridor.advanced(start, posts, PAD, 1.5, 10.0)
    assert kept is not None and kept.regions[1:] == corridor.regions[1:len(kept.regions)]
    # A new post in the middle of the third region: that region is not free any more.
    seed = corridor.regions[2].seed
    new = CircleObstacle(*(0.5 * (seed[0] + seed[1])), 0.05)
    assert corridor.advanced(start, posts + [new], PAD, 1.5, 10.0) is None
    # Away from the corridor it changes nothing.
    far = CircleObstacle(15.0, 9.5, 0.05)
    assert corridor.advanced(start, posts + [far], PAD, 1.5, 10.0) is not None


def test_a_corridor_along_a_route_through_structure_is_not_sound():
    # The straight line through a wall: its regions cannot hold their seeds.
    wall = [CircleObstacle(5.0, y, 0.1) for y in np.arange(-3.0, 3.01, 0.15)]
    corridor = build_corridor(np.array([[0.0, 0.0], [10.0, 0.0]]), wall, 8, PAD, 1.5, 1.5,
                              20.0, start=np.zeros(2))
    assert not corridor.sound()


def test_the_route_search_refines_its_grid_for_a_narrow_door():
    from ugv_ps_planner.planning.horizon import HorizonPolicy

    # A wall of posts at x = 5 with a 1 m door (y -0.25..0.75): the centre must pass with
    # y in [0.1, 0.4], between the points of a 0.5 m grid.
    wall = [CircleObstacle(5.0, y, 0.05) for y in np.arange(-6.0, 6.01, 0.1)
            if abs(y - 0.25) > 0.5]
    workspace = Workspace(-2, 12, -6, 6)
    coarse = GridRouter(workspace, 0.5, 0.35)
    assert coarse.route((0.0, 3.0), (10.0, 3.0), wall) is None
    policy = HorizonPolicy(VehicleParams(radius=0.25), coarse)
    route = policy.route(np.array([0.0, 3.0, 0.0, 0.0, 0.0]), Goal(10.0, 3.0, 0.0), wall)
    assert route is not None
    gaps = surface_clearance(np.linspace(route.points[:-1], route.points[1:], 20).reshape(-1, 2),
                             np.zeros(20 * (len(route.points) - 1)), wall, 0.0)
    assert gaps.min() >= 0.35 - 1e-6


def test_a_route_cached_before_structure_was_seen_is_searched_again_when_blocked():
    from ugv_ps_planner.planning.horizon import HorizonPolicy

    router = GridRouter(Workspace(-2, 12, -6, 6), 0.25, 0.6)
    policy = HorizonPolicy(VehicleParams(), router)
    start, goal = np.zeros(5), Goal(10.0, 0.0, 0.0)
    assert len(policy.route(start, goal, []).points) == 2  # nothing known: the straight line
    post = [CircleObstacle(5.0, 0.0, 0.3)]
    route = policy.route(np.array([0.5, 0.0, 0.0, 1.0, 0.0]), goal, post)
    pts = route.points
    gaps = surface_clearance(np.linspace(pts[:-1], pts[1:], 20).reshape(-1, 2),
                             np.zeros(20 * (len(pts) - 1)), post, 0.0)
    assert gaps.min() >= 0.6 - 0.05 - 1e-6
