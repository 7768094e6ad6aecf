"""The user guide's own-racket parts (docs/guide/own_racket.md, docs/guide/cli.md) do what they
say: the LabVIEW example makes a recording that ``ident`` accepts, the racket TOML's worked example checks as
printed, and the events file example is read as documented."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

import recordings
from recordings.importers import read_events_file
from wristshock import cli

ROOT = Path(__file__).resolve().parents[2]
#: the user guide's pages (the LabVIEW example is on the command line's page, cli.md)
README = "\n".join(p.read_text(encoding="utf-8")
                   for p in sorted((ROOT / "docs" / "guide").glob("*.md")))


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def _commands(block: str) -> list[list[str]]:
    """The ``wristshock ...`` commands of a shell block, continuation lines joined."""
    joined = block.replace("\\\n", " ")
    return [shlex.split(line)[1:] for line in joined.splitlines()
            if line.startswith("wristshock ")]


def test_the_labview_example_makes_a_recording_that_ident_accepts(tmp_path, capsys):
    from ident.identify import frfs_from_recording

    block = next(b for b in _blocks("sh") if "long_single_header_multi_ch.lvm -o" in b)
    commands = _commands(block)
    imports = [c for c in commands if c[:2] == ["recordings", "import"] and "-o" in c]
    assert len(imports) == 1 and ["ident", "hammer.mcap", "-o", "model.json"] in commands, commands
    args = [str(ROOT / a) if a.startswith("tests/data/") else a for a in imports[0]]
    out = tmp_path / "hammer.mcap"
    args[args.index("-o") + 1] = str(out)
    assert cli.main(args) == 0, capsys.readouterr().err
    rec = recordings.read(out)
    assert [e["point"] for _, e in rec.events("/events/point")] == ["G"]
    # what ident refused before ("no /events/point events"): the hits now have a point, and
    # the driving point G (the accelerometer m_1) has an accepted hit
    _, table, _, responses = frfs_from_recording(rec)
    accepted = table[table["accepted"]]
    assert set(accepted["point"]) == {"G"} and "G" in responses, table


def test_the_racket_toml_example_checks_as_printed(tmp_path, capsys, monkeypatch):
    toml = next(b for b in _blocks("toml") if "my_frame.toml" in b)
    printed = re.search(r"```\n(my_frame\.toml: racket .*?)```", README, flags=re.S).group(1)
    (tmp_path / "my_frame.toml").write_text(toml)
    monkeypatch.chdir(tmp_path)
    assert cli.main(["racket", "check", "my_frame.toml"]) == 0
    assert capsys.readouterr().out == printed


def test_the_events_file_example_reads_as_documented(tmp_path):
    (block,) = [b for b in _blocks("csv") if b.startswith("t_s,relative_speed_m_s")]
    path = tmp_path / "strokes_events.csv"
    path.write_text(block)
    events = read_events_file(path, "strokes", duration_s=10.0, t0_s=10.0)
    assert [e.t_s for e in events] == pytest.approx([2.8031, 3.4577, 4.1102])
    assert events[1].payload == {"relative_speed_m_s": 31.02, "impact_x_mm": 498.0,
                                 "impact_y_mm": 22.5, "label": "S02", "notes": "off the axis"}
    assert "notes" not in events[0].payload
