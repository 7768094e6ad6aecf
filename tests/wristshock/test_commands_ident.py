"""`wristshock ident` on the command line: what it says about the numbers it gives."""

from __future__ import annotations

from pathlib import Path

import pytest

from wristshock.cli import main

UFF = Path(__file__).parent.parent / "data" / "ident" / "pyuff_frf.uff"


# the command prints its warnings as lines on stderr (cli.main); let them reach it
@pytest.mark.filterwarnings("default::UserWarning")
def test_a_capped_max_order_is_said_with_the_cap_and_why(tmp_path, capsys):
    # 100-300 Hz: the fit band (20 % wider) holds 277 lines of pyuff's 1 Hz file -> at most 137
    status = main(["ident", str(UFF), "-o", str(tmp_path / "m.json"), "--band", "100", "300",
                   "--max-order", "100000", "--no-progress"])
    captured = capsys.readouterr()
    assert status == 0, captured.err
    assert ("note: --max-order 100000 was capped at 137: the fitted band 83.3333-360 Hz holds "
            "277 frequency lines") in captured.out, captured.out
    assert "max_order 100000 is too high for the 277 lines" in captured.err, captured.err


@pytest.mark.filterwarnings("default::UserWarning")
def test_an_order_within_the_lines_is_not_flagged(tmp_path, capsys):
    assert main(["ident", str(UFF), "-o", str(tmp_path / "m.json"), "--band", "100", "300",
                 "--max-order", "24", "--no-progress"]) == 0
    assert "capped" not in capsys.readouterr().out
