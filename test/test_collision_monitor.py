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

"""The collision monitor: commands rolled out against raw obstacles, slowed or stopped."""

import math

import numpy as np
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.obstacles.points import PointSetObstacle
from ugv_ps_planner.planning.collision_monitor import CollisionMonitor, MonitorConfig
from ugv_ps_planner.planning.protocol import PlannerStats

VEHICLE = VehicleParams()  # radius 0.42, v_max 3, accel 5
HOME = np.array([0.0, 0.0, 0.0, 0.0, 0.0])


def monitor():
    return CollisionMonitor(VEHICLE, MonitorConfig(), PlannerStats())


def rollout_clear(mon, v, w, raw, span):
    return mon._rollout_clearance(HOME, v, w, raw, span)


def test_a_clear_command_passes_unchanged():
    mon = monitor()
    raw = [CircleObstacle(5.0, 3.0, 0.5)]
    assert mon.check(HOME, (2.0, 0.3), raw) == (2.0, 0.3)
    assert mon.stats.monitor_slowdowns == mon.stats.monitor_stops == 0


def test_a_post_ahead_slows_then_stops_and_counts():
    mon = monitor()
    post = [CircleObstacle(2.4, 0.0, 0.3)]  # 1.68 m of free way at 2 m/s: too close
    v, w = mon.check(HOME, (2.0, 0.0), post)
    assert 0.0 <= v < 2.0
    # What it lets through keeps the margin until the vehicle could stop.
    if v > 0:
        assert rollout_clear(mon, v, w, post, v / VEHICLE.accel_max + 0.2) >= 0.02
    near = [CircleObstacle(0.75, 0.0, 0.3)]  # 3 cm of free way: no speed keeps it
    assert mon.check(HOME, (2.0, 0.0), near)[0] == 0.0
    assert mon.stats.monitor_stops >= 1


def test_point_sets_count_and_movers_are_left_to_the_planner():
    mon = monitor()
    wall = PointSetObstacle(np.column_stack([np.full(41, 1.6), np.linspace(-2, 2, 41)]), 0.05)
    assert mon.check(HOME, (2.0, 0.0), [wall])[0] < 2.0
    # A walker last seen right ahead: slowing in its path would be worse than the plan.
    walker = CircleObstacle(1.5, 0.0, 0.3, growth=1.0)
    assert monitor().check(HOME, (2.0, 0.0), [walker]) == (2.0, 0.0)
    assert monitor().check(HOME, (2.0, 0.0), [CircleObstacle(1.5, 0.0, 0.3, 1.0)]) \
        == (2.0, 0.0)


def test_commands_never_grow_and_stay_finite():
    rng = np.random.default_rng(3)
    mon = monitor()
    for _ in range(300):
        raw = [CircleObstacle(*rng.uniform(-4, 4, 2), rng.uniform(0.05, 1.0),
                              growth=rng.choice([0.0, 1.5]))
               for _ in range(rng.integers(1, 6))]
        cmd = (rng.uniform(-3, 3), rng.uniform(-3, 3))
        v, w = mon.check(HOME, cmd, raw)
        assert math.isfinite(v) and math.isfinite(w)
        assert abs(v) <= abs(cmd[0]) + 1e-12 and abs(w) <= abs(cmd[1]) + 1e-12


def test_disabled_or_without_obstacles_it_does_nothing():
    mon = CollisionMonitor(VEHICLE, MonitorConfig(enabled=False), PlannerStats())
    assert mon.check(HOME, (2.0, 0.0), [CircleObstacle(1.0, 0.0, 0.3)]) == (2.0, 0.0)
    assert monitor().check(HOME, (2.0, 0.0), []) == (2.0, 0.0)
