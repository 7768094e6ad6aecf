"""Hit detection and the quality checks against the faults the test recording was made with."""

import numpy as np
import pytest

import recordings
from ident.hits import HitError, HitSettings, find_hits, hit_counts


def _table(path):
    rec = recordings.read(path)
    _, force = rec.samples("hammer")
    resp = {p: rec.samples(p)[1] for p in ("G", "T")}
    full = {"hammer": rec.full_scale("hammer"), "G": rec.full_scale("G"), "T": rec.full_scale("T")}
    events = [(t, e["point"]) for t, e in rec.events("point")]
    return find_hits(force, rec.fs_hz, responses=resp, full_scale=full, point_events=events)


def test_every_fault_rejected_with_its_reason_and_no_good_hit(hammer_recording):
    path, truth = hammer_recording
    table = _table(path)
    assert len(table) == len(truth["hits"]), (len(table), len(truth["hits"]))
    t_true = np.array([h["t_s"] for h in truth["hits"]])
    np.testing.assert_allclose(table["t_s"], t_true, atol=2e-3)
    expected = [h["fault"] for h in truth["hits"]]
    got = [None if r is None or r != r else r for r in table["drop_reason"]]
    assert got == expected, list(zip(got, expected))
    assert list(table["point"]) == [h["point"] for h in truth["hits"]]


def test_hit_counts_for_model_quality(hammer_recording):
    counts = hit_counts(_table(hammer_recording[0]))
    assert counts["used"] == 12 and counts["detected"] == 15, counts
    assert counts["rejected"]["double_hit"] == 1, counts
    assert counts["rejected"]["overload"] == 1, counts
    assert counts["rejected"]["low_force"] == 1, counts


def test_hits_before_first_point_event_have_no_point():
    fs = 1000.0
    force = np.zeros(5000)
    force[1000:1003] = 100.0
    force[3000:3003] = 100.0
    table = find_hits(force, fs, responses={}, full_scale={"hammer": 1000.0},
                      point_events=[(2.0, "P01")], settings=HitSettings(trigger_n=10.0))
    assert list(table["drop_reason"]) == ["no_point", None], table
    assert list(table["point"]) == [None, "P01"]


def test_short_pretrigger_at_start_of_recording():
    force = np.zeros(5000)
    force[2:5] = 100.0
    force[3000:3003] = 100.0
    table = find_hits(force, 1000.0, responses={}, full_scale={"hammer": 1000.0},
                      point_events=[(0.0, "G")], settings=HitSettings(trigger_n=10.0))
    assert table["drop_reason"].iloc[0] == "short_pretrigger", table


def test_no_hit_is_an_error():
    with pytest.raises(HitError, match="no hit in the force channel"):
        find_hits(np.zeros(100), 1000.0, responses={}, full_scale={"hammer": 1.0},
                  point_events=[], settings=HitSettings(trigger_n=1.0))
