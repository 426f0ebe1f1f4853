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

"""The receding-horizon policy under faults: parked safety, arrival, bad estimates, bounds."""

from dataclasses import replace
import math

import numpy as np
import pytest
from ugv_ps_planner.core.datatypes import Goal, ObstacleObservation, StateEstimate, Workspace
from ugv_ps_planner.models.vehicle import step_toward, VehicleParams
from ugv_ps_planner.planning.config import PlannerConfig
from ugv_ps_planner.planning.fallback import brake_plan
from ugv_ps_planner.planning.plans import TimedPlan
from ugv_ps_planner.planning.protocol import PlannerStats, SOLVE_WINDOW
from ugv_ps_planner.planning.receding_horizon import (
    check_planner_setup, first_sight_range, MAX_HOLD, REACHED_HYSTERESIS,
    RecedingHorizonPlanner,
)
from ugv_ps_planner.planning.route import GridRouter
from ugv_ps_planner.planning.workspace import MAX_ROUTE_CELLS
from ugv_ps_planner.sim.clutter import FieldSpec, post_field
from ugv_ps_planner.sim.scenario import load_scenario, parse_scenario
from ugv_ps_planner.sim.simulate import simulate
import yaml

PARKED = """
name: parked_mover
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 2.0, y: 0.0, yaw: 0.0}
bounds: {x: [-20, 20], y: [-20, 30]}
obstacles:
  # Waits far away, then runs at the parked vehicle at 5 m/s: 3 s from sensing to contact.
  - {name: runner, radius: 0.5, waypoints: [[0, 2.0, 25.0], [6, 2.0, 25.0], [11.0, 2.0, 0.0],
                                            [14.0, 2.0, -15.0]]}
sensing_range: 15.0
time_limit: 24.0
sim: {stop_at_goal: false}
"""


def test_a_parked_vehicle_evades_a_mover_heading_for_it():
    scenario = parse_scenario(yaml.safe_load(PARKED), "parked")
    result = simulate(scenario)
    m = result.metrics
    assert m["collisions"] == 0 and m["min_clearance"] > 0.0, m["min_clearance"]
    assert m["evasions"] >= 1 and m["replan_reasons"].get("parked_threat", 0) >= 1
    # It had arrived and stood before the runner came, and it went back to the goal after.
    before = result.states[(result.times > 4.0) & (result.times < 7.0)]
    assert np.all(np.hypot(before[:, 0] - 2.0, before[:, 1]) < 0.3)
    final = result.states[-1]
    assert math.hypot(final[0] - 2.0, final[1]) < 0.6


def test_reached_is_not_reported_while_an_evasion_has_moved_the_vehicle_off_the_goal():
    # A run (or a user's mission logic) ends on "reached": it must not be reported while the
    # vehicle is metres away on an evasion, only once it is back (or never moved).
    scenario = parse_scenario(yaml.safe_load(PARKED), "parked")
    seen = []

    def record(t: float, planner: RecedingHorizonPlanner) -> None:
        if planner.state is not None:
            off = math.hypot(planner.state.x - 2.0, planner.state.y)
            seen.append((t, planner.goal_reached, off, planner.snapshot.reached))

    result = simulate(scenario, on_control=record)
    assert result.metrics["evasions"] >= 1
    tolerance = PlannerConfig().goal_tolerance
    first = next(i for i, row in enumerate(seen) if row[1])
    away = [row for row in seen[first:] if row[2] > REACHED_HYSTERESIS * tolerance + 0.05]
    assert away, "the evasion did not move the vehicle off the goal"
    assert not any(reached or snap for _, reached, _, snap in away), away[:3]
    assert any(reached for _, reached, _, _ in seen[-20:])  # back, and reached again


FAST = """
name: fly_through
vehicle: {radius: 0.42, v_max: 10.0, omega_max: 1.0, accel_max: 5.0, alpha_max: 2.0}
bounds: {x: [-20, 60], y: [-30, 30]}
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 30.0, y: 2.0, yaw: 0.0}
time_limit: 30.0
"""


def test_reached_means_inside_the_tolerances_at_rest():
    planner = RecedingHorizonPlanner(VehicleParams(v_max=10.0), PlannerConfig())
    planner.set_goal(Goal(5.0, 0.0, 0.0), 0.0)
    planner.update(StateEstimate(0.0, 5.0, 0.05, 0.0, 6.0, 0.0), [], 0.0)  # through, at speed
    assert not planner.goal_reached
    planner.update(StateEstimate(0.1, 5.0, 0.05, 0.0, 0.05, 0.0), [], 0.1)  # there, at rest
    assert planner.goal_reached
    # A fast vehicle does not latch "reached" on the way through and stop beyond the goal.
    scenario = parse_scenario(yaml.safe_load(FAST), "fast")
    m = simulate(scenario).metrics
    assert m["reached"] and m["collisions"] == 0
    assert m["final_position_error"] < PlannerConfig().goal_tolerance + 0.05


def test_impossible_stale_and_backwards_estimates_are_ignored_and_counted():
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    planner.set_goal(Goal(10.0, 0.0, 0.0), 0.0)
    planner.update(StateEstimate(1.0, 0.0, 0.0, 0.0, 1.0, 0.0), [], 1.0)
    for bad, now in ((StateEstimate(1.1, 0.1, 0.0, 0.0, 50.0, 0.0), 1.1),  # 50 m/s
                     (StateEstimate(1.2, 0.1, 0.0, 0.0, 1.0, 20.0), 1.2),  # 20 rad/s
                     (StateEstimate(0.7, 0.1, 0.0, 0.0, 1.0, 0.0), 1.3),  # behind the last one
                     (StateEstimate(9.0, 0.1, 0.0, 0.0, 1.0, 0.0), 1.3)):  # 7.7 s ahead
        planner.update(bad, [], now)
        assert planner.state.t == 1.0 and planner.state.v == 1.0
    assert planner.rejected_states == {"implausible": 2, "backwards": 1, "stale_or_future": 1}
    assert planner.snapshot.rejected_states == planner.rejected_states


def test_a_stop_never_commands_more_than_the_last_command():
    vehicle = VehicleParams()
    planner = RecedingHorizonPlanner(vehicle, PlannerConfig())
    state = StateEstimate(0.0, 0.0, 0.0, 0.0, 1.0, 0.5)
    planner.state = state
    planner._last_command = (1.0, 0.5)
    # A brake plan computed from an estimate far faster than what was commanded.
    plan = brake_plan(np.array([0.0, 0.0, 0.0, 2.9, 4.0]), 0.0, vehicle, [])
    assert plan.kind == "brake"
    planner._set_plans(plan, None)
    commands = [planner.command(state, t) for t in np.arange(0.0, 1.5, 0.05)]
    v = np.array([c[0] for c in commands])
    w = np.array([c[1] for c in commands])
    assert v.max() <= 1.0 and w.max() <= 0.5
    assert np.all(np.diff(np.abs(v)) <= 1e-12) and np.all(np.diff(np.abs(w)) <= 1e-12)
    assert abs(v[-1]) < 1e-9 and abs(w[-1]) < 1e-9


@pytest.mark.parametrize(
    "change, needle",
    [
        ({"route_resolution": 0.1}, "route_resolution: 0.1 m gives 1,002,001 route cells"),
        ({"nodes": 100, "slots": 64, "check_points": 20}, "nodes, slots, check_points: N = 100"),
        ({"nodes": 60, "slots": 16, "check_points": 3}, "beyond the bounds of 800"),
    ],
)
def test_settings_beyond_the_memory_and_build_bounds_are_refused(change, needle):
    config = PlannerConfig().updated(**change)
    with pytest.raises(ValueError, match=needle):
        check_planner_setup(config, VehicleParams(), Workspace())
    with pytest.raises(ValueError, match=needle):
        RecedingHorizonPlanner(VehicleParams(), config, Workspace())


def test_a_fine_route_grid_without_a_box_gets_a_window_within_the_cell_bound():
    # A given box is checked as it is; without one the window is sized to the bound instead.
    config = PlannerConfig().updated(route_resolution=0.1)
    planner = RecedingHorizonPlanner(VehicleParams(), config)
    assert planner.workspace_policy.mode == "window"
    assert GridRouter.cell_count(planner.workspace, 0.1) <= MAX_ROUTE_CELLS


def test_values_outside_the_ranges_are_refused_naming_the_field():
    for change, needle in (({"route_resolution": 0.02}, "route_resolution: must be in"),
                           ({"k_along": 1e9}, "k_along: must be in"),
                           ({"feedforward_lead": 1e6}, "feedforward_lead: must be in")):
        with pytest.raises(ValueError, match=needle):
            PlannerConfig().updated(**change)
    for change, needle in (({"timeout": 1e12}, "tracker.timeout: must be in"),
                           ({"position_noise": 0.0}, "tracker.position_noise: must be in")):
        with pytest.raises(ValueError, match=needle):
            replace(PlannerConfig().tracker, **change)


def test_every_setting_takes_effect_on_reconfigure():
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    optimizer = planner.optimizer
    new = PlannerConfig().updated(verify_integration=True, margin=0.3, w_effort=0.5,
                                  w_clearance=2.0, tracker={"timeout": 2.5})
    assert not planner.needs_rebuild(new)
    planner.reconfigure(new)
    assert planner.optimizer is optimizer  # no rebuild was needed
    for name in ("verify_integration", "margin", "w_effort", "w_clearance"):
        assert getattr(planner.optimizer.config, name) == getattr(new.problem, name), name
    assert planner.tracker.config.timeout == 2.5
    rebuilt = new.updated(nodes=12)
    assert planner.needs_rebuild(rebuilt)
    planner.reconfigure(rebuilt)
    assert planner.optimizer.config.nodes == 12 and planner.optimizer.config.verify_integration


def test_timing_statistics_keep_a_bounded_window():
    stats = PlannerStats()
    for k in range(SOLVE_WINDOW + 500):
        stats.solve_times.append(k * 1e-3)
    assert len(stats.solve_times) == SOLVE_WINDOW
    assert stats.solve_ms()["max"] == pytest.approx((SOLVE_WINDOW + 499) * 1.0)


def test_observations_without_a_state_still_update_the_tracks():
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    planner.observe([ObstacleObservation("post", 3.0, 0.0, 0.5, 0.0)], 0.0)
    assert planner.snapshot.tracks == 1 and planner.snapshot.obstacles[0].ident == "post"
    planner.forget("post")
    assert not planner.tracker.tracks


def test_hold_stops_along_a_verified_manoeuvre_from_the_dead_reckoned_state():
    # Driving at full speed around a post; then the estimates stop (stale or faulted odometry).
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    planner.set_goal(Goal(16.0, 0.0, 0.0), 0.0)
    post = ObstacleObservation("post", 8.0, 0.0, 0.5, 0.0)
    state = StateEstimate(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    t = 0.0
    while state.x < 5.5:  # follow the plan perfectly, feeding the planner its own states
        planner.update(state, [replace(post, stamp=t)], t)
        t += 0.05
        ref = (planner.pending or planner.plan).state(t)
        state = StateEstimate(t, *ref)
    assert state.v > 2.0
    hold_at = t + 0.3  # the last estimate is 0.3 s old
    planner.hold(hold_at, "stale_odometry")
    plan = planner.plan
    assert plan.kind in ("brake", "evade") and planner.stats.reasons["hold_stale_odometry"] == 1
    # The stop starts where the vehicle is by now (dead-reckoned), not where it was last seen.
    start = plan.state(hold_at)
    assert start[0] > state.x + 0.5
    times = np.linspace(hold_at, plan.t_end, 200)
    states = plan.states(times)
    gaps = np.hypot(states[:, 0] - 8.0, states[:, 1]) - 0.5 - 0.42
    assert gaps.min() > 0.0
    assert abs(states[-1, 3]) < 1e-6
    # Commands without a state are the plan's feed-forward, down to zero.
    v_end, w_end = planner.command(None, plan.t_end + 0.1)
    assert v_end == 0.0 and w_end == 0.0
    planner.hold(hold_at + 0.1, "stale_odometry")  # a stop under way is kept
    assert planner.plan is plan


def test_in_a_post_field_a_failed_solve_never_leaves_the_vehicle_without_a_safe_stop():
    # Dense posts and solves that often run out of time: whatever is kept must end in a stop
    # that keeps the margin. Before, seeds 0 and 3 of this family drove into a post when a kept
    # horizon plan ran out in motion and the stop from its end was too late.
    driven = 0.0
    for seed in range(4):
        doc = post_field(seed, FieldSpec(posts=45, gap=1.35), time_limit=12.0)
        m = simulate(parse_scenario(doc, "posts")).metrics
        assert m["collisions"] == 0 and m["min_clearance"] > 0.0, (seed, m["min_clearance"])
        driven += m["path_length"]
    assert driven > 20.0  # the family is not one of standing vehicles


def test_iteration_timing_caps_iterations_and_gives_the_same_run_twice():
    config = PlannerConfig().updated(timing="iterations", iteration_cost=0.002, slowdown=4.0,
                                     min_solve_iterations=0)
    solver = config.problem_config().solver
    assert math.isinf(solver.max_wall_time)
    assert solver.max_iter == solver.warm_max_iter == int(0.1 / (0.002 * 4.0))
    wall = PlannerConfig().updated(slowdown=2.0, min_solve_iterations=0).problem_config().solver
    assert math.isclose(wall.max_wall_time, 0.05)
    scenario = parse_scenario(yaml.safe_load(PARKED), "parked")
    runs = []
    for _ in range(2):
        sc = replace(scenario, planner={"timing": "iterations"}, time_limit=10.0)
        m = simulate(sc).metrics
        runs.append((m["replans"], m["fallbacks"], m["solve_ms"], m["min_clearance"],
                     m["trajectory"]["x"][-1]))
    assert runs[0] == runs[1]


def test_a_slow_computer_stretches_the_budget_to_a_cold_solve_and_plans_further_ahead():
    # 12 ms per iteration (slowdown 4): 0.1 s would hold 8 iterations, fewer than any cold
    # solve needs; the budget stretches to min_solve_iterations instead.
    config = PlannerConfig().updated(timing="iterations", slowdown=4.0)
    assert math.isclose(config.budget(), 30 * 0.003 * 4.0)
    assert config.problem_config().solver.max_iter == 30
    wall = PlannerConfig().updated(slowdown=4.0).problem_config().solver
    assert math.isclose(wall.max_wall_time, 30 * 0.003)  # the same iterations at full speed
    # The machine's own speed changes nothing at slowdown 1 (30 x 3 ms < 0.1 s).
    assert PlannerConfig().budget() == PlannerConfig().solve_budget


@pytest.mark.parametrize("name", ["thesis_free_45_45", "thesis_multiple_obstacles", "walls"])
def test_a_four_times_slower_computer_still_reaches_the_goal_and_replans_only_when_done(name):
    # With the fixed 0.1 s budget, these stood on fallbacks at slowdown 4 (8 iterations).
    scenario = load_scenario(f"scenarios/closed_loop/{name}.yaml")
    scenario = replace(scenario, planner={**scenario.planner, "timing": "iterations",
                                          "slowdown": 4.0})
    starts = []

    def on_control(t, planner):
        if planner.stats.replans > len(starts):
            starts.append((t, planner.stats.solve_times[-1]))

    m = simulate(scenario, on_control=on_control).metrics
    assert m["reached"] and m["collisions"] == 0
    # A replan's computation is charged to simulated time: none starts before the last ends.
    # (on_control sees a replan at the next control step, so both times lag it equally.)
    for (t0, busy), (t1, _) in zip(starts, starts[1:]):
        assert t1 - t0 >= busy - 1e-6, (t0, busy, t1)


def test_position_only_goals_in_a_scenario_file_reach_without_turning_round():
    doc = {"name": "free_heading", "start": {"x": 0.0, "y": 0.0, "yaw": 0.0},
           "goal": {"x": 12.0, "y": 1.0, "yaw": 3.14}, "time_limit": 20.0,
           "planner": {"yaw_tolerance": math.inf}}
    free = simulate(parse_scenario(doc, "free")).metrics
    fixed = simulate(parse_scenario(dict(doc, planner={}), "fixed")).metrics
    assert free["reached"] and fixed["reached"] and free["collisions"] == 0
    assert free["time_to_goal"] < fixed["time_to_goal"] - 0.5
    assert abs(math.remainder(free["trajectory"]["yaw"][-1], 2 * math.pi)) < 0.6


@pytest.mark.parametrize("rate", [10.0, 20.0, 50.0, 100.0])
def test_the_command_lead_follows_the_measured_control_rate_unless_set(rate):
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    assert planner.command_lead(0.0) == pytest.approx(0.025)  # before a period is seen
    for k in range(1, 30):
        lead = planner.command_lead(k / rate)
    assert lead == pytest.approx(0.5 / rate)
    fixed = RecedingHorizonPlanner(VehicleParams(), PlannerConfig(feedforward_lead=0.07))
    for k in range(5):
        assert fixed.command_lead(k / rate) == 0.07


def test_the_monitor_holds_a_command_for_the_longest_recent_period():
    # A loaded computer stretches some control periods: the collision monitor's stop must
    # brake after the longest of them, not the median (capped, for a pause).
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    assert planner.command_hold() == 0.0  # before two commands
    for t in (0.0, 0.05, 0.10, 0.15, 0.45, 0.50):
        planner.command_lead(t)
    assert planner.command_hold() == pytest.approx(0.30)
    planner.command_lead(5.0)
    assert planner.command_hold() == pytest.approx(MAX_HOLD)


def test_commands_reach_the_monitor_with_the_previous_command_latency_and_hold():
    # The monitor rolls out the previous command over the latency, then this one over the
    # hold: the planner must pass all three (not the defaults).
    config = PlannerConfig(command_latency=0.04)
    planner = RecedingHorizonPlanner(VehicleParams(), config)
    seen = []
    original = planner.monitor.check

    def spy(x, command, raw, sensed=None, previous=None, latency=0.0, hold=0.0):
        seen.append((previous, latency, hold))
        return original(x, command, raw, sensed, previous, latency, hold)

    planner.monitor.check = spy
    planner.set_goal(Goal(16.0, 0.0, 0.0), 0.0)
    post = ObstacleObservation("post", 8.0, 0.0, 0.5, 0.0)
    state = StateEstimate(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    sent = []
    for k in range(6):
        t = 0.1 * k
        planner.update(replace(state, t=t), [replace(post, stamp=t)], t)
        sent.append(planner.command(replace(state, t=t), t))
    assert len(seen) >= 3, "the monitor saw too few commands"
    previous, latency, hold = seen[-1]
    assert previous == pytest.approx(sent[-2])  # the command the base still executes
    assert latency == pytest.approx(0.04) and hold == pytest.approx(0.1)


def test_solves_failing_at_rest_facing_away_from_the_route_give_a_recovery_turn():
    from ugv_ps_planner.planning.fallback import brake_plan
    from ugv_ps_planner.planning.route import Route

    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    planner._last_route = Route(np.array([[0.0, 0.0], [-5.0, 0.5]]), 5.02, False)
    x = np.array([0.0, 0.0, 0.0, 0.0, 0.0])  # at rest, facing +x; the way is -x
    brake = brake_plan(x, 0.0, planner.vehicle, [])
    kinds = [planner._recovery_turn(brake, x, 0.1 * k).kind for k in range(4)]
    assert kinds == ["brake", "brake", "turn", "turn"]
    turn = planner._recovery_turn(brake, x, 1.0)
    end = turn.state(turn.t_end)
    assert abs(math.remainder(end[2] - math.atan2(0.5 * 1.5 / 5.02, -1.5), 2 * math.pi)) < 0.1
    # Moving, or already facing the way: no turn.
    moving = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    moving._last_route = planner._last_route
    fast = np.array([0.0, 0.0, 0.0, 1.0, 0.0])
    assert all(moving._recovery_turn(brake, fast, 0.1 * k).kind == "brake" for k in range(5))
    facing = np.array([0.0, 0.0, math.pi, 0.0, 0.0])
    assert all(moving._recovery_turn(brake, facing, 0.1 * k).kind == "brake" for k in range(5))


def test_replans_every_cycle_do_not_keep_a_pending_plan_from_taking_over():
    # Found in a 200 m global-path run: the vehicle, stopped off its plan by the collision
    # monitor, was more than deviation_threshold from the *active* plan at every cycle. Each
    # cycle replanned ("deviation") and replaced the pending plan -- which starts from where
    # the vehicle is -- before its start time came: it never took over (4,048 replans, the
    # vehicle stood for 170 s).
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    planner.set_goal(Goal(6.0, 0.0, 0.0), 0.0)
    planner.update(StateEstimate(0.0, 0.0, 0.0, 0.0), [], 0.0)
    t = 0.0
    while planner.pending is not None:
        t += 0.05
        planner.update(StateEstimate(t, 0.0, 0.0, 0.0), [], t)
    first = planner.plan
    # The vehicle is now held 1.5 m off the plan's position (pushed sideways, at rest).
    t += 1.0
    taken = []
    for _ in range(20):  # 1 s of control cycles at 20 Hz
        t += 0.05
        planner.update(StateEstimate(t, 1.0, 1.5, 0.0), [], t)
        taken.append(planner.plan is not first)
    assert planner.stats.reasons.get("deviation", 0) >= 1
    assert any(taken), "the plan from the vehicle's position never took over"
    start = planner.plan.state(planner.plan.t0)
    assert math.hypot(start[0] - 1.0, start[1] - 1.5) < 0.2


def _pass_by(stood_before: bool, step: float = 0.05):
    """Drive past someone standing 0.3 m beside the straight path; return planner, speeds."""
    vehicle = VehicleParams(radius=0.35, v_max=1.5, accel_max=1.5, alpha_max=3.0, omega_max=2.0)
    planner = RecedingHorizonPlanner(vehicle, PlannerConfig())
    planner.set_goal(Goal(14.0, 0.0, 0.0), 0.0)
    x = np.zeros(5)
    t, passing = 0.0, []
    while t < 25.0 and not planner.goal_reached:
        # A walker ahead, walking the same way, stops at (7, 0.95) at t = 1.5 s; or a post.
        px = 7.0 - (max(1.5 - t, 0.0) if stood_before else 0.0)
        state = StateEstimate(t, *x)
        planner.update(state, [ObstacleObservation("p", px, 0.95, 0.3, t)], t)
        v, w = planner.command(state, t)
        x = step_toward(x, v, w, step, vehicle)  # a base that follows its commands
        t += step
        if abs(x[0] - 7.0) < 0.3:  # abreast of them
            passing.append(abs(x[3]))
    return planner, passing


def test_the_vehicle_passes_a_standing_person_no_faster_than_it_can_stop_before_they_reach_it():
    # A person who stopped can set off: passing 0.3 m from them at full speed, a start
    # unseen yet would meet the vehicle before it could stop. A post cannot: no slowdown.
    post, post_speeds = _pass_by(stood_before=False)
    person, person_speeds = _pass_by(stood_before=True)
    assert post.stats.standing_slowdowns == 0 and min(post_speeds) > 1.4
    assert person.stats.standing_slowdowns >= 1
    # Abreast of the person it is slow (a stop from there takes < 0.5 s), and it slowed
    # rather than stopping and setting off again.
    assert max(person_speeds) < 0.7, max(person_speeds)
    assert min(person_speeds) > 0.1 and person.stats.brakes == 0
    assert post.goal_reached and person.goal_reached


def test_the_stop_guard_allows_for_the_longest_recent_gap_between_updates():
    # A solve that holds the planning thread leaves a longer gap before the next check: the
    # guard's stop must start after it, not after the typical interval.
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    for t in (0.0, 0.05, 0.1, 0.35, 0.4, 0.4):
        planner.update(StateEstimate(t, 0.0, 0.0, 0.0, 0.0, 0.0), [], t)
    assert planner._update_gap() == pytest.approx(0.25)
    for k in range(1, 40):  # a long idle pause ages out of the window, and is capped
        t = 5.0 + 0.05 * k
        planner.update(StateEstimate(t, 0.0, 0.0, 0.0, 0.0, 0.0), [], t)
    assert planner._update_gap() == pytest.approx(0.05)


def test_the_first_sight_range_is_what_a_mover_and_the_vehicle_close_before_it_is_certain():
    veh = VehicleParams(radius=0.25, v_max=2.0, accel_max=3.0)
    cfg = PlannerConfig()
    planner = RecedingHorizonPlanner(veh, cfg)
    uncertain = (cfg.tracker.static_age + cfg.replan_period + cfg.budget()
                 + cfg.command_latency)
    expected = ((cfg.tracker.reach_speed + 2.0) * uncertain + 2.0**2 / 6.0 + 0.25
                + cfg.problem.margin)
    assert planner.tracker.first_sight == pytest.approx(expected)
    # A faster class widens it; a slower computer (a longer budget) too.
    fast = replace(cfg, tracker=replace(cfg.tracker, classes="carts=2.0/5.0"))
    slow = replace(cfg, slowdown=4.0)
    assert first_sight_range(fast, veh) > expected
    assert first_sight_range(slow, veh) >= expected
    planner.reconfigure(replace(cfg, tracker=replace(cfg.tracker, first_sight_range=3.0)))
    assert planner.tracker.first_sight == 3.0


def test_a_field_of_marker_posts_is_crossed_through_a_corridor_with_few_fallbacks():
    # ~200 noisy posts as tracked circles (objects mode, no scans): they come into view as
    # structure, the slots cannot hold them, so they go into the corridor. With every new post
    # a mover of unknown velocity for its first second and the posts in the slots, this world
    # ran on fallbacks for all 437 of its replans and never arrived. What remains are solves
    # that reach their iteration cap as the corridor changes (29 of 107 here, measured).
    doc = post_field(103, FieldSpec(length=20.0, width=8.0, posts=260, gap=0.6),
                     sensing_range=10.0, name="marker_posts")
    doc.update(vehicle={"radius": 0.25, "v_max": 2.0, "omega_max": 3.0, "accel_max": 3.0,
                        "alpha_max": 6.0}, perception="objects")
    doc.setdefault("planner", {})["timing"] = "iterations"
    m = simulate(parse_scenario(doc, "marker_posts")).metrics
    assert m["reached"] and not m["collided"]
    assert m["fallbacks"] <= 0.35 * m["replans"], (m["fallbacks"], m["replans"])
    assert m["time_to_goal"] < 25.0


def _moving_plan(t0, x0, vx, vy):
    """Return a plan from (x0, 0) at t0 with constant velocity (vx, vy) for 10 s."""
    speed, heading = math.hypot(vx, vy), math.atan2(vy, vx)

    def evaluate(rel):
        rel = np.atleast_1d(rel)
        return np.stack([x0 + vx * rel, vy * rel, 0 * rel + heading, 0 * rel + speed, 0 * rel],
                        axis=-1)
    return TimedPlan(t0, "optimal", 10.0, evaluate, None, "goal")


def test_a_plan_ready_after_its_start_is_refused_only_when_it_takes_over_off_course():
    planner = RecedingHorizonPlanner(VehicleParams(), PlannerConfig())
    planner.set_goal(Goal(10.0, 0.0, 0.0), now=0.0)
    planner.state = StateEstimate(0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    planner._set_plans(_moving_plan(0.0, 0.0, 1.0, 0.0), None)  # on it, at 1 m/s along x
    t_apply = 0.2
    latency = planner.config.command_latency
    same = _moving_plan(t_apply, 0.2, 1.0, 0.0)        # the path the vehicle is on
    aside = _moving_plan(t_apply, 0.2, 0.6, 0.8)       # the same speed, 53 degrees aside
    on_time = t_apply - latency
    assert not planner._arrives_off_course(aside, t_apply, on_time)
    assert not planner._arrives_off_course(same, t_apply, t_apply + 0.5)
    # 0.5 s late: the vehicle went on along x, the new plan went aside (about 0.45 m apart).
    assert planner._arrives_off_course(aside, t_apply, t_apply + 0.5)
    # Slightly late, within the margin the plan keeps for tracking error: taken.
    assert not planner._arrives_off_course(aside, t_apply, on_time + 0.02)
