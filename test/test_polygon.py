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

"""Convex polygons: outline checks, exact geometry, the NLP slot, a solve, scenarios, a run."""

import math
from pathlib import Path

import casadi as ca
import numpy as np
import pytest
from shapely.geometry import Point, Polygon
from ugv_ps_planner.core.datatypes import Goal, Workspace
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.obstacles.polygon import (
    convex_outline,
    MAX_EDGES,
    POLYGON_SLOTS,
    PolygonObstacle,
    SHARPNESS,
)
from ugv_ps_planner.obstacles.queries import surface_clearance
from ugv_ps_planner.planning.problem import UGVProblemConfig, UGVTrajectoryOptimizer
from ugv_ps_planner.sim.plotting import plot_run
from ugv_ps_planner.sim.scenario import load_scenario, parse_scenario, ScenarioError
from ugv_ps_planner.sim.simulate import simulate
import yaml

ROOT = Path(__file__).resolve().parents[1]
#: Conservativeness of the smoothed max of the slot constraint, m.
SMOOTHING = math.log(MAX_EDGES) / SHARPNESS
BOX = PolygonObstacle(((0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (0.0, 2.0)), "box")
TRIANGLE = PolygonObstacle(((0.0, 0.0), (0.0, 3.0), (4.0, 0.0)), "tri")


def signed_area(vertices):
    v = np.asarray(vertices)
    return 0.5 * float(np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1]))


@pytest.mark.parametrize(
    "points, needle",
    [
        ([(0, 0), (2, 0), (2, 2), (1, 0.5), (0, 2)], "must be convex"),
        ([(0, 0), (2, 2), (2, 0), (0, 2)], "not a simple polygon of positive area"),
        ([(0, 0), (1, 1), (2, 2)], "not a simple polygon of positive area"),
        ([(0, 0), (1, 0)], "needs at least 3 (distinct )?\\[x, y\\] vertices"),
        ([(0, 0, 0), (1, 0, 0), (0, 1, 0)], "needs at least 3 (distinct )?\\[x, y\\] vertices"),
        ([(0, 0), (1, 0), (math.nan, 1)], "vertices must be finite"),
    ],
)
def test_convex_outline_rejects_bad_outlines_naming_the_field(points, needle):
    with pytest.raises(ValueError, match=r"^obstacles\[3\]\.polygon: (" + needle + ")"):
        convex_outline(points, "obstacles[3].polygon")
    with pytest.raises(ValueError, match=r"^polygon wall: "):
        PolygonObstacle(tuple(points), "wall")


def test_a_closed_outline_of_two_points_is_rejected_naming_the_field():
    # The closing repeat is dropped first: two distinct points are left.
    with pytest.raises(ValueError, match=r"^obstacles\[3\]\.polygon: needs at least 3"):
        convex_outline([(0, 0), (1, 0), (0, 0)], "obstacles[3].polygon")


def test_convex_outline_normalises_orientation_closing_point_and_collinear_vertices():
    clockwise = [(0, 0), (0, 1), (1, 1), (1, 0), (0, 0)]
    ring = convex_outline(clockwise)
    assert ring.shape == (4, 2)
    assert signed_area(ring) == pytest.approx(1.0)
    assert {tuple(p) for p in ring} == {(0, 0), (1, 0), (1, 1), (0, 1)}
    ring = convex_outline([(0, 0), (1, 0), (2, 0), (2, 1), (0, 1)])
    assert {tuple(p) for p in ring} == {(0, 0), (2, 0), (2, 1), (0, 1)}
    assert signed_area(TRIANGLE.vertices) == pytest.approx(6.0)
    assert signed_area(PolygonObstacle(tuple(clockwise[::-1])).vertices) == pytest.approx(1.0)


def test_signed_clearance_matches_a_hand_computation():
    points = np.array([[1, 1], [3.5, 1.2], [6, 5], [5, 1], [2, -1], [4, 2], [2, 1]])
    expected = [-1.0, -0.5, math.hypot(2, 3), 1.0, 1.0, 0.0, -1.0]
    np.testing.assert_allclose(BOX.clearance(points, np.zeros(len(points))), expected,
                               atol=1e-12)
    # Triangle (0,0), (4,0), (0,3): the hypotenuse is 3x + 4y = 12.
    points = np.array([[2, 2], [1, 1], [0.5, 0.5], [-1, -1], [6, 0]])
    expected = [(6 + 8 - 12) / 5, -1.0, -0.5, math.sqrt(2), 2.0]
    np.testing.assert_allclose(TRIANGLE.clearance(points, np.zeros(5)), expected, atol=1e-12)
    # Static: the time does not matter, nor does inflation.
    np.testing.assert_allclose(TRIANGLE.clearance(points, np.full(5, 9.0), inflated=True),
                               expected, atol=1e-12)
    # The vectorised query subtracts the vehicle radius.
    np.testing.assert_allclose(surface_clearance(points, np.zeros(5), [TRIANGLE], 0.4)[:, 0],
                               np.array(expected) - 0.4, atol=1e-12)


def test_contains_with_pad():
    assert BOX.contains(2.0, 1.0)
    assert not BOX.contains(4.3, 1.0)
    assert BOX.contains(4.3, 1.0, pad=0.5) and not BOX.contains(4.3, 1.0, pad=0.2)
    # Round corners: 0.495 m from the corner is inside a 0.5 m pad, 0.566 m is not.
    assert BOX.contains(4.35, 2.35, pad=0.5) and not BOX.contains(4.4, 2.4, pad=0.5)
    assert not BOX.moving and BOX.shifted(5.0) is BOX


def test_segment_distance():
    assert BOX.segment_distance(np.array([-1.0, 5.0]), np.array([5.0, 5.0])) == pytest.approx(3.0)
    assert BOX.segment_distance(np.array([-1.0, 1.0]), np.array([5.0, 1.0])) == 0.0
    assert BOX.segment_distance(np.array([6.0, 4.0]), np.array([7.0, 5.0])) == pytest.approx(
        math.hypot(2, 2))
    # Inside counts as crossing.
    assert BOX.segment_distance(np.array([1.0, 1.0]), np.array([1.5, 1.0])) == 0.0
    assert TRIANGLE.segment_distance(np.array([2.0, 2.0]), np.array([2.0, 2.0])) == pytest.approx(
        0.4)


def test_occupancy_grid_covers_the_padded_polygon():
    gx, gy = np.meshgrid(np.arange(-1.0, 6.01, 0.25), np.arange(-1.0, 4.01, 0.25), indexing="ij")
    points = np.column_stack([gx.ravel(), gy.ravel()])
    clearance = BOX.clearance(points, np.zeros(len(points))).reshape(gx.shape)
    bare = BOX.occupancy(gx, gy, 0.0)
    inside = clearance < 0
    np.testing.assert_array_equal(bare, inside)
    assert bare.sum() == 15 * 7  # strictly inside [0, 4] x [0, 2] on a 0.25 m grid
    padded = BOX.occupancy(gx, gy, 0.5)
    # Every point nearer than the pad is occupied, and none beyond pad * sqrt(2) (mitre corners).
    assert np.all(padded[clearance < 0.5 - 1e-9])
    assert not np.any(padded[clearance > 0.5 * math.sqrt(2) + 1e-9])
    assert padded.sum() > bare.sum()


def test_bounding_circle_contains_every_vertex():
    rng = np.random.default_rng(4)
    for k in range(20):
        points = rng.uniform(-5, 5, size=(12, 2)) * rng.uniform(0.2, 3.0, size=2)
        hull = np.asarray(Polygon(points).convex_hull.exterior.coords)[:-1]
        poly = PolygonObstacle(tuple(map(tuple, hull)), f"p{k}")
        circle = poly.bounding_circle()
        dist = np.hypot(*(np.array(poly.vertices) - [circle.x, circle.y]).T)
        assert np.all(dist <= circle.radius + 1e-9)
        assert dist.max() == pytest.approx(circle.radius)
        assert poly.shape.centroid.distance(Point(circle.x, circle.y)) < 1e-9


def slot_gap_function():
    x, y, t = ca.SX.sym("x"), ca.SX.sym("y"), ca.SX.sym("t")
    p = ca.SX.sym("p", POLYGON_SLOTS.size)
    gap, active = POLYGON_SLOTS.gap(x, y, t, p)
    return ca.Function("gap", [x, y, t, p], [gap, active])


@pytest.mark.parametrize("polygon", [BOX, TRIANGLE,
                                     PolygonObstacle.rectangle(3.0, -2.0, 5.0, 1.0, 0.7)])
def test_slot_gap_is_conservative_and_tight_at_edge_midpoints(polygon):
    f = slot_gap_function()
    pad = 0.6
    p = POLYGON_SLOTS.pack(polygon, pad)
    assert p.shape == (POLYGON_SLOTS.size,) and p[-1] == 1.0
    rng = np.random.default_rng(5)
    c = polygon.bounding_circle()
    points = rng.uniform(-1, 1, size=(400, 2)) * (c.radius + 4.0) + [c.x, c.y]
    exact = polygon.clearance(points, np.zeros(len(points)))
    gaps = np.array([float(f(px, py, 0.0, p)[0]) for px, py in points])
    # Never more than the exact clearance minus the pad: the constraint is conservative.
    assert np.all(gaps <= exact - pad + 1e-9)
    # Outside, near the edges (not the corners), it is within the smoothing of the exact value.
    ring = np.array(polygon.vertices)
    normals, _ = polygon.half_planes()
    for k in range(len(ring)):
        mid = 0.5 * (ring[k] + ring[(k + 1) % len(ring)])
        for distance in (0.2, 1.0, 3.0):
            q = mid + distance * normals[k]
            gap, active = (float(v) for v in f(q[0], q[1], 0.0, p))
            assert active == 1.0
            assert distance - pad - SMOOTHING - 1e-9 <= gap <= distance - pad + 1e-9
    # Deep inside, the gap is about minus the depth minus the pad.
    centre = polygon.shape.representative_point()
    depth = -float(polygon.clearance(np.array([[centre.x, centre.y]]), np.zeros(1))[0])
    gap = float(f(centre.x, centre.y, 0.0, p)[0])
    assert -depth - pad - SMOOTHING - 1e-9 <= gap <= -depth - pad + 1e-9


def test_a_parked_slot_is_inactive_and_far():
    f = slot_gap_function()
    park = POLYGON_SLOTS.park(2, 4)
    gap, active = (float(v) for v in f(0.0, 0.0, 0.0, park))
    assert active == 0.0 and gap > 1000.0


def test_more_than_eight_vertices_become_the_minimum_rotated_rectangle():
    angles = np.linspace(0, 2 * np.pi, 13)[:-1] + 0.1
    dodecagon = tuple((2.0 + 3.0 * math.cos(a), -1.0 + 1.5 * math.sin(a)) for a in angles)
    poly = PolygonObstacle(dodecagon, "ellipse")
    assert len(poly.vertices) == 4
    original = Polygon(dodecagon)
    # It contains the original (its vertices lie on the rectangle's edges, to rounding).
    assert poly.shape.buffer(1e-9).covers(original)
    assert original.difference(poly.shape).area < 1e-12
    assert poly.clearance(np.array(dodecagon), np.zeros(12)).max() <= 1e-9
    assert poly.shape.area == pytest.approx(original.minimum_rotated_rectangle.area)
    assert signed_area(poly.vertices) > 0
    octagon = tuple((math.cos(a), math.sin(a)) for a in np.linspace(0, 2 * np.pi, 9)[:-1])
    assert len(PolygonObstacle(octagon).vertices) == 8


def test_a_single_solve_passes_a_polygon_wall():
    wall = PolygonObstacle(((9.0, -3.0), (11.0, -3.0), (11.0, 3.0), (9.0, 3.0)), "wall")
    vehicle = VehicleParams()
    opt = UGVTrajectoryOptimizer(vehicle, UGVProblemConfig(nodes=20, slots=0, polygon_slots=1))
    start = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    solution = opt.solve(start, Goal(20.0, 0.0, 0.0), [wall], Workspace(-5, 25, -10, 10))
    assert solution.success, solution.status
    assert solution.verified
    times = np.linspace(0.0, solution.tf, 3000)
    states = solution.state(times)
    dense = surface_clearance(states, times, [wall], vehicle.radius).min()
    assert dense >= 0.0
    # The reported clearance is a certified lower bound over the whole plan (issue 11): never
    # above the truth, and close to it.
    assert 0.0 <= solution.min_clearance <= dense + 1e-9
    assert dense - solution.min_clearance < 0.05
    # It went round the wall (|y| beyond the wall's half-height plus the vehicle radius).
    assert np.abs(states[:, 1]).max() > 3.0 + vehicle.radius
    np.testing.assert_allclose(states[-1, :2], [20.0, 0.0], atol=1e-6)


SCENARIO = """
name: poly
start: {x: 0.0, y: 0.0, yaw: 0.0}
goal: {x: 20.0, y: 0.0, yaw: 0.0}
bounds: {x: [-5, 25], y: [-10, 10]}
obstacles:
  - {x: 5.0, y: 5.0, radius: 1.0}
  - {name: wall, polygon: [[9.0, -3.0], [11.0, -3.0], [11.0, 3.0], [9.0, 3.0]]}
"""


def test_a_scenario_polygon_parses():
    scenario = parse_scenario(yaml.safe_load(SCENARIO), "poly.yaml")
    spec = scenario.obstacles[1]
    assert spec.name == "wall" and not spec.moving
    assert signed_area(spec.static_shape.vertices) == pytest.approx(12.0)
    assert (spec.x, spec.y) == pytest.approx((10.0, 0.0))
    assert spec.radius == pytest.approx(math.hypot(1.0, 3.0))
    shape = spec.shape()
    assert isinstance(shape, PolygonObstacle) and shape.ident == "wall"
    config = scenario.problem_config()
    assert (config.slots, config.polygon_slots) == (1, 1)
    assert [type(o).__name__ for o in scenario.obstacles_at_start()] == ["CircleObstacle",
                                                                         "PolygonObstacle"]


@pytest.mark.parametrize(
    "obstacle, needle",
    [
        ("{polygon: [[9, -3], [11, -3], [10, 0], [11, 3], [9, 3]]}",
         r"poly\.yaml: obstacles\[1\]\.polygon: must be convex"),
        ("{polygon: [[9, -3], [11, 3], [11, -3], [9, 3]]}",
         r"poly\.yaml: obstacles\[1\]\.polygon: not a simple polygon"),
        ("{polygon: [[9, -3], [11, -3]]}",
         r"obstacles\[1\]\.polygon: must be a list of at least 3"),
        ("{polygon: [[9, -3], [11, -3], [10, .nan]]}",
         r"obstacles\[1\]\.polygon\[2\]\[1\]: must be"),
        ("{polygon: [[9, -3], [11, -3], [10, 3]], radius: 1.0}",
         r"obstacles\[1\]\.radius: unknown"),
        ("{polygon: [[-1, -1], [1, -1], [0, 1]]}", r"start: inside obstacle obstacles\[1\]"),
    ],
)
def test_bad_scenario_polygons_are_rejected_naming_the_field(obstacle, needle):
    text = SCENARIO.replace(
        "{name: wall, polygon: [[9.0, -3.0], [11.0, -3.0], [11.0, 3.0], [9.0, 3.0]]}", obstacle
    )
    with pytest.raises(ScenarioError, match=needle):
        parse_scenario(yaml.safe_load(text), "poly.yaml")


def test_walls_closed_loop_reaches_the_goal_without_contact_and_plots(tmp_path):
    scenario = load_scenario(str(ROOT / "scenarios" / "closed_loop" / "walls.yaml"))
    assert sum(o.static_shape is not None for o in scenario.obstacles) == 3
    result = simulate(scenario)
    m = result.metrics
    assert m["reached"], m
    assert not m["collided"] and m["collisions"] == 0
    assert m["min_clearance"] > 0.0
    final = result.states[-1]
    assert math.hypot(final[0] - 24.0, final[1]) <= 0.3 + 0.05
    # The executed path keeps clear of every wall (exact distance, vehicle radius).
    walls = [o.shape() for o in scenario.obstacles if o.static_shape is not None]
    assert surface_clearance(result.states, result.times, walls,
                             scenario.vehicle.radius).min() > 0.0
    out = plot_run(result, scenario, str(tmp_path / "walls.png"))
    data = Path(out).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
