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

"""Obstacle tracking: velocity recovery, expiry, static classification, sensing, relevance."""

import math

import numpy as np
import pytest
from ugv_ps_planner.core.datatypes import ObstacleObservation
from ugv_ps_planner.obstacles.circle import CircleObstacle, inflation
from ugv_ps_planner.obstacles.queries import in_sensing_range, select_relevant
from ugv_ps_planner.obstacles.tracking import ObstacleTracker, TrackerConfig


def feed(tracker, velocity, noise, seconds=5.0, rate=10.0, seed=0, start=(5.0, 3.0)):
    rng = np.random.default_rng(seed)
    for k in range(int(seconds * rate) + 1):
        t = k / rate
        x = start[0] + velocity[0] * t + rng.normal(0, noise)
        y = start[1] + velocity[1] * t + rng.normal(0, noise)
        tracker.update([ObstacleObservation("a", x, y, 0.8, t)], t)
    return tracker


@pytest.mark.parametrize("seed", range(5))
def test_constant_velocity_recovered_within_5_percent(seed):
    velocity = np.array([1.5, -0.8])
    tracker = feed(
        ObstacleTracker(TrackerConfig(position_noise=0.05)), velocity, noise=0.05, seed=seed
    )
    est = tracker.tracks["a"].s[2:]
    assert np.linalg.norm(est - velocity) / np.linalg.norm(velocity) < 0.05
    predicted = tracker.predict(7.0)[0]
    assert predicted.x == pytest.approx(5.0 + 1.5 * 7.0, abs=0.3)
    assert predicted.vx == pytest.approx(est[0])


def test_tracks_expire_and_stale_observations_are_ignored():
    tracker = ObstacleTracker(TrackerConfig(timeout=0.5))
    assert tracker.update([ObstacleObservation("a", 1, 1, 1, 0.0)], 0.0) == ["a"]
    tracker.update([ObstacleObservation("a", 1.1, 1, 1, 0.2)], 0.2)
    tracker.update([ObstacleObservation("a", 50.0, 50.0, 1, 0.1)], 0.25)  # older than the track
    assert tracker.tracks["a"].s[0] < 2.0
    tracker.prune(0.8)
    assert "a" not in tracker.tracks


def test_static_track_is_not_inflated_but_a_new_one_is():
    tracker = ObstacleTracker(TrackerConfig(position_noise=0.05))
    feed(tracker, (0.0, 0.0), noise=0.05, seconds=2.0)
    static = tracker.predict(2.0)[0]
    assert static.vx == 0.0 and static.vy == 0.0 and static.growth == 0.0
    fresh = ObstacleTracker()
    fresh.update([ObstacleObservation("b", 0, 0, 1.0, 0.0)], 0.0)
    young = fresh.predict(0.0)[0]
    assert young.growth > 0 and young.growth_cap == fresh.config.max_inflation
    # The inflation saturates at the cap instead of growing without bound.
    assert young.radius_at(100.0)[0] == pytest.approx(1.0 + fresh.config.max_inflation, rel=1e-6)


def test_inflation_is_linear_uncapped_and_saturating_capped():
    t = np.array([0.0, 1.0, 10.0])
    np.testing.assert_allclose(inflation(t, 0.2, math.inf), [0.0, 0.2, 2.0])
    capped = inflation(t, 0.2, 0.5)
    assert capped[1] == pytest.approx(0.5 * math.tanh(0.4))
    assert capped[2] < 0.5


def test_shifted_capped_obstacle_continues_the_same_curve():
    ob = CircleObstacle(0, 0, 1.0, 1.0, 0.0, growth=0.4, growth_cap=0.8)
    later = ob.shifted(1.5)
    assert later.radius == pytest.approx(ob.radius_at(1.5)[0])
    assert later.radius_at(2.0)[0] == pytest.approx(ob.radius_at(3.5)[0], abs=0.05)


@pytest.mark.parametrize("dt", [0.05, 0.3, 1.0, 2.5])
def test_a_shifted_reachable_set_continues_with_the_same_value_and_slope(dt):
    ob = CircleObstacle(0, 0, 0.3, 1.0, 0.0, growth=0.2, growth_cap=1.5, accel=1.0,
                        reach_time=1.5)
    later = ob.shifted(dt)
    assert later.radius == pytest.approx(ob.radius_at(dt)[0])
    h = 1e-5
    slope = (ob.radius_at(dt + h)[0] - ob.radius_at(dt)[0]) / h
    assert (later.radius_at(h)[0] - later.radius) / h == pytest.approx(slope, rel=1e-3)
    assert later.radius_at(1.0)[0] == pytest.approx(ob.radius_at(dt + 1.0)[0], abs=0.06)
    assert later.radius_at(100.0)[0] == pytest.approx(0.3 + 1.5, abs=1e-6)


def test_the_reach_accelerates_then_grows_no_faster_than_the_class_speed_allows():
    t = np.linspace(0.0, 6.0, 61)
    ob = CircleObstacle(0, 0, 0.3, 1.0, 0.0, growth=0.1, accel=1.0, reach_time=2.0)
    grown = ob.radius_at(t) - 0.3
    early = t <= 2.0
    np.testing.assert_allclose(grown[early], 0.1 * t[early] + 0.5 * t[early] ** 2)
    late = t >= 2.0
    # After reach_time it grows at the rate it had there: 0.1 + 1.0 x 2.0.
    np.testing.assert_allclose(np.diff(grown[late]) / 0.1, 2.1, rtol=1e-9)
    assert ob.reach_rate == pytest.approx(2.1)
    # A saturating cap keeps it below max_inflation, and 90 % of the reach holds up to half of
    # it (cap tanh(u / cap) >= 0.92 u for u <= cap / 2).
    capped = CircleObstacle(0, 0, 0.3, 1.0, 0.0, growth=0.1, growth_cap=1.0, accel=1.0)
    u = 0.1 * t + 0.5 * t ** 2
    inner = capped.radius_at(t) - 0.3
    assert np.all(inner < 1.0) and np.all(inner[u <= 0.5] >= 0.92 * u[u <= 0.5])


def test_the_tracker_predicts_a_reachable_set_for_movers_and_none_for_static_tracks():
    cfg = TrackerConfig(reach_accel=1.5, reach_speed=2.0)
    tracker = feed(ObstacleTracker(cfg), (1.0, 0.0), noise=0.02)
    mover = tracker.predict(5.0)[0]
    assert mover.accel == pytest.approx(1.5, rel=0.05)
    # Its reach grows at most at reach_speed plus its own speed (about 1 m/s).
    assert mover.reach_rate == pytest.approx(3.0, abs=0.1)
    parked = feed(ObstacleTracker(cfg), (0.0, 0.0), noise=0.02)
    assert parked.predict(5.0)[0].accel == 0.0
    tube = feed(ObstacleTracker(TrackerConfig(reach_accel=0.0)), (1.0, 0.0), noise=0.02)
    assert tube.predict(5.0)[0].accel == 0.0


@pytest.mark.parametrize("seed", range(20))
def test_an_agent_that_changes_its_mind_within_the_bounds_stays_in_its_predicted_set(seed):
    # Random accelerations of at most reach_accel (stops, turns, sidesteps) from a known
    # velocity: for the first second (while the inflation stays below half its cap) the true
    # position lies inside the predicted circle grown by 10 % of the reach.
    rng = np.random.default_rng(seed)
    cfg = TrackerConfig(reach_accel=1.0, reach_speed=2.0, max_inflation=1.0)
    tracker = feed(ObstacleTracker(cfg), (1.2, 0.0), noise=0.0, start=(0.0, 0.0))
    ob = tracker.predict(5.0)[0]
    p, v, dt = np.array([ob.x, ob.y]), np.array([ob.vx, ob.vy]), 0.01
    for k in range(1, 101):
        if k % 20 == 1:
            a = rng.normal(size=2)
            a *= 1.0 * rng.uniform(0.5, 1.0) / np.linalg.norm(a)
        v = v + a * dt
        p = p + v * dt
        t = k * dt
        off = float(np.hypot(*(p - ob.position(t)[0])))
        assert off <= ob.radius_at(t)[0] - ob.radius + 1e-3 + 0.1 * 0.5 * t * t


def test_the_nlp_slot_and_the_check_agree_on_the_reachable_radius():
    import casadi as ca
    from ugv_ps_planner.obstacles.circle import CIRCLE_SLOTS

    ob = CircleObstacle(1.0, 2.0, 0.4, 0.5, -0.2, growth=0.2, growth_cap=0.9, accel=1.2,
                        reach_time=1.1)
    p = CIRCLE_SLOTS.pack(ob, 0.0)
    x, y, t = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("t")
    gap = ca.Function("g", [x, y, t], [CIRCLE_SLOTS.gap(x, y, t, ca.DM(p))[0]])
    for tk in (0.0, 0.5, 1.1, 2.0, 4.0):
        expect = ob.clearance(np.array([[3.0, 0.5]]), np.array([tk]), inflated=True)[0]
        assert float(gap(3.0, 0.5, tk)) == pytest.approx(expect, abs=1e-9)


def test_sensing_range_filter():
    obs = [
        ObstacleObservation("near", 5, 0, 1, 0),
        ObstacleObservation("edge", 11, 0, 1.5, 0),
        ObstacleObservation("far", 20, 0, 1, 0),
    ]
    kept = [o.ident for o in in_sensing_range(obs, 0.0, 0.0, 10.0)]
    assert kept == ["near", "edge"]


def test_relevance_prefers_imminent_and_close_obstacles():
    times = np.linspace(0, 10, 51)
    path = np.column_stack([2.0 * times, np.zeros_like(times)])
    obstacles = [
        CircleObstacle(18.0, 0.0, 1.0, ident="late_on_path"),
        CircleObstacle(4.0, 1.8, 0.5, ident="soon_close"),
        CircleObstacle(5.0, 15.0, 0.5, ident="far_off"),
        CircleObstacle(10.0, 12.0, 1.0, vx=0.0, vy=-2.4, ident="crossing_mover"),
    ]
    chosen = [o.ident for o in select_relevant(obstacles, times, path, 3, 0.42)]
    assert "far_off" not in chosen
    assert set(chosen) == {"late_on_path", "soon_close", "crossing_mover"}


# ---------------------------------------------------------------- stamp and identity faults
def test_a_future_stamp_is_clamped_and_later_observations_still_count():
    tracker = ObstacleTracker(TrackerConfig(position_noise=0.05))
    tracker.update([ObstacleObservation("m", 0.0, 0.0, 0.5, 60.0)], 0.0)  # stamped 60 s ahead
    assert tracker.counters.future_clamped == 1
    for k in range(1, 21):  # then correctly stamped: walking +x at 1 m/s
        t = 0.1 * k
        tracker.update([ObstacleObservation("m", t, 0.0, 0.5, t)], t)
    track = tracker.tracks["m"]
    assert track.stamp == pytest.approx(2.0)
    assert track.s[0] == pytest.approx(2.0, abs=0.1) and track.s[2] == pytest.approx(1.0, abs=0.2)


def test_a_lagging_sensor_keeps_its_tracks_and_they_are_predicted_forward():
    tracker = ObstacleTracker(TrackerConfig(timeout=1.0))
    for k in range(40):  # every observation arrives 1.5 s after it was taken
        now = 0.1 * k
        tracker.update([ObstacleObservation("post", 5.0, 0.0, 0.3, now - 1.5),
                        ObstacleObservation("walker", 0.8 * (now - 1.5), 3.0, 0.3, now - 1.5)],
                       now)
        assert set(tracker.tracks) == {"post", "walker"}, now
    walker = {o.ident: o for o in tracker.predict(3.9)}["walker"]
    assert walker.x == pytest.approx(0.8 * 3.9, abs=0.25)  # predicted to now, not to the stamp
    assert tracker.counters.too_old == 0
    tracker.update([ObstacleObservation("ghost", 1.0, 1.0, 0.3, 3.9 - 10.0)], 3.9)
    assert "ghost" not in tracker.tracks and tracker.counters.too_old == 1
    assert tracker.prune(5.0) == ["post", "walker"]  # silent for > timeout: gone


def test_duplicate_identities_become_separate_tracks_and_stay_apart():
    tracker = ObstacleTracker()
    for k in range(10):
        t = 0.1 * k
        tracker.update([ObstacleObservation("ns/1", 10.0, 0.0, 0.5, t),
                        ObstacleObservation("ns/1", 0.0, 6.0, 0.5, t)], t)
    positions = sorted((round(float(tr.s[0]), 1), round(float(tr.s[1]), 1))
                       for tr in tracker.tracks.values())
    assert positions == [(0.0, 6.0), (10.0, 0.0)]  # not one estimate between them
    assert tracker.counters.duplicates == 10
    # A repeat of the same observation is not a duplicate; DELETE removes the twins too.
    tracker.update([ObstacleObservation("ns/1", 10.0, 0.0, 0.5, 1.0)] * 2, 1.0)
    assert tracker.counters.duplicates == 10
    tracker.remove("ns/1")
    assert not tracker.tracks


def test_track_capacity_keeps_the_nearest():
    tracker = ObstacleTracker(TrackerConfig(max_tracks=5))
    obs = [ObstacleObservation(f"p{i}", float(i), 0.0, 0.1, 0.0) for i in range(20)]
    tracker.update(obs, 0.0, origin=(0.0, 0.0))
    assert sorted(tracker.tracks) == ["p0", "p1", "p2", "p3", "p4"]
    assert tracker.counters.over_capacity == 15


def turning_walker(tracker, seed=0, turn_at=2.0, seconds=3.5, rate=10.0, noise=0.03):
    """Feed a walker going +x at 1 m/s that turns to +y at 1.5 m/s; return (t, true pos)."""
    rng = np.random.default_rng(seed)
    t, pos = 0.0, np.array([0.0, 0.0])
    while t <= seconds + 1e-9:
        z = pos + rng.normal(0.0, noise, 2)
        tracker.update([ObstacleObservation("w", float(z[0]), float(z[1]), 0.3, t)], t)
        velocity = np.array([1.0, 0.0]) if t < turn_at else np.array([0.0, 1.5])
        pos = pos + velocity / rate
        t += 1.0 / rate
    return t - 1.0 / rate, pos - velocity / rate


@pytest.mark.parametrize("seed", range(5))
def test_a_turn_is_a_maneuver_and_the_prediction_catches_up(seed):
    config = TrackerConfig(position_noise=0.03)
    detecting = ObstacleTracker(config)
    t_end, true_pos = turning_walker(detecting, seed, seconds=2.4)
    blind = ObstacleTracker(TrackerConfig(position_noise=0.03, maneuver_gate=1000.0))
    turning_walker(blind, seed, seconds=2.4)
    assert detecting.counters.maneuvers >= 1 and blind.counters.maneuvers == 0
    # 0.4 s after the turn, predict 1 s ahead: the walker will be 1.5 m further up.
    future = true_pos + np.array([0.0, 1.5])
    errors = []
    for tracker in (detecting, blind):
        ob = tracker.predict(t_end + 1.0, inflate=False)[0]
        errors.append(math.hypot(ob.x - future[0], ob.y - future[1]))
    assert errors[0] < 0.35 and errors[0] < errors[1], errors


@pytest.mark.parametrize("seed", range(3))
def test_a_steady_walker_is_not_a_maneuver(seed):
    tracker = ObstacleTracker(TrackerConfig(position_noise=0.05))
    feed(tracker, (1.2, -0.4), 0.05, seconds=20.0, seed=seed)
    assert tracker.counters.maneuvers <= 1  # 200 updates at a 0.1 % false-alarm rate


def test_reach_limits_follow_the_class_of_the_identity_and_a_bad_table_names_the_field():
    cfg = TrackerConfig(reach_accel=1.0, reach_speed=2.0,
                        classes="forklifts=2.5/5.0, people=1.5/1.8")
    tracker = ObstacleTracker(cfg)
    for ident in ("forklifts/3", "people:7", "scan:4", "carts/1"):
        rng = np.random.default_rng(0)
        for k in range(51):
            t = k / 10.0
            tracker.update([ObstacleObservation(ident, 1.0 * t + rng.normal(0, 0.01), 0.0, 0.4,
                                                t)], t)
    rows = {o.ident: o for o in tracker.predict(5.0)}
    assert rows["forklifts/3"].accel == pytest.approx(2.5, rel=0.05)
    assert rows["forklifts/3"].reach_rate == pytest.approx(5.0 + 1.0, abs=0.1)
    assert rows["people:7"].accel == pytest.approx(1.5, rel=0.05)
    assert rows["people:7"].reach_rate == pytest.approx(1.8 + 1.0, abs=0.1)
    for other in ("scan:4", "carts/1"):  # not in the table: the default class
        assert rows[other].accel == pytest.approx(1.0, rel=0.05)
        assert rows[other].reach_rate == pytest.approx(2.0 + 1.0, abs=0.1)
    for bad in ("people=1.5", "people", "=1/2", "people=a/2", "people=-1/2"):
        with pytest.raises(ValueError, match="tracker.classes"):
            TrackerConfig(classes=bad)


def test_a_walker_who_stops_keeps_a_reachable_set_and_a_post_does_not():
    # The typical case: a person pauses, then sets off sideways. Classified static by
    # speed, a paused walker lost its inflation: a vehicle passing 0.7 m away had no margin
    # for the set-off (crowd seed 173: contact at 0.3 m/s).
    cfg = TrackerConfig(reach_accel=1.0, reach_speed=2.0, pause_memory=10.0)
    tracker = ObstacleTracker(cfg)
    post = ObstacleTracker(cfg)
    rng = np.random.default_rng(3)
    for k in range(81):
        t = k / 10.0
        x = min(t, 3.0)  # walks at 1 m/s for 3 s, then stands for 5 s
        tracker.update([ObstacleObservation("p", x + rng.normal(0, 0.01), 0.0, 0.3, t)], t)
        post.update([ObstacleObservation("q", 2.0 + rng.normal(0, 0.01), 1.0, 0.3, t)], t)
    paused = tracker.predict(8.0)[0]
    assert math.hypot(paused.vx, paused.vy) < cfg.static_speed  # standing
    assert paused.moving and paused.accel == pytest.approx(1.0, rel=0.05)
    assert paused.radius_at(1.0)[0] - paused.radius >= 0.45  # it can be 0.5 m off in 1 s
    still = post.predict(8.0)[0]
    assert not still.moving and still.accel == 0.0 and still.growth == 0.0
    # Raw observations: the paused walker is a mover (the monitor leaves movers to the plan).
    assert tracker.raw()[0].moving and not post.raw()[0].moving
    # After pause_memory of standing it is structure again.
    for k in range(81, 200):
        t = k / 10.0
        tracker.update([ObstacleObservation("p", 3.0 + rng.normal(0, 0.01), 0.0, 0.3, t)], t)
    assert not tracker.predict(20.0)[0].moving


def test_a_standing_mover_gets_a_reachable_set_for_the_stop_guard_and_a_post_does_not():
    cfg = TrackerConfig(reach_accel=1.0, reach_speed=2.0, onset_speed=1.2)
    tracker = ObstacleTracker(cfg)
    rng = np.random.default_rng(5)
    for k in range(61):
        t = k / 10.0
        x = min(t, 2.0)  # walks at 1 m/s for 2 s, then stands for 4 s
        tracker.update([ObstacleObservation("p", x + rng.normal(0, 0.01), 0.0, 0.3, t),
                        ObstacleObservation("q", 4.0 + rng.normal(0, 0.01), 1.0, 0.3, t)], t)
    # Both stand, so the planning prediction holds both still ...
    assert all(not o.moving and o.growth == 0.0 for o in tracker.predict(6.0))
    # ... but only the one seen walking can set off: the guard's set for it, from its last
    # observation, grows at onset_speed and then accelerates at the class's acceleration.
    (person,) = tracker.standing_movers(6.0)
    assert person.ident == "p" and person.x == pytest.approx(2.0, abs=0.05)
    assert person.growth == pytest.approx(1.2) and person.accel == pytest.approx(1.0)
    grown = person.radius_at(np.array([0.5]))[0] - person.radius
    assert grown == pytest.approx(inflation(np.array([0.5]), 1.2, 1.0, 1.0, 0.8)[0], rel=1e-6)
    assert 0.55 < grown < 0.725  # 1.2 * 0.5 + 0.5 * 0.25, saturating towards max_inflation
    # A stale description is shifted to the time asked for.
    later = tracker.standing_movers(6.4)[0]
    assert later.radius > person.radius + 0.3


def test_a_post_whose_estimate_once_looked_like_motion_is_not_a_standing_mover():
    # Three glitched observations 0.35 m off make the filter see motion for a moment (it
    # was a standing mover by speed alone), but the post was never observed 0.5 m away.
    tracker = ObstacleTracker(TrackerConfig(position_noise=0.05))
    rng = np.random.default_rng(2)
    for k in range(80):
        t = k / 10.0
        jump = 0.35 if k in (30, 31, 32) else 0.0
        tracker.update([ObstacleObservation("q", 2.0 + jump + rng.normal(0, 0.05),
                                            1.0 + rng.normal(0, 0.05), 0.3, t)], t)
    track = tracker.tracks["q"]
    assert math.isfinite(track.moved_at) and not track.travelled
    assert tracker.standing_movers(8.0) == []


def _undetected_start_speeds(cfg, trials, seed, first_sight=math.inf, walked=False):
    """
    Speed a start at 1-3 m/s^2 reaches before the tracker stops holding it static.

    The vehicle stands 10 m away: with ``first_sight`` below that, the track is held static
    from its first observation. With ``walked`` the person first walks 2 m at 1 m/s, then
    stands for 3 s (a standing mover, what the stop guard is for); otherwise they stand from
    the first observation.
    """
    rng = np.random.default_rng(seed)
    speeds = []
    for _ in range(trials):
        accel, heading = rng.uniform(1.0, 3.0), rng.uniform(0.0, 2.0 * math.pi)
        tracker = ObstacleTracker(cfg)
        tracker.auto_first_sight = first_sight
        t_on = (5.0 if walked else 3.0) + rng.uniform(0.0, 0.1)
        for k in range(80):
            t = k / 10.0
            s = max(t - t_on, 0.0)
            d = 0.5 * accel * s * s
            back = max(2.0 - t, 0.0) if walked else 0.0  # walking in along -x until t = 2 s
            zx = back + d * math.cos(heading) + rng.normal(0, cfg.position_noise)
            zy = d * math.sin(heading) + rng.normal(0, cfg.position_noise)
            tracker.update([ObstacleObservation("p", zx, zy, 0.3, t)], t, origin=(10.0, 0.0))
            track = tracker.tracks["p"]
            if t >= t_on and not track.static(cfg):
                speeds.append(accel * s)
                break
        else:
            speeds.append(math.inf)
    return np.array(speeds)


def test_onset_speed_covers_the_starts_the_tracker_does_not_yet_see():
    # The default is a measured figure: the 95th percentile of the speed a start reaches while
    # the track is still held static, at the default position noise (5 cm) and 10 Hz.
    # The stop guard's standing movers walked before they stood (p95 1.24 m/s; 1.24 too for
    # people standing from their first observation, the other test).
    cfg = TrackerConfig()
    speeds = _undetected_start_speeds(cfg, 200, seed=11, walked=True)
    assert np.isfinite(speeds).all()  # every start is seen within 3 s
    p95 = float(np.percentile(speeds, 95))
    assert 0.6 < p95 <= cfg.onset_speed, p95


def test_a_person_held_static_since_first_sight_is_released_as_soon_as_a_start_shows():
    # Held static from its first observation (seen beyond the first-sight range), a person
    # standing since then who sets off is seen no later than one first seen near. Both leave
    # the static class only above 1.4 x static_speed (the hysteresis that keeps posts from
    # flickering), which costs ~0.2 m/s of unseen start (p95 1.24 m/s; 1.06 without it).
    cfg = TrackerConfig()
    near = _undetected_start_speeds(cfg, 200, seed=11)
    held = _undetected_start_speeds(cfg, 200, seed=11, first_sight=5.0)
    assert np.isfinite(held).all()
    assert float(np.percentile(held, 95)) <= float(np.percentile(near, 95)) + 0.02
    assert float(np.percentile(near, 95)) < 1.3


def _post_field_moving_fraction(first_sight, seed=4, posts=60, seconds=6.0):
    """Fraction of (post, update) predictions that are movers, for noisy posts 5-10 m away."""
    rng = np.random.default_rng(seed)
    cfg = TrackerConfig(position_noise=0.05)
    tracker = ObstacleTracker(cfg)
    tracker.auto_first_sight = first_sight
    centres = rng.uniform(5.0, 10.0, posts) * np.exp(1j * rng.uniform(0, 2 * np.pi, posts))
    moving = total = 0
    for k in range(int(seconds * 10)):
        t = k / 10.0
        noise = rng.normal(0.0, 0.05, (posts, 2))
        tracker.update([ObstacleObservation(f"post{i}", c.real + dx, c.imag + dy, 0.1, t)
                        for i, (c, (dx, dy)) in enumerate(zip(centres, noise))], t,
                       origin=(0.0, 0.0))
        pred = tracker.predict(t)
        moving += sum(o.moving or o.growth > 0 for o in pred)
        total += len(pred)
    return moving / total, tracker.counters.released


def test_posts_coming_into_view_are_structure_not_movers_of_unknown_velocity():
    # Seen from beyond the first-sight range, noisy posts are static from their first
    # observation, and noise alone seldom releases one (chi-square gate at 99.9 %); without
    # the range every new post is an inflated mover for its first second, and noise makes
    # some flicker after it.
    held, released = _post_field_moving_fraction(first_sight=4.0)
    plain, _ = _post_field_moving_fraction(first_sight=math.inf)
    assert held < 0.01, held
    assert plain > 0.15, plain
    assert released <= 3


def test_a_walker_first_seen_far_is_released_within_a_few_observations_and_replanned():
    cfg = TrackerConfig(position_noise=0.05)
    tracker = ObstacleTracker(cfg)
    tracker.auto_first_sight = 5.0
    rng = np.random.default_rng(3)
    released_at = None
    for k in range(20):
        t = k / 10.0
        x = 9.0 - 1.3 * t + rng.normal(0, 0.05)
        tracker.update([ObstacleObservation("w", x, 1.0 + rng.normal(0, 0.05), 0.3, t)], t,
                       origin=(0.0, 0.0))
        if k == 0:
            held = tracker.predict(t)[0]  # far away and just seen: structure
            assert not held.moving and held.growth == 0.0
        if released_at is None and not tracker.tracks["w"].static(cfg):
            released_at = t
            assert "w" in tracker.maneuvered  # the planner replans at once
    assert released_at is not None and released_at <= 0.4, released_at
    assert tracker.counters.released == 1
    assert tracker.predict(2.0)[0].moving


def test_a_track_first_seen_near_is_a_mover_until_static_age():
    tracker = ObstacleTracker(TrackerConfig())
    tracker.auto_first_sight = 5.0
    tracker.update([ObstacleObservation("n", 3.0, 0.0, 0.2, 0.0)], 0.0, origin=(0.0, 0.0))
    assert tracker.predict(0.0)[0].growth > 0.0  # velocity unknown: an inflated mover
    tracker.config = TrackerConfig(first_sight_range=2.0)  # an explicit range wins
    assert tracker.first_sight == 2.0


@pytest.mark.parametrize("seed", range(3))
def test_the_monitor_sees_a_post_where_it_stands_with_its_uncertainty(seed):
    # With 5 cm sensor noise, one observation of a post is often more than a margin off: the
    # monitor took the last observation, and its 2 cm margin meant nothing (random_15 at
    # slowdown 4: the post seen 13 cm off, contact). What it sees now never shows more
    # clearance than there is, from whichever side the vehicle comes, in 95 % of updates.
    tracker = ObstacleTracker(TrackerConfig())
    rng = np.random.default_rng(seed)
    true = np.array([3.0, 1.0])
    safe_seen, safe_last, total = 0, 0, 0
    for k in range(150):
        t = k / 10.0
        z = true + rng.normal(0.0, 0.05, 2)
        tracker.update([ObstacleObservation("post", z[0], z[1], 0.3, t)], t)
        if t < 3.0:
            continue  # classified static after static_age
        (seen,) = tracker.raw()
        assert not seen.moving
        bearing = rng.uniform(0.0, 2.0 * math.pi)
        probe = true + 1.0 * np.array([math.cos(bearing), math.sin(bearing)])
        gap = 1.0 - 0.3  # the true clearance of the probe point
        safe_seen += math.hypot(*(probe - [seen.x, seen.y])) - seen.radius <= gap + 1e-3
        safe_last += math.hypot(*(probe - z)) - 0.3 <= gap + 1e-3
        total += 1
    assert safe_seen >= 0.95 * total and safe_last < 0.7 * total
    assert 0.3 < seen.radius < 0.3 + 0.08  # grown by two standard deviations, no more
