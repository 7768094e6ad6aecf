"""The racket catalogue (Table 1 of the paper) and user rackets from TOML."""

import math

import numpy as np
import pytest

from predict import CATALOG, Racket, RacketError, racket_arm

# Table 1 of Kawazoe's paper: reduced mass at the face centre (g), no arm.
TABLE1_REDUCED_MASS_G = {"IS-10": 179.0, "TSL": 152.0, "EOS120A": 206.0}
# Face centres derived from it (docs/physics.rst section 2), mm from the butt.
DERIVED_FACE_CENTRE_MM = {"IS-10": 509.0, "TSL": 532.0, "EOS120A": 504.0}


@pytest.mark.parametrize("racket_id", sorted(CATALOG))
def test_reduced_mass_at_the_face_centre_reproduces_table1(racket_id):
    racket = Racket.from_catalog(racket_id)
    free = racket_arm(racket, arm_mass_kg=0.0)
    m_r_g = float(free.reduced_mass_kg(racket.face_centre_m)) * 1e3
    np.testing.assert_allclose(m_r_g, TABLE1_REDUCED_MASS_G[racket_id], rtol=0.01)
    # with the catalogue's face centre rounded to the mm as docs/physics.rst quotes it, too
    m_r_rounded = float(free.reduced_mass_kg(DERIVED_FACE_CENTRE_MM[racket_id] * 1e-3)) * 1e3
    np.testing.assert_allclose(m_r_rounded, TABLE1_REDUCED_MASS_G[racket_id], rtol=0.01)


@pytest.mark.parametrize("racket_id", sorted(CATALOG))
def test_face_centre_and_outline(racket_id):
    racket = Racket.from_catalog(racket_id)
    assert round(racket.face_centre_mm) == DERIVED_FACE_CENTRE_MM[racket_id], racket.face_centre_mm
    a, b = racket.face_semi_axes_m
    np.testing.assert_allclose(math.pi * a * b * 1e4, racket.face_area_cm2, rtol=1e-12)
    assert racket.face_centre_mm + a * 1e3 < racket.length_mm
    assert racket.on_face(racket.face_centre_mm, 0.0)
    assert not racket.on_face(racket.face_centre_mm, b * 1e3 + 1.0)
    assert racket.source.startswith("Kawazoe")


def test_consistency_check_reports_the_is10_parallel_axis_mismatch():
    findings = Racket.from_catalog("IS-10").consistency()
    assert len(findings) == 1, [str(f) for f in findings]
    np.testing.assert_allclose(findings[0].expected, 11.2 + 241 * 0.312**2, rtol=1e-9)
    assert findings[0].found == 36.7
    assert "parallel-axis" in str(findings[0]) and "+5.9 %" in str(findings[0])
    for other in ("TSL", "EOS120A"):
        assert Racket.from_catalog(other).consistency() == (), other


def test_arm_mass_moves_the_centre_of_mass_to_the_hand():
    racket = Racket.from_catalog("IS-10")
    system = racket_arm(racket, arm_mass_kg=1.0)
    np.testing.assert_allclose(system.x_c_m, (0.241 * 0.382 + 1.0 * 0.070) / 1.241)
    expected_i = 0.0112 + 0.241 * (0.382 - system.x_c_m) ** 2 + 1.0 * (0.070 - system.x_c_m) ** 2
    np.testing.assert_allclose(system.I_c_kg_m2, expected_i)


def test_unknown_racket_is_an_error():
    with pytest.raises(RacketError, match=r"racket 'XYZ' is not in the catalogue"):
        Racket.from_catalog("XYZ")
    assert Racket.from_catalog("is-10") is CATALOG["IS-10"]


GOOD_TOML = """\
racket_id = "MY-FRAME"
length_mm = 685.0
face_area_cm2 = 645.0
mass_g = 300.0
cg_from_butt_mm = 320.0
I_GY_g_m2 = 15.0
I_GX_g_m2 = 1.6
I_GR_g_m2 = 34.3
reduced_mass_centre_g = 220.0
"""


def test_racket_from_toml(tmp_path):
    path = tmp_path / "r.toml"
    path.write_text(GOOD_TOML)
    racket = Racket.from_toml(path)
    assert racket.racket_id == "MY-FRAME" and racket.mass_g == 300.0
    b = math.sqrt(0.015 * (1 / 0.220 - 1 / 0.300))
    np.testing.assert_allclose(racket.face_centre_m, 0.320 + b)
    assert racket.consistency() == ()
    assert Racket.from_properties(racket.to_properties()) == racket


@pytest.mark.parametrize("edit, message", [
    (("mass_g = 300.0\n", ""), r"r.toml: required field\(s\) \['mass_g'\] missing"),
    (("mass_g = 300.0", "mass_kg = 0.3"),
     r"r.toml: field 'mass_kg' = 0.3 is in the wrong unit; give it as 'mass_g'"),
    (("mass_g = 300.0", "mass_g = 0.3"),
     r"mass_g = 0.3 is outside the plausible range 50 to 1000 g; is it in another unit\?"),
    (("I_GY_g_m2 = 15.0", "I_GY_kg_m2 = 0.015"),
     r"field 'I_GY_kg_m2' = 0.015 is in the wrong unit; give it as 'I_GY_g_m2'"),
    (("length_mm = 685.0", 'length_mm = "685 mm"'),
     r"field 'length_mm' must be a plain number in mm .* got the string '685 mm'"),
    (("reduced_mass_centre_g = 220.0\n", ""), r"give face_centre_from_butt_mm or reduced_mass_centre_g"),
    (("mass_g = 300.0", "mass_g = 300.0\ncolour = 'red'"), r"unknown field 'colour'"),
])
def test_bad_racket_file_names_the_value(tmp_path, edit, message):
    path = tmp_path / "r.toml"
    path.write_text(GOOD_TOML.replace(*edit))
    with pytest.raises(RacketError, match=message):
        Racket.from_toml(path)


def test_a_racket_file_with_the_labs_modes_table_reads(tmp_path):
    """One file for `recordings synth --racket-file` and the predictor: the [modes] table is
    the lab's and is left out; the rest is the racket."""
    from predict import Racket

    path = tmp_path / "R.toml"
    path.write_text('racket_id = "OWN-1"\nlength_mm = 690.0\nface_area_cm2 = 700.0\n'
                    'mass_g = 280.0\ncg_from_butt_mm = 350.0\nI_GY_g_m2 = 13.0\n'
                    'I_GX_g_m2 = 1.5\nreduced_mass_centre_g = 200.0\n'
                    '[modes]\nf_hz = [150.0, 350.0]\nzeta = [0.01, 0.01]\n')
    racket = Racket.from_toml(path)
    assert racket.racket_id == "OWN-1" and racket.mass_g == 280.0
