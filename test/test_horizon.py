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
"""The horizon policy's route cache (planning/horizon.py)."""

import numpy as np
import pytest
from ugv_ps_planner.core.datatypes import Goal, Workspace
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.obstacles.circle import CircleObstacle
from ugv_ps_planner.planning.horizon import HorizonPolicy
from ugv_ps_planner.planning.route import GridRouter, segment_clear

CLEARANCE = 0.6


@pytest.mark.parametrize("seed", range(4))
def test_a_cached_route_is_not_kept_through_a_post_the_vehicle_went_round(seed):
    # The route goes round a post on one side; the vehicle went round on the other (the NLP
    # chose so). Joined to the nearest leg, the cached route would lead through the post: it
    # must be searched again, and every leg of what is returned must miss the post.
    rng = np.random.default_rng(seed)
    post = CircleObstacle(5.0, rng.uniform(-0.3, 0.3), rng.uniform(0.4, 0.8), ident="post")
    policy = HorizonPolicy(VehicleParams(), GridRouter(Workspace(-5, 15, -8, 8), 0.25, CLEARANCE))
    goal = Goal(10.0, 0.0, 0.0)
    first = policy.route(np.array([0.0, 0.0]), goal, [post])
    side = np.sign(np.mean(first.points[:, 1]))
    vehicle = np.array([5.0, post.y - side * (post.radius + 1.2)])
    # The static map changes a little (a far new return), so the cache is looked at again.
    far = CircleObstacle(-4.0, 7.0, 0.1, ident="far")
    route = policy.route(vehicle, goal, [post, far])
    pts = route.points
    np.testing.assert_allclose(pts[0], vehicle)
    for p, q in zip(pts[:-1], pts[1:]):
        assert segment_clear(p, q, [post], 0.5 * CLEARANCE), (p, q)
