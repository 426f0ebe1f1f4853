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

"""The generic PS transcription on reference problems with known answers."""

import casadi as ca
import numpy as np
import pytest
from ugv_ps_planner.ocp.pseudospectral import OCPDefinition, PseudospectralOCP
from ugv_ps_planner.ocp.solver import OCPBounds, OCPGuess

G0 = 9.80665


def brachistochrone(n: int) -> PseudospectralOCP:
    """Dymos brachistochrone: (0, 10) -> (10, 5), v(0) = 0, v(tf) free, theta in [0, pi]."""

    def dynamics(x, u, p):
        return ca.vertcat(x[2] * ca.sin(u[0]), -x[2] * ca.cos(u[0]), G0 * ca.cos(u[0]))

    problem = OCPDefinition(n_x=3, n_u=1, dynamics=dynamics, mayer=lambda x0, xf, tf, p: tf)
    bounds = OCPBounds(
        x_lb=[0, 0, 0],
        x_ub=[10, 10, 100],
        u_lb=[0],
        u_ub=[np.pi],
        tf_lb=0.1,
        tf_ub=10,
        x0_lb=[0, 10, 0],
        x0_ub=[0, 10, 0],
        xf_lb=[10, 5, 0],
        xf_ub=[10, 5, 100],
    )
    return PseudospectralOCP(problem, n, bounds)


def linear_guess(ocp: PseudospectralOCP) -> OCPGuess:
    s = (ocp.tau + 1) / 2
    return OCPGuess(2.0, np.c_[10 * s, 10 - 5 * s, 10 * s], np.full((ocp.n + 1, 1), np.pi / 2))


@pytest.mark.parametrize("n", [15, 25])
def test_brachistochrone_final_time(n):
    ocp = brachistochrone(n)
    result = ocp.solve(guess=linear_guess(ocp))
    assert result.success, result.status
    assert result.tf == pytest.approx(1.80160, abs=1e-3)
    # The optimum satisfies the dynamics: re-integrating the controls lands on the end point.
    final = ocp.reintegrate(result, [1.0])[0]
    np.testing.assert_allclose(final[:2], [10.0, 5.0], atol=5e-3)


def double_integrator(n: int, u_max: float = 100.0) -> PseudospectralOCP:
    """
    Build a double-integrator OCP whose optimum is known: u = 6 - 12 t, J = 12.

    min int u^2, x'' = u, rest to rest from 0 to 1 in tf = 1.
    """
    problem = OCPDefinition(
        n_x=2,
        n_u=1,
        dynamics=lambda x, u, p: ca.vertcat(x[1], u[0]),
        lagrange=lambda x, u, t, p: u[0] ** 2,
    )
    bounds = OCPBounds(
        x_lb=[-10, -10],
        x_ub=[10, 10],
        u_lb=[-u_max],
        u_ub=[u_max],
        tf_lb=1.0,
        tf_ub=1.0,
        x0_lb=[0, 0],
        x0_ub=[0, 0],
        xf_lb=[1, 0],
        xf_ub=[1, 0],
    )
    return PseudospectralOCP(problem, n, bounds)


def test_fixed_time_lagrange_problem_matches_analytic_optimum():
    ocp = double_integrator(6)
    result = ocp.solve()
    assert result.success
    assert result.tf == 1.0
    assert result.cost == pytest.approx(12.0, rel=1e-7)
    t = np.linspace(0, 1, 11)
    np.testing.assert_allclose(result.control(t)[:, 0], 6 - 12 * t, atol=1e-6)
    np.testing.assert_allclose(result.state(t)[:, 0], 3 * t**2 - 2 * t**3, atol=1e-7)


def test_infeasible_problem_is_a_failed_result_not_an_exception():
    ocp = double_integrator(6, u_max=1.0)
    result = ocp.solve()
    assert not result.success
    assert result.status != "Solve_Succeeded"


def test_boundary_function_and_path_constraint():
    """Reach the line x + y = 15 from (0, 10), brachistochrone dynamics, |theta - pi/2| <= 1."""

    def dynamics(x, u, p):
        return ca.vertcat(x[2] * ca.sin(u[0]), -x[2] * ca.cos(u[0]), G0 * ca.cos(u[0]))

    problem = OCPDefinition(
        n_x=3,
        n_u=1,
        n_p=1,
        dynamics=dynamics,
        mayer=lambda x0, xf, tf, p: tf,
        boundary=lambda x0, u0, xf, uf, tf, p: xf[0] + xf[1] - p[0],
        boundary_lb=[0.0],
        boundary_ub=[0.0],
        path=lambda x, u, t, tf, p: u[0] - np.pi / 2,
        path_lb=[-1.0],
        path_ub=[1.0],
    )
    bounds = OCPBounds(
        x_lb=[0, 0, 0],
        x_ub=[20, 20, 100],
        u_lb=[0],
        u_ub=[np.pi],
        tf_lb=0.05,
        tf_ub=10,
        x0_lb=[0, 10, 0],
        x0_ub=[0, 10, 0],
    )
    ocp = PseudospectralOCP(problem, 12, bounds, check_points=2)
    s = (ocp.tau + 1) / 2
    result = ocp.solve(
        p=[15.0], guess=OCPGuess(1.0, np.c_[5 * s, 10 + 0 * s, 5 * s], np.full((13, 1), np.pi / 2))
    )
    assert result.success, result.status
    assert result.x[-1, 0] + result.x[-1, 1] == pytest.approx(15.0, abs=1e-6)
    # Enforced at the nodes and at the check points between them ...
    enforced = np.concatenate([ocp.tau, ocp.tau_check])
    theta = result.control((enforced + 1) / 2 * result.tf)[:, 0]
    assert np.all(np.abs(theta - np.pi / 2) <= 1.0 + 1e-6)
    # ... so on a dense grid the polynomial can only overshoot by a sliver between them.
    dense = result.control(np.linspace(0, result.tf, 1001))[:, 0]
    assert np.max(np.abs(dense - np.pi / 2)) <= 1.0 + 1e-3
    # The runtime parameter moves the target line without a rebuild.
    farther = ocp.solve(p=[17.0], warm_start=result.warm)
    assert farther.success and farther.tf > result.tf


def test_warm_start_converges_in_fewer_iterations():
    ocp = brachistochrone(20)
    cold = ocp.solve(guess=linear_guess(ocp))
    warm = ocp.solve(warm_start=cold.warm)
    assert cold.success and warm.success
    assert warm.iterations < cold.iterations
    assert warm.tf == pytest.approx(cold.tf, abs=1e-8)


def test_the_warm_solver_reuses_the_cold_solvers_derivatives_and_solves_the_same():
    # Differentiating the NLP is most of a solver's construction; the node builds both solvers
    # of every slot-ladder size at start-up, so the second takes the first one's functions.
    shared = brachistochrone(20)
    cold = shared.solve(guess=linear_guess(shared))
    warm = shared.solve(warm_start=cold.warm)
    for name in ("nlp_grad_f", "nlp_jac_g", "nlp_hess_l"):
        assert hash(shared._solver(True).get_function(name)) == hash(
            shared._solver(False).get_function(name))
    # The same answers as a warm solver that differentiated the NLP itself.
    alone = brachistochrone(20)
    alone_warm = alone.solve(warm_start=cold.warm)
    assert warm.iterations == alone_warm.iterations
    assert np.allclose(warm.warm.z, alone_warm.warm.z, rtol=0.0, atol=1e-12)


def test_shift_reinterpolates_the_polynomial():
    ocp = double_integrator(8)
    result = ocp.solve()
    start = ocp.shift(result, dt=0.25, tf=0.75)
    tf, x, u = ocp.unpack(start.z)
    assert tf == 0.75
    t_new = 0.25 + (ocp.tau + 1) / 2 * 0.75
    np.testing.assert_allclose(x[:, 0], 3 * t_new**2 - 2 * t_new**3, atol=1e-9)
    np.testing.assert_allclose(u[:, 0], 6 - 12 * t_new, atol=1e-8)


def test_misuse_raises_value_error_with_guidance():
    ocp = double_integrator(4)
    with pytest.raises(ValueError, match="p must have 0 entries"):
        ocp.solve(p=[1.0])
    with pytest.raises(ValueError, match="degree"):
        PseudospectralOCP(ocp.problem, 1, ocp.default_bounds)
    bad = OCPBounds(x_lb=[0, 0], x_ub=[1, 1], u_lb=[-1], u_ub=[1], tf_lb=2.0, tf_ub=1.0)
    with pytest.raises(ValueError, match="tf_lb <= tf_ub"):
        ocp.solve(bounds=bad)


def bang_bang(n: int, check_points: int, n_q: int = 1) -> PseudospectralOCP:
    """Rest-to-rest minimum time from 0 to 1 with |u| <= 1 (tf = 2), plus per-point caps."""
    problem = OCPDefinition(
        n_x=2,
        n_u=1,
        n_p=n_q * (n + 1 + n * check_points),
        dynamics=lambda x, u, p: ca.vertcat(x[1], u[0]),
        mayer=lambda x0, xf, tf, p: tf,
        point=lambda x, u, q: x[0] - q[0],  # position <= this point's cap
        n_q=n_q,
    )
    bounds = OCPBounds(
        x_lb=[-10, -10], x_ub=[10, 10], u_lb=[-1], u_ub=[1], tf_lb=0.1, tf_ub=20,
        x0_lb=[0, 0], x0_ub=[0, 0], xf_lb=[1, 0], xf_ub=[1, 0],
    )
    return PseudospectralOCP(problem, n, bounds, check_points=check_points)


def test_point_constraints_take_a_row_of_parameters_per_point():
    ocp = bang_bang(16, 1)
    taus = ocp.point_taus
    assert taus.shape == (17 + 16,) and ocp.point_matrix.shape == (33, 17)
    free = ocp.solve(np.full(taus.size, 10.0), guess=OCPGuess(2.0, np.zeros((17, 2)),
                                                              np.zeros((17, 1))))
    assert free.success and free.tf == pytest.approx(2.0, abs=0.05)
    # Cap the position at 0.3 over the first half of the (normalised) time (the free optimum is
    # at 0.5 by then): slower, and every
    # constrained point obeys its own cap.
    caps = np.where(taus < 0.0, 0.3, 10.0)
    capped = ocp.solve(caps, warm_start=free.warm)
    assert capped.success, capped.status
    assert capped.tf > free.tf + 0.1
    positions = ocp.point_matrix @ capped.x[:, 0]
    assert np.all(positions <= caps + 1e-6)
    assert np.max(positions[taus < 0.0]) == pytest.approx(0.3, abs=1e-4)
