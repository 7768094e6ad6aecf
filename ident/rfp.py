"""Global rational-fraction polynomial (RFP) fit: one denominator common to all FRFs.

Notes
-----
Model of FRF r (any kind, in the data's own units), with ``s = i w``::

    H_r(s) ~ N_r(s) / D(s),   D(s) = sum_k a_k q_k(s/w_s),   N_r(s) = sum_j b_rj p_j(s/w_s)

with real coefficients a, b_r, so that H(-i w) = conj(H(i w)). The poles are the roots of D,
common to all FRFs (Richardson and Formenti, IMAC 1982 and 1985). The linearised error
``N_r - H_r D`` is minimised in least squares over the band, with ``a_m = 1`` (m = model order
= degree of D = number of poles; the numerator has the same degree, which lets it carry the
residual terms of the modes outside the band).

Conditioning. The bases ``p_j`` and ``q_k`` are polynomials with real coefficients that are
orthonormal on the band's lines (and their mirror images on the negative axis) under the real
inner product ``<u, v> = Re sum_f w_f u_f conj(v_f)``: ``p`` with weight ``w_f``, ``q`` with
weight ``w_f sum_r |H_r(f)|^2``. That is Richardson and Formenti's Forsythe construction,
computed by Arnoldi with re-orthogonalisation (Brubeck, Nakatsukasa and Trefethen, "Vandermonde
with Arnoldi", SIAM Review 2021) instead of the three-term recurrence, which loses
orthogonality at high degree. The polynomials are never converted to the power basis: the roots
of D come from the eigenvalues of the confederate (Hessenberg) matrix of the ``q`` recurrence.
Orthonormal ``p`` eliminates each FRF's numerator analytically, leaving the small
``(m+1) x (m+1)`` common-denominator problem ``(I - sum_r X_r^T X_r) a = 0`` with
``X_r = Re(P^H W H_r Q)``; the per-FRF blocks ``X_r`` are built once for the highest order and
every lower order uses their leading sub-blocks (and cumulative sums of their products), so
a stabilization diagram over many orders costs little more than the highest order alone.

Accuracy at high order. The linearised error carries the factor ``|D|``, which varies by many
decades over the band at high order; one or more Sanathanan-Koerner re-weightings (lines
weighted by ``1/|D_prev|^2``, with the bases re-orthonormalised under that weight) remove it, so a
synthetic set with 40 modes comes back to 1e-9 at order 80 (tests/ident/test_rfp.py).

Speed. The FRFs are first replaced by their principal FRFs (real orthogonal combinations
that keep all but 1e-7 of the energy; a real combination of FRFs has the same denominator and
the common-denominator problem is invariant under such a mixing), so the cost grows with the
number of modes rather than the number of FRFs; the bases keep only the non-zero half of their
values (a real-coefficient orthogonal polynomial on the imaginary axis is even or odd).
Per diagram (orders 2 to 60 of a sample hammer test, 9 to 11 ms on one core) the time goes to
(i) the two real BLAS products that form all blocks ``X_r`` and the weighting before them,
about 2 ms; (ii) the roots of the 30 denominators, about 0.7 ms: the denominator basis obeys
a three-term recurrence (multiplication by ``s`` is skew-adjoint on the imaginary axis; the
Arnoldi matrix is tridiagonal to round-off, which :meth:`RFPSystem.recurrence` checks), so the
roots come from an Ehrlich-Aberth iteration in O(m^2) a sweep, warm-started from the order
before (:mod:`ident.roots`), instead of LAPACK's O(m^3) QR iterations on the colleague
matrices (5 ms; still the path when the basis is not three-term); (iii) the recurrences of
the numerator and denominator bases, run in one loop (:func:`orthonormal_bases`), about
1.3 ms. The roots of all orders are filtered in one pass, their numerators come from one
product, and the diagram and the mode selection are array operations over all orders and
clusters at once (:mod:`ident.stabilization`).

This module is plain numerics (no matplotlib); the estimator :class:`RFP` follows the
scikit-learn shape (``__init__`` stores, ``fit`` validates and returns ``self``, results end in
``_``).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd
from scipy.linalg.lapack import dgeev as _dgeev
from scipy.linalg.lapack import dgesv as _dgesv

from ident.frf import FRFSet, correct_poles
from ident.roots import Roots, three_term_roots


# the denominator basis counts as three-term when its Arnoldi matrix has nothing above the
# super-diagonal beyond this fraction of its largest entry: re-orthogonalisation leaves about
# 2e-15 there on the samples and 2e-14 at order 80; dropping entries this small moves a root
# by this fraction times its condition number, as round-off in the matrix itself would
RECURRENCE_RTOL = 1e-12


class RFPError(ValueError):
    """A bad RFP request: names the argument, the rule and the value."""


class NotFittedError(RFPError, AttributeError):
    """An RFP estimator used before ``fit``."""


# ---------------------------------------------------------------------------- bases
def parity_signs(n: int) -> np.ndarray:
    """s_k = (-1)^floor(k/2): ``i^k = s_k`` for even k and ``s_k i`` for odd k.

    Parameters
    ----------
    n : int
        The number of signs (k = 0 .. n-1).

    Returns
    -------
    (n,) ndarray of float
        ``s_k``, each 1 or -1.
    """
    k = np.arange(n)
    return np.where((k // 2) % 2 == 0, 1.0, -1.0)


def orthonormal_basis(z: np.ndarray, start: np.ndarray, rho: np.ndarray, degree: int):
    """Real-coefficient polynomials orthonormal on ``z`` (points on the imaginary axis).

    The inner product is ``<u, v> = Re sum_f rho_f u_f conj(v_f)`` on the *scaled* values
    ``u_k = start * q_k(z)`` (``start = sqrt(w)``, the square root of the line weights), so a
    weight with a huge range (the Sanathanan-Koerner weight ``1/|D|^2``) never under- or
    overflows.

    On the imaginary axis a real-coefficient polynomial orthogonal to all lower degrees has
    the parity of its degree, so ``u_k = i^k a_k`` with ``a_k`` real: the basis is kept as the
    real rows ``a`` (degree+1, n_points), multiplication by ``z = i y`` is ``a -> y a`` with
    the degree raised by one, and vectors of different parity are orthogonal by construction
    (Forsythe's recurrence, here with full re-orthogonalisation against the vectors of the
    same parity). Returns ``a``, ``hess`` (degree+1, degree) with ``z q_k = sum_j hess[j, k]
    q_j`` and the constant ``q0 = q_0``.

    Parameters
    ----------
    z : (n_points,) array_like of complex
        The points, on the imaginary axis (``s / w_s``, the scaled variable).
    start : (n_points,) array_like of float
        ``sqrt(w)``, the square root of the line weights.
    rho : (n_points,) array_like of float
        The inner product's weight ``rho_f``.
    degree : int
        The highest degree (fewer than ``2 n_points``).

    Returns
    -------
    a : (degree+1, n_points) ndarray of float
        The real rows of the scaled values.
    hess : (degree+1, degree) ndarray of float
        The Arnoldi (Hessenberg) matrix of the recurrence.
    q0 : float
        The constant ``q_0``.

    Raises
    ------
    RFPError
        Too few points for ``degree``, a point off the imaginary axis, or a basis that broke
        down.
    """
    a, hess, q0 = orthonormal_bases(z, start, np.asarray(rho, float)[None, :], degree)
    return a[0], hess[0], float(q0[0])


def orthonormal_bases(z: np.ndarray, start: np.ndarray, rhos: np.ndarray, degree: int):
    """:func:`orthonormal_basis` for several weights ``rhos`` (n_bases, n_points) at once.

    One pass over the degrees for all of them (the cost of the recurrence is mostly numpy's
    per-call overhead, so two bases cost little more than one); returns ``a`` (n_bases,
    degree+1, n_points), ``hess`` (n_bases, degree+1, degree) and ``q0`` (n_bases,).
    A basis whose Gram-Schmidt step lost much gets a second pass; the others then get it too
    (a second pass only makes a vector more orthogonal).

    Parameters
    ----------
    z : (n_points,) array_like of complex
        As :func:`orthonormal_basis`.
    start : (n_points,) array_like of float
        As :func:`orthonormal_basis`.
    rhos : (n_bases, n_points) array_like of float
        One inner-product weight a row (a 1-D array is one weight).
    degree : int
        As :func:`orthonormal_basis`.

    Returns
    -------
    a : (n_bases, degree+1, n_points) ndarray of float
        The real rows of each basis's scaled values.
    hess : (n_bases, degree+1, degree) ndarray of float
        Each basis's Arnoldi matrix.
    q0 : (n_bases,) ndarray of float
        Each basis's constant ``q_0``.

    Raises
    ------
    RFPError
        As :func:`orthonormal_basis`.
    """
    z = np.asarray(z, complex)
    start = np.asarray(start, float)
    rho = np.atleast_2d(np.asarray(rhos, float))
    n = z.size
    if 2 * n <= degree:
        raise RFPError(
            f"a polynomial basis of degree {degree} needs more than {degree // 2} frequency "
            f"lines, got {n}"
        )
    if np.any(z.real != 0):
        raise RFPError("orthonormal_basis expects points on the imaginary axis (s = i w)")
    y = z.imag
    nb = rho.shape[0]
    a = np.zeros((nb, degree + 1, n))
    coefs = np.zeros((nb, degree + 1, max(degree, 1)))  # Gram-Schmidt coefficients c_jk
    norms = np.zeros((nb, max(degree, 1)))
    q0 = 1.0 / np.sqrt(np.sum(rho * start**2, axis=1))
    a[:, 0] = q0[:, None] * start
    ru = np.empty((nb, n))
    with np.errstate(all="ignore"):  # a breakdown is reported below, after the loop
        for k in range(degree):
            lo = (k + 1) % 2
            u = a[:, k + 1]  # built in place; the rows lo, lo+2, ..., k+1 share its parity
            np.multiply(y, a[:, k], out=u)
            rows = a[:, lo:k + 2:2]
            basis = rows[:, :-1]
            np.multiply(rho, u, out=ru)
            # classical Gram-Schmidt; the product with the rows including u itself gives
            # the coefficients and <u, u> in one call
            c = np.matmul(rows, ru[:, :, None])[:, :, 0]
            norm0_sq = c[:, -1]
            coef = c[:, :-1]
            u -= np.matmul(coef[:, None, :], basis)[:, 0]
            # the norm of what is left, computed (not by Pythagoras, whose rounding costs the
            # order-80 test a factor of ten)
            np.multiply(rho, u, out=ru)
            norm_sq = np.vecdot(ru, u)
            if (norm_sq <= 0.25 * norm0_sq).any():  # Kahan-Parlett: cancellation, once more
                c2 = np.matmul(basis, ru[:, :, None])[:, :, 0]
                u -= np.matmul(c2[:, None, :], basis)[:, 0]
                coef = coef + c2
                np.multiply(rho, u, out=ru)
                norm_sq = np.vecdot(ru, u)
            norm = np.sqrt(norm_sq)
            coefs[:, lo:k + 1:2, k] = coef
            norms[:, k] = norm
            u /= norm[:, None]
    if degree:
        bad = ~(np.isfinite(norms) & (norms > 1e-300))
        if bad.any():
            k = int(np.flatnonzero(bad.any(axis=0))[0])
            raise RFPError(f"the polynomial basis broke down at degree {k + 1} (too few lines)")
    # z q_k = i^(k+1) (y a_k) = sum_j c_jk i^(k+1) a_j + ...: h_jk = i^(k+1-j) c_jk, real
    j, k = np.indices((degree + 1, max(degree, 1)))
    hess = coefs * np.where(((k + 1 - j) // 2) % 2 == 0, 1.0, -1.0)
    if degree:
        hess[:, np.arange(1, degree + 1), np.arange(degree)] = norms
    return a, hess, q0


def basis_values(a: np.ndarray) -> np.ndarray:
    """The complex scaled values ``u_k = i^k a_k`` (n_points, degree+1) of a parity basis.

    Parameters
    ----------
    a : (degree+1, n_points) ndarray of float
        The real rows of :func:`orthonormal_basis`.

    Returns
    -------
    (n_points, degree+1) ndarray of complex
        ``u_k`` in column k.
    """
    return (a * (1j ** np.arange(a.shape[0]))[:, None]).T


def evaluate_basis(hess: np.ndarray, q0: float, z: np.ndarray, degree: int) -> np.ndarray:
    """The orthonormal basis of :func:`orthonormal_basis` at new points ``z`` (n, degree+1).

    Parameters
    ----------
    hess : (>= degree+1, >= degree) array_like of float
        The basis's Arnoldi matrix.
    q0 : float
        The basis's constant ``q_0``.
    z : array_like of complex
        The points in the scaled variable ``s / w_s``, any shape (flattened to n).
    degree : int
        The highest degree wanted.

    Returns
    -------
    (n, degree+1) ndarray of complex
        ``q_k(z)`` in column k (the polynomials themselves, without the line weights'
        ``start``).
    """
    z = np.asarray(z, complex).ravel()
    out = np.empty((degree + 1, z.size), complex)  # by degree: each step reads whole rows
    out[0] = q0
    h = np.asarray(hess, float)
    for k in range(degree):
        v = out[k + 1]
        np.multiply(z, out[k], out=v)
        v -= h[: k + 1, k] @ out[: k + 1]
        v /= h[k + 1, k]
    return out.T


def hessenberg_eigvals(matrix: np.ndarray) -> np.ndarray:
    """Eigenvalues of a real square matrix.

    LAPACK ``geev`` without eigenvectors, as ``np.linalg.eigvals`` does, called directly: at
    small matrices numpy's checks cost a tenth of the time. (On an upper Hessenberg matrix
    geev's reduction step has nothing to do; the QR iterations are the cost.) Falls back to
    numpy when LAPACK reports no convergence.

    Parameters
    ----------
    matrix : (m, m) ndarray of float
        The matrix (Fortran order saves LAPACK a copy).

    Returns
    -------
    (m,) ndarray of complex
        Its eigenvalues.
    """
    wr, wi, _, _, info = _dgeev(matrix, compute_vl=0, compute_vr=0)
    if info != 0:
        return np.linalg.eigvals(matrix)
    return wr + 1j * wi


# ---------------------------------------------------------------------------- the system
@dataclass(frozen=True)
class RFPSystem:
    """The reduced normal-equation blocks of one FRF set and band, up to ``max_order``."""

    freq_hz: np.ndarray
    omega_scale: float
    p_hess: np.ndarray
    p_q0: float
    q_hess: np.ndarray
    q_q0: float
    x_blocks: np.ndarray  # (n_frf, max_order+1, max_order+1): Re(P^H W H_r Q)
    max_order: int
    n_frf: int
    line_weights: np.ndarray  # the weights of the lines in freq_hz (SK weights, or 1)
    gram_cum: np.ndarray | None = None  # [n] = sum_r X_r[:n+1]^T X_r[:n+1] (all orders at once)
    t_matrix: np.ndarray | None = None  # sum_r Re((H_r Q)^H W H_r Q); None: the identity
    bases: tuple | None = None  # the real parity rows of p and q (orthonormal_basis), for reuse

    def solve(self, order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Poles (rad/s, all roots of D), denominator a (order+1,), numerators b (n_frf, order+1).

        Parameters
        ----------
        order : int
            The model order m, 1 .. ``max_order``.

        Returns
        -------
        poles : (m,) ndarray of complex
            All roots of D in rad/s, of the (windowed) data: both half planes, unfiltered.
        a : (m+1,) ndarray of float
            The denominator's coefficients in the ``q`` basis, ``a_m = 1``.
        b : (n_frf, m+1) ndarray of float
            Each FRF's numerator coefficients in the ``p`` basis.

        Raises
        ------
        RFPError
            ``order`` outside 1 .. ``max_order``.
        """
        m = int(order)
        if not 1 <= m <= self.max_order:
            raise RFPError(f"order must be in 1..{self.max_order}, got {m}")
        a = self._denominator(m)
        # one order: LAPACK's polished roots whatever the default (the compiled kernel's gain
        # is the warm start from order to order in a diagram), so that the single fits of the
        # SK weights, the bootstrap and the hand-arm models are the same in Python and on the
        # command line
        roots = self.denominator_roots([m], a[None, :], method="lapack").roots[0]
        poles = roots * self.omega_scale
        b = self.x_blocks[:, : m + 1, : m + 1] @ a
        return poles, a, b

    def recurrence(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The denominator basis's three-term recurrence (alpha, beta, gamma) of
        :mod:`ident.roots`, or None when its Arnoldi matrix is not tridiagonal to round-off."""
        h = self.q_hess
        n = h.shape[1]
        scale = float(np.abs(h).max()) if h.size else 0.0
        if n == 0 or scale == 0.0:
            return None
        far = np.abs(np.triu(h[:n, :n], 2)).max(initial=0.0)
        if far > RECURRENCE_RTOL * scale:
            return None
        return np.diagonal(h).copy(), np.diagonal(h, -1).copy(), \
            np.append(np.diagonal(h, 1), 0.0)

    def denominator_roots(self, orders, denominators: np.ndarray, *,
                          method: str | None = None) -> Roots:
        """The roots (scaled variable) of the denominators (row i: order ``orders[i]``).

        With ``a_m = 1``: :func:`ident.roots.three_term_roots` over the three-term recurrence
        (``method`` as there), or LAPACK on the colleague matrix when the basis is not
        three-term (``converged`` all False, no sweeps).

        Parameters
        ----------
        orders : sequence of int
            The orders, each 1 .. ``max_order``.
        denominators : (n_orders, >= max(orders)+1) ndarray of float
            Row i the coefficients ``a`` of order ``orders[i]``, zero-padded.
        method : {"compiled", "lapack"}, optional
            As :func:`ident.roots.three_term_roots` (default its default).

        Returns
        -------
        ident.roots.Roots
            The roots of each order in ``s / omega_scale`` (multiply by ``omega_scale`` for
            rad/s), and how they were found.
        """
        rec = self.recurrence()
        if rec is not None:
            return three_term_roots(*rec, denominators, orders, method=method)
        roots = [hessenberg_eigvals(self._colleague(int(m), denominators[i, : m + 1]))
                 for i, m in enumerate(orders)]
        return Roots(roots, np.zeros(len(roots), bool), np.zeros(len(roots), np.int64))

    def _denominator(self, m: int) -> np.ndarray:
        """The denominator coefficients a (m+1,) with a_m = 1 at order m."""
        mat = -self.gram_cum[m, : m + 1, : m + 1]
        if self.t_matrix is None:
            mat.flat[:: m + 2] += 1.0
        else:
            mat += self.t_matrix[: m + 1, : m + 1]
        # LAPACK gesv directly (np.linalg.solve's checks cost more than the solve at these
        # sizes); a singular matrix: least squares
        _, _, a_low, info = _dgesv(mat[:m, :m], -mat[:m, m])
        if info != 0 or not np.all(np.isfinite(a_low)):
            a_low = np.linalg.lstsq(mat[:m, :m], -mat[:m, m], rcond=None)[0]
        a = np.empty(m + 1)
        a[:m] = a_low
        a[m] = 1.0
        return a

    def _colleague(self, m: int, a: np.ndarray) -> np.ndarray:
        """The confederate (upper Hessenberg) matrix of D = sum a_k q_k, scaled roots as
        eigenvalues (Fortran order, for LAPACK)."""
        colleague = np.array(self.q_hess[:m, :m], order="F")
        colleague[:, m - 1] -= self.q_hess[m, m - 1] * a[:m]
        return colleague

    def numerators_at(self, b: np.ndarray, poles: np.ndarray) -> np.ndarray:
        """N_r(poles) (n_frf, n_poles): proportional to the residues, so the modal vector.

        Parameters
        ----------
        b : (n_frf, m+1) ndarray of float
            The numerators' coefficients of one order (:meth:`solve`).
        poles : (n_poles,) array_like of complex
            Poles in rad/s.

        Returns
        -------
        (n_frf, n_poles) ndarray of complex
            Each FRF's numerator at each pole, in the data's unit.
        """
        n = b.shape[1] - 1
        basis = evaluate_basis(self.p_hess, self.p_q0, np.asarray(poles) / self.omega_scale, n)
        return b @ basis.T


def build_system(frfs: FRFSet, max_order: int, *, line_weights: np.ndarray | None = None,
                 frf_weights: np.ndarray | None = None,
                 reuse: "RFPSystem | None" = None) -> RFPSystem:
    """Bases and blocks for ``frfs`` (already cut to the band) up to ``max_order``.

    ``line_weights`` (n_freq,) weight the equations of each line (default 1);
    ``frf_weights`` (n_frf,) scale each FRF. ``reuse``: take the bases (and line weights) of
    another system on the same lines (a bootstrap replicate of its data), so that only the
    blocks are formed; the denominator basis is then not exactly orthonormal for these data
    and the Gram matrix ``t_matrix`` is kept.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs, cut to the band, all lines above 0 Hz.
    max_order : int
        The highest order the system serves.
    line_weights : (n_freq,) array_like of float, optional
        The lines' weights (default 1).
    frf_weights : (n_frf,) array_like of float, optional
        The FRFs' scale factors (default 1).
    reuse : RFPSystem, optional
        A system on the same lines, of at least ``max_order``, whose bases to take.

    Returns
    -------
    RFPSystem
        The bases and blocks; without ``reuse``, on the lines where every FRF and the
        weight are finite (the others are dropped).

    Raises
    ------
    RFPError
        No lines, a line at or below 0 Hz, a ``reuse`` that does not fit, or a basis that
        broke down.
    """
    freq = frfs.freq_hz
    if freq.size == 0 or freq[0] <= 0:
        raise RFPError("the FRF set must have lines, all above 0 Hz, to fit")
    max_order = int(max_order)
    h = frfs.frf
    if frf_weights is not None:
        h = h * np.asarray(frf_weights, float)[:, None]
    if reuse is not None:
        if reuse.bases is None or reuse.freq_hz.size != freq.size or max_order > reuse.max_order:
            raise RFPError("reuse needs a system on the same lines, of at least this order")
        vp, vq = (b[: max_order + 1] for b in reuse.bases)
        p_hess, p_q0, q_hess, q_q0 = reuse.p_hess, reuse.p_q0, reuse.q_hess, reuse.q_q0
        w = reuse.line_weights
        omega_scale = reuse.omega_scale
    else:
        w = np.ones(freq.size) if line_weights is None else np.asarray(line_weights, float)
        good = np.all(np.isfinite(h), axis=0) & np.isfinite(w)
        if not np.all(good):
            freq, h, w = freq[good], h[:, good], w[good]
        omega_scale = 2 * np.pi * freq[-1]
        z = 1j * freq / freq[-1]
        sqrt_w = np.sqrt(w)
        power = np.sum(np.abs(h) ** 2, axis=0)
        (vp, vq), (p_hess, q_hess), (p_q0, q_q0) = orthonormal_bases(
            z, sqrt_w, np.stack([np.ones(freq.size), power]), max_order)
        p_q0, q_q0 = float(p_q0), float(q_q0)
    # X_r[i, j] = Re sum_f conj(p_i) H_r q_j with p_i = i^i a_i, q_j = i^j b_j: with the
    # signs s_k of parity_signs, s_i s_j times sum a_i b_j of hr (i, j of equal parity),
    # -hi (i even, j odd) or hi (i odd, j even): for the even rows i one real BLAS product
    # with the q rows weighted by hr (j even) or -hi (j odd), for the odd rows one with hi
    # (j even) or hr (j odd), stacked over r; the result is laid out (i, r, j) at once
    n_frf, m1 = h.shape[0], max_order + 1
    n = freq.size
    sign = parity_signs(m1)[:, None]
    ps, qs = sign * vp, sign * vq
    hr = np.ascontiguousarray(h.real)[:, None, :]
    hi = np.ascontiguousarray(h.imag)[:, None, :]
    rows = np.empty((m1, n_frf, m1))  # rows[i, r, j] = X_r[i, j]
    weighted = np.empty((n_frf, m1, n))
    for parity, (w_even, w_odd, s_odd) in enumerate(((hr, hi, -1.0), (hi, hr, 1.0))):
        np.multiply(w_even, qs[None, 0::2], out=weighted[:, 0::2])
        np.multiply(w_odd, (s_odd * qs[1::2])[None], out=weighted[:, 1::2])
        rows[parity::2] = (ps[parity::2] @ weighted.reshape(n_frf * m1, n).T).reshape(
            -1, n_frf, m1)
    x = rows.transpose(1, 0, 2)  # (R, m+1, m+1) view
    # sum_r X_r[:n+1, :]^T X_r[:n+1, :] for every numerator degree n: cumulative sums over the
    # numerator index of the per-row products, so that each order's reduced matrix is a slice
    gram_cum = np.matmul(np.ascontiguousarray(rows.transpose(0, 2, 1)), rows)
    for i in range(1, m1):  # np.cumsum along the first axis is several times slower
        np.add(gram_cum[i], gram_cum[i - 1], out=gram_cum[i])
    t_matrix = None
    if reuse is not None:
        power = np.sum(np.abs(h) ** 2, axis=0)
        qs_sign = parity_signs(m1)[:, None] * vq
        t_matrix = (qs_sign * power) @ qs_sign.T
        odd_even = (np.arange(m1)[:, None] + np.arange(m1)[None, :]) % 2 == 1
        t_matrix[odd_even] = 0.0  # different parity: orthogonal exactly
    return RFPSystem(freq, omega_scale, p_hess, p_q0, q_hess, q_q0, x, max_order, n_frf, w,
                     gram_cum, t_matrix, (vp, vq))


def sk_weights(freq_hz: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """Sanathanan-Koerner line weights ``1/|D(i w)|^2`` from the roots of D, scaled to max 1.

    Computed in logarithms: ``|D|`` spans hundreds of decades at high order.

    Parameters
    ----------
    freq_hz : (n_freq,) array_like of float
        The lines in Hz.
    poles : (m,) array_like of complex
        All roots of D in rad/s (both half planes).

    Returns
    -------
    (n_freq,) ndarray of float
        The weights, largest 1.
    """
    s = 2j * np.pi * np.asarray(freq_hz, float)
    log_d = np.sum(np.log(np.abs(s[:, None] - np.asarray(poles)[None, :])), axis=1)
    return np.exp(-2.0 * (log_d - log_d.min()))


def sk_line_weights(frfs: FRFSet, max_order: int, *, iterations: int = 1,
                    rtol: float = 1e-7, frf_weights: np.ndarray | None = None,
                    first_order: int | None = None) -> np.ndarray | None:
    """The Sanathanan-Koerner line weights of ``iterations`` re-weightings at ``max_order``.

    None for none, for :func:`build_system`; see :func:`build_system_sk`.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs, cut to the band.
    max_order : int
        The order of the re-weightings after the first.
    iterations : int, optional
        The number of re-weightings (default 1; 0 or less: none).
    rtol : float, optional
        Stop early when the upper-half-plane poles move by no more than this, relative,
        from one iteration to the next (default 1e-7).
    frf_weights : (n_frf,) array_like of float, optional
        As :func:`build_system`.
    first_order : int, optional
        The order of the first, unweighted fit (default a third of ``max_order``, at least
        2).

    Returns
    -------
    (n_freq,) ndarray of float or None
        The weights of the last iteration, largest 1 (:func:`sk_weights`); None when
        ``iterations`` is 0 or less.
    """
    if iterations <= 0:
        return None
    order0 = max(2, max_order // 3) if first_order is None else int(first_order)
    order0 = min(order0, max_order)
    # the first, rough D from every second or fourth line when there are plenty (its poles
    # only place the weights' peaks; on the sample hammer tests every fourth line gives the
    # same modes as every line, to 1e-6 in frequency and 2e-6 in damping)
    coarse = frfs
    step = next((k for k in (4, 2) if frfs.freq_hz.size >= 2 * k * (order0 + 1)), 1)
    if step > 1:
        coarse = replace(frfs, freq_hz=frfs.freq_hz[::step], frf=frfs.frf[:, ::step],
                         coherence=None, h2=None, hit_spectra=None)
    poles = build_system(coarse, order0, frf_weights=frf_weights).solve(order0)[0]
    weights = sk_weights(frfs.freq_hz, poles)
    prev = None
    for _ in range(int(iterations) - 1):
        system = build_system(frfs, max_order, line_weights=weights, frf_weights=frf_weights)
        poles = system.solve(max_order)[0]
        weights = sk_weights(frfs.freq_hz, poles)
        upper = np.sort_complex(poles[poles.imag > 0])
        if prev is not None and prev.size == upper.size and upper.size and np.all(
                np.abs(upper - prev) <= rtol * np.abs(upper)):
            break
        prev = upper
    return weights


def build_system_sk(frfs: FRFSet, max_order: int, *, iterations: int = 1, rtol: float = 1e-7,
                    frf_weights: np.ndarray | None = None,
                    first_order: int | None = None) -> RFPSystem:
    """:func:`build_system` with Sanathanan-Koerner iterations at ``max_order``.

    The linearised error ``N - H D`` carries the factor ``|D|``, which at high order varies by
    many decades across the band, so that part of the band drops out of the fit; weighting the
    lines by ``1/|D_prev|^2`` (D of the previous iteration) makes the error that of the FRF itself.
    The first D comes from an unweighted fit at ``first_order`` (default a third of
    ``max_order``: its poles only have to put the weights' peaks at the resonances; on every
    second or fourth line when the band has lines to spare), the
    following ones from ``max_order``. The weights of the last iteration are kept for every
    order of the diagram.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs, cut to the band.
    max_order : int
        The highest order the system serves.
    iterations : int, optional
        As :func:`sk_line_weights` (default 1).
    rtol : float, optional
        As :func:`sk_line_weights` (default 1e-7).
    frf_weights : (n_frf,) array_like of float, optional
        As :func:`build_system`.
    first_order : int, optional
        As :func:`sk_line_weights`.

    Returns
    -------
    RFPSystem
        The system built with the last iteration's weights.
    """
    weights = sk_line_weights(frfs, max_order, iterations=iterations, rtol=rtol,
                              frf_weights=frf_weights, first_order=first_order)
    return build_system(frfs, max_order, line_weights=weights, frf_weights=frf_weights)


def compress(frfs: FRFSet, tol: float) -> tuple[FRFSet, np.ndarray]:
    """Principal FRFs: real orthogonal combinations of the FRFs that keep all but ``tol`` of
    their energy over the band, and the (n_frf, k) basis ``u`` (``H ~ u @ H_principal``).

    A real combination of FRFs with one denominator has that denominator too, and the
    common-denominator problem sums over the FRFs a quantity invariant under a real orthogonal
    mixing of them, so the fit of all FRFs and of all their principal FRFs are the same; the
    components dropped hold only noise (and ``tol`` of the energy). It makes the fit's cost
    grow with the number of modes instead of the number of FRFs.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs.
    tol : float
        The fraction of the energy that may be left out (0 or less: keep every component).

    Returns
    -------
    principal : FRFSet
        The k principal FRFs (responses ``principal``, points ``PC1`` ..), in the data's
        unit, without coherence, H2 or hits.
    u : (n_frf, k) ndarray of float
        The orthonormal basis, ``H ~ u @ H_principal``.
    """
    h = frfs.frf
    h_ri = np.ascontiguousarray(h).view(float)  # (n_frf, 2 n_freq): real and imaginary parts
    gram = h_ri @ h_ri.T
    vals, vecs = np.linalg.eigh(gram)
    vals, vecs = vals[::-1], vecs[:, ::-1]
    total = max(float(np.sum(vals)), 1e-300)
    tail = np.concatenate([np.cumsum(vals[::-1])[::-1], [0.0]]) / total  # energy left out
    k = int(np.argmax(tail[1:] <= tol)) + 1 if tol > 0 else h.shape[0]
    k = min(max(k, 1), h.shape[0])
    u = vecs[:, :k]
    mixed = np.ascontiguousarray(u.T) @ h_ri  # real mixing of real and imaginary parts
    principal = replace(frfs, frf=mixed.view(complex), responses=("principal",) * k,
                        points=tuple(f"PC{i + 1}" for i in range(k)), coherence=None, h2=None,
                        n_averages=(), hit_spectra=None)
    return principal, u


def max_order_for(frfs: FRFSet) -> int:
    """The highest order the band's lines support.

    Numerator and denominator of that degree need fewer unknowns than half the real
    equations of one FRF.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs, cut to the band.

    Returns
    -------
    int
        ``n_freq // 2 - 1``, at least 1.
    """
    return max(1, frfs.freq_hz.size // 2 - 1)


def check_band(frfs: FRFSet, band_hz) -> tuple[float, float]:
    """Validate ``band_hz`` against the data: ``0 <= lo < hi <= highest line``.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs.
    band_hz : (float, float) or None
        ``(lo, hi)`` in Hz; None: all lines.

    Returns
    -------
    lo : float
        The band's low edge in Hz.
    hi : float
        The band's high edge in Hz, no higher than the highest line.

    Raises
    ------
    RFPError
        Not two numbers, ``lo < 0`` or ``lo >= hi``, or ``hi`` beyond the highest line (by
        more than one line's spacing).
    """
    top = float(frfs.freq_hz[-1])
    if band_hz is None:
        return float(frfs.freq_hz[0]), top
    try:
        lo, hi = (float(v) for v in band_hz)
    except (TypeError, ValueError):
        raise RFPError(f"band_hz must be two numbers (lo, hi), got {band_hz!r}") from None
    fs_hz = frfs.meta.get("fs_hz") if frfs.meta else None
    if not (0 <= lo < hi):
        raise RFPError(f"band_hz must satisfy 0 <= low < high, got ({lo}, {hi})")
    df = float(frfs.freq_hz[1] - frfs.freq_hz[0]) if frfs.freq_hz.size > 1 else 0.0
    if hi > top + df:
        if fs_hz is not None and hi > fs_hz / 2:
            where = f"Nyquist {fs_hz / 2:g} Hz (fs_hz {fs_hz:g})"
        else:
            where = f"the highest FRF line {top:g} Hz"
        raise RFPError(f"band_hz high edge {hi:g} Hz is beyond {where}; got ({lo}, {hi})")
    hi = min(hi, top)
    return lo, hi


def poles_over_orders(system: RFPSystem, orders, band_hz, decay_rate_1_s: float = 0.0):
    """For each order: physical-looking poles in the band (upper half plane, decaying after the
    window correction) and their modal vectors.

    Parameters
    ----------
    system : RFPSystem
        The reduced normal equations.
    orders : sequence of int
        The orders, each 1 .. ``system.max_order``.
    band_hz : (float, float)
        ``(lo, hi)`` in Hz: a pole's natural frequency ``|lambda| / (2 pi)`` must lie in it.
    decay_rate_1_s : float, optional
        The exponential window's decay rate ``1/tau`` in 1/s (default 0).

    Returns
    -------
    list of tuple
        A list of ``(order, poles_measured, shapes)`` with ``poles_measured`` in rad/s of
        the (windowed) data, sorted by frequency, and ``shapes`` (n_poles, n_frf), the
        numerators at the poles.

    Raises
    ------
    RFPError
        An order outside 1 .. ``system.max_order``.
    """
    lo, hi = band_hz
    w_lo, w_hi = 2 * np.pi * lo, 2 * np.pi * hi
    orders = [int(m) for m in orders]
    top = max(orders, default=0)
    denominators = np.zeros((len(orders), top + 1))  # a of order m in row i, zero-padded
    for i, m in enumerate(orders):
        if not 1 <= m <= system.max_order:
            raise RFPError(f"order must be in 1..{system.max_order}, got {m}")
        denominators[i, : m + 1] = system._denominator(m)
    roots = system.denominator_roots(orders, denominators).roots
    # the filter for all orders at once: upper half plane, in the band, decaying after the
    # window correction; sorted by order, then frequency
    counts = np.array([r.size for r in roots], dtype=int)
    poles = np.concatenate(roots) * system.omega_scale if roots else np.zeros(0, complex)
    which = np.repeat(np.arange(len(orders)), counts)
    w_abs = np.abs(poles)
    keep = (poles.imag > 0) & (w_abs >= w_lo) & (w_abs <= w_hi)
    keep &= poles.real + float(decay_rate_1_s) < 0
    idx = np.flatnonzero(keep)
    idx = idx[np.lexsort((poles.imag[idx], which[idx]))]
    kept, kept_order = poles[idx], which[idx]
    bounds = np.searchsorted(kept_order, np.arange(len(orders) + 1))
    # the numerators b = X a of every order in one product (the zero padding of a keeps each
    # order's columns; the rows above its degree are cut by the mask), and N(pole) of every
    # kept pole with its own order's b
    deg = np.array(orders)
    b_all = system.x_blocks[:, : top + 1, : top + 1] @ denominators.T  # (n_frf, top+1, n_ord)
    b_all *= (np.arange(top + 1)[:, None] <= deg[None, :])[None]
    basis = evaluate_basis(system.p_hess, system.p_q0, kept / system.omega_scale, top)
    return [(m, kept[bounds[i]:bounds[i + 1]], basis[bounds[i]:bounds[i + 1]] @ b_all[:, :, i].T)
            for i, m in enumerate(orders)]


# ---------------------------------------------------------------------------- estimator
class RFP:
    """Global RFP with a stabilization diagram and automatic selection of the physical poles.

    The attributes are set by ``fit``.

    Parameters
    ----------
    band_hz : (float, float) or None, optional
        ``(lo, hi)`` in Hz, or None (all lines of the set; the default).
    max_order : int, optional
        Highest model order (number of poles, the degree of the common denominator; default
        60, lowered with a warning when the band has too few lines).
    min_order : int, optional
        Lowest order of the diagram (default 2).
    order_step : int, optional
        Step between orders (2, the default: one mode more each order).
    tol_f, tol_zeta, tol_mac : float, optional
        Stability tolerances between consecutive orders (defaults 0.01, 0.05 and 0.98; see
        :func:`ident.stabilization.classify_poles`).
    min_fraction : float, optional
        A mode must be stable in at least this fraction of the orders (default 0.4).
    sk_iterations : int, optional
        Sanathanan-Koerner re-weightings at ``max_order`` (0: plain linearised LS; default
        1).
    compress_tol : float, optional
        Fit the principal FRFs that keep all but this fraction of the energy (see
        :func:`compress`; 0: fit every FRF as it is; default 1e-7).

    Attributes
    ----------
    modes_ : DataFrame
        ``f_hz``, ``zeta`` (window-corrected), ``f_spread_hz``, ``zeta_spread``,
        ``n_stable``, ``first_order``, ``pole_re``, ``pole_im`` (measured, windowed-data pole
        in rad/s) and ``row`` (see :func:`ident.stabilization.select_modes`).
    poles_ : (n_modes,) ndarray of complex
        Complex poles of the structure (rad/s, window-corrected), one per mode.
    diagram_ : DataFrame
        The stabilization diagram (see :mod:`ident.stabilization`).
    diagram_arrays_ : ident.stabilization.Diagram
        The same as a :class:`ident.stabilization.Diagram`.
    shapes_ : (n_poles, k) ndarray of complex
        The modal vectors of the diagram's poles.
    components_ : (n_frf, k) ndarray of float
        The principal-FRF basis fitted (identity without compression).
    system_ : RFPSystem
        The reduced normal equations (for reuse at other orders).
    band_hz_ : (float, float)
        The band fitted, in Hz.
    orders_ : list of int
        The orders fitted.
    decay_rate_1_s_ : float
        The exponential window's decay rate of the data, in 1/s.
    """

    def __init__(self, band_hz=None, max_order: int = 60, *, min_order: int = 2,
                 order_step: int = 2, tol_f: float = 0.01, tol_zeta: float = 0.05,
                 tol_mac: float = 0.98, min_fraction: float = 0.4, sk_iterations: int = 1,
                 compress_tol: float = 1e-7):
        self.band_hz = band_hz
        self.max_order = max_order
        self.min_order = min_order
        self.order_step = order_step
        self.tol_f = tol_f
        self.tol_zeta = tol_zeta
        self.tol_mac = tol_mac
        self.min_fraction = min_fraction
        self.sk_iterations = sk_iterations
        self.compress_tol = compress_tol

    def fit(self, frfs: FRFSet) -> "RFP":
        """Fit the diagram over the orders and select the modes.

        Parameters
        ----------
        frfs : FRFSet
            The measured FRFs (any kind); the fit uses the lines in ``band_hz``, at least 4.

        Returns
        -------
        RFP
            ``self``, with the attributes ending in ``_`` set.

        Raises
        ------
        RFPError
            Not an FRF set, a bad band, too few lines, or ``max_order`` below 2.
        """
        from ident import stabilization  # the diagram module uses no RFP internals

        if not isinstance(frfs, FRFSet):
            raise RFPError(f"fit expects an ident.frf.FRFSet, got {type(frfs).__name__}")
        band = check_band(frfs, self.band_hz)
        # the fit needs the FRFs only: cut the band without copying coherence, H2 and the
        # hits' spectra (which cost more to slice than the fit's bases)
        data = replace(frfs, coherence=None, h2=None, hit_spectra=None).band(band)
        if data.freq_hz.size < 4:
            raise RFPError(f"band_hz {band} holds {data.freq_hz.size} lines; at least 4 are needed")
        max_order = int(self.max_order)
        if max_order < 2:
            raise RFPError(f"max_order must be >= 2, got {self.max_order!r}")
        limit = max_order_for(data)
        if max_order > limit:
            warnings.warn(
                f"max_order {max_order} is too high for the {data.freq_hz.size} lines in band "
                f"{band[0]:g}-{band[1]:g} Hz; using max_order {limit} instead",
                stacklevel=2,
            )
            max_order = limit
        orders = list(range(max(1, int(self.min_order)), max_order + 1, max(1, int(self.order_step))))
        if orders[-1] != max_order:
            orders.append(max_order)
        if self.compress_tol and self.compress_tol > 0 and data.n_frf > 1:
            fitted, basis = compress(data, float(self.compress_tol))
        else:
            fitted, basis = data, np.eye(data.n_frf)
        system = build_system_sk(fitted, max_order, iterations=self.sk_iterations)
        per_order = poles_over_orders(system, orders, band, data.decay_rate_1_s)
        diagram = stabilization.classify_poles(
            per_order, decay_rate_1_s=data.decay_rate_1_s, tol_f=self.tol_f,
            tol_zeta=self.tol_zeta, tol_mac=self.tol_mac)
        modes = stabilization.select_mode_arrays(diagram, min_fraction=self.min_fraction,
                                                 decay_rate_1_s=data.decay_rate_1_s)
        self.system_ = system
        self.components_ = basis
        self.orders_ = orders
        self.band_hz_ = band
        self.diagram_arrays_ = diagram
        self._modes = modes
        self._tables = {}
        self.poles_ = correct_poles(modes["pole_re"] + 1j * modes["pole_im"],
                                    data.decay_rate_1_s)
        self.decay_rate_1_s_ = data.decay_rate_1_s
        return self

    # the tables are built on first use: pandas costs more than the selection itself
    @property
    def modes_(self) -> pd.DataFrame:
        self._check_fitted()
        if "modes" not in self._tables:
            from ident import stabilization

            self._tables["modes"] = stabilization.modes_frame(self._modes)
        return self._tables["modes"]

    @property
    def diagram_(self) -> pd.DataFrame:
        self._check_fitted()
        if "diagram" not in self._tables:
            self._tables["diagram"] = self.diagram_arrays_.frame()
        return self._tables["diagram"]

    @property
    def shapes_(self) -> np.ndarray:
        self._check_fitted()
        return self.diagram_arrays_.shapes

    def _check_fitted(self) -> None:
        if "_modes" not in self.__dict__:
            raise NotFittedError("this RFP estimator is not fitted yet; call fit(frfs) first")

    def poles_at(self, order: int) -> np.ndarray:
        """All poles of the fit at one order (structure, window-corrected, rad/s).

        Parameters
        ----------
        order : int
            The model order m, 1 .. the highest order fitted.

        Returns
        -------
        (m,) ndarray of complex
            Every root of D at that order, unfiltered (both half planes), in rad/s.
        """
        self._check_fitted()
        return correct_poles(self.system_.solve(order)[0], self.decay_rate_1_s_)

    def predict(self, freq_hz, order: int | None = None) -> np.ndarray:
        """The rational fraction N_r/D of the windowed data at ``freq_hz`` (n_frf, n_freq).

        At ``order`` (default the highest).

        Parameters
        ----------
        freq_hz : (n_freq,) array_like of float
            Frequencies in Hz.
        order : int, optional
            The model order, 1 .. the highest fitted; None (default): the highest.

        Returns
        -------
        (n_frf, n_freq) ndarray of complex
            The model of every FRF of the fitted set, in the data's kind and unit, with the
            exponential window (not corrected).
        """
        self._check_fitted()
        m = self.system_.max_order if order is None else int(order)
        _, a, b = self.system_.solve(m)
        z = 2j * np.pi * np.asarray(freq_hz, float) / self.system_.omega_scale
        p = evaluate_basis(self.system_.p_hess, self.system_.p_q0, z, m)
        q = evaluate_basis(self.system_.q_hess, self.system_.q_q0, z, m)
        return self.components_ @ ((b @ p.T) / (q @ a)[None, :])
