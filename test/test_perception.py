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

"""Perception: scan checks and bounds, poses at stamps, clusters, maps, the world model."""

import math

import numpy as np
import pytest
from ugv_ps_planner.core.datatypes import StateEstimate
from ugv_ps_planner.perception.occupancy import check_grid, OccupancyGrid, occupied_centres
from ugv_ps_planner.perception.pose_history import mounted, PoseHistory
from ugv_ps_planner.perception.scan import beam_points, bounded, check_scan, LaserScan
from ugv_ps_planner.perception.segmentation import fit_circle, segment
from ugv_ps_planner.perception.world_model import WorldModel
from ugv_ps_planner.sim.raycast import cast_rays

ANGLES = np.linspace(-math.pi / 2, math.pi / 2, 361)


def scan_of(ranges, stamp=0.0, inc=None, angle_max=None, **kw):
    inc = ANGLES[1] - ANGLES[0] if inc is None else inc
    return LaserScan(stamp, float(ANGLES[0]), inc, 0.05, 10.0, np.asarray(ranges, float),
                     "laser", float(ANGLES[-1]) if angle_max is None else angle_max, **kw)


def world_ranges(circles, edges=np.zeros((0, 4)), origin=(0.0, 0.0), yaw=0.0):
    return cast_rays(origin, ANGLES + yaw, 10.0, np.asarray(circles, float).reshape(-1, 3),
                     edges)


WALL = np.array([[3.0, -10.0, 3.0, 10.0]])


@pytest.mark.parametrize("change, needle", [
    ({"inc": 0.0}, "angle_increment"),
    ({"inc": -0.01}, "angle_increment"),
    ({"angle_max": 0.3}, "ranges for"),
])
def test_inconsistent_scans_are_refused_with_the_reason(change, needle):
    reason = check_scan(scan_of(np.ones(361), **change))
    assert reason is not None and needle in reason


def test_rep117_values_inf_is_a_free_ray_nan_and_out_of_limits_are_ignored():
    r = np.full(361, 2.0)
    r[:100] = np.inf
    r[100:150] = np.nan
    r[150:160] = 0.01  # below range_min
    r[160:170] = 50.0  # above range_max
    hits, ranges, beams, free = beam_points(scan_of(r), (0.0, 0.0, 0.0))
    assert len(hits) == 361 - 170
    assert np.allclose(np.hypot(*hits.T), 2.0)
    assert len(free) == 100 + len(hits)  # no-return rays count as free to range_max
    assert np.allclose(np.hypot(*free[:100].T), 10.0)


def test_huge_scans_are_thinned_evenly_and_counted():
    n = 100_000
    inc = 2 * math.pi / n
    scan = LaserScan(0.0, -math.pi, inc, 0.05, 10.0, np.full(n, 3.0), "laser")
    thin, dropped = bounded(scan, 8192)
    assert len(thin.ranges) <= 8192 and dropped == n - len(thin.ranges)
    assert check_scan(thin) is None
    assert math.isclose(thin.angle_increment * len(thin.ranges), inc * n, rel_tol=1e-3)


def test_pose_history_interpolates_and_refuses_outside():
    h = PoseHistory(span=1.0, extrapolation=0.1)
    for k in range(11):
        h.add(StateEstimate(0.1 * k, 0.2 * k, 0.0, 0.1 * k, 2.0, 1.0))
    x, y, yaw = h.at(0.55)
    assert math.isclose(x, 1.1, abs_tol=1e-9) and math.isclose(yaw, 0.55, abs_tol=1e-9)
    assert h.at(1.05) is not None and h.at(1.5) is None and h.at(-0.5) is None
    assert h.at(math.nan) is None
    sx, sy, syaw = mounted((1.0, 2.0, math.pi / 2), (0.5, 0.0, 0.1))
    assert math.isclose(sx, 1.0, abs_tol=1e-9) and math.isclose(sy, 2.5) and \
        math.isclose(syaw, math.pi / 2 + 0.1)


def test_segmentation_separates_bodies_and_circles_cover_them():
    posts = [(2.0, 1.0, 0.2), (2.0, -1.0, 0.3), (5.0, 0.2, 0.1)]
    scan = scan_of(world_ranges(posts))
    hits, ranges, beams, _ = beam_points(scan, (0.0, 0.0, 0.0))
    clusters = segment(hits, ranges, beams, scan.angle_increment)
    assert len(clusters) == 3
    for cluster in clusters:
        c = fit_circle(cluster, 0.01, np.zeros(2))
        true = min(posts, key=lambda p: math.hypot(p[0] - c.x, p[1] - c.y))
        # The circle covers the whole post, not only the side the scanner sees.
        assert math.hypot(true[0] - c.x, true[1] - c.y) + true[2] <= c.radius + 0.02


def test_a_long_wall_is_one_cluster_not_shredded_by_range():
    scan = scan_of(world_ranges([], WALL))
    hits, ranges, beams, _ = beam_points(scan, (0.0, 0.0, 0.0))
    clusters = segment(hits, ranges, beams, scan.angle_increment, noise=0.01)
    assert max(len(c) for c in clusters) > 0.9 * len(hits)


def grid(data, w=4, h=3, res=0.5):
    return OccupancyGrid(res, w, h, (1.0, 2.0, 0.0), np.asarray(data, dtype=np.int8))


@pytest.mark.parametrize("g, needle", [
    (OccupancyGrid(0.0, 2, 2, (0, 0, 0), np.zeros(4, np.int8)), "resolution"),
    (OccupancyGrid(-1.0, 2, 2, (0, 0, 0), np.zeros(4, np.int8)), "resolution"),
    (OccupancyGrid(0.05, 2, 2, (0, 0, 0), np.zeros(5, np.int8)), "data has 5"),
    (OccupancyGrid(0.05, 20_000, 20_000, (0, 0, 0), np.zeros(1, np.int8)), "over the bound"),
])
def test_bad_maps_are_refused_with_the_reason(g, needle):
    reason = check_grid(g)
    assert reason is not None and needle in reason


def test_occupied_cells_in_the_planning_frame_and_unknown_as_configured():
    data = np.zeros(12, dtype=np.int8)
    data[5] = 100  # row 1, col 1
    data[11] = -1  # row 2, col 3
    g = grid(data)
    free_unknown = occupied_centres(g, 65, False)
    assert np.allclose(free_unknown, [[1.0 + 0.75, 2.0 + 0.75]])
    assert len(occupied_centres(g, 65, True)) == 2
    shifted = occupied_centres(g, 65, False, (10.0, 0.0, math.pi / 2))
    assert np.allclose(shifted, [[10.0 - 2.75, 1.75]])


def test_static_structure_persists_and_a_mover_keeps_its_identity():
    model = WorldModel()
    wall_and_post = lambda px, k: scan_of(  # noqa: E731
        np.minimum(world_ranges([], WALL), world_ranges([(px, 1.0, 0.2)])), 0.1 * k)
    for k in range(4):
        assert model.add_scan(wall_and_post(1.5, k), (0.0, 0.0, 0.0), 0.1 * k)
    static = model.static_points()
    assert static is not None
    # The wall is static structure: every wall return is within a cell of a static point.
    wall_hits, *_ = beam_points(scan_of(world_ranges([], WALL)), (0.0, 0.0, 0.0))
    seen = (np.abs(wall_hits[:, 1]) < 5) & ~((wall_hits[:, 1] > 1.0) & (wall_hits[:, 1] < 3.0))
    assert np.max(static.distances(wall_hits[seen])) < 0.1  # (the post's shadow excluded)
    # The post walks away (into its own shadow, never seen free): once it has moved
    # min_motion from where it was first seen it is a mover, with one identity from then on.
    idents = []
    for k in range(4, 12):
        assert model.add_scan(wall_and_post(1.5 + 0.1 * (k - 3), k), (0.0, 0.0, 0.0), 0.1 * k)
        movers = [o for o in model.observations(0.1 * k) if o.shape is None]
        if k >= 7:
            assert len(movers) == 1, k
            idents.append(movers[0].ident)
    assert len(set(idents)) == 1


def test_a_body_entering_known_free_space_is_a_mover_at_once():
    model = WorldModel()
    for k in range(3):
        model.add_scan(scan_of(world_ranges([], WALL), 0.1 * k), (0.0, 0.0, 0.0), 0.1 * k)
    # A person steps into the seen-free space between the scanner and the wall.
    ranges = np.minimum(world_ranges([], WALL), world_ranges([(1.5, -0.5, 0.25)]))
    assert model.add_scan(scan_of(ranges, 0.3), (0.0, 0.0, 0.0), 0.3)
    movers = [o for o in model.observations(0.3) if o.shape is None]
    assert len(movers) == 1 and math.hypot(movers[0].x - 1.5, movers[0].y + 0.5) < 0.1
    # ... and it is not static structure.
    assert model.static_points().distances(np.array([[1.5, -0.5]]))[0] > 0.2
    # Its old cells are carved away by the rays that now pass through them.
    assert model.static_points().distances(np.array([[1.3, 1.0]]))[0] > 0.1


def test_refused_scans_change_nothing_and_are_counted():
    model = WorldModel()
    model.add_scan(scan_of(world_ranges([], WALL)), (0.0, 0.0, 0.0), 0.0)
    model.add_scan(scan_of(world_ranges([], WALL)), (0.0, 0.0, 0.0), 0.1)
    model.add_scan(scan_of(world_ranges([], WALL)), (0.0, 0.0, 0.0), 0.2)
    before = dict(model.memory)
    bad = [
        (scan_of(np.full(361, np.nan), 0.3), (0, 0, 0), 0.3, None),
        (scan_of(np.ones(361), 0.3, inc=0.0), (0, 0, 0), 0.3, "scan_refused"),
        (scan_of(np.ones(361), 60.0), (0, 0, 0), 0.3, "scan_future"),
        (scan_of(np.ones(361), -5.0), (0, 0, 0), 0.3, "scan_stale"),
        (scan_of(np.ones(361), 0.3), None, 0.3, "scan_no_pose"),
    ]
    for scan, pose, now, counter in bad:
        accepted = model.add_scan(scan, pose, now)
        assert accepted == (counter is None)
        if counter:
            assert model.counters[counter] >= 1
    # All-NaN beams carry no information: nothing carved, nothing added.
    assert model.memory == before


@pytest.mark.parametrize("row", ["along", "across"])
def test_a_row_of_touching_posts_never_becomes_movers_as_the_viewpoint_moves(row):
    # Pieces of a wall of touching posts change as the scanner drives by, so the centres of
    # their circles shift by more than min_motion; they vacate nothing, so they stay structure.
    posts = [(x, 0.0, 0.5) for x in np.arange(0.0, 11.0, 1.0)]
    if row == "across":
        posts = [(6.0, y, 0.5) for y in np.arange(-6.0, 6.5, 1.0) if abs(y) > 0.9]
    model = WorldModel()
    for k in range(60):
        pose = (0.1 * k - 1.0, -2.0, 0.0) if row == "along" else (0.08 * k, 0.3, 0.0)
        ranges = world_ranges(posts, origin=pose[:2])
        assert model.add_scan(scan_of(ranges, 0.1 * k), pose, 0.1 * k)
        movers = [o for o in model.observations(0.1 * k) if o.shape is None]
        assert not movers, (k, [(round(o.x, 2), round(o.y, 2)) for o in movers])


@pytest.mark.parametrize("speed", [0.3, 0.8, 1.5])
def test_a_person_crossing_at_walking_speed_is_a_mover_within_a_second(speed):
    # Seen first while standing still (so structure), then walking across the view: it leaves
    # its first cells free behind it, so once it has moved min_motion it is a mover.
    model = WorldModel()
    found = None
    for k in range(40):
        t = 0.1 * k
        y = -1.0 + speed * max(t - 0.5, 0.0)
        ranges = np.minimum(world_ranges([], WALL), world_ranges([(2.0, y, 0.25)]))
        assert model.add_scan(scan_of(ranges, t), (0.0, 0.0, 0.0), t)
        movers = [o for o in model.observations(t) if o.shape is None]
        if movers and found is None:
            found = t
            assert math.hypot(movers[0].x - 2.0, movers[0].y - y) < 0.3
    assert found is not None and found - 0.5 < 0.25 / speed + 1.0, found


@pytest.mark.parametrize("seed", range(6))
def test_driving_into_a_corridor_of_posts_sees_no_movers(seed):
    # The inner faces of a corridor are seen almost edge-on: beams down the corridor pass
    # through cells that hold part of them, and beside the posts' silhouettes. None of that is
    # "entering free space". The pose the scans are placed with has a small heading error
    # (0.3 degrees, independent per scan), as odometry has.
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.2, 0.6)
    half = rng.uniform(0.5, 1.2) + r
    xs = np.arange(0.0, 12.0, 2 * r * rng.uniform(1.0, 1.3))
    posts = [(x, s * half, r) for x in xs for s in (-1, 1)]
    posts += [(0.0, s * (half + 2 * r * k), r) for k in range(1, 6) for s in (-1, 1)]
    model = WorldModel()
    for k in range(70):
        true = (-6.0 + 0.1 * k, 0.05 * math.sin(0.3 * k), 0.02 * math.cos(0.2 * k))
        ranges = world_ranges(posts, origin=true[:2], yaw=true[2])
        pose = (true[0], true[1], true[2] + rng.normal(0.0, 0.005))
        assert model.add_scan(scan_of(ranges, 0.1 * k), pose, 0.1 * k)
        movers = [o for o in model.observations(0.1 * k) if o.shape is None]
        assert not movers, (k, [(round(o.x, 2), round(o.y, 2)) for o in movers])
