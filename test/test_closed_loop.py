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

"""The receding-horizon planner in the ROS-free closed loop, and the simulator's contract."""

from dataclasses import replace
import json
import math
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
from ugv_ps_planner.core.datatypes import Goal, ObstacleObservation, StateEstimate, Workspace
from ugv_ps_planner.core.numerics import machine_environment
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.ocp.solver import SolverOptions
from ugv_ps_planner.planning.config import PlannerConfig
from ugv_ps_planner.planning.fallback import brake_plan
from ugv_ps_planner.planning.plans import TimedPlan
from ugv_ps_planner.planning.problem import UGVTrajectoryOptimizer
from ugv_ps_planner.planning.protocol import PlannerStats
from ugv_ps_planner.planning.receding_horizon import RecedingHorizonPlanner
from ugv_ps_planner.planning.route import GridRouter
from ugv_ps_planner.sim.scenario import load_scenario, parse_scenario, ScenarioError
from ugv_ps_planner.sim.simulate import RunRecorder, simulate
from ugv_ps_planner.sim.world import World
import yaml

ROOT = Path(__file__).resolve().parents[1]
CL = ROOT / "scenarios" / "closed_loop"
SIM_KEYS = (
    "reached",
    "collided",
    "collisions",
    "min_clearance",
    "time_to_goal",
    "path_length",
    "replans",
    "solve_ms",
    "solver_failures",
    "fallbacks",
    "trajectory",
)


def run(name, **kwargs):
    return simulate(load_scenario(str(CL / f"{name}.yaml")), **kwargs)


@pytest.mark.parametrize(
    "name", ["yuan_shim", "thesis_moving_case1", "thesis_moving_case2", "thesis_moving_case3"]
)
def test_moving_obstacle_scenarios_reached_without_collision(name):
    m = run(name).metrics
    assert m["reached"], m
    assert m["collisions"] == 0 and not m["collided"]
    assert m["min_clearance"] > 0.0


def test_late_obstacle_is_seen_and_avoided():
    result = run("late_obstacle")
    m = result.metrics
    assert m["reached"] and m["collisions"] == 0
    assert m["replan_reasons"].get("new_obstacle", 0) >= 1
    # The pop-up sits 0.2 m off the straight line: the path must bend round it, clear of it.
    xy = result.states[:, :2]
    after = result.times >= 3.0
    assert np.min(np.hypot(xy[after, 0] - 13.0, xy[after, 1] - 0.2)) > 1.0 + 0.42
    near = np.abs(xy[:, 0] - 13.0) < 0.5
    assert np.min(np.abs(xy[near, 1] - 0.2)) > 1.0


def test_goal_change_mid_run_is_followed():
    result = run("goal_change")
    m = result.metrics
    assert m["reached"] and m["collisions"] == 0
    assert m["replan_reasons"].get("goal", 0) >= 2
    final = result.states[-1]
    assert math.hypot(final[0] - 0.0, final[1] - 30.0) < 0.6
    assert abs(((final[2] - math.pi) + math.pi) % (2 * math.pi) - math.pi) < 0.4
    # It never went on to the first goal.
    assert np.min(np.hypot(result.states[:, 0] - 30, result.states[:, 1] - 30)) > 10.0


def test_impossible_budget_falls_back_and_does_not_collide():
    """
    At 2.5 s the solve budget becomes impossible.

    The old plan is kept while it stays safe; when the pop-up obstacle appears on it at 3 s,
    every solve fails, so the planner brakes and the vehicle stops short of the obstacle.
    """
    scenario = load_scenario(str(CL / "late_obstacle.yaml"))

    def sabotage(t, planner):
        # A 1 us budget is outside solve_budget's range, so the solver itself is sabotaged.
        if abs(t - 2.5) < 1e-6:
            old = planner.optimizer
            config = replace(old.config, solver=SolverOptions(max_wall_time=1e-6))
            planner.optimizer = UGVTrajectoryOptimizer(old.vehicle, config)

    result = simulate(scenario, on_control=sabotage)
    m = result.metrics
    assert m["solver_failures"] > 5
    assert m["fallbacks"] == m["solver_failures"] and m["brakes"] >= 1
    assert m["collisions"] == 0 and m["min_clearance"] > 0.0
    assert not m["reached"]
    final = result.states[-1]
    assert abs(final[3]) < 0.05
    assert final[0] < 13.0 - 1.0 - 0.42


def test_brake_is_a_straight_monotone_stop_and_turning_away_is_an_evasion():
    vehicle = VehicleParams()
    x0 = np.array([0.0, 0.0, 0.0, 3.0, 0.4])
    plan = brake_plan(x0, 10.0, vehicle, [CircleObstacle(1.2, 0.9, 0.3)])
    assert plan.kind == "brake"
    end = plan.state(plan.t_end)
    assert abs(end[3]) < 1e-6 and abs(end[4]) < 1e-6
    # Stopping from 3 m/s at 5 m/s^2 takes 0.6 s and 0.9 m.
    stop_time = [t for t in np.linspace(10.0, plan.t_end, 400) if abs(plan.state(t)[3]) < 1e-3][0]
    assert stop_time - 10.0 == pytest.approx(0.6, abs=0.05)
    assert np.hypot(*end[:2]) == pytest.approx(0.9, abs=0.08)
    # A brake never speeds up: |v| and |omega| do not grow anywhere along it.
    states = plan.states(np.linspace(10.0, plan.t_end, 400))
    assert np.all(np.diff(np.abs(states[:, 3])) <= 1e-9)
    assert np.all(np.diff(np.abs(states[:, 4])) <= 1e-9)
    # Where the straight stop would end in the obstacle, the fallback turns away: an evasion.
    ahead = CircleObstacle(1.3, 0.25, 0.3)
    evade = brake_plan(x0, 10.0, vehicle, [ahead], margin=0.05)
    assert evade.kind == "evade"
    assert evade.clearance > plan_clearance(plan, [ahead], vehicle)
    assert evade.state(evade.t_end)[1] < 0.0  # it turned away from the obstacle on its left


def plan_clearance(plan, obstacles, vehicle):
    times = np.linspace(plan.t0, plan.t_end, 200)
    states = plan.states(times)
    return min(
        float((np.hypot(states[:, 0] - o.x, states[:, 1] - o.y) - o.radius - vehicle.radius).min())
        for o in obstacles
    )


def test_fallback_evades_a_mover_that_would_hit_the_stopped_vehicle():
    vehicle = VehicleParams()
    x0 = np.array([0.0, 0.0, 0.0, 0.0, 0.0])  # standing still, facing +x
    # A mover 4 m to the left, coming straight at the vehicle at 2 m/s: contact in ~1.6 s.
    mover = CircleObstacle(0.0, 4.0, 0.5, vx=0.0, vy=-2.0)
    plan = brake_plan(x0, 0.0, vehicle, [mover], margin=0.15)
    assert plan.kind == "evade"
    times = np.linspace(0.0, 3.0, 301)
    states = plan.states(times)
    gaps = np.hypot(states[:, 0] - 0.0, states[:, 1] - (4.0 - 2.0 * times)) - 0.5 - 0.42
    assert gaps.min() > 0.15
    # Standing still would have been hit.
    assert (np.hypot(0.0, 4.0 - 2.0 * times) - 0.92).min() < 0.0
    # Speeds stay within the limits, and the move ends stopped.
    assert np.all(np.abs(states[:, 3]) <= vehicle.v_max + 1e-9)
    assert abs(plan.state(plan.t_end)[3]) < 1e-6
    # With nothing coming, the fallback is a plain stop.
    assert brake_plan(x0, 0.0, vehicle, [CircleObstacle(0.0, 4.0, 0.5)], margin=0.15).kind == (
        "brake"
    )


def test_a_periodic_replan_that_arrives_much_later_is_not_taken_over_a_safe_plan():
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    planner.set_goal(Goal(10.0, 0.0, 0.0), now=0.0)

    def line(duration):
        def evaluate(rel):
            rel = np.atleast_1d(rel)
            x = 10.0 * rel / duration
            return np.stack([x, 0 * x, 0 * x, 0 * x + 10.0 / duration, 0 * x], axis=-1)
        return evaluate

    planner._set_plans(TimedPlan(0.0, "optimal", 6.0, line(6.0), None, "goal"), None)
    later = TimedPlan(0.2, "optimal", 8.0, line(8.0), None, "goal")
    close = TimedPlan(0.2, "optimal", 6.5, line(6.5), None, "goal")
    assert planner._slips(later, 1.0)          # 2.2 s later: keep the current plan
    assert not planner._slips(close, 1.0)      # 0.7 s later: take the new one
    horizon = TimedPlan(0.2, "optimal", 8.0, line(8.0), None, "horizon")
    assert not planner._slips(horizon, 1.0)    # not comparable arrivals
    # If the plan in use now runs into an obstacle, the later plan is taken.
    planner.tracker.update([ObstacleObservation("post", 6.0, 0.0, 0.5, 1.0)], 1.0)
    assert not planner._slips(later, 1.0)


def test_latency_compensation_plans_from_the_predicted_state():
    planner = RecedingHorizonPlanner(
        VehicleParams(), PlannerConfig().updated(nodes=12, slots=2, solve_budget=0.1)
    )
    planner.set_goal(Goal(20.0, 0.0, 0.0), 0.0)
    moving = StateEstimate(0.0, 0.0, 0.0, 0.0, 2.0, 0.0)
    planner.update(moving, [], 0.0)
    plan = planner.pending
    assert plan is not None and plan.t0 == pytest.approx(0.1)
    # The plan starts where the vehicle will be when it applies: with no plan yet the command
    # is zero, so the base brakes at 5 m/s^2 from 2 m/s for 0.1 s: x = 0.2 - 0.025 = 0.175 m.
    start = plan.state(plan.t0)
    assert start[0] == pytest.approx(0.175, abs=2e-3)
    assert start[3] == pytest.approx(1.5, abs=1e-3)
    # Until then there is no plan to follow (zero command); from t0 on the plan's speed, taken
    # the automatic lead (half the measured interval between commands: here the two calls
    # are 0.1 s apart) ahead, at the plan's own position.
    assert planner.command(moving, 0.0) == (0.0, 0.0)
    lead = planner.config.command_latency + 0.05
    ref = plan.state(0.1 + lead)
    there = StateEstimate(0.1, float(ref[0]), float(ref[1]), float(ref[2]), 1.5, 0.0)
    v, w = planner.command(there, 0.1)
    assert v == pytest.approx(float(ref[3]), abs=1e-6) and w == pytest.approx(0.0, abs=0.05)
    assert 1.5 < v < 1.5 + 5.0 * lead + 1e-6


def test_router_finds_the_way_round_a_wall():
    wall = [CircleObstacle(10.0, y, 0.6) for y in np.arange(-8.0, 8.5, 1.0)]
    route = GridRouter(Workspace(-20, 30, -20, 20), 0.5, 0.6).route([0, 0], [20, 0], wall)
    assert route is not None and route.blocked
    assert route.length > 2 * math.hypot(10, 9) - 1.0
    assert np.abs(route.points[:, 1]).max() > 8.5


def test_planner_survives_bad_inputs():
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig().updated(nodes=10, slots=2))
    planner.set_goal(Goal(10.0, 0.0, 0.0), 0.0)
    planner.update(StateEstimate(0.0, float("nan"), 0.0, 0.0), [], 0.0)
    bad = [
        ObstacleObservation("x", float("inf"), 0, 1, 0.0),
        ObstacleObservation("y", 3, 0, -1, 0.0),
    ]
    planner.update(StateEstimate(0.0, 0.0, 0.0, 0.0), bad, 0.0)
    assert not planner.tracker.tracks
    v, w = planner.command(StateEstimate(0.2, 0.0, 0.0, 0.0), 0.2)
    assert math.isfinite(v) and math.isfinite(w)
    with pytest.raises(ValueError, match="goal must be finite"):
        planner.set_goal(Goal(float("nan"), 0.0, 0.0), 0.0)
    with pytest.raises(ValueError, match="replan_period"):
        PlannerConfig().updated(replan_period=0.0)


def test_v2_scenario_errors_name_the_field(tmp_path):
    base = yaml.safe_load((CL / "late_obstacle.yaml").read_text())
    cases = [
        (
            ("obstacles", 1, "waypoints"),
            [[0, 1, 1], [0, 2, 2]],
            r"obstacles\[1\]\.waypoints\[1\]\[0\]: times must increase",
        ),
        (("obstacles", 1, "x"), 3.0, r"obstacles\[1\]\.x: not allowed with waypoints"),
        (
            ("planner",),
            {"replan_period": -1},
            r"planner: replan_period: must be in \[0.02, 5\], got -1",
        ),
        (("planner",), {"speed": 1}, r"planner\.speed: unknown key"),
        (
            ("planner",),
            {"tracker": {"timeout": 0}},
            r"planner: tracker\.timeout: must be in \[0.05, 60\], got 0",
        ),
        (("noise",), {"odom_pos": -0.1}, r"noise\.odom_pos: must be >= 0"),
        (("sensing_range",), 0, r"sensing_range: must be > 0"),
        (("seed",), 1.5, r"seed: must be an integer"),
        (("sim",), {"dt": 0.1}, r"sim\.dt: must not exceed the control period"),
        (
            ("goal_changes",),
            [{"t": 2, "x": 99, "y": 0, "yaw": 0}],
            r"goal_changes\[0\]: .* outside the bounds",
        ),
        (("obstacles", 0, "appear_at"), -1.0, r"obstacles\[0\]\.appear_at: must be >= 0"),
    ]
    for path, value, pattern in cases:
        data = yaml.safe_load(yaml.safe_dump(base))
        node = data
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
        with pytest.raises(ScenarioError, match=pattern):
            parse_scenario(data, "v2.yaml")
    bad = tmp_path / "bad.yaml"
    data = yaml.safe_load(yaml.safe_dump(base))
    data["planner"] = {"nodes": 1}
    bad.write_text(yaml.safe_dump(data))
    proc = subprocess.run(
        [sys.executable, "-m", "ugv_ps_planner.cli.sim", str(bad)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert (
        proc.returncode == 2 and "planner: nodes" in proc.stderr and "Traceback" not in proc.stderr
    )


def test_sim_cli_json_has_every_key(tmp_path):
    out = tmp_path / "run.json"
    png = tmp_path / "run.png"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ugv_ps_planner.cli.sim",
            str(CL / "head_on.yaml"),
            "--json",
            str(out),
            "--plot",
            str(png),
        ],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=300,
        env=machine_environment(),
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    for key in SIM_KEYS:
        assert key in doc
    assert set(doc["solve_ms"]) == {"median", "p95", "max"}
    assert doc["reached"] and doc["collisions"] == 0
    assert len(doc["trajectory"]["t"]) == len(doc["trajectory"]["x"]) > 100
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert "REACHED" in proc.stdout
    assert doc["numerics"].endswith("numerics not pinned")  # wall-clock timing: as it is


def test_sim_cli_runs_the_reproducible_mode_with_pinned_numerics(tmp_path):
    data = yaml.safe_load((CL / "thesis_free_45_45.yaml").read_text())
    data.update(goal={"x": 4.0, "y": 4.0, "yaw": 0.7853981634}, time_limit=10.0,
                planner={"timing": "iterations"})
    scenario, out = tmp_path / "short.yaml", tmp_path / "run.json"
    scenario.write_text(yaml.safe_dump(data))
    env = machine_environment()
    proc = subprocess.run(
        [sys.executable, "-m", "ugv_ps_planner.cli.sim", str(scenario), "--json", str(out),
         "--quiet"], capture_output=True, text=True, cwd=ROOT, timeout=300, env=env,
    )
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(out.read_text())
    assert doc["reached"] and doc["numerics"].endswith("(baseline only), OpenBLAS core "
                                                       "Prescott, libm baseline, numerics pinned")


def test_contacts_are_split_into_while_moving_and_while_stopped():
    doc = {
        "name": "contacts", "start": {"x": 0.0, "y": 0.0, "yaw": 0.0},
        "goal": {"x": 10.0, "y": 0.0, "yaw": 0.0},
        "obstacles": [{"x": 5.0, "y": 0.0, "radius": 0.5},
                      {"name": "runner", "x": -8.0, "y": 0.0, "vx": 2.0, "radius": 0.5}],
    }
    scenario = parse_scenario(doc, "contacts")
    recorder = RunRecorder(scenario, World(scenario.obstacles))
    # Standing at the origin while the runner arrives (t = 3.5 s: 1 m from it), then clear.
    for t in np.arange(0.0, 4.0, 0.01):
        recorder.physics(float(t), np.array([0.0, 0.0, 0.0, 0.0, 0.0]))
    recorder.physics(4.01, np.array([0.0, -3.0, 0.0, 0.0, 0.0]))
    # Driving into the post.
    recorder.physics(5.0, np.array([4.2, 0.0, 0.0, 1.0, 0.0]))
    m = recorder.result("test", PlannerStats(), 0.3).metrics
    assert m["collisions"] == 2
    assert m["collisions_stopped"] == 1 and m["collisions_moving"] == 1


@pytest.mark.parametrize("tracker, expected", [
    ({}, 0.02),
    ({"tracker": {"maneuver_gate": 9.2}}, 0.02),  # another tracker field keeps the calibration
    ({"tracker": {"position_noise": 0.07}}, 0.07),
])
def test_the_simulated_planner_knows_the_sensor_noise_unless_the_scenario_sets_it(
        tracker, expected):
    from ugv_ps_planner.sim.simulate import make_planner
    scenario = parse_scenario({
        "name": "calibrated", "start": {"x": 0.0, "y": 0.0, "yaw": 0.0},
        "goal": {"x": 3.0, "y": 0.0, "yaw": 0.0}, "noise": {"obstacle_pos": 0.02},
        "planner": tracker,
    }, "<calibrated>")
    planner = make_planner("ps", scenario)
    assert planner.tracker.config.position_noise == pytest.approx(expected)
