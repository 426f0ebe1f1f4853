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


def _posts(count, moving=0):
    out = [CircleObstacle(2.0 + k, 1.0, 0.1, ident=f"p{k}") for k in range(count)]
    out += [CircleObstacle(2.0 + k, -1.0, 0.2, 0.5, 0.0, ident=f"m{k}") for k in range(moving)]
    return out


def test_the_static_structure_goes_into_a_corridor_only_when_the_slots_cannot_hold_it():
    from dataclasses import replace

    from ugv_ps_planner.obstacles.points import PointSetObstacle
    from ugv_ps_planner.planning.config import PlannerConfig

    policy = HorizonPolicy(VehicleParams(), GridRouter(Workspace(-5, 15, -8, 8), 0.25, CLEARANCE))
    cfg = PlannerConfig()
    assert cfg.problem.corridor_planes == 8 and cfg.problem.slots == 8
    assert not policy.wants_corridor(cfg, _posts(5, moving=3))  # 8 fit 8 slots: all exact
    assert policy.wants_corridor(cfg, _posts(6, moving=3))  # 9 do not
    assert not policy.wants_corridor(cfg, _posts(0, moving=12))  # movers only: nothing static
    scan = PointSetObstacle(np.array([[3.0, 0.5], [3.0, 0.6]]), 0.05, "scan")
    assert policy.wants_corridor(cfg, [scan])  # point sets have no slots
    off = replace(cfg, problem=replace(cfg.problem, corridor_planes=0))
    assert not policy.wants_corridor(off, _posts(30))
    # Once a corridor is in use, it stays while more than half the slots would be full.
    goal = Goal(12.0, -0.5, 0.0)
    x0 = np.array([0.0, -0.5, 0.0, 0.0, 0.0])
    statics = _posts(12)
    route = policy.route(x0, goal, statics, None)
    assert policy.corridor(cfg, x0, goal, route, statics, 5.0) is not None
    assert policy.wants_corridor(cfg, _posts(5))
    assert not policy.wants_corridor(cfg, _posts(4))
    policy.forget_corridor()
    assert not policy.wants_corridor(cfg, _posts(5))


def _wall_with_gap(centre, half_gap, x=5.0, radius=0.3, reach=6.5):
    """Touching posts across ``x`` from ``-reach`` to ``reach``, with one gap round ``centre``."""
    posts = []
    for side in (1.0, -1.0):
        y = centre + side * (half_gap + radius)
        while abs(y) <= reach:
            posts.append(CircleObstacle(x, y, radius, ident=f"w{len(posts)}"))
            y += side * 2.0 * radius
    return posts


@pytest.mark.parametrize("seed", range(6))
def test_the_route_takes_a_gap_the_nlp_can_pass_though_it_is_tighter_than_the_router_room(seed):
    # The gap is wider than the NLP's pad (radius + margin) by a few centimetres, narrower than
    # the router's clearance (the pad plus ROUTER_EXTRA), and off the grid lines. The route must
    # go through it, not round the wall (three times as long): the corridor follows the route,
    # so a detour forces every solve away from the plan the vehicle is on.
    from ugv_ps_planner.planning.horizon import ROUTER_EXTRA

    rng = np.random.default_rng(seed)
    pad = CLEARANCE - ROUTER_EXTRA
    centre = rng.uniform(-1.0, 1.0)
    wall = _wall_with_gap(centre, pad + rng.uniform(0.04, 0.08))
    policy = HorizonPolicy(VehicleParams(), GridRouter(Workspace(-5, 15, -8, 8), 0.5, CLEARANCE))
    start, goal = np.array([0.0, centre]), Goal(10.0, centre, 0.0)
    route = policy.route(start, goal, wall)
    assert route is not None
    assert route.length < 1.1 * 10.0, route.points
    for p, q in zip(route.points[:-1], route.points[1:]):
        assert segment_clear(p, q, wall, pad), (p, q)
    # Kept while the map does not change (no search per cycle), and still through the gap.
    again = policy.route(start + np.array([0.5, 0.0]), goal, wall)
    assert again.length < 1.1 * 9.5


def test_a_roomy_way_round_is_kept_when_the_tight_gap_saves_little():
    # A short wall (to about +-1.3 m) with a tight gap in its middle: going round an end keeps
    # the router's room and is less than 10 % longer than squeezing through the gap.
    from ugv_ps_planner.planning.horizon import ROUTER_EXTRA

    wall = _wall_with_gap(0.0, CLEARANCE - ROUTER_EXTRA + 0.05, reach=1.3)
    policy = HorizonPolicy(VehicleParams(), GridRouter(Workspace(-5, 15, -8, 8), 0.25, CLEARANCE))
    route = policy.route(np.array([0.0, 0.0]), Goal(10.0, 0.0, 0.0), wall)
    assert route is not None
    assert 10.3 < route.length < 11.0, route.points
    for p, q in zip(route.points[:-1], route.points[1:]):
        assert segment_clear(p, q, wall, CLEARANCE - 1e-6), (p, q)


def test_a_real_detour_costs_the_tight_search_a_bounded_grid_inside_the_worth_it_ellipse(
    monkeypatch,
):
    # A long wall with its only door far off the line: the tight search finds nothing better,
    # so the roomy route is kept; the tight search must stay within TIGHT_MAX_CELLS cells and
    # the ellipse box (a grid of the whole workspace at the finest size would take ~0.5 s).
    from ugv_ps_planner.planning import horizon
    from ugv_ps_planner.planning.horizon import ROUTE_DETOUR, TIGHT_MAX_CELLS

    wall = [CircleObstacle(20.0, y, 0.3, ident=f"c{k}")
            for k, y in enumerate(np.arange(-20.0, 14.0, 0.6))]
    searched = []
    original = GridRouter.route

    def spy(self, start, goal, obstacles):
        searched.append((self.clearance, self.nx * self.ny, self.workspace))
        return original(self, start, goal, obstacles)

    monkeypatch.setattr(GridRouter, "route", spy)
    policy = horizon.HorizonPolicy(
        VehicleParams(), GridRouter(Workspace(-2, 42, -22, 22), 0.5, CLEARANCE))
    route = policy.route(np.array([0.0, 0.0]), Goal(40.0, 0.0, 0.0), wall)
    assert route.length > ROUTE_DETOUR * 40.0
    for p, q in zip(route.points[:-1], route.points[1:]):
        assert segment_clear(p, q, wall, CLEARANCE - 1e-6)
    tight = [s for s in searched if s[0] < CLEARANCE]
    assert tight, "the detour must trigger a tight search"
    assert max(cells for _, cells, _ in tight) <= TIGHT_MAX_CELLS
    for _, _, box in tight:
        assert box.y_max - box.y_min < 0.6 * 44.0  # the ellipse, not the whole workspace


@pytest.mark.parametrize("seed", range(4))
def test_every_path_no_longer_than_the_length_lies_in_the_ellipse_box(seed):
    from ugv_ps_planner.planning.horizon import ellipse_box

    rng = np.random.default_rng(seed)
    a, b = rng.uniform(-5, 5, 2), rng.uniform(-5, 5, 2)
    length = np.hypot(*(b - a)) * rng.uniform(1.0, 2.0)
    box = ellipse_box(a, b, length, Workspace(-100, 100, -100, 100), 0.0)
    pts = rng.uniform(-20, 20, (20000, 2))
    inside = np.hypot(*(pts - a).T) + np.hypot(*(pts - b).T) <= length
    assert inside.any()
    p = pts[inside]
    assert np.all((p[:, 0] >= box.x_min - 1e-9) & (p[:, 0] <= box.x_max + 1e-9))
    assert np.all((p[:, 1] >= box.y_min - 1e-9) & (p[:, 1] <= box.y_max + 1e-9))
    # And it is tight: some admissible points come near each side.
    assert p[:, 0].min() - box.x_min < 0.5 and box.x_max - p[:, 0].max() < 0.5


def test_a_fine_cell_size_learnt_in_a_small_box_does_not_blow_the_bound_of_a_larger_one(
    monkeypatch,
):
    from ugv_ps_planner.planning import horizon
    from ugv_ps_planner.planning.horizon import TIGHT_MAX_CELLS

    policy = horizon.HorizonPolicy(
        VehicleParams(), GridRouter(Workspace(-2, 42, -22, 22), 0.5, CLEARANCE))
    tight = CLEARANCE - horizon.ROUTER_EXTRA + horizon.TIGHT_ROOM
    policy._fine_cells[tight] = 0.125  # learnt earlier, in a small box
    sizes = []
    original = GridRouter.route

    def spy(self, start, goal, obstacles):
        sizes.append(self.nx * self.ny)
        return original(self, start, goal, obstacles)

    monkeypatch.setattr(GridRouter, "route", spy)
    wall = [CircleObstacle(20.0, y, 0.3, ident=f"c{k}")
            for k, y in enumerate(np.arange(-20.0, 14.0, 0.6))]
    policy._refined(tight, np.array([0.0, 0.0]), Goal(40.0, 0.0, 0.0), wall, 44.0,
                    TIGHT_MAX_CELLS, Workspace(-2, 42, -22, 22))
    assert max(sizes) <= TIGHT_MAX_CELLS
