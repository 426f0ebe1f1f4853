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

"""The named parameter layout, and how the UGV NLP packs its obstacles into it."""

import math
import re

import casadi as ca
import numpy as np
import pytest
from ugv_ps_planner.models.vehicle import VehicleParams
from ugv_ps_planner.obstacles.base import PARK_DISTANCE
from ugv_ps_planner.obstacles.circle import CircleObstacle, UNCAPPED
from ugv_ps_planner.obstacles.polygon import MAX_EDGES, PolygonObstacle, UNUSED_EDGE
from ugv_ps_planner.ocp.layout import ParameterLayout
from ugv_ps_planner.planning.problem import SCALARS, UGVProblemConfig, UGVTrajectoryOptimizer

LAYOUT = ParameterLayout(("a", "b", "c"), (("circle", 4, 2), ("box", 3, 1)))


def test_size_and_index():
    assert LAYOUT.size == 3 + 4 * 2 + 3 * 1
    assert [LAYOUT.index(n) for n in ("a", "b", "c")] == [0, 1, 2]
    assert ParameterLayout(("w",)).size == 1
    assert ParameterLayout((), (("x", 2, 0),)).size == 0
    with pytest.raises(KeyError, match="no scalar parameter 'd' \\(have a, b, c\\)"):
        LAYOUT.index("d")


def test_block_starts_shapes_and_slot_slices():
    assert LAYOUT.block_start("circle") == 3
    assert LAYOUT.block_start("box") == 11
    assert LAYOUT.block_shape("circle") == (4, 2)
    assert LAYOUT.block_shape("box") == (3, 1)
    p = np.arange(LAYOUT.size, dtype=float)
    np.testing.assert_array_equal(LAYOUT.slot(p, "circle", 0), [3, 4, 5, 6])
    np.testing.assert_array_equal(LAYOUT.slot(p, "circle", 1), [7, 8, 9, 10])
    np.testing.assert_array_equal(LAYOUT.slot(p, "box", 0), [11, 12, 13])
    assert LAYOUT.scalar(p, "c") == 2.0
    with pytest.raises(IndexError, match="circle slot 2 of 2"):
        LAYOUT.slot(p, "circle", 2)
    with pytest.raises(IndexError):
        LAYOUT.slot(p, "circle", -1)
    with pytest.raises(KeyError, match="no parameter block 'wall'"):
        LAYOUT.block_start("wall")
    with pytest.raises(KeyError, match="no parameter block 'wall'"):
        LAYOUT.slot(p, "wall", 0)


def test_slots_work_on_symbols():
    p = ca.SX.sym("p", LAYOUT.size)
    f = ca.Function("f", [p], [LAYOUT.slot(p, "box", 0), LAYOUT.scalar(p, "b")])
    box, b = f(np.arange(LAYOUT.size) * 10.0)
    np.testing.assert_array_equal(np.asarray(box).ravel(), [110, 120, 130])
    assert float(b) == 10.0


def test_pack_places_everything_in_order():
    p = LAYOUT.pack(
        {"c": 3.0, "a": 1.0, "b": 2.0},
        {"circle": [np.array([1, 2, 3, 4]), [5, 6, 7, 8]], "box": [np.array([9, 10, 11])]},
    )
    np.testing.assert_array_equal(p, [1, 2, 3, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11])
    assert p.dtype == float


@pytest.mark.parametrize(
    "scalars, slots, needle",
    [
        ({"a": 1, "b": 2}, {"circle": [[0] * 4] * 2, "box": [[0] * 3]},
         "parameters missing: c"),
        ({}, {"circle": [[0] * 4] * 2, "box": [[0] * 3]}, "parameters missing: a, b, c"),
        ({"a": 1, "b": 2, "c": 3}, {"circle": [[0] * 4], "box": [[0] * 3]},
         "block circle: 1 slots given, 2 expected"),
        ({"a": 1, "b": 2, "c": 3}, {"circle": [[0] * 4] * 2},
         "block box: 0 slots given, 1 expected"),
        ({"a": 1, "b": 2, "c": 3}, {"circle": [[0] * 4, [0] * 5], "box": [[0] * 3]},
         "block circle: a slot has shape (5,), not (4,)"),
        ({"a": 1, "b": 2, "c": 3}, {"circle": [[0] * 4] * 2, "box": [[[0] * 3]]},
         "block box: a slot has shape (1, 3), not (3,)"),
    ],
)
def test_pack_validation_errors(scalars, slots, needle):
    with pytest.raises(ValueError, match=re.escape(needle)):
        LAYOUT.pack(scalars, slots)


def test_optimizer_packs_a_circle_and_a_polygon_into_their_named_slots():
    vehicle = VehicleParams(radius=0.4, offset_d=0.2)
    config = UGVProblemConfig(nodes=6, slots=2, polygon_slots=2, margin=0.1, check_points=1,
                              w_effort=0.7, w_clearance=0.3, verify_integration=False)
    opt = UGVTrajectoryOptimizer(vehicle, config)
    layout = opt.layout
    assert layout.scalars == SCALARS
    assert layout.blocks == (("circle", 10, 2), ("polygon", 3 * MAX_EDGES + 1, 2))
    assert layout.size == len(SCALARS) + 2 * 10 + 2 * 25
    circle = CircleObstacle(5.0, -2.0, 1.5, vx=0.5, vy=-0.25, growth=0.1, growth_cap=0.8,
                            accel=1.2, reach_time=1.5)
    box = PolygonObstacle.rectangle(10.0, 3.0, 4.0, 2.0)
    p = opt.parameters([box, circle], extra_margin=0.05, target=(7.0, 8.0), w_terminal=2.5)
    assert p.shape == (layout.size,)
    pad = 0.4 + 0.1 + 0.05
    expected = {"offset_d": 0.2, "w_effort": 0.7, "w_clearance": 0.3, "target_x": 7.0,
                "target_y": 8.0, "w_terminal": 2.5}
    for name, value in expected.items():
        assert layout.scalar(p, name) == pytest.approx(value), name
    np.testing.assert_allclose(layout.slot(p, "circle", 0),
                               [5.0, -2.0, 0.5, -0.25, 1.5 + pad, 0.1, 1.0, 0.8, 1.2, 1.5])
    # The unused circle slot is parked far away and inactive.
    parked = layout.slot(p, "circle", 1)
    assert math.hypot(parked[0], parked[1]) == pytest.approx(PARK_DISTANCE)
    assert parked[6] == 0.0 and parked[7] == UNCAPPED and parked[8] == 0.0
    poly = layout.slot(p, "polygon", 0)
    edges = poly[:3 * MAX_EDGES].reshape(MAX_EDGES, 3)
    # The rectangle [8, 12] x [2, 4]: outward normals and offsets grown by the pad.
    used = {(round(nx), round(ny)): b for nx, ny, b in edges[:4]}
    assert used == pytest.approx({(1, 0): 12.0 + pad, (-1, 0): -8.0 + pad,
                                  (0, 1): 4.0 + pad, (0, -1): -2.0 + pad})
    np.testing.assert_array_equal(edges[4:], np.tile([0.0, 0.0, UNUSED_EDGE], (4, 1)))
    assert poly[-1] == 1.0
    assert layout.slot(p, "polygon", 1)[-1] == 0.0
    # Packing without a target: zeros; an uncapped circle gets the stand-in cap.
    q = opt.parameters([CircleObstacle(0.0, 0.0, 1.0)])
    assert layout.scalar(q, "target_x") == 0.0 and layout.scalar(q, "w_terminal") == 0.0
    assert layout.slot(q, "circle", 0)[7] == UNCAPPED
    assert layout.slot(q, "polygon", 0)[-1] == 0.0


def test_optimizer_refuses_more_obstacles_than_slots():
    opt = UGVTrajectoryOptimizer(VehicleParams(), UGVProblemConfig(nodes=4, slots=1,
                                                                   polygon_slots=0))
    box = PolygonObstacle.rectangle(0.0, 0.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="1 polygon obstacles but only 0 polygon slots"):
        opt.parameters([box])
    with pytest.raises(ValueError, match="2 circle obstacles but only 1 circle slots"):
        opt.parameters([CircleObstacle(0, 0, 1), CircleObstacle(3, 0, 1)])
