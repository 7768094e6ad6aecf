"""The roving-hammer test of the virtual lab.

The racket hangs on elastic cords (:func:`fe_model.suspension_stiffness`, rigid-body modes of
2 to 5 Hz). Two accelerometers stay put: ``G`` on a bevel of the handle at x = 70 mm, 8 mm off
the axis so that the torsion modes show, and ``T`` on the frame near the tip, off the axis. A
hammer strikes, three times each, the driving point G, points ``P01``.. along the centre line
from butt to tip, and points ``F01``.. across the face at ``|y| >= 40 mm``. The hammer moves to the
next point after the last hit has decayed; ``/events/point`` marks each move. Everything is
one continuous recording.

Every hit is a half-sine force pulse (0.2 to 1 ms, shorter when harder, as for a hammer tip's
Hertzian contact) and every response is the exact modal superposition of all the model's modes
below 8 kHz (modal_response.py), computed on a grid ``daq.OVERSAMPLE`` times finer than the
recording and then passed through the DAQ (daq.py). Faults are those of real tests: about one
hit in thirty is a double hit (the hammer bounces back 1.5 to 4 ms later), about one in fifty
an overload (too hard: the hammer channel and usually the accelerometers clip at full scale),
and at least one hit is too weak to use (a few newtons, lost in the noise). Every hit and its
fault are in the plan; only the truth file gets them.

Conventions: force positive when the hammer pushes the racket towards +z; accelerometers
measure +z; points and sensors in metres inside, millimetres in ids and metadata.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lab import daq
from lab import fe_model as fm
from lab import modal_response as mr

FS_HZ = 12800.0
G_POINT_M = (0.070, 0.008)
N_CENTRELINE = 27
HITS_PER_POINT = 3
F_MAX_MODEL_HZ = 8000.0
DECAY_TIME_CONSTANTS = 4.6  # wait until the slowest mode is down to 1 % before the next hit

# Channels: full scale, noise RMS, hum amplitude. Full scales are powers of two so the 24-bit
# step is exact in float32: the hammer's 256 N is a 220 N-range modal hammer with headroom,
# the accelerometers' 4096 m/s^2 about 420 g. A light racket struck near a sensor
# accelerates hard (the driving point G sees about 25 m/s^2 per newton), hence the gentle
# hits of about 25 N that racket labs use.
MEDIAN_FORCE_N = 25.0
HAMMER_FS_N = 256.0
HAMMER_NOISE_N = 0.005
ACCEL_FS_M_S2 = 4096.0
ACCEL_NOISE_M_S2 = 0.005
ACCEL_HUM_M_S2 = 0.004


@dataclass(frozen=True)
class Point:
    point_id: str
    x_m: float
    y_m: float
    label: str


@dataclass(frozen=True)
class Hit:
    """One hammer hit as planned (ground truth; never written into the recording)."""

    t_s: float
    point: str
    peak_force_n: float
    duration_s: float
    fault: str | None  # None, "double_hit", "overload", "low_force"
    second_delay_s: float = 0.0  # double hit: delay and relative size of the bounce
    second_ratio: float = 0.0


@dataclass(frozen=True)
class HammerPlan:
    points: tuple[Point, ...]
    point_events: tuple[tuple[float, str], ...]  # (t_s, point id)
    hits: tuple[Hit, ...]
    duration_s: float


def sensor_positions(geom: fm.Geometry) -> dict[str, tuple[float, float]]:
    """G on the handle bevel; T on the hoop 40 mm from the tip, on the +y side.

    Parameters
    ----------
    geom : lab.fe_model.Geometry
        The racket's plan form.

    Returns
    -------
    dict of str to (float, float)
        ``{"G": (x, y), "T": (x, y)}``: each accelerometer's position in metres, x from the
        butt along the axis, y across it.
    """
    x_t = geom.length_m - 0.040
    return {"G": G_POINT_M, "T": (x_t, geom.frame_half_width_m(x_t))}


def test_points(geom: fm.Geometry) -> tuple[Point, ...]:
    """G, the centre-line points P01.. (butt to tip) and the face points F01.. (``|y| >= 40 mm``).

    Parameters
    ----------
    geom : lab.fe_model.Geometry
        The racket's plan form.

    Returns
    -------
    tuple of Point
        The driving point ``G`` (70 mm, 8 mm), ``N_CENTRELINE`` points evenly from 10 mm to
        8 mm short of the tip on the axis (each labelled handle, throat, face centre line or
        tip), and ten face points in pairs on either side of the axis; positions in metres.
    """
    pts = [Point("G", *G_POINT_M, "driving point: grip accelerometer (bevel)")]
    xs = np.linspace(0.010, geom.length_m - 0.008, N_CENTRELINE)
    for i, x in enumerate(xs, 1):
        where = ("handle" if x < fm.HANDLE_END_M else "throat" if x < geom.bridge_m + 0.012
                 else "tip" if x > geom.face_centre_m + geom.face_a_m else "face centre line")
        pts.append(Point(f"P{i:02d}", float(x), 0.0, where))
    xc, a, b = geom.face_centre_m, geom.face_a_m, geom.face_b_m
    across = [(-0.45 * a, 0.45 * b), (0.0, 0.45 * b), (0.0, 0.75 * b), (0.45 * a, 0.45 * b),
              (0.72 * a, 0.35 * b)]
    k = 1
    for dx, y in across:
        y = max(y, 0.040)
        for sgn in (+1, -1):
            pts.append(Point(f"F{k:02d}", float(xc + dx), float(sgn * y), "face"))
            k += 1
    return tuple(pts)


def plan_hammer_test(basis: fm.ModalBasis, rng: np.random.Generator) -> HammerPlan:
    """Order of points, hit times, forces, durations and faults.

    The hammer visits the points of :func:`test_points` in their order, ``HITS_PER_POINT``
    hits each, the next hit once the slowest flexible mode has decayed by
    ``DECAY_TIME_CONSTANTS`` time constants (0.35 s at least).

    Parameters
    ----------
    basis : lab.fe_model.ModalBasis
        The suspended racket's modal model (its geometry and its modes' decay).
    rng : numpy.random.Generator
        The random generator of the session (forces, durations, spacing and faults).

    Returns
    -------
    HammerPlan
        The points, the ``(t_s, point id)`` events of each move, the hits (times in seconds
        from the recording's start, peak forces in newtons, durations in seconds, faults) and
        the recording's duration in seconds.
    """
    geom = basis.model.geom
    pts = test_points(geom)
    flex = basis.flexible
    sigma = 2 * np.pi * basis.f_hz[flex] * basis.zeta[flex]
    spacing = max(0.35, DECAY_TIME_CONSTANTS / sigma.min())
    n_hits = len(pts) * HITS_PER_POINT
    # faults: about 1 in 30 double, 1 in 50 overload, and one or two too weak
    n_double = max(1, int(round(n_hits / 30)))
    n_over = max(1, int(round(n_hits / 50)))
    n_low = 1 + int(rng.integers(0, 2))
    faulty = rng.choice(np.arange(HITS_PER_POINT, n_hits), n_double + n_over + n_low,
                        replace=False)  # the driving point's first hits stay clean
    faults = {}
    for i, h in enumerate(faulty):
        faults[int(h)] = ("double_hit" if i < n_double else
                          "overload" if i < n_double + n_over else "low_force")
    events, hits = [], []
    t = 0.5
    h = 0
    for p in pts:
        events.append((t, p.point_id))
        t += 0.25 + rng.uniform(0, 0.1)
        for _ in range(HITS_PER_POINT):
            fault = faults.get(h)
            peak = float(MEDIAN_FORCE_N * np.exp(np.clip(rng.normal(0.0, 0.3), -0.7, 0.7)))
            if fault == "overload":
                peak = float(rng.uniform(1.15, 1.5) * HAMMER_FS_N)
            elif fault == "low_force":
                peak = float(rng.uniform(0.15, 0.4))
            # harder hits are shorter (Hertzian tip): 0.5 ms at 25 N, within 0.2 to 1 ms
            dur = float(np.clip(0.5e-3 * (peak / MEDIAN_FORCE_N) ** -0.2 * rng.uniform(0.9, 1.1),
                                0.2e-3, 1.0e-3))
            d2 = r2 = 0.0
            if fault == "double_hit":
                d2 = float(rng.uniform(1.5e-3, 4.0e-3))
                r2 = float(rng.uniform(0.2, 0.6))
            hits.append(Hit(round(t, 6), p.point_id, peak, dur, fault, d2, r2))
            h += 1
            t += spacing * rng.uniform(1.0, 1.12)
    return HammerPlan(pts, tuple(events), tuple(hits), t + 0.2)


@dataclass(frozen=True)
class HammerSignals:
    fs_hz: float
    hammer_n: np.ndarray
    accel_m_s2: dict[str, np.ndarray]  # sensor -> float32 samples
    full_scale: dict[str, float]


def simulate_hammer_test(basis: fm.ModalBasis, plan: HammerPlan,
                         rng: np.random.Generator, *, noise_scale: float = 1.0
                         ) -> HammerSignals:
    """The three channels of the test, through the DAQ.

    ``noise_scale`` multiplies the RMS of the hammer's and the accelerometers' sensor noise
    (``HAMMER_NOISE_N``, ``ACCEL_NOISE_M_S2``); the mains hum stays as it is. The random draws
    are the same for every scale, so a scaled session differs from the default one only by
    its noise.

    Parameters
    ----------
    basis : lab.fe_model.ModalBasis
        The suspended racket's modal model; its modes below ``F_MAX_MODEL_HZ`` respond.
    plan : HammerPlan
        The hits (:func:`plan_hammer_test`).
    rng : numpy.random.Generator
        The random generator of the session (noise and hum phases).
    noise_scale : float, optional
        The factor on the sensors' noise RMS (default 1).

    Returns
    -------
    HammerSignals
        At ``FS_HZ`` (12800 Hz), ``ceil(plan.duration_s * FS_HZ)`` float32 samples a
        channel: the hammer's force in newtons and the accelerations of ``G`` and ``T`` in
        m/s^2 (+z), with each channel's full scale in its unit.
    """
    geom = basis.model.geom
    sens = sensor_positions(geom)
    fs_os = FS_HZ * daq.OVERSAMPLE
    dt = 1.0 / fs_os
    n_total = int(np.ceil(plan.duration_s * FS_HZ)) * daq.OVERSAMPLE
    keep = basis.f_hz < F_MAX_MODEL_HZ
    lam = mr.poles(basis.f_hz[keep], basis.zeta[keep])
    be = mr.BlockExp(lam, dt)
    phi_s = np.stack([basis.shapes_at(*sens[s])[keep] for s in ("G", "T")], axis=1)
    pts = {p.point_id: p for p in plan.points}
    flex = basis.flexible
    sigma_min = (2 * np.pi * basis.f_hz[flex] * basis.zeta[flex]).min()
    n_resp = int(10.0 / sigma_min * fs_os)  # exp(-10): the tail left out is below 5e-5
    force = np.zeros(n_total)
    acc = np.zeros((n_total, 2))
    for hit in plan.hits:
        p = pts[hit.point]
        gains = basis.shapes_at(p.x_m, p.y_m)[keep][:, None] * phi_s
        pulses = [(hit.t_s, hit.duration_s, hit.peak_force_n)]
        if hit.fault == "double_hit":
            pulses.append((hit.t_s + hit.duration_s + hit.second_delay_s,
                           hit.duration_s * 1.1, hit.peak_force_n * hit.second_ratio))
        for t0, dur, amp in pulses:
            n0 = int(np.ceil(t0 / dt - 1e-9))
            n_len = min(n_resp, n_total - n0)
            _, a = mr.half_sine_acceleration(be, gains, t0, dur, amp, n_len)
            acc[n0:n0 + n_len] += a
            n_f = min(int(dur / dt) + 2, n_total - n0)
            _, f = mr.half_sine_force(t0, dur, amp, dt, n_f)
            force[n0:n0 + n_f] += f
    hammer = daq.digitise(force, full_scale=HAMMER_FS_N, noise_rms=HAMMER_NOISE_N * noise_scale,
                          rng=rng)
    out = {}
    for i, s in enumerate(("G", "T")):
        out[s] = daq.digitise(acc[:, i], full_scale=ACCEL_FS_M_S2,
                              noise_rms=ACCEL_NOISE_M_S2 * noise_scale, rng=rng,
                              hum_amplitude=ACCEL_HUM_M_S2, fs_hz=FS_HZ)
    return HammerSignals(FS_HZ, hammer, out,
                         {"hammer": HAMMER_FS_N, "G": ACCEL_FS_M_S2, "T": ACCEL_FS_M_S2})
