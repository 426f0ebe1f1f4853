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
Generic Chebyshev pseudospectral (PS) transcription of optimal control problems.

The problem is

    minimise    M(x(0), x(tf), tf, p) + integral_0^tf L(x, u, t, p) dt
    subject to  dx/dt = f(x, u, p)
                g_lb <= g(x, u, t, tf, p) <= g_ub     (path constraints)
                b_lb <= b(x(0), u(0), x(tf), u(tf), tf, p) <= b_ub     (boundary constraints)
                box bounds on x, u, on the first and last node, and on tf.

It is transcribed on ``n + 1`` Chebyshev-Gauss-Lobatto nodes (``n`` is the polynomial degree)
with the defect ``D X = (tf / 2) f(X, U)`` at every node and Clenshaw-Curtis quadrature for the
Lagrange term. Path constraints are enforced at the nodes *and*, optionally, at ``check_points``
extra points inside each node interval, where the states and controls are obtained with the
barycentric interpolation matrix (linear in the node values). That is what stops a solution from
cutting a corner of an obstacle between two nodes.

The NLP is built once with CasADi (SX graph, exact Hessian) for a given problem, degree and
check-point density. Everything that changes from solve to solve is a runtime input: the
parameter vector ``p``, all box bounds (hence boundary conditions and free/fixed final time:
``tf_lb == tf_ub`` fixes it), path-constraint bounds, the initial guess and the warm start.

A failed solve is a :class:`OCPResult` with ``success=False`` and IPOPT's status string; it never
raises. Misuse (wrong shapes, non-finite inputs) raises :class:`ValueError`.

Size: about 670 lines, one cohesive responsibility (the transcription, its decision-vector
layout, solving, warm shifting and re-integration of one NLP share the same index maps);
splitting them would spread the layout over modules. The Chebyshev algebra lives in
:mod:`~ugv_ps_planner.ocp.chebyshev` and solver options in :mod:`~ugv_ps_planner.ocp.solver`.
"""

from __future__ import annotations

from dataclasses import dataclass
import time
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import casadi as ca
import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import chebyshev as cheb
from .solver import OCPBounds, OCPGuess, OCPResult, SolverOptions, SUCCESS_STATUSES, WarmStart
from ..core.datatypes import FloatArray

SX = ca.SX

#: The derivative functions of a CasADi IPOPT solver (its option, its function's name after
#: ``nlp_``): a second solver of the same NLP takes them from the first.
DERIVATIVES = (("grad_f", "grad_f"), ("jac_g", "jac_g"), ("hess_lag", "hess_l"))

DynamicsFn = Callable[[SX, SX, SX], SX]
LagrangeFn = Callable[[SX, SX, SX, SX], SX]
MayerFn = Callable[[SX, SX, SX, SX], SX]
PathFn = Callable[[SX, SX, SX, SX, SX], SX]
BoundaryFn = Callable[[SX, SX, SX, SX, SX, SX], SX]
PointFn = Callable[[SX, SX, SX], SX]


def _vec(values: ArrayLike, size: int, name: str, allow_inf: bool = False) -> FloatArray:
    """Return ``values`` as a float vector of ``size``, broadcasting scalars; check finiteness."""
    arr = np.asarray(values, dtype=float)
    if arr.ndim == 0:
        arr = np.full(size, float(arr))
    arr = arr.ravel()
    if arr.size != size:
        raise ValueError(f"{name} must have {size} entries, got {arr.size}")
    bad = np.isnan(arr) if allow_inf else ~np.isfinite(arr)
    if bad.any():
        raise ValueError(f"{name} has non-finite entries: {arr}")
    return arr


@dataclass
class OCPDefinition:
    """
    A continuous-time optimal control problem (see the module docstring).

    The callables receive and return CasADi ``SX`` column vectors. ``t`` is the time since the
    start of the trajectory (``t0 = 0``).

    Attributes
    ----------
    n_x, n_u, n_p : int
        Numbers of states, controls and runtime parameters.
    dynamics : callable
        ``f(x, u, p) -> dx/dt``.
    lagrange : callable, optional
        ``L(x, u, t, p)``, integrated over ``[0, tf]``.
    mayer : callable, optional
        ``M(x0, xf, tf, p)``.
    path : callable, optional
        ``g(x, u, t, tf, p)``, enforced at nodes (and check points).
    path_lb, path_ub : array_like
        Default bounds of ``path``.
    boundary : callable, optional
        ``b(x0, u0, xf, uf, tf, p)``.
    boundary_lb, boundary_ub : array_like
        Bounds of ``boundary``.
    point : callable, optional
        ``h(x, u, q) <= 0`` at every node and check point, each with its own parameter row
        ``q`` (``n_q`` values): constraints that differ from point to point, such as the
        half-planes of the convex free region a point is assigned to.
    n_q : int
        Size of each point's parameter row.
    point_offset : int
        Where the point rows start in ``p``: one row per point, nodes first, then check points
        (:attr:`PseudospectralOCP.point_taus`).
    state_names, control_names : sequence of str
        Used in messages and plots.

    """

    n_x: int
    n_u: int
    dynamics: DynamicsFn
    n_p: int = 0
    lagrange: Optional[LagrangeFn] = None
    mayer: Optional[MayerFn] = None
    path: Optional[PathFn] = None
    path_lb: ArrayLike = ()
    path_ub: ArrayLike = ()
    boundary: Optional[BoundaryFn] = None
    boundary_lb: ArrayLike = ()
    boundary_ub: ArrayLike = ()
    point: Optional[PointFn] = None
    n_q: int = 0
    point_offset: int = 0
    state_names: Sequence[str] = ()
    control_names: Sequence[str] = ()


@dataclass
class _Layout:
    """
    Where each decision variable and constraint row sits in time, for shifting warm starts.

    ``tau`` is the computational time of a row (NaN for rows not tied to a time) and ``key`` the
    component it belongs to; rows with the same key form one function of time.
    """

    tau: FloatArray
    key: NDArray[np.int64]


def _layout(blocks: List[Tuple[FloatArray, NDArray[np.int64]]]) -> _Layout:
    """Concatenate per-block ``(tau, key)`` arrays into one layout."""
    if not blocks:
        return _Layout(np.zeros(0), np.zeros(0, dtype=np.int64))
    return _Layout(np.concatenate([b[0] for b in blocks]), np.concatenate([b[1] for b in blocks]))


class PseudospectralOCP:
    """
    A CGL pseudospectral NLP for an :class:`OCPDefinition`, built once and solved many times.

    Parameters
    ----------
    problem : OCPDefinition
        The continuous problem.
    n : int
        Polynomial degree (``n + 1`` nodes), ``n >= 2``.
    default_bounds : OCPBounds
        Bounds used when :meth:`solve` is not given any.
    check_points : int
        Extra path-constraint points strictly inside each node interval (0 disables them).
    options : SolverOptions
        IPOPT settings.
    bounded_between : tuple of (sequence of int, sequence of int)
        State and control components whose box bounds are also enforced at the check points
        (e.g. the controls, so that the control polynomial cannot overshoot its limits between
        nodes). They are lifted like the path-constraint components, so the bounds cost no
        constraint rows.

    """

    def __init__(
        self,
        problem: OCPDefinition,
        n: int,
        default_bounds: OCPBounds,
        check_points: int = 0,
        options: Optional[SolverOptions] = None,
        bounded_between: Tuple[Sequence[int], Sequence[int]] = ((), ()),
    ) -> None:
        if int(n) != n or n < 2:
            raise ValueError(f"polynomial degree n must be an integer >= 2, got {n!r}")
        if check_points < 0:
            raise ValueError(f"check_points must be >= 0, got {check_points}")
        self.problem = problem
        self.n = int(n)
        self.check_points = int(check_points)
        self.options = options or SolverOptions()
        self.default_bounds = default_bounds
        self.tau = cheb.cgl_nodes(self.n)
        self.tau_check = cheb.check_points(self.n, self.check_points)
        self._bounded_between = (
            tuple(int(i) for i in bounded_between[0]),
            tuple(int(i) for i in bounded_between[1]),
        )
        self._build()
        self._solvers: Dict[bool, ca.Function] = {}
        self._integrators: Dict[bytes, ca.Function] = {}

    # ------------------------------------------------------------------ construction
    def _lifted_components(self) -> Tuple[NDArray[np.int64], NDArray[np.int64]]:
        """
        Return the state and control components lifted at the check points.

        These are those the path constraints depend on, plus those whose bounds are enforced
        between nodes.
        """
        pr = self.problem
        x = SX.sym("x", pr.n_x)
        u = SX.sym("u", pr.n_u)
        used_x = set(self._bounded_between[0])
        used_u = set(self._bounded_between[1])
        if pr.point is not None:
            h = pr.point(x, u, SX.sym("q", pr.n_q))
            used_x |= {i for i in range(pr.n_x) if ca.depends_on(h, x[i])}
            used_u |= {i for i in range(pr.n_u) if ca.depends_on(h, u[i])}
        if pr.path is not None:
            g = pr.path(x, u, SX.sym("t"), SX.sym("tf"), SX.sym("p", pr.n_p))
            used_x |= {i for i in range(pr.n_x) if ca.depends_on(g, x[i])}
            used_u |= {i for i in range(pr.n_u) if ca.depends_on(g, u[i])}
        return np.array(sorted(used_x), dtype=np.int64), np.array(sorted(used_u), dtype=np.int64)

    def _build(self) -> None:
        """
        Create the symbolic NLP and the layout used to shift warm starts.

        Decision vector ``z = [vec(X), vec(U), vec(C), tf]`` (row-major per node). ``C`` holds
        the *lifted* check-point values of the state/control components that the path
        constraints use, tied to the nodes by ``C = E [X U]`` (``E`` the interpolation matrix).
        Lifting keeps each check-point constraint local to its own two or three variables, so
        the KKT matrix stays sparse: without it every check-point constraint couples all nodes.
        """
        pr = self.problem
        n1 = self.n + 1
        nx, nu, npar = pr.n_x, pr.n_u, pr.n_p
        xs = SX.sym("X", n1, nx)
        us = SX.sym("U", n1, nu)
        tf = SX.sym("tf")
        p = SX.sym("p", npar)
        d = ca.DM(cheb.differentiation_matrix(self.n))
        w = cheb.clenshaw_curtis_weights(self.n)
        t_nodes = (ca.DM(self.tau) + 1.0) * tf / 2.0
        self._used_x, self._used_u = self._lifted_components()
        n_lift = self._used_x.size + self._used_u.size
        n_check = self.tau_check.size if n_lift else 0
        cs = SX.sym("C", n_check, n_lift)
        self._emat = (
            cheb.interpolation_matrix(self.n, self.tau_check) if n_check else np.zeros((0, n1))
        )
        self._n_check = n_check
        self._n_lift = n_lift

        g_parts: List[SX] = []
        # (lb, ub) per block; None marks the path block whose bounds are runtime inputs.
        self._g_blocks: List[Optional[Tuple[FloatArray, FloatArray]]] = []
        blocks: List[Tuple[FloatArray, NDArray[np.int64]]] = []
        key = 0

        # Dynamics defects D X - tf/2 f(X, U), ordered node-major.
        f_rows = [pr.dynamics(xs[k, :].T, us[k, :].T, p).T for k in range(n1)]
        defect = d @ xs - (tf / 2.0) * ca.vertcat(*f_rows)
        g_parts.append(ca.reshape(defect.T, -1, 1))
        self._g_blocks.append((np.zeros(n1 * nx), np.zeros(n1 * nx)))
        blocks.append((np.repeat(self.tau, nx), np.tile(np.arange(nx), n1) + key))
        key += nx

        self._n_path = 0
        self._path_rows = 0
        if n_check:
            # Lifting equalities C - E [X U]_used = 0.
            nodes_used = ca.horzcat(xs[:, list(self._used_x)], us[:, list(self._used_u)])
            lift = cs - ca.DM(self._emat) @ nodes_used
            g_parts.append(ca.reshape(lift.T, -1, 1))
            self._g_blocks.append((np.zeros(n_check * n_lift), np.zeros(n_check * n_lift)))
            blocks.append(
                (np.repeat(self.tau_check, n_lift), np.tile(np.arange(n_lift), n_check) + key)
            )
            key += n_lift
        if pr.path is not None:
            rows = []
            taus = []
            for xj, uj, tau_j in self._points(xs, us, cs):
                rows.append(pr.path(xj, uj, (tau_j + 1.0) * tf / 2.0, tf, p))
                taus.append(tau_j)
            npath = rows[0].numel()
            self._n_path = npath
            self._path_rows = len(rows)
            g_parts.append(ca.vertcat(*rows))
            self._g_blocks.append(None)
            blocks.append(
                (np.repeat(np.array(taus), npath), np.tile(np.arange(npath), len(taus)) + key)
            )
            key += npath

        self._n_point = 0
        if pr.point is not None:
            rows, taus = [], []
            for j, (xj, uj, tau_j) in enumerate(self._points(xs, us, cs)):
                start = pr.point_offset + j * pr.n_q
                rows.append(pr.point(xj, uj, p[start:start + pr.n_q]))
                taus.append(tau_j)
            n_h = rows[0].numel()
            self._n_point = n_h * len(rows)
            g_parts.append(ca.vertcat(*rows))
            self._g_blocks.append((np.full(self._n_point, -np.inf), np.zeros(self._n_point)))
            blocks.append(
                (np.repeat(np.array(taus), n_h), np.tile(np.arange(n_h), len(taus)) + key)
            )
            key += n_h

        self._n_boundary = 0
        if pr.boundary is not None:
            b = pr.boundary(xs[0, :].T, us[0, :].T, xs[-1, :].T, us[-1, :].T, tf, p)
            self._n_boundary = b.numel()
            g_parts.append(b)
            self._g_blocks.append(
                (
                    _vec(pr.boundary_lb, self._n_boundary, "boundary_lb", True),
                    _vec(pr.boundary_ub, self._n_boundary, "boundary_ub", True),
                )
            )
            blocks.append((np.full(self._n_boundary, np.nan), np.arange(self._n_boundary) + key))
            key += self._n_boundary

        cost = SX(0.0)
        if pr.lagrange is not None:
            lag = [pr.lagrange(xs[k, :].T, us[k, :].T, t_nodes[k], p) for k in range(n1)]
            cost += (tf / 2.0) * ca.dot(ca.DM(w), ca.vertcat(*lag))
        if pr.mayer is not None:
            cost += pr.mayer(xs[0, :].T, xs[-1, :].T, tf, p)

        z = ca.vertcat(
            ca.reshape(xs.T, -1, 1), ca.reshape(us.T, -1, 1), ca.reshape(cs.T, -1, 1), tf
        )
        g = ca.vertcat(*g_parts)
        self._nlp = {"x": z, "p": p, "f": cost, "g": g}
        self.n_z = z.numel()
        self.n_g = g.numel()
        self._g_layout = _layout(blocks)
        self._z_layout = _layout(
            [
                (np.repeat(self.tau, nx), np.tile(np.arange(nx), n1)),
                (np.repeat(self.tau, nu), np.tile(np.arange(nu), n1) + nx),
                (np.repeat(self.tau_check, n_lift), np.tile(np.arange(n_lift), n_check) + nx + nu),
                (np.array([np.nan]), np.array([nx + nu + n_lift])),
            ]
        )
        self._g_fn = ca.Function("g", [z, p], [g])
        self._f_fn = ca.Function("f", [z, p], [cost])
        self.dynamics_fn = self._dynamics_function()

    @property
    def path_block(self) -> Tuple[int, int, int]:
        """
        Return where the path constraints sit in ``g``: ``(first row, points, rows per point)``.

        They follow the dynamics defects and the lifting equalities, point-major (every
        node, then every check point), each point's components in the problem's order.
        """
        start = (self.n + 1) * self.problem.n_x + self._n_check * self._n_lift
        return start, self._path_rows, self._n_path

    def _points(self, xs: SX, us: SX, cs: SX) -> List[Tuple[SX, SX, float]]:
        """
        Return ``(x, u, tau)`` at every constrained point: the nodes, then the check points.

        At a check point only the lifted components are variables; the others are zero (the
        path and point constraints do not depend on them).
        """
        pr = self.problem
        out = [(xs[k, :].T, us[k, :].T, float(self.tau[k])) for k in range(self.n + 1)]
        for j in range(self._n_check):
            xc = [SX(0.0)] * pr.n_x
            uc = [SX(0.0)] * pr.n_u
            for col, i in enumerate(self._used_x):
                xc[i] = cs[j, col]
            for col, i in enumerate(self._used_u):
                uc[i] = cs[j, self._used_x.size + col]
            out.append((ca.vertcat(*xc), ca.vertcat(*uc), float(self.tau_check[j])))
        return out

    @property
    def point_taus(self) -> FloatArray:
        """Return the normalised times of the constrained points (nodes, then check points)."""
        return np.concatenate([self.tau, self.tau_check[: self._n_check]])

    @property
    def point_matrix(self) -> FloatArray:
        """Return the matrix mapping node values to the constrained points' values."""
        return np.vstack([np.eye(self.n + 1), self._emat])

    def _dynamics_function(self) -> ca.Function:
        """Return ``f(x, u, p)`` as a CasADi function for re-integration."""
        pr = self.problem
        x = SX.sym("x", pr.n_x)
        u = SX.sym("u", pr.n_u)
        p = SX.sym("p", pr.n_p)
        return ca.Function("dynamics", [x, u, p], [pr.dynamics(x, u, p)])

    def prepare(self) -> None:
        """Create both IPOPT solvers now, so that the first solve is not slowed by it."""
        self._solver(False)
        self._solver(True)

    def _solver(self, warm: bool) -> ca.Function:
        """
        Return (creating on first use) the cold or the warm-start IPOPT solver.

        The two differ only in IPOPT options. The second one built takes the first one's
        derivative functions (gradient, constraint Jacobian, Hessian of the Lagrangian: the
        same expressions) instead of differentiating the NLP again, which is most of the
        construction time (0.14 s against 0.45 s at N = 20 with 8 slots and a corridor).
        """
        if warm not in self._solvers:
            name = "ps_warm" if warm else "ps_cold"
            options = self.options.ipopt_options(warm)
            built = next(iter(self._solvers.values()), None)
            shared = ({key: built.get_function(f"nlp_{part}") for key, part in DERIVATIVES}
                      if built is not None else {})
            try:
                solver = ca.nlpsol(name, "ipopt", self._nlp, {**options, **shared})
            except RuntimeError:
                if not shared:
                    raise
                # A CasADi without these options: differentiate again.
                solver = ca.nlpsol(name, "ipopt", self._nlp, options)
            self._solvers[warm] = solver
        return self._solvers[warm]

    # ------------------------------------------------------------------ packing
    def _lifted(self, x: FloatArray, u: FloatArray) -> FloatArray:
        """Check-point values ``E [X U]_used`` of the lifted components."""
        if not self._n_check:
            return np.zeros((0, self._n_lift))
        return self._emat @ np.hstack([x[:, self._used_x], u[:, self._used_u]])

    def pack(self, tf: float, x: ArrayLike, u: ArrayLike) -> FloatArray:
        """
        Pack node states ``(n+1, n_x)``, controls ``(n+1, n_u)`` and ``tf`` into ``z``.

        The lifted check-point variables are filled consistently by interpolation.
        """
        n1 = self.n + 1
        xa = np.asarray(x, dtype=float).reshape(n1, self.problem.n_x)
        ua = np.asarray(u, dtype=float).reshape(n1, self.problem.n_u)
        return np.concatenate([xa.ravel(), ua.ravel(), self._lifted(xa, ua).ravel(), [float(tf)]])

    def unpack(self, z: ArrayLike) -> Tuple[float, FloatArray, FloatArray]:
        """Inverse of :meth:`pack` (dropping the lifted values): return ``(tf, x, u)``."""
        za = np.asarray(z, dtype=float).ravel()
        n1, nx, nu = self.n + 1, self.problem.n_x, self.problem.n_u
        x = za[: n1 * nx].reshape(n1, nx)
        u = za[n1 * nx:n1 * (nx + nu)].reshape(n1, nu)
        return float(za[-1]), x, u

    def bounds_vectors(
        self, bounds: Optional[OCPBounds] = None
    ) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Return ``(lbx, ubx, lbg, ubg)`` for the NLP from an :class:`OCPBounds`."""
        b = bounds or self.default_bounds
        nx, nu, n1 = self.problem.n_x, self.problem.n_u, self.n + 1

        def pick(
            value: Optional[ArrayLike], fallback: ArrayLike, size: int, name: str
        ) -> FloatArray:
            return _vec(fallback if value is None else value, size, name, True)

        xl, xu = pick(None, b.x_lb, nx, "x_lb"), pick(None, b.x_ub, nx, "x_ub")
        ul, uu = pick(None, b.u_lb, nu, "u_lb"), pick(None, b.u_ub, nu, "u_ub")
        x_lb, x_ub = np.tile(xl, (n1, 1)), np.tile(xu, (n1, 1))
        x_lb[0], x_ub[0] = pick(b.x0_lb, xl, nx, "x0_lb"), pick(b.x0_ub, xu, nx, "x0_ub")
        x_lb[-1], x_ub[-1] = pick(b.xf_lb, xl, nx, "xf_lb"), pick(b.xf_ub, xu, nx, "xf_ub")
        u_lb, u_ub = np.tile(ul, (n1, 1)), np.tile(uu, (n1, 1))
        u_lb[0], u_ub[0] = pick(b.u0_lb, ul, nu, "u0_lb"), pick(b.u0_ub, uu, nu, "u0_ub")
        u_lb[-1], u_ub[-1] = pick(b.uf_lb, ul, nu, "uf_lb"), pick(b.uf_ub, uu, nu, "uf_ub")
        c_lb = np.tile(np.concatenate([xl[self._used_x], ul[self._used_u]]), self._n_check)
        c_ub = np.tile(np.concatenate([xu[self._used_x], uu[self._used_u]]), self._n_check)
        tf_lb, tf_ub = float(b.tf_lb), float(b.tf_ub)
        if not (np.isfinite(tf_lb) and tf_lb > 0 and tf_ub >= tf_lb):
            raise ValueError(
                f"final-time bounds must satisfy 0 < tf_lb <= tf_ub, got {tf_lb}, {tf_ub}"
            )
        lbx = np.concatenate([x_lb.ravel(), u_lb.ravel(), c_lb, [tf_lb]])
        ubx = np.concatenate([x_ub.ravel(), u_ub.ravel(), c_ub, [tf_ub]])
        if np.any(lbx > ubx):
            idx = int(np.argmax(lbx > ubx))
            raise ValueError(f"lower bound exceeds upper bound at decision variable {idx}")

        lbg: List[FloatArray] = []
        ubg: List[FloatArray] = []
        for block in self._g_blocks:
            if block is None:
                plb = pick(b.path_lb, self.problem.path_lb, self._n_path, "path_lb")
                pub = pick(b.path_ub, self.problem.path_ub, self._n_path, "path_ub")
                lbg.append(np.tile(plb, self._path_rows))
                ubg.append(np.tile(pub, self._path_rows))
            else:
                lbg.append(block[0])
                ubg.append(block[1])
        return lbx, ubx, np.concatenate(lbg), np.concatenate(ubg)

    # ------------------------------------------------------------------ solving
    def solve(
        self,
        p: Optional[ArrayLike] = None,
        bounds: Optional[OCPBounds] = None,
        guess: Optional[OCPGuess] = None,
        warm_start: Optional[WarmStart] = None,
    ) -> OCPResult:
        """
        Solve the NLP.

        Parameters
        ----------
        p : array_like, optional
            Runtime parameters (length ``n_p``).
        bounds : OCPBounds, optional
            Box bounds of this solve; the defaults otherwise.
        guess : OCPGuess, optional
            Primal initial guess (cold start). Ignored when ``warm_start`` is given.
        warm_start : WarmStart, optional
            Primal-dual starting point, e.g. :meth:`shift` of a previous result.

        Returns
        -------
        OCPResult
            Never raises on solver failure: ``success`` and ``status`` say what happened.

        """
        pv = _vec(np.zeros(0) if p is None else p, self.problem.n_p, "p")
        lbx, ubx, lbg, ubg = self.bounds_vectors(bounds)
        args: Dict[str, object] = {"p": pv, "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg}
        warm = warm_start is not None
        if warm:
            args["x0"] = np.clip(_vec(warm_start.z, self.n_z, "warm_start.z"), lbx, ubx)
            args["lam_x0"] = _vec(warm_start.lam_x, self.n_z, "warm_start.lam_x")
            args["lam_g0"] = _vec(warm_start.lam_g, self.n_g, "warm_start.lam_g")
        elif guess is not None:
            args["x0"] = np.clip(
                _vec(self.pack(guess.tf, guess.x, guess.u), self.n_z, "guess"), lbx, ubx
            )
        else:
            args["x0"] = np.clip(np.zeros(self.n_z), lbx, ubx)
            args["x0"][-1] = max(lbx[-1], min(ubx[-1], 1.0))
        solver = self._solver(warm)
        start = time.perf_counter()
        out = solver(**args)
        elapsed = time.perf_counter() - start
        stats = solver.stats()
        return self._result(out, stats, elapsed, pv, lbx, ubx, lbg, ubg)

    def _result(
        self,
        out: Dict[str, ca.DM],
        stats: Dict[str, object],
        elapsed: float,
        p: FloatArray,
        lbx: FloatArray,
        ubx: FloatArray,
        lbg: FloatArray,
        ubg: FloatArray,
    ) -> OCPResult:
        """Assemble an :class:`OCPResult` from the solver output."""
        z = np.asarray(out["x"]).ravel()
        g = np.asarray(out["g"]).ravel()
        status = str(stats.get("return_status", "unknown"))
        finite = bool(np.all(np.isfinite(z)))
        violation = (
            float(
                max(
                    np.max(np.maximum(lbg - g, 0.0), initial=0.0),
                    np.max(np.maximum(g - ubg, 0.0), initial=0.0),
                    np.max(np.maximum(lbx - z, 0.0), initial=0.0),
                    np.max(np.maximum(z - ubx, 0.0), initial=0.0),
                )
            )
            if finite
            else float("inf")
        )
        success = status in SUCCESS_STATUSES and finite
        tf, x, u = self.unpack(z)
        return OCPResult(
            success=success,
            status=status if finite else "non_finite_solution",
            tf=tf,
            cost=float(out["f"]),
            iterations=int(stats.get("iter_count", 0)),
            solve_time=elapsed,
            tau=self.tau.copy(),
            x=x,
            u=u,
            warm=WarmStart(z, np.asarray(out["lam_x"]).ravel(), np.asarray(out["lam_g"]).ravel()),
            p=p,
            max_violation=violation,
        )

    def constraint_values(self, z: ArrayLike, p: Optional[ArrayLike] = None) -> FloatArray:
        """Evaluate the NLP constraint vector ``g(z, p)`` (for reference solvers and tests)."""
        pv = np.zeros(0) if p is None else np.asarray(p, dtype=float)
        return np.asarray(self._g_fn(np.asarray(z, dtype=float), pv)).ravel()

    def objective_value(self, z: ArrayLike, p: Optional[ArrayLike] = None) -> float:
        """Evaluate the NLP objective at ``z`` (for reference solvers and tests)."""
        pv = np.zeros(0) if p is None else np.asarray(p, dtype=float)
        return float(self._f_fn(np.asarray(z, dtype=float), pv))

    # ------------------------------------------------------------------ warm starts
    def guess_from_result(
        self, result: OCPResult, dt: float = 0.0, tf: Optional[float] = None
    ) -> OCPGuess:
        """
        Re-interpolate ``result`` onto this grid, starting ``dt`` later, lasting ``tf``.

        ``tf`` defaults to ``result.tf - dt`` (the remaining time of a free-final-time plan).
        Times past the end of ``result`` hold its final values.
        """
        new_tf = float(tf) if tf is not None else max(result.tf - dt, 1e-3)
        times = dt + cheb.map_to_time(self.tau, 0.0, new_tf)
        xs, us = result.evaluate(times)
        return OCPGuess(new_tf, xs, us)

    def shift(
        self,
        result: OCPResult,
        dt: float = 0.0,
        tf: Optional[float] = None,
        multipliers: str = "index",
    ) -> WarmStart:
        """
        Return a primal-dual warm start from ``result`` shifted ``dt`` forward in time.

        Primal values are the re-interpolated polynomial (:meth:`guess_from_result`), so the
        start is continuous in time. Multipliers are mapped in one of two ways:

        * ``"index"`` (default): copied node for node. The new grid spans the remaining
          trajectory on the same computational nodes, and PS multipliers are tied to node
          indices (covector mapping), so for shifts that are small against the horizon this is
          the closer estimate. It also keeps the spiky multipliers of briefly active obstacle
          constraints intact, which time interpolation smears out. Measured at N = 20 with 8
          slots, a 0.1 s shift converges in 2 IPOPT iterations this way against 4 with time
          interpolation and 5 without multipliers.
        * ``"time"``: re-interpolated in time per component (piecewise linear).
        """
        if multipliers not in ("index", "time"):
            raise ValueError(f"multipliers must be 'index' or 'time', got {multipliers!r}")
        guess = self.guess_from_result(result, dt, tf)
        z = self.pack(guess.tf, guess.x, guess.u)
        lam_x = np.zeros(self.n_z)
        lam_g = np.zeros(self.n_g)
        if result.warm.lam_x.size == self.n_z and result.warm.lam_g.size == self.n_g:
            if multipliers == "index":
                lam_x = result.warm.lam_x.copy()
                lam_g = result.warm.lam_g.copy()
            else:
                lam_x = _shift_multipliers(
                    result.warm.lam_x, self._z_layout, result.tf, guess.tf, dt
                )
                lam_g = _shift_multipliers(
                    result.warm.lam_g, self._g_layout, result.tf, guess.tf, dt
                )
        return WarmStart(z, lam_x, lam_g)

    def _integrator(self, tau_eval: FloatArray) -> ca.Function:
        """
        Build a CVODES integrator of ``dx/dtau = tf/2 f(x, u(tau), p)``, outputs at ``tau_eval``.

        ``u(tau)`` is the Chebyshev series of the node controls (coefficients are parameters),
        evaluated by the three-term recurrence, so the integrator is built once per grid.
        """
        cache_key = tau_eval.tobytes()
        if cache_key in self._integrators:
            return self._integrators[cache_key]
        pr = self.problem
        n1 = self.n + 1
        x = SX.sym("x", pr.n_x)
        tau = SX.sym("tau")
        coeffs = SX.sym("c", n1, pr.n_u)
        tf = SX.sym("tf")
        p = SX.sym("p", pr.n_p)
        t_prev, t_cur = SX.ones(1, 1), tau
        u = coeffs[0, :].T + coeffs[1, :].T * tau
        for j in range(2, n1):
            t_prev, t_cur = t_cur, 2.0 * tau * t_cur - t_prev
            u = u + coeffs[j, :].T * t_cur
        rhs = (tf / 2.0) * pr.dynamics(x, u, p)
        dae = {"x": x, "t": tau, "p": ca.vertcat(ca.reshape(coeffs, -1, 1), tf, p), "ode": rhs}
        grid = [float(v) for v in tau_eval]
        fn = ca.integrator(
            "reintegrate",
            "cvodes",
            dae,
            -1.0,
            grid,
            {"abstol": 1e-9, "reltol": 1e-9, "max_num_steps": 100000},
        )
        self._integrators[cache_key] = fn
        return fn

    def reintegrate(self, result: OCPResult, tau_eval: ArrayLike) -> FloatArray:
        """
        Integrate ``dx/dt = f(x, u(t), p)`` from ``x(0)`` with the interpolated controls.

        Uses CVODES (adaptive order and step, tolerances 1e-9) on the computational grid
        ``tau_eval`` in ``[-1, 1]``. Returns the states there, shape ``(len, n_x)``; NaN if the
        integration fails.
        """
        grid = np.asarray(tau_eval, dtype=float).ravel()
        vander = np.cos(
            np.arange(self.n + 1)[None, :] * np.arccos(np.clip(self.tau, -1, 1))[:, None]
        )
        coeffs = np.linalg.solve(vander, result.u)
        fn = self._integrator(grid)
        pvec = np.concatenate([coeffs.ravel(order="F"), [result.tf], result.p])
        try:
            out = fn(x0=result.x[0], p=pvec)
        except RuntimeError:
            return np.full((grid.size, self.problem.n_x), np.nan)
        return np.asarray(out["xf"]).T


def _shift_multipliers(
    lam: FloatArray, layout: _Layout, tf_old: float, tf_new: float, dt: float
) -> FloatArray:
    """Re-interpolate multipliers in time per component key; untimed rows are copied."""
    out = lam.copy()
    timed = np.isfinite(layout.tau)
    if not timed.any():
        return out
    t_old = cheb.map_to_time(layout.tau, 0.0, tf_old)
    t_new = dt + cheb.map_to_time(layout.tau, 0.0, tf_new)
    for k in np.unique(layout.key[timed]):
        rows = np.flatnonzero(timed & (layout.key == k))
        order = rows[np.argsort(t_old[rows], kind="stable")]
        out[rows] = np.interp(t_new[rows], t_old[order], lam[order])
    return out
