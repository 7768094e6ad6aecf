"""Benchmark of the predictor: strokes per second, and a grid sweep of the face.

Complete predictions: force, grip and wrist waveforms of 2048 samples with 8 modes, by the
vectorized batch (``predict.predict_strokes``, blocks of 1000 strokes, as a fit over measured
strokes calls it) and, for comparison, one ``predict.predict_stroke`` call a stroke. Then a
100 x 50 grid of the face at 5 speeds (``predict.grid_sweep``, with the SWEEP.csv metrics:
peak-to-peak at grip and wrist, W_h weighted RMS). One core: BLAS threads are limited to 1.

Targets (issue 5): strokes_per_s >= 20,000; the grid in <= 2 s. The last line printed is
``strokes_per_s: X``.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

import predict  # noqa: E402

F_HZ = [205.0, 400.0, 493.0, 532.0, 610.0, 720.0, 850.0, 980.0]
ZETA = [0.014, 0.012, 0.003, 0.013, 0.010, 0.010, 0.010, 0.010]


def _strokes(racket, n, rng):
    a, b = (v * 1e3 for v in racket.face_semi_axes_m)
    theta = rng.uniform(0.0, 2 * np.pi, n)
    radius = np.sqrt(rng.uniform(0.0, 0.7, n))
    x = racket.face_centre_mm + radius * a * np.cos(theta)
    y = radius * b * np.sin(theta)
    return rng.uniform(15.0, 45.0, n), x, y


def _rate(fn, n_per_call, min_time_s=2.0):
    fn()  # warm up
    calls, start = 0, time.perf_counter()
    while True:
        fn()
        calls += 1
        elapsed = time.perf_counter() - start
        if elapsed >= min_time_s:
            return calls * n_per_call / elapsed


def main() -> None:
    warnings.simplefilter("ignore", RuntimeWarning)  # the stand-in's tip hits cap E_v
    racket = predict.Racket.from_catalog("IS-10")
    model = predict.beam_model(racket, F_HZ, ZETA, grip_y_mm=10.0)
    rng = np.random.default_rng(1)
    v, x, y = _strokes(racket, 1000, rng)
    print(f"model: uniform-beam stand-in of {racket.racket_id}, {model.n_modes} modes, "
          f"{len(model.points)} points; waveforms 2048 samples at 51.2 kHz")

    single = _rate(lambda: [predict.predict_stroke(racket, model, v[i], x[i], y[i])
                            for i in range(100)], 100, min_time_s=1.0)
    print(f"one predict_stroke call a stroke (kawazoe): {single:,.0f} strokes/s")
    rates = {}
    for method in ("convolution", "kawazoe"):
        rates[method] = _rate(lambda: predict.predict_strokes(racket, model, v, x, y,
                                                              method=method), len(v))
        print(f"predict_strokes, blocks of {len(v)} ({method}): {rates[method]:,.0f} strokes/s "
              f"({rates[method] / single:.0f} x the one-call-a-stroke loop)")

    speeds = [15.0, 22.5, 30.0, 37.5, 45.0]
    predict.grid_sweep(racket, model, speeds[:1], nx=20, ny=10)  # warm up
    best = best_cpu = np.inf
    for _ in range(3):
        start, start_cpu = time.perf_counter(), time.process_time()
        sweep = predict.grid_sweep(racket, model, speeds, nx=100, ny=50)
        best = min(best, time.perf_counter() - start)
        best_cpu = min(best_cpu, time.process_time() - start_cpu)
    print(f"grid sweep 100 x 50 x {len(speeds)} speeds: {len(sweep)} points on the face and in the "
          f"measured area, {best:.2f} s wall, {best_cpu:.2f} s CPU (best of 3; target <= 2 s)")
    print(f"strokes_per_s: {rates['kawazoe']:.0f}")


if __name__ == "__main__":
    main()
