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
"""Cold-start guesses (planning/initial_guess.py)."""

import math

import numpy as np
import pytest
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.ocp import chebyshev as cheb
from ugv_ps_planner.planning.initial_guess import straight_guess, TURN_FIRST


@pytest.mark.parametrize("seed", range(6))
def test_a_start_facing_away_from_its_path_turns_on_the_spot_before_it_drives(seed):
    # The body points more than TURN_FIRST away from the way to the goal. The guess must turn
    # first (heading changing smoothly, position still), then drive: a heading that jumps
    # between the first two nodes gives the cold solve dynamics defects of hundreds.
    rng = np.random.default_rng(seed)
    vehicle = VehicleParams()
    bearing = rng.uniform(-math.pi, math.pi)
    away = rng.choice([-1.0, 1.0]) * rng.uniform(TURN_FIRST + 0.2, math.pi - 0.05)
    start = np.array([0.0, 0.0, bearing + away, 0.0, 0.0])
    goal = np.array([6.0 * math.cos(bearing), 6.0 * math.sin(bearing), bearing, 0.0, 0.0])
    tau = cheb.cgl_nodes(20)
    tf, xs, _ = straight_guess(start, goal, tau, vehicle)
    times = cheb.map_to_time(tau, 0.0, tf)
    steps = np.diff(xs[:, 2])
    assert abs(steps[0]) < 0.25 * abs(away)  # was the whole error
    assert np.all(steps * np.sign(-away) >= -1e-9)  # one way, no overshoot
    facing = np.abs(xs[:, 2] - bearing) > TURN_FIRST
    assert facing[:2].all()
    np.testing.assert_allclose(xs[facing, :2], 0.0, atol=1e-9)
    # The turn takes what half the yaw-rate limit needs, then the path is driven to the goal.
    assert tf >= abs(away) / (0.5 * vehicle.omega_max) + 6.0 / vehicle.v_max
    np.testing.assert_allclose(xs[-1, :2], goal[:2])
    assert times[-1] == pytest.approx(tf)


def test_a_start_nearly_facing_its_path_drives_at_once():
    vehicle = VehicleParams()
    start = np.array([0.0, 0.0, 0.3, 1.0, 0.0])
    goal = np.array([6.0, 0.0, 0.0, 0.0, 0.0])
    tau = cheb.cgl_nodes(20)
    _, xs, _ = straight_guess(start, goal, tau, vehicle)
    assert xs[1, 0] > 0.0  # moving from the first node on
