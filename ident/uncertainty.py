"""95 % intervals of natural frequencies and damping ratios by bootstrap.

Notes
-----
With the hits' spectra at hand (a hammer test), each replicate draws the accepted hits of every
point with replacement, forms H1 again and repeats the estimator: the RFP at every order of the
diagram (the Sanathanan-Koerner line weights of the original fit are kept, so a replicate costs
one set of normal equations) and the median over the orders of the pole nearest each mode.
Without hits (FRFs read from a UFF file) the replicate adds to the fitted model the measured
residual with every line's phase drawn at random (a wild bootstrap over frequency lines). The
interval is the 2.5 and 97.5 percentiles of the replicates.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from ident.frf import FRFSet, correct_poles, frf_estimates, poles_to_f_zeta
from ident.rfp import RFPSystem, build_system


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
) -> pd.DataFrame:
    """Bootstrap 95 % intervals for the modes at ``ref_poles`` (structure's, rad/s).

    ``frfs`` is the set cut to the fitted band; ``system`` the fit's final (SK-weighted)
    system, whose bases and line weights every replicate reuses; ``synthesized`` the fitted model on the band (needed when ``frfs`` has no hits).
    Returns one row a mode: ``f_ci95_lo_hz``, ``f_ci95_hi_hz``, ``zeta_ci95_lo``,
    ``zeta_ci95_hi``, ``n_boot`` (replicates that found the mode).
    """
    rng = np.random.default_rng(seed)
    ref_poles = np.asarray(ref_poles, complex)
    orders = list(orders)
    max_order = max(orders)
    spectra = frfs.hit_spectra
    f_rep = np.full((n_boot, ref_poles.size), np.nan)
    z_rep = np.full((n_boot, ref_poles.size), np.nan)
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
        if components is not None:
            h = components.T @ h
        replicate = replace(frfs, frf=h, hit_spectra=None, coherence=None, h2=None,
                            responses=("principal",) * h.shape[0],
                            points=tuple(str(i) for i in range(h.shape[0])), n_averages=())
        rep_system = build_system(replicate, max_order, reuse=system)
        f_rep[b], z_rep[b] = _estimate(rep_system, orders, ref_poles, frfs.decay_rate_1_s, tol)
    with np.errstate(all="ignore"):
        ok = np.isfinite(f_rep)
        lo_f = np.array([np.percentile(f_rep[ok[:, k], k], 2.5) if ok[:, k].any() else np.nan
                         for k in range(ref_poles.size)])
        hi_f = np.array([np.percentile(f_rep[ok[:, k], k], 97.5) if ok[:, k].any() else np.nan
                         for k in range(ref_poles.size)])
        lo_z = np.array([np.percentile(z_rep[ok[:, k], k], 2.5) if ok[:, k].any() else np.nan
                         for k in range(ref_poles.size)])
        hi_z = np.array([np.percentile(z_rep[ok[:, k], k], 97.5) if ok[:, k].any() else np.nan
                         for k in range(ref_poles.size)])
    return pd.DataFrame({"f_ci95_lo_hz": lo_f, "f_ci95_hi_hz": hi_f, "zeta_ci95_lo": lo_z,
                         "zeta_ci95_hi": hi_z, "n_boot": ok.sum(axis=0)})
