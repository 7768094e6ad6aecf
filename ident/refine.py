"""Local refinement of selected poles: a pole-residue model of the FRFs, fitted on each mode's
own band by nonlinear least squares.

The global fit (``ident.rfp``) finds every mode of a wide band at once from one linearised
rational fraction; across a wide band the modes and residual terms it must carry bias each
pole a little (a few 1e-5 of a frequency on the sample rackets). Commercial polyreference
tools therefore refine the poles that the stabilization diagram selected. Here each selected
mode is refined on its own band (:func:`local_band`: f/1.15 to 1.15 f, the
edges kept off the neighbouring resonances) with the model

    H_i(w) = (j w)^p sum_m [A_im / (j w - lambda_m) + conj(A_im) / (j w - conj(lambda_m))]
             + c_i0 + c_i1 u,      u = (w - w_0) / w_0,

for every FRF i of the set (``p``: the FRF kind's power of j w). The poles lambda_m of the
modes inside the band are shared by all FRFs (global modal parameters) and searched; the
modes outside it join the sum with their poles held at the global fit's (their tails carry
the band's curvature), nearest first as far as the band's lines allow; the residues A_im
and the complex polynomial c_i (what the rest leaves in the band) are each FRF's. They are
linear given the poles, so they are solved in closed form (variable projection, with
Kaufman's Jacobian) and only the poles are searched (``scipy.optimize.least_squares``).
Each FRF is weighted by the inverse of its residual's RMS in a first, unweighted pass, so that
a quiet FRF counts as much as its noise allows: with equal weights the driving point's large
FRF would carry the fit alone. On a virtual-lab test of IS-10 (noise x1) a second-degree
polynomial alone, without the neighbours' poles, left T1's damping 1e-3 off; with them it
is 1e-5 off.

Poles are those of the data as measured (the exponential window's decay included) inside
this module, and the structure's (``ident.frf.correct_poles``) at its interface.

Written by hand because no maintained library fits a pole-residue model with shared poles by
nonlinear least squares on selected bands (sdypy-EMA's LSFD is linear in the residues with the
poles fixed; pyFBS, SciPy and python-control have no modal fit).
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np
from scipy.optimize import least_squares

from ident.frf import FRFSet, correct_poles, f_zeta_to_poles, poles_to_f_zeta

#: each mode's own band: f / 1.15 to 1.15 f (the edges kept off the neighbours, local_band);
#: the intervals' local refit of a mode that is not refined uses it too
LOCAL_BAND_RATIO = 1.15
#: the band of the refinement's check (f/1.3 to 1.3 f, the edges kept off the neighbours):
#: how far the refined pole moves with the band estimates what the band's model lacks
WIDE_BAND_RATIO = 1.3
#: degree of the complex polynomial in the band (the modes outside it)
RESIDUAL_DEGREE = 1
#: a refined pole is kept when it lies within this relative distance of its start (a larger
#: move means the band's data pulled it to another feature: the start is kept, flagged)
MAX_MOVE = 0.005
#: nor when its damping changed more than this many times (the search fitted the band's noise
#: with a sharp peak where the data have no mode)
MAX_DAMPING_FACTOR = 3.0
#: fewest real equations (two a line) a band must have per real unknown of one FRF
MIN_EQUATIONS_PER_UNKNOWN = 2.0


def local_band(f0_hz: float, modes_hz, ratio: float = LOCAL_BAND_RATIO) -> tuple[float, float]:
    """The band of the mode at ``f0_hz`` (its refinement's, and the intervals' local refit's):
    f/ratio to ratio f, with each edge pulled in to halfway (geometrically) between the last
    mode of ``modes_hz`` inside it and the first outside, where that is nearer.

    An edge through a resonance leaves the refit half a mode that its few poles cannot
    carry, and the refit is biased by it: IS-10's B3 (1063.6 Hz) with T4 (1225.7 Hz) at
    its band's edge 1223 Hz was refitted 17 times its own noise from the estimate, while the
    estimate's error was within its bootstrap.

    Parameters
    ----------
    f0_hz : float
        The mode's natural frequency in Hz.
    modes_hz : array_like of float
        The natural frequencies (Hz) of every mode of the fit.
    ratio : float, optional
        The band's half-width as a frequency ratio (> 1; default ``LOCAL_BAND_RATIO``, 1.15).

    Returns
    -------
    lo : float
        The band's low edge in Hz.
    hi : float
        The band's high edge in Hz.
    """
    lo, hi = f0_hz / ratio, f0_hz * ratio
    f = np.sort(np.asarray(modes_hz, float))
    below, inside, above = f[f < lo], f[(f >= lo) & (f <= hi)], f[f > hi]
    if below.size and inside.size:
        lo = max(lo, float(np.sqrt(below[-1] * inside[0])))
    if above.size and inside.size:
        hi = min(hi, float(np.sqrt(inside[-1] * above[0])))
    return lo, hi


def refine_poles(frfs: FRFSet, poles: np.ndarray, *, all_poles=None,
                 ratio: float = LOCAL_BAND_RATIO, weights=None) -> Refined:
    """Each pole refined on its own band; the structure's (f_hz, zeta) and whether refined.

    Parameters
    ----------
    frfs : FRFSet
        The measured FRFs (the band the poles were fitted on, or wider).
    poles : (n_modes,) complex
        The structure's poles to refine (rad/s, positive imaginary part), e.g. the
        stabilization diagram's selection.
    all_poles : (n_all,) array_like of complex, optional
        The structure's poles of every mode of the fit (rad/s; ``poles`` among them): those
        inside a mode's band are searched with it, those outside held there (the nearest,
        as far as the band's lines allow), and the band's edges are kept off them. Default:
        ``poles``.
    ratio : float, optional
        The band of each mode, f/ratio to ratio f before its edges are pulled in.
    weights : sequence of ndarray or None, optional
        Per mode, the FRFs' weights to fit its band with (``Refined.weights`` of an earlier
        refinement of the same FRFs' kind, a bootstrap replicate's estimate); None (default)
        or a None entry: each band is fitted unweighted first and weighted by that fit's
        residuals.

    Returns
    -------
    Refined
        Per mode: the refined natural frequency (Hz) and damping ratio, the structure's (the
        exponential window's decay removed; the start's where the mode could not be
        refined), whether it was refined (False: too few lines in its band, a failed search,
        or a refined pole that is not stable, moved more than ``MAX_MOVE`` in frequency or
        changed its damping more than ``MAX_DAMPING_FACTOR`` times) and the FRFs' weights of
        its band's fit (None where not refined).
    """
    poles = np.asarray(poles, complex)
    all_poles = poles if all_poles is None else np.asarray(all_poles, complex)
    all_hz = np.abs(all_poles) / (2 * np.pi)
    f_out, z_out = poles_to_f_zeta(poles)
    refined = np.zeros(poles.size, bool)
    used_weights = [None] * poles.size
    decay = float(frfs.decay_rate_1_s)
    for k, pole in enumerate(poles):
        f0 = abs(pole) / (2 * np.pi)
        lo, hi = local_band(f0, all_hz, ratio)
        sub = frfs.band((lo, hi))
        inside = np.flatnonzero((all_hz >= lo) & (all_hz <= hi))
        if inside.size == 0:
            continue
        own = int(np.argmin(np.abs(all_poles - pole)))
        if own not in inside:
            continue
        # each FRF's real unknowns: the residue of every mode in the model and the polynomial's
        # coefficients; the modes outside the band join the model nearest first (their poles
        # held, their residues fitted) as far as the band's lines allow, the polynomial
        # carrying the rest
        n_lines = sub.freq_hz.size
        n_unknown = 2 * inside.size + 2 * (RESIDUAL_DEGREE + 1)
        if 2 * n_lines < MIN_EQUATIONS_PER_UNKNOWN * n_unknown:
            continue
        others = np.setdiff1d(np.arange(all_poles.size), inside)
        others = others[np.argsort(np.abs(np.log(all_hz[others] / f0)), kind="stable")]
        room = int((2 * n_lines / MIN_EQUATIONS_PER_UNKNOWN - n_unknown) // 2)
        outside = others[:max(room, 0)]
        start = all_poles[inside].copy()
        start[inside == own] = pole
        # the data's poles carry the window's decay
        given = None if weights is None else weights[k]
        fitted = fit_band(sub, start - decay, fixed=all_poles[outside] - decay, weights=given)
        if fitted is None:
            continue
        new = correct_poles(fitted.poles[int(np.flatnonzero(inside == own)[0])], decay)
        if not (new.real < 0 and abs(abs(new) / abs(pole) - 1) <= MAX_MOVE
                and 1 / MAX_DAMPING_FACTOR <= new.real / pole.real <= MAX_DAMPING_FACTOR):
            continue
        (f_out[k],), (z_out[k],) = poles_to_f_zeta(np.array([new]))
        refined[k] = True
        used_weights[k] = fitted.weights
    return Refined(f_out, z_out, refined, tuple(used_weights))


class Refined(NamedTuple):
    """:func:`refine_poles`' answer, one entry a mode."""

    f_hz: np.ndarray
    zeta: np.ndarray
    refined: np.ndarray
    weights: tuple   # per mode, the FRFs' weights of its band's fit (None: not refined)


class BandFit(NamedTuple):
    """:func:`fit_band`'s answer: the poles of the data (rad/s) and the FRFs' weights."""

    poles: np.ndarray
    weights: np.ndarray


def fit_band(frfs: FRFSet, start: np.ndarray, fixed=(), weights=None) -> BandFit | None:
    """The poles of the FRFs on their band by variable projection, from ``start``.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs on the band to fit (every line is used).
    start : (n_poles,) complex
        Start poles of the data (rad/s, the exponential window's decay included), searched.
    fixed : (n_fixed,) array_like of complex, optional
        Poles of the data held as they are (the modes outside the band); their residues are
        fitted.
    weights : (n_frf,) ndarray of float, optional
        The FRFs' weights; None (default): from the residuals of a first, unweighted fit.

    Returns
    -------
    BandFit or None
        The fitted poles of the data, in the order of ``start``, and the weights they were
        fitted with; None when the search failed.
    """
    omega = 2 * np.pi * np.asarray(frfs.freq_hz, float)
    omega_0 = float(np.sqrt(omega[0] * omega[-1]))
    data = np.asarray(frfs.frf, complex).T          # (n_lines, n_frf)
    stacked = np.vstack([data.real, data.imag])
    x0 = _to_x(np.asarray(start, complex), omega_0)
    problem = _Projection(stacked, omega, omega_0, frfs.power, np.asarray(fixed, complex))
    try:
        if weights is None:
            first = least_squares(problem.residual, x0, jac=problem.jacobian, method="lm",
                                  x_scale="jac")
            resid = first.fun.reshape(stacked.shape)
            rms = np.sqrt(np.mean(resid**2, axis=0))
            weights = 1.0 / np.where(rms > 0, rms, np.max(rms) if np.max(rms) > 0 else 1.0)
            x0 = first.x
        problem.weights = np.asarray(weights, float)
        final = least_squares(problem.residual, x0, jac=problem.jacobian, method="lm",
                              x_scale="jac")
    except (np.linalg.LinAlgError, ValueError):
        return None
    if not final.success or not np.all(np.isfinite(final.x)):
        return None
    return BandFit(_to_poles(final.x, omega_0), problem.weights)


class _Projection:
    """The variable-projection residual of a band and its Jacobian (Kaufman's approximation,
    the one VARPRO uses: the derivative of the projection's range is dropped, the residual's
    own derivative kept), both from one SVD of the basis a point.

    Written by hand: SciPy has no variable projection, and a finite-difference Jacobian costs
    one basis and SVD per searched variable where this costs none.
    """

    def __init__(self, stacked, omega, omega_0, power, fixed):
        self.stacked, self.omega, self.omega_0 = stacked, omega, omega_0
        self.power, self.fixed = power, fixed
        self.weights = np.ones(stacked.shape[1])
        self._key = None

    def _at(self, x):
        key = x.tobytes() + self.weights.tobytes()
        if key != self._key:
            poles = _to_poles(x, self.omega_0)
            basis = _basis(np.concatenate([poles, self.fixed]), self.omega, self.omega_0,
                           self.power)
            # columns scaled to unit norm first: the residues' columns are some 1e6 times the
            # polynomial's, and the rank cut must not depend on the units
            norms = np.linalg.norm(basis, axis=0)
            norms[norms == 0] = 1.0
            u, sv, vt = np.linalg.svd(basis / norms, full_matrices=False)
            rank = int(np.sum(sv > sv[0] * max(basis.shape) * np.finfo(float).eps))
            u, sv, vt = u[:, :rank], sv[:rank], vt[:rank]
            target = self.stacked * self.weights
            projected = u.T @ target
            coef = (vt.T @ (projected / sv[:, None])) / norms[:, None]
            self._key = key
            self._state = (poles, u, target - u @ projected, coef)
        return self._state

    def residual(self, x):
        return self._at(x)[2].ravel()

    def jacobian(self, x):
        poles, u, _, coef = self._at(x)
        s = 1j * self.omega
        gain = s**self.power * self.omega_0
        columns = []
        for m, lam in enumerate(poles):
            da = gain / (s - lam) ** 2       # d/d(lambda) of 1/(s - lambda), times omega_0
            db = gain / (s - np.conj(lam)) ** 2
            ca, cb = coef[2 * m], coef[2 * m + 1]   # the residue's real and imaginary parts
            # lambda = omega_0 (-x_decay + i x_damped): d/dx_damped and d/dx_decay
            for dlam, dconj in ((1j, -1j), (-1.0, -1.0)):
                d_col_a = dlam * da + dconj * db
                d_col_b = 1j * (dlam * da - dconj * db)
                d = np.concatenate([d_col_a.real, d_col_a.imag])[:, None] * ca \
                    + np.concatenate([d_col_b.real, d_col_b.imag])[:, None] * cb
                columns.append(-(d - u @ (u.T @ d)).ravel())
        n = len(poles)
        # the variables are the damped frequencies, then the decays (_to_x)
        order = [2 * m for m in range(n)] + [2 * m + 1 for m in range(n)]
        return np.column_stack([columns[k] for k in order])


def _basis(poles: np.ndarray, omega: np.ndarray, omega_0: float, power: int) -> np.ndarray:
    """The real basis (2 n_lines, n_real) of the band's model: per pole the real and the
    imaginary part of its residue (with the conjugate pole's term), then the polynomial's
    real and imaginary coefficients."""
    s = 1j * omega
    gain = s**power
    columns = []
    for lam in poles:
        a = 1.0 / (s - lam)
        b = 1.0 / (s - np.conj(lam))
        columns.append(gain * (a + b))
        columns.append(gain * 1j * (a - b))
    u = (omega - omega_0) / omega_0
    for k in range(RESIDUAL_DEGREE + 1):
        columns.append(u**k + 0j)
        columns.append(1j * u**k)
    basis = np.column_stack(columns)
    return np.vstack([basis.real, basis.imag])


def _to_x(poles: np.ndarray, omega_0: float) -> np.ndarray:
    """Search variables of poles: each one's damped frequency and decay over ``omega_0``."""
    return np.concatenate([poles.imag / omega_0, -poles.real / omega_0])


def _to_poles(x: np.ndarray, omega_0: float) -> np.ndarray:
    n = x.size // 2
    return omega_0 * (-x[n:] + 1j * x[:n])


def refined_selection(frfs: FRFSet, selection, keep: np.ndarray) -> RefinedSelection:
    """The selection with the poles of its reported modes refined (:func:`refine_poles`).

    Parameters
    ----------
    frfs : FRFSet
        The FRFs on the fitted band.
    selection : ident.missing.Selection
        The modes after the second look (every mode of the fit, one pole a row).
    keep : (n_kept,) ndarray of int
        The rows of the reported modes (those in the reported band); the others stay as
        fitted and are in the bands' models only as neighbours, at their fitted poles.

    Returns
    -------
    RefinedSelection
        The same selection with each reported mode's ``f_hz``, ``zeta``, ``pole_re``,
        ``pole_im`` and pole refined where it could be, and a column ``refined`` (bool);
        the poles it started from (every mode's, the global fit's) and, per kept mode, the
        FRFs' weights of its band (so that a bootstrap replicate repeats the estimator).
    """
    modes = selection.modes.copy()
    start = np.array(selection.poles, complex)
    poles = start.copy()
    f_hz, zeta, refined, weights = refine_poles(frfs, start[keep], all_poles=start)
    new = f_zeta_to_poles(f_hz, zeta)
    poles[keep[refined]] = new[refined]
    flags = np.zeros(len(modes), bool)
    flags[keep[refined]] = True
    rows = modes.index[keep[refined]]
    modes.loc[rows, "f_hz"] = f_hz[refined]
    modes.loc[rows, "zeta"] = zeta[refined]
    measured = new[refined] - float(frfs.decay_rate_1_s)   # as the diagram writes its poles
    for column, values in (("pole_re", measured.real), ("pole_im", measured.imag)):
        if column in modes:
            modes.loc[rows, column] = values
    modes["refined"] = flags
    return RefinedSelection(replace(selection, modes=modes, poles=poles), start, weights)


class RefinedSelection(NamedTuple):
    """:func:`refined_selection`'s answer."""

    selection: object      # ident.missing.Selection, refined
    start_poles: np.ndarray  # every mode's pole before the refinement (rad/s, structure's)
    weights: tuple         # per kept mode, its band's FRF weights (None: not refined)
