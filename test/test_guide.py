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
"""Global paths as guidance (planning/guide.py): progress, bypasses, following in closed loop."""

import math

import numpy as np
import pytest
from ugv_ps_planner.core.datatypes import Workspace
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.planning.guide import GuidePath
from ugv_ps_planner.planning.route import GridRouter, segment_clear
from ugv_ps_planner.sim.scenario import parse_scenario
from ugv_ps_planner.sim.simulate import make_planner, simulate

PAD = 0.6
ROUTER = GridRouter(Workspace(-10, 60, -20, 20), 0.25, PAD + 0.1)


REJOIN = ROUTER.clearance


def search_with(statics):
    return lambda a, b: ROUTER.route(a, (float(b[0]), float(b[1])), statics)


def test_progress_follows_a_path_that_comes_back_beside_itself():
    # Out along y = 0, back along y = 1: the vehicle on the way back is nearer the outgoing
    # leg at some points, but progress never jumps back to it.
    path = np.array([[0.0, 0.0], [20.0, 0.0], [20.0, 1.0], [0.0, 1.0]])
    guide = GuidePath(path)
    for x in np.arange(0.0, 20.0, 0.5):
        guide.update_progress(np.array([x, 0.1]))
    for x in np.arange(20.0, 2.0, -0.5):
        before = guide.progress
        guide.update_progress(np.array([x, 0.45]))  # a little nearer the outgoing leg
        assert guide.progress >= before
    assert guide.progress == pytest.approx(21.0 + 17.5, abs=0.6)
    assert guide.deviation == pytest.approx(0.55, abs=1e-6)


def test_a_clear_path_is_the_route_a_blocked_one_is_bypassed_and_rejoined():
    path = np.array([[0.0, 0.0], [40.0, 0.0]])
    off = [CircleObstacle(15.0, 3.0, 0.5)]
    route = GuidePath(path).route(np.array([0.0, 0.0]), off, PAD, "a", search_with(off), REJOIN)
    np.testing.assert_allclose(route.points, path)
    on = [CircleObstacle(15.0, 0.1, 0.5)]
    guide = GuidePath(path)
    route = guide.route(np.array([0.0, 0.0]), on, PAD, "b", search_with(on), REJOIN)
    pts = route.points
    assert guide.bypasses == 1 and route.blocked
    for p, q in zip(pts[:-1], pts[1:]):
        assert segment_clear(p, q, on, PAD), (p, q)
    # Back on the path soon after the post, and on it to the end.
    np.testing.assert_allclose(pts[-1], [40.0, 0.0])
    rejoin = next(p for p in pts if p[0] > 15.0 and abs(p[1]) < 1e-9)
    assert rejoin[0] < 18.0
    assert route.length < 40.0 + 2.0


@pytest.mark.parametrize("seed", range(5))
def test_random_paths_with_posts_on_them_get_routes_that_miss_every_post(seed):
    rng = np.random.default_rng(seed)
    xs = np.linspace(0.0, 50.0, 26)
    path = np.column_stack([xs, 3.0 * np.sin(xs / rng.uniform(4.0, 9.0))])
    posts = [CircleObstacle(float(x), float(np.interp(x, xs, path[:, 1])) + rng.uniform(-0.2, 0.2),
                            rng.uniform(0.2, 0.6), ident=f"p{k}")
             for k, x in enumerate(rng.uniform(5.0, 35.0, 3))]
    guide = GuidePath(path)
    route = guide.route(path[0], posts, PAD, seed, search_with(posts), REJOIN)
    assert route is not None and not guide.failed
    pts = route.points
    np.testing.assert_allclose(pts[-1], path[-1])
    for p, q in zip(pts[:-1], pts[1:]):
        assert segment_clear(p, q, posts, PAD - 1e-6), (p, q)


ROUTE_WORLD = {
    "name": "route_world",
    "bounds": {"x": [-3, 45], "y": [-10, 10]},
    "start": {"x": 0.0, "y": 0.0, "yaw": 0.0},
    "goal": {"x": 40.0, "y": 0.0, "yaw": 0.0},
    # The path goes up and down; two posts stand on it (unknown to whoever planned it).
    "route": [[0, 0], [10, 4], [20, 4], [30, -4], [40, 0]],
    "obstacles": [{"x": 15.0, "y": 4.0, "radius": 0.5}, {"x": 25.0, "y": 0.0, "radius": 0.4}],
    "sensing_range": 8.0,
    "time_limit": 60.0,
    "planner": {"yaw_tolerance": math.inf},
}


def test_the_planner_follows_a_global_path_round_what_blocks_it():
    scenario = parse_scenario(ROUTE_WORLD, "<route world>")
    planner = make_planner("ps", scenario)
    result = simulate(scenario, planner)
    m = result.metrics
    assert m["reached"] and m["collisions"] == 0, m["final_position_error"]
    guide = planner.guide
    assert guide is not None and guide.bypasses >= 1
    assert guide.progress == pytest.approx(guide.length, abs=0.5)
    # It followed the path (up to y = 4), not the straight line to the goal.
    assert max(result.metrics["trajectory"]["y"]) > 2.5
    assert planner.snapshot.path_length == pytest.approx(guide.length)


def test_a_route_waypoint_outside_the_bounds_is_refused_naming_it():
    bad = dict(ROUTE_WORLD, route=[[0, 0], [100, 0]])
    with pytest.raises(ValueError, match=r"route\[1\]"):
        parse_scenario(bad, "<bad route>")


def test_a_path_sent_again_keeps_its_progress_a_new_one_starts_where_the_vehicle_is():
    from ugv_ps_planner.core.datatypes import Goal, StateEstimate
    from ugv_ps_planner.models.vehicle import VehicleParams
    from ugv_ps_planner.planning.config import PlannerConfig
    from ugv_ps_planner.planning.receding_horizon import RecedingHorizonPlanner

    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    path = np.array([[0.0, 0.0], [30.0, 0.0], [30.0, 30.0]])
    planner.set_goal(Goal(30.0, 30.0, 0.0), 0.0)
    planner.set_route(path)
    guide = planner.guide
    for x in np.arange(0.0, 30.0, 1.0):
        guide.update_progress(np.array([x, 0.2]))
    guide.update_progress(np.array([30.2, 12.0]))
    assert guide.progress == pytest.approx(42.0, abs=0.1)
    # A planner server sends the same path again (as Nav2's does at 1 Hz): nothing restarts.
    planner.state = StateEstimate(1.0, 30.2, 12.0, 1.57)
    planner.set_route(path.copy())
    assert planner.guide is guide and guide.progress == pytest.approx(42.0, abs=0.1)
    # A new path from far behind: progress starts at the vehicle's projection on it, not at 0.
    longer = np.vstack([[[-20.0, 0.0]], path])
    planner.set_route(longer)
    assert planner.guide is not guide
    assert planner.guide.progress == pytest.approx(20.0 + 42.0, abs=0.1)
