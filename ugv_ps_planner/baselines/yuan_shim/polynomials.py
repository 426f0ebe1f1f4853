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
The polynomial pieces of the Yuan-Shim replanner: quintic flat outputs and the free bump term.

A plan is ``p(t) = nominal(tau) + (a, b) g(tau)`` with ``tau = t - t_k``: per axis a quintic
(:func:`quintic_coefficients`) meeting position, velocity and acceleration at both ends, plus the
free coefficients ``(a, b)`` times the bump ``g`` (:func:`bump_coefficients`), which vanishes with
two derivatives at both ends. :class:`PolynomialPlan` holds one and evaluates it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import math
from typing import List, Tuple

import numpy as np
from numpy.polynomial import polynomial as npoly

from ...core.datatypes import FloatArray


def quintic_coefficients(
    p0: float, v0: float, a0: float, pf: float, vf: float, af: float, horizon: float
) -> FloatArray:
    """
    Ascending coefficients of the quintic on ``[0, horizon]`` with the given end conditions.

    Parameters
    ----------
    p0, v0, a0 : float
        Value, first and second derivative at ``tau = 0``.
    pf, vf, af : float
        The same at ``tau = horizon``.
    horizon : float
        Length of the interval (> 0).

    Returns
    -------
    ndarray, shape (6,)
        ``c`` with ``p(tau) = sum c_k tau^k``.

    """
    h = float(horizon)
    c0, c1, c2 = p0, v0, 0.5 * a0
    # Residuals at tau = h after the first three terms, solved for c3, c4, c5.
    r0 = pf - (c0 + c1 * h + c2 * h**2)
    r1 = vf - (c1 + 2.0 * c2 * h)
    r2 = af - 2.0 * c2
    m = np.array(
        [[h**3, h**4, h**5], [3 * h**2, 4 * h**3, 5 * h**4], [6 * h, 12 * h**2, 20 * h**3]]
    )
    c3, c4, c5 = np.linalg.solve(m, np.array([r0, r1, r2]))
    return np.array([c0, c1, c2, c3, c4, c5], dtype=float)


def bump_coefficients(horizon: float) -> FloatArray:
    """
    Ascending coefficients of ``g(tau) = 64 tau^3 (horizon - tau)^3 / horizon^6``.

    ``g`` and its first two derivatives vanish at both ends, and ``max g = g(horizon / 2) = 1``.
    """
    h = float(horizon)
    base = npoly.polymul(npoly.polypow([0.0, 1.0], 3), npoly.polypow([h, -1.0], 3))
    return base * (64.0 / h**6)


@dataclass
class PolynomialPlan:
    """
    A planned trajectory ``p(t) = nominal(tau) + (a, b) g(tau)``, ``tau = t - t0`` in [0, horizon].

    Attributes
    ----------
    t0 : float
        Sampling time ``t_k`` the plan starts at, s.
    horizon : float
        ``T - t_k``, s.
    cx, cy : ndarray
        Ascending coefficients of the nominal quintics.
    cg : ndarray
        Ascending coefficients of the bump ``g``.
    a, b : float
        Free coefficients.

    """

    t0: float
    horizon: float
    cx: FloatArray
    cy: FloatArray
    cg: FloatArray
    a: float = 0.0
    b: float = 0.0

    @property
    def t_end(self) -> float:
        """Arrival time ``T``, s."""
        return self.t0 + self.horizon

    def with_free(self, a: float, b: float) -> "PolynomialPlan":
        """Return the same nominal plan with other free coefficients."""
        return dataclasses.replace(self, a=float(a), b=float(b))

    def coefficients(self) -> Tuple[FloatArray, FloatArray]:
        """Ascending coefficients of the full x and y polynomials."""
        cx = npoly.polyadd(self.cx, self.a * self.cg)
        cy = npoly.polyadd(self.cy, self.b * self.cg)
        return cx, cy

    def evaluate(self, t: object) -> Tuple[FloatArray, FloatArray, FloatArray]:
        """
        Position, velocity and acceleration at absolute times ``t`` (clamped to the plan).

        Returns three arrays of shape ``(n, 2)``.
        """
        tau = np.clip(np.atleast_1d(np.asarray(t, dtype=float)) - self.t0, 0.0, self.horizon)
        out = []
        for c in self.coefficients():
            d1 = npoly.polyder(c)
            out.append(
                (
                    npoly.polyval(tau, c),
                    npoly.polyval(tau, d1),
                    npoly.polyval(tau, npoly.polyder(d1)),
                )
            )
        (x, vx, ax), (y, vy, ay) = out
        return np.stack([x, y], 1), np.stack([vx, vy], 1), np.stack([ax, ay], 1)

    def sample_times(self, start: float, step: float, max_samples: int) -> FloatArray:
        """
        Return absolute sample times from ``start`` to the arrival time.

        Parameters
        ----------
        start : float
            First sample time, s.
        step : float
            Largest step between samples, s (at least two steps are taken).
        max_samples : int
            Cap on the number of steps.

        Returns
        -------
        ndarray
            Evenly spaced times, ``start`` and ``t_end`` included.

        """
        span = max(self.t_end - start, 0.0)
        n = int(min(max(math.ceil(span / step), 2), max_samples)) + 1
        return np.linspace(start, self.t_end, n)


__all__: List[str] = ["PolynomialPlan", "bump_coefficients", "quintic_coefficients"]
