"""Linearization of a nonlinear ODE ẋ = f(x) at an operating point, and fixed-step RK4.

The lecture's last slide, "Taylor-based linearization at an operating point — Jacobian", is
the same first-order Taylor step as Δx = J Δθ, applied to a differential equation: at an
equilibrium x₀ (f(x₀) = 0)

    ẋ = f(x) ≈ f(x₀) + A (x − x₀) = A (x − x₀),     A = ∂f/∂x at x₀,

and the eigenvalues of A decide local stability (Lyapunov's indirect method): all real
parts < 0 → asymptotically stable; some real part > 0 → unstable; otherwise (a real part
= 0, none > 0) the linearization alone cannot tell.

The example system is a damped pendulum — equally, a 1-link arm of mass m at distance l
with joint friction b under gravity — with the angle θ measured from hanging straight down:

    m l² θ̈ = −m g l sin θ − b θ̇,   state x = (θ, ω),   equilibria θ = 0 (hanging), θ = π (upright).

(In the course's arm convention the link angle from the x axis is θ − π/2.)
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike

from ikcourse._validate import as_float_array, positive_float

STABILITY: tuple[str, ...] = ("asymptotically stable", "unstable", "inconclusive")


def pendulum(m: float = 1.0, l: float = 1.0, g: float = 9.81, b: float = 0.5
             ) -> tuple[sp.Matrix, sp.Matrix]:
    """The damped pendulum (1-link arm under gravity) as sympy state and right-hand side.

    Parameters
    ----------
    m, l, g : float
        Mass (> 0), length (> 0), gravity (≥ 0).
    b : float
        Viscous joint friction (≥ 0; 0 is the undamped pendulum).

    Returns
    -------
    x : sympy.Matrix, shape (2, 1)
        The state symbols ``(θ, ω)``.
    f : sympy.Matrix, shape (2, 1)
        ``(ω, −(g/l) sin θ − b/(m l²) ω)``.

    Examples
    --------
    >>> x, f = pendulum(b=0.0)
    >>> f.T
    Matrix([[omega, -9.81*sin(theta)]])
    """
    m = positive_float(m, "m")
    l = positive_float(l, "l")
    g = positive_float(g, "g", allow_zero=True)
    b = positive_float(b, "b", allow_zero=True)
    theta, omega = sp.symbols("theta omega", real=True)
    accel = -sp.Float(g / l) * sp.sin(theta)
    if b > 0:
        accel -= sp.Float(b / (m * l ** 2)) * omega
    f = sp.Matrix([omega, accel])
    return sp.Matrix([theta, omega]), f


def jacobian_of(f: sp.Matrix, x: sp.Matrix) -> sp.Matrix:
    """The symbolic Jacobian ``∂f/∂x`` (sympy).

    Examples
    --------
    >>> x, f = pendulum(b=0.0)
    >>> jacobian_of(f, x).tolist()
    [[0, 1], [-9.81*cos(theta), 0]]
    """
    return sp.Matrix(f).jacobian(sp.Matrix(x))


def linearize(f: sp.Matrix, x: sp.Matrix, x0: ArrayLike, *, check_equilibrium: bool = True,
              tol: float = 1e-9) -> np.ndarray:
    """The matrix A of ``ẋ ≈ A (x − x₀)``: the Jacobian of f evaluated at the operating point.

    Parameters
    ----------
    f, x : sympy.Matrix, shape (d, 1)
    x0 : array_like, shape (d,)
        The operating point.
    check_equilibrium : bool
        Raise ``ValueError`` if ``‖f(x0)‖ > tol`` (then ẋ ≈ f(x₀) + A (x − x₀) has a constant
        term and x₀ is not a rest point; pass False to get A anyway).

    Returns
    -------
    numpy.ndarray, shape (d, d)

    Examples
    --------
    >>> x, f = pendulum(b=0.5)
    >>> linearize(f, x, [np.pi, 0.0]).round(4).tolist()      # upright: +g/l
    [[0.0, 1.0], [9.81, -0.5]]
    """
    x = sp.Matrix(x)
    x0 = as_float_array(x0, "x0", last_dim=len(x))
    if x0.ndim != 1:
        raise ValueError(f"x0 must have shape ({len(x)},), got {x0.shape}")
    subs = dict(zip(list(x), x0.tolist()))
    if check_equilibrium:
        f0 = np.array(sp.Matrix(f).subs(subs).evalf(), dtype=float).reshape(-1)
        if np.linalg.norm(f0) > tol:
            raise ValueError(f"x0 is not an equilibrium: f(x0) = {np.round(f0, 6).tolist()} != 0 "
                             "(pass check_equilibrium=False to linearize anyway)")
    A = jacobian_of(f, x).subs(subs).evalf()
    return np.array(A, dtype=float)


def lambdify_system(f: sp.Matrix, x: sp.Matrix) -> Callable[[np.ndarray], np.ndarray]:
    """A vectorized numpy function ``fun(X)`` of states ``X`` shape (..., d) → ẋ shape (..., d).

    Examples
    --------
    >>> x, f = pendulum(b=0.0)
    >>> fun = lambdify_system(f, x)
    >>> fun(np.array([[np.pi / 2, 0.0], [0.0, 2.0]])).round(4).tolist()
    [[0.0, -9.81], [2.0, -0.0]]
    """
    x = sp.Matrix(x)
    raw = sp.lambdify(list(x), list(sp.Matrix(f)), "numpy")

    def fun(X: np.ndarray) -> np.ndarray:
        X = np.asarray(X, dtype=float)
        cols = [np.broadcast_to(np.asarray(c, dtype=float), X.shape[:-1])
                for c in raw(*np.moveaxis(X, -1, 0))]
        return np.stack(cols, axis=-1)

    return fun


def rk4(fun: Callable[[np.ndarray], np.ndarray], x0: ArrayLike, t: ArrayLike) -> np.ndarray:
    """Integrate ``ẋ = fun(x)`` with the classical fixed-step 4th-order Runge-Kutta method.

    Parameters
    ----------
    fun : callable
        ``fun(X)`` with ``X`` of shape (..., d), returning the same shape (autonomous system).
    x0 : array_like, shape (..., d)
        Initial state(s); a batch is integrated at once.
    t : array_like, shape (N+1,)
        Increasing times (the steps t[k+1] − t[k] may differ).

    Returns
    -------
    numpy.ndarray, shape (N+1,) + x0.shape

    Examples
    --------
    >>> X = rk4(lambda x: -x, [1.0], np.linspace(0.0, 1.0, 11))   # ẋ = −x, exact e^{−t}
    >>> bool(abs(X[-1, 0] - np.exp(-1.0)) < 1e-6)
    True
    """
    x = as_float_array(x0, "x0", ndim_min=1)
    t = as_float_array(t, "t")
    if t.ndim != 1 or t.size < 1:
        raise ValueError(f"t must be a 1-D array of times, got shape {t.shape}")
    h = np.diff(t)
    if np.any(h <= 0):
        raise ValueError("t must be strictly increasing")
    out = np.empty((t.size,) + x.shape)
    out[0] = x
    for k, dt in enumerate(h):
        k1 = fun(x)
        k2 = fun(x + 0.5 * dt * k1)
        k3 = fun(x + 0.5 * dt * k2)
        k4 = fun(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[k + 1] = x
    return out


def simulate_linear(A: ArrayLike, x_eq: ArrayLike, x0: ArrayLike, t: ArrayLike) -> np.ndarray:
    """RK4 simulation of the linearized system ``ẋ = A (x − x_eq)`` (returns x, not x − x_eq).

    Examples
    --------
    >>> X = simulate_linear([[0.0, 1.0], [-1.0, 0.0]], [0.0, 0.0], [1.0, 0.0], np.linspace(0, np.pi, 201))
    >>> (X[-1].round(6) + 0.0).tolist()                 # half a period of cos t
    [-1.0, 0.0]
    """
    A = as_float_array(A, "A", ndim_min=2)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"A must be a square matrix, got shape {A.shape}")
    xe = as_float_array(x_eq, "x_eq", last_dim=A.shape[0])
    x0 = as_float_array(x0, "x0", last_dim=A.shape[0])
    return rk4(lambda x: (x - xe) @ A.T, x0, t)


def stability(A: ArrayLike, *, tol: float = 1e-12) -> tuple[np.ndarray, str]:
    """Eigenvalues of A and what they say about the equilibrium (Lyapunov's indirect method).

    Returns
    -------
    eigenvalues : numpy.ndarray of complex, shape (d,)
        Sorted by real part, then imaginary part.
    verdict : str
        ``"asymptotically stable"`` (all Re λ < −tol), ``"unstable"`` (some Re λ > tol), or
        ``"inconclusive"`` (some Re λ ≈ 0: the nonlinear terms decide).

    Examples
    --------
    >>> ev, verdict = stability([[0.0, 1.0], [-9.81, -0.5]])
    >>> verdict, ev.real.round(4).tolist()
    ('asymptotically stable', [-0.25, -0.25])
    >>> stability([[0.0, 1.0], [-9.81, 0.0]])[1]          # undamped: ±3.13i
    'inconclusive'
    """
    A = as_float_array(A, "A", ndim_min=2)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"A must be a square matrix, got shape {A.shape}")
    ev = np.linalg.eigvals(A).astype(complex)
    ev = ev[np.lexsort((ev.imag, ev.real))]
    if np.all(ev.real < -tol):
        return ev, "asymptotically stable"
    if np.any(ev.real > tol):
        return ev, "unstable"
    return ev, "inconclusive"
