"""Linearization at an equilibrium: sympy A vs finite differences, RK4 order, stability verdicts."""

import numpy as np
import pytest
import sympy as sp

from ikcourse.linearization import (jacobian_of, lambdify_system, linearize, pendulum, rk4,
                                    simulate_linear, stability)


def test_pendulum_A_matches_hand_derivation_and_finite_differences():
    m, l, g, b = 2.0, 0.5, 9.81, 0.3
    x, f = pendulum(m, l, g, b)
    fun = lambdify_system(f, x)
    for x0, sign in [((0.0, 0.0), -1), ((np.pi, 0.0), +1)]:
        A = linearize(f, x, x0)
        np.testing.assert_allclose(A, [[0.0, 1.0], [sign * g / l, -b / (m * l**2)]], atol=1e-12)
        h = 1e-6
        fd = np.column_stack([(fun(np.add(x0, e * h)) - fun(np.subtract(x0, e * h))) / (2 * h)
                              for e in np.eye(2)])
        np.testing.assert_allclose(fd, A, atol=1e-6)


def test_stability_of_hanging_and_upright():
    x, f = pendulum(b=0.5)
    ev_h, v_h = stability(linearize(f, x, [0.0, 0.0]))
    ev_u, v_u = stability(linearize(f, x, [np.pi, 0.0]))
    assert v_h == "asymptotically stable" and v_u == "unstable"
    # λ² + 0.5 λ + 9.81 = 0 and λ² + 0.5 λ − 9.81 = 0
    np.testing.assert_allclose(ev_h, np.roots([1, 0.5, 9.81])[np.argsort(np.roots([1, 0.5, 9.81]).imag)])
    np.testing.assert_allclose(sorted(ev_u.real), sorted(np.roots([1, 0.5, -9.81])))
    x0, f0 = pendulum(b=0.0)
    assert stability(linearize(f0, x0, [0.0, 0.0]))[1] == "inconclusive"
    assert stability(linearize(f0, x0, [np.pi, 0.0]))[1] == "unstable"


def test_linearize_rejects_a_non_equilibrium_and_bad_input():
    x, f = pendulum()
    with pytest.raises(ValueError, match="not an equilibrium"):
        linearize(f, x, [1.0, 0.0])
    A = linearize(f, x, [1.0, 0.0], check_equilibrium=False)
    assert A[1, 0] == pytest.approx(-9.81 * np.cos(1.0))
    with pytest.raises(ValueError, match="x0"):
        linearize(f, x, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="x0"):
        linearize(f, x, [np.nan, 0.0])
    for bad, name in [(dict(m=0.0), "m"), (dict(l=-1.0), "l"), (dict(b=-0.1), "b"), (dict(g="9"), "g")]:
        with pytest.raises(ValueError, match=name):
            pendulum(**bad)
    with pytest.raises(ValueError, match="A"):
        stability(np.ones((2, 3)))
    with pytest.raises(ValueError, match="t"):
        rk4(lambda z: z, [1.0], [0.0, 1.0, 0.5])


def test_rk4_is_fourth_order_and_batched():
    errs = []
    for N in (10, 20, 40):
        X = rk4(lambda z: np.stack([z[..., 1], -z[..., 0]], axis=-1), [[1.0, 0.0], [0.0, 2.0]],
                np.linspace(0, 2.0, N + 1))
        exact = np.array([[np.cos(2.0), -np.sin(2.0)], [2 * np.sin(2.0), 2 * np.cos(2.0)]])
        assert X.shape == (N + 1, 2, 2)
        errs.append(np.abs(X[-1] - exact).max())
    orders = np.log2(np.array(errs[:-1]) / errs[1:])
    assert np.all((orders > 3.8) & (orders < 4.3)), orders


def test_linear_and_nonlinear_agree_for_small_and_differ_for_large_deviation():
    x, f = pendulum(b=0.5)
    A = linearize(f, x, [0.0, 0.0])
    t = np.linspace(0, 5, 1001)
    fun = lambdify_system(f, x)
    small = np.abs(rk4(fun, [0.05, 0.0], t) - simulate_linear(A, [0, 0], [0.05, 0.0], t))[:, 0].max()
    large = np.abs(rk4(fun, [2.5, 0.0], t) - simulate_linear(A, [0, 0], [2.5, 0.0], t))[:, 0].max()
    assert small < 1e-4 * 0.05 * 10 and large > 0.5
    # relative error grows with the amplitude roughly as amplitude² (the sin θ − θ ≈ −θ³/6 term)
    def rel(a):
        return np.abs(rk4(fun, [a, 0.0], t) - simulate_linear(A, [0, 0], [a, 0.0], t))[:, 0].max() / a
    assert 3 < rel(0.2) / rel(0.1) < 5


def test_jacobian_of_is_symbolic():
    th, om = sp.symbols("theta omega", real=True)
    J = jacobian_of(sp.Matrix([om, -sp.sin(th) * om]), sp.Matrix([th, om]))
    assert sp.simplify(J - sp.Matrix([[0, 1], [-sp.cos(th) * om, -sp.sin(th)]])) == sp.zeros(2, 2)
