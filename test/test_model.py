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

"""The vehicle model: one right-hand side (numpy and CasADi), indices, steps, limits, bounds."""

import math

import casadi as ca
import numpy as np
import pytest
from ugv_ps_planner.models.vehicle import (
    CONTROL_NAMES,
    DiffDriveModel,
    kinematics,
    kinematics_casadi,
    N_CONTROL,
    N_STATE,
    OMEGA,
    STATE_INDEX,
    STATE_NAMES,
    step_toward,
    V,
    VehicleParams,
    X,
    Y,
    YAW,
)


def casadi_rhs():
    x = ca.SX.sym("x", N_STATE)
    u = ca.SX.sym("u", N_CONTROL)
    d = ca.SX.sym("d")
    return ca.Function("f", [x, u, d], [kinematics_casadi(x, u, d)])


def random_rows(count, seed=0):
    rng = np.random.default_rng(seed)
    states = rng.uniform([-20, -20, -4, -3, -10], [20, 20, 4, 3, 10], size=(count, N_STATE))
    controls = rng.uniform(-5, 5, size=(count, N_CONTROL))
    offsets = rng.uniform(0.0, 1.0, size=count)
    return states, controls, offsets


def test_numpy_and_casadi_right_hand_sides_agree_on_random_states():
    f = casadi_rhs()
    states, controls, offsets = random_rows(200)
    for x, u, d in zip(states, controls, offsets):
        symbolic = np.asarray(f(x, u, d)).ravel()
        numeric = kinematics(x, u, d)
        np.testing.assert_allclose(numeric, symbolic, rtol=1e-12, atol=1e-12)
    # Hand check of one state: yaw = pi/2, v = 2, omega = 1, d = 0.5.
    np.testing.assert_allclose(
        kinematics(np.array([0, 0, math.pi / 2, 2.0, 1.0]), np.array([0.3, -0.4]), 0.5),
        [-0.5, 2.0, 1.0, 0.3, -0.4],
        atol=1e-12,
    )


def test_model_rhs_is_symbolic_for_casadi_and_uses_the_vehicle_offset():
    model = DiffDriveModel(VehicleParams(offset_d=0.4))
    x = ca.SX.sym("x", N_STATE)
    u = ca.SX.sym("u", N_CONTROL)
    rhs = model.rhs(x, u)
    assert isinstance(rhs, ca.SX) and rhs.shape == (N_STATE, 1)
    f = ca.Function("f", [x, u], [rhs])
    state = np.array([1.0, 2.0, 0.3, 1.5, -0.7])
    np.testing.assert_allclose(np.asarray(f(state, [0.1, 0.2])).ravel(),
                               kinematics(state, [0.1, 0.2], 0.4), atol=1e-12)
    # An explicit d overrides the vehicle's offset.
    np.testing.assert_allclose(model.rhs(state, np.zeros(2), 0.0)[:2],
                               [1.5 * math.cos(0.3), 1.5 * math.sin(0.3)], atol=1e-12)


def test_numpy_right_hand_side_broadcasts_over_rows():
    states, controls, offsets = random_rows(50, seed=1)
    rows = kinematics(states, controls, offsets)
    assert rows.shape == (50, N_STATE)
    for k in range(50):
        np.testing.assert_allclose(rows[k], kinematics(states[k], controls[k], offsets[k]))
    # A scalar offset and a stack of rows of rows.
    cube = kinematics(states.reshape(5, 10, N_STATE), controls.reshape(5, 10, N_CONTROL), 0.2)
    assert cube.shape == (5, 10, N_STATE)
    np.testing.assert_allclose(cube.reshape(50, N_STATE), kinematics(states, controls, 0.2))


def test_numpy_right_hand_side_broadcasts_one_control_over_many_states():
    states, _, _ = random_rows(4, seed=2)
    u = np.array([0.5, -0.5])
    rows = kinematics(states, u, 0.1)
    np.testing.assert_allclose(rows, kinematics(states, np.tile(u, (4, 1)), 0.1))


def test_named_indices_match_the_state_names():
    assert (X, Y, YAW, V, OMEGA) == (0, 1, 2, 3, 4)
    assert STATE_NAMES == ("x", "y", "yaw", "v", "omega")
    assert [STATE_NAMES[i] for i in (X, Y, YAW, V, OMEGA)] == list(STATE_NAMES)
    assert STATE_INDEX == {name: i for i, name in enumerate(STATE_NAMES)}
    assert CONTROL_NAMES == ("u1", "u2") and (N_STATE, N_CONTROL) == (5, 2)
    model = DiffDriveModel(VehicleParams())
    assert (model.n_state, model.n_control) == (5, 2)
    assert [model.index(n) for n in STATE_NAMES] == [X, Y, YAW, V, OMEGA]
    state = np.array([1.0, 2.0, 0.5, 1.5, -0.25])
    assert model.position(state) == (1.0, 2.0)
    assert model.speed(state) == 1.5
    assert model.lateral_acceleration(state) == pytest.approx(-0.375)
    with pytest.raises(ValueError):
        model.index("speed")


def test_step_toward_respects_the_acceleration_limits():
    vehicle = VehicleParams(accel_max=2.0, alpha_max=3.0)
    dt = 0.05
    x = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    x1 = step_toward(x, 3.0, -10.0, dt, vehicle)
    assert x1[V] == pytest.approx(2.0 * dt)
    assert x1[OMEGA] == pytest.approx(-3.0 * dt)
    # Midpoint rule from rest (the midpoint heading is still 0): x = a dt^2 / 2, y = 0,
    # yaw = -alpha dt^2 / 2.
    assert x1[YAW] == pytest.approx(-0.5 * 3.0 * dt**2)
    assert x1[X] == pytest.approx(0.5 * 2.0 * dt**2, rel=1e-12) and x1[Y] == 0.0
    # Braking is limited too, and so is every step of a long run.
    fast = np.array([0.0, 0.0, 0.0, 2.5, 1.0])
    x2 = step_toward(fast, -3.0, 1.0, dt, vehicle)
    assert x2[V] == pytest.approx(2.5 - 2.0 * dt) and x2[OMEGA] == pytest.approx(1.0)
    rng = np.random.default_rng(3)
    state = x.copy()
    for _ in range(200):
        new = step_toward(state, rng.uniform(-3, 3), rng.uniform(-10, 10), dt, vehicle)
        assert abs(new[V] - state[V]) <= 2.0 * dt + 1e-12
        assert abs(new[OMEGA] - state[OMEGA]) <= 3.0 * dt + 1e-12
        state = new


def test_step_toward_reaches_and_holds_commanded_speeds():
    vehicle = VehicleParams(accel_max=5.0, alpha_max=5.0)
    model = DiffDriveModel(vehicle)
    dt = 0.02
    x = np.zeros(5)
    steps = 0
    while (abs(x[V] - 1.5) > 1e-12 or abs(x[OMEGA] - 0.4) > 1e-12) and steps < 1000:
        x = model.step(x, 1.5, 0.4, dt)
        steps += 1
    # 1.5 m/s at 5 m/s^2 is 0.3 s = 15 steps (the yaw rate gets there first).
    assert steps == 15
    assert x[V] == pytest.approx(1.5, abs=1e-12) and x[OMEGA] == pytest.approx(0.4, abs=1e-12)
    held = model.step(x, 1.5, 0.4, dt)
    assert held[V] == pytest.approx(1.5, abs=1e-12) and held[OMEGA] == pytest.approx(0.4)
    assert held[YAW] - x[YAW] == pytest.approx(0.4 * dt)
    # Straight at constant speed: exactly v dt along the heading.
    straight = model.step(np.array([1.0, 1.0, 0.3, 2.0, 0.0]), 2.0, 0.0, 0.1)
    np.testing.assert_allclose(straight, [1.0 + 0.2 * math.cos(0.3), 1.0 + 0.2 * math.sin(0.3),
                                          0.3, 2.0, 0.0], atol=1e-12)


def test_plausible_speeds_use_the_larger_speed_limit_and_the_factor():
    vehicle = VehicleParams(v_max=3.0, omega_max=10.0)
    assert vehicle.speed_min == -3.0
    assert vehicle.plausible(4.6, 15.1, 1.5)
    assert vehicle.plausible(-4.6, -15.1, 1.5)
    assert not vehicle.plausible(4.7, 0.0, 1.5)
    assert not vehicle.plausible(0.0, 15.2, 1.5)
    assert not vehicle.plausible(-4.7, 0.0, 1.5)
    reverse = VehicleParams(v_max=3.0, v_min=-5.0)
    assert reverse.speed_min == -5.0
    assert reverse.plausible(7.6, 0.0, 1.5) and not reverse.plausible(7.7, 0.0, 1.5)
    assert reverse.plausible(-7.6, 0.0, 1.5)
    assert VehicleParams(v_max=3.0, v_min=0.0).plausible(3.1, 0.0, 1.0)
    assert not VehicleParams(v_max=3.0, v_min=0.0).plausible(3.2, 0.0, 1.0)


def test_at_rest_is_inclusive_on_both_rates():
    model = DiffDriveModel(VehicleParams())
    assert model.at_rest(np.array([5, 5, 1, 0.1, -0.3]), 0.1, 0.3)
    assert model.at_rest(np.array([5, 5, 1, -0.05, 0.0]), 0.1, 0.3)
    assert not model.at_rest(np.array([0, 0, 0, 0.11, 0.0]), 0.1, 0.3)
    assert not model.at_rest(np.array([0, 0, 0, 0.0, -0.31]), 0.1, 0.3)


def test_state_bounds_come_from_the_box_and_the_vehicle_limits():
    model = DiffDriveModel(VehicleParams(v_max=2.0, omega_max=4.0, v_min=-0.5))
    lower, upper = model.state_bounds((-10.0, 20.0), (-5.0, 7.0))
    np.testing.assert_array_equal(lower, [-10.0, -5.0, -np.inf, -0.5, -4.0])
    np.testing.assert_array_equal(upper, [20.0, 7.0, np.inf, 2.0, 4.0])
    lower, upper = DiffDriveModel(VehicleParams(v_max=2.0)).state_bounds((0, 1), (0, 1))
    assert (lower[V], upper[V]) == (-2.0, 2.0)
    u_lb, u_ub = VehicleParams(accel_max=1.5, alpha_max=2.5).control_bounds()
    np.testing.assert_array_equal(u_lb, [-1.5, -2.5])
    np.testing.assert_array_equal(u_ub, [1.5, 2.5])


@pytest.mark.parametrize(
    "changes, needle",
    [
        ({"radius": 0.0}, "vehicle.radius"),
        ({"v_max": float("nan")}, "vehicle.v_max"),
        ({"accel_max": True}, "vehicle.accel_max"),
        ({"v_min": 0.5}, "vehicle.v_min"),
        ({"a_lat": 0.0}, "vehicle.a_lat"),
    ],
)
def test_vehicle_params_reject_bad_values_naming_the_field(changes, needle):
    with pytest.raises(ValueError, match=needle):
        VehicleParams(**changes)


def test_one_state_steps_bit_for_bit_as_the_midpoint_rule_on_the_model():
    # step_toward's float path (one state) must equal the model's midpoint rule exactly: the
    # simulator, dead reckoning and the fallback rollouts all go through it, and the
    # reproducible benchmarks' verdicts depend on every bit.
    rng = np.random.default_rng(3)
    for vehicle in (VehicleParams(), VehicleParams(offset_d=0.2, accel_max=1.5, alpha_max=2.0)):
        for _ in range(3000):
            x = rng.normal(size=5) * [10.0, 10.0, 4.0, 2.0, 2.0]
            v_cmd, w_cmd = rng.normal(size=2) * 2.0
            dt = float(rng.choice([0.013, 0.02, 0.04, 0.1]))
            u = np.array([np.clip((v_cmd - x[V]) / dt, -vehicle.accel_max, vehicle.accel_max),
                          np.clip((w_cmd - x[OMEGA]) / dt, -vehicle.alpha_max,
                                  vehicle.alpha_max)])
            mid = x + 0.5 * dt * kinematics(x, u, vehicle.offset_d)
            expected = x + dt * kinematics(mid, u, vehicle.offset_d)
            assert np.array_equal(step_toward(x, v_cmd, w_cmd, dt, vehicle), expected)
