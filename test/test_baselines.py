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
Baseline planners (Yuan-Shim polynomial replanner, DWA) in a small closed loop, plus unit tests.

The loop integrates the ``(v, omega)`` commands with the unicycle model at ``dt = 0.05`` s, the
base rate-limiting them at ``accel_max`` / ``alpha_max``, and feeds the planner the exact state
and exact obstacle positions (never velocities) every step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import List, Optional, Sequence, Tuple

import numpy as np
import pytest
from ugv_ps_planner.baselines import DWAConfig, DWAPlanner, make, YuanShimConfig, YuanShimPlanner
from ugv_ps_planner.baselines.base import (
    BaselinePlanner,
    brake_command,
    step_toward_zero,
    turn_command,
)
from ugv_ps_planner.baselines.yuan_shim import (
    bump_coefficients,
    free_term_circles,
    quintic_coefficients,
    select_free_coefficients,
)
from ugv_ps_planner.core.angles import wrap_angle
from ugv_ps_planner.core.datatypes import Goal, ObstacleObservation, StateEstimate
from ugv_ps_planner.models.vehicle import VehicleParams

DT = 0.05
VEHICLE = VehicleParams()
PLANNERS = {"yuan_shim": YuanShimPlanner, "dwa": DWAPlanner}

#: A moving circle for the simulator: centre (x, y) at t = 0, radius, velocity.
Mover = Tuple[float, float, float, float, float]


@dataclass
class Run:
    """What a closed-loop run recorded."""

    t: List[float] = field(default_factory=list)
    states: List[Tuple[float, float, float, float, float]] = field(default_factory=list)
    commands: List[Tuple[float, float]] = field(default_factory=list)
    clearance: List[float] = field(default_factory=list)

    @property
    def final(self) -> Tuple[float, float, float, float, float]:
        return self.states[-1]

    def collisions(self) -> int:
        return int(sum(c < 0.0 for c in self.clearance))

    def min_clearance(self) -> float:
        return min(self.clearance) if self.clearance else math.inf


def simulate(
    planner,
    start: Sequence[float],
    goal: Goal,
    obstacles: Sequence[Mover] = (),
    t_max: float = 30.0,
    goal_change: Optional[Tuple[float, Goal]] = None,
    settle: float = 0.5,
    offset_d: float = 0.0,
) -> Run:
    """
    Drive ``planner`` from ``start`` until it has reached the goal and stood still.

    ``start`` is ``(x, y, yaw, v, omega)``; the run ends once the vehicle has reached the goal and
    stood still for ``settle`` seconds, or at ``t_max``. With ``offset_d`` the state is the
    reference point ``d`` ahead of the axle (``x' = v cos yaw - d omega sin yaw``, ...).
    """
    x, y, yaw, v, w = map(float, start)
    planner.set_goal(goal, 0.0)
    run = Run()
    still = 0.0
    steps = int(round(t_max / DT))
    for k in range(steps + 1):
        t = k * DT
        if goal_change is not None and abs(t - goal_change[0]) < DT / 2:
            planner.set_goal(goal_change[1], t)
        observations = []
        gaps = [math.inf]
        for i, (ox, oy, radius, vx, vy) in enumerate(obstacles):
            cx, cy = ox + vx * t, oy + vy * t
            observations.append(ObstacleObservation(f"ob{i}", cx, cy, radius, t))
            gaps.append(math.hypot(x - cx, y - cy) - radius - VEHICLE.radius)
        state = StateEstimate(t, x, y, yaw, v, w)
        planner.update(state, observations, t)
        vc, wc = planner.command(state, t)
        assert math.isfinite(vc) and math.isfinite(wc), (t, vc, wc)
        run.t.append(t)
        run.states.append((x, y, yaw, v, w))
        run.commands.append((vc, wc))
        run.clearance.append(min(gaps))
        still = still + DT if planner.goal_reached and abs(v) < 1e-9 and abs(w) < 1e-9 else 0.0
        if still >= settle:
            break
        v += float(np.clip(vc - v, -VEHICLE.accel_max * DT, VEHICLE.accel_max * DT))
        w += float(np.clip(wc - w, -VEHICLE.alpha_max * DT, VEHICLE.alpha_max * DT))
        mid = yaw + 0.5 * w * DT
        x += (v * math.cos(mid) - offset_d * w * math.sin(mid)) * DT
        y += (v * math.sin(mid) + offset_d * w * math.cos(mid)) * DT
        yaw += w * DT
    return run


def assert_at_goal(
    planner, run: Run, goal: Goal, pos_tol: float = 0.3, yaw_tol: float = 0.35
) -> None:
    x, y, yaw, v, w = run.final
    assert planner.goal_reached
    assert math.hypot(x - goal.x, y - goal.y) <= pos_tol
    assert abs(float(wrap_angle(yaw - goal.yaw))) <= yaw_tol
    assert abs(v) < 1e-9 and abs(w) < 1e-9  # stopped (the planner commands (0, 0))
    assert run.commands[-1] == (0.0, 0.0)


# ----------------------------------------------------------------------------- closed loop
@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_reaches_obstacle_free_goal_with_heading(name):
    planner = PLANNERS[name]()
    goal = Goal(16.0, 12.0, math.pi / 2)  # 20 m away, heading 90 degrees off the bearing
    run = simulate(planner, (0, 0, 0, 0, 0), goal)
    assert_at_goal(planner, run, goal)
    assert run.t[-1] < 25.0
    states = np.array(run.states)
    commands = np.array(run.commands)
    assert np.all(np.isfinite(commands))
    assert np.max(np.abs(states[:, 3])) <= VEHICLE.v_max + 1e-9
    assert np.max(np.abs(commands[:, 1])) <= VEHICLE.omega_max + 1e-9
    assert np.max(states[:, 3]) > 1.5  # it actually drove, not crept
    assert planner.stats.replans >= 1 and len(planner.stats.solve_times) == planner.stats.replans
    assert planner.stats.solver_failures == 0 and planner.stats.brakes == 0


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_avoids_static_obstacle_on_the_straight_line(name):
    planner = PLANNERS[name]()
    goal = Goal(20.0, 0.0, 0.0)
    obstacle = (10.0, 0.0, 0.5, 0.0, 0.0)
    run = simulate(planner, (0, 0, 0, 0, 0), goal, [obstacle])
    assert run.collisions() == 0
    assert run.min_clearance() > 0.05
    assert_at_goal(planner, run, goal)
    # It went around the obstacle: abreast of it, the vehicle is off the line by more than the
    # combined radii.
    states = np.array(run.states)
    abreast = np.abs(states[:, 0] - 10.0) < 0.2
    assert np.any(abreast)
    assert np.min(np.abs(states[abreast, 1])) > 0.92


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_offset_reference_point(name):
    vehicle = VehicleParams(offset_d=0.3)
    planner = PLANNERS[name](vehicle=vehicle)
    goal = Goal(12.0, 6.0, 0.0)
    obstacle = (6.0, 3.0, 0.5, 0.0, 0.0)  # on the straight line
    run = simulate(planner, (0, 0, 0, 0, 0), goal, [obstacle], offset_d=0.3)
    assert run.collisions() == 0
    assert_at_goal(planner, run, goal)


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_goal_change_is_followed(name):
    planner = PLANNERS[name]()
    first, second = Goal(20.0, 0.0, 0.0), Goal(5.0, 10.0, math.pi / 2)
    run = simulate(planner, (0, 0, 0, 0, 0), first, goal_change=(3.0, second), t_max=40.0)
    assert_at_goal(planner, run, second)
    assert planner.stats.reasons.get("goal") == 2
    # Before the change it was heading for the first goal.
    k = int(round(3.0 / DT))
    assert run.states[k][0] > 1.0 and abs(run.states[k][1]) < 0.5


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_avoids_crossing_mover_using_estimated_velocity(name):
    planner = PLANNERS[name]()
    goal = Goal(20.0, 0.0, 0.0)
    mover = (10.0, -8.0, 0.5, 0.0, 1.0)  # crosses the line around t = 8 s
    run = simulate(planner, (0, 0, 0, 0, 0), goal, [mover], t_max=40.0)
    assert run.collisions() == 0
    assert_at_goal(planner, run, goal)


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_commands_finite_in_degenerate_situations(name):
    planner = PLANNERS[name]()
    assert planner.command(StateEstimate(0, 0, 0, 0), 0.0) == (0.0, 0.0)  # no goal yet
    planner.set_goal(Goal(0.05, 0.0, 0.0), 0.0)  # goal already reached
    planner.update(StateEstimate(0, 0, 0, 0), [], 0.0)
    assert planner.command(StateEstimate(0, 0, 0, 0), 0.0) == (0.0, 0.0)
    assert planner.goal_reached
    rng = np.random.default_rng(3)
    for k in range(30):
        t = 1.0 + 0.1 * k
        planner.set_goal(Goal(*rng.uniform(-5, 5, 2), rng.uniform(-math.pi, math.pi)), t)
        state = StateEstimate(
            t, *rng.uniform(-3, 3, 2), rng.uniform(-7, 7), rng.uniform(-3, 3), rng.uniform(-10, 10)
        )
        # Obstacles anywhere, including on top of the vehicle; a NaN one must be ignored.
        obs = [
            ObstacleObservation(f"o{i}", *rng.uniform(-4, 4, 2), rng.uniform(0.1, 1.0), t)
            for i in range(4)
        ]
        obs.append(ObstacleObservation("bad", math.nan, 0.0, 0.5, t))
        planner.update(state, obs, t)
        v, w = planner.command(state, t)
        assert math.isfinite(v) and math.isfinite(w)
        assert VEHICLE.speed_min <= v <= VEHICLE.v_max and abs(w) <= VEHICLE.omega_max
    planner.clear_goal()
    assert planner.command(StateEstimate(9, 0, 0, 0, 1.0), 9.0) == (0.0, 0.0)
    assert planner.plan_samples(9.0) is None


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_config_validation_names_the_field(name):
    config_cls = YuanShimConfig if name == "yuan_shim" else DWAConfig
    with pytest.raises(ValueError, match="replan_period"):
        config_cls(replan_period=0.0)
    with pytest.raises(ValueError, match="goal_tolerance"):
        config_cls(goal_tolerance=-1.0)
    with pytest.raises(ValueError, match="yaw_tolerance"):
        config_cls(yaw_tolerance=math.nan)
    with pytest.raises(ValueError, match="margin"):
        config_cls(margin="0.1")
    planner = PLANNERS[name](goal_tolerance=0.5, yaw_tolerance=0.2)
    assert planner.config.goal_tolerance == 0.5 and planner.config.yaw_tolerance == 0.2
    assert planner.name == name


def test_make_takes_shared_settings_by_name():
    class Other:  # e.g. the PS planner's config: only the shared fields are taken
        goal_tolerance = 0.5
        yaw_tolerance = 0.2
        margin = 0.25
        replan_period = 0.4
        nodes = 20

    ys = make("yuan_shim", VEHICLE, None, Other())
    assert isinstance(ys, YuanShimPlanner)
    assert (
        ys.config.goal_tolerance,
        ys.config.yaw_tolerance,
        ys.config.margin,
        ys.config.replan_period,
    ) == (0.5, 0.2, 0.25, 0.4)
    dwa = make("dwa", VEHICLE, None, Other())
    assert isinstance(dwa, DWAPlanner)
    assert (dwa.config.margin, dwa.config.replan_period) == (0.25, DWAConfig().replan_period)
    own = DWAConfig(sim_time=1.5)
    assert make("dwa", config=own).config is own
    with pytest.raises(ValueError, match="unknown baseline"):
        make("astar")
    with pytest.raises(ValueError, match="margin"):
        make("dwa", config=type("Bad", (), {"margin": -1.0})())


# ----------------------------------------------------------------------------- Yuan-Shim specifics
def test_free_coefficient_selection_returns_origin_when_nothing_interferes():
    centres = np.array([[3.0, 0.0], [0.0, -4.0], [-2.5, 2.5]])
    radii = np.array([1.0, 2.0, 1.5])
    ab = select_free_coefficients(centres, radii)
    assert ab is not None
    np.testing.assert_array_equal(ab, [0.0, 0.0])
    # No circles at all: the nominal plan.
    np.testing.assert_array_equal(
        select_free_coefficients(np.zeros((0, 2)), np.zeros(0)), [0.0, 0.0]
    )


def test_free_coefficient_selection_is_outside_every_circle_and_minimal():
    # One circle around the origin: the nearest boundary point, exactly.
    ab = select_free_coefficients(np.array([[1.0, 0.0]]), np.array([2.0]))
    np.testing.assert_allclose(ab, [-1.0, 0.0], atol=1e-12)
    # Two overlapping circles covering the origin: the optimum is one of their intersections.
    ab = select_free_coefficients(np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([1.5, 1.5]))
    np.testing.assert_allclose(np.abs(ab), [0.0, math.sqrt(1.5**2 - 1.0)], atol=1e-9)
    # Random crowded planes: admissible, and no worse than a fine brute-force grid.
    rng = np.random.default_rng(7)
    grid = np.linspace(-7.0, 7.0, 561)
    gx, gy = np.meshgrid(grid, grid)
    points = np.stack([gx.ravel(), gy.ravel()], 1)
    for _ in range(25):
        k = int(rng.integers(2, 9))
        centres = rng.normal(0.0, 1.5, (k, 2))
        radii = rng.uniform(0.5, 2.0, k)
        ab = select_free_coefficients(centres, radii)
        assert ab is not None
        assert np.all(np.hypot(*(ab - centres).T) >= radii * (1 - 1e-9))
        ok = np.all(
            np.hypot(points[:, None, 0] - centres[:, 0], points[:, None, 1] - centres[:, 1])
            >= radii,
            axis=1,
        )
        assert np.hypot(*ab) <= np.hypot(*points[ok].T).min() + 1e-9
    # Nothing admissible within the allowed deviation.
    assert select_free_coefficients(np.array([[0.0, 0.0]]), np.array([5.0]), max_norm=3.0) is None


def test_polynomial_pieces_meet_the_boundary_conditions():
    h = 6.0
    c = quintic_coefficients(1.0, 2.0, -0.5, 10.0, 0.2, 0.0, h)
    p = np.polynomial.polynomial
    d1, d2 = p.polyder(c), p.polyder(c, 2)
    np.testing.assert_allclose(
        [p.polyval(0, c), p.polyval(0, d1), p.polyval(0, d2)], [1.0, 2.0, -0.5], atol=1e-12
    )
    np.testing.assert_allclose(
        [p.polyval(h, c), p.polyval(h, d1), p.polyval(h, d2)], [10.0, 0.2, 0.0], atol=1e-9
    )
    g = bump_coefficients(h)
    for deriv in range(3):
        gd = p.polyder(g, deriv) if deriv else g
        assert abs(p.polyval(0.0, gd)) < 1e-12 and abs(p.polyval(h, gd)) < 1e-9
    assert p.polyval(h / 2, g) == pytest.approx(1.0)
    # The (a, b) circle condition is the clearance condition.
    nominal = np.array([[0.0, 0.0], [1.0, 0.1]])
    bump = np.array([0.5, 1.0])
    centres = np.array([[[0.5, 0.0]], [[1.2, 0.0]]])
    radii = np.array([[1.0], [0.8]])
    cc, rr = free_term_circles(nominal, bump, centres, radii)
    ab = select_free_coefficients(cc, rr)
    moved = nominal + bump[:, None] * ab
    assert np.all(np.hypot(*(moved - centres[:, 0]).T) >= radii[:, 0] - 1e-9)


def test_yuan_shim_plan_clears_obstacle_and_respects_limits():
    planner = YuanShimPlanner()
    planner.set_goal(Goal(20.0, 0.0, 0.0), 0.0)
    planner.update(StateEstimate(0, 0, 0, 0), [ObstacleObservation("a", 10.0, 0.0, 0.5, 0.0)], 0.0)
    plan = planner.plan
    assert plan is not None and planner.stats.replans == 1
    assert math.hypot(plan.a, plan.b) > 0.5  # the free term is used
    times = np.linspace(plan.t0, plan.t_end, 2001)
    pos, vel, acc = plan.evaluate(times)
    required = VEHICLE.radius + 0.5 + planner.config.margin
    assert np.min(np.hypot(pos[:, 0] - 10.0, pos[:, 1])) >= required
    speed = np.hypot(vel[:, 0], vel[:, 1])
    assert speed.max() <= planner.config.limit_fraction * VEHICLE.v_max + 1e-6
    np.testing.assert_allclose(pos[-1], [20.0, 0.0], atol=1e-9)
    np.testing.assert_allclose(vel[-1], [planner.config.approach_speed, 0.0], atol=1e-9)
    samples = planner.plan_samples(0.0, 30)
    assert samples.shape == (30, 3)
    assert samples[0, 0] == 0.0 and samples[-1, 0] == pytest.approx(plan.t_end)
    np.testing.assert_allclose(samples[-1, 1:], [20.0, 0.0], atol=1e-9)
    # Nothing changed: later sampling times keep the plan (no replan).
    for k in range(1, 6):
        t = 0.2 * k
        pos_k = plan.evaluate(t)[0][0]
        planner.update(
            StateEstimate(t, pos_k[0], pos_k[1], 0.0),
            [ObstacleObservation("a", 10.0, 0.0, 0.5, t)],
            t,
        )
    assert planner.stats.replans == 1 and planner.plan is plan
    # A new obstacle triggers an immediate replan.
    t = 1.05
    obs = [
        ObstacleObservation("a", 10.0, 0.0, 0.5, t),
        ObstacleObservation("b", 14.0, -2.0, 0.5, t),
    ]
    planner.update(StateEstimate(t, *plan.evaluate(t)[0][0], 0.0), obs, t)
    assert planner.stats.replans == 2 and planner.stats.reasons.get("new_obstacle") == 1


def test_yuan_shim_turns_in_place_toward_a_goal_behind():
    planner = YuanShimPlanner()
    goal = Goal(-10.0, 0.0, math.pi)
    run = simulate(planner, (0, 0, 0, 0, 0), goal)
    assert_at_goal(planner, run, goal)
    states = np.array(run.states)
    turning = np.abs(wrap_angle(states[:, 2])) < math.pi / 2  # still facing away from the goal
    assert np.any(turning)
    # While facing away it turned on the spot instead of driving off.
    assert np.max(np.abs(states[turning, 0])) < 0.05
    assert planner.stats.reasons.get("rotated") == 1


def test_yuan_shim_brakes_when_no_admissible_plan_exists():
    ring = [
        (2.2 * math.cos(a), 2.2 * math.sin(a), 0.5)
        for a in np.linspace(0, 2 * math.pi, 14, endpoint=False)
    ]
    planner = YuanShimPlanner()
    planner.set_goal(Goal(20.0, 0.0, 0.0), 0.0)
    state = StateEstimate(0.0, 0.0, 0.0, 0.0, 2.0, 0.5)
    planner.update(
        state,
        [ObstacleObservation(f"r{i}", x, y, r, 0.0) for i, (x, y, r) in enumerate(ring)],
        0.0,
    )
    assert planner.plan is None
    assert (
        planner.stats.solver_failures == 1
        and planner.stats.brakes == 1
        and planner.stats.fallbacks == 1
    )
    v, w = planner.command(state, 0.0)
    assert 0.0 <= v < 2.0 and 0.0 <= w < 0.5


# ----------------------------------------------------------------------------- DWA specifics
def test_dwa_brakes_when_boxed_in():
    angles = np.linspace(0, 2 * math.pi, 12, endpoint=False)
    ring = [(1.8 * math.cos(a), 1.8 * math.sin(a), 0.5, 0.0, 0.0) for a in angles]
    planner = DWAPlanner()
    modes: List[str] = []
    command = planner.command

    def recording_command(state, now):
        out = command(state, now)
        modes.append(planner.mode)
        return out

    planner.command = recording_command
    run = simulate(planner, (0, 0, 0, 2.0, 0), Goal(20.0, 0.0, 0.0), ring, t_max=5.0)
    assert run.collisions() == 0 and run.min_clearance() > 0.05
    assert (
        planner.stats.brakes >= 1
        and planner.stats.solver_failures >= 1
        and planner.stats.fallbacks >= 1
    )
    assert (
        planner.stats.failure_statuses.get("no_admissible_rollout")
        == planner.stats.solver_failures
    )
    v_cmd = np.array([c[0] for c in run.commands])
    braking = np.array([m == "brake" for m in modes])
    assert braking[0]  # every rollout at 2 m/s runs into the ring: brake at once
    n_brake = int(np.argmin(braking))  # length of the first braking phase
    assert n_brake >= 2
    assert v_cmd[0] < 2.0 and np.all(np.diff(v_cmd[:n_brake]) <= 0.0)  # v command decreasing
    assert v_cmd[n_brake - 1] <= 0.5
    # Afterwards it only creeps toward the margin and comes to rest inside the ring.
    assert np.max(v_cmd[n_brake:]) <= 0.25
    assert v_cmd[-1] <= 1e-9 and abs(run.final[3]) <= 1e-9
    assert math.hypot(run.final[0], run.final[1]) < 1.0
    assert not planner.goal_reached


def test_dwa_samples_respect_the_dynamic_window():
    planner = DWAPlanner()
    planner.set_goal(Goal(20.0, 5.0, 0.0), 0.0)
    state = StateEstimate(0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    planner.update(state, [], 0.0)
    v, w = planner.command(state, 0.0)
    period = planner.config.replan_period
    assert (
        abs(v - 1.0) <= VEHICLE.accel_max * period + 1e-9 and v > 1.0
    )  # speeds up, within the window
    assert abs(w) <= VEHICLE.alpha_max * period + 1e-9 and w > 0.0  # turns toward the goal
    samples = planner.plan_samples(0.0, 25)
    assert samples.shape == (25, 3)
    assert samples[-1, 0] == pytest.approx(planner.config.sim_time)
    assert samples[-1, 1] > 2.0


# ----------------------------------------------------------------------------- shared base class
def test_turn_command_is_proportional_and_capped():
    k, w_max, a_max = 3.0, 2.0, 5.0
    # Small errors: proportional (the stopping cap sqrt(2 a |e|) is above k |e| there).
    assert turn_command(0.05, k, w_max, a_max) == pytest.approx(0.15)
    assert turn_command(-0.05, k, w_max, a_max) == pytest.approx(-0.15)
    assert turn_command(0.0, k, w_max, a_max) == 0.0
    # Large errors: the yaw-rate limit.
    assert turn_command(3.0, k, w_max, a_max) == w_max
    assert turn_command(-3.0, k, w_max, a_max) == -w_max
    # In between, capped so the turn can stop in time: sqrt(2 alpha_max |e|).
    assert turn_command(0.3, 10.0, w_max, 1.0) == pytest.approx(math.sqrt(0.6))
    errors = np.linspace(-math.pi, math.pi, 101)
    rates = np.array([turn_command(e, k, w_max, a_max) for e in errors])
    assert np.all(np.abs(rates) <= np.minimum(w_max, np.sqrt(2.0 * a_max * np.abs(errors))))
    assert np.all(np.sign(rates) == np.sign(errors))


def test_brake_steps_toward_zero_without_overshoot():
    period = 0.1
    dv, dw = VEHICLE.accel_max * period, VEHICLE.alpha_max * period
    assert brake_command(2.0, -1.0, VEHICLE, period) == (
        pytest.approx(2.0 - dv),
        pytest.approx(-1.0 + dw),
    )
    assert brake_command(-2.0, 1.0, VEHICLE, period) == (
        pytest.approx(-2.0 + dv),
        pytest.approx(1.0 - dw),
    )
    # Never past zero, and non-finite inputs become a stop.
    assert brake_command(0.5 * dv, -0.5 * dw, VEHICLE, period) == (0.0, 0.0)
    assert brake_command(math.nan, math.inf, VEHICLE, period) == (0.0, 0.0)
    assert step_toward_zero(1.0, math.inf) == 0.0 and step_toward_zero(-1.0, 0.25) == -0.75
    v, w = 3.0, -2.5
    for _ in range(40):
        nv, nw = brake_command(v, w, VEHICLE, period)
        assert 0.0 <= nv <= v and w <= nw <= 0.0
        v, w = nv, nw
    assert (v, w) == (0.0, 0.0)


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_baselines_share_the_base_class(name):
    planner = PLANNERS[name]()
    assert isinstance(planner, BaselinePlanner)
    assert isinstance(make(name), BaselinePlanner)
    for method in ("forget", "forget_all", "observe", "hold", "command", "set_goal"):
        assert callable(getattr(planner, method))


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_observe_forget_and_forget_all(name):
    planner = PLANNERS[name]()
    planner.set_goal(Goal(20.0, 0.0, 0.0), 0.0)
    state = StateEstimate(0.0, 0.0, 0.0, 0.0)
    planner.update(state, [], 0.0)
    assert planner.stats.reasons == {"goal": 1}
    # Observations without a state: tracked, and a new track replans at the next update.
    obs = [
        ObstacleObservation("a", 8.0, 3.0, 0.5, 0.05),
        ObstacleObservation("b", 12.0, -3.0, 0.5, 0.05),
        ObstacleObservation("bad", math.nan, 0.0, 0.5, 0.05),
    ]
    assert sorted(planner.observe(obs, 0.05)) == ["a", "b"]
    assert sorted(planner.tracker.tracks) == ["a", "b"]
    assert planner.observe(obs[:2], 0.06) == []  # nothing new
    planner.update(StateEstimate(0.07, 0.0, 0.0, 0.0), [], 0.07)
    assert planner.stats.reasons.get("new_obstacle") == 1
    planner.forget("a")
    assert sorted(planner.tracker.tracks) == ["b"]
    planner.forget("missing")  # unknown identities are ignored
    planner.forget_all()
    assert not planner.tracker.tracks


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_command_without_state_brakes_from_the_last_command(name):
    planner = PLANNERS[name]()
    assert planner.command(None, 0.0) == (0.0, 0.0)  # no goal
    planner.set_goal(Goal(20.0, 0.0, 0.0), 0.0)
    assert planner.command(None, 0.0) == (0.0, 0.0)  # no command yet: nothing to brake from
    state = StateEstimate(0.0, 0.0, 0.0, 0.0, 1.5, 0.0)
    planner.update(state, [], 0.0)
    last = planner.command(state, 0.0)
    assert last[0] > 1.0
    t, previous = 0.0, last
    for _ in range(30):
        t += 0.05
        v, w = planner.command(None, t)
        assert math.isfinite(v) and math.isfinite(w)
        assert (v, w) == pytest.approx(brake_command(*previous, VEHICLE, 0.05), abs=1e-12)
        assert abs(v) <= abs(previous[0]) and abs(w) <= abs(previous[1])
        previous = (v, w)
    assert previous == (0.0, 0.0)
    assert planner.command(None, math.nan) == (0.0, 0.0)
    # With a state again, the planner's own law.
    state = StateEstimate(t, 0.0, 0.0, 0.0, 1.5, 0.0)
    planner.update(state, [], t)
    assert planner.command(state, t)[0] > 1.0


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_hold_brakes_until_a_usable_state_arrives(name):
    planner = PLANNERS[name]()
    goal = Goal(20.0, 0.0, 0.0)
    planner.set_goal(goal, 0.0)
    state = StateEstimate(0.0, 0.0, 0.0, 0.0, 2.0, 0.0)
    planner.update(state, [ObstacleObservation("a", 10.0, 4.0, 0.5, 0.0)], 0.0)
    v0, w0 = planner.command(state, 0.0)
    assert v0 > 1.5 and planner.plan_samples(0.0) is not None
    brakes = planner.stats.brakes
    planner.hold(0.1, "stale_odometry")
    assert planner.mode == "hold"
    assert planner.stats.reasons.get("hold_stale_odometry") == 1
    assert planner.stats.brakes == brakes + 1
    assert planner.plan_samples(0.1) is None  # the plan is dropped
    planner.hold(0.15, "stale_odometry")  # a hold under way is kept, not counted again
    assert planner.stats.reasons.get("hold_stale_odometry") == 1
    assert planner.stats.brakes == brakes + 1
    # Braking from the last command, whether or not a (stale) state is passed.
    v1, w1 = planner.command(None, 0.1)
    assert (v1, w1) == brake_command(v0, w0, VEHICLE, 0.1)
    v2, w2 = planner.command(state, 0.2)
    assert (v2, w2) == brake_command(v1, w1, VEHICLE, 0.1)
    # Observations still come in while holding.
    assert planner.observe([ObstacleObservation("b", 6.0, -3.0, 0.5, 0.25)], 0.25) == ["b"]
    # A usable state ends the hold and replans at once.
    replans = planner.stats.replans
    moving = StateEstimate(0.3, 0.4, 0.0, 0.0, v2, w2)
    planner.update(moving, [], 0.3)
    assert planner.mode != "hold"
    assert planner.stats.replans == replans + 1
    v, w = planner.command(moving, 0.3)
    assert math.isfinite(v) and math.isfinite(w) and v > 0.0
    # Holding without a goal stops without counting a brake.
    planner.clear_goal()
    planner.hold(0.4, "blind")
    assert planner.stats.reasons.get("hold_blind") is None
    assert planner.command(None, 0.5) == (0.0, 0.0)
