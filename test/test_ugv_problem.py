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

"""The UGV problem: analytic optimum, kinematics, dense clearance, warm starts, options."""

from dataclasses import replace
import math

import numpy as np
import pytest
from ugv_ps_planner.core.angles import unwrap_near
from ugv_ps_planner.core.datatypes import Goal, Workspace
from ugv_ps_planner.models.vehicle import kinematics, VehicleParams
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.obstacles.queries import surface_clearance
from ugv_ps_planner.planning.problem import UGVProblemConfig, UGVTrajectoryOptimizer

PI4 = math.pi / 4
START = np.array([0.0, 0.0, PI4, 0.0, 0.0])
GOAL = Goal(30.0, 30.0, PI4)
T_STAR = math.hypot(30, 30) / 3.0 + 3.0 / 5.0  # 14.742 s


def optimizer(**kwargs) -> UGVTrajectoryOptimizer:
    vehicle = kwargs.pop("vehicle", VehicleParams())
    return UGVTrajectoryOptimizer(vehicle, UGVProblemConfig(**kwargs))


@pytest.mark.parametrize("nodes", [20, 30])
def test_minimum_time_matches_analytic_optimum(nodes):
    solution = optimizer(nodes=nodes, objective="time", slots=0).solve(START, GOAL)
    assert solution.success, solution.status
    assert T_STAR == pytest.approx(14.742, abs=1e-3)
    assert solution.tf == pytest.approx(T_STAR, rel=5e-3)
    # Rest to rest on the straight line at the speed limit.
    assert np.max(solution.x[:, 3]) == pytest.approx(3.0, abs=1e-6)
    np.testing.assert_allclose(solution.x[-1], [30, 30, PI4, 0, 0], atol=1e-6)
    assert solution.integration_error < 1e-3


def test_offset_kinematics_sign_by_finite_differences():
    """y_C = y_A + d sin(yaw): differentiating the axle trajectory must give the model's rate."""
    d = 0.3
    t = np.linspace(0.0, 2.0, 2001)
    yaw = 0.4 + 0.8 * t - 0.2 * t**2
    omega = 0.8 - 0.4 * t
    v = 1.0 + 0.5 * np.sin(t)
    dt = t[1] - t[0]
    xa = np.concatenate(
        [[0.0], np.cumsum(0.5 * (v[1:] * np.cos(yaw[1:]) + v[:-1] * np.cos(yaw[:-1])) * dt)]
    )
    ya = np.concatenate(
        [[0.0], np.cumsum(0.5 * (v[1:] * np.sin(yaw[1:]) + v[:-1] * np.sin(yaw[:-1])) * dt)]
    )
    xc = xa + d * np.cos(yaw)
    yc = ya + d * np.sin(yaw)
    fd = np.stack([np.gradient(xc, dt), np.gradient(yc, dt)], axis=1)[5:-5]
    state = np.stack([xc, yc, yaw, v, omega], axis=1)[5:-5]
    model = kinematics(state, np.zeros((state.shape[0], 2)), d)[:, :2]
    np.testing.assert_allclose(model, fd, atol=2e-5)
    # The seed's printed sign (- d omega cos yaw) is measurably wrong.
    seed_ydot = v[5:-5] * np.sin(yaw[5:-5]) - d * omega[5:-5] * np.cos(yaw[5:-5])
    assert np.max(np.abs(seed_ydot - fd[:, 1])) > 0.1


def test_offset_point_solution_is_dynamically_consistent():
    vehicle = VehicleParams(offset_d=0.25)
    solution = optimizer(vehicle=vehicle, nodes=20, slots=0).solve(START, Goal(20.0, 5.0, 0.0))
    assert solution.success
    assert solution.integration_error < 1e-2


@pytest.mark.parametrize("nodes", [6, 9])
def test_large_obstacle_dense_clearance_non_negative_at_low_node_counts(nodes):
    """The seed's failed cases: at 6-9 nodes the trajectory cut the obstacle between nodes."""
    obstacle = CircleObstacle(15.0, 15.0, 3.0)
    solution = optimizer(nodes=nodes, slots=1).solve(START, GOAL, [obstacle])
    assert solution.success, solution.status
    assert solution.min_clearance >= 0.0
    # Check independently on a much finer grid than the verifier's.
    t = np.linspace(0, solution.tf, 20001)
    pos = solution.state(t)[:, :2]
    gap = np.hypot(pos[:, 0] - 15, pos[:, 1] - 15) - 3.0 - 0.42
    assert gap.min() >= -1e-9


@pytest.mark.parametrize("nodes", [7, 9])
def test_nodes_only_constraints_cut_the_obstacle_and_check_points_fix_it(nodes):
    """
    With constraints at the nodes only, the path jumps across the obstacle between two nodes.

    That is the seed's transcription; the dense check rejects it. Check points prevent it.
    """
    obstacle = CircleObstacle(15.0, 15.0, 3.0)
    raw = optimizer(nodes=nodes, slots=1, check_points=0, margin=0.0).solve(
        START, GOAL, [obstacle]
    )
    assert raw.min_clearance < -1.0
    assert not raw.success and raw.status == "collision_between_nodes"
    assert raw.attempts == 1  # too deep to be sag: no pointless tightening
    fixed = optimizer(nodes=nodes, slots=1, check_points=3, margin=0.0).solve(
        START, GOAL, [obstacle]
    )
    assert fixed.success and fixed.min_clearance >= -1e-6


def test_sag_between_check_points_is_removed_by_tightening():
    """
    A minimum-time path wrapping round a circle sags inside it between check points.

    With no margin to absorb it, the verifier's tightening re-solve pushes the arc out until the
    dense check passes, at a negligible cost in time.
    """
    obstacle = CircleObstacle(10.0, 0.3, 4.0)
    start, goal = [0.0, 0.0, 0.0, 0.0, 0.0], Goal(20.0, 0.0, 0.0)
    settings = {"nodes": 30, "slots": 1, "check_points": 1, "margin": 0.0, "objective": "time"}
    loose = optimizer(tighten_attempts=0, **settings).solve(start, goal, [obstacle])
    tight = optimizer(tighten_attempts=4, **settings).solve(start, goal, [obstacle])
    assert loose.min_clearance < -1e-4
    assert not loose.success and loose.status == "collision_between_nodes"
    assert tight.success and tight.attempts > 1 and tight.min_clearance >= 0.0
    assert tight.tf == pytest.approx(loose.tf, rel=1e-3)
    # The wall-time budget covers every attempt: once it is spent, no re-solve starts (the
    # cut answer is reported as such, not late). Each attempt is made to report 10 s of a
    # 15 s budget: a second one would end past it.
    from dataclasses import replace as dc_replace

    from ugv_ps_planner.ocp.solver import SolverOptions
    capped = optimizer(tighten_attempts=4, solver=SolverOptions(max_wall_time=15.0), **settings)
    solving = capped.variant(1, corridor=False).ocp  # the ladder size that solves it
    real = solving.solve
    solving.solve = lambda *a, **k: dc_replace(real(*a, **k), solve_time=10.0)
    spent = capped.solve(start, goal, [obstacle])
    assert tight.attempts > 1 and spent.attempts == 1
    assert not spent.success and spent.status == "collision_between_nodes"


def test_warm_start_after_shift_needs_fewer_iterations_than_cold():
    obstacles = [CircleObstacle(15.0, 15.0, 3.0), CircleObstacle(20, 20, 0.5, -1.06, -1.06)]
    opt = optimizer(nodes=20, slots=8)
    cold = opt.solve(START, GOAL, obstacles)
    shifted_start = cold.state(0.1)[0]
    moved = [o.shifted(0.1) for o in obstacles]
    warm = opt.solve(shifted_start, GOAL, moved, warm=cold, shift=0.1)
    cold_again = opt.solve(shifted_start, GOAL, moved)
    assert cold.success and warm.success and cold_again.success
    assert warm.iterations < cold_again.iterations
    assert warm.tf == pytest.approx(cold_again.tf, rel=1e-3)
    assert warm.tf == pytest.approx(cold.tf - 0.1, rel=2e-3)


def test_fixed_terminal_controls():
    solution = optimizer(nodes=16, slots=0, terminal_controls=(-1.0, 0.0)).solve(START, GOAL)
    assert solution.success
    np.testing.assert_allclose(solution.u[-1], [-1.0, 0.0], atol=1e-7)


def test_lateral_acceleration_limit_holds():
    vehicle = VehicleParams(a_lat=0.5)
    goal = Goal(10.0, 10.0, -math.pi / 2)
    free = optimizer(nodes=20, slots=0).solve(START, goal)
    limited = optimizer(vehicle=vehicle, nodes=20, slots=0, lateral_accel_limit=True).solve(
        START, goal
    )
    assert free.success and limited.success
    t = np.linspace(0, limited.tf, 2001)
    x = limited.state(t)
    assert np.max(np.abs(x[:, 3] * x[:, 4])) <= 0.5 + 1e-2
    assert np.max(np.abs(free.state(np.linspace(0, free.tf, 2001))[:, 3:5].prod(axis=1))) > 0.6
    assert limited.tf > free.tf


def test_time_effort_clearance_objective_keeps_farther_away():
    obstacle = CircleObstacle(15.0, 15.0, 3.0)
    plain = optimizer(nodes=16, slots=1).solve(START, GOAL, [obstacle])
    shy = optimizer(nodes=16, slots=1, objective="time_effort_clearance", w_clearance=2.0).solve(
        START, GOAL, [obstacle]
    )
    assert plain.success and shy.success
    assert shy.min_clearance > plain.min_clearance + 0.2


def test_horizon_mode_makes_minimum_time_progress_toward_the_goal():
    """
    Fixed 5 s horizon toward a far goal, with the time objective.

    The vehicle covers what the bang-bang optimum covers from rest,
    0.5 a (v/a)^2 + v (5 - v/a) = 14.1 m, and ends at top speed (the cost-to-go values terminal
    speed).
    """
    opt = optimizer(nodes=12, slots=1, objective="time")
    far_goal = Goal(45.0, 45.0, PI4)
    solution = opt.solve(START, far_goal, [CircleObstacle(8.0, 8.0, 1.5)], horizon=5.0)
    assert solution.success, solution.status
    assert solution.tf == pytest.approx(5.0)
    assert np.hypot(*solution.x[-1, :2]) == pytest.approx(14.1, abs=0.3)
    assert solution.x[-1, 3] == pytest.approx(3.0, abs=1e-3)
    assert solution.min_clearance >= 0.0


def test_parked_slots_do_not_change_the_answer():
    obstacle = CircleObstacle(15.0, 15.0, 3.0)
    one = optimizer(nodes=14, slots=1).solve(START, GOAL, [obstacle])
    eight = optimizer(nodes=14, slots=8, slot_ladder=False).solve(START, GOAL, [obstacle])
    assert eight.circle_slots == 8  # parked slots really in the NLP
    assert one.tf == pytest.approx(eight.tf, rel=1e-6)


def test_goal_yaw_unwrapping_takes_the_short_turn():
    opt = optimizer(nodes=12, slots=0)
    xf = opt.unwrapped_goal(np.array([0.0, 0.0, 3.0, 0, 0]), Goal(-10.0, 0.5, -3.0))
    assert xf[2] == pytest.approx(-3.0 + 2 * math.pi)
    assert unwrap_near(-3.0, 3.0) == pytest.approx(-3.0 + 2 * math.pi)


def test_misuse_is_reported():
    opt = optimizer(nodes=8, slots=1)
    with pytest.raises(ValueError, match="slots"):
        opt.solve(START, GOAL, [CircleObstacle(5, 5, 1), CircleObstacle(9, 9, 1)])
    with pytest.raises(ValueError, match="start must be 5 finite"):
        opt.solve([0, 0, np.nan, 0, 0], GOAL)
    with pytest.raises(ValueError, match="objective"):
        UGVProblemConfig(objective="fastest")
    with pytest.raises(ValueError, match="nodes"):
        UGVProblemConfig(nodes=1)
    with pytest.raises(ValueError, match="a_lat"):
        optimizer(nodes=8, lateral_accel_limit=True)


def test_workspace_bounds_are_respected():
    ws = Workspace(-1.0, 31.0, -1.0, 31.0)
    obstacle = CircleObstacle(15.0, 15.0, 3.0)
    solution = optimizer(nodes=16, slots=1).solve(START, GOAL, [obstacle], workspace=ws)
    assert solution.success
    assert solution.x[:, :2].min() >= -1.0 - 1e-6 and solution.x[:, :2].max() <= 31.0 + 1e-6


def test_a_position_only_goal_leaves_the_final_heading_free():
    from ugv_ps_planner.core.datatypes import Goal as GoalPose

    optimizer = UGVTrajectoryOptimizer(VehicleParams(), UGVProblemConfig(nodes=16, slots=1))
    behind = GoalPose(10.0, 0.0, math.pi)  # facing back: a fixed heading needs a turn
    fixed = optimizer.solve(np.zeros(5), behind, [], None)
    free = optimizer.solve(np.zeros(5), behind, [], None, free_heading=True)
    assert fixed.success and free.success
    assert abs(math.remainder(fixed.x[-1, 2] - math.pi, 2 * math.pi)) < 1e-3
    assert abs(math.remainder(free.x[-1, 2], 2 * math.pi)) < 0.2  # it drives straight there
    assert free.tf < fixed.tf - 0.5
    assert math.hypot(free.x[-1, 0] - 10.0, free.x[-1, 1]) < 1e-3


def true_minimum(sol, obstacles, count=4000):
    """Return the clearance of the published trajectory on a very fine uniform grid."""
    times = np.linspace(0.0, sol.tf, count)
    pos = sol.state(times)[:, :2]
    return float(surface_clearance(pos, times, list(obstacles), sol.vehicle_radius).min())


@pytest.mark.parametrize("nodes", [9, 12])
def test_the_reported_clearance_is_a_lower_bound_against_a_fast_head_on_mover(nodes):
    # A mover closing head-on at 4.7 m/s with the vehicle at full speed, low N: the minimum
    # falls between the dense samples (issue 11 measured +4.5 mm reported, -1.2 mm true).
    vehicle = VehicleParams()
    config = UGVProblemConfig(nodes=nodes, margin=0.0, verify_samples=2, objective="time")
    opt = UGVTrajectoryOptimizer(vehicle, config)
    mover = CircleObstacle(12.0, 0.35, 0.5, -1.7, 0.0)
    sol = opt.solve(np.array([0.0, 0.0, 0.0, 3.0, 0.0]), Goal(14.0, 0.0, 0.0), [mover])
    truth = true_minimum(sol, [mover])
    assert sol.min_clearance <= truth + 1e-9
    assert truth - sol.min_clearance < 0.25  # a bound, not a wild guess
    if sol.success:
        assert truth >= -1e-6  # what is accepted is clear everywhere


def test_seeded_random_movers_never_get_a_clearance_above_the_truth():
    rng = np.random.default_rng(11)
    opt = UGVTrajectoryOptimizer(VehicleParams(), UGVProblemConfig(nodes=10, verify_samples=3))
    for _ in range(8):
        movers = [CircleObstacle(float(rng.uniform(4, 10)), float(rng.uniform(-2, 2)),
                                 float(rng.uniform(0.2, 0.8)), float(rng.uniform(-2.5, 2.5)),
                                 float(rng.uniform(-1.5, 1.5))) for _ in range(3)]
        sol = opt.solve(np.array([0.0, 0.0, 0.0, 1.0, 0.0]), Goal(12.0, 0.0, 0.0), movers)
        if not sol.result.success:
            continue
        assert sol.min_clearance <= true_minimum(sol, movers) + 1e-9


@pytest.mark.parametrize("gap_y", [-6.0, 3.0, 7.5])
def test_a_cold_solve_through_a_wall_with_one_gap_follows_a_route_and_converges(gap_y):
    # A wall of touching posts across the way with one 3 m gap. The line bent round the posts
    # put guess points on both sides of them: 234 iterations and a failure (gap at y = 3).
    wall = [CircleObstacle(10.0, float(y), 0.5) for y in np.arange(-10.0, 10.1, 1.0)
            if abs(y - gap_y) > 1.2]
    opt = UGVTrajectoryOptimizer(VehicleParams(),
                                 UGVProblemConfig(nodes=20, slots=len(wall), margin=0.05))
    start = np.zeros(5)
    route = opt.guess_route(start, np.array([20.0, 0.0, 0.0, 0.0, 0.0]), wall)
    assert route is not None and np.any(np.abs(route[:, 1] - gap_y) < 1.0)
    sol = opt.solve(start, Goal(20.0, 0.0, 0.0), wall, Workspace(-5, 25, -15, 15))
    assert sol.success and sol.iterations <= 40, (sol.status, sol.iterations)
    assert sol.min_clearance >= 0.0
    times = np.linspace(0.0, sol.tf, 2000)
    xy = sol.state(times)[:, :2]
    assert surface_clearance(xy, times, wall, VehicleParams().radius).min() > -1e-6
    # The straight line is clear of posts beside the way: no route, the old guess.
    assert opt.guess_route(start, np.array([8.0, 0.0, 0.0, 0.0, 0.0]), wall) is None


@pytest.mark.parametrize("count, size", [(0, 1), (1, 1), (2, 4), (4, 4), (5, 8), (8, 8)])
def test_the_slot_ladder_solves_with_the_smallest_size_that_holds_the_circles(count, size):
    # Circles along the way (and off it), so every one of them takes a slot.
    obstacles = [CircleObstacle(6.0 + 3.0 * i, 6.0 + 3.0 * i + (2.0 if i % 2 else -2.0), 0.6)
                 for i in range(count)]
    ladder = optimizer(nodes=16, slots=8)
    assert ladder.ladder_sizes == (1, 4, 8)
    fixed = optimizer(nodes=16, slots=8, slot_ladder=False)
    a = ladder.solve(START, GOAL, obstacles)
    b = fixed.solve(START, GOAL, obstacles)
    assert a.circle_slots == size and b.circle_slots == 8
    assert a.success and b.success
    # Parked slots never change the answer (to the solver tolerance, 1e-6 on the KKT error).
    assert a.tf == pytest.approx(b.tf, rel=1e-5)
    assert a.min_clearance == pytest.approx(b.min_clearance, abs=1e-4)


def test_a_warm_start_from_another_ladder_size_maps_its_multipliers_slot_by_slot():
    # One mover: the 1-slot NLP. A second one appears: the 4-slot NLP, warm from the first,
    # with the first slot's multipliers where they were and the new slots at zero.
    opt = optimizer(nodes=20, slots=8, lateral_accel_limit=True,
                    vehicle=VehicleParams(a_lat=4.0))
    first = CircleObstacle(15.0, 15.0, 3.0)
    cold = opt.solve(START, GOAL, [first])
    assert cold.circle_slots == 1
    target = opt.variant(2)
    adopted = target._adopt(cold)
    assert adopted.circle_slots == 4
    start, points, width = opt.variant(1).ocp.path_block
    start_b, points_b, width_b = target.ocp.path_block
    assert (start, points, width, width_b) == (start_b, points_b, 2, 5)  # + lateral row
    old = cold.result.warm.lam_g[start:start + points * width].reshape(points, width)
    new = adopted.result.warm.lam_g[start:start + points * width_b].reshape(points, width_b)
    np.testing.assert_array_equal(new[:, 0], old[:, 0])  # the mover's slot
    np.testing.assert_array_equal(new[:, 1:4], 0.0)     # new slots
    np.testing.assert_array_equal(new[:, 4], old[:, 1])  # the lateral-acceleration rows
    np.testing.assert_array_equal(adopted.result.warm.lam_g[:start],
                                  cold.result.warm.lam_g[:start])
    assert np.abs(old[:, 0]).max() > 0.0  # the mover's constraint was active somewhere
    # Solving from it: the same answer as a cold solve, in fewer iterations than without
    # its multipliers.
    second = CircleObstacle(26.0, 22.0, 0.5)
    shifted_start = cold.state(0.1)[0]
    moved = [first, second]
    warm = opt.solve(shifted_start, GOAL, moved, warm=cold, shift=0.1)
    unmapped = replace(cold, circle_slots=-1)  # unknown size: multipliers start at zero
    bare = opt.solve(shifted_start, GOAL, moved, warm=unmapped, shift=0.1)
    again = opt.solve(shifted_start, GOAL, moved)
    assert warm.success and bare.success and again.success
    assert warm.circle_slots == 4
    assert warm.tf == pytest.approx(again.tf, rel=1e-3)
    assert warm.iterations <= bare.iterations


def test_settings_given_to_the_optimizer_reach_every_ladder_size():
    opt = optimizer(nodes=12, slots=8)
    small = opt.variant(0)
    opt.config = replace(opt.config, margin=0.2, w_effort=0.5)
    assert small.config.margin == 0.2 and small.config.w_effort == 0.5
    assert small.config.slots == 1 and not small.config.slot_ladder
    assert opt.config.slots == 8
    opt.prepare(ladder=True)
    assert sorted(opt._variants) == [(1, False), (4, False), (8, False)]
    with_rows = optimizer(nodes=12, slots=8, corridor_planes=8)
    with_rows.prepare(ladder=True)  # both forms of each size: with and without the corridor
    assert sorted(with_rows._variants) == [(k, c) for k in (1, 4, 8) for c in (False, True)]


def test_settings_changed_in_place_reach_the_ladder_size_that_solves():
    opt = optimizer(nodes=12, slots=8, objective="time_effort")
    first = opt.solve(START, GOAL)
    assert first.circle_slots == 1
    opt.config.w_effort = 5.0  # in place, as a caller may do
    second = opt.solve(START, GOAL)
    assert opt.variant(0).config.w_effort == 5.0 and opt.variant(0).config.slots == 1
    reference = optimizer(nodes=12, slots=1, objective="time_effort", w_effort=5.0)
    assert second.tf == pytest.approx(reference.solve(START, GOAL).tf, rel=1e-5)
    assert second.tf > first.tf  # more weight on effort: slower


def test_obstacles_given_as_a_generator_are_all_used():
    post = CircleObstacle(15.0, 15.0, 3.0)
    opt = optimizer(nodes=16, slots=8)
    listed = opt.solve(START, GOAL, [post])
    generated = opt.solve(START, GOAL, (o for o in [post]))
    assert len(generated.obstacles) == 1
    assert generated.tf == pytest.approx(listed.tf, rel=1e-9)


def test_a_solution_pickles_with_its_integration_error():
    import pickle
    solution = optimizer(nodes=14, slots=1).solve(START, GOAL, [CircleObstacle(15, 15, 3.0)])
    copy = pickle.loads(pickle.dumps(solution))
    assert copy.integration_error == solution.integration_error
    assert math.isfinite(copy.integration_error) and copy.integration_error < 1e-2
    assert copy.tf == solution.tf
