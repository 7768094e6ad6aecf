"""`wristshock predict/sweep --fit`: the fit's knobs and hand-arm models, the elbow columns.

(Beside tests/wristshock/test_commands_predict.py, which holds the files' base contract; here
the hand-arm method the predictor gained.)
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from predict import Racket, beam_model
from predict.handarm import INPUTS, HandArm
from predict.transmission import Transmission
from wristshock import cli


def _pair(output: str, f_hz: float, zeta: float, on: str, gain: float) -> Transmission:
    w = 2 * np.pi * f_hz
    p = complex(-zeta * w, w * np.sqrt(1 - zeta ** 2))
    residues = np.zeros((len(INPUTS), 2), complex)
    residues[INPUTS.index(on)] = [gain * 1j, -gain * 1j]
    return Transmission(inputs=INPUTS, output=output, poles_rad_s=np.array([p, p.conjugate()]),
                        residues=residues, direct=np.zeros(len(INPUTS)), band_hz=(5.0, 600.0),
                        quality={})


@pytest.fixture
def files(tmp_path):
    model = beam_model(Racket.from_catalog("IS-10")).save(tmp_path / "model.json")
    arm = HandArm({"wrist": _pair("wrist_m_s2", 45.0, 0.2, "force_n", 2.0),
                   "elbow": _pair("elbow_m_s2", 25.0, 0.3, "moment_n_m", -4.0)})
    knob = {"value": 1.0, "ci95": None, "fitted": False}
    fit = {"format": "wristshock-fit/2", "racket": "IS-10", "method": "convolution",
           "hand_held_multiplier": {**knob, "value": 2.4}, "wrist_multiplier": {**knob, "value": 3.0},
           "arm_mass_kg": knob, "wrist_gain": knob, "frequency_scale": knob,
           "wrist_phase_deg": {**knob, "value": 0.0}, "settings": {}, "hand_arm": arm.to_dict()}
    path = tmp_path / "fit.json"
    from recordings.files import jsonable

    path.write_text(json.dumps(jsonable(fit)))
    return model, path


def test_predict_with_a_fit_is_the_handarm_method_with_an_elbow(tmp_path, files, capsys):
    model, fit = files
    out = tmp_path / "wave.csv"
    assert cli.main(["predict", "--racket", "IS-10", "--model", str(model), "--fit", str(fit),
                     "--speed", "30", "--x-mm", "500", "-o", str(out)]) == 0
    wave = pd.read_csv(out)
    assert list(wave.columns) == ["t_s", "force_n", "grip_m_s2", "wrist_m_s2", "elbow_m_s2"]
    # the default window of the handarm method: 105 ms at 51.2 kHz
    assert abs(wave["t_s"].iloc[-1] - 0.105) < 1e-4, wave["t_s"].iloc[-1]
    text = capsys.readouterr().out
    assert "(handarm)" in text and "elbow p-p" in text, text
    # the wrist is the transmission's: a pole pair at 45 Hz rings for tens of ms, not 1 ms
    wrist = wave["wrist_m_s2"].to_numpy()
    late = wave["t_s"].to_numpy() > 0.02
    assert np.max(np.abs(wrist[late])) > 0.2 * np.max(np.abs(wrist)), np.max(np.abs(wrist))
    # --method convolution with the fit: its knobs, the paper's wrist, no elbow
    assert cli.main(["predict", "--racket", "IS-10", "--model", str(model), "--fit", str(fit),
                     "--method", "convolution", "--speed", "30", "--x-mm", "500",
                     "-o", str(out)]) == 0
    assert "elbow_m_s2" not in pd.read_csv(out).columns


# the beam model's tip points are implausible (as in test_commands_predict's sweep)
@pytest.mark.filterwarnings("ignore:vibration energy reached:RuntimeWarning")
def test_sweep_with_a_fit_writes_the_elbow(tmp_path, files, capsys):
    model, fit = files
    out = tmp_path / "sweep.csv"
    assert cli.main(["sweep", "--racket", "IS-10", "--model", str(model), "--fit", str(fit),
                     "--speed", "30", "--nx", "9", "--ny", "5", "-o", str(out)]) == 0
    sweep = pd.read_csv(out)
    assert list(sweep.columns[-2:]) == ["elbow_pp_m_s2", "energy_capped"], sweep.columns
    assert (sweep["elbow_pp_m_s2"] > 0).all(), sweep
    # the beam model's tip is implausible: the capped points are marked and counted
    capped = int(sweep["energy_capped"].sum())
    assert capped > 0 and (sweep.loc[sweep["energy_capped"], "cor"] == 0).all(), sweep
    text = capsys.readouterr().out
    assert "(handarm)" in text and f"{capped} of {len(sweep)} points have their vibration " \
        "energy capped" in text, text


def test_handarm_needs_a_fit_and_the_fit_wins_over_knobs(tmp_path, files, capsys):
    model, fit = files
    out = tmp_path / "wave.csv"
    base = ["predict", "--racket", "IS-10", "--model", str(model), "--speed", "30",
            "--x-mm", "500", "-o", str(out)]
    assert cli.main([*base, "--method", "handarm"]) == 2
    assert "--method handarm needs --fit" in capsys.readouterr().err
    assert cli.main([*base, "--fit", str(fit), "--hand-multiplier", "3.1"]) == 2
    err = capsys.readouterr().err
    assert "--hand-multiplier" in err and str(fit) in err, err
    assert not out.exists()
