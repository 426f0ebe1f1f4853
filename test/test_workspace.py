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

"""The workspace policy: a fixed box, the map's extent, or a window moving with the vehicle."""

import math

import numpy as np
import pytest
from ugv_ps_planner.core.datatypes import Goal, ObstacleObservation, StateEstimate, Workspace
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.obstacles.polygon import PolygonObstacle
from ugv_ps_planner.perception.occupancy import extent_of, OccupancyGrid
from ugv_ps_planner.planning.config import PlannerConfig
from ugv_ps_planner.planning.receding_horizon import RecedingHorizonPlanner
from ugv_ps_planner.planning.route import GridRouter
from ugv_ps_planner.planning.workspace import (
    covers,
    MAX_ROUTE_CELLS,
    window,
    WorkspacePolicy,
    WorkspaceSettings,
)
from ugv_ps_planner.sim.scenario import parse_scenario
from ugv_ps_planner.sim.simulate import simulate

NONE = np.zeros((0, 2))


def policy(mode="auto", box=None, margin=20.0, resolution=0.5):
    return WorkspacePolicy(WorkspaceSettings(mode=mode, margin=margin), box, resolution)


def test_auto_resolves_to_fixed_with_a_box_then_map_then_window():
    box = Workspace(-5.0, 5.0, -5.0, 5.0)
    assert policy(box=box).mode == "fixed"
    assert policy(box=box).update((0.0, 0.0), (3.0, 3.0)) is None  # the box, from the start
    p = policy()
    assert p.mode == "window"
    p.set_map_extent(Workspace(0.0, 30.0, 0.0, 20.0))
    assert p.mode == "map"
    assert p.update((1.0, 1.0), (25.0, 15.0)) == Workspace(0.0, 30.0, 0.0, 20.0)
    # mode fixed without a box is the documented default box; map before a map is a window.
    assert policy("fixed").current == Workspace()
    assert policy("map").mode == "window"


def test_the_window_holds_the_vehicle_and_the_goal_with_the_margin():
    p = policy()
    ws = p.update((3.0, -2.0), (80.0, 40.0))
    assert ws == Workspace(3.0 - 20.0, 80.0 + 20.0, -2.0 - 20.0, 40.0 + 20.0)
    assert p.limit is None  # no goal is refused for a box nobody gave


def test_the_window_stays_while_the_vehicle_is_well_inside_then_moves():
    p = policy(margin=10.0)
    first = p.update((0.0, 0.0), (30.0, 0.0))
    assert first is not None
    # Driving towards the goal and a little sideways stays in the window: no new grid.
    for x in np.linspace(0.0, 30.0, 31):
        assert p.update((x, 4.0), (30.0, 0.0)) is None
    # A goal change that leaves the window moves it, and the vehicle keeps its room.
    moved = p.update((30.0, 0.0), (30.0, 60.0))
    assert moved is not None and moved.y_max >= 60.0 + 5.0 and moved.y_min <= -5.0
    assert p.moves == 2


def test_a_window_much_larger_than_needed_shrinks():
    p = policy(margin=10.0)
    p.update((0.0, 0.0), (200.0, 0.0))
    small = p.update((199.0, 0.0), (200.0, 1.0))
    assert small is not None and (small.x_max - small.x_min) < 40.0


@pytest.mark.parametrize("resolution", [0.1, 0.25, 0.5])
def test_a_far_goal_gets_a_window_cut_to_the_cell_bound_reaching_towards_it(resolution):
    p = policy(resolution=resolution)
    vehicle, goal = (10.0, -5.0), (900.0, 400.0)
    ws = p.update(vehicle, goal)
    assert GridRouter.cell_count(ws, resolution) <= MAX_ROUTE_CELLS
    assert ws.contains(*vehicle, pad=20.0 - 1e-9)
    assert not ws.contains(*goal)
    # It reaches towards the goal: the vehicle sits at the near corner, not the centre.
    assert vehicle[0] - ws.x_min == pytest.approx(20.0) and ws.x_max - vehicle[0] > 20.0
    assert "beyond one workspace window" in p.goal_warning(goal, vehicle)
    # Cut windows move only when the vehicle comes within half the margin of their edge.
    assert p.update((vehicle[0] + 5.0, vehicle[1] + 2.0), goal) is None


def test_seeded_random_runs_keep_every_invariant():
    rng = np.random.default_rng(7)
    for run in range(40):
        margin = float(rng.uniform(3.0, 30.0))
        resolution = float(rng.choice([0.1, 0.2, 0.5]))
        outer = Workspace(-300.0, 300.0, -200.0, 200.0) if run % 3 == 0 else None
        p = policy("window", box=outer, margin=margin, resolution=resolution)
        pos = rng.uniform(-100.0, 100.0, 2)
        goal = rng.uniform(-150.0, 150.0, 2)
        for step in range(60):
            pos = pos + rng.normal(0.0, 3.0, 2)
            if outer is not None:
                pos = np.clip(pos, [-299.0, -199.0], [299.0, 199.0])
            if step % 20 == 19:
                goal = rng.uniform(-150.0, 150.0, 2)
            p.update(pos, goal)
            ws = p.current
            assert GridRouter.cell_count(ws, resolution) <= MAX_ROUTE_CELLS
            if outer is not None:
                assert covers(outer, ws)
                room = min(0.5 * margin, pos[0] - outer.x_min, outer.x_max - pos[0],
                           pos[1] - outer.y_min, outer.y_max - pos[1])
            else:
                room = 0.5 * margin
            assert ws.contains(float(pos[0]), float(pos[1]), pad=room - 1e-6)


def test_the_map_extent_grows_to_hold_the_vehicle_and_a_huge_map_becomes_a_window():
    p = policy()
    p.set_map_extent(Workspace(0.0, 20.0, 0.0, 10.0))
    ws = p.update((-4.0, 5.0), (15.0, 5.0))  # the vehicle starts off the map
    assert ws.x_min <= -4.0 - p.pad and ws.x_max == 20.0 and ws.y_min == 0.0
    assert "beyond the map's extent" in p.goal_warning((25.0, 5.0), (0.0, 0.0))
    assert p.goal_warning((15.0, 5.0), (0.0, 0.0)) == ""
    p.set_map_extent(Workspace(0.0, 2000.0, 0.0, 2000.0))  # over the cell bound at 0.5 m
    ws = p.update((100.0, 100.0), (120.0, 110.0))
    assert GridRouter.cell_count(ws, 0.5) <= MAX_ROUTE_CELLS and ws.x_max < 200.0


def test_the_fixed_box_warns_about_a_goal_near_its_edge_with_the_numbers():
    p = policy(box=Workspace(-10.0, 10.0, -10.0, 10.0))
    text = p.goal_warning((9.5, 0.0), (0.0, 0.0))
    assert "0.50 m from the workspace edge" in text and "x [-10, 10]" in text
    assert p.goal_warning((5.0, 0.0), (0.0, 0.0)) == ""


def test_window_is_inside_its_outer_box_and_keeps_the_vehicle():
    outer = Workspace(0.0, 30.0, 0.0, 30.0)
    ws = window((1.0, 1.0), np.array([[29.0, 29.0]]), 20.0, 0.5, outer)
    assert ws == outer


def test_map_extent_places_the_corners_by_origin_and_offset():
    grid = OccupancyGrid(0.5, 20, 10, (1.0, 2.0, 0.0), np.zeros(200, dtype=np.int8))
    assert extent_of(grid) == Workspace(1.0, 11.0, 2.0, 7.0)
    turned = extent_of(grid, (0.0, 0.0, math.pi / 2))
    assert turned.x_min == pytest.approx(-7.0) and turned.x_max == pytest.approx(-2.0)
    assert turned.y_min == pytest.approx(1.0) and turned.y_max == pytest.approx(11.0)


def test_the_planner_moves_its_route_grid_and_plans_inside_the_window():
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    planner.set_goal(Goal(70.0, 0.0, 0.0), 0.0)
    planner.update(StateEstimate(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), [], 0.0)
    ws = planner.workspace
    assert ws.x_max >= 90.0 and ws.x_min <= -20.0  # beyond the old +-50 m box
    assert planner.horizon.router.workspace == ws
    assert planner.snapshot.workspace == ws and planner.snapshot.workspace_mode == "window"
    plan = planner.pending or planner.plan  # a new plan takes over at its application time
    assert plan is not None and plan.kind == "optimal"
    _, states = plan.samples(plan.t0, 60)
    assert all(ws.contains(float(x), float(y)) for x, y in states[:, :2])


SCENARIO = {
    "name": "far_goal",
    "start": {"x": 0.0, "y": 0.0, "yaw": 0.0},
    "goal": {"x": 95.0, "y": 12.0, "yaw": 0.0},
    "obstacles": [{"x": 30.0, "y": 1.0, "radius": 1.0}, {"x": 62.0, "y": 8.0, "radius": 1.5},
                  {"x": 80.0, "y": 10.0, "radius": 0.6}],
    "time_limit": 80.0,
}


def test_a_scenario_without_bounds_reaches_a_goal_beyond_the_old_box():
    # Before this change a scenario without bounds refused this goal (outside +-50 m).
    scenario = parse_scenario(SCENARIO, "far.yaml")
    assert not scenario.bounds_given and scenario.box is None
    assert scenario.workspace.x_max >= 95.0 + 20.0
    result = simulate(scenario)
    assert result.metrics["reached"] and result.metrics["collisions"] == 0
    assert result.metrics["workspace_moves"] >= 1


def test_a_goal_walled_off_inside_the_window_widens_it_until_the_way_round_is_in():
    # A wall across the straight line, 85 m long; its end (y = 25) is beyond the 10 m margin.
    wall = PolygonObstacle(((14.5, -60.0), (15.5, -60.0), (15.5, 25.0), (14.5, 25.0)), "wall")
    seen = ObstacleObservation("wall", 15.0, -17.5, 42.6, 0.0, shape=wall)
    config = PlannerConfig().updated(**{"workspace.margin": 10.0})
    planner = RecedingHorizonPlanner(VehicleParams(), config)
    planner.set_goal(Goal(30.0, 0.0, 0.0), 0.0)
    planner.update(StateEstimate(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), [seen], 0.0)
    route = planner._last_route
    assert route is not None and route.points[:, 1].max() > 25.0
    assert planner.workspace_policy.widening > 1.0 and planner.workspace.y_max > 25.0
    # A new goal starts from the configured margin again.
    planner.set_goal(Goal(5.0, 0.0, 0.0), 0.1)
    assert planner.workspace_policy.margin == 10.0


@pytest.mark.parametrize("far", [999_990.0, -999_990.0, 1e6])
def test_a_goal_at_the_edge_of_the_coordinate_range_gets_a_window_not_an_exception(far):
    # A goal the node accepts (|coordinate| <= 1e6 m) gave a window (goal +- 20 m) outside the
    # range a box may have, and the goal callback raised (found by the ROS fuzz test).
    box = Workspace.spanning(np.array([[0.0, 0.0], [far, far]]), 20.0)
    assert -1e6 <= box.x_min < box.x_max <= 1e6 and -1e6 <= box.y_min < box.y_max <= 1e6
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    planner.update(StateEstimate(0.0, far - 5.0, far - 5.0, 0.0), [], 0.0)
    planner.set_goal(Goal(far, far, 0.0), 0.0)  # no exception
    ws = planner.workspace
    assert ws.x_min <= far <= ws.x_max and ws.y_min <= far <= ws.y_max


def test_a_map_reaching_past_the_coordinate_range_has_an_extent_cut_to_it():
    # Its origin is valid, its far side is not: the extent is cut to the range, not refused.
    grid = OccupancyGrid(0.5, 200, 20, (999_950.0, 0.0, 0.0), np.zeros(4000, dtype=np.int8))
    ext = extent_of(grid)
    assert ext.x_min == pytest.approx(999_950.0) and ext.x_max == 1e6
    assert (ext.y_min, ext.y_max) == (0.0, 10.0)
