"""The sample hammer tests of the virtual lab against their truth (the accuracy contract)."""

import json
from pathlib import Path

import numpy as np
import pytest

from ident import identify_detailed

SAMPLES = Path(__file__).parent.parent.parent / "recordings" / "samples"
RACKETS = ["IS-10", "TSL", "EOS120A"]


@pytest.fixture(scope="module", params=RACKETS)
def sample(request):
    path = SAMPLES / f"{request.param}_hammer.mcap"
    if not path.exists():
        pytest.skip(f"sample recording {path.name} not generated (recordings/samples)")
    truth = json.loads(path.with_name(f"{request.param}_hammer.truth.json").read_text())
    return request.param, identify_detailed(path), truth


def _truth_modes(truth, lo=50.0, hi=1000.0):
    return [(k, m) for k, m in enumerate(truth["modes"]) if lo <= m["f_hz"] <= hi]


@pytest.mark.slow
def test_modes_50_to_1000_hz_within_tolerance(sample):
    racket, result, truth = sample
    model = result.model
    for k, mode in _truth_modes(truth):
        j = int(np.argmin(np.abs(model.f_hz - mode["f_hz"])))
        np.testing.assert_allclose(model.f_hz[j], mode["f_hz"], rtol=1e-3,
                                   err_msg=f"{racket} {mode['label']} frequency")
        np.testing.assert_allclose(model.zeta[j], mode["zeta"], rtol=0.05,
                                   err_msg=f"{racket} {mode['label']} damping ratio")


@pytest.mark.slow
def test_g_row_constants_size_and_mac(sample):
    racket, result, truth = sample
    model = result.model
    table = model.constants("G")
    true_row = truth["modal_constants"]["G"]
    points = [p for p in table.index if p in true_row]
    assert len(points) >= 30, points
    for k, mode in _truth_modes(truth):
        j = int(np.argmin(np.abs(model.f_hz - mode["f_hz"])))
        est = np.array([table.loc[p, j] for p in points])
        ref = np.array([true_row[p][k] for p in points])
        size = np.linalg.norm(est) / np.linalg.norm(ref)
        mac = np.dot(est, ref) ** 2 / (np.dot(est, est) * np.dot(ref, ref))
        np.testing.assert_allclose(size, 1.0, rtol=0.03, err_msg=f"{racket} {mode['label']} |A_G|")
        assert mac >= 0.99, f"{racket} {mode['label']}: MAC {mac:.5f} < 0.99"


@pytest.mark.slow
def test_no_mode_the_truth_does_not_have(sample):
    racket, result, truth = sample
    true_f = np.array([m["f_hz"] for m in truth["modes"]])
    for f in result.model.f_hz:
        rel = np.min(np.abs(true_f - f)) / f
        assert rel < 2e-3, f"{racket}: reported mode at {f:.2f} Hz is not in the truth {true_f}"


@pytest.mark.slow
def test_hit_table_against_truth(sample):
    racket, result, truth = sample
    table = result.hits
    assert len(table) == len(truth["hits"]), (racket, len(table), len(truth["hits"]))
    t_found = table["t_s"].to_numpy()
    for hit in truth["hits"]:
        i = int(np.argmin(np.abs(t_found - hit["t_s"])))
        assert abs(t_found[i] - hit["t_s"]) < 5e-3, (racket, hit, t_found[i])
        row = table.iloc[i]
        assert row["point"] == hit["point"], (racket, hit, row["point"])
        assert row["drop_reason"] == hit["fault"], (racket, hit, row["drop_reason"], row["reasons"])
    counts = result.model.quality["hits"]
    faults = [h["fault"] for h in truth["hits"] if h["fault"]]
    assert counts["used"] == len(truth["hits"]) - len(faults), counts
    for reason in ("double_hit", "overload", "low_force"):
        assert counts["rejected"][reason] == faults.count(reason), (racket, reason, counts)
