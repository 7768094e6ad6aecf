"""Benchmark: our stabilization diagram (global RFP, orders 2..60) against sdypy-EMA's LSCF.

Both run over the same FRFs (H1 of a sample hammer test, as ``ident`` forms them), the same
band and the same orders (2, 4, ..., 60 poles; sdypy's ``pol_order_high=30`` gives exactly
these). Printed per method: wall time, and the worst relative error of frequency and damping
ratio against the sample's truth over its modes in 50-1000 Hz. For us the modes are the ones
selected automatically; for sdypy (which has no automatic selection) the pole nearest each
true mode at its highest order, a generous choice. Both methods' damping is corrected for the
exponential window in the same way. Ours takes ``ident.roots``' default root finder (numba's
compiled kernel when installed); the same diagram with the command line's roots (LAPACK's
eigenvalues, polished) is timed too and its ratio printed beside. Last line:
``speedup_vs_sdypy_lscf: X``.

Both run single-threaded (BLAS threads set to 1 before numpy loads, unless set already), each
timed as the best of ``REPEAT`` runs, the two interleaved so that a busy machine slows both.

With ``--seeds N`` it then makes N more hammer tests of each racket in the virtual lab (seeds
1000, 1001, ...; about 3 s each, in a temporary directory), runs both methods once on each and
prints, per racket, the median and the worst of each method's worst errors and on how many tests
ours is no worse than the peer's in both frequency and damping: on one recording the errors of
both are far inside the noise (the 95 % interval of a damping ratio is about 1e-3 relative), so
"no worse" means something only over many noise realisations.

With ``--noise`` it sweeps the virtual lab's sensor noise (``--levels``, default 1, 5, 10, 20,
30 and 50 times the lab's own) over ``--noise-seeds`` new hammer tests a racket and level (seeds
2000, ...) and prints, per racket and level, the whole identification's (``identify_detailed``)
modes found, missed (and whether the missing-mode check named each one within 1 % of its
frequency), spurious, the worst errors of the modes found, the share of 95 % intervals of f and
zeta that cover the truth, and sdypy-EMA's LSCF given the true frequencies (its pole nearest
each one at order 60): its worst errors. ``--coverage N`` runs N new hammer tests a racket at
the levels of ``--levels`` (default 1 and 10; seeds 5000, ..., not those the intervals were
calibrated on) and prints each mode's coverage. ``--keep DIR`` keeps the recordings there and
reuses them. A realisation costs about 5 s of simulation and 3 to 8 s of identification.

Usage: ``python benchmarks/bench_ident.py [--seeds N] [--noise] [--coverage N] [RACKET ...]``
(default: the three sample rackets); needs the ``bench`` extra (``sdypy-ema``).
"""

from __future__ import annotations

import os

# one BLAS thread for both methods: a fair, repeatable comparison on a shared machine
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np  # noqa: E402

import recordings  # noqa: E402
from ident.frf import correct_poles, poles_to_f_zeta  # noqa: E402
from ident.identify import frfs_from_recording  # noqa: E402
from ident.rfp import RFP, hessenberg_eigvals  # noqa: E402
from ident.roots import default_method as default_roots_method  # noqa: E402
from ident.roots import method_for_this_run as roots_method_for_this_run  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "recordings" / "samples"
BAND_HZ = (80.0, 1200.0)
MAX_ORDER = 60
REPEAT = 15


def _errors(f_hz, zeta, truth):
    worst_f = worst_z = 0.0
    for mode in truth:
        k = int(np.argmin(np.abs(f_hz - mode["f_hz"]))) if len(f_hz) else None
        if k is None or abs(f_hz[k] / mode["f_hz"] - 1) > 0.01:
            return np.inf, np.inf
        worst_f = max(worst_f, abs(f_hz[k] / mode["f_hz"] - 1))
        worst_z = max(worst_z, abs(zeta[k] / mode["zeta"] - 1))
    return worst_f, worst_z


def _best_times(fn_a, fn_b):
    """Best-of-REPEAT wall times of two functions run alternately, and their last results."""
    best = [np.inf, np.inf]
    out = [None, None]
    for _ in range(REPEAT):
        for i, fn in enumerate((fn_a, fn_b)):
            t0 = time.perf_counter()
            out[i] = fn()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best, out


def _load(path: Path):
    truth = json.loads(path.with_name(path.name[:-5] + ".truth.json").read_text())
    modes = [m for m in truth["modes"] if 50 <= m["f_hz"] <= 1000]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # points without accepted hits: not the point here
        frfs, *_ = frfs_from_recording(recordings.read(path))
    return frfs, modes


def _methods(frfs):
    """The two diagrams as functions of no argument, and how to score each one's result."""
    from sdypy import EMA

    top = frfs.freq_hz <= BAND_HZ[1]

    def ours():
        return RFP(band_hz=BAND_HZ, max_order=MAX_ORDER).fit(frfs)

    def peer():
        model = EMA.Model(frf=frfs.frf[:, top], freq=frfs.freq_hz[top], lower=BAND_HZ[0],
                          upper=float(frfs.freq_hz[top][-1]), pol_order_high=MAX_ORDER // 2,
                          frf_form="accelerance")
        model.get_poles(method="lscf", show_progress=False)
        return model

    def score_ours(est, modes):
        return _errors(est.modes_["f_hz"].to_numpy(), est.modes_["zeta"].to_numpy(), modes)

    def score_peer(model, modes):
        poles = correct_poles(np.asarray(model.all_poles[-1]), frfs.decay_rate_1_s)
        f_peer, z_peer = poles_to_f_zeta(poles[poles.imag > 0])
        return _errors(f_peer, z_peer, modes)

    return ours, peer, score_ours, score_peer


def run(racket: str) -> tuple[float, float, float]:
    frfs, modes = _load(SAMPLES / f"{racket}_hammer.mcap")
    print(f"{racket}: {frfs.n_frf} FRFs, {frfs.band(BAND_HZ).freq_hz.size} lines in "
          f"{BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz, orders 2..{MAX_ORDER}, window 1/tau "
          f"{frfs.decay_rate_1_s:.3f} 1/s")
    ours, peer, score_ours, score_peer = _methods(frfs)
    (ours_s, peer_s), (est, model) = _best_times(ours, peer)
    f_ours, z_ours = score_ours(est, modes)
    print(f"  ident RFP stabilization: time {ours_s:.3f} s, worst f error {f_ours:.2e}, "
          f"worst zeta error {z_ours:.2e}, {len(est.modes_)} modes selected "
          f"({est.components_.shape[1]} principal FRFs)")
    f_err, z_err = score_peer(model, modes)
    print(f"  sdypy-EMA LSCF:          time {peer_s:.3f} s, worst f error {f_err:.2e}, "
          f"worst zeta error {z_err:.2e} (nearest poles at order {MAX_ORDER})")
    ok = f_ours <= f_err and z_ours <= z_err
    print(f"  errors no worse than the peer's: {ok}")
    # the same diagram with the command line's roots (LAPACK's eigenvalues, polished)
    with roots_method_for_this_run("lapack"):
        lapack_s = min(_timed(ours) for _ in range(REPEAT))
    print(f"  ident RFP with the command line's roots (LAPACK, polished): time "
          f"{lapack_s:.3f} s, {peer_s / lapack_s:.2f} times faster than the peer")
    # the roots of 30 polynomials of degree 2..60, which both methods must find: ours by the
    # warm-started Aberth iteration in the three-term basis, LAPACK's QR iterations on the
    # same colleague matrices for comparison (the peer's companion matrices cost the same)
    system = est.system_
    orders = np.asarray(est.orders_)
    coefs = np.zeros((orders.size, orders.max() + 1))
    for i, m in enumerate(orders):
        coefs[i, : m + 1] = system._denominator(int(m))
    mats = [system._colleague(int(m), coefs[i, : m + 1]) for i, m in enumerate(orders)]
    aberth_s = min(_timed(lambda: system.denominator_roots(orders, coefs)) for _ in range(REPEAT))
    qr_s = min(_timed(lambda: [hessenberg_eigvals(c) for c in mats]) for _ in range(REPEAT))
    found = system.denominator_roots(orders, coefs)
    print(f"  roots of the {orders.size} orders: ours (Ehrlich-Aberth, converged on "
          f"{int(found.converged.sum())} of {orders.size}, up to {int(found.sweeps.max())} "
          f"sweeps) {aberth_s * 1e3:.1f} ms, "
          f"LAPACK QR on the same matrices {qr_s * 1e3:.1f} ms; all but the roots: ours "
          f"{(ours_s - aberth_s) * 1e3:.1f} ms, peer (less QR) {(peer_s - qr_s) * 1e3:.1f} ms")
    return ours_s, peer_s, lapack_s


def _timed(fn) -> float:
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def over_seeds(racket: str, n_seeds: int, folder: Path) -> tuple[int, int]:
    """Both methods on ``n_seeds`` new hammer tests of ``racket``; returns (no worse, tests)."""
    from lab.session import make_session, write_session

    rows = []
    for k in range(n_seeds):
        seed = 1000 + k
        path = folder / f"{racket}_seed{seed}.mcap"
        write_session(make_session(racket, "hammer_test", seed), path,
                      generator=f"benchmarks/bench_ident.py --seeds (seed {seed})")
        frfs, modes = _load(path)
        ours, peer, score_ours, score_peer = _methods(frfs)
        rows.append((*score_ours(ours(), modes), *score_peer(peer(), modes)))
        path.unlink()
        print(f"  seed {seed}: ours f {rows[-1][0]:.2e} zeta {rows[-1][1]:.2e} | peer f "
              f"{rows[-1][2]:.2e} zeta {rows[-1][3]:.2e}", flush=True)
    e = np.array(rows)
    no_worse = int(np.sum((e[:, 0] <= e[:, 2]) & (e[:, 1] <= e[:, 3])))
    print(f"{racket} over {n_seeds} seeds: median / worst of the worst errors")
    print(f"  ours: f {np.median(e[:, 0]):.2e} / {e[:, 0].max():.2e}, "
          f"zeta {np.median(e[:, 1]):.2e} / {e[:, 1].max():.2e}")
    print(f"  peer: f {np.median(e[:, 2]):.2e} / {e[:, 2].max():.2e}, "
          f"zeta {np.median(e[:, 3]):.2e} / {e[:, 3].max():.2e}")
    print(f"  ours no worse in both: {no_worse} of {n_seeds}")
    return no_worse, n_seeds


# ------------------------------------------------------------------ noise sweep and coverage
NOISE_LEVELS = (1.0, 5.0, 10.0, 20.0, 30.0, 50.0)
COVERAGE_LEVELS = (1.0, 10.0)
# the interval rule was chosen on seeds 3000-3019 and revised on 4000-4019 (ident/uncertainty.py);
# it is measured on others
COVERAGE_SEED = 5000
MATCH_RTOL = 0.005  # a mode found: within 0.5 % of a true mode in frequency
WARN_RTOL = 0.01  # a missed mode named: an unexplained peak within 1 % of it


def _hammer_test(racket: str, seed: int, noise_scale: float, folder: Path) -> Path:
    """A virtual-lab hammer test of ``racket`` with its sensor noise times ``noise_scale``
    (and the truth beside it), made once in ``folder``."""
    path = folder / f"{racket}_seed{seed}_noise{noise_scale:g}.mcap"
    if path.exists():
        return path
    from lab.session import make_session, write_session

    session = make_session(racket, "hammer_test", seed, noise_scale=noise_scale)
    write_session(session, path, generator=f"benchmarks/bench_ident.py (seed {seed}, noise "
                                           f"x{noise_scale:g})")
    return path


def _truth(path: Path) -> dict:
    return json.loads(path.with_name(path.name[:-5] + ".truth.json").read_text())


def realisation(racket: str, seed: int, noise_scale: float, folder: Path,
                peer: bool) -> dict:
    """Identify one hammer test and score it against its truth (and the peer's, if asked)."""
    from ident.identify import identify_detailed

    path = _hammer_test(racket, seed, noise_scale, folder)
    truth = _truth(path)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the missing-mode warnings are scored from the model
        result = identify_detailed(path)
    ident_s = time.perf_counter() - t0
    model = result.model
    lo, hi = model.provenance["band_hz"]
    true_modes = [m for m in truth["modes"] if lo <= m["f_hz"] <= hi]
    true_all = np.array([m["f_hz"] for m in truth["modes"]])
    f_hz, zeta, table = model.f_hz, model.zeta, model.modes
    peaks = np.array([p["f_hz"] for p in
                      model.quality["missing_mode_check"]["unexplained_peaks"]], float)
    out = {"racket": racket, "seed": seed, "noise": noise_scale, "ident_s": ident_s,
           "n_true": len(true_modes), "found": 0, "missed": [], "missed_named": 0,
           "spurious": [float(f) for f in f_hz
                        if np.min(np.abs(true_all / f - 1)) > MATCH_RTOL],
           "err_f": 0.0, "err_zeta": 0.0, "modes": [],
           "rescued": len(model.quality["missing_mode_check"]["modes_rescued_by_residual_hz"]),
           "unexplained": peaks.tolist()}
    for mode in true_modes:
        k = int(np.argmin(np.abs(f_hz - mode["f_hz"]))) if f_hz.size else -1
        if k < 0 or abs(f_hz[k] / mode["f_hz"] - 1) > MATCH_RTOL:
            out["missed"].append(mode["label"])
            out["missed_named"] += bool(peaks.size and
                                        np.min(np.abs(peaks / mode["f_hz"] - 1)) <= WARN_RTOL)
            continue
        row = table.iloc[k]
        e_f, e_z = abs(f_hz[k] / mode["f_hz"] - 1), abs(zeta[k] / mode["zeta"] - 1)
        out["found"] += 1
        out["err_f"] = max(out["err_f"], e_f)
        out["err_zeta"] = max(out["err_zeta"], e_z)
        out["modes"].append({
            "label": mode["label"], "err_f": e_f, "err_zeta": e_z,
            "covers_f": bool(row["f_ci95_lo_hz"] <= mode["f_hz"] <= row["f_ci95_hi_hz"]),
            "covers_zeta": bool(row["zeta_ci95_lo"] <= mode["zeta"] <= row["zeta_ci95_hi"])})
    if peer:
        _, peer_fn, _, score_peer = _methods(result.frfs)
        modes_50_1000 = [m for m in true_modes if 50 <= m["f_hz"] <= 1000]
        out["peer_err_f"], out["peer_err_zeta"] = score_peer(peer_fn(), modes_50_1000)
        ours = [m for m in out["modes"] if m["label"] in {t["label"] for t in modes_50_1000}]
        out["err_f_50_1000"] = max((m["err_f"] for m in ours), default=np.inf) \
            if len(ours) == len(modes_50_1000) else np.inf
        out["err_zeta_50_1000"] = max((m["err_zeta"] for m in ours), default=np.inf) \
            if len(ours) == len(modes_50_1000) else np.inf
    return out


def _coverage(rows: list[dict]) -> tuple[float, float, int]:
    modes = [m for r in rows for m in r["modes"]]
    if not modes:
        return np.nan, np.nan, 0
    return (float(np.mean([m["covers_f"] for m in modes])),
            float(np.mean([m["covers_zeta"] for m in modes])), len(modes))


def noise_sweep(rackets, levels, n_seeds: int, folder: Path) -> list[dict]:
    """The noise sweep's table (one line a racket and level), and its rows."""
    rows = []
    print(f"noise sweep: {n_seeds} hammer test(s) a racket and level (seeds 2000..); modes in "
          "the reported band 80-1200 Hz; errors are the worst over the modes found (ours) and "
          "over the true modes in 50-1000 Hz (the peer, sdypy-EMA LSCF given the true "
          "frequencies, and ours over the same modes)")
    print(f"{'racket':8} {'noise':>5} {'found':>7} {'missed (named)':>16} {'spurious':>8} "
          f"{'f err':>8} {'zeta err':>8} {'cov f':>6} {'cov z':>6} | {'ours f':>8} "
          f"{'ours z':>8} {'peer f':>8} {'peer z':>8} | {'kept by residual':>16} "
          f"{'ident s':>7}")
    for racket in rackets:
        for level in levels:
            here = [realisation(racket, 2000 + k, level, folder, peer=True)
                    for k in range(n_seeds)]
            rows.extend(here)
            found = sum(r["found"] for r in here)
            total = sum(r["n_true"] for r in here)
            missed = [m for r in here for m in r["missed"]]
            named = sum(r["missed_named"] for r in here)
            spurious = sum(len(r["spurious"]) for r in here)
            cov_f, cov_z, _ = _coverage(here)
            worst = lambda key: max(r[key] for r in here)  # noqa: E731
            miss_text = f"{len(missed)} ({named})" + (f" {','.join(sorted(set(missed)))}"
                                                      if missed else "")
            print(f"{racket:8} {level:>5g} {found:>3}/{total:<3} {miss_text:>16} {spurious:>8} "
                  f"{worst('err_f'):>8.1e} {worst('err_zeta'):>8.1e} {cov_f:>6.0%} "
                  f"{cov_z:>6.0%} | {worst('err_f_50_1000'):>8.1e} "
                  f"{worst('err_zeta_50_1000'):>8.1e} {worst('peer_err_f'):>8.1e} "
                  f"{worst('peer_err_zeta'):>8.1e} | {sum(r['rescued'] for r in here):>16} "
                  f"{np.median([r['ident_s'] for r in here]):>7.1f}", flush=True)
            for r in here:
                if r["missed"] or r["unexplained"]:
                    print(f"    seed {r['seed']}: missed {r['missed']}, the check's unexplained "
                          f"peaks {[round(f, 1) for f in r['unexplained']]} Hz")
    return rows


def coverage_runs(rackets, levels, n_seeds: int, folder: Path) -> list[dict]:
    """Each mode's 95 % interval coverage over ``n_seeds`` new hammer tests."""
    rows = []
    print(f"interval coverage: {n_seeds} hammer tests a racket and level (seeds "
          f"{COVERAGE_SEED}..), the "
          "share whose 95 % interval of f and of zeta holds the truth")
    for racket in rackets:
        for level in levels:
            here = [realisation(racket, COVERAGE_SEED + k, level, folder, peer=False)
                    for k in range(n_seeds)]
            rows.extend(here)
            cov_f, cov_z, n = _coverage(here)
            by_label: dict[str, list] = {}
            for m in (m for r in here for m in r["modes"]):
                by_label.setdefault(m["label"], []).append(m)
            # counts, not only shares: with 20 tests a mode, a 95 % interval covers 18 to 20
            # of them in 92 % of such runs (binomial), 17 or fewer in 8 %
            per = " ".join(f"{lab} {sum(m['covers_f'] for m in ms)}/"
                           f"{sum(m['covers_zeta'] for m in ms)} of {len(ms)}"
                           for lab, ms in by_label.items())
            missed = sum(len(r["missed"]) for r in here)
            print(f"  {racket:8} noise x{level:<4g} f {cov_f:.1%} zeta {cov_z:.1%} over {n} "
                  f"mode intervals ({missed} modes missed); per mode, intervals covering "
                  f"f/zeta: {per}", flush=True)
    cov_f, cov_z, n = _coverage(rows)
    print(f"coverage_f: {cov_f:.3f}  coverage_zeta: {cov_z:.3f}  (over {n} intervals)")
    return rows


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rackets", nargs="*", default=["IS-10", "TSL", "EOS120A"])
    parser.add_argument("--seeds", type=int, default=0,
                        help="also compare the errors over this many new hammer tests a racket")
    parser.add_argument("--noise", action="store_true",
                        help="sweep the virtual lab's sensor noise (see --levels)")
    parser.add_argument("--noise-seeds", type=int, default=2,
                        help="hammer tests a racket and noise level in the sweep (default 2)")
    parser.add_argument("--coverage", type=int, default=0, metavar="N",
                        help="95 %% interval coverage over N hammer tests a racket and level")
    parser.add_argument("--levels", type=float, nargs="+", default=None,
                        help="noise levels (times the lab's noise) of --noise or --coverage")
    parser.add_argument("--keep", type=Path, default=None, metavar="DIR",
                        help="keep the hammer tests of --noise and --coverage in DIR (reused)")
    parser.add_argument("--skip-timing", action="store_true",
                        help="skip the timing comparison on the sample recordings")
    args = parser.parse_args(argv)
    if args.noise or args.coverage:
        with tempfile.TemporaryDirectory(prefix="bench-ident-") as tmp:
            folder = args.keep or Path(tmp)
            folder.mkdir(parents=True, exist_ok=True)
            if args.noise:
                noise_sweep(args.rackets, args.levels or NOISE_LEVELS, args.noise_seeds, folder)
            if args.coverage:
                coverage_runs(args.rackets, args.levels or COVERAGE_LEVELS, args.coverage,
                              folder)
        if args.skip_timing:
            return 0
    ours = peer = ours_lapack = 0.0
    print(f"roots: {default_roots_method()} (ident.roots' default in Python; the command line "
          f"takes LAPACK's); load {os.getloadavg()[0]:.1f} (1 min average), {os.cpu_count()} "
          "cores")
    for racket in args.rackets:
        a, b, c = run(racket)
        ours += a
        peer += b
        ours_lapack += c
    if args.seeds > 0:
        counts = []
        with tempfile.TemporaryDirectory(prefix="bench-ident-") as tmp:
            for racket in args.rackets:
                counts.append(over_seeds(racket, args.seeds, Path(tmp)))
        print(f"errors_no_worse_over_seeds: {sum(c[0] for c in counts)} of "
              f"{sum(c[1] for c in counts)}")
    print(f"speedup_vs_sdypy_lscf with the command line's roots: {peer / ours_lapack:.2f}")
    print(f"speedup_vs_sdypy_lscf: {peer / ours:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
