"""``recordings import --events-file`` and ``--racket-file``: a session's strokes or hammer
points from a CSV file (times on the data file's clock, every row checked, errors naming the
file, the row and the column), and the racket's properties as the recording's racket record."""

from __future__ import annotations

import json

import numpy as np
import pytest

import recordings
from recordings.importers import EventsFileError, import_file, read_events_file
from wristshock import cli

FS_HZ = 1000.0
T0_S = 100.0  # the data file's clock starts at 100 s
N = 3000


def _data_csv(tmp_path, *, hammer: bool = False):
    rng = np.random.default_rng(1)
    t = T0_S + np.arange(N) / FS_HZ
    lines = ["t_s,hammer [N],G [m/s^2]" if hammer else "t_s,grip [m/s^2]"]
    for k in range(N):
        a = rng.normal(0, 0.1)
        lines.append(f"{t[k]:.3f},{rng.normal(0, 0.01):.5f},{a:.5f}" if hammer
                     else f"{t[k]:.3f},{a:.5f}")
    path = tmp_path / ("hammer.csv" if hammer else "strokes.csv")
    path.write_text("\n".join(lines) + "\n")
    return path


STROKES_EVENTS = """\
# strokes of the session, times on the DAQ's clock
t_s,relative_speed_m_s,impact_x_mm,impact_y_mm,label,ball_speed_m_s,racket_speed_m_s,notes
100.5,27.5,510.0,-3.5,S01,,,
101.25,31,480.5,20,S02,20.5,10.5,off-centre
102.9,22.25,530,0,,,,
"""


def _import_strokes(tmp_path, events_text=STROKES_EVENTS, **kwargs):
    data = _data_csv(tmp_path)
    events = tmp_path / "events.csv"
    events.write_text(events_text)
    return import_file(data, tmp_path / "s.mcap", kind="strokes", racket="TSL",
                       channels=["grip=grip:acceleration::G"],
                       points={"G": {"x_mm": 70.0, "y_mm": 0.0}}, full_scales=["grip=4900"],
                       start_time="2026-01-02T10:00:00Z", events_file=events, **kwargs), events


def test_stroke_events_come_in_on_the_recordings_clock(tmp_path):
    result, events_path = _import_strokes(tmp_path)
    rec = recordings.read(result.path)
    events = rec.events("/events/stroke")
    assert result.events == {"/events/stroke": 3}
    # file time 100.5 s is 0.5 s after the first sample, which is the recording's 0
    np.testing.assert_allclose([t for t, _ in events], [0.5, 1.25, 2.9], atol=1e-9)
    assert events[0][1] == {"relative_speed_m_s": 27.5, "impact_x_mm": 510.0,
                            "impact_y_mm": -3.5, "label": "S01"}
    assert events[1][1] == {"relative_speed_m_s": 31.0, "impact_x_mm": 480.5,
                            "impact_y_mm": 20.0, "label": "S02", "ball_speed_m_s": 20.5,
                            "racket_speed_m_s": 10.5, "notes": "off-centre"}
    assert events[2][1] == {"relative_speed_m_s": 22.25, "impact_x_mm": 530.0,
                            "impact_y_mm": 0.0}
    assert rec.session["import_events_source"] == "events.csv"
    assert len(rec.session["import_events_sha256"]) == 64
    assert recordings.check(result.path) == []
    notes = json.loads(rec.session["import_notes"])
    assert "3 event(s) from events.csv, their times less the file's first sample at 100 s" in notes


@pytest.mark.parametrize("edit, message", [
    (("t_s,relative_speed_m_s", "time,relative_speed_m_s"),
     r"events\.csv: column 'time': unknown column\. A strokes events file has the columns "
     r"\['t_s', 'relative_speed_m_s', 'impact_x_mm', 'impact_y_mm'\]"),
    ((",impact_y_mm,label", ",label"),
     r"events\.csv: required column\(s\) \['impact_y_mm'\] missing"),
    (("101.25,31,", "101.25,fast,"),
     r"events\.csv: row 2 \(line 4\), column 'relative_speed_m_s': 'fast' is not a number"),
    (("102.9,22.25", "103.5,22.25"),
     r"events\.csv: row 3 \(line 5\), column 't_s': 103\.5 s is outside the recording: its data "
     r"run from 100 to 103 s on the file's clock"),
    (("100.5,27.5", "0.5,27.5"),
     r"events\.csv: row 1 \(line 3\), column 't_s': 0\.5 s is outside the recording"),
    (("102.9,22.25,530,0", "102.9,22.25,,0"),
     r"events\.csv: row 3 \(line 5\), column 'impact_x_mm': empty, and the column is required"),
    (("100.5,27.5,510.0,-3.5,S01,,,", "100.5,27.5,510.0,-3.5,S01,,,,nan"),
     r"events\.csv: row 1 \(line 3\): 9 cell\(s\), the header has 8"),
    (("101.25,31,480.5", "101.25,inf,480.5"),
     r"row 2 \(line 4\), column 'relative_speed_m_s': 'inf' is not a finite number"),
    (("label,ball", "point,ball"),
     r"events\.csv: column 'point': is a column of a hammer_test events file; this recording "
     r"is strokes"),
    # what no stroke can be
    (("101.25,31,", "101.25,-27,"),
     r"events\.csv: row 2 \(line 4\), column 'relative_speed_m_s': relative_speed_m_s = -27 "
     r"m/s is impossible: the ball approaches the racket before the impact"),
    (("101.25,31,480.5", "101.25,31,2000"),
     r"events\.csv: row 2 \(line 4\), column 'impact_x_mm': impact_x_mm = 2000 is off the "
     r"racket: a place on it lies 0 to 736\.6 mm from the butt \(the ITF's longest racket"),
    (("102.9,22.25,530,0", "102.9,22.25,530,-900"),
     r"events\.csv: row 3 \(line 5\), column 'impact_y_mm': impact_y_mm = -900 is off the "
     r"racket: a place on it lies at most 158\.75 mm across the axis"),
])
def test_a_bad_events_file_names_file_row_and_column(tmp_path, edit, message):
    with pytest.raises(EventsFileError, match=message):
        _import_strokes(tmp_path, STROKES_EVENTS.replace(*edit))
    assert not (tmp_path / "s.mcap").exists()


def test_hammer_points_from_an_events_file(tmp_path):
    data = _data_csv(tmp_path, hammer=True)
    events = tmp_path / "points.csv"
    events.write_text("t_s;point\n101,5;P01\n100,2;G\n")  # ';' and decimal commas
    points = {"G": {"x_mm": 70.0, "y_mm": 0.0}, "P01": {"x_mm": 500.0, "y_mm": 0.0}}
    result = import_file(data, tmp_path / "h.mcap", kind="hammer_test", racket="TSL",
                         channels=["hammer=hammer:force:N:roving", "G=G:acceleration::G"],
                         points=points, full_scales=["hammer=500", "G=50"],
                         events_file=events)
    rec = recordings.read(result.path)
    got = [(round(t, 9), e["point"]) for t, e in rec.events("/events/point")]
    assert got == [(0.2, "G"), (1.5, "P01")], got
    events.write_text("t_s,point\n100.2,G\n101.5,P09\n")
    with pytest.raises(EventsFileError, match=r"points\.csv: row 2 \(line 3\), column 'point': "
                                              r"point 'P09' is not one of the recording's points "
                                              r"\['G', 'P01'\]"):
        import_file(data, tmp_path / "h2.mcap", kind="hammer_test", racket="TSL",
                    channels=["hammer=hammer:force:N:roving", "G=G:acceleration::G"],
                    points=points, full_scales=["hammer=500", "G=50"], events_file=events)


def test_read_events_file_alone(tmp_path):
    path = tmp_path / "e.csv"
    path.write_text("t_s\tpoint\n0\tG\n")
    (event,) = read_events_file(path, "hammer_test", duration_s=1.0, points={"G": {}})
    assert (event.topic_name, event.t_s, event.payload, event.row, event.line) == \
        ("point", 0.0, {"point": "G"}, 1, 2)
    path.write_text("t_s,point\n")
    with pytest.raises(EventsFileError, match=r"e\.csv: the file has a header but no events"):
        read_events_file(path, "hammer_test", duration_s=1.0)


def test_import_racket_file_writes_the_racket_record(own_racket_toml, tmp_path, capsys):
    data = _data_csv(tmp_path)
    events = tmp_path / "events.csv"
    events.write_text(STROKES_EVENTS)
    toml = tmp_path / "my_frame.toml"
    toml.write_text(own_racket_toml)
    out = tmp_path / "s.mcap"
    args = ["recordings", "import", str(data), "-o", str(out), "--kind", "strokes",
            "--channel", "grip=grip:acceleration::G", "--point", "G=70,0",
            "--full-scale", "grip=4900", "--events-file", str(events),
            "--racket-file", str(toml)]
    assert cli.main(args) == 0, capsys.readouterr().err
    printed = capsys.readouterr().out
    assert "racket MY-FRAME" in printed and "/events/stroke: 3 event(s)" in printed, printed
    rec = recordings.read(out)
    assert rec.racket_id == "MY-FRAME"
    assert rec.racket_properties == {
        "length_mm": 685.0, "face_area_cm2": 645.0, "mass_g": 300.0, "cg_from_butt_mm": 320.0,
        "I_GY_g_m2": 15.0, "I_GX_g_m2": 1.6, "I_GR_g_m2": 33.8, "grip_axis_from_butt_mm": 70.0,
        "face_centre_from_butt_mm": 500.0, "face_aspect_ratio": 1.25}
    assert rec.session["import_racket_source"] == "my_frame.toml"
    # an id that disagrees with the file's, and an impossible racket, write nothing
    out.unlink()
    assert cli.main(args + ["--racket", "TSL"]) == 2
    assert "--racket 'TSL' differs from the racket_id 'MY-FRAME'" in capsys.readouterr().err
    toml.write_text(own_racket_toml.replace("cg_from_butt_mm = 320.0", "cg_from_butt_mm = 600.0"))
    assert cli.main(args) == 2
    assert "is physically impossible: cg_from_butt_mm = 600.0" in capsys.readouterr().err
    assert not out.exists()


def test_an_impact_beyond_the_racket_file_s_length_is_refused(own_racket_toml, tmp_path, capsys):
    """On a 685 mm racket (its --racket-file), an impact at 690 mm names the row, the column
    and the racket's length; nothing is written."""
    data = _data_csv(tmp_path)
    events = tmp_path / "events.csv"
    events.write_text(STROKES_EVENTS.replace("101.25,31,480.5", "101.25,31,690"))
    toml = tmp_path / "my_frame.toml"
    toml.write_text(own_racket_toml)
    out = tmp_path / "s.mcap"
    args = ["recordings", "import", str(data), "-o", str(out), "--kind", "strokes",
            "--channel", "grip=grip:acceleration::G", "--point", "G=70,0",
            "--full-scale", "grip=4900", "--events-file", str(events),
            "--racket-file", str(toml)]
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"wristshock recordings import: error: {events}: row 2 (line 4), column "
                   "'impact_x_mm': impact_x_mm = 690 is off the racket: a place on it lies 0 to "
                   "685 mm from the butt (the racket's length_mm = 685)"], err
    assert not out.exists()


@pytest.mark.parametrize("points, message", [
    ({"G": {"x_mm": 70, "y_mm": 0}, "T": {"x_mm": 2000, "y_mm": 0}},
     "point 'T', key 'x_mm': x_mm = 2000 is off the racket: a place on it lies 0 to 685 mm "
     "from the butt (the racket's length_mm = 685)"),
    ({"G": {"x_mm": 70, "y_mm": 0}, "T": {"x_mm": 600, "y_mm": -900}},
     "point 'T', key 'y_mm': y_mm = -900 is off the racket: a place on it lies at most "
     "158.75 mm across the axis"),
])
def test_points_of_a_points_file_off_the_racket_are_refused(
        own_racket_toml, tmp_path, capsys, points, message):
    data = _data_csv(tmp_path)
    points_file = tmp_path / "points.json"
    points_file.write_text(json.dumps(points))
    toml = tmp_path / "my_frame.toml"
    toml.write_text(own_racket_toml)
    out = tmp_path / "s.mcap"
    assert cli.main(["recordings", "import", str(data), "-o", str(out), "--kind", "strokes",
                     "--channel", "grip=grip:acceleration::G", "--points", str(points_file),
                     "--full-scale", "grip=4900", "--racket-file", str(toml)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(
        f"wristshock recordings import: error: --points {points_file}: {message}"), err
    assert not out.exists()


def test_the_import_api_refuses_points_off_the_racket(tmp_path):
    with pytest.raises(ValueError, match=r"points\['T'\]\['x_mm'\]: x_mm = 690 is off the "
                                         r"racket: a place on it lies 0 to 685 mm"):
        import_file(_data_csv(tmp_path), tmp_path / "s.mcap", kind="strokes", racket="MY",
                    channels=["grip=grip:acceleration::G"], full_scales=["grip=4900"],
                    points={"G": {"x_mm": 70.0, "y_mm": 0.0}, "T": {"x_mm": 690.0, "y_mm": 0.0}},
                    racket_properties={"length_mm": 685.0})
    assert not (tmp_path / "s.mcap").exists()
