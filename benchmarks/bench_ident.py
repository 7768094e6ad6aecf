"""Benchmark: our stabilization diagram (global RFP, orders 2..60) against sdypy-EMA's LSCF.

Both run over the same FRFs (H1 of a sample hammer test, as ``ident`` forms them), the same
band and the same orders (2, 4, ..., 60 poles; sdypy's ``pol_order_high=30`` gives exactly
these). Printed per method: wall time, and the worst relative error of frequency and damping
ratio against the sample's truth over its modes in 50-1000 Hz. For us the modes are the ones
selected automatically; for sdypy (which has no automatic selection) the pole nearest each
true mode at its highest order, a generous choice. Both methods' damping is corrected for the
exponential window in the same way. Last line: ``speedup_vs_sdypy_lscf: X``.

Both run single-threaded (BLAS threads set to 1 before numpy loads, unless set already), each
timed as the best of ``REPEAT`` runs, the two interleaved so that a busy machine slows both.

Usage: ``python benchmarks/bench_ident.py [RACKET ...]`` (default: the three sample rackets);
needs the ``bench`` extra (``sdypy-ema``).
"""

from __future__ import annotations

import os

# one BLAS thread for both methods: a fair, repeatable comparison on a shared machine
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import sys
import time
import warnings
from pathlib import Path

import numpy as np  # noqa: E402

import recordings  # noqa: E402
from ident.frf import correct_poles, poles_to_f_zeta  # noqa: E402
from ident.identify import frfs_from_recording  # noqa: E402
from ident.rfp import RFP  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SAMPLES = ROOT / "recordings" / "samples"
BAND_HZ = (80.0, 1200.0)
MAX_ORDER = 60
REPEAT = 7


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


def run(racket: str) -> tuple[float, float]:
    from sdypy import EMA

    path = SAMPLES / f"{racket}_hammer.mcap"
    truth = json.loads(path.with_name(f"{racket}_hammer.truth.json").read_text())
    modes = [m for m in truth["modes"] if 50 <= m["f_hz"] <= 1000]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # points without accepted hits: not the point here
        frfs, *_ = frfs_from_recording(recordings.read(path))
    print(f"{racket}: {frfs.n_frf} FRFs, {frfs.band(BAND_HZ).freq_hz.size} lines in "
          f"{BAND_HZ[0]:g}-{BAND_HZ[1]:g} Hz, orders 2..{MAX_ORDER}, window 1/tau "
          f"{frfs.decay_rate_1_s:.3f} 1/s")

    top = frfs.freq_hz <= BAND_HZ[1]

    def ours():
        return RFP(band_hz=BAND_HZ, max_order=MAX_ORDER).fit(frfs)

    def peer():
        model = EMA.Model(frf=frfs.frf[:, top], freq=frfs.freq_hz[top], lower=BAND_HZ[0],
                          upper=float(frfs.freq_hz[top][-1]), pol_order_high=MAX_ORDER // 2,
                          frf_form="accelerance")
        model.get_poles(method="lscf", show_progress=False)
        return model

    (ours_s, peer_s), (est, model) = _best_times(ours, peer)
    f_ours, z_ours = _errors(est.modes_["f_hz"].to_numpy(), est.modes_["zeta"].to_numpy(), modes)
    print(f"  ident RFP stabilization: time {ours_s:.3f} s, worst f error {f_ours:.2e}, "
          f"worst zeta error {z_ours:.2e}, {len(est.modes_)} modes selected "
          f"({est.components_.shape[1]} principal FRFs)")
    poles = correct_poles(np.asarray(model.all_poles[-1]), frfs.decay_rate_1_s)
    poles = poles[poles.imag > 0]
    f_peer, z_peer = poles_to_f_zeta(poles)
    f_err, z_err = _errors(f_peer, z_peer, modes)
    print(f"  sdypy-EMA LSCF:          time {peer_s:.3f} s, worst f error {f_err:.2e}, "
          f"worst zeta error {z_err:.2e} (nearest poles at order {MAX_ORDER})")
    ok = f_ours <= f_err and z_ours <= z_err
    print(f"  errors no worse than the peer's: {ok}")
    return ours_s, peer_s


def main(argv: list[str]) -> int:
    rackets = argv or ["IS-10", "TSL", "EOS120A"]
    ours = peer = 0.0
    for racket in rackets:
        a, b = run(racket)
        ours += a
        peer += b
    print(f"speedup_vs_sdypy_lscf: {peer / ours:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
