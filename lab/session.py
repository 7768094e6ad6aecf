"""Sessions of the virtual lab: simulate, write the recording through ``recordings.Writer``
and the ground truth ``X.truth.json`` beside it.

The entry points are :func:`make_session` (the hammer test is assembled here, the strokes in
:mod:`lab.strokes`) and :func:`write_session`. The truth (its format in lab/README.md)
is written only to the JSON file, never into the recording; its shared parts and their
conventions (modal constants ``A = phi_i phi_j`` in 1/kg, receptance, response = sensor) are in
:mod:`lab.record`. Both files are written through ``recordings`` (temporary file, rename, mode
0644).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from lab import fe_model as fm
from lab import hammer as hm
from lab.catalogue import CatalogueRacket
from lab.players import Player
from lab.record import (Channel, SynthSession, check_noise_scale, i_gr_note, modal_constants,
                        modes_truth, noise_truth, racket_truth, rigid_truth)
from lab.strokes import strokes_session
from recordings import Writer
from recordings.files import write_text_atomic

KINDS = ("hammer_test", "strokes")
START_TIME_NS = 1_765_000_000_000_000_000  # a fixed session clock (Dec 2025) for reproducibility
CREATED = "2025-12-06T10:00:00+00:00"


def hammer_session(racket: str | CatalogueRacket, seed: int, *,
                   noise_scale: float = 1.0) -> SynthSession:
    """Simulate a roving-hammer test of ``racket`` with random seed ``seed``.

    ``racket`` is a catalogue id or a racket of a file; the sensors' noise RMS is
    ``noise_scale`` times the default.

    Parameters
    ----------
    racket : str or lab.catalogue.CatalogueRacket
        A catalogue id or a racket of a file (:func:`lab.catalogue.racket_from_toml`).
    seed : int
        The seed of the session's random generator (forces, faults, noise).
    noise_scale : float, optional
        The factor on the hammer's and the accelerometers' noise RMS (a finite number > 0,
        default 1); the hum is not scaled.

    Returns
    -------
    SynthSession
        The ``hammer_test`` session at 12800 Hz: the channels ``hammer`` (N), ``G`` and
        ``T`` (m/s^2), the ``point`` events, the points (mm), the racket's properties and
        the truth (:mod:`lab.record`; its format in lab/README.md).

    Raises
    ------
    ValueError
        For a ``noise_scale`` that is not a finite number > 0, an unknown id or a racket
        that cannot be built.
    """
    noise_scale = check_noise_scale(noise_scale)
    rng = np.random.default_rng(seed)
    basis = fm.modal_basis(racket, suspension=True, f_max_hz=hm.F_MAX_MODEL_HZ)
    racket = basis.model.racket
    racket_id = racket.racket_id
    plan = hm.plan_hammer_test(basis, rng)
    sig = hm.simulate_hammer_test(basis, plan, rng, noise_scale=noise_scale)
    noise_rms = {"hammer": hm.HAMMER_NOISE_N * noise_scale,
                 "G": hm.ACCEL_NOISE_M_S2 * noise_scale, "T": hm.ACCEL_NOISE_M_S2 * noise_scale}
    geom = basis.model.geom
    sens = hm.sensor_positions(geom)
    points = {p.point_id: {"x_mm": round(p.x_m * 1e3, 3), "y_mm": round(p.y_m * 1e3, 3),
                           "label": p.label} for p in plan.points}
    points["T"] = {"x_mm": round(sens["T"][0] * 1e3, 3), "y_mm": round(sens["T"][1] * 1e3, 3),
                   "label": "tip accelerometer on the frame (not struck)"}
    channels = (
        Channel("hammer", "force", "N", sig.full_scale["hammer"], "roving", sig.hammer_n,
                sensor="virtual modal hammer, hard plastic tip", sensitivity="11.2 mV/N"),
        Channel("G", "acceleration", "m/s^2", sig.full_scale["G"], "G", sig.accel_m_s2["G"],
                sensor="virtual 1 g miniature accelerometer on the handle bevel",
                sensitivity="1.02 mV/(m/s^2)"),
        Channel("T", "acceleration", "m/s^2", sig.full_scale["T"], "T", sig.accel_m_s2["T"],
                sensor="virtual 1 g miniature accelerometer on the frame near the tip",
                sensitivity="1.02 mV/(m/s^2)"),
    )
    events = tuple(("point", t, {"point": pid}) for t, pid in plan.point_events)
    f_max = 0.45 * hm.FS_HZ
    modes, cols = modes_truth(basis, f_max)
    all_pts = {pid: (p["x_mm"] * 1e-3, p["y_mm"] * 1e-3) for pid, p in points.items()}
    susp = [{"f_hz": float(basis.f_hz[k]), "zeta": float(basis.zeta[k]), "kind": "suspension"}
            for k in range(basis.n_rigid)]
    truth = {
        "racket": racket_id, "kind": "hammer_test", "seed": seed,
        "fs_hz": hm.FS_HZ,
        **racket_truth(racket),
        "modes": modes,
        "modes_note": ("flexible modes of the suspended racket below 0.45 fs; Table-2 modes "
                       "have table2_row; the model also holds modes up to "
                       f"{hm.F_MAX_MODEL_HZ:.0f} Hz that the anti-alias filter removes"),
        "suspension_modes": susp,
        "modal_constants": modal_constants(basis, cols, sens, all_pts),
        "modal_constants_convention": ("A = phi_i phi_j (1/kg), receptance, mass-normalised "
                                       "modes; response = sensor (+z), reference = point "
                                       "(force +z)"),
        "sensors": {s: {"x_mm": x * 1e3, "y_mm": y * 1e3, "direction": "+z"}
                    for s, (x, y) in sens.items()},
        "hits": [{"t_s": h.t_s, "point": h.point, "fault": h.fault,
                  "peak_force_n": h.peak_force_n, "duration_s": h.duration_s,
                  **({"second_hit_delay_s": h.second_delay_s,
                      "second_hit_ratio": h.second_ratio} if h.fault == "double_hit" else {})}
                 for h in plan.hits],
        "hits_note": ("t_s is the start of the force pulse; fault null = a good hit; "
                      "double_hit: a second pulse second_hit_delay_s after the first ends, "
                      "second_hit_ratio times as strong; overload: beyond the hammer's full "
                      "scale (clipped); low_force: too weak to use"),
        "rigid_body": rigid_truth(basis.model),
        "first_bending_node_from_butt_mm": fm.first_bending_node_m(basis) * 1e3,
        "daq": {"oversample": hm.daq.OVERSAMPLE, "bits": hm.daq.ADC_BITS,
                "anti_alias": "linear-phase FIR, pass to 0.45 fs, stop from 0.55 fs, 100 dB",
                "noise_rms": noise_rms,
                "hum_m_s2_at_50_hz": hm.ACCEL_HUM_M_S2},
        **noise_truth(noise_scale, noise_rms),
    }
    note = i_gr_note(racket)
    if note:
        truth["I_GR_note"] = note
    notes = tuple(n for n in (note,) if n)
    return SynthSession("hammer_test", racket_id, hm.FS_HZ, channels, events, points,
                        racket.properties_for_recording(), truth, notes)


def make_session(racket: str | CatalogueRacket, kind: str, seed: int, *,
                 noise_scale: float = 1.0, player: Player | str | None = None
                 ) -> SynthSession:
    """Simulate a session: ``kind`` "hammer_test" or "strokes", random seed ``seed``.

    ``racket`` is a catalogue id or a racket of a file (:func:`lab.catalogue.racket_from_toml`).
    ``player`` (strokes only; a hammer test has none) is a :class:`~lab.players.Player` or a
    name of :data:`lab.players.PLAYERS`; None is the default player.

    ``noise_scale`` (a finite number > 0) multiplies the RMS of every sensor's noise: the
    hammer's and the accelerometers' (hammer test), the grip's, the wrist's and the elbow's
    (strokes), to make hard cases; the random draws stay the same, so only the noise
    changes. At the default 1 the session is the one the samples were made with, and its
    truth does not mention the scale; otherwise the truth has ``noise_scale`` and the scaled
    ``noise_rms``.

    Runs with one BLAS thread: the problems are small (threads only cost), and a fixed
    summation order makes a session reproducible byte for byte on one machine. Another CPU's
    BLAS kernels round differently and the FE model's least-squares tuning then stops
    elsewhere (FE frequencies up to 3e-3 apart between the samples' machine and OpenBLAS's
    Haswell kernels), which moves the mode shapes and the accelerations; the hammer's plan
    and force do not move (tests/lab/test_samples.py).

    Parameters
    ----------
    racket : str or lab.catalogue.CatalogueRacket
        A catalogue id or a racket of a file.
    kind : str
        ``"hammer_test"`` or ``"strokes"`` (``KINDS``).
    seed : int
        The seed of the session's random generator.
    noise_scale : float, optional
        The factor on every sensor's noise RMS (default 1).
    player : lab.players.Player or str or None, optional
        The player of a strokes session; None (the default) is the default player, and the
        only value a hammer test takes.

    Returns
    -------
    SynthSession
        The session, from :func:`hammer_session` or :func:`lab.strokes.strokes_session`.

    Raises
    ------
    ValueError
        For an unknown ``kind``, a player given to a hammer test, a ``noise_scale`` that is
        not a finite number > 0, an unknown racket id or player name, or a racket that cannot
        be built.
    """
    from threadpoolctl import threadpool_limits

    if kind not in KINDS:
        raise ValueError(f"kind must be one of {list(KINDS)}, got {kind!r}")
    if kind == "hammer_test" and player is not None:
        raise ValueError(f"a player swings strokes; a hammer test has none, got player "
                         f"{getattr(player, 'name', player)!r}")
    noise_scale = check_noise_scale(noise_scale)
    with threadpool_limits(1):
        if kind == "hammer_test":
            return hammer_session(racket, seed, noise_scale=noise_scale)
        return strokes_session(racket, seed, player=player, noise_scale=noise_scale)


def truth_path(recording_path: str | os.PathLike) -> Path:
    """``X.mcap`` -> ``X.truth.json`` beside it.

    Parameters
    ----------
    recording_path : str or os.PathLike
        The recording's path; a name without ``.mcap`` gets ``.truth.json`` appended whole.

    Returns
    -------
    pathlib.Path
        The truth file's path, in the recording's folder.
    """
    p = Path(recording_path)
    stem = p.name[:-5] if p.name.endswith(".mcap") else p.name
    return p.with_name(stem + ".truth.json")


def write_session(session: SynthSession, path: str | os.PathLike, *, generator: str) -> Path:
    """Write the recording through recordings.Writer and the truth beside it.

    Returns the truth file's path. Both files appear complete or not at all (the writer renames
    its .partial file; the truth goes to a temporary file first).

    Parameters
    ----------
    session : SynthSession
        The session (:func:`make_session`).
    path : str or os.PathLike
        The recording's path, ``X.mcap``; the truth goes to :func:`truth_path` of it.
    generator : str
        What made the session, for the recording's metadata and the truth's ``generator``.

    Returns
    -------
    pathlib.Path
        The truth file's path.

    Raises
    ------
    ValueError
        When the truth holds a NaN or an infinity (``json.dumps`` with ``allow_nan=False``).
    """
    path = Path(path)
    with Writer(path, kind=session.kind, racket=session.racket_id,
                start_time_ns=START_TIME_NS, created=CREATED, synthetic=True,
                generator=generator,
                extra_session={"operator": "virtual lab", "daq": "virtual 24-bit DAQ",
                               "description": f"virtual-lab {session.kind} of {session.racket_id}"
                               + (f" swung by {session.player}" if session.player else "")}
                | ({"player": f"virtual player {session.player}", "stroke": "flat forehand"}
                   if session.kind == "strokes" else {}),
                points=session.points, racket_properties=session.racket_properties) as w:
        for ch in session.channels:
            w.add_sensor(ch.name, quantity=ch.quantity, unit=ch.unit,
                         sample_rate_hz=session.fs_hz, full_scale=ch.full_scale, point=ch.point,
                         direction=ch.direction, sensor=ch.sensor, sensitivity=ch.sensitivity)
        # interleave per second of data so chunks stay time-ordered across channels
        n = len(session.channels[0].samples)
        step = int(session.fs_hz)
        events = sorted(session.events, key=lambda e: e[1])
        ei = 0
        for start in range(0, n, step):
            t_end = (start + step) / session.fs_hz
            while ei < len(events) and events[ei][1] < t_end:
                topic, t_s, payload = events[ei]
                w.write_event(topic, t_s, payload)
                ei += 1
            for ch in session.channels:
                w.write_samples(ch.name, start, ch.samples[start:start + step])
        for topic, t_s, payload in events[ei:]:
            w.write_event(topic, t_s, payload)
    tp = truth_path(path)
    truth = dict(session.truth, generator=generator, recording=path.name)
    # not write_json_atomic: its jsonable() would write a NaN of the truth as null (a NaN
    # here is a bug: refuse it) and it ends without the newline that the samples' truth has
    write_text_atomic(tp, json.dumps(truth, indent=1, allow_nan=False) + "\n")
    return tp
