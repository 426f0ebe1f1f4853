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
"""Tests of the polar free-space evidence (perception/visibility.py)."""

from dataclasses import replace
import math

import numpy as np
from ugv_ps_planner.perception.scan import beam_points, LaserScan
from ugv_ps_planner.perception.visibility import MAX_SPREAD, min_table, ray_fan, RayFan
from ugv_ps_planner.perception.visibility import seen_through
from ugv_ps_planner.sim.raycast import cast_rays

ANGLES = np.linspace(-math.pi / 2, math.pi / 2, 721)


def scan_from(origin, circles=(), edges=np.zeros((0, 4)), yaw=0.0):
    ranges = cast_rays(origin, ANGLES + yaw, 10.0, np.asarray(circles, float).reshape(-1, 3),
                       edges)
    return LaserScan(0.0, float(ANGLES[0]), float(ANGLES[1] - ANGLES[0]), 0.05, 10.0, ranges)


def test_open_space_in_front_of_a_wall_is_seen_through_the_wall_is_not():
    wall = np.array([[5.0, -10.0, 5.0, 10.0]])
    fan = ray_fan(scan_from((0.0, 0.0), edges=wall), (0.0, 0.0, 0.0))
    free = seen_through(np.array([[2.0, 0.5], [4.5, -1.0], [5.0, 0.0], [6.0, 0.0]]), [fan], 0.2)
    assert free.tolist() == [True, True, False, False]


def test_a_surface_seen_at_grazing_incidence_is_never_seen_through_from_nearby():
    # A row of touching posts seen almost edge-on: its returns, seen again from a viewpoint
    # a little farther along, lie on the same surface, never beyond a beam that passed it.
    posts = [(x, 1.0, 0.5) for x in np.arange(4.0, 14.0, 1.0)]
    first = scan_from((0.0, 0.0), posts)
    fan = ray_fan(first, (0.0, 0.0, 0.0))
    later = scan_from((0.4, 0.05), posts)
    hits, *_ = beam_points(later, (0.4, 0.05, 0.0))
    assert len(hits) > 50
    assert not seen_through(hits, [fan], 0.2).any()


def test_rep117_no_return_is_free_to_range_max_invalid_beams_give_no_evidence():
    ranges = np.full(len(ANGLES), np.inf)
    ranges[:360] = np.nan  # the right half invalid
    scan = LaserScan(0.0, float(ANGLES[0]), float(ANGLES[1] - ANGLES[0]), 0.05, 10.0, ranges)
    fan = ray_fan(scan, (0.0, 0.0, 0.0))
    pts = np.array([[3.0, 1.0], [9.5, 0.5], [10.5, 0.5], [3.0, -1.0], [-3.0, 0.1]])
    # left: free within range_max, not beyond it; right: no evidence; behind: outside the fan.
    assert seen_through(pts, [fan], 0.2).tolist() == [True, True, False, False, False]


def test_the_fan_follows_the_sensor_pose():
    yaw = math.pi / 2  # the sensor at (1, 1) looks along +y, the wall is now y = 6
    edges = np.array([[-10.0, 6.0, 10.0, 6.0]])
    scan = scan_from((1.0, 1.0), edges=edges, yaw=yaw)
    fan = ray_fan(scan, (1.0, 1.0, yaw))
    free = seen_through(np.array([[1.0, 4.0], [1.0, 7.0], [3.0, 2.0]]), [fan], 0.2)
    assert free.tolist() == [True, False, True]


def _seen_through_by_beams(points, fans, margin, bearing_noise):
    """Return seen_through by its definition, a point and a beam at a time (the oracle)."""
    out = []
    for px, py in points:
        seen = False
        for fan in fans:
            n = len(fan.free)
            dist = math.hypot(px - fan.x, py - fan.y)
            slack = margin + dist * bearing_noise
            rel = ((math.atan2(py - fan.y, px - fan.x) - fan.start) % (2 * math.pi))
            lower = math.floor(rel / fan.increment)
            if not (0 <= lower and lower + 1 < n):
                continue
            width = min(math.floor(math.atan2(slack, max(dist, 1e-6)) / fan.increment),
                        MAX_SPREAD)
            beams = range(max(lower - width, 0), min(lower + width + 1, n - 1) + 1)
            seen |= min((fan.free[b] for b in beams), default=math.inf) > dist + slack
        out.append(seen)
    return out


def test_the_windowed_minimum_is_the_minimum_over_every_window():
    rng = np.random.default_rng(7)
    for n in (1, 2, 3, 7, 64, 721):
        values = rng.uniform(0.0, 10.0, n)
        fan = RayFan(0.0, 0.0, 0.0, 0.01, values)
        assert np.array_equal(fan.table, min_table(values))
        first = rng.integers(-5, n + 5, 300)
        last = first + rng.integers(0, 70, 300)
        got = fan.window_min(first, last)
        for a, b, m in zip(first, last, got):
            lo, hi = min(max(a, 0), n - 1), min(max(b, 0), n - 1)
            assert m == values[lo:max(hi, lo) + 1].min()


def test_seen_through_agrees_with_the_beam_by_beam_definition_on_random_fans():
    rng = np.random.default_rng(11)
    for trial in range(20):
        fans = []
        for _ in range(int(rng.integers(1, 5))):
            n = int(rng.integers(2, 400))
            free = rng.choice([0.0, 10.0], n, p=[0.3, 0.7]) if trial % 5 == 0 \
                else rng.uniform(0.0, 10.0, n)
            fans.append(RayFan(float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2)),
                               float(rng.uniform(-4, 4)), float(rng.uniform(0.002, 0.05)),
                               free))
        pts = rng.uniform(-8.0, 8.0, (200, 2))
        margin, noise = float(rng.uniform(-0.1, 0.5)), float(rng.uniform(0.0, 0.05))
        fast = seen_through(pts, fans, margin, noise).tolist()
        assert fast == _seen_through_by_beams(pts, fans, margin, noise)


def test_a_fan_keeps_its_own_frozen_copy_of_the_free_lengths():
    free = np.full(3, 5.0)
    fan = RayFan(0.0, 0.0, 0.0, 0.1, free)
    free[:] = 0.0  # the caller's array changes; the fan's evidence does not
    assert seen_through(np.array([[0.3, 0.01]]), [fan], 0.05).tolist() == [True]
    assert not fan.free.flags.writeable
    fresh = replace(fan, free=np.zeros(3))  # a new fan: a new table
    assert seen_through(np.array([[0.3, 0.01]]), [fresh], 0.05).tolist() == [False]
