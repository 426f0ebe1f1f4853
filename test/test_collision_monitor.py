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
import pytest
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.obstacles.points import PointSetObstacle
from ugv_ps_planner.obstacles.queries import surface_clearance
from ugv_ps_planner.perception.scan import LaserScan
from ugv_ps_planner.perception.visibility import ray_fan
from ugv_ps_planner.planning.collision_monitor import CollisionMonitor, MonitorConfig
from ugv_ps_planner.planning.protocol import PlannerStats
from ugv_ps_planner.sim.world import DiffDriveBase

VEHICLE = VehicleParams()  # radius 0.42, v_max 3, accel 5
HOME = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
VEHICLE_MARGIN = MonitorConfig().stop_margin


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


# --------------------------------------------------------------------------- sight limit
def fan_of(ranges_fn, pose=(0.0, 0.0, 0.0), beams=720, fov=4.71, range_max=10.0):
    """Return the free-space evidence of one scan whose range per beam angle is ``ranges_fn``."""
    angles = -fov / 2 + fov / (beams - 1) * np.arange(beams)
    scan = LaserScan(0.0, -fov / 2, fov / (beams - 1), 0.05, range_max,
                     np.array([ranges_fn(a) for a in angles], dtype=float))
    return ray_fan(scan, pose)


def stop_length(mon, v):
    return abs(v) * mon.config.reaction + v * v / (2.0 * VEHICLE.accel_max)


def test_an_open_view_lets_a_command_pass_and_no_scan_perception_means_no_limit():
    mon = monitor()
    open_view = [fan_of(lambda a: math.inf)]
    assert mon.check(HOME, (3.0, 0.5), [], open_view) == (3.0, 0.5)
    assert mon.check(HOME, (3.0, 0.5), [], None) == (3.0, 0.5)
    assert mon.stats.monitor_sight_limits == 0 and mon.stats.monitor_stops == 0


def test_a_wall_the_scan_sees_bounds_the_speed_by_the_stop_it_needs():
    # Every beam ends on a wall 1.5 m ahead (x = 1.5); nothing is known beyond it.
    mon = monitor()
    view = [fan_of(lambda a: 1.5 / math.cos(a) if abs(a) < 1.2 else 0.9)]
    v, w = mon.check(HOME, (3.0, 0.0), [], view)
    assert 0.0 < v < 3.0 and w == 0.0 and mon.stats.monitor_sight_limits == 1
    assert mon.stop_seen(HOME, v, 0.0, view) and not mon.stop_seen(HOME, 1.1 * v, 0.0, view)
    # The stop keeps the footprint (radius + margin) short of the wall.
    assert stop_length(mon, v) + VEHICLE.radius + mon.config.stop_margin < 1.5
    assert stop_length(mon, v) + VEHICLE.radius > 1.5 - 0.35  # and not needlessly short


def test_a_post_hides_what_is_behind_it_and_limits_driving_there():
    # A post 1.4 m ahead casts a shadow: the space behind it was never seen. A stop from
    # 3 m/s needs 1.2 m plus the radius.
    mon = monitor()
    view = [fan_of(lambda a: 1.4 if abs(a) < 0.15 else math.inf)]
    v, _ = mon.check(HOME, (3.0, 0.0), [], view)
    assert v < 3.0 and stop_length(mon, v) + VEHICLE.radius < 1.4
    # Turning away from the shadow is seen free: the same speed passes.
    assert mon.stop_seen(HOME, 3.0, 3.0, view)


def test_before_any_scan_only_turning_on_the_spot_is_allowed():
    mon = monitor()
    assert mon.check(HOME, (1.0, 0.4), [], ()) == (0.0, 0.4)
    assert mon.stats.monitor_stops == 1


def test_reversing_into_space_an_earlier_scan_saw_is_allowed():
    # The scanner looks forward (270 deg): the space right behind is seen only by the scan
    # taken 2 m back, before the vehicle drove here.
    mon = monitor()
    now_view = fan_of(lambda a: math.inf)
    assert mon.check(HOME, (-1.0, 0.0), [], [now_view])[0] > -1.0  # behind: never seen
    earlier = fan_of(lambda a: math.inf, pose=(-2.0, 0.0, 0.0))
    assert mon.check(HOME, (-1.0, 0.0), [], [now_view, earlier]) == (-1.0, 0.0)


def test_seeded_random_views_never_let_a_stop_leave_what_was_seen():
    # Random walls and posts; whatever the monitor lets through stops inside the seen space.
    rng = np.random.default_rng(3)
    mon = monitor()
    for _ in range(60):
        walls = rng.uniform(0.6, 6.0, 8)
        view = [fan_of(lambda a, walls=walls: walls[int((a + 2.355) / 0.59) % 8])]
        command = (float(rng.uniform(-1.0, 3.0)), float(rng.uniform(-2.0, 2.0)))
        v, w = mon.check(HOME, command, [], view)
        assert abs(v) <= abs(command[0]) + 1e-12 and abs(w) <= abs(command[1]) + 1e-12
        assert v == 0.0 or mon.stop_seen(HOME, v, w, view)


def test_a_manoeuvre_is_vetoed_when_the_sight_limit_would_all_but_stop_it():
    # The scanner looks forward (270 deg): reversing runs into space never seen, driving
    # ahead into the open view does not, braking never is, and without scan perception
    # nothing is vetoed.
    mon = monitor()
    view = [fan_of(lambda a: math.inf)]
    t = np.linspace(0.0, 1.0, 26)
    ahead = np.column_stack([0.5 * t, 0 * t, 0 * t, 0.5 + 0 * t, 0 * t])
    behind = np.column_stack([-0.5 * t, 0 * t, 0 * t, -0.5 + 0 * t, 0 * t])
    turning = np.column_stack([0 * t, 0 * t, 2.0 * t, 0 * t, 2.0 + 0 * t])
    assert not mon.vetoes(ahead, view)
    assert mon.vetoes(behind, view)
    assert not mon.vetoes(turning, view)  # turning on the spot covers no new ground
    braking_back = np.column_stack([-0.1 * t, 0 * t, 0 * t, -(1.0 - t), 0 * t])
    assert not mon.vetoes(braking_back, view)  # a stop: the monitor only shortens it
    assert not mon.vetoes(behind, None)
    for row in behind[np.abs(behind[:, 3]) > 1e-3]:
        assert mon.check(row, (row[3], row[4]), [], view)[0] != row[3]  # what it predicts
    mon.config = MonitorConfig(sight=False)
    assert not mon.vetoes(behind, view)


# --------------------------------------------------------------------------- the kept stop
def adversarial_drive(mon, seed, latency, period, seconds=6.0):
    """
    Drive the simulated base through posts at full speed, every command checked by ``mon``.

    The base has its acceleration limits and ``latency``; the yaw rates are random. Return the
    smallest true clearance, or None when the start is already too close.
    """
    rng = np.random.default_rng(seed)
    posts = [CircleObstacle(*rng.uniform(-1.0, 7.0, 2), rng.uniform(0.05, 0.4))
             for _ in range(12)]
    start = np.array([-2.0, rng.uniform(-1.0, 1.0), rng.uniform(-0.5, 0.5), 0.0, 0.0])
    if surface_clearance(start[None, :2], np.zeros(1), posts, VEHICLE.radius).min() < 0.3:
        return None
    base = DiffDriveBase(start, VEHICLE, latency)
    dt, previous, worst = 0.01, (0.0, 0.0), math.inf
    every = int(round(period / dt))
    for k in range(int(seconds / dt)):
        if k % every == 0:
            wanted = (3.0, float(rng.uniform(-2.0, 2.0)))
            previous = mon.check(base.x, wanted, posts, previous=previous, latency=latency,
                                 hold=period)
            base.send(*previous, k * dt)
        base.step(k * dt, dt)
        gaps = surface_clearance(base.x[None, :2], np.zeros(1), posts, VEHICLE.radius)
        worst = min(worst, float(gaps.min()))
    return worst


@pytest.mark.parametrize("latency, period", [(0.0, 0.1), (0.05, 0.1), (0.03, 0.3)])
def test_commands_aimed_at_posts_never_drive_the_vehicle_into_one(latency, period):
    # Whatever is asked upstream, what the monitor lets through keeps a stop in reserve: the
    # vehicle never touches what it knows stands still, at any latency and control period.
    # The first version rolled out only the held command, as if the base took it at once:
    # 2 of 40 such drives ended in contact (-12 cm).
    worst = [adversarial_drive(monitor(), seed, latency, period) for seed in range(16)]
    worst = [w for w in worst if w is not None]
    assert len(worst) >= 10
    assert min(worst) >= VEHICLE_MARGIN - 0.002


def test_a_fast_vehicle_is_not_let_through_on_a_slow_command():
    # At 3 m/s, 0.83 m from a wall, a 0.5 m/s command held at once would stop in time; the
    # base, braking from 3 m/s, needs 0.9 m. The monitor sends a stop, late (counted).
    mon = monitor()
    fast = np.array([0.0, 0.0, 0.0, 3.0, 0.0])
    wall = [PointSetObstacle(np.column_stack([np.full(41, 1.25), np.linspace(-2, 2, 41)]), 0.0)]
    assert mon.stop_clearance(fast, 0.5, 0.0, wall) < 0.0
    assert mon.check(fast, (0.5, 0.0), wall) == (0.0, 0.0)
    assert mon.stats.monitor_late_stops == 1 and mon.stats.monitor_stops == 1
    # Further away the stop keeps the margin: the same command passes, not late.
    far = [PointSetObstacle(np.column_stack([np.full(41, 2.4), np.linspace(-2, 2, 41)]), 0.0)]
    assert mon.check(fast, (0.5, 0.0), far) == (0.5, 0.0)
    assert mon.stats.monitor_late_stops == 1


def test_a_vehicle_inside_the_margin_may_leave_but_not_come_closer():
    # 1 cm from a post (inside the 2 cm margin): backing away or turning off passes, driving
    # on into it does not (the first version pinned the vehicle there: everything failed).
    mon = monitor()
    post = [CircleObstacle(0.42 + 0.01 + 0.3, 0.0, 0.3)]
    assert mon.check(HOME, (-0.5, 0.0), post) == (-0.5, 0.0)
    assert mon.check(HOME, (0.0, 1.0), post) == (0.0, 1.0)
    assert mon.check(HOME, (0.5, 0.0), post)[0] == 0.0


def test_a_longer_control_period_holds_the_command_longer():
    # The stop brakes after the measured hold: with a 0.3 s period the same command needs more
    # room, so it is slowed where a 0.1 s period lets it through.
    moving = np.array([0.0, 0.0, 0.0, 2.0, 0.0])
    wall = [PointSetObstacle(np.column_stack([np.full(41, 1.35), np.linspace(-2, 2, 41)]), 0.0)]
    # (A short approach rollout, so that only the stop decides.)
    quick = CollisionMonitor(VEHICLE, MonitorConfig(horizon=0.1), PlannerStats())
    slow = CollisionMonitor(VEHICLE, MonitorConfig(horizon=0.1), PlannerStats())
    assert quick.stop_clearance(moving, 2.0, 0.0, wall) >= 0.02
    v_quick = quick.check(moving, (2.0, 0.0), wall, hold=0.1)[0]
    v_slow = slow.check(moving, (2.0, 0.0), wall, hold=0.3)[0]
    assert v_quick == 2.0 and v_slow < v_quick
