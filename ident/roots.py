"""Roots of polynomials in a three-term orthonormal basis, for many orders at once.

Conventions
-----------
The basis ``q_0, q_1, ...`` obeys the three-term recurrence of a tridiagonal Hessenberg matrix
``H`` (diagonal ``alpha``, sub-diagonal ``beta``, super-diagonal ``gamma``)::

    z q_k = gamma_{k-1} q_{k-1} + alpha_k q_k + beta_k q_{k+1}      (gamma_{-1} q_{-1} = 0)

and the polynomial of degree m is ``D(z) = sum_{k<=m} c_k q_k(z)``. The RFP's denominator basis
is such a basis: orthonormal real-coefficient polynomials on points of the imaginary axis,
where multiplication by ``z`` is skew-adjoint, so ``alpha = 0`` and ``gamma = -beta``
(:mod:`ident.rfp` keeps its full Arnoldi matrix, whose entries above the super-diagonal are
round-off, 2e-15 of its largest on the samples; :meth:`ident.rfp.RFPSystem.recurrence` checks
that).

Why written here. The roots of D are the eigenvalues of its comrade matrix (tridiagonal plus
one column), which LAPACK's QR iterations find in O(m^3) without using that structure; over a
stabilization diagram of 30 orders up to 60 that is a third of the whole fit. numpy and scipy
have no structured root solver for orthogonal-polynomial bases. The Ehrlich-Aberth iteration
costs O(m^2) a sweep: each root is corrected by Newton's step ``D/D'`` (the recurrence
evaluates D and D' in O(m)) deflated by all other roots. Between orders of a diagram most roots
barely move, so each order starts from the roots of the order before (plus new starting points
for the extra ones) and needs 4 to 9 sweeps. A root that has converged is frozen; the others
are corrected one after another with the latest positions of the rest (Gauss-Seidel), after
their Newton ratios have been evaluated in one batch, so that the recurrence runs as vector
instructions over the roots. On the sample hammer
tests the 30 orders take about 0.7 ms against 5 ms for LAPACK, and the roots agree with
LAPACK's unpolished eigenvalues to 7e-14 relative (tests/ident/test_roots.py).

Two methods, the same roots. ``compiled``: the Aberth iteration, compiled by numba
(:mod:`ident._roots_kernel`; a Python loop over 60 roots and 60 degrees would be a thousand
times slower, and numpy's vector operations at this size are all call overhead); an order
whose roots do not all converge within ``max_iter`` sweeps (a multiple root converges only
linearly, a zero in the recurrence's ``beta`` makes NaN) is solved as by ``lapack`` instead,
so the result never depends on the iteration's luck; the next order then starts afresh.
``lapack``: the eigenvalues of the comrade matrix (good to about 1e-13 relative, the matrix's
own conditioning), polished by two Newton steps on the polynomial evaluated by the kernel's
recurrence, which brings them to the polynomial's rounding level, where Aberth's roots are:
the two methods agree to about 3e-15 relative in the band (tests/ident/test_roots.py), which
moves a mode's spread across orders (a difference of nearly equal numbers, and the
Sanathanan-Koerner weights carry a pole's error divided by its damping) by about 1e-7 of
itself. The default is ``$WRISTSHOCK_ROOTS``, else ``compiled`` when numba is installed; the
command line runs with ``lapack`` (``wristshock.cli``): numba's import and the kernel's load
cost about a second a process, and its first compilation several, against milliseconds
saved in one identification.
"""

from __future__ import annotations

import contextlib
import functools
import importlib.util
import os
from typing import NamedTuple

import numpy as np
from scipy.linalg.lapack import dgeev as _dgeev

# a root has converged when its last correction is below this fraction of its size (Newton's
# convergence is quadratic at a simple root, so the root is then good to round-off), or when D
# at it is at the level of its own rounding error
TOL_STEP = 1e-12
MAX_ITER = 100
METHODS = ("compiled", "lapack")
METHOD_ENV = "WRISTSHOCK_ROOTS"
# LAPACK's eigenvalues are good to about 1e-13 relative (the comrade matrix's conditioning);
# two Newton steps on the polynomial bring them to its own rounding level, where the kernel's
# roots are (they then agree to about 1e-15); a larger step would be a move to another root
POLISH_STEPS = 2
POLISH_MAX_STEP = 1e-6


class Roots(NamedTuple):
    """The roots of each order, and how they were found."""

    roots: list  # of complex arrays, one per order, in the basis's variable
    converged: np.ndarray  # (n_orders,) True: Aberth's roots; False: LAPACK's eigenvalues
    sweeps: np.ndarray  # (n_orders,) Aberth sweeps spent on each order


def comrade_matrix(alpha, beta, gamma, coefs) -> np.ndarray:
    """The comrade matrix of ``D = sum c_k q_k`` (Fortran order): its eigenvalues are D's roots.

    Parameters
    ----------
    alpha, beta, gamma : array_like of float
        The recurrence (module notes): ``alpha`` and ``beta`` at least m long, ``gamma`` at
        least m - 1.
    coefs : (m+1,) array_like of float
        The coefficients ``c_0 .. c_m`` of D, ``c_m`` non-zero.

    Returns
    -------
    (m, m) ndarray of float
        The matrix, in Fortran order for LAPACK; its eigenvalues are in the basis's own
        (scaled, dimensionless) variable.
    """
    c = np.asarray(coefs, float)
    m = c.size - 1
    mat = np.zeros((m, m), order="F")
    idx = np.arange(m)
    mat[idx, idx] = np.asarray(alpha, float)[:m]
    mat[idx[1:], idx[:-1]] = np.asarray(beta, float)[: m - 1]
    mat[idx[:-1], idx[1:]] = np.asarray(gamma, float)[: m - 1]
    mat[:, m - 1] -= float(beta[m - 1]) * c[:m] / c[m]
    return mat


def _lapack_roots(alpha, beta, gamma, coefs) -> np.ndarray:
    mat = comrade_matrix(alpha, beta, gamma, coefs)
    wr, wi, _, _, info = _dgeev(mat, compute_vl=0, compute_vr=0)
    return wr + 1j * wi if info == 0 else np.linalg.eigvals(mat)


def default_method() -> str:
    """The method :func:`three_term_roots` uses when none is given: ``$WRISTSHOCK_ROOTS``
    (``compiled`` or ``lapack``), else ``compiled`` when numba is installed."""
    name = os.environ.get(METHOD_ENV, "auto")
    if name == "auto":
        return "compiled" if _numba_installed() else "lapack"
    if name not in METHODS:
        raise ValueError(f"${METHOD_ENV} must be one of {('auto',) + METHODS}, got {name!r}")
    return name


@functools.cache
def _numba_installed() -> bool:
    return importlib.util.find_spec("numba") is not None


@contextlib.contextmanager
def method_for_this_run(name: str):
    """Make ``name`` the default method inside the block (a context manager).

    Unless ``$WRISTSHOCK_ROOTS`` is set already (the user's choice wins). Kept in the
    environment, so that worker processes started inside the block use it too.

    Parameters
    ----------
    name : {"compiled", "lapack"}
        The method for :func:`three_term_roots` inside the block.

    Yields
    ------
    None
        The block runs with ``$WRISTSHOCK_ROOTS`` set to ``name`` (unset again after it).

    Raises
    ------
    ValueError
        ``name`` is not one of ``METHODS``.
    """
    if name not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {name!r}")
    if METHOD_ENV in os.environ:
        yield
        return
    os.environ[METHOD_ENV] = name
    try:
        yield
    finally:
        os.environ.pop(METHOD_ENV, None)


def newton_ratios(alpha, beta, gamma, coefs, z) -> np.ndarray:
    """``D(z) / D'(z)`` at each ``z[i]`` for ``D = sum_k coefs[i, k] q_k`` (one row a point).

    The recurrence exactly as the compiled kernel writes it (multiplied by ``1 / beta_k``),
    so that both evaluate the same polynomial. Where the recurrence overflows the ratio is
    not finite (such a root lies far outside the band).

    Parameters
    ----------
    alpha, beta, gamma : array_like of float
        The recurrence: diagonal, sub-diagonal and super-diagonal of the basis's Hessenberg
        matrix (module notes).
    coefs : (n_points, m+1) array_like of float
        The coefficients of each point's polynomial, one row a point.
    z : (n_points,) array_like of complex
        The points, in the basis's variable.

    Returns
    -------
    (n_points,) ndarray of complex
        The Newton step ``D(z) / D'(z)`` at each point; not finite where the recurrence
        overflows or a ``beta`` is 0.
    """
    z = np.asarray(z, complex)
    coefs = np.asarray(coefs, float)
    top = coefs.shape[1] - 1
    q_prev = np.zeros_like(z)
    q = np.ones_like(z)
    dq_prev = np.zeros_like(z)
    dq = np.zeros_like(z)
    p = coefs[:, 0] * q
    dp = np.zeros_like(z)
    with np.errstate(all="ignore"):  # a zero beta or an overflow: a ratio that is not finite
        inv_beta = 1.0 / np.asarray(beta, float)[:top]
        for k in range(top):
            g = float(gamma[k - 1]) if k else 0.0
            zk = z - float(alpha[k])
            q_next = (zk * q - g * q_prev) * inv_beta[k]
            dq_next = (q + zk * dq - g * dq_prev) * inv_beta[k]
            q_prev, q, dq_prev, dq = q, q_next, dq, dq_next
            p += coefs[:, k + 1] * q
            dp += coefs[:, k + 1] * dq
        return p / dp


def polish(alpha, beta, gamma, coefs, z, *, steps: int = POLISH_STEPS) -> np.ndarray:
    """``steps`` Newton steps from each root ``z[i]`` of its polynomial (a new array).

    The polynomial of ``z[i]`` is ``sum_k coefs[i, k] q_k``. A step is taken only where it is
    finite and smaller than ``POLISH_MAX_STEP`` of the root, so that a root is refined, never
    moved to another.

    Parameters
    ----------
    alpha, beta, gamma : array_like of float
        The recurrence: diagonal, sub-diagonal and super-diagonal of the basis's Hessenberg
        matrix (module notes).
    coefs : (n_roots, m+1) array_like of float
        The coefficients of each root's polynomial, one row a root.
    z : (n_roots,) array_like of complex
        The roots to polish, in the basis's variable.
    steps : int, optional
        The number of Newton steps (default ``POLISH_STEPS``, 2).

    Returns
    -------
    (n_roots,) ndarray of complex
        The polished roots (``z`` is not changed).
    """
    z = np.array(z, complex)
    for _ in range(int(steps)):
        step = newton_ratios(alpha, beta, gamma, coefs, z)
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(step) & (np.abs(step) <= POLISH_MAX_STEP * np.abs(z))
        z[ok] -= step[ok]
    return z


def three_term_roots(alpha, beta, gamma, coefs, orders, *, method: str | None = None,
                     tol: float = TOL_STEP, max_iter: int = MAX_ITER) -> Roots:
    """The roots of ``sum_{k<=m} coefs[i, k] q_k`` for each order ``m = orders[i]``.

    Parameters
    ----------
    alpha, beta, gamma : array_like of float
        The recurrence (see the module notes), at least ``max(orders)`` long.
    coefs : (n_orders, >= max(orders)+1) array_like of float
        Finite real coefficients, order i in row i (zero-padded beyond its degree), with a
        non-zero leading one ``coefs[i, m]``.
    orders : sequence of int
        Ascending orders, each >= 1 (each warm-starts the next; any sequence is accepted).
    method : {"compiled", "lapack"}, optional
        ``compiled`` (the Aberth kernel) or ``lapack`` (polished eigenvalues); default
        :func:`default_method`. Both give the same roots to round-off (see the notes).
    tol : float, optional
        The Aberth iteration's convergence test: a correction below this fraction of the
        root (default ``TOL_STEP``, 1e-12).
    max_iter : int, optional
        The most Aberth sweeps an order may take before it is solved by LAPACK (default
        ``MAX_ITER``, 100).

    Returns
    -------
    Roots
        :class:`Roots`: the roots of each order (complex, in the basis's variable; a root
        whose imaginary part is round-off is returned real, as LAPACK would), True where the
        Aberth iteration converged and False where LAPACK's eigenvalues were used instead,
        and the sweeps spent.

    Raises
    ------
    ValueError
        An unknown method, an order below 1, coefficients of the wrong shape or not finite,
        a leading coefficient of 0, or a recurrence too short.
    """
    method = default_method() if method is None else method
    if method not in METHODS:
        raise ValueError(f"three_term_roots: method must be one of {METHODS}, got {method!r}")
    orders = np.asarray(orders, dtype=np.int64).ravel()
    coefs = np.ascontiguousarray(coefs, dtype=float)
    if orders.size == 0:
        return Roots([], np.zeros(0, bool), np.zeros(0, np.int64))
    top = int(orders.max())
    if orders.min() < 1:
        raise ValueError(f"three_term_roots: orders must be >= 1, got {orders.min()}")
    if coefs.ndim != 2 or coefs.shape[0] != orders.size or coefs.shape[1] < top + 1:
        raise ValueError(f"three_term_roots: coefs must be ({orders.size}, >= {top + 1}), "
                         f"got {coefs.shape}")
    rec = [np.ascontiguousarray(np.asarray(v, float)[:top]) for v in (alpha, beta, gamma)]
    if min(v.size for v in rec) < top:
        raise ValueError(f"three_term_roots: the recurrence must be at least {top} long")
    used = np.arange(coefs.shape[1])[None, :] <= orders[:, None]  # each order's own columns
    bad = np.flatnonzero(~np.all(np.isfinite(coefs) | ~used, axis=1))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"three_term_roots: the coefficients of order {orders[i]} (row {i}) "
                         "are not all finite")
    zero = np.flatnonzero(coefs[np.arange(orders.size), orders] == 0)
    if zero.size:
        i = int(zero[0])
        raise ValueError(f"three_term_roots: the leading coefficient of order {orders[i]} (row "
                         f"{i}) is 0; the polynomial is of lower degree")
    converged = np.zeros(orders.size, bool)
    sweeps = np.zeros(orders.size, np.int64)
    if method == "compiled":
        out = np.empty(int(orders.sum()), complex)
        from ident._roots_kernel import aberth_orders

        aberth_orders(*rec, coefs, orders, float(tol), int(max_iter), out, converged, sweeps)
        roots = np.split(_real_where_round_off(out), np.cumsum(orders)[:-1])
    else:
        roots = [np.zeros(0, complex)] * orders.size
    lapack = np.flatnonzero(~converged)
    if lapack.size:  # LAPACK's eigenvalues, polished in one batch over the orders
        z = np.concatenate([_lapack_roots(*rec, coefs[i, : orders[i] + 1]) for i in lapack])
        z = polish(*rec, np.repeat(coefs[lapack], orders[lapack], axis=0), z)
        parts = np.split(_real_where_round_off(z), np.cumsum(orders[lapack])[:-1])
        for i, part in zip(lapack, parts):
            roots[i] = part
    return Roots(roots, converged, sweeps)


def _real_where_round_off(z: np.ndarray) -> np.ndarray:
    """Roots whose imaginary part is round-off made real, as LAPACK returns them (in place)."""
    with np.errstate(invalid="ignore"):
        z.imag[np.abs(z.imag) <= 64 * np.finfo(float).eps * np.abs(z)] = 0.0
    return z
