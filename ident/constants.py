"""Modal constants by linear least squares with the poles fixed (LSFD), with residual terms.

Notes
-----
Receptance convention of docs/physics.rst: ``H_ij(s) = sum_k R_k/(s-lambda_k) + conj(R_k)/(s -
conj(lambda_k))``, ``R_k = A_ijk / (2 i w_dk)`` for a real mode, ``A = phi_i phi_j`` in 1/kg.
Data of kind ``s^p H`` (p = 2 accelerance, 1 mobility, 0 receptance) that carry an
exponential window ``exp(-t/tau)`` are ``H_w(s) = s'^p H(s')`` with ``s' = s + 1/tau``: the
residues of the windowed data at the shifted poles are the residues ``R^p_k = lambda_k^p R_k``
of the unwindowed kind at the structure's poles. So the fit is done in ``s'`` with the
structure's poles, and ``R_k = R^p_k / lambda_k^p``.

Residual terms (real coefficients), for the modes outside the band: lower (mass-like,
``s'^(p-2)``: -1/(M w^2) in receptance) and upper (stiffness-like, ``s'^p``: 1/K in receptance).
For accelerance the lower term is a constant, which also takes up the constant
``sum_k A_k`` that every mode's accelerance carries (``s^2/(s^2 + 2 zeta w s + w^2) =
1 - ...``).

The real modal constant of a mode is the complex constant ``2 i w_d R`` of each FRF of one
response row, turned by the row's common phase (half the angle of ``sum a^2``, within
+-90 degrees, so an ideal real mode keeps its sign) and its real part taken. Modal phase
collinearity (MPC, Pappa et al. 1993) per mode and row: 1 for a real mode.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ident.frf import FRFSet


class ConstantsError(ValueError):
    """Bad input to the modal-constant fit."""


@dataclass(frozen=True)
class ConstantsFit:
    """The LSFD result for one FRF set (band already cut) and fixed poles.

    Attributes
    ----------
    poles : (n_modes,) structure's poles, rad/s (upper half plane).
    residues : (n_frf, n_modes) complex receptance residues R.
    a_complex : (n_frf, n_modes) complex modal constants 2 i w_d R (1/kg).
    a_real : (n_frf, n_modes) real modal constants (1/kg).
    lower, upper : (n_frf,) residual coefficients in the data's kind.
    mpc : DataFrame ``response``, ``mode``, ``mpc``, ``phase_deg``.
    synthesized : (n_frf, n_freq) the model in the data's own form (windowed), on freq_hz.
    correlation : DataFrame per FRF: ``response``, ``point``, ``frac``, ``nrmse``.
    """

    freq_hz: np.ndarray
    poles: np.ndarray
    residues: np.ndarray
    a_complex: np.ndarray
    a_real: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    mpc: pd.DataFrame
    synthesized: np.ndarray
    correlation: pd.DataFrame
    responses: tuple
    points: tuple

    def table(self) -> pd.DataFrame:
        """Long table ``response``, ``point``, ``mode``, ``A_per_kg`` (ModalModel form)."""
        rows = [(r, p, k, float(self.a_real[i, k]))
                for i, (r, p) in enumerate(zip(self.responses, self.points))
                for k in range(self.poles.size)]
        table = pd.DataFrame(rows, columns=["response", "point", "mode", "A_per_kg"])
        table["mode"] = table["mode"].astype(int)
        return table


def _design(s_prime: np.ndarray, poles: np.ndarray, power: int, residuals: bool) -> np.ndarray:
    """Complex design matrix (n_freq, 2 n_modes [+ 2]) for real unknowns."""
    inv = 1.0 / (s_prime[:, None] - poles[None, :])
    inv_c = 1.0 / (s_prime[:, None] - np.conj(poles)[None, :])
    cols = [inv + inv_c, 1j * (inv - inv_c)]
    if residuals:
        cols.append((s_prime ** (power - 2))[:, None])
        cols.append((s_prime**power)[:, None])
    return np.concatenate(cols, axis=1)


def mpc(vectors: np.ndarray) -> np.ndarray:
    """Modal phase collinearity of each column of ``vectors`` (n_dof, n_modes).

    Parameters
    ----------
    vectors : (n_dof, n_modes) array_like of complex
        One complex modal vector a column (e.g. the complex modal constants of one response
        row, 1/kg; the MPC does not depend on the unit or the scale).

    Returns
    -------
    (n_modes,) ndarray of float
        The MPC of each column, from 0 to 1: 1 for a real (collinear) vector; NaN for a
        column of zeros.
    """
    v = np.asarray(vectors, complex)
    sxx = np.sum(v.real**2, axis=0)
    syy = np.sum(v.imag**2, axis=0)
    sxy = np.sum(v.real * v.imag, axis=0)
    tr = sxx + syy
    det = sxx * syy - sxy**2
    disc = np.sqrt(np.maximum(tr**2 / 4 - det, 0.0))
    l1, l2 = tr / 2 + disc, tr / 2 - disc
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(tr > 0, ((l1 - l2) / (l1 + l2)) ** 2, np.nan)


def real_constants(a_complex: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real modal constants of one response row (n_points, n_modes) and the phase (rad).

    Parameters
    ----------
    a_complex : (n_points, n_modes) array_like of complex
        The complex modal constants ``2 i w_d R`` of the FRFs of one response row, in 1/kg.

    Returns
    -------
    a_real : (n_points, n_modes) ndarray of float
        The real modal constants, in 1/kg: each column turned by its common phase, real part
        taken.
    theta : (n_modes,) ndarray of float
        The common phase of each mode, in rad: half the angle of ``sum a^2`` over the points,
        within +-pi/2 (module notes).
    """
    a = np.asarray(a_complex, complex)
    theta = 0.5 * np.angle(np.sum(a**2, axis=0))
    return np.real(a * np.exp(-1j * theta)[None, :]), theta


def fit_constants(frfs: FRFSet, poles: np.ndarray, *, residuals: bool = True) -> ConstantsFit:
    """LSFD: residues of every FRF with the structure's poles fixed (one stacked solve).

    ``frfs`` is cut to the band already; ``poles`` are the structure's (window-corrected),
    rad/s, one per mode (upper half plane).

    Parameters
    ----------
    frfs : FRFSet
        The measured FRFs, cut to the band (any kind; an exponential window is undone through
        its ``decay_rate_1_s``, module notes).
    poles : (n_modes,) array_like of complex
        The structure's poles in rad/s, one per mode, imaginary parts > 0.
    residuals : bool, optional
        Fit the lower and upper residual terms (default True); False leaves them 0.

    Returns
    -------
    ConstantsFit
        Residues, complex and real modal constants (1/kg), residual coefficients, MPC per
        mode and response row, the synthesized FRFs on ``frfs.freq_hz`` and the correlation
        of each FRF with its fit.

    Raises
    ------
    ConstantsError
        ``poles`` is not 1-D in the upper half plane, or the band has fewer than half as many
        lines as there are real unknowns per FRF.
    """
    poles = np.asarray(poles, complex)
    if poles.ndim != 1 or np.any(poles.imag <= 0):
        raise ConstantsError("poles must be a 1-D array in the upper half plane (rad/s)")
    freq = frfs.freq_hz
    power = frfs.power
    s_prime = 2j * np.pi * freq + frfs.decay_rate_1_s
    design = _design(s_prime, poles, power, residuals)
    n_unknown = design.shape[1]
    if 2 * freq.size < n_unknown:
        raise ConstantsError(
            f"{n_unknown} unknowns per FRF but only {freq.size} lines in the band")
    a_mat = np.concatenate([design.real, design.imag], axis=0)
    scale = np.linalg.norm(a_mat, axis=0)
    scale[scale == 0] = 1.0
    h = frfs.frf
    rhs = np.concatenate([h.real.T, h.imag.T], axis=0)
    coef, *_ = np.linalg.lstsq(a_mat / scale, rhs, rcond=None)
    coef = coef / scale[:, None]
    n = poles.size
    r_p = (coef[:n] + 1j * coef[n:2 * n]).T  # (n_frf, n_modes) residues of kind p
    lower = coef[2 * n] if residuals else np.zeros(h.shape[0])
    upper = coef[2 * n + 1] if residuals else np.zeros(h.shape[0])
    residues = r_p / poles[None, :] ** power
    a_complex = 2j * poles.imag[None, :] * residues
    a_real = np.empty(a_complex.shape)
    mpc_rows = []
    responses = np.asarray(frfs.responses)
    for response in dict.fromkeys(frfs.responses):
        rows = np.flatnonzero(responses == response)
        a_row, theta = real_constants(a_complex[rows])
        a_real[rows] = a_row
        for k, (m, t) in enumerate(zip(mpc(a_complex[rows]), theta)):
            mpc_rows.append((response, k, float(m), float(np.degrees(t))))
    synthesized = (design @ coef).T
    num = np.abs(np.sum(h * np.conj(synthesized), axis=1)) ** 2
    den = np.sum(np.abs(h) ** 2, axis=1) * np.sum(np.abs(synthesized) ** 2, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(den > 0, num / den, np.nan)
        nrmse = np.linalg.norm(h - synthesized, axis=1) / np.linalg.norm(h, axis=1)
    correlation = pd.DataFrame({"response": frfs.responses, "point": frfs.points,
                                "frac": frac, "nrmse": nrmse})
    return ConstantsFit(
        freq_hz=freq, poles=poles, residues=residues, a_complex=a_complex, a_real=a_real,
        lower=np.asarray(lower), upper=np.asarray(upper),
        mpc=pd.DataFrame(mpc_rows, columns=["response", "mode", "mpc", "phase_deg"]),
        synthesized=synthesized, correlation=correlation,
        responses=frfs.responses, points=frfs.points,
    )
