"""95 % intervals of frequencies and damping ratios: a bootstrap widened by the estimate's bias.

Notes
-----
With the hits' spectra at hand (a hammer test), each replicate draws the accepted hits of every
point with replacement, forms H1 again and repeats the estimator. The reported estimate of a
mode is its pole refined on its own band (``ident.refine.refine_poles``), and so is each
replicate's: from the same start (the global fit's poles, its neighbours held at theirs) and
with the FRF weights of the estimate's fit. A mode that could not be refined keeps the global fit's
estimate, and its replicates repeat the RFP at every order of the diagram (the
Sanathanan-Koerner line weights of the original fit are kept, so a replicate costs one set of
normal equations) and take, for each mode, the pole nearest it at the highest order that has
one. Without hits (FRFs read from a UFF file) the replicate adds to the fitted model the
measured residual with every line's phase drawn at random (a wild bootstrap over frequency
lines).

The interval of a frequency, and likewise of a damping ratio, is

    estimate +- t sqrt(s_boot^2 + b^2),   b^2 = max(0, d^2 - s_d^2)

with ``t`` Student's 97.5 % point for the number of bootstrap replicates less one (2.09 for
the 20 that ``identify`` draws; :func:`t95`):

- ``s_boot``, the replicates' standard deviation, times ``c = sqrt(n / (n - 1))`` for the
  median number n of hits a point (:func:`small_sample_inflation`): resampling three hits
  spreads a mean by only 2/3 of its variance;
- ``b``, the estimate's bias, which a bootstrap does not see when every replicate shares it.
  For a refined mode, ``d`` is how far the refined pole moves when its band is widened to
  f/1.3..1.3 f (``ident.refine.WIDE_BAND_RATIO``): what the band's model (its modes, the
  neighbours held at the global fit's poles, a linear polynomial) lacks shows as a
  dependence on the band. On the virtual lab's tests the refined poles' errors spread 1.2 to
  1.4 times as much as the bootstrap alone says, at noise x1 and x10 alike (seeds 5000 to
  5009), and the bootstrap alone covered 87 to 92 % of frequencies and 82 to 91 % of damping
  ratios. Where the wider band's refinement fails (a search that does not converge, a pole
  that runs off), d counts as 0 and the interval is the bootstrap's alone. For a mode left at the global fit's estimate, ``d`` is the difference between
  :func:`local_refit` (the global estimator on the lines from f/1.15 to 1.15 f alone, its
  edges kept off the neighbouring modes) and the estimate: one denominator over the whole
  wide band has to carry every mode and residual term, and what it cannot carry shifts the
  poles slightly, the same in every test of a racket. Either ``d`` also carries its own
  noise; ``s_d``, its standard deviation over the same replicates (each one refitted the
  same way), is taken off its square, so that the noise of the bias estimate does not widen
  the interval again.

The mode's spread across the diagram's orders (``f_spread_hz``, ``zeta_spread`` in MODEL.json)
is reported but not in the interval: it measured the bias poorly (from 0.5 to 1000 times
``s_boot`` on modes with the same error).

No interval is given (NaN, null in MODEL.json, ``n/a`` in tables) from fewer than
``MIN_HITS_PER_POINT`` usable hits a point (:func:`intervals_unavailable` says why): every
replicate would be the same FRF. An interval is centred on its estimate, so it always holds it.

How the rule was chosen, and how well it covers the truth: docs/guide/identification.md.
``benchmarks/bench_ident.py --coverage N`` measures the coverage on new seeds.
"""

from __future__ import annotations

import warnings
from dataclasses import replace
from typing import NamedTuple

import numpy as np
import pandas as pd

from ident.frf import FRFSet, correct_poles, frf_estimates, poles_to_f_zeta
from ident.refine import LOCAL_BAND_RATIO, WIDE_BAND_RATIO, local_band, refine_poles
from ident.rfp import RFPSystem, build_system, build_system_sk, compress, max_order_for

MIN_HITS_PER_POINT = 2  # fewer, and a bootstrap over hits cannot see the noise at all
LOCAL_ORDERS = (4, 6, 8)  # its orders (2 to 4 modes in the band); the highest that has the mode
INTERVAL_METHOD = ("estimate +- t sqrt((sqrt(n/(n-1)) s_boot)^2 + max(0, d^2 - s_d^2)), t "
                   "Student's 97.5 % point for the bootstrap replicates less one: "
                   "s_boot over bootstrap replicates of the hits (n hits a point), each "
                   "refined on the mode's own band as the estimate, d the refined pole on "
                   "f/1.3..1.3 f minus the estimate, s_d its standard deviation over the "
                   "same replicates; f and zeta alike (a mode that could not be refined: the "
                   "global fit's estimate and replicates, d a refit on f/1.15..1.15 f)")


def _estimate(system: RFPSystem, orders, ref_poles: np.ndarray, decay: float, tol: float):
    """The estimator of :func:`ident.stabilization.select_modes` (``highest``): for each
    reference pole, the nearest pole within ``tol`` at the highest order that has one."""
    found = np.full(ref_poles.size, np.nan, complex)
    ref_f = np.abs(ref_poles)
    for m in sorted(orders, reverse=True):
        todo = np.flatnonzero(np.isnan(found.real))
        if todo.size == 0:
            break
        poles = correct_poles(system.solve(int(m))[0], decay)
        poles = poles[(poles.imag > 0) & (poles.real < 0)]  # as the diagram: decaying poles
        if poles.size == 0:
            continue
        rel = np.abs(np.abs(poles)[:, None] - ref_f[None, todo]) / ref_f[None, todo]
        j = np.argmin(rel, axis=0)
        ok = rel[j, np.arange(todo.size)] <= tol
        found[todo[ok]] = poles[j[ok]]
    return poles_to_f_zeta(found)


def local_refit(frfs: FRFSet, ref_poles: np.ndarray, *, ratio: float = LOCAL_BAND_RATIO,
                orders=LOCAL_ORDERS, tol: float = 0.005,
                modes_hz=None) -> tuple[np.ndarray, np.ndarray]:
    """Each mode refitted on its own narrow band: (f_hz, zeta), NaN where it cannot be.

    For the mode at pole ``ref_poles[k]`` (structure's, rad/s), the same estimator as the
    global fit (principal FRFs, one Sanathanan-Koerner weighting, window-corrected poles) on
    the lines of ``frfs`` in :func:`local_band` (f/ratio to ratio f, its edges kept off the
    resonances of ``modes_hz``, every mode of the fit; default the modes of ``ref_poles``),
    at ``orders``; the pole nearest the mode (within ``tol``) at the highest order that has
    one. A narrow band holds few modes and little of what lies outside it, so this estimate
    is nearly free of the global fit's bias from the modes and residual terms across the
    wide band, at the cost of more noise.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs (cut to the fitted band; ``decay_rate_1_s`` the window's).
    ref_poles : (n_modes,) array_like of complex
        The modes' poles from the global fit (structure's, rad/s).
    ratio : float, optional
        As :func:`local_band` (default ``LOCAL_BAND_RATIO``, 1.15).
    orders : sequence of int, optional
        The model orders tried, the highest first (default ``LOCAL_ORDERS``, 4, 6 and 8;
        those the band's lines cannot support are left out).
    tol : float, optional
        The largest relative difference in natural frequency between a refitted pole and
        its reference (default 0.005).
    modes_hz : array_like of float, optional
        The natural frequencies (Hz) of every mode of the fit; None (default): those of
        ``ref_poles``.

    Returns
    -------
    f_hz : (n_modes,) ndarray of float
        The refitted natural frequencies in Hz (NaN where the refit did not find the mode).
    zeta : (n_modes,) ndarray of float
        The refitted damping ratios, window-corrected (NaN likewise).
    """
    ref_poles = np.asarray(ref_poles, complex)
    modes_hz = np.abs(ref_poles) / (2 * np.pi) if modes_hz is None else modes_hz
    bare = replace(frfs, coherence=None, h2=None, hit_spectra=None)
    f_out = np.full(ref_poles.size, np.nan)
    z_out = np.full(ref_poles.size, np.nan)
    for k, pole in enumerate(ref_poles):
        f0 = abs(pole) / (2 * np.pi)
        sub = bare.band(local_band(f0, modes_hz, ratio))
        top = min(max(orders), max_order_for(sub)) if sub.freq_hz.size >= 4 else 0
        usable = [o for o in orders if o <= top]
        if not usable:
            continue
        fitted, _ = compress(sub, 1e-7) if sub.n_frf > 1 else (sub, None)
        system = build_system_sk(fitted, top)
        for order in sorted(usable, reverse=True):
            poles = correct_poles(system.solve(int(order))[0], frfs.decay_rate_1_s)
            poles = poles[(poles.imag > 0) & (poles.real < 0)]
            if poles.size == 0:
                continue
            j = int(np.argmin(np.abs(np.abs(poles) - abs(pole))))
            if abs(abs(poles[j]) / abs(pole) - 1) <= tol:
                f_out[k], z_out[k] = (v[0] for v in poles_to_f_zeta(poles[j:j + 1]))
                break
    return f_out, z_out


def bootstrap_replicates(
    frfs: FRFSet,
    *,
    orders,
    ref_poles: np.ndarray,
    system: RFPSystem,
    synthesized: np.ndarray | None = None,
    components: np.ndarray | None = None,
    n_boot: int = 40,
    seed: int = 0,
    tol: float = 0.005,
    local: bool = False,
    modes_hz=None,
    refine: bool = False,
    refine_weights=(None, None),
    all_poles=None,
    global_fit: bool = True,
) -> Replicates:
    """The bootstrap replicates of each estimator.

    Each replicate's global estimate (with ``global_fit``), its :func:`local_refit` about
    ``ref_poles`` (with ``local``) and its refined poles (with ``refine``:
    ``ident.refine.refine_poles`` from ``ref_poles``).

    Parameters
    ----------
    frfs : FRFSet
        As :func:`bootstrap_intervals`.
    orders : sequence of int
        As :func:`bootstrap_intervals`.
    ref_poles : (n_modes,) array_like of complex
        As :func:`bootstrap_intervals` (rad/s).
    system : RFPSystem
        As :func:`bootstrap_intervals`.
    synthesized : (n_frf, n_freq) ndarray of complex, optional
        As :func:`bootstrap_intervals`.
    components : (n_frf, k) ndarray of float, optional
        As :func:`bootstrap_intervals`.
    n_boot : int, optional
        The number of replicates (default 40).
    seed : int, optional
        The seed of the random generator (default 0: the same replicates every run).
    tol : float, optional
        As :func:`bootstrap_intervals`.
    local : bool, optional
        Also refit every replicate locally (default False).
    modes_hz : array_like of float, optional
        As :func:`bootstrap_intervals` (Hz).
    refine : bool, optional
        Also refine every replicate's poles from ``ref_poles`` (default False), on the
        mode's own band and on the wider one (``ident.refine.WIDE_BAND_RATIO``).
    refine_weights : (weights, weights), optional
        The FRFs' weights of each mode's band in the two refinements (``Refined.weights``
        of the estimate's, so that every replicate is weighted as the estimate was); None:
        each replicate's own.
    all_poles : (n_all,) array_like of complex, optional
        With ``refine``: every mode's pole of the fit (rad/s), held in the bands as the
        estimate's refinement held them (``ident.refine.refine_poles``); default
        ``ref_poles``.
    global_fit : bool, optional
        Repeat the global estimator on every replicate (default True).

    Returns
    -------
    Replicates
        Each estimator's (n_boot, n_modes) natural frequencies (Hz) and damping ratios, NaN
        where a replicate did not find (or refine) the mode; None for those not asked for.

    Raises
    ------
    ValueError
        ``frfs`` has no hits' spectra and ``synthesized`` is None.
    """
    rng = np.random.default_rng(seed)
    ref_poles = np.asarray(ref_poles, complex)
    orders = list(orders)
    max_order = max(orders)
    spectra = frfs.hit_spectra
    f_rep = np.full((n_boot, ref_poles.size), np.nan)
    z_rep = np.full((n_boot, ref_poles.size), np.nan)
    f_loc = np.full((n_boot, ref_poles.size), np.nan)
    z_loc = np.full((n_boot, ref_poles.size), np.nan)
    f_ref = np.full((n_boot, ref_poles.size), np.nan)
    z_ref = np.full((n_boot, ref_poles.size), np.nan)
    f_wide = np.full((n_boot, ref_poles.size), np.nan)
    z_wide = np.full((n_boot, ref_poles.size), np.nan)
    if spectra is not None:
        f_spec, x_spec, hit_points, response_names = spectra
        hit_points = np.asarray(hit_points)
        groups = {p: np.flatnonzero(hit_points == p) for p in dict.fromkeys(hit_points)}
        order_of = {(r, p): i for i, (r, p) in enumerate(zip(frfs.responses, frfs.points))}
    for b in range(n_boot):
        if spectra is not None:
            h = np.array(frfs.frf, copy=True)
            for p, idx in groups.items():
                pick = rng.choice(idx, size=idx.size, replace=True)
                h1, _, _ = frf_estimates(f_spec[pick], x_spec[pick])
                for r, name in enumerate(response_names):
                    if (name, p) in order_of:
                        h[order_of[(name, p)]] = h1[r]
        else:
            if synthesized is None:
                raise ValueError("bootstrap_intervals needs synthesized FRFs when frfs has no hits")
            resid = frfs.frf - synthesized
            phase = np.exp(2j * np.pi * rng.random(resid.shape))
            h = synthesized + resid * phase
        if local:
            f_loc[b], z_loc[b] = local_refit(replace(frfs, frf=h, hit_spectra=None),
                                             ref_poles, tol=tol, modes_hz=modes_hz)
        if refine:
            replicate = replace(frfs, frf=h, hit_spectra=None)
            f, z, ok, _ = refine_poles(replicate, ref_poles, all_poles=all_poles,
                                       weights=refine_weights[0])
            f_ref[b], z_ref[b] = np.where(ok, f, np.nan), np.where(ok, z, np.nan)
            f, z, ok, _ = refine_poles(replicate, ref_poles, all_poles=all_poles,
                                       ratio=WIDE_BAND_RATIO, weights=refine_weights[1])
            f_wide[b], z_wide[b] = np.where(ok, f, np.nan), np.where(ok, z, np.nan)
        if not global_fit:
            continue
        if components is not None:
            h = components.T @ h
        replicate = replace(frfs, frf=h, hit_spectra=None, coherence=None, h2=None,
                            responses=("principal",) * h.shape[0],
                            points=tuple(str(i) for i in range(h.shape[0])), n_averages=())
        rep_system = build_system(replicate, max_order, reuse=system)
        f_rep[b], z_rep[b] = _estimate(rep_system, orders, ref_poles, frfs.decay_rate_1_s, tol)
    return Replicates(f_rep if global_fit else None, z_rep if global_fit else None,
                      f_loc if local else None, z_loc if local else None,
                      f_ref if refine else None, z_ref if refine else None,
                      f_wide if refine else None, z_wide if refine else None)


class Replicates(NamedTuple):
    """Bootstrap replicates, each (n_boot, n_modes), NaN where a replicate did not find the
    mode (or could not refine it); None for an estimator not asked for."""

    f_hz: np.ndarray | None          # the global fit's
    zeta: np.ndarray | None
    local_f_hz: np.ndarray | None    # local_refit's
    local_zeta: np.ndarray | None
    refined_f_hz: np.ndarray | None  # ident.refine.refine_poles'
    refined_zeta: np.ndarray | None
    wide_f_hz: np.ndarray | None     # the same on the wider band (ident.refine.WIDE_BAND_RATIO)
    wide_zeta: np.ndarray | None


def bootstrap_intervals(
    frfs: FRFSet,
    *,
    orders,
    ref_poles: np.ndarray,
    system: RFPSystem,
    synthesized: np.ndarray | None = None,
    components: np.ndarray | None = None,
    n_boot: int = 40,
    seed: int = 0,
    tol: float = 0.005,
    estimate_f_hz: np.ndarray | None = None,
    estimate_zeta: np.ndarray | None = None,
    local_bias: bool = True,
    modes_hz=None,
    refined=None,
    all_poles=None,
    refine_weights=None,
) -> pd.DataFrame:
    """95 % intervals for the modes at ``ref_poles`` (structure's, rad/s).

    Parameters
    ----------
    frfs : FRFSet
        ``frfs`` is the set cut to the fitted band.
    orders : sequence of int
        The diagram's orders a replicate is fitted at; for each mode it takes the pole
        nearest it at the highest order that has one.
    ref_poles : (n_modes,) array_like of complex
        The modes' poles (structure's, rad/s).
    system : RFPSystem
        The fit's final (SK-weighted) system, whose bases and line weights every replicate
        reuses.
    synthesized : (n_frf, n_freq) ndarray of complex, optional
        The fitted model on the band, in the data's kind (needed when ``frfs`` has no hits).
    components : (n_frf, k) ndarray of float, optional
        The principal-FRF basis of the fit (``RFP.components_``), which every replicate is
        projected on; None: the FRFs as they are.
    n_boot : int, optional
        The number of replicates (default 40).
    seed : int, optional
        The seed of the random generator (default 0: the same intervals every run).
    tol : float, optional
        The largest relative difference in natural frequency between a replicate's pole and
        its reference (default 0.005).
    estimate_f_hz, estimate_zeta : (n_modes,) array_like of float, optional
        ``estimate_*`` are the reported values (Hz, ratio; the interval's centre; default
        the replicates' median).
    local_bias : bool, optional
        Widen the intervals of the modes not refined by the global fit's bias (default
        True; see the module notes; without it, the bootstrap alone).
    modes_hz : array_like of float, optional
        ``modes_hz``, every mode of the fit (Hz), keeps the local refits' band edges off
        them.
    refined : (n_modes,) array_like of bool, optional
        Which estimates are ``ident.refine.refine_poles``' (default none): each replicate
        of such a mode is refined the same way from ``ref_poles``, and its interval is the
        refined replicates', widened by the refinement's dependence on its band (see the
        module notes). The refined modes' ``ref_poles`` are the poles the estimate's
        refinement started from.
    all_poles : (n_all,) array_like of complex, optional
        Every mode's pole of the fit that the estimate's refinement started from and held
        (rad/s; default ``ref_poles``).
    refine_weights : sequence of ndarray or None, optional
        Per mode, the FRFs' weights of the estimate's refinement (``Refined.weights``), which
        every replicate reuses; None: the estimate's refinement is repeated to get them.

    Returns
    -------
    DataFrame
        One row a mode: ``f_ci95_lo_hz``, ``f_ci95_hi_hz``, ``zeta_ci95_lo``,
        ``zeta_ci95_hi``; ``f_sd_boot_hz``, ``zeta_sd_boot`` (the replicates' standard
        deviation, small-sample corrected); ``f_bias_hz``, ``zeta_bias`` (the bias
        estimate d: for a refined mode the refined pole on the wider band, for another the
        local refit, minus the estimate) and ``f_bias_sd_hz``, ``zeta_bias_sd`` (its
        standard deviation over the replicates, s_d); ``n_boot`` (replicates that found the
        mode). Frequencies in Hz, damping ratios dimensionless; NaN where not available
        (all NaN, ``n_boot`` 0, when :func:`intervals_unavailable` says so).
    """
    columns = ("f_ci95_lo_hz", "f_ci95_hi_hz", "zeta_ci95_lo", "zeta_ci95_hi", "f_sd_boot_hz",
               "zeta_sd_boot", "f_bias_hz", "zeta_bias", "f_bias_sd_hz", "zeta_bias_sd")
    n_modes = np.asarray(ref_poles).size
    if intervals_unavailable(frfs) is not None:
        nan = np.full(n_modes, np.nan)
        return pd.DataFrame({**{c: nan for c in columns}, "n_boot": np.zeros(nan.size, int)})
    refined = np.zeros(n_modes, bool) if refined is None else np.asarray(refined, bool)
    need_global = not refined.all()
    weights = (None, None)
    if refined.any():
        # the wider band's refinement, from the estimate's start
        if refine_weights is None:
            refine_weights = refine_poles(frfs, ref_poles, all_poles=all_poles).weights
        wide = refine_poles(frfs, ref_poles, all_poles=all_poles, ratio=WIDE_BAND_RATIO)
        weights = (refine_weights, wide.weights)
    reps = bootstrap_replicates(
        frfs, orders=orders, ref_poles=ref_poles, system=system, synthesized=synthesized,
        components=components, n_boot=n_boot, seed=seed, tol=tol,
        local=local_bias and need_global, modes_hz=modes_hz, refine=bool(refined.any()),
        refine_weights=weights, all_poles=all_poles, global_fit=need_global)
    inflation = small_sample_inflation(frfs)
    nan = np.full(n_modes, np.nan)
    out = {c: nan.copy() for c in columns}
    out["n_boot"] = np.zeros(n_modes, int)
    if need_global:
        rows = _global_rule(frfs, reps, ref_poles, inflation, tol, estimate_f_hz, estimate_zeta,
                            local_bias, modes_hz)
        for c in out:
            out[c] = np.where(refined, out[c], rows[c])
    if refined.any():
        ok = wide.refined
        bias = (np.where(ok, wide.f_hz, np.nan), np.where(ok, wide.zeta, np.nan),
                reps.wide_f_hz, reps.wide_zeta)
        rows = _interval(reps.refined_f_hz, reps.refined_zeta, inflation, estimate_f_hz,
                         estimate_zeta, bias)
        for c in out:
            out[c] = np.where(refined, rows.get(c, nan), out[c])
    return pd.DataFrame(out)


def _global_rule(frfs, reps: Replicates, ref_poles, inflation: float, tol: float,
                 estimate_f_hz, estimate_zeta, local_bias: bool, modes_hz) -> dict:
    """The global fit's intervals, widened by its bias (``d``, ``s_d``) with ``local_bias``."""
    bias = None
    if local_bias:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # a mode no replicate found: NaN
            loc_f, loc_z = local_refit(frfs, ref_poles, tol=tol, modes_hz=modes_hz)
        bias = (loc_f, loc_z, reps.local_f_hz, reps.local_zeta)
    return _interval(reps.f_hz, reps.zeta, inflation, estimate_f_hz, estimate_zeta, bias)


def _interval(f_rep, z_rep, inflation: float, estimate_f_hz, estimate_zeta,
              bias=None) -> dict:
    """``estimate +- t sqrt(s_boot^2 + max(0, d^2 - s_d^2))`` from the replicates (f_rep,
    z_rep: (n_boot, n_modes)); ``bias``: (local f, local zeta, their replicates) for ``d``
    and ``s_d``, None for none."""
    n_modes = f_rep.shape[1]
    ok = np.isfinite(f_rep) & np.isfinite(z_rep)
    nan = np.full(n_modes, np.nan)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a mode no replicate found: NaN

        def sd(x):
            return inflation * np.nanstd(np.where(ok, x, np.nan), axis=0, ddof=1)

        def centre(x, given):
            return np.nanmedian(np.where(ok, x, np.nan), axis=0) if given is None \
                else np.asarray(given, float)

        sd_f, sd_z = sd(f_rep), sd(z_rep)
        centre_f, centre_z = centre(f_rep, estimate_f_hz), centre(z_rep, estimate_zeta)
        bias_f = bias_z = sd_bias_f = sd_bias_z = nan
        if bias is not None:
            loc_f, loc_z, loc_f_rep, loc_z_rep = bias
            bias_f, bias_z = loc_f - centre_f, loc_z - centre_z
            sd_bias_f, sd_bias_z = sd(loc_f_rep - f_rep), sd(loc_z_rep - z_rep)
    n_found = ok.sum(axis=0)
    quantile = t95(n_found)
    half_f = quantile * np.sqrt(sd_f**2 + debiased_square(bias_f, sd_bias_f))
    half_z = quantile * np.sqrt(sd_z**2 + debiased_square(bias_z, sd_bias_z))
    few = n_found < 2
    half_f[few] = np.nan
    half_z[few] = np.nan
    # centred on the reported estimate with a half-width >= 0: the interval holds it (a
    # damping interval clipped at 0 still does, the estimate being >= 0)
    return {"f_ci95_lo_hz": centre_f - half_f, "f_ci95_hi_hz": centre_f + half_f,
            "zeta_ci95_lo": np.minimum(np.maximum(centre_z - half_z, 0.0), centre_z),
            "zeta_ci95_hi": centre_z + half_z, "f_sd_boot_hz": sd_f, "zeta_sd_boot": sd_z,
            "f_bias_hz": bias_f, "zeta_bias": bias_z, "f_bias_sd_hz": sd_bias_f,
            "zeta_bias_sd": sd_bias_z, "n_boot": n_found}


def t95(n_replicates) -> np.ndarray:
    """Student's t 97.5 % point for standard deviations from ``n_replicates`` replicates
    (``n - 1`` degrees of freedom; NaN below 2): 2.09 for the default 20, where the normal
    distribution's 1.96 would take the replicates' spread for the exact one and cover about
    93.5 % instead of 95 %.

    Parameters
    ----------
    n_replicates : int or array_like of int
        The number of replicates behind each standard deviation.

    Returns
    -------
    ndarray of float
        The t quantile for each, the shape of ``n_replicates``; NaN where it is below 2.
    """
    from scipy import stats

    n = np.asarray(n_replicates, float)
    with np.errstate(invalid="ignore"):
        return np.where(n >= 2, stats.t.ppf(0.975, np.maximum(n - 1, 1)), np.nan)


def debiased_square(d: np.ndarray, s_d: np.ndarray) -> np.ndarray:
    """``max(0, d^2 - s_d^2)``: the square of a bias whose estimate ``d`` has noise ``s_d``.

    ``E[d^2] = b^2 + s_d^2``, so ``d^2`` alone overstates ``b^2`` by the estimate's own
    variance. Where the local refit missed the mode (``d`` NaN) there is no bias term (0);
    where its replicates did not give a spread (``s_d`` NaN) the whole ``d^2`` is kept.

    Parameters
    ----------
    d : array_like of float
        The bias estimates, in the estimate's unit (Hz, or a ratio for damping).
    s_d : array_like of float
        Their standard deviations, same unit, broadcast against ``d``.

    Returns
    -------
    ndarray of float
        ``max(0, d^2 - s_d^2)``, in the unit squared (NaN taken as 0).
    """
    d = np.nan_to_num(np.asarray(d, float))
    s_d = np.nan_to_num(np.asarray(s_d, float))
    return np.maximum(d**2 - s_d**2, 0.0)


def hits_per_point(frfs: FRFSet) -> float | None:
    """The median number of hits a point behind ``frfs`` (None without hits, e.g. UFF FRFs).

    Parameters
    ----------
    frfs : FRFSet
        FRFs with or without ``hit_spectra``.

    Returns
    -------
    float or None
        The median over the points of their hits (0 for an empty hit list); None without
        ``hit_spectra``.
    """
    if frfs.hit_spectra is None:
        return None
    points = np.asarray(frfs.hit_spectra[2])
    counts = np.array([np.sum(points == p) for p in dict.fromkeys(points)])
    return float(np.median(counts)) if counts.size else 0.0


def intervals_unavailable(frfs: FRFSet) -> str | None:
    """Why ``frfs`` cannot have 95 % intervals, or None when it can.

    A bootstrap over hits needs at least ``MIN_HITS_PER_POINT`` usable hits a point (the
    median over the points): from one hit a point every replicate is the same FRF, and the
    interval would be the spread across orders alone, which says nothing about the noise.
    FRFs without hits (a UFF file) are bootstrapped over their residual instead.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs to be bootstrapped.

    Returns
    -------
    str or None
        The reason (a text for a warning and MODEL.json), or None.
    """
    n = hits_per_point(frfs)
    if n is None or n >= MIN_HITS_PER_POINT:
        return None
    return (f"95 % intervals not available: {n:g} usable hit a point (median over the points), "
            f"a bootstrap over hits needs at least {MIN_HITS_PER_POINT}; hit each point "
            "again to have them")


def small_sample_inflation(frfs: FRFSet) -> float:
    """sqrt(n / (n - 1)) for the median number n of hits a point (1 without hits).

    Resampling n hits with replacement gives a mean whose spread over the replicates is
    (n - 1)/n of its sampling variance (the bootstrap's plug-in variance); at three hits a
    point that is a third too little.

    Parameters
    ----------
    frfs : FRFSet
        The FRFs to be bootstrapped.

    Returns
    -------
    float
        The factor on the replicates' standard deviation (>= 1; 1 without hits or with at
        most one hit a point).
    """
    n = hits_per_point(frfs)
    return float(np.sqrt(n / (n - 1))) if n is not None and n > 1 else 1.0
