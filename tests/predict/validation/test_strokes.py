"""Cutting a strokes recording into windows: impact times, sign, quality checks."""

import numpy as np
import pytest

import recordings
from predict.validation import DROP_REASONS, StrokeError, aic_onset, extract_strokes, free_decay


def _by_annotation(session, table):
    """Indices of the written strokes in the reader's (log-time) order."""
    return np.argsort(session.truth["annotated_s"])[table.index.to_numpy()]


def test_faults_are_rejected_with_their_reasons(session):
    strokes = extract_strokes(recordings.read(session.path))
    table = strokes.table
    truth = _by_annotation(session, table)
    expected = {"clipped": "clipped", "double": "double_impact", "outside": "outside_recording",
                "quiet": "no_impact"}
    got = {session.truth["faults"][i]: r for i, r in zip(truth, table["drop_reason"])
           if i in session.truth["faults"]}
    assert got == expected, table.loc[~table["used"], ["drop_reason", "drop_detail"]]
    clean = [i not in session.truth["faults"] for i in truth]
    assert table.loc[clean, "used"].all(), table.loc[clean & ~table["used"], "drop_detail"]
    assert set(table["drop_reason"]) <= set(DROP_REASONS) | {""}
    assert strokes.rejected_by_reason() == {"clipped": 1, "double_impact": 1, "no_impact": 1,
                                            "outside_recording": 1}


def test_onset_refines_the_annotation_to_a_sample(session):
    strokes = extract_strokes(recordings.read(session.path))
    used = strokes.used
    truth = session.truth["t_s"][_by_annotation(session, strokes.table)]
    error_s = strokes.table["t_impact_s"].to_numpy() - truth
    annotated_error_s = strokes.table["t_annotated_s"].to_numpy() - truth
    assert np.max(np.abs(annotated_error_s[used])) > 5e-4   # the annotations were off
    # the onset is noise-limited where the pulse starts with a small lobe (then 0.4 ms late
    # at worst here); the alignment on the predicted pulse (compare) is the fine step
    assert np.median(np.abs(error_s[used])) < 2.0 / strokes.fs_hz, np.abs(error_s[used])
    np.testing.assert_array_less(np.abs(error_s[used]), 5e-4)


def test_windows_are_in_the_direction_of_the_force(session, toy):
    """The sensors are +z, the force on the racket -z: the windows must match the model."""
    strokes = extract_strokes(recordings.read(session.path))
    used = strokes.select(strokes.used)
    t = used.table
    grip, _ = toy.with_knobs(hand_multiplier=3.2, wrist_multiplier=2.4).predict(
        t["speed_m_s"].to_numpy(), t["x_mm"].to_numpy(), t["y_mm"].to_numpy(), used.t_s)
    corr = np.sum(grip * used.grip_m_s2, axis=1) / np.sqrt(
        np.sum(grip ** 2, axis=1) * np.sum(used.grip_m_s2 ** 2, axis=1))
    np.testing.assert_array_less(0.8, corr)
    assert np.median(corr) > 0.99, corr
    np.testing.assert_allclose(used.t_s[[0, -1]], [-0.005, 0.100 - 1 / used.fs_hz], atol=1e-9)


def test_recut_at_new_times_moves_the_window(session):
    strokes = extract_strokes(recordings.read(session.path), refine="none")
    used = strokes.select(strokes.used)
    dt = 3.0 / used.fs_hz
    later = used.with_impact_times(used.table["t_impact_s"].to_numpy() + dt)
    np.testing.assert_allclose(later.grip_m_s2[:, :-3], used.grip_m_s2[:, 3:], atol=1e-3)
    np.testing.assert_allclose(later.table["shift_s"], used.table["shift_s"] + dt)
    assert strokes.table["shift_s"].abs().max() == 0.0


def test_missing_wrist_channel_rejects_every_stroke(tmp_path, toy, make_session):
    session = make_session(tmp_path / "no_wrist.mcap", toy, n_strokes=4, wrist_channel=False)
    strokes = extract_strokes(recordings.read(session.path))
    assert strokes.rejected_by_reason() == {"missing_channel": 4}
    assert "/daq/wrist" in strokes.table["drop_detail"].iloc[0]
    assert np.all(np.isnan(strokes.wrist_m_s2))


def test_aic_picks_the_onset_of_a_ramp_in_noise():
    rng = np.random.default_rng(3)
    x = rng.normal(0.0, 1.0, 400)
    x[250:] += 2.0 * np.arange(150)
    assert abs(aic_onset(x) - 250) <= 2, aic_onset(x)


def _quiet_stroke_through_a_linear_phase_daq(noise_m_s2: float):
    """A grip window whose rise (a Hertzian t^1.5 force start, 1e4 m/s^2 at 0.5 ms, then a
    3 kHz ring) went through a delta-sigma DAQ's linear-phase anti-alias FIR (0.45 fs pass,
    0.55 fs stop, 100 dB, group delay compensated) at 4x oversampling: (axis from the impact,
    s; window; rate, Hz)."""
    from scipy.signal import firwin, kaiserord, oaconvolve

    fs_hz, over = 12800.0, 4
    t_fine = np.arange(-round(0.012 * fs_hz * over), round(0.02 * fs_hz * over)) / (fs_hz * over)
    u = np.clip(t_fine, 0.0, None)
    analog = 1e4 * (u / 5e-4) ** 1.5 * np.exp(-u / 1e-3) * np.cos(2 * np.pi * 3000.0 * u)
    numtaps, beta = kaiserord(100.0, 0.10 / over * 2)
    taps = firwin(numtaps | 1, 0.5 / over * 2, window=("kaiser", beta))
    delay = (taps.size - 1) // 2
    band_limited = oaconvolve(analog, taps, mode="full")[delay:delay + analog.size][::over]
    rng = np.random.default_rng(7)
    return t_fine[::over], band_limited + rng.normal(0.0, noise_m_s2, band_limited.size), fs_hz


@pytest.mark.parametrize("noise_m_s2", [0.05, 0.5, 5.0])
def test_onset_is_not_taken_from_the_anti_alias_filters_ringing(noise_m_s2):
    """A linear-phase FIR rings ahead of a sharp rise; on a quiet channel the ringing stands
    above the noise. The picker must find the impact within a sample and a half either way
    (its causal view's delay taken off; the band-limited rise is spread over a few samples
    either side of it), not the ringing's start (10 to 20 samples early on the raw window where
    the ringing shows)."""
    from predict.validation.strokes import _impact_in_grip

    t_s, g, fs_hz = _quiet_stroke_through_a_linear_phase_daq(noise_m_s2)
    raw_pick_s = float(t_s[aic_onset(g[:np.nonzero(np.abs(g) >= 0.5 * np.abs(g).max())[0][0]])])
    shift_s, _ = _impact_in_grip(g, t_s, t_s[t_s >= -0.005], fs_hz, search_s=0.003,
                                 onset=True, contact_guard_s=0.008,
                                 reject=lambda reason, detail: pytest.fail(detail))
    assert -1.5 / fs_hz <= shift_s <= 1.5 / fs_hz, (shift_s * fs_hz, raw_pick_s * fs_hz)
    if noise_m_s2 < 1.0:   # the raw window's picker is fooled where the ringing shows
        assert raw_pick_s < -5.0 / fs_hz, raw_pick_s * fs_hz


def test_bad_arguments_are_named(session):
    rec = recordings.read(session.path)
    with pytest.raises(StrokeError, match="pre_s and post_s must be > 0"):
        extract_strokes(rec, pre_s=0.0)
    with pytest.raises(StrokeError, match="refine must be 'onset' or 'none', got 'xcorr'"):
        extract_strokes(rec, refine="xcorr")
    with pytest.raises(StrokeError, match="select mask must have shape"):
        extract_strokes(rec).select([True])


def test_free_decay_measures_the_first_mode(session, toy):
    strokes = extract_strokes(recordings.read(session.path))
    decay = free_decay(strokes, toy.f_hz[0])
    assert len(decay) == strokes.n_used
    zeta_true = session.truth["hand_multiplier"] * toy.zeta[0]
    np.testing.assert_allclose(decay["f_hz"].median(), toy.f_hz[0], rtol=5e-3)
    np.testing.assert_allclose(decay["zeta"].median(), zeta_true, rtol=0.03)


def test_a_hammer_test_is_not_a_strokes_recording():
    from pathlib import Path

    hammer = Path(__file__).resolve().parents[3] / "recordings" / "samples" / "TSL_hammer.mcap"
    with pytest.raises(StrokeError, match="a strokes recording is needed, this one is kind "
                                          "'hammer_test'"):
        extract_strokes(recordings.read(hammer))


def test_an_elbow_channel_is_read_and_informs_only(tmp_path, toy, make_session):
    """With /daq/elbow the windows carry the elbow too; a window clipped at the elbow alone is
    NaN there while the stroke stays used (the grip and the wrist decide)."""
    sess = make_session(tmp_path / "elbow.mcap", toy, n_strokes=8, seed=5, elbow_gain=10.0,
                        full_scale=6000.0)
    strokes = extract_strokes(recordings.read(sess.path))
    assert strokes.elbow_m_s2 is not None and set(strokes.signals) == {"grip", "wrist", "elbow"}
    used = strokes.used
    complete = np.all(np.isfinite(strokes.elbow_m_s2), axis=1)
    wrist_pp = np.nanmax(np.abs(strokes.wrist_m_s2), axis=1)
    clipped_at_elbow = used & (10.0 * wrist_pp >= 1.02 * 6000.0)
    within = used & (10.0 * wrist_pp <= 0.95 * 6000.0)
    assert clipped_at_elbow.any() and within.any(), wrist_pp
    assert not complete[clipped_at_elbow].any() and complete[within].all(), (complete, wrist_pp)
    np.testing.assert_allclose(strokes.elbow_m_s2[within], 10.0 * strokes.wrist_m_s2[within],
                               rtol=1e-5, atol=1e-2)
    # and a recording without one has none
    plain = extract_strokes(recordings.read(make_session(tmp_path / "plain.mcap", toy,
                                                         n_strokes=4, seed=6).path))
    assert plain.elbow_m_s2 is None and "elbow" not in plain.signals


def test_an_impossible_annotation_is_rejected_with_its_rule(tmp_path, toy, make_session,
                                                          monkeypatch):
    """A negative speed and an impact off the racket, in a recording of another tool (its
    writer does not check them): the strokes are kept, rejected with the rule, the file and
    the label; the others are used."""
    with monkeypatch.context() as m:
        m.setattr("recordings.rules.check_stroke_annotations", lambda events, racket: [])
        session = make_session(tmp_path / "foreign.mcap", toy, n_strokes=6, annotations={
            1: {"relative_speed_m_s": -27.0, "label": "fh 2"}, 3: {"impact_x_mm": 2000.0}})
    strokes = extract_strokes(recordings.read(session.path))
    table = strokes.table
    assert strokes.rejected_by_reason() == {"impossible_annotation": 2}, table["drop_reason"]
    assert table.loc[1, "drop_detail"] == (
        f"{session.path}: stroke 1 (label 'fh 2'): relative_speed_m_s = -27 m/s is impossible: "
        "the ball approaches the racket before the impact, so the speed of the ball relative "
        "to the racket is > 0")
    assert table.loc[3, "drop_detail"].startswith(
        f"{session.path}: stroke 3: impact_x_mm = 2000 is off the racket"), table.loc[3]
    assert table.loc[[0, 2, 4, 5], "used"].all(), table
