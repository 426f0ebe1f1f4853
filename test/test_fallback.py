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

"""The fallback manoeuvres: a straight stop, evasions, the workspace, the clearance reported."""

import math

import numpy as np
import pytest
from ugv_ps_planner.core.datatypes import Workspace
from ugv_ps_planner.models.vehicle import OMEGA, V, VehicleParams, X, Y, YAW
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.obstacles.queries import surface_clearance
from ugv_ps_planner.planning.fallback import brake_plan, safe_continuation, turn_plan
from ugv_ps_planner.planning.plans import FALLBACK_LOOKAHEAD, PlanKind, TimedPlan

VEHICLE = VehicleParams()  # radius 0.42, v_max 3, accel 5, alpha 5
#: A mover coming head-on at 3 m/s, 7 m ahead of a vehicle driving at 1 m/s.
HEAD_ON = CircleObstacle(7.0, 0.0, 0.5, vx=-3.0)
CRUISE = np.array([0.0, 0.0, 0.0, 1.0, 0.0])


def dense(plan, t0=0.0, count=4000):
    times = np.linspace(t0, t0 + max(plan.duration, FALLBACK_LOOKAHEAD), count)
    return times, plan.states(times)


def dense_clearance(plan, obstacles, t0=0.0):
    times, states = dense(plan, t0)
    return float(surface_clearance(states, times - t0, obstacles, VEHICLE.radius).min())


@pytest.mark.parametrize("v0, omega0", [(3.0, 1.0), (1.0, -4.0), (-2.0, 0.5), (0.0, 2.0)])
def test_the_straight_brake_is_monotone_in_speed_and_yaw_rate(v0, omega0):
    x0 = np.array([1.0, 2.0, 0.3, v0, omega0])
    plan = brake_plan(x0, 5.0, VEHICLE, [])
    assert plan.kind == PlanKind.BRAKE and plan.is_fallback
    assert plan.t0 == 5.0 and plan.clearance == math.inf
    times, states = dense(plan, 5.0)
    speed, rate = np.abs(states[:, V]), np.abs(states[:, OMEGA])
    assert np.all(np.diff(speed) <= 1e-12) and np.all(np.diff(rate) <= 1e-12)
    np.testing.assert_allclose(states[0], x0)
    # Stopped at the deceleration limits (+ one step), then standing for the look-ahead.
    stop = max(abs(v0) / VEHICLE.accel_max, abs(omega0) / VEHICLE.alpha_max)
    after = times >= 5.0 + stop + 0.021
    assert np.all(states[after, V] == 0.0) and np.all(states[after, OMEGA] == 0.0)
    assert v0 == 0.0 or np.all(speed[times < 5.0 + abs(v0) / VEHICLE.accel_max - 0.05] > 0.0)
    assert omega0 == 0.0 or np.all(rate[times < 5.0 + abs(omega0) / VEHICLE.alpha_max - 0.05] > 0)
    assert plan.duration >= FALLBACK_LOOKAHEAD - 1e-9
    # The stop is straight: distance v^2 / (2 a) along the initial heading (d = 0).
    travelled = math.hypot(states[-1, X] - 1.0, states[-1, Y] - 2.0)
    assert travelled == pytest.approx(v0**2 / (2 * VEHICLE.accel_max), abs=0.02 + 0.01 * abs(v0))
    # The yaw turns by about omega0^2 / (2 alpha) in the direction of omega0.
    turned = states[-1, YAW] - 0.3
    assert turned == pytest.approx(math.copysign(omega0**2 / (2 * VEHICLE.alpha_max), omega0),
                                   abs=0.02 * abs(omega0) + 1e-9)
    # Before t0 and after the end the plan holds its ends.
    np.testing.assert_allclose(plan.state(0.0), x0)
    np.testing.assert_allclose(plan.state(100.0), states[-1])


def test_a_brake_that_keeps_the_margin_is_the_plan_and_reports_its_clearance():
    ahead = CircleObstacle(3.0, 0.0, 0.3)
    plan = brake_plan(np.array([0.0, 0.0, 0.0, 3.0, 0.0]), 0.0, VEHICLE, [ahead], margin=0.05)
    assert plan.kind == PlanKind.BRAKE
    # It stops after 0.9 m: 3.0 - 0.3 - 0.42 - 0.9 = 1.38 m left.
    assert plan.clearance == pytest.approx(1.38, abs=1e-6)
    assert dense_clearance(plan, [ahead]) == pytest.approx(plan.clearance, abs=1e-6)


def test_with_a_mover_ahead_it_evades():
    straight = brake_plan(CRUISE, 0.0, VEHICLE, [HEAD_ON], margin=-math.inf)
    assert straight.kind == PlanKind.BRAKE and straight.clearance < 0.0
    assert dense_clearance(straight, [HEAD_ON]) < 0.0  # standing still, it would be hit
    plan = brake_plan(CRUISE, 0.0, VEHICLE, [HEAD_ON], margin=0.1)
    assert plan.kind == PlanKind.EVADE and plan.is_fallback
    assert plan.clearance >= 0.1
    assert dense_clearance(plan, [HEAD_ON]) > 0.1
    times, states = dense(plan)
    assert np.abs(states[:, Y]).max() > 1.0  # it left the mover's lane
    assert states[-1, V] == 0.0 and states[-1, OMEGA] == 0.0
    assert np.all(np.abs(states[:, V]) <= VEHICLE.v_max + 1e-9)
    assert np.all(np.abs(states[:, OMEGA]) <= VEHICLE.omega_max + 1e-9)


def test_evasions_never_reverse_a_vehicle_that_may_not():
    forward_only = VehicleParams(v_min=0.0)
    plan = brake_plan(CRUISE, 0.0, forward_only, [HEAD_ON], margin=0.1)
    _, states = dense(plan)
    assert np.all(states[:, V] >= -1e-12)


def test_a_walker_faster_than_half_the_reverse_speed_is_outrun_at_full_reverse():
    # Crowd seed 15: a walker came at the stopped vehicle at 1.05 m/s; the reverse candidates
    # held half the reverse limit (0.75 m/s), the walker gained on each of them, and contact
    # came while reversing. In a lane no turn clears, only the full reverse speed does.
    vehicle = VehicleParams(radius=0.35, v_max=1.5, accel_max=1.5, omega_max=1.0,
                            alpha_max=3.0)
    lane = Workspace(-20.0, 20.0, -0.25, 0.25)
    walker = CircleObstacle(3.0, 0.0, 0.3, vx=-1.4)
    x0 = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    plan = brake_plan(x0, 0.0, vehicle, [walker], margin=0.15, workspace=lane)
    times, states = dense(plan)
    assert plan.kind == PlanKind.EVADE
    assert dense_clearance(plan, [walker]) >= 0.15 - 1e-3
    assert states[:, V].min() < -0.9 * vehicle.v_max  # it had to use the full reverse speed
    # Half the reverse limit only: the best it can do is be walked into.
    slow = VehicleParams(radius=0.35, v_max=1.5, accel_max=1.5, omega_max=1.0, alpha_max=3.0,
                         v_min=-0.75)
    assert brake_plan(x0, 0.0, slow, [walker], margin=0.15, workspace=lane).clearance < 0.15


@pytest.mark.parametrize("workspace, side", [(Workspace(-10, 10, -10, 0.5), -1.0),
                                             (Workspace(-10, 10, -0.5, 10), 1.0)])
def test_evasions_stay_in_the_workspace(workspace, side):
    free = brake_plan(CRUISE, 0.0, VEHICLE, [HEAD_ON], margin=0.1)
    plan = brake_plan(CRUISE, 0.0, VEHICLE, [HEAD_ON], margin=0.1, workspace=workspace)
    assert plan.kind == PlanKind.EVADE
    _, states = dense(plan)
    assert all(workspace.contains(x, y) for x, y in states[:, :2])
    assert np.sign(states[np.argmax(np.abs(states[:, Y])), Y]) == side
    # The mirror image of the best free evasion is as good.
    assert plan.clearance == pytest.approx(free.clearance, abs=1e-9)


def test_a_stop_that_would_leave_the_workspace_is_replaced():
    workspace = Workspace(-10.0, 0.5, -10.0, 10.0)  # the straight stop ends at x = 0.9
    plan = brake_plan(np.array([0.0, 0.0, 0.0, 3.0, 0.0]), 0.0, VEHICLE, [], workspace=workspace)
    _, states = dense(plan)
    straight = brake_plan(np.array([0.0, 0.0, 0.0, 3.0, 0.0]), 0.0, VEHICLE, [])
    assert straight.state(10.0)[X] == pytest.approx(0.9, abs=1e-9)
    # Nothing can stop inside 0.5 m from 3 m/s: every candidate leaves, the straight stop stays.
    assert plan.kind == PlanKind.BRAKE and plan.clearance == -math.inf
    inside = Workspace(-10.0, 1.0, -10.0, 10.0)
    plan = brake_plan(np.array([0.0, 0.0, 0.0, 3.0, 0.0]), 0.0, VEHICLE, [], workspace=inside)
    assert plan.kind == PlanKind.BRAKE and plan.clearance == math.inf


@pytest.mark.parametrize(
    "x0, obstacles",
    [
        (CRUISE, [HEAD_ON]),
        (np.array([0.0, 0.0, 0.0, 3.0, 0.0]), [CircleObstacle(1.3, 0.0, 0.2)]),
        (np.array([0.0, 0.0, 0.5, 2.0, 1.0]), [CircleObstacle(1.0, 1.5, 0.4, vx=0.5),
                                               CircleObstacle(-1.0, 0.0, 0.3, vy=0.2)]),
    ],
)
def test_the_clearance_attribute_equals_a_recomputation(x0, obstacles):
    plan = brake_plan(x0, 2.0, VEHICLE, obstacles, margin=0.1)
    recomputed = dense_clearance(plan, obstacles, t0=2.0)
    # The plan samples its manoeuvre every 20-50 ms; the dense check interpolates between.
    assert recomputed == pytest.approx(plan.clearance, abs=5e-3)
    assert recomputed <= plan.clearance + 1e-6


def cruise_plan(speed: float, duration: float, t0: float = 0.0) -> TimedPlan:
    """Return a plan that drives along x at ``speed`` and ends in motion (like a horizon)."""

    def evaluate(rel):
        rel = np.atleast_1d(rel)
        out = np.zeros((len(rel), 5))
        out[:, X] = speed * rel
        out[:, V] = speed
        return out

    return TimedPlan(t0, "optimal", duration, evaluate, None, "horizon")


@pytest.mark.parametrize("post_x", [4.9, 5.2, 6.0])
def test_a_plan_that_ends_in_motion_is_cut_at_its_last_safe_stop(post_x):
    # 2 m/s for 2 s ends at x = 4 in motion; a stop from there needs 0.4 m more. The post is
    # off the plan itself but in front of its end, so stopping at the end would be too late.
    post = CircleObstacle(post_x, 0.0, 0.3)
    plan = cruise_plan(2.0, 2.0)
    margin = 0.05
    kept = safe_continuation(plan, 0.0, VEHICLE, [post], margin)
    assert kept is not None and kept.t_end > plan.t_end - 1e-9
    times, states = dense(kept)
    assert abs(states[-1, V]) < 1e-6
    clear = surface_clearance(states, times, [post], VEHICLE.radius)
    assert clear.min() >= margin - 1e-9
    # Speed never grows after the plan's cruise, and the plan is followed as long as it can be:
    # the stop begins within one candidate spacing of the latest safe point.
    assert np.all(np.diff(states[:, V]) <= 1e-9)
    stop_distance = 2.0 ** 2 / (2 * VEHICLE.accel_max)
    latest = min(4.0, post_x - post.radius - VEHICLE.radius - margin - stop_distance)
    start_of_stop = times[np.argmax(states[:, V] < 2.0 - 1e-6)] * 2.0
    assert latest - 0.2 * 2.0 - 0.05 <= start_of_stop <= latest + 0.01


def test_a_plan_that_ends_at_rest_or_with_a_clear_stop_is_kept_whole():
    plan = cruise_plan(2.0, 2.0)
    far = CircleObstacle(20.0, 0.0, 0.3)
    kept = safe_continuation(plan, 0.0, VEHICLE, [far], 0.05)
    assert kept is not None
    t = np.linspace(0.0, 2.0, 50)
    assert np.allclose(kept.states(t), plan.states(t))
    assert kept.t_end > plan.t_end and abs(kept.state(kept.t_end)[V]) < 1e-9


def test_no_safe_stop_anywhere_is_none():
    # Already inside the stopping distance of a post on the line.
    post = CircleObstacle(0.9, 0.0, 0.3)
    assert safe_continuation(cruise_plan(2.0, 2.0), 0.0, VEHICLE, [post], 0.05) is None


@pytest.mark.parametrize("yaw0, heading", [(0.0, 2.8), (1.0, -2.0), (-3.0, 3.0), (0.2, 0.9)])
def test_a_recovery_turn_faces_the_heading_in_place_within_the_limits(yaw0, heading):
    veh = VehicleParams()
    x0 = np.array([2.0, -1.0, yaw0, 0.0, 0.0])
    plan = turn_plan(x0, 5.0, heading, veh, [])
    assert plan.kind == PlanKind.TURN and plan.is_fallback
    rel = np.linspace(0.0, plan.duration, 2000)
    states = plan.states(plan.t0 + rel)
    np.testing.assert_allclose(states[:, [X, Y]], [[2.0, -1.0]] * len(rel), atol=1e-12)
    assert np.all(states[:, V] == 0.0)
    assert np.max(np.abs(states[:, OMEGA])) <= 0.5 * veh.omega_max + 1e-9
    alpha = np.abs(np.diff(states[:, OMEGA])) / np.diff(rel)
    assert alpha.max() <= veh.alpha_max * 1.01
    end = states[-1]
    assert abs(math.remainder(end[YAW] - heading, 2 * math.pi)) < 0.05 and end[OMEGA] == 0.0
    assert plan.duration >= FALLBACK_LOOKAHEAD - 0.1  # (held to the look-ahead, in steps)


def test_a_recovery_turn_reports_the_clearance_to_a_mover():
    veh = VehicleParams()
    x0 = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    mover = CircleObstacle(3.0, 0.0, 0.3, vx=-1.0)  # reaches the vehicle in about 2 s
    plan = turn_plan(x0, 0.0, math.pi, veh, [mover])
    assert plan.clearance < 0.0
    still = turn_plan(x0, 0.0, math.pi, veh, [CircleObstacle(3.0, 0.0, 0.3)])
    assert still.clearance == pytest.approx(3.0 - 0.3 - veh.radius, abs=1e-9)


def moving_clearance(plan, obstacles, vehicle):
    """Return the plan's smallest clearance while the vehicle moves (inf: it never does)."""
    rel = np.linspace(0.0, plan.duration, 600)
    states = plan.state(plan.t0 + rel)
    moving = (np.abs(states[:, V]) > 0.05) | (np.abs(states[:, OMEGA]) > 0.05)
    if not moving.any():
        return math.inf
    gaps = surface_clearance(states[moving], rel[moving], obstacles, vehicle.radius)
    return float(gaps.min())


def test_with_no_clear_manoeuvre_the_least_bad_is_one_that_is_stopped_at_contact():
    # Found in the reactive-crowd bench (seed 136): hemmed in by walkers, the fallback took the
    # evasion with the largest minimum clearance -- a full-speed move that met a walker while
    # driving -- over a stop that would only be walked into. Contact while moving must be the
    # last resort: here a ring of walkers converges on the vehicle, so every manoeuvre ends in
    # contact, but a stop is reached before any walker arrives.
    vehicle = VehicleParams(v_max=1.5, accel_max=1.5, omega_max=2.0, alpha_max=3.0,
                            radius=0.35)
    ring = [CircleObstacle(3.0 * math.cos(a), 3.0 * math.sin(a), 0.3,
                           -1.2 * math.cos(a), -1.2 * math.sin(a))
            for a in np.linspace(0.0, 2 * math.pi, 9)[:-1] + 0.2]
    x0 = np.array([0.0, 0.0, 0.0, 1.0, 0.0])
    plan = brake_plan(x0, 0.0, vehicle, ring, margin=0.05)
    assert plan.clearance < 0.0  # nothing is clear
    assert moving_clearance(plan, ring, vehicle) >= 0.0, plan.kind


def _corridor_and_walker():
    # A 1.85 m corridor along x (walls y < 0 and y > 1.85) and a person walking down it at
    # 1.8 m/s, 0.45 m off the lower wall, towards a vehicle that stands 0.86 m off that wall:
    # standing gets it walked into, every held move of the classic family meets a wall or the
    # person, but a short step aside to the upper half keeps the margin from both.
    from ugv_ps_planner.obstacles.polygon import PolygonObstacle
    walls = [PolygonObstacle(((-20.0, -1.0), (20.0, -1.0), (20.0, 0.0), (-20.0, 0.0))),
             PolygonObstacle(((-20.0, 1.85), (20.0, 1.85), (20.0, 3.0), (-20.0, 3.0)))]
    walker = CircleObstacle(4.0, 0.45, 0.3, vx=-1.8)
    vehicle = VehicleParams(v_max=2.0, accel_max=3.0, omega_max=3.0, alpha_max=6.0, radius=0.25)
    return walls, walker, vehicle


@pytest.mark.parametrize("yaw0", [0.0, 0.3, -0.4, math.pi])
def test_at_rest_in_a_corridor_it_steps_aside_from_a_walker_instead_of_being_walked_into(yaw0):
    # Found in the office world (scan perception): the vehicle stood in the corridor, every
    # evasion candidate of the held-move family hit a wall, and the person walked into it.
    walls, walker, vehicle = _corridor_and_walker()
    x0 = np.array([0.0, 0.86, yaw0, 0.0, 0.0])
    obstacles = [*walls, walker]
    grid = np.linspace(0.0, FALLBACK_LOOKAHEAD, 301)
    standing = float(surface_clearance(np.repeat(x0[None, :2], len(grid), 0), grid,
                                       [walker], vehicle.radius).min())
    assert standing < 0.0  # the scene is the one described: standing is walked into
    plan = brake_plan(x0, 0.0, vehicle, obstacles, margin=0.05)
    times = np.linspace(0.0, max(plan.duration, FALLBACK_LOOKAHEAD), 3000)
    states = plan.states(times)
    clear = float(surface_clearance(states, times, obstacles, vehicle.radius).min())
    assert plan.kind == PlanKind.EVADE
    assert clear >= 0.05 - 1e-6, clear
    assert abs(plan.clearance - clear) < 0.01
    assert np.all(np.abs(states[:, V]) <= vehicle.v_max + 1e-9)
    assert np.all(np.abs(states[:, OMEGA]) <= vehicle.omega_max + 1e-9)
    assert abs(states[-1, V]) < 1e-6 and abs(states[-1, OMEGA]) < 1e-6  # it ends at rest


def test_an_evasion_the_monitor_would_stop_is_never_chosen_over_the_straight_stop():
    # Found in the office world: the best evasion reversed into space the forward-looking
    # scanner had never seen, the collision monitor stopped every such command, and the
    # vehicle stood where the walker walked into it. With the monitor's verdict known, the
    # fallback steps aside forwards instead (or stays, when nothing else is allowed).
    walls, walker, vehicle = _corridor_and_walker()
    x0 = np.array([0.0, 0.86, 0.0, 0.0, 0.0])

    def no_reversing(states):
        return bool(np.any(states[:, V] < -1e-3))

    plan = brake_plan(x0, 0.0, vehicle, [*walls, walker], margin=0.05, vetoed=no_reversing)
    states = plan.states(np.linspace(0.0, plan.duration, 2000))
    assert not no_reversing(states)
    assert plan.kind == PlanKind.EVADE and plan.clearance >= 0.05
    # Vetoing every move leaves the straight stop (here: standing still).
    plan = brake_plan(x0, 0.0, vehicle, [*walls, walker], margin=0.05,
                      vetoed=lambda states: True)
    assert plan.kind == PlanKind.BRAKE
