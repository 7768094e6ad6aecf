"""The missing-mode check: residual peaks that no identified mode explains.

Notes
-----
The check does not use the stabilization diagram. It asks, for every trial frequency f0 of
the band, how much of the measured FRFs a mode at f0 would explain beyond the identified
model. The identified model is the LSFD of :mod:`ident.constants` (the fit's poles fixed, a
real residue pair per FRF and mode, lower and upper residual terms); a trial mode adds one
pole pair ``lambda_0 = -zeta_0 w_0 + i w_0 sqrt(1 - zeta_0^2)`` to every FRF, with the
damping zeta_0 of a grid (0.1 % to 3 %) that explains most at that f0. With ``Q`` an
orthonormal basis of the model's columns
(real and imaginary parts stacked), the trial columns ``C`` with ``Q`` projected out, and
``e_r`` the model's residual of FRF r, the least-squares gain of FRF r is
``g_r(f0) = |P_C e_r|^2`` (P_C the orthogonal projector on C), and the indicator is

    chi2_gain(f0) = sum_r g_r(f0) / v_r(f0)

with ``v_r`` the variance of the FRF's noise at f0: from the scatter of the hits about H1
(``sum_h |X_h - H1 F_h|^2 / (n - 1) / sum_h |F_h|^2``, smoothed over neighbouring lines), or
from the coherence (``|H|^2 (1 - gamma^2) / (n gamma^2)``), or, with neither, the median
squared residual of each FRF. A mode that the model lacks gives a sharp peak of
``chi2_gain`` at its frequency, as wide as its (windowed) resonance; the model's own misfit
is either smooth in f0 or sits at an identified mode. A peak is *unexplained* when it is

- strong against noise: ``chi2_gain >= min_noise_ratio x n_frf`` (without any missing mode
  the gain of one more pole is about ``n_frf``: two real unknowns per FRF, unit variance
  per complex line),
- sharp: at least ``min_contrast`` times the median of ``chi2_gain`` over the lines within
  ``baseline_rel`` (relative) of f0 (a strongly excited mode left out is therefore not
  named: its residual is broad, a trial pole several bandwidths away still explains much of
  it, and its peak stands 1.4 to 3.6 times above the local median; the selection has not
  lost such a mode at noise x1 to x50),
- away from every mode of the fit (inside or outside the reported band): further than
  ``explain_widths`` windowed half-power bandwidths ``(zeta w + 1/tau) / (2 pi)`` Hz, and at
  least two lines. One bandwidth: a mode 1 % from a neighbour (IS-10's T3, 11 Hz from B3,
  whose windowed bandwidth is 7.7 Hz) left out is named; with two it was taken for B3's
  misfit. On 26 hammer tests of the three rackets at noise x1, x10 and x50 with every mode
  in the model, one bandwidth raised no peak either, and each of their 190 modes in the band
  that is weakly enough excited to have a sharp peak was named when left out.

It is plain numerics (no plotting); :func:`ident.identify.identify_detailed` runs it, puts its
peaks in MODEL.json's ``quality.missing_mode_check`` and warns.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import pandas as pd
from threadpoolctl import threadpool_limits

from ident.constants import _design
from ident.frf import FRFSet, frf_estimates, poles_to_f_zeta

#: trial damping ratios: each trial keeps its best
ZETA_GRID = np.geomspace(0.001, 0.03, 6)
SMOOTH_LINES = 9  # the noise variance is smooth in frequency (sensor noise, hammer spectrum)


@dataclass(frozen=True)
class MissingModeCheck:
    """The indicator over the band and the peaks it finds.

    ``scan``: DataFrame ``f_hz``, ``chi2_gain`` and ``zeta`` (of the trial damping that
    explains most), ``noise_level`` (``n_frf``, the gain of a pole that explains only noise).
    ``peaks``: DataFrame ``f_hz``, ``chi2_gain``, ``noise_ratio`` (``chi2_gain / n_frf``),
    ``contrast`` (``chi2_gain / baseline``), ``nearest_mode_hz``, ``explained`` (bool): all
    local maxima that pass the strength and sharpness tests, explained or not.
    ``noise_source``: ``hits``, ``coherence`` or ``residual``.
    """

    scan: pd.DataFrame
    peaks: pd.DataFrame
    noise_source: str

    @property
    def unexplained_hz(self) -> list[float]:
        """Frequencies (Hz) of the peaks no mode of the fit explains."""
        return [float(f) for f in self.peaks.loc[~self.peaks["explained"], "f_hz"]]


def _smooth(x: np.ndarray, n: int) -> np.ndarray:
    """Running mean over ``n`` lines along the last axis (edges: the lines there are)."""
    if n <= 1 or x.shape[-1] < 2:
        return x
    kernel = np.ones(n)
    num = np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="same"), -1, x)
    den = np.convolve(np.ones(x.shape[-1]), kernel, mode="same")
    return num / den


def noise_variance(frfs: FRFSet, residual: np.ndarray | None = None) -> tuple[np.ndarray, str]:
    """The variance of each FRF's random error at each line (n_frf, n_freq), and its source.

    From the hits (``hit_spectra``) when there are at least two a point: the scatter of the
    hits' responses about ``H1 F_h``; else from the coherence and the number of averages;
    else (a UFF file of FRFs alone) the median of ``|residual|^2`` of each FRF.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs (with ``hit_spectra``, or ``coherence`` and ``n_averages``, when known).
    residual : (n_frf, n_freq) array_like of complex, optional
        The model's residual on the lines of ``frfs``, in the data's unit; used only when
        neither the hits nor the coherence are at hand.

    Returns
    -------
    variance : (n_frf, n_freq) ndarray of float
        The variance of each FRF's error at each line, in the data's unit squared
        ((m/s^2/N)^2 for accelerance); smoothed over ``SMOOTH_LINES`` lines, except from the
        residual (one level per FRF).
    source : str
        ``hits``, ``coherence`` or ``residual``.

    Raises
    ------
    ValueError
        No hits, no coherence and no ``residual``.
    """
    n_frf, n = frfs.frf.shape
    spectra = frfs.hit_spectra
    if spectra is not None:
        f_spec, x_spec, hit_points, names = spectra
        hit_points = np.asarray(hit_points)
        var = np.full((n_frf, n), np.nan)
        row = {(r, p): i for i, (r, p) in enumerate(zip(frfs.responses, frfs.points))}
        for p in dict.fromkeys(hit_points):
            idx = np.flatnonzero(hit_points == p)
            if idx.size < 2:
                continue
            force, resp = f_spec[idx], x_spec[idx]
            h1, _, _ = frf_estimates(force, resp)
            scatter = np.sum(np.abs(resp - h1[None] * force[:, None]) ** 2, axis=0) / (idx.size - 1)
            v = scatter / np.sum(np.abs(force) ** 2, axis=0)[None]
            for r, name in enumerate(names):
                if (name, p) in row:
                    var[row[(name, p)]] = v[r]
        if np.isfinite(var).any():
            # a point with one hit only: the median variance of the others at each line
            fill = np.nanmedian(var, axis=0)
            var = np.where(np.isfinite(var), var, fill[None])
            return _smooth(var, SMOOTH_LINES), "hits"
    if frfs.coherence is not None and all(k > 0 for k in frfs.n_averages):
        gamma2 = np.clip(frfs.coherence, 1e-6, 1.0 - 1e-12)
        n_avg = np.asarray(frfs.n_averages, float)[:, None]
        var = np.abs(frfs.frf) ** 2 * (1.0 - gamma2) / (n_avg * gamma2)
        return _smooth(var, SMOOTH_LINES), "coherence"
    if residual is None:
        raise ValueError("noise_variance needs hits, coherence or the model's residual")
    level = np.median(np.abs(residual) ** 2, axis=1, keepdims=True)
    return np.broadcast_to(np.maximum(level, 1e-300), (n_frf, n)).copy(), "residual"


def _noise_for(frfs: FRFSet, design: np.ndarray) -> tuple[np.ndarray, str]:
    """:func:`noise_variance`, with the unweighted model's residual for its last resort."""
    if frfs.hit_spectra is None and frfs.coherence is None:
        a = _real_columns(design)
        y = np.concatenate([frfs.frf.real.T, frfs.frf.imag.T], axis=0)
        coef, *_ = np.linalg.lstsq(a, y, rcond=None)
        r = y - a @ coef
        n = frfs.freq_hz.size
        return noise_variance(frfs, (r[:n] + 1j * r[n:]).T)
    var, source = noise_variance(frfs)
    return np.maximum(var, 1e-300), source


def _real_columns(design: np.ndarray) -> np.ndarray:
    return np.concatenate([design.real, design.imag], axis=0)


def _trial_gains(s_prime, trial_poles, q_basis, resid, row_w, block: int = 128):
    """``sum_r g_r`` of one trial pole pair per line, whitened (see the module notes).

    With ``e_r`` orthogonal to the model's columns, ``C^T e_r = c^T e_r`` and ``C^T C = c^T c
    - (Q^T c)^T (Q^T c)``, so all trials cost three matrix products. The columns
    ``1/(s'-l) + 1/(s'-conj l)`` and ``i (1/(s'-l) - 1/(s'-conj l))`` are formed in real
    arithmetic, in blocks of trials (the arrays stay in cache).
    """
    a, b = s_prime.real[:, None], s_prime.imag[:, None]
    out = np.empty(trial_poles.size)
    for start in range(0, trial_poles.size, block):
        lam = trial_poles[start:start + block][None, :]
        u = a - lam.real  # s' - l = u + i (b - w_d), s' - conj l = u + i (b + w_d)
        v1, v2 = b - lam.imag, b + lam.imag
        d1, d2 = 1.0 / (u * u + v1 * v1), 1.0 / (u * u + v2 * v2)
        c1 = np.concatenate([u * (d1 + d2), -(v1 * d1 + v2 * d2)], axis=0) * row_w
        c2 = np.concatenate([v1 * d1 - v2 * d2, u * (d1 - d2)], axis=0) * row_w
        norm = 1.0 / np.sqrt(np.einsum("ft,ft->t", c1, c1) + np.einsum("ft,ft->t", c2, c2))
        c1 *= norm
        c2 *= norm
        p1, p2 = c1.T @ resid, c2.T @ resid  # (n_trial, n_frf)
        q1, q2 = q_basis.T @ c1, q_basis.T @ c2  # (k, n_trial)
        g11 = np.einsum("ft,ft->t", c1, c1) - np.einsum("kt,kt->t", q1, q1)
        g22 = np.einsum("ft,ft->t", c2, c2) - np.einsum("kt,kt->t", q2, q2)
        g12 = np.einsum("ft,ft->t", c1, c2) - np.einsum("kt,kt->t", q1, q2)
        det = np.maximum(g11 * g22 - g12**2, 1e-14 * (g11 * g22 + 1e-300))
        # e^T C (C^T C)^-1 C^T e for the 2 x 2 Gram matrix, summed over the FRFs
        g = (g22[:, None] * p1**2 - 2 * g12[:, None] * p1 * p2 + g11[:, None] * p2**2)
        out[start:start + block] = np.sum(g, axis=1) / det
    return out


@dataclass(frozen=True)
class _Whitened:
    """The model's least squares in whitened form: ``q_basis`` an orthonormal basis of its
    columns, ``resid`` the residual of every FRF (2 n_freq, n_frf), ``row_w`` the line
    weights (the noise variance as an FRF's level times a shape over the lines: sensor noise
    and hammer spectrum; so one basis serves every FRF)."""

    s_prime: np.ndarray
    q_basis: np.ndarray
    resid: np.ndarray
    row_w: np.ndarray
    source: str

    @classmethod
    def of(cls, frfs: FRFSet, poles: np.ndarray) -> "_Whitened":
        s_prime = 2j * np.pi * frfs.freq_hz + frfs.decay_rate_1_s
        design = _design(s_prime, np.asarray(poles, complex), frfs.power, True)
        var, source = _noise_for(frfs, design)
        level = np.median(var, axis=1)
        shape = np.median(var / level[:, None], axis=0)
        row_w = np.tile(1.0 / np.sqrt(shape), 2)[:, None]
        design_w = _real_columns(design) * row_w
        scale = np.linalg.norm(design_w, axis=0)
        scale[scale == 0] = 1.0
        q_basis, _ = np.linalg.qr(design_w / scale)
        y = np.concatenate([frfs.frf.real.T, frfs.frf.imag.T], axis=0)
        y = y * row_w / np.sqrt(level)[None]
        return cls(s_prime, q_basis, y - q_basis @ (q_basis.T @ y), row_w, source)


def pole_gain(frfs: FRFSet, poles: np.ndarray, extra: np.ndarray) -> np.ndarray:
    """The whitened chi-square gain of each candidate pole of ``extra`` (module notes).

    The gain of adding each pole of ``extra`` alone to the model of ``poles``: how much of
    the data a candidate mode explains.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs cut to the fitted band.
    poles : (n_modes,) array_like of complex
        The model's poles (structure's, rad/s, upper half plane).
    extra : complex or (n_extra,) array_like of complex
        The candidate poles (structure's, rad/s, upper half plane).

    Returns
    -------
    (n_extra,) ndarray of float
        The gain of each candidate (dimensionless; about ``n_frf`` for one that explains only
        noise).
    """
    w = _Whitened.of(frfs, poles)
    return _trial_gains(w.s_prime, np.atleast_1d(np.asarray(extra, complex)), w.q_basis,
                        w.resid, w.row_w)


def check_missing_modes(frfs: FRFSet, poles: np.ndarray, *, band_hz=None,
                        zeta_trial: float | None = None, min_noise_ratio: float = 30.0,
                        min_contrast: float = 5.0, baseline_rel: float = 0.08,
                        explain_widths: float = 1.0) -> MissingModeCheck:
    """Scan the band for modes the model lacks (see the module notes).

    Parameters
    ----------
    frfs : FRFSet
        The FRF set cut to the fitted band (its ``decay_rate_1_s`` is the window's).
    poles : (n_modes,) array_like of complex
        Every mode of the fit (structure's poles, rad/s, upper half plane), also those
        outside the reported band: they explain their own residual.
    band_hz : (float, float), optional
        Report peaks only inside this band ``(lo, hi)``, in Hz (default: all lines).
    zeta_trial : float or array_like of float, optional
        Damping ratio(s) of the trial mode (default ``ZETA_GRID``, 0.1 % to 3 %; each trial
        frequency keeps the damping that explains most).
    min_noise_ratio : float, optional
        The strength test: a peak needs ``chi2_gain >= min_noise_ratio * n_frf`` (default
        30).
    min_contrast : float, optional
        The sharpness test: a peak needs this many times the local median of ``chi2_gain``
        (default 5).
    baseline_rel : float, optional
        The local median's neighbourhood: the lines with ``|ln f - ln f0| <= baseline_rel``
        (default 0.08, about 8 %).
    explain_widths : float, optional
        A peak within this many windowed half-power bandwidths of a mode of ``poles`` (and at
        least two lines) is explained by it (default 1).

    Returns
    -------
    MissingModeCheck
        The scan over the lines of ``frfs`` and the peaks that pass both tests, each marked
        explained or not, with the noise's source.
    """
    poles = np.asarray(poles, complex)
    freq = frfs.freq_hz
    n_frf = frfs.n_frf
    n = freq.size
    w = _Whitened.of(frfs, poles)
    s_prime, q_basis, resid, row_w = w.s_prime, w.q_basis, w.resid, w.row_w
    zetas = ZETA_GRID if zeta_trial is None else np.atleast_1d(np.asarray(zeta_trial, float))
    omega0 = 2 * np.pi * freq
    log_f = np.log(freq)

    def gains_at(z: float) -> np.ndarray:
        return _trial_gains(s_prime, -z * omega0 + 1j * omega0 * np.sqrt(1 - z**2), q_basis,
                            resid, row_w)

    # the scan is O(lines^2) elementwise work a damping (most of an identification's time on
    # a long record): numpy releases the GIL in it, so the dampings share the cores as
    # threads, each with one BLAS thread
    with threadpool_limits(1), ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        gains = np.array(list(pool.map(gains_at, zetas)))  # (n_zeta, n)
    best = np.argmax(gains, axis=0)
    cols = np.arange(n)
    scan = pd.DataFrame({"f_hz": freq, "chi2_gain": gains[best, cols], "zeta": zetas[best],
                         "noise_level": float(n_frf)})
    # local maxima over the lines, for each trial damping, that pass the strength test, then
    # the sharpness test (the local median, only where it is needed); the same peak found at
    # several dampings is kept once (the strongest)
    lo, hi = (freq[0], freq[-1]) if band_hz is None else band_hz
    inside = (freq >= lo) & (freq <= hi)
    is_max = np.zeros(gains.shape, bool)
    is_max[:, 1:-1] = (gains[:, 1:-1] >= gains[:, :-2]) & (gains[:, 1:-1] > gains[:, 2:])
    contrast = np.zeros(gains.shape)
    for j, i in zip(*np.nonzero(is_max & (gains >= min_noise_ratio * n_frf) & inside)):
        local = np.median(gains[j, np.abs(log_f - log_f[i]) <= baseline_rel])
        contrast[j, i] = gains[j, i] / max(local, 1e-300)
    ok = contrast >= min_contrast
    f_modes, z_modes = poles_to_f_zeta(poles)
    half_width_hz = (z_modes * 2 * np.pi * f_modes + frfs.decay_rate_1_s) / (2 * np.pi)
    df = float(np.median(np.diff(freq))) if n > 1 else 0.0
    rows = []
    for j, i in sorted(zip(*np.nonzero(ok)), key=lambda ji: -gains[ji]):
        g = gains[j]
        # the peak's frequency between lines: a parabola through the line and its neighbours
        f_peak = float(freq[i])
        den = g[i - 1] - 2 * g[i] + g[i + 1]
        if den < 0:
            f_peak += float(0.5 * (g[i - 1] - g[i + 1]) / den) * float(freq[i + 1] - freq[i])
        width_hz = (zetas[j] * 2 * np.pi * f_peak + frfs.decay_rate_1_s) / (2 * np.pi)
        if any(abs(r["f_hz"] - f_peak) <= max(2 * width_hz, 2 * df) for r in rows):
            continue
        if f_modes.size:
            k = int(np.argmin(np.abs(f_modes - f_peak)))
            near, dist = float(f_modes[k]), abs(float(f_modes[k]) - f_peak)
            explained = bool(dist <= max(explain_widths * half_width_hz[k], 2 * df))
        else:
            near, explained = float("nan"), False
        rows.append({"f_hz": f_peak, "zeta": float(zetas[j]), "chi2_gain": float(g[i]),
                     "noise_ratio": float(g[i] / n_frf), "contrast": float(contrast[j, i]),
                     "nearest_mode_hz": near, "explained": explained})
    rows.sort(key=lambda r: r["f_hz"])
    peaks = pd.DataFrame(rows, columns=["f_hz", "zeta", "chi2_gain", "noise_ratio", "contrast",
                                        "nearest_mode_hz", "explained"])
    peaks = peaks.astype({"explained": bool, "f_hz": float, "chi2_gain": float})
    return MissingModeCheck(scan, peaks, w.source)


@dataclass(frozen=True)
class Selection:
    """The modes after the second look: ``modes`` (the table of
    :func:`ident.stabilization.select_modes` plus ``selection``: ``stable`` for a cluster of
    the diagram's rule, ``residual`` for one rescued by the residual), ``poles`` (structure's,
    rad/s, one per row), ``check`` (the missing-mode check of the final modes) and
    ``rescued_hz``."""

    modes: pd.DataFrame
    poles: np.ndarray
    check: MissingModeCheck
    rescued_hz: tuple


def second_look(est, frfs: FRFSet, band_hz, *, min_explained: float = 0.5,
                statuses=("s", "fv", "fd")) -> Selection:
    """The diagram's modes, and those its vector test lost that the residual asks for.

    A weakly excited mode (a torsion mode seen through a sensor near the axis, a mode next
    to a strong one) has a noisy modal vector: its poles stay stable in frequency and damping
    from order to order but fail the MAC test, so the diagram's rule drops it. Such a
    cluster (``statuses``, stable over as many orders as the rule asks) is added only when the
    missing-mode check (:func:`check_missing_modes`) finds an unexplained peak within two
    half-power bandwidths of it, and the cluster's own pole explains at least
    ``min_explained`` of that peak's chi-square gain: a noise cluster explains no peak, so
    none is added where the data do not demand a mode.

    Parameters
    ----------
    est : ident.rfp.RFP
        A fitted :class:`ident.rfp.RFP`.
    frfs : FRFSet
        The set cut to its band (``est.band_hz_``).
    band_hz : (float, float)
        The reported band ``(lo, hi)`` in Hz: the final check reports the peaks inside it.
    min_explained : float, optional
        The fraction of a peak's chi-square gain a cluster's pole must explain to be added
        (default 0.5).
    statuses : tuple of str, optional
        The diagram statuses of the poles of the wider clusters (default ``s``, ``fv`` and
        ``fd``; see ``ident.stabilization.STATUS_LABELS``).

    Returns
    -------
    Selection
        The modes (those of ``est`` and the rescued ones, sorted by frequency), their
        structure's poles (rad/s), the missing-mode check of all of them, cut to ``band_hz``,
        and the rescued modes' frequencies (Hz).
    """
    from ident import stabilization
    from ident.frf import correct_poles

    primary = est.modes_.assign(selection="stable")
    poles = np.asarray(est.poles_, complex)
    check = check_missing_modes(frfs, poles, band_hz=est.band_hz_)
    peaks = check.peaks.loc[~check.peaks["explained"]].sort_values("chi2_gain", ascending=False)
    rescued = []
    if len(peaks):
        wide = stabilization.modes_frame(stabilization.select_mode_arrays(
            est.diagram_arrays_, min_fraction=est.min_fraction, statuses=statuses,
            decay_rate_1_s=est.decay_rate_1_s_))
        f_known = primary["f_hz"].to_numpy(float)
        new = wide[[np.min(np.abs(f_known - f) / f, initial=np.inf) > 0.003
                    for f in wide["f_hz"]]] if len(wide) else wide
        df = float(np.median(np.diff(frfs.freq_hz)))
        for _, peak in peaks.iterrows():
            width_hz = (peak["zeta"] * 2 * np.pi * peak["f_hz"] + frfs.decay_rate_1_s) / (2 * np.pi)
            near = new[np.abs(new["f_hz"] - peak["f_hz"]) <= max(2 * width_hz, 2 * df)]
            near = near[~near.index.isin([i for i, _ in rescued])]
            if near.empty:
                continue
            idx = (near["f_hz"] - peak["f_hz"]).abs().idxmin()
            pole = correct_poles(near.loc[idx, "pole_re"] + 1j * near.loc[idx, "pole_im"],
                                 frfs.decay_rate_1_s)
            gain = float(pole_gain(frfs, poles, pole)[0])
            if gain >= min_explained * float(peak["chi2_gain"]):
                rescued.append((idx, complex(pole)))
    if not rescued:
        return Selection(primary, poles, _in_band(check, band_hz), ())
    extra = new.loc[[i for i, _ in rescued]].assign(selection="residual")
    modes = pd.concat([primary, extra]).sort_values("f_hz", kind="stable").reset_index(drop=True)
    all_poles = correct_poles(modes["pole_re"].to_numpy() + 1j * modes["pole_im"].to_numpy(),
                              frfs.decay_rate_1_s)
    final = check_missing_modes(frfs, all_poles, band_hz=band_hz)
    return Selection(modes, all_poles, final, tuple(float(f) for f in extra["f_hz"]))


def _in_band(check: MissingModeCheck, band_hz) -> MissingModeCheck:
    """The check with its peaks cut to ``band_hz``."""
    p = check.peaks
    keep = (p["f_hz"] >= band_hz[0]) & (p["f_hz"] <= band_hz[1])
    return MissingModeCheck(check.scan, p.loc[keep].reset_index(drop=True), check.noise_source)
