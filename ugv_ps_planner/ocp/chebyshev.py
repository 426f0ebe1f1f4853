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

"""
Chebyshev-Gauss-Lobatto (CGL) nodes, differentiation, quadrature and interpolation.

Pure numpy. Nodes are in *ascending* order, ``tau_k = -cos(pi k / N)`` for ``k = 0..N``, so
``tau_0 = -1`` is the initial time and ``tau_N = +1`` the final time. Throughout, ``n`` is the
polynomial degree ``N``; every grid therefore has ``n + 1`` points.

The differentiation matrix is built from barycentric weights with the negative-sum trick for the
diagonal, which is both exact in the ascending ordering (corner entries
``D_00 = -(2N^2 + 1)/6`` and ``D_NN = +(2N^2 + 1)/6``) and better conditioned than the closed
form. Quadrature weights are Clenshaw-Curtis, written with ``cos(2 j theta_k)``, ``theta_k =
pi k / N`` (the seed thesis prints ``cos(2 j tau_k)``, a typo).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Tuple

import numpy as np
from numpy.typing import ArrayLike

from ..core.datatypes import FloatArray


def _check_degree(n: int) -> int:
    """Validate a polynomial degree and return it as an ``int``."""
    if int(n) != n or n < 1:
        raise ValueError(f"polynomial degree n must be an integer >= 1, got {n!r}")
    return int(n)


def cgl_nodes(n: int) -> FloatArray:
    """
    Return the ``n + 1`` CGL nodes in ascending order on ``[-1, 1]``.

    Parameters
    ----------
    n : int
        Polynomial degree, ``n >= 1``.

    Returns
    -------
    numpy.ndarray
        ``tau_k = -cos(pi k / n)``, with the end points exactly ``-1`` and ``+1``.

    """
    n = _check_degree(n)
    tau = -np.cos(np.pi * np.arange(n + 1) / n)
    # Symmetrise to remove the rounding asymmetry of cos near pi/2.
    tau = 0.5 * (tau - tau[::-1])
    tau[0], tau[-1] = -1.0, 1.0
    return tau


def barycentric_weights(n: int) -> FloatArray:
    """
    Return the barycentric interpolation weights of the CGL nodes.

    For Chebyshev points of the second kind the weights are ``(-1)^k delta_k`` with
    ``delta_k = 1/2`` at the end points and ``1`` elsewhere (any common factor cancels).
    """
    n = _check_degree(n)
    w = (-1.0) ** np.arange(n + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    return w


def differentiation_matrix(n: int) -> FloatArray:
    """
    Return the ``(n + 1) x (n + 1)`` CGL differentiation matrix.

    ``D @ f(tau)`` is the exact derivative at the nodes of the degree-``n`` interpolant of the
    values ``f(tau)``: exact for every polynomial of degree ``<= n``.

    Off-diagonal entries are ``(a_k / a_i) (-1)^(k+i) / (tau_k - tau_i)`` (equivalently
    ``(w_i / w_k) / (tau_k - tau_i)`` with barycentric weights); the diagonal is the negative
    row sum, since the derivative of a constant is zero.
    """
    tau = cgl_nodes(n)
    w = barycentric_weights(n)
    diff = tau[:, None] - tau[None, :]
    np.fill_diagonal(diff, 1.0)
    d = (w[None, :] / w[:, None]) / diff
    np.fill_diagonal(d, 0.0)
    np.fill_diagonal(d, -d.sum(axis=1))
    return d


def clenshaw_curtis_weights(n: int) -> FloatArray:
    """
    Return the Clenshaw-Curtis quadrature weights on ``[-1, 1]`` for the CGL nodes.

    ``w_k = (c_k / n) (1 - sum_{j=1}^{floor(n/2)} b_j cos(2 j theta_k) / (4 j^2 - 1))`` with
    ``theta_k = pi k / n``, ``b_j = 1`` if ``j = n/2`` else ``2``, and ``c_k = 1`` at the end
    points else ``2``. The weights sum to 2 and integrate polynomials of degree ``<= n``
    exactly. Known values: ``n = 2 -> [1/3, 4/3, 1/3]``, ``n = 4 -> [1/15, 8/15, 4/5, 8/15,
    1/15]``.
    """
    n = _check_degree(n)
    theta = np.pi * np.arange(n + 1) / n
    c = np.full(n + 1, 2.0)
    c[0] = c[-1] = 1.0
    j = np.arange(1, n // 2 + 1)
    b = np.where(2 * j == n, 1.0, 2.0)
    series = (b[None, :] * np.cos(2.0 * j[None, :] * theta[:, None]) / (4.0 * j**2 - 1.0)).sum(
        axis=1
    )
    w = (c / n) * (1.0 - series)
    # The nodes are symmetric, so the weights are too: symmetrise the rounding.
    return 0.5 * (w + w[::-1])


def interpolation_matrix(n: int, tau: ArrayLike) -> FloatArray:
    """
    Return the matrix that evaluates the degree-``n`` CGL interpolant at points ``tau``.

    ``interpolation_matrix(n, tau) @ f_nodes`` is the value at ``tau`` of the polynomial through
    ``(tau_k, f_k)``. The matrix is linear in the node values, which is what lets the optimiser
    enforce constraints between nodes. Uses the barycentric formula of the second kind, which is
    numerically stable on CGL nodes; points that coincide with a node give an exact unit row.

    Parameters
    ----------
    n : int
        Polynomial degree.
    tau : array_like
        Evaluation points in ``[-1, 1]`` (points outside extrapolate, which is ill-conditioned).

    Returns
    -------
    numpy.ndarray
        Shape ``(len(tau), n + 1)``.

    """
    nodes, w = _nodes_and_weights(_check_degree(n))
    t = np.atleast_1d(np.asarray(tau, dtype=float)).ravel()
    if not np.all(np.isfinite(t)):
        raise ValueError("interpolation points must be finite")
    diff = t[:, None] - nodes[None, :]
    exact = np.abs(diff) <= 1e-15
    diff[exact] = 1.0
    terms = w[None, :] / diff
    mat = terms / terms.sum(axis=1, keepdims=True)
    rows = exact.any(axis=1)
    if rows.any():
        mat[rows] = exact[rows].astype(float)
    return mat


@lru_cache(maxsize=32)
def _nodes_and_weights(n: int) -> Tuple[FloatArray, FloatArray]:
    """Return the CGL nodes and barycentric weights of degree ``n`` (cached, read-only)."""
    nodes, w = cgl_nodes(n), barycentric_weights(n)
    nodes.setflags(write=False)
    w.setflags(write=False)
    return nodes, w


def map_to_time(tau: ArrayLike, t0: float, tf: float) -> FloatArray:
    """Map computational points ``tau`` in ``[-1, 1]`` to physical time in ``[t0, tf]``."""
    return t0 + (np.asarray(tau, dtype=float) + 1.0) * (tf - t0) / 2.0


def map_to_tau(t: ArrayLike, t0: float, tf: float) -> FloatArray:
    """Map physical times in ``[t0, tf]`` to computational points in ``[-1, 1]``."""
    if tf <= t0:
        raise ValueError(f"final time must exceed initial time (t0={t0}, tf={tf})")
    return 2.0 * (np.asarray(t, dtype=float) - t0) / (tf - t0) - 1.0


def check_points(n: int, per_interval: int) -> FloatArray:
    """
    Return ``per_interval`` equally spaced points strictly inside each node interval.

    These are the points between CGL nodes where path constraints are enforced in addition to
    the nodes themselves. ``per_interval = 0`` gives an empty array.
    """
    if per_interval < 0:
        raise ValueError(f"per_interval must be >= 0, got {per_interval}")
    nodes = cgl_nodes(n)
    if per_interval == 0:
        return np.zeros(0)
    frac = np.arange(1, per_interval + 1) / (per_interval + 1)
    return (nodes[:-1, None] + frac[None, :] * np.diff(nodes)[:, None]).ravel()
