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

"""Point-set obstacles (scan returns, map cells) against brute-force geometry."""

import numpy as np
import pytest
from ugv_ps_planner.obstacles.points import PointSetObstacle, SEGMENT_STEP

RNG = np.random.default_rng(7)
POINTS = RNG.uniform(-5, 5, size=(300, 2))
CLOUD = PointSetObstacle(POINTS, 0.05, "scan")


def brute(query):
    return np.min(np.hypot(*(query[:, None, :] - POINTS[None, :, :]).transpose(2, 0, 1)),
                  axis=1) - 0.05


def test_clearance_and_containment_match_brute_force():
    query = RNG.uniform(-6, 6, size=(200, 2))
    np.testing.assert_allclose(CLOUD.clearance(query, np.zeros(200)), brute(query))
    d = brute(query[:1])[0]
    assert CLOUD.contains(*query[0], pad=d + 1e-6) and not CLOUD.contains(*query[0], pad=d - 1e-6)


def test_segment_distance_is_a_lower_bound_within_half_a_step():
    starts = RNG.uniform(-6, 6, size=(50, 2))
    ends = starts + RNG.uniform(-2, 2, size=(50, 2))
    got = CLOUD.segment_distance(starts, ends)
    fine = np.linspace(0, 1, 2001)
    for k in range(50):
        seg = starts[k] + fine[:, None] * (ends[k] - starts[k])
        true = brute(seg).min()
        assert true - 0.5 * SEGMENT_STEP - 1e-9 <= got[k] <= true + 1e-9
    assert isinstance(CLOUD.segment_distance(starts[0], ends[0]), float)


@pytest.mark.parametrize("upper", [0.0, 0.3, 1.0])
def test_a_bounded_segment_distance_is_exact_below_the_bound_and_above_it_beyond(upper):
    # The router's clearance tests pass their clearance as the bound (the k-d tree prunes).
    starts = RNG.uniform(-6, 6, size=(200, 2))
    ends = starts + RNG.uniform(-2, 2, size=(200, 2))
    full = CLOUD.segment_distance(starts, ends)
    bounded = CLOUD.segment_distance(starts, ends, upper)
    below = full < upper
    np.testing.assert_allclose(bounded[below], full[below])
    assert np.all(bounded[~below] >= upper)
    assert below.any() and (~below).any()


def test_the_signature_is_the_set_of_occupied_cells():
    shuffled = PointSetObstacle(CLOUD.points[::-1], CLOUD.radius)
    assert shuffled.signature() == CLOUD.signature()
    far = PointSetObstacle(np.vstack([CLOUD.points, [[40.0, 40.0]]]), CLOUD.radius)
    assert far.signature() != CLOUD.signature()

    # Cells with negative indices keep apart (one 64-bit key per cell).
    def one(x, y):
        return PointSetObstacle(np.array([[x, y]]), 0.0).signature()
    assert one(-0.2, 0.3) == one(-0.3, 0.4)  # both in cell (-1, 0)
    assert one(-0.2, 0.3) != one(0.3, -0.2)
    assert one(-0.2, -0.3) != one(0.2, -0.3)


def test_occupancy_marks_grid_points_within_the_pad():
    gx, gy = np.meshgrid(np.linspace(-6, 6, 40), np.linspace(-6, 6, 30), indexing="ij")
    occ = CLOUD.occupancy(gx, gy, 0.3)
    expected = brute(np.column_stack([gx.ravel(), gy.ravel()])).reshape(gx.shape) < 0.3
    assert occ.shape == gx.shape and (occ == expected).all()


def test_static_and_shift_invariant_with_a_bounding_circle_around_every_point():
    assert not CLOUD.moving and CLOUD.shifted(3.0) is CLOUD
    circle = CLOUD.bounding_circle()
    assert np.all(np.hypot(POINTS[:, 0] - circle.x, POINTS[:, 1] - circle.y) + 0.05
                  <= circle.radius + 1e-9)
    assert CLOUD.signature() == PointSetObstacle(POINTS.copy(), 0.05).signature()
    assert CLOUD.signature() != PointSetObstacle(POINTS + 3.0, 0.05).signature()


@pytest.mark.parametrize("points, radius", [(np.zeros((0, 2)), 0.0),
                                            (np.array([[0.0, np.nan]]), 0.0),
                                            (np.zeros((3, 2)), -0.1)])
def test_bad_point_sets_are_refused(points, radius):
    with pytest.raises(ValueError, match="point set"):
        PointSetObstacle(points, radius)


def test_no_slots():
    with pytest.raises(TypeError, match="no NLP slots"):
        CLOUD.slot_family.pack(CLOUD, 0.5)
