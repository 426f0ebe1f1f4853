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

"""Reactive crowds: social-force agents that avoid each other and the vehicle, with scripts."""

import math

import numpy as np
from ugv_ps_planner.sim.crowd import Agent, Crowd
from ugv_ps_planner.sim.scenario import parse_scenario
from ugv_ps_planner.sim.simulate import simulate


def run(crowd, seconds, vehicle=None, dt=0.01):
    track = []
    for _ in range(int(seconds / dt)):
        crowd.advance(dt, vehicle)
        track.append(crowd.pos.copy())
    return np.array(track)


def test_two_agents_walking_head_on_pass_each_other():
    crowd = Crowd([Agent([(0.0, 0.0), (10.0, 0.05)]), Agent([(10.0, 0.0), (0.0, -0.05)])])
    track = run(crowd, 8.0)
    gaps = np.hypot(*(track[:, 0] - track[:, 1]).T) - 0.6
    assert gaps.min() > -0.05
    assert (track[:, 0, 0] - track[:, 1, 0] > 2.0).any()  # they got past each other


def test_an_attentive_agent_keeps_off_a_parked_vehicle_an_inattentive_one_does_not():
    parked = np.array([5.0, 0.0])
    for attentive, expect_contact in ((True, False), (False, True)):
        crowd = Crowd([Agent([(0.0, 0.0), (10.0, 0.0)], attentive=attentive)],
                      vehicle_radius=0.4)
        track = run(crowd, 8.0, parked)
        gap = np.hypot(*(track[:, 0] - parked).T).min() - 0.7
        assert (gap < 0.0) == expect_contact, (attentive, gap)


def test_a_pause_stops_the_agent_and_a_turn_back_reverses_it():
    crowd = Crowd([Agent([(0.0, 0.0), (3.0, 0.0), (3.0, 5.0)], speed=1.0, pause=1.5)])
    track = run(crowd, 7.0)
    speed = np.hypot(*np.diff(track[:, 0], axis=0).T) / 0.01
    assert (speed < 0.05).sum() * 0.01 > 1.0  # stood about pause seconds at (3, 0)
    assert track[-1, 0, 1] > 1.0  # then set off sideways
    back = Crowd([Agent([(0.0, 0.0), (10.0, 0.0)], speed=1.0, turn_back_at=3.0)])
    path = run(back, 7.0)
    assert path[:, 0, 0].max() > 2.5 and path[-1, 0, 0] < path[:, 0, 0].max() - 1.5


def test_the_crowd_is_deterministic():
    def make():
        return Crowd([Agent([(0.0, i), (8.0, -i)], pause=0.5) for i in range(6)])
    assert np.array_equal(run(make(), 3.0), run(make(), 3.0))


CROSSING = {
    "name": "crowd_crossing",
    "start": {"x": 0.0, "y": 0.0, "yaw": 0.0},
    "goal": {"x": 14.0, "y": 0.0, "yaw": 0.0},
    "obstacles": [],
    "sensing_range": 10.0,
    "time_limit": 40.0,
    "planner": {"timing": "iterations", "yaw_tolerance": math.inf},
}


def test_the_planner_crosses_a_reacting_crowd_without_contact_while_moving():
    agents = [Agent([(7.0, -5.0), (7.0, 5.0)], speed=1.0, pause=1.0),
              Agent([(10.0, 4.0), (4.0, -4.0)], speed=1.2, turn_back_at=6.0),
              Agent([(3.0, 3.0), (12.0, 3.0)], speed=0.8)]
    result = simulate(parse_scenario(CROSSING, "crowd.yaml"), crowd=Crowd(agents, 0.42))
    m = result.metrics
    assert m["reached"], m
    assert m["collisions_moving"] == 0
