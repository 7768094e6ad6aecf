"""A racket's properties checked wherever they are loaded: the impossible refused (naming the
file, the key, the value and the rule), the inconsistent warned, and the racket of a pair of
recordings looked up in either."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from predict import CATALOG, Racket, RacketError, racket_arm
from predict.catalog import RacketWarning, racket_of_recordings


def _toml(tmp_path, text: str, name: str = "r.toml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("racket_id", sorted(CATALOG))
def test_the_catalogue_is_possible_and_its_centre_of_percussion_on_the_face(racket_id):
    racket = Racket.from_catalog(racket_id)
    assert racket.impossibilities() == ()
    cop_mm = racket.centre_of_percussion_mm()
    # x_G + I_GY / (M (x_G - x_grip)): IS-10 382 + 11.2 / (241 x 0.312) = 531 mm
    free_mm = (racket.cg_m + racket.I_GY_kg_m2 / (racket.mass_kg * (racket.cg_m - 0.070))) * 1e3
    np.testing.assert_allclose(cop_mm, free_mm, rtol=1e-12)
    # the arm's mass at the grip axis does not move it (predict.arm's general formula)
    for arm_mass_kg in (0.0, 1.0, 5.0):
        with_arm = racket_arm(racket, arm_mass_kg).centre_of_percussion_m(0.070) * 1e3
        np.testing.assert_allclose(with_arm, cop_mm, rtol=1e-12, err_msg=f"arm {arm_mass_kg} kg")
    face_end_mm = racket.face_centre_mm + racket.face_semi_axes_m[0] * 1e3
    assert racket.cg_from_butt_mm < cop_mm < face_end_mm, (racket_id, cop_mm, face_end_mm)


def test_centre_of_mass_beyond_the_face_centre_is_refused_with_its_centre_of_percussion(
        own_racket_toml, tmp_path):
    """The issue's file: the centre of mass at 600 mm beyond its 500 mm face centre gave a
    centre of percussion of 694 mm on a 685 mm racket without a word."""
    path = _toml(tmp_path, own_racket_toml.replace("cg_from_butt_mm = 320.0",
                                                   "cg_from_butt_mm = 600.0"))
    with pytest.raises(RacketError) as info:
        Racket.from_toml(path)
    message = str(info.value)
    assert message.startswith(f"{path}: racket 'MY-FRAME' is physically impossible"), message
    assert ("cg_from_butt_mm = 600.0 is not below face_centre_from_butt_mm = 500.0 (rule: the "
            "centre of mass lies between the grip and the face centre)") in message
    assert "is 694 mm from the butt, beyond the tip: length_mm = 685.0" in message, message
    assert "rule: the centre of percussion lies on the racket" in message


def test_centre_of_percussion_beyond_the_tip_is_refused(own_racket_toml, tmp_path):
    # x_G + I_GY / (M (x_G - x_grip)) = 0.4 + 0.06 / (0.2 x 0.33) = 1309 mm on a 685 mm racket
    text = (own_racket_toml.replace("mass_g = 300.0", "mass_g = 200.0")
            .replace("cg_from_butt_mm = 320.0", "cg_from_butt_mm = 400.0")
            .replace("I_GY_g_m2 = 15.0", "I_GY_g_m2 = 60.0").replace("I_GR_g_m2 = 33.8\n", ""))
    with pytest.raises(RacketError, match=r"r\.toml: racket 'MY-FRAME' is physically impossible: "
                                          r"the centre of percussion .* is 1309 mm from the butt, "
                                          r"beyond the tip: length_mm = 685\.0"):
        Racket.from_toml(_toml(tmp_path, text))


@pytest.mark.parametrize("edit, message", [
    (("I_GY_g_m2 = 15.0", "I_GY_g_m2 = -15.0"),
     r"r\.toml: racket 'MY-FRAME': I_GY_g_m2 = -15\.0 is impossible: .* must be positive"),
    (("I_GX_g_m2 = 1.6", "I_GX_g_m2 = 0.0"),
     r"r\.toml: racket 'MY-FRAME': I_GX_g_m2 = 0\.0 is impossible: .* must be positive"),
    (("mass_g = 300.0", "mass_g = -300.0"), r"mass_g = -300\.0 is impossible"),
    (("cg_from_butt_mm = 320.0", "cg_from_butt_mm = 700.0"),
     r"cg_from_butt_mm = 700\.0 is not below length_mm = 685\.0 \(rule: the centre of mass lies "
     r"on the racket\)"),
    (("cg_from_butt_mm = 320.0", "cg_from_butt_mm = 320.0\ngrip_axis_from_butt_mm = 250.0"),
     r"with the default arm \(1 kg at 250 mm\) as without it, is 1034 mm from the butt, "
     r"beyond the tip"),
    (("cg_from_butt_mm = 320.0", "cg_from_butt_mm = 150.0\ngrip_axis_from_butt_mm = 200.0"),
     r"cg_from_butt_mm = 150\.0 is not beyond grip_axis_from_butt_mm = 200\.0 \(rule: the hand "
     r"holds the racket behind its centre of mass\)"),
])
def test_impossible_values_are_refused_naming_key_value_and_rule(
        own_racket_toml, tmp_path, edit, message):
    path = _toml(tmp_path, own_racket_toml.replace(*edit))
    with pytest.raises(RacketError, match=message):
        Racket.from_toml(path)


def test_an_inconsistent_i_gr_is_warned_with_the_parallel_axis_numbers(tmp_path):
    """IS-10's row of Table 1, as a file: I_GY + M d^2 = 11.2 + 241 g x (312 mm)^2 = 34.66 g m^2,
    stated 36.7 (+5.9 %)."""
    racket = Racket.from_catalog("IS-10")
    lines = ['racket_id = "IS-10-COPY"'] + [
        f"{k} = {v!r}" for k, v in racket.recording_properties().items()]
    path = _toml(tmp_path, "\n".join(lines) + "\n")
    with pytest.warns(RacketWarning, match=r"racket 'IS-10-COPY' is inconsistent") as caught:
        loaded = Racket.from_toml(path)
    message = str(caught[0].message)
    assert message.startswith(f"{path}: racket 'IS-10-COPY' is inconsistent: parallel-axis "
                              "rule"), message
    assert "expected 34.66 g m^2, found 36.7 g m^2 (+5.9 %)" in message, message
    np.testing.assert_allclose(loaded.I_GR_parallel_axis_g_m2, 11.2 + 241 * 0.312**2, rtol=1e-12)


def test_a_recording_given_as_racket_file_is_not_a_toml_file(tmp_path):
    path = tmp_path / "some.mcap"
    path.write_bytes(b"\x89MCAP0\r\n\x01\x02\xff\xfe\x00")
    with pytest.raises(RacketError, match=r"some\.mcap: not a TOML file \(it is not UTF-8 text"):
        Racket.from_toml(path)


def test_recording_properties_round_trip_through_from_properties(own_racket_toml, tmp_path):
    racket = Racket.from_toml(_toml(tmp_path, own_racket_toml))
    props = racket.recording_properties()
    assert all(isinstance(v, float) for v in props.values()), props
    assert "racket_id" not in props and "source" not in props
    again = Racket.from_properties(props, racket_id="MY-FRAME", source="x")
    assert again.to_properties() | {"source": ""} == racket.to_properties() | {"source": ""}


def _rec(path: str, props: dict | None):
    return SimpleNamespace(path=path, racket_properties=props or {})


def test_the_racket_of_a_pair_comes_from_either_recording(own_racket_toml, tmp_path):
    props = Racket.from_toml(_toml(tmp_path, own_racket_toml)).recording_properties()
    hammer, strokes = _rec("h.mcap", None), _rec("s.mcap", props)
    racket = racket_of_recordings("MY-FRAME", [hammer, strokes])
    assert racket.racket_id == "MY-FRAME" and racket.mass_g == 300.0
    assert racket.source == "s.mcap, metadata 'racket'"
    from_hammer = racket_of_recordings("MY-FRAME", [_rec("h.mcap", props), None])
    assert from_hammer.source.startswith("h.mcap"), from_hammer.source
    # the catalogue's id wins over a recording's record
    assert racket_of_recordings("tsl", [strokes]) is CATALOG["TSL"]
    with pytest.raises(RacketError, match=r"racket 'MY-FRAME' is not in the catalogue .*, and "
                                          r"neither h\.mcap nor s2\.mcap has its properties"):
        racket_of_recordings("MY-FRAME", [hammer, _rec("s2.mcap", None)])


def test_a_face_centre_and_a_reduced_mass_that_disagree_are_a_finding(own_racket_toml, tmp_path):
    """Both given: the face centre is used, the stated reduced mass checks it within 5 g
    (1/M_r = 1/M + b^2/I_GY: 182.0 g at 500 mm on this frame)."""
    expected_g = 1e3 / (1 / 0.300 + 0.180**2 / 0.015)
    path = _toml(tmp_path, own_racket_toml + "reduced_mass_centre_g = 210.0\n")
    with pytest.warns(RacketWarning, match="face_centre_from_butt_mm = 500 and "
                                           "reduced_mass_centre_g = 210 disagree"):
        racket = Racket.from_toml(path)
    (finding,) = racket.consistency()
    np.testing.assert_allclose(finding.expected, expected_g, rtol=1e-12)
    np.testing.assert_allclose(racket.reduced_mass_at_face_centre_g, expected_g, rtol=1e-12)
    assert finding.found == 210.0 and racket.face_centre_mm == 500.0
    assert f"{210 - expected_g:.1f} g above it, beyond the 5 g tolerance" in finding.note
    assert "the predictor uses face_centre_from_butt_mm" in finding.note
    close = Racket.from_properties({**racket.to_properties(), "reduced_mass_centre_g": 186.0})
    assert close.consistency() == ()   # 4.0 g off: within the tolerance
