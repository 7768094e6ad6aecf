"""A triggered roving-hammer test of the virtual lab, one WAV file a tap.

Many labs do not record a hammer test continuously: a sound-card or USB DAQ waits for the
hammer's force to cross a trigger level and then writes one file a tap, a short pre-trigger
before the crossing and a fixed length after it. This module writes such a test of a
catalogue racket: ``N_POINTS`` points (the driving point ``G``, points along the centre line
and on the face, off the axis so that the torsion and string-bed modes show) struck
``TAPS`` times each, two channels (the hammer's force and the accelerometer at ``G``) as
32-bit float WAV files, the rate in the header, a pre-trigger of ``PRETRIGGER_S``; the file
names hold the point and the tap: ``P07_tap3.wav``.

The physics is the hammer test's (:mod:`lab.hammer`): the suspended racket's modes below
8 kHz, half-sine pulses, exact modal superposition on the oversampled grid, the DAQ's noise,
hum, anti-alias filter and 24-bit steps (:mod:`lab.daq`). Like a sound card, the files hold
fractions of each channel's full scale (the hammer's 256 N, the accelerometer's 4096 m/s^2:
``FULL_SCALE``), so an import calibrates them with ``--scale``. Every tap is clean (no double
hit, overload or weak hit) and starts from rest. The truth (the modes, the modal constants of
the row ``G`` at every point, the taps) is returned and written beside the files, never into
them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lab import daq
from lab import fe_model as fm
from lab import hammer as hm
from lab import modal_response as mr
from lab.record import modal_constants, modes_truth
from recordings.files import atomic_path, write_text_atomic

N_POINTS = 16
TAPS = 5
PRETRIGGER_S = 0.001
FULL_SCALE = {"hammer": hm.HAMMER_FS_N, "G": hm.ACCEL_FS_M_S2}
#: the analog signals start this long before a file's first sample (the anti-alias filter's
#: memory; the racket is at rest then)
_LEAD_S = 0.005


def roving_points(geom: fm.Geometry, n_points: int = N_POINTS) -> tuple[hm.Point, ...]:
    """G, then points of the lab's hammer test (:func:`lab.hammer.test_points`) taken evenly.

    Two thirds from the centre line, the rest from the face (off the axis).

    Parameters
    ----------
    geom : lab.fe_model.Geometry
        The racket's plan form.
    n_points : int, optional
        How many points, ``G`` included (default ``N_POINTS``, 16).

    Returns
    -------
    tuple of lab.hammer.Point
        ``G`` first, then ``n_points - 1`` points: ``(n_points - 1) // 3`` of the face's
        (at most all ten), the others of the centre line's, each set spread evenly over
        its list; positions in metres.
    """
    points = hm.test_points(geom)
    centre = [p for p in points if p.point_id.startswith("P")]
    face = [p for p in points if p.point_id.startswith("F")]
    n_face = min(len(face), (n_points - 1) // 3)
    n_centre = n_points - 1 - n_face
    pick = lambda pts, n: [pts[int(i)] for i in np.round(np.linspace(0, len(pts) - 1, n))]
    return (points[0], *pick(centre, n_centre), *pick(face, n_face))


def file_name(point_id: str, tap: int) -> str:
    """``P07_tap3.wav``: the point and the tap (from 1).

    Parameters
    ----------
    point_id : str
        The struck point's id.
    tap : int
        The tap's number at that point, from 1.

    Returns
    -------
    str
        The file's name.
    """
    return f"{point_id}_tap{tap}.wav"


def write_triggered_wavs(racket_id: str, out_dir, *, seed: int = 0, n_points: int = N_POINTS,
                         taps: int = TAPS, pretrigger_s: float = PRETRIGGER_S,
                         record_s: float | None = None) -> dict:
    """Write one WAV file a tap into ``out_dir`` and ``truth.json`` beside them.

    Parameters
    ----------
    racket_id : str
        A catalogue racket (``IS-10``, ``TSL``, ``EOS120A``).
    out_dir : str or os.PathLike
        The folder (created if missing).
    seed : int, optional
        The random generator's seed (forces, durations, noise; default 0).
    n_points : int, optional
        Points struck, G first (default ``N_POINTS``, 16; :func:`roving_points`).
    taps : int, optional
        Taps a point (default ``TAPS``, 5).
    pretrigger_s : float, optional
        The file's time before the trigger (the pulse's start), in seconds (default
        ``PRETRIGGER_S``, 1 ms).
    record_s : float or None, optional
        Each file's length in seconds; None (the default): until the slowest mode is down to
        1 % (``lab.hammer.DECAY_TIME_CONSTANTS`` time constants).

    Returns
    -------
    dict
        The truth: ``fs_hz``, ``modes`` (flexible modes below 0.45 fs), ``modal_constants``
        (``{"G": {point: [A_k ...]}}``, 1/kg, receptance, mode order of ``modes``),
        ``points`` (id -> ``x_mm``, ``y_mm``, ``label``), ``full_scale`` (channel -> the unit
        a file's 1.0 stands for), ``channels`` (``ch0`` hammer, ``ch1`` G), ``taps`` (file,
        point, tap, peak force in N, duration in s, and ``pulse_start_s``, the pulse's start
        in s from the file's first sample), ``pretrigger_s``, ``record_s`` (the files'
        length in s, a whole number of samples).
    """
    from scipy.io import wavfile
    from threadpoolctl import threadpool_limits

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    with threadpool_limits(1):  # reproducible sums, as lab.session does
        basis = fm.modal_basis(racket_id, suspension=True, f_max_hz=hm.F_MAX_MODEL_HZ)
    geom = basis.model.geom
    fs = hm.FS_HZ
    fs_os = fs * daq.OVERSAMPLE
    dt = 1.0 / fs_os
    flex = basis.flexible
    sigma = 2 * np.pi * basis.f_hz[flex] * basis.zeta[flex]
    if record_s is None:
        record_s = float(hm.DECAY_TIME_CONSTANTS / sigma.min())
    n_file = int(round(record_s * fs))
    n_lead = int(round(_LEAD_S * fs))
    n_os = (n_lead + n_file) * daq.OVERSAMPLE
    keep = basis.f_hz < hm.F_MAX_MODEL_HZ
    be = mr.BlockExp(mr.poles(basis.f_hz[keep], basis.zeta[keep]), dt)
    g_xy = hm.sensor_positions(geom)["G"]
    phi_g = basis.shapes_at(*g_xy)[keep]
    points = roving_points(geom, n_points)
    taps_truth = []
    for point in points:
        gains = (basis.shapes_at(point.x_m, point.y_m)[keep] * phi_g)[:, None]
        for tap in range(1, taps + 1):
            peak = float(hm.MEDIAN_FORCE_N * np.exp(np.clip(rng.normal(0.0, 0.3), -0.7, 0.7)))
            dur = float(np.clip(0.5e-3 * (peak / hm.MEDIAN_FORCE_N) ** -0.2
                                * rng.uniform(0.9, 1.1), 0.2e-3, 1.0e-3))
            # the trigger fires as the pulse starts: at the pre-trigger, to within a sample
            t0 = _LEAD_S + pretrigger_s - rng.uniform(0.0, 1.0 / fs)
            n0 = int(np.ceil(t0 / dt - 1e-9))
            force = np.zeros(n_os)
            accel = np.zeros(n_os)
            _, a = mr.half_sine_acceleration(be, gains, t0, dur, peak, n_os - n0)
            accel[n0:] = a[:, 0]
            n_f = min(int(dur / dt) + 2, n_os - n0)
            _, f = mr.half_sine_force(t0, dur, peak, dt, n_f)
            force[n0:n0 + n_f] = f
            hammer = daq.digitise(force, full_scale=hm.HAMMER_FS_N, noise_rms=hm.HAMMER_NOISE_N,
                                  rng=rng)[n_lead:]
            g = daq.digitise(accel, full_scale=hm.ACCEL_FS_M_S2, noise_rms=hm.ACCEL_NOISE_M_S2,
                             rng=rng, hum_amplitude=hm.ACCEL_HUM_M_S2, fs_hz=fs)[n_lead:]
            frames = np.stack([hammer / FULL_SCALE["hammer"], g / FULL_SCALE["G"]],
                              axis=1).astype(np.float32)
            name = file_name(point.point_id, tap)
            with atomic_path(out_dir / name) as tmp:
                wavfile.write(tmp, int(fs), frames)
            taps_truth.append({"file": name, "point": point.point_id, "tap": tap,
                               "peak_force_n": peak, "duration_s": dur,
                               "pulse_start_s": t0 - _LEAD_S})
    modes, cols = modes_truth(basis, 0.45 * fs)
    all_points = {p.point_id: (p.x_m, p.y_m) for p in points}
    truth = {
        "racket": racket_id, "seed": seed, "fs_hz": fs, "pretrigger_s": pretrigger_s,
        "record_s": n_file / fs, "modes": modes,
        "modal_constants": modal_constants(basis, cols, {"G": g_xy}, all_points),
        "modal_constants_convention": ("A = phi_i phi_j (1/kg), receptance, mass-normalised "
                                       "modes; response = G (+z), reference = point (force +z)"),
        "points": {p.point_id: {"x_mm": round(p.x_m * 1e3, 3), "y_mm": round(p.y_m * 1e3, 3),
                                "label": p.label} for p in points},
        "full_scale": dict(FULL_SCALE), "channels": {"ch0": "hammer", "ch1": "G"},
        "taps": taps_truth,
    }
    write_text_atomic(out_dir / "truth.json", json.dumps(truth, indent=1, allow_nan=False) + "\n")
    return truth
