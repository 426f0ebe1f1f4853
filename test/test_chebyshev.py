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

"""Exactness of the CGL nodes, differentiation matrix, quadrature and interpolation."""

import numpy as np
import pytest
from ugv_ps_planner.ocp import chebyshev as cheb


@pytest.mark.parametrize("n", [1, 2, 3, 4, 7, 12, 20, 33])
def test_nodes_ascending_with_exact_end_points(n):
    tau = cheb.cgl_nodes(n)
    assert tau.size == n + 1
    assert tau[0] == -1.0 and tau[-1] == 1.0
    assert np.all(np.diff(tau) > 0)
    np.testing.assert_allclose(tau, -np.cos(np.pi * np.arange(n + 1) / n), atol=1e-15)


@pytest.mark.parametrize("n", [2, 3, 5, 8, 13, 20, 25])
def test_differentiation_exact_on_polynomials_up_to_degree_n(n):
    tau = cheb.cgl_nodes(n)
    d = cheb.differentiation_matrix(n)
    for degree in range(n + 1):
        coeffs = np.zeros(degree + 1)
        coeffs[-1] = 1.0
        poly = np.polynomial.Polynomial(np.arange(1.0, degree + 2.0))  # all monomials present
        np.testing.assert_allclose(
            d @ poly(tau), poly.deriv()(tau), atol=1e-10 * max(1, degree**2)
        )
    monomial = tau**n
    np.testing.assert_allclose(d @ monomial, n * tau ** (n - 1), atol=1e-10 * n**2)


@pytest.mark.parametrize("n", [2, 4, 9, 20])
def test_differentiation_corner_entries_for_ascending_order(n):
    d = cheb.differentiation_matrix(n)
    corner = (2 * n**2 + 1) / 6.0
    assert d[0, 0] == pytest.approx(-corner, rel=1e-12)
    assert d[-1, -1] == pytest.approx(corner, rel=1e-12)
    # Off-diagonal entries follow (a_k / a_i) (-1)^(k+i) / (tau_k - tau_i).
    tau = cheb.cgl_nodes(n)
    a = np.ones(n + 1)
    a[0] = a[-1] = 2.0
    k, i = 1, n
    assert d[k, i] == pytest.approx((a[k] / a[i]) * (-1) ** (k + i) / (tau[k] - tau[i]), rel=1e-12)


def test_differentiation_n1_is_the_secant():
    np.testing.assert_allclose(cheb.differentiation_matrix(1), [[-0.5, 0.5], [-0.5, 0.5]])


def test_clenshaw_curtis_known_values():
    np.testing.assert_allclose(cheb.clenshaw_curtis_weights(2), [1 / 3, 4 / 3, 1 / 3], atol=1e-15)
    np.testing.assert_allclose(
        cheb.clenshaw_curtis_weights(4), [1 / 15, 8 / 15, 4 / 5, 8 / 15, 1 / 15], atol=1e-15
    )
    np.testing.assert_allclose(cheb.clenshaw_curtis_weights(1), [1.0, 1.0])


@pytest.mark.parametrize("n", [2, 3, 6, 10, 21])
def test_clenshaw_curtis_integrates_polynomials_exactly(n):
    tau = cheb.cgl_nodes(n)
    w = cheb.clenshaw_curtis_weights(n)
    assert w.sum() == pytest.approx(2.0, abs=1e-14)
    assert np.all(w > 0)
    for degree in range(n + 1):
        exact = (1 - (-1) ** (degree + 1)) / (degree + 1)
        assert w @ tau**degree == pytest.approx(exact, abs=1e-13)


@pytest.mark.parametrize("n", [2, 5, 9, 20])
def test_interpolation_exact_for_polynomials(n):
    rng = np.random.default_rng(n)
    coeffs = rng.normal(size=n + 1)
    poly = np.polynomial.Polynomial(coeffs)
    points = np.concatenate([rng.uniform(-1, 1, 50), cheb.cgl_nodes(n)[[0, n // 2, n]]])
    mat = cheb.interpolation_matrix(n, points)
    assert mat.shape == (points.size, n + 1)
    np.testing.assert_allclose(mat @ poly(cheb.cgl_nodes(n)), poly(points), atol=1e-11)
    np.testing.assert_allclose(mat.sum(axis=1), 1.0, atol=1e-13)


def test_interpolation_at_nodes_is_identity():
    n = 7
    np.testing.assert_array_equal(cheb.interpolation_matrix(n, cheb.cgl_nodes(n)), np.eye(n + 1))


def test_check_points_lie_strictly_between_nodes():
    n, m = 6, 3
    tau = cheb.cgl_nodes(n)
    pts = cheb.check_points(n, m)
    assert pts.size == n * m
    for k in range(n):
        inside = pts[(pts > tau[k]) & (pts < tau[k + 1])]
        assert inside.size == m
    assert cheb.check_points(n, 0).size == 0


def test_time_map_round_trip():
    t = cheb.map_to_time(cheb.cgl_nodes(5), 0.0, 12.0)
    assert t[0] == 0.0 and t[-1] == 12.0
    np.testing.assert_allclose(cheb.map_to_tau(t, 0.0, 12.0), cheb.cgl_nodes(5), atol=1e-15)


@pytest.mark.parametrize("bad", [0, -3, 2.5])
def test_bad_degree_is_rejected(bad):
    with pytest.raises(ValueError, match="degree"):
        cheb.cgl_nodes(bad)


def test_non_finite_interpolation_points_rejected():
    with pytest.raises(ValueError, match="finite"):
        cheb.interpolation_matrix(4, [0.0, np.nan])


@pytest.mark.parametrize("n", [1, 6, 20])
def test_interpolation_at_a_node_is_a_unit_row_and_elsewhere_sums_to_one(n):
    nodes = cheb.cgl_nodes(n)
    points = np.concatenate([nodes[[0, n // 2, -1]], nodes[[1]] + 1e-16, [0.123, -0.77]])
    mat = cheb.interpolation_matrix(n, points)
    assert np.array_equal(mat[:3], np.eye(n + 1)[[0, n // 2, n]])
    assert np.array_equal(mat[3], np.eye(n + 1)[1])  # within 1e-15 of a node: that node
    assert np.allclose(mat.sum(axis=1), 1.0, atol=1e-14)
    mat[:] = 0.0  # the result is the caller's: the next call is unaffected
    assert np.array_equal(cheb.interpolation_matrix(n, points[:1]), np.eye(n + 1)[[0]])


def _interpolation_by_isclose(n, tau):
    """Return the barycentric matrix with the node test as np.isclose (the reference)."""
    nodes, w = cheb.cgl_nodes(n), cheb.barycentric_weights(n)
    diff = np.asarray(tau, dtype=float)[:, None] - nodes[None, :]
    exact = np.isclose(diff, 0.0, rtol=0.0, atol=1e-15)
    diff[exact] = 1.0
    terms = w[None, :] / diff
    mat = terms / terms.sum(axis=1, keepdims=True)
    mat[exact.any(axis=1)] = exact[exact.any(axis=1)].astype(float)
    return mat


def test_interpolation_is_bit_identical_to_the_isclose_form_at_and_near_nodes():
    rng = np.random.default_rng(3)
    for n in (1, 2, 7, 20, 41):
        nodes = cheb.cgl_nodes(n)
        near = np.concatenate([nodes + d for d in (1e-15, -1e-15, 5e-16, 2e-15, -3e-15)])
        tau = np.concatenate([rng.uniform(-1.0, 1.0, 200), nodes, np.clip(near, -1.0, 1.0)])
        assert np.array_equal(cheb.interpolation_matrix(n, tau), _interpolation_by_isclose(n, tau))
