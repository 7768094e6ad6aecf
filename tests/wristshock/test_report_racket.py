"""The racket of a ``report`` pair (and of ``fit-damping``): ``--racket-file`` once per pair,
else the catalogue, else the racket record of either recording, hammer test or strokes; refused
only when neither has it, naming the files looked in, before any work."""

from __future__ import annotations

import argparse

import numpy as np
import pytest

from recordings.importers import import_file
from wristshock import cli, commands_validate, options

OWN_TOML = """\
racket_id = "MY-FRAME"
length_mm = 685.0
face_area_cm2 = 645.0
mass_g = 300.0
cg_from_butt_mm = 320.0
I_GY_g_m2 = 15.0
I_GX_g_m2 = 1.6
face_centre_from_butt_mm = 500.0
"""
PROPS = {"length_mm": 685.0, "face_area_cm2": 645.0, "mass_g": 300.0, "cg_from_butt_mm": 320.0,
         "I_GY_g_m2": 15.0, "I_GX_g_m2": 1.6, "face_centre_from_butt_mm": 500.0}


def _recording(tmp_path, kind: str, props: dict | None):
    """A small imported recording of racket MY-FRAME, with or without its racket record."""
    rng = np.random.default_rng(0)
    csv = tmp_path / f"{kind}.csv"
    cols = "t_s,hammer [N],G [m/s^2]" if kind == "hammer_test" else "t_s,grip [m/s^2]"
    rows = [f"{k / 1000:.3f}," + ",".join(f"{v:.4f}" for v in rng.normal(0, 1, cols.count(",")))
            for k in range(2000)]
    csv.write_text(cols + "\n" + "\n".join(rows) + "\n")
    channels = (["hammer=hammer:force:N:roving", "G=G:acceleration::G"] if kind == "hammer_test"
                else ["grip=grip:acceleration::G"])
    out = tmp_path / f"{kind}{'_with' if props else ''}.mcap"
    import_file(csv, out, kind=kind, racket="MY-FRAME", channels=channels,
                points={"G": {"x_mm": 70.0, "y_mm": 0.0}},
                hit_points=["G"] if kind == "hammer_test" else None,
                full_scales=[f"{c.split('=')[0]}=100" for c in channels],
                start_time="2026-01-01T00:00:00Z", racket_properties=props)
    return out


@pytest.fixture
def pair(tmp_path):
    return {"hammer": _recording(tmp_path, "hammer_test", None),
            "hammer_with": _recording(tmp_path, "hammer_test", PROPS),
            "strokes": _recording(tmp_path, "strokes", None),
            "strokes_with": _recording(tmp_path, "strokes", PROPS)}


def test_report_refuses_a_racket_that_neither_recording_has_naming_both(pair, tmp_path, capsys):
    out = tmp_path / "report.html"
    assert cli.main(["report", "--hammer", str(pair["hammer"]), "--strokes",
                     str(pair["strokes"]), "-o", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert (f"racket 'MY-FRAME' is not in the catalogue ['EOS120A', 'IS-10', 'TSL'], and neither "
            f"{pair['hammer']} nor {pair['strokes']} has its properties") in err[0], err
    assert "--racket-file R.toml" in err[0] and not out.exists()


def test_the_racket_comes_from_either_recording_of_the_pair(pair):
    from_strokes = commands_validate._pair_racket(None, pair["hammer"], pair["strokes_with"], None)
    assert from_strokes.racket_id == "MY-FRAME" and from_strokes.mass_g == 300.0
    assert from_strokes.source.startswith(str(pair["strokes_with"]))
    from_hammer = commands_validate._pair_racket(None, pair["hammer_with"], pair["strokes"], "-")
    assert from_hammer.source.startswith(str(pair["hammer_with"]))
    assert from_hammer.face_centre_mm == 500.0


def test_racket_file_once_per_pair(pair, tmp_path, capsys):
    toml = tmp_path / "r.toml"
    toml.write_text(OWN_TOML.replace("mass_g = 300.0", "mass_g = 290.0"))
    racket = commands_validate._pair_racket(None, pair["hammer"], pair["strokes"], str(toml))
    assert racket.mass_g == 290.0 and racket.source == str(toml)
    out = tmp_path / "report.html"
    assert cli.main(["report", "--hammer", str(pair["hammer"]), "--strokes", str(pair["strokes"]),
                     "--racket-file", str(toml), "--racket-file", str(toml), "-o", str(out)]) == 2
    assert "give one --racket-file per --hammer" in capsys.readouterr().err
    with pytest.raises(ValueError, match=r"--racket 'TSL' differs from the racket_id 'MY-FRAME'"):
        commands_validate._pair_racket("TSL", pair["hammer"], pair["strokes"], str(toml))


def test_fit_damping_takes_the_strokes_racket_record(pair):
    import recordings

    args = argparse.Namespace(racket=None, racket_file=None)
    racket = options.racket_of(args, recordings.read(pair["strokes_with"]))
    assert racket.racket_id == "MY-FRAME" and racket.cg_from_butt_mm == 320.0
    with pytest.raises(ValueError, match=r"racket 'MY-FRAME' is not in the catalogue .*, and "
                                         r".*strokes\.mcap does not have its properties"):
        options.racket_of(args, recordings.read(pair["strokes"]))
