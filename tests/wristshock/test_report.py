"""The HTML report: blocks, renderer, sections, and the page in a real headless browser.

The unit tests build the report from small stand-in results made here (a modal model from
the paper's Tables 2 and 3 with beam-like shapes, invented hits, strokes and metrics), so they
do not depend on the pipeline. The verdicts themselves are tested in ``test_comparison.py``. The browser tests check the stand-in report and, when the demo
fixture has run, the demo's ``out/report.html``.

Browser: Chromium driven over the DevTools protocol on ``--remote-debugging-pipe`` (file
descriptors 3 and 4, NUL-separated JSON). Chosen over a TCP port with websocket-client because
it needs no free port, no extra dependency and no polling for the port to open, and the pipe
closes when the browser dies, so a crash shows as EOF rather than a hang; chosen over
``--dump-dom`` with console logging on stderr because that cannot say whether an image
decoded (``naturalWidth``) and its log format is not a stable interface.
"""

from __future__ import annotations

import base64
import dataclasses
import json
import os
import re
import select
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import predict
from ident import ModalModel
from wristshock import comparison
from wristshock import report as rp
from wristshock import report_sections as rs
from wristshock import results as res

CHROMIUM_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")


# ------------------------------------------------------------------------ stand-in results
def _stand_in_model(racket: str) -> ModalModel:
    """predict's uniform-beam stand-in with the paper's Tables 2 and 3, plus invented intervals."""
    model = predict.beam_model(predict.Racket.from_catalog(racket))
    modes = model.modes.assign(f_ci95_lo_hz=model.modes["f_hz"] - 1.0,
                               f_ci95_hi_hz=model.modes["f_hz"] + 1.0,
                               zeta_ci95_lo=model.modes["zeta"] * 0.9,
                               zeta_ci95_hi=model.modes["zeta"] * 1.1)
    return dataclasses.replace(model, modes=modes)


def _stand_in_result(racket: str, seed: int = 0) -> res.RacketResult:
    rng = np.random.default_rng(seed)
    model = _stand_in_model(racket)
    racket_spec = predict.Racket.from_catalog(racket)
    centre = racket_spec.face_centre_mm
    hits = pd.DataFrame({
        "hit": range(6), "point": ["G", "G", "P01", "P02", "P03", "P03"],
        "t_s": [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], "peak_force_n": [150, 160, 140, 900, 8, 150.0],
        "drop_reason": ["", None, "", "overload", "low_force", "double_hit"],
    })
    n = 12
    strokes = pd.DataFrame({
        "stroke": range(n), "t_s": np.arange(n) * 2.0 + 1.0,
        "x_mm": centre + rng.normal(0, 40, n), "y_mm": rng.normal(0, 20, n),
        "speed_m_s": rng.uniform(20, 32, n), "drop_reason": [""] * (n - 1) + ["clipped"],
    })
    strokes["wrist_pp_m_s2"] = 20 * strokes["speed_m_s"] * (1 + np.abs(strokes["x_mm"] - centre) / 100)
    strokes["grip_pp_m_s2"] = 8 * strokes["wrist_pp_m_s2"]
    strokes["wrist_pp_pred_m_s2"] = strokes["wrist_pp_m_s2"] * 1.05
    metrics = pd.concat([
        pd.DataFrame({"stroke": range(n - 1), "method": "kawazoe", "multipliers": variant,
                      "nrmse_wrist": rng.uniform(0.2, 0.6, n - 1) * scale,
                      "corr_wrist": rng.uniform(0.6, 0.95, n - 1),
                      "pp_err_wrist": rng.normal(0, 0.1, n - 1)})
        for variant, scale in (("default", 1.0), ("fitted", 0.7))], ignore_index=True)
    t_s = np.linspace(-0.002, 0.02, 400)
    f1, z1 = model.f_hz[0], model.zeta[0]

    def ringing(zeta: float, amp: float) -> np.ndarray:
        return np.where(t_s > 0, amp * np.exp(-2 * np.pi * f1 * zeta * t_s) * np.sin(2 * np.pi * f1 * t_s), 0.0)

    waves = res.StrokeWaves(
        label="stroke 3", t_s=t_s, grip_m_s2=ringing(2.5 * z1, 500) + rng.normal(0, 5, t_s.size),
        wrist_m_s2=ringing(7.5 * z1, 60) + rng.normal(0, 1, t_s.size),
        predicted={"kawazoe, fitted": (t_s, ringing(2.4 * z1, 480), ringing(7.0 * z1, 55)),
                   "convolution, fitted": (t_s, ringing(2.6 * z1, 510), ringing(7.7 * z1, 62))},
        speed_m_s=28.0, x_mm=centre + 10, y_mm=5.0)
    x_line = np.linspace(centre - 120, centre + 120, 9)
    profile = res.Profile(
        speed_m_s=30.0, x_mm=x_line,
        pp={"kawazoe, fitted": 80 + 2 * np.abs(x_line - centre),
            "convolution, fitted": 85 + 2 * np.abs(x_line - centre)})
    a_mm, b_mm = (v * 1e3 for v in racket_spec.face_semi_axes_m)
    gx, gy = np.meshgrid(np.linspace(centre - a_mm, centre + a_mm, 13), np.linspace(-b_mm, b_mm, 9),
                         indexing="ij")
    inside = racket_spec.on_face(gx, gy)
    gx, gy = gx[inside], gy[inside]
    offset = {"IS-10": 0.02, "TSL": 0.0, "EOS120A": -0.01}[racket]
    sweep = pd.DataFrame({
        "x_mm": gx, "y_mm": gy, "speed_m_s": 30.0,
        "cor": 0.45 + offset - 1e-5 * ((gx - centre) ** 2 + gy ** 2),
        "rebound_power": 0.4 + offset - 1e-5 * (gx - centre) ** 2,
        "wrist_pp_m_s2": 80 + 2 * np.abs(gx - centre) + {"IS-10": 40, "TSL": 0, "EOS120A": 15}[racket],
    })
    spots_obj = predict.SweetSpots(
        speed_m_s=30.0, feel_x_mm=centre, feel_y_mm=0.0, feel_wrist_pp_m_s2=80.0,
        feel_region_size=40.0, feel_region_unit="cm^2", node_x_mm=centre + 60, cop_x_mm=centre - 30,
        max_cor_x_mm=centre - 20, max_cor_y_mm=0.0, max_cor=0.47)
    fit = res.FitSummary.from_dict({
        "method": "kawazoe", "hand_held_multiplier": {"value": 2.6, "ci95": [2.3, 2.9]},
        "wrist_multiplier": {"value": 3.1, "ci95": [2.6, 3.7]},
        "ci95_method": "profile likelihood"})
    predictor = predict.Predictor(racket_spec, model, method="kawazoe",
                                  knobs=predict.Knobs(hand_multiplier=2.6, wrist_multiplier=3.1))
    return res.RacketResult(racket=racket, model=model, predictor=predictor,
                            hammer_path=Path(f"{racket}_hammer.mcap"),
                            strokes_path=Path(f"{racket}_strokes.mcap"), hits=hits, strokes=strokes,
                            fits={"kawazoe": fit}, metrics=metrics, waveforms=(waves,),
                            profile=profile, sweep=sweep, spots=spots_obj)


@pytest.fixture(scope="module")
def stand_in_results() -> list[res.RacketResult]:
    return [_stand_in_result(r, seed) for seed, r in enumerate(("IS-10", "TSL", "EOS120A"))]


@pytest.fixture(scope="module")
def stand_in_report(stand_in_results) -> rp.Report:
    return rs.build_report(stand_in_results, settings={"speed_m_s": 30.0, "arm": {"mass_kg": 1.0}},
                           inputs={"IS-10_hammer.mcap": {"bytes": 10, "sha256": "ab" * 32}},
                           command="wristshock report ...")


# ------------------------------------------------------------------------------ blocks
def test_blocks_validate_their_arguments():
    with pytest.raises(rp.ReportError, match="Heading level must be an int 1..4, got 7"):
        rp.Heading("x", level=7)
    with pytest.raises(rp.ReportError, match="Paragraph kind must be one of"):
        rp.Paragraph("x", kind="shout")
    with pytest.raises(rp.ReportError, match="Table frame must be a pandas DataFrame, got dict"):
        rp.Table({"a": [1]})
    with pytest.raises(rp.ReportError, match="PNG bytes"):
        rp.Figure(b"GIF89a", fmt="png")
    with pytest.raises(rp.ReportError, match="block 0 must be one of"):
        rp.Report("t", blocks=("text",))


def test_render_escapes_text_and_formats_numbers():
    frame = pd.DataFrame({"name": ["<b>x</b>"], "f_hz": [205.123456], "ci": [np.nan], "n": [3]})
    html = rp.render_html(rp.Report("A & B").add(
        rp.Heading("Modes <1>"), rp.Paragraph("a < b\n\nsecond", "verdict"),
        rp.Table(frame, significant=4), rp.Code("sha256 = <abc>")), generated="2026-01-01T00:00:00")
    assert "<title>A &amp; B</title>" in html
    assert "&lt;b&gt;x&lt;/b&gt;" in html and "<b>x</b>" not in html
    assert "Modes &lt;1&gt;" in html and 'href="#modes-1"' in html
    assert html.count('<p class="verdict">') == 2, html
    assert "<td class=num>205.1</td>" in html, re.findall(r"<td[^>]*>[^<]*</td>", html)
    assert "<td class=num></td>" in html, "a NaN must render as an empty cell"
    assert "sha256 = &lt;abc&gt;" in html
    assert "2026-01-01T00:00:00" in html


def test_figures_are_embedded_png_and_svg():
    from matplotlib.figure import Figure as MplFigure

    figs = []
    for fmt in ("png", "svg"):
        fig = MplFigure(figsize=(3, 2))
        fig.subplots().plot([0, 1], [1, 0])
        figs.append(rp.Figure.from_matplotlib(fig, f"a {fmt} figure", fmt=fmt))
    html = rp.render_html(rp.Report("F").add(figs))
    encoded = re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', html)
    assert len(encoded) == 1, len(encoded)
    assert base64.b64decode(encoded[0]) == figs[0].data
    assert "<svg" in html and "<?xml" not in html and "<!DOCTYPE svg" not in html
    assert "Figure 1. a png figure" in html and "Figure 2. a svg figure" in html


def test_rendered_page_references_nothing_outside():
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(3, 2))
    fig.subplots().plot([0, 1])
    html = rp.render_html(rp.Report("F").add(rp.Figure.from_matplotlib(fig, "f")))
    external = re.findall(r"""(?:src|href)\s*=\s*["'](?!data:|#)([^"']+)""", html)
    assert external == [], external
    assert "<script" not in html and "@import" not in html and "url(" not in html


def test_write_html_is_atomic_and_refuses_a_directory(tmp_path):
    path = rp.write_html(rp.Report("T").add(rp.Paragraph("x")), tmp_path / "sub" / "r.html")
    assert path.read_text(encoding="utf-8").startswith("<!DOCTYPE html>")
    assert [p.name for p in path.parent.iterdir()] == ["r.html"], list(path.parent.iterdir())
    with pytest.raises(rp.ReportError, match="is a directory"):
        rp.write_html(rp.Report("T"), tmp_path)


def test_report_is_immutable_add_returns_new():
    base = rp.Report("T")
    longer = base.add(rp.Paragraph("a"), [rp.Paragraph("b"), rp.Paragraph("c")])
    assert len(base.blocks) == 0 and len(longer.blocks) == 3, (len(base.blocks), len(longer.blocks))


# ------------------------------------------------------------------------------ sections
def test_validation_report_has_every_section(stand_in_report):
    html = rp.render_html(stand_in_report)
    headings = [b.text for b in stand_in_report.blocks if isinstance(b, rp.Heading)]
    for expected in ("Summary", "Recordings, hits and strokes", "Modal identification",
                     "The damping-multiplier fit", "Measured against predicted strokes",
                     "Prediction against measurement: metrics", "Wrist shock over the face",
                     "The rackets compared", "Provenance"):
        assert expected in headings, (expected, headings)
    for racket in ("IS-10", "TSL", "EOS120A"):
        for part in ("modal parameters", "damping multipliers", "measured and predicted strokes",
                     "wrist shock along the face", "face map and sweet spots"):
            assert f"{racket}: {part}" in headings, (racket, part)
    # rejected hits and strokes with their reasons
    for reason in ("overload", "low_force", "double_hit", "clipped"):
        assert f"<td>{reason}</td>" in html.replace("<wbr>", ""), reason
    assert "ab" * 32 in html  # checksum
    n_figures = len(stand_in_report.figures)
    # per racket: mode shapes, NRMSE, waveforms, Fig 4, Fig 5, two face maps; plus metrics over
    # the face and the rackets along the axis
    assert n_figures == 3 * 7 + 2, n_figures


def test_modal_table_shows_intervals_and_paper_values(stand_in_results):
    blocks = rs.modal_section(stand_in_results[0])
    table = next(b for b in blocks if isinstance(b, rp.Table)).frame
    for column in ("f_hz", "zeta", "f_ci95_lo_hz", "zeta_ci95_hi", "paper_f_hz", "paper_zeta"):
        assert column in table.columns, list(table.columns)
    np.testing.assert_allclose(table["paper_f_hz"], [205.0, 400.0, 493.0, 532.0])
    np.testing.assert_allclose(table["paper_zeta"], [0.014, 0.012, 0.003, 0.013])


def test_modal_section_warns_of_a_peak_no_mode_explains(stand_in_results):
    r = stand_in_results[0]
    assert not [b for b in rs.modal_section(r) if isinstance(b, rp.Paragraph)
                and b.kind == "warning"]
    advice = ("the FRFs have a peak at 581.0 Hz that no identified mode explains (...); look "
              "at the stabilization diagram there")
    model = dataclasses.replace(r.model, quality={"missing_mode_check": {
        "unexplained_peaks": [{"f_hz": 581.0}], "advice": advice}})
    warned = [b.text for b in rs.modal_section(dataclasses.replace(r, model=model))
              if isinstance(b, rp.Paragraph) and b.kind == "warning"]
    assert len(warned) == 1 and "581.0 Hz" in warned[0] and "diagram" in warned[0], warned


def test_rackets_section_states_the_verdicts_of_the_comparison(stand_in_results):
    # stand-ins: IS-10 has the highest COR and power everywhere and the most wrist shock
    blocks = rs.rackets_section(stand_in_results)
    verdicts = [b.text for b in blocks if isinstance(b, rp.Paragraph) and b.kind == "verdict"]
    expected = comparison.conclusion_statements(
        [comparison.RacketData.of(r) for r in stand_in_results])
    assert verdicts == expected, (verdicts, expected)
    text = " ".join(verdicts)
    assert "coefficient of restitution over the face: supported" in text, text
    assert "IS-10 ranks 3 of 3 on predicted wrist peak-to-peak" in text, text
    table = next(b for b in blocks if isinstance(b, rp.Table)).frame.set_index("racket")
    np.testing.assert_allclose(table.loc["IS-10", "cor_centre"], 0.47, rtol=1e-9)
    np.testing.assert_allclose(table.loc["TSL", "alpha_hh"], 2.6, rtol=1e-12)
    s = stand_in_results[1].strokes.iloc[:-1]  # the last stroke is rejected
    np.testing.assert_allclose(table.loc["TSL", "measured_wrist_pp_per_speed"],
                               np.median(s["wrist_pp_m_s2"] / s["speed_m_s"]), rtol=1e-12)


def test_racket_data_reads_the_primary_fitted_metrics(stand_in_results):
    r = stand_in_results[0]
    data = comparison.RacketData.of(r)
    fitted = r.metrics[(r.metrics["method"] == "kawazoe") & (r.metrics["multipliers"] == "fitted")]
    np.testing.assert_allclose(data.wrist_corr, np.median(fitted["corr_wrist"]), rtol=1e-12)
    np.testing.assert_allclose(data.face_centre_mm, r.racket_spec.face_centre_mm, rtol=1e-12)
    assert len(data.used_strokes) == len(r.strokes) - 1, (len(data.used_strokes), len(r.strokes))
    np.testing.assert_allclose([data.f1_hz, data.hand_held_multiplier],
                               [r.model.f_hz[0], 2.6], rtol=1e-12)


def test_fit_section_lists_each_estimate_with_its_interval(stand_in_results):
    blocks = rs.fit_section(stand_in_results[0])
    table = next(b for b in blocks if isinstance(b, rp.Table)).frame
    assert list(table["parameter"]) == ["hand_held_multiplier", "wrist_multiplier"], table
    np.testing.assert_allclose(table[["value", "ci95_lo", "ci95_hi"]].to_numpy(float),
                               [[2.6, 2.3, 2.9], [3.1, 2.6, 3.7]], rtol=1e-12)
    zeta = next(b for b in blocks if isinstance(b, rp.Table) and "zeta_hand_held" in b.frame).frame
    np.testing.assert_allclose(zeta["zeta_hand_held"], 2.6 * stand_in_results[0].model.zeta,
                               rtol=1e-12)
    summary = rs.summary_section(stand_in_results)[2].frame
    assert list(summary["hand multiplier [95 % CI]"]) == ["2.6 [2.3, 2.9]"] * 3, summary


# ------------------------------------------------------------------------------ browser
def _chromium() -> str | None:
    for candidate in CHROMIUM_CANDIDATES:
        if os.access(candidate, os.X_OK):
            return candidate
    return shutil.which("chromium")


class PipeBrowser:
    """A minimal Chrome DevTools protocol client over --remote-debugging-pipe."""

    FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--disable-extensions", "--remote-debugging-pipe")

    def __init__(self, executable: str, user_data_dir: str):
        to_browser_r, self._to_browser = os.pipe()
        self._from_browser, from_browser_w = os.pipe()

        def child_fds() -> None:  # the browser reads commands on fd 3 and answers on fd 4
            a, b = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.process = subprocess.Popen(
            [executable, *self.FLAGS, f"--user-data-dir={user_data_dir}", "about:blank"],
            # preexec_fn only makes two dup/dup2 system calls (no locks, no allocation that a
            # thread could hold): the one way to put the pipe ends at fds 3 and 4.
            preexec_fn=child_fds, close_fds=False, stdin=subprocess.DEVNULL,  # noqa: PLW1509
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self._buffer = b""
        self._next_id = 0
        self.events: list[dict] = []

    def _read(self, deadline: float) -> dict:
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no answer from the browser within the time limit")
            ready, _, _ = select.select([self._from_browser], [], [], left)
            if ready:
                chunk = os.read(self._from_browser, 1 << 20)
                if not chunk:
                    raise EOFError("the browser closed the DevTools pipe")
                self._buffer += chunk
        message, self._buffer = self._buffer.split(b"\0", 1)
        return json.loads(message)

    def send(self, method: str, params: dict | None = None, session: str | None = None,
             timeout_s: float = 30.0) -> dict:
        self._next_id += 1
        message = {"id": self._next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self._to_browser, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout_s
        while True:
            answer = self._read(deadline)
            if answer.get("id") == self._next_id:
                if "error" in answer:
                    raise RuntimeError(f"{method}: {answer['error']}")
                return answer.get("result", {})
            self.events.append(answer)

    def wait_for(self, method: str, timeout_s: float = 60.0) -> dict:
        for event in self.events:
            if event.get("method") == method:
                return event
        deadline = time.monotonic() + timeout_s
        while True:
            event = self._read(deadline)
            self.events.append(event)
            if event.get("method") == method:
                return event

    def close(self) -> None:
        try:
            self.send("Browser.close", timeout_s=5)
        except (EOFError, TimeoutError, RuntimeError, BrokenPipeError):
            pass
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait(timeout=10)
        os.close(self._to_browser)
        os.close(self._from_browser)


def load_in_browser(executable: str, page: Path) -> dict:
    """Open ``page`` in headless Chromium; return images, console errors and requests."""
    with tempfile.TemporaryDirectory(prefix="wristshock-chromium-") as profile:
        browser = PipeBrowser(executable, profile)
        try:
            target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
            session = browser.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
            for domain in ("Page", "Runtime", "Log", "Network"):
                browser.send(f"{domain}.enable", session=session)
            browser.send("Page.navigate", {"url": page.resolve().as_uri()}, session=session)
            browser.wait_for("Page.loadEventFired")
            result = browser.send("Runtime.evaluate", {
                "expression": ("JSON.stringify({images: Array.from(document.images).map(i => "
                               "({src: i.src.slice(0, 40), complete: i.complete, naturalWidth: i.naturalWidth})),"
                               " svgs: document.querySelectorAll('figure svg').length,"
                               " figures: document.querySelectorAll('figure').length,"
                               " title: document.title})"),
                "returnByValue": True}, session=session)
            # let late console messages (CSP reports, failed loads) arrive
            time.sleep(0.5)
            browser.send("Runtime.evaluate", {"expression": "1"}, session=session)
        finally:
            browser.close()
    page_state = json.loads(result["result"]["value"])
    errors = []
    for event in browser.events:
        method, params = event.get("method"), event.get("params", {})
        if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
            errors.append(" ".join(str(a.get("value", a.get("description"))) for a in params.get("args", [])))
        elif method == "Runtime.exceptionThrown":
            errors.append(params.get("exceptionDetails", {}).get("text", "exception"))
        elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
            errors.append(params["entry"].get("text", ""))
        elif method == "Network.loadingFailed":
            errors.append(f"loading failed: {params.get('errorText')}")
    requests = [e["params"]["request"]["url"][:60] for e in browser.events
                if e.get("method") == "Network.requestWillBeSent"]
    return {**page_state, "errors": errors, "requests": requests}


def _assert_page_is_clean(state: dict, page: Path) -> None:
    assert state["errors"] == [], f"console errors in {page}: {state['errors']}"
    broken = [i for i in state["images"] if not i["complete"] or i["naturalWidth"] <= 0]
    assert broken == [], f"images that did not load in {page}: {broken}"
    outside = [u for u in state["requests"] if not u.startswith(("file:", "data:"))]
    assert outside == [], f"{page} fetched from elsewhere: {outside}"


@pytest.fixture(scope="module")
def chromium() -> str:
    executable = _chromium()
    if executable is None:
        pytest.skip("no Chromium on this machine (looked for /usr/bin/chromium and 'chromium' on "
                    "PATH); .ci/install-chromium installs Debian's package")
    return executable


@pytest.mark.browser
def test_browser_renders_stand_in_report(chromium, stand_in_report, tmp_path):
    page = rp.write_html(stand_in_report, tmp_path / "report.html")
    state = load_in_browser(chromium, page)
    _assert_page_is_clean(state, page)
    assert len(state["images"]) == len(stand_in_report.figures), state["images"]
    assert state["title"] == "wristshock validation report", state["title"]


@pytest.mark.browser
def test_browser_check_can_fail(chromium, tmp_path):
    """The check sees a broken image, a console error and an outside request."""
    page = tmp_path / "bad.html"
    page.write_text('<!DOCTYPE html><html><body><img src="data:image/png;base64,AAAA">'
                    '<img src="http://127.0.0.1:9/x.png"><script>console.error("boom")</script>'
                    "</body></html>", encoding="utf-8")
    state = load_in_browser(chromium, page)
    assert [i["naturalWidth"] for i in state["images"]] == [0, 0], state["images"]
    assert any("boom" in e for e in state["errors"]), state["errors"]
    assert any(u.startswith("http://127.0.0.1:9") for u in state["requests"]), state["requests"]


@pytest.mark.browser
@pytest.mark.slow
def test_browser_renders_demo_report(chromium, demo_outputs):
    page = demo_outputs / "report.html"
    state = load_in_browser(chromium, page)
    _assert_page_is_clean(state, page)
    assert boxes_that_overflow(chromium, page) == []
    _assert_reads_at_a_glance(chromium, page)
    assert len(state["images"]) + state["svgs"] >= 10, state
    assert state["figures"] == len(state["images"]) + state["svgs"], state


def test_no_stray_nan_text_in_report(stand_in_report):
    html = rp.render_html(stand_in_report)
    text = re.sub(r"<svg.*?</svg>|data:image/png;base64,[A-Za-z0-9+/=]+", "", html, flags=re.DOTALL)
    assert ">nan<" not in text.lower(), "NaN shown as text"


def test_metrics_statements_quote_the_medians(stand_in_results):
    r = stand_in_results[0]
    m = r.metrics[(r.metrics["method"] == "kawazoe") & (r.metrics["multipliers"] == "fitted")]
    text = comparison.prediction_statements(r)
    expected = f"wrist: median NRMSE {np.median(m['nrmse_wrist']):.3g}, correlation {np.median(m['corr_wrist']):.3g}"
    assert expected in text, (expected, text)
    # a prediction uncorrelated with the measurement is called so
    flat = dataclasses.replace(r, metrics=r.metrics.assign(corr_wrist=0.03))
    assert "the predicted waveform does not follow the measurement" in comparison.prediction_statements(flat)


def test_report_refuses_an_unknown_racket_before_any_work(tmp_path, capsys):
    from wristshock.cli import main

    samples = Path(__file__).resolve().parents[2] / "recordings" / "samples"
    code = main(["report", "--hammer", str(samples / "IS-10_hammer.mcap"), "--strokes",
                 str(samples / "IS-10_strokes.mcap"), "--racket", "NOPE",
                 "-o", str(tmp_path / "r.html")])
    assert code == 2
    assert "--racket 'NOPE' is not in the catalogue" in capsys.readouterr().err
    assert not (tmp_path / "r.html").exists()


# ------------------------------------------------------------------ the report, for a reader
def _wide_model_result(stand_in_results) -> res.RacketResult:
    """IS-10's stand-in with the columns ident writes (spreads, orders, selection, two mpc
    rows) and narrow intervals, like the demo's: 205.002 [204.999, 205.004]."""
    r = stand_in_results[0]
    m = r.model.modes
    f = m["f_hz"].to_numpy(float) + 0.0021
    modes = m.assign(f_hz=f, f_ci95_lo_hz=f - 0.003, f_ci95_hi_hz=f + 0.002,
                     zeta_ci95_lo=m["zeta"] * 0.9993, zeta_ci95_hi=m["zeta"] * 1.0008,
                     f_spread_hz=0.0025, zeta_spread=1.3e-5, n_stable_orders=21,
                     selection="stable", mpc_G=0.9999, mpc_T=0.9995)
    return dataclasses.replace(r, model=dataclasses.replace(r.model, modes=modes))


def _cells(html_text: str, row: int) -> list[str]:
    body = html_text.split("<tbody>", 1)[1]
    tr = re.findall(r"<tr>(.*?)</tr>", body)[row]
    return re.findall(r"<td[^>]*>(.*?)</td>", tr)


def test_intervals_have_the_digits_that_tell_them_from_the_estimate(stand_in_results):
    r = _wide_model_result(stand_in_results)
    table = next(b for b in rs.modal_section(r) if isinstance(b, rp.Table))
    html_text = rp.render_html(rp.Report("t").add(table))
    head = re.findall(r"<th(?: [^>]*)?>(.*?)</th>", html_text)
    cells = dict(zip(head, _cells(html_text, 0)))
    words = rp.column_words
    f, lo, hi = (cells[words(c)] for c in ("f_hz", "f_ci95_lo_hz", "f_ci95_hi_hz"))
    assert len({f, lo, hi}) == 3, (f, lo, hi)
    assert (lo, f, hi) == ("204.999", "205.002", "205.004"), (lo, f, hi)
    z, zlo, zhi = (cells[words(c)] for c in ("zeta", "zeta_ci95_lo", "zeta_ci95_hi"))
    assert len({z, zlo, zhi}) == 3, (z, zlo, zhi)
    # the paper's values sit beside the identified ones, the selection's figures elsewhere
    columns = list(table.frame.columns)
    assert columns.index("paper_f_hz") < columns.index("mpc_G"), columns
    assert "f_spread_hz" not in columns and "selection" not in columns, columns


def test_ci_text_separates_estimate_and_bounds():
    from predict.validation.result import Estimate

    estimate = Estimate(2.6034, (2.6012, 2.6051), True)
    assert rs._ci_text(estimate) == "2.603 [2.601, 2.605]", rs._ci_text(estimate)


@pytest.mark.parametrize("values, expected", [
    ((205.0021, 204.999, 205.004), 6), ((0.014006, 0.013992, 0.014019), 4),
    ((2.6, 2.3, 2.9), 3), ((1.0, np.nan, 1.0), 3)])
def test_separating_digits(values, expected):
    assert rp.separating_digits(*values) == expected, values


def test_headers_are_words_with_units_and_cells_break_only_between_words():
    table = rp.Table(pd.DataFrame({"f_ci95_lo_hz": [1.0], "wrist_pp_m_s2_face_mean": [2.0],
                                   "drop_reason": ["low_force,not_decayed"],
                                   "note": ["IS-10 at peak-to-peak --kind"]}))
    html_text = rp.render_html(rp.Report("t").add(table, rp.Code("sha256: " + "cd" * 32)))
    head = re.findall(r"<th(?: [^>]*)?>(.*?)</th>", html_text)
    assert head == ["f 95 % low (Hz)", "wrist peak-to-peak mean over the face (m/s²)",
                    "drop reason", "note"], head
    assert "<td>low_<wbr>force,<wbr>not_<wbr>decayed</td>" in html_text, html_text
    # a racket's name and an option stay whole; a word's hyphens may break
    assert ('<td><span class="nw">IS-10</span> at peak-to-peak <span class="nw">--kind</span>'
            "</td>") in html_text, html_text
    css = html_text.split("<style>", 1)[1].split("</style>", 1)[0]
    assert "overflow-wrap:anywhere}" not in css.split("pre{", 1)[0], css  # cells: no
    assert "td.num,.nw{white-space:nowrap}" in css, css
    assert "white-space:pre-wrap;overflow-wrap:anywhere" in css, css  # checksums in <pre>


@pytest.mark.parametrize("name, words", [
    ("f1_hz", "f1 (Hz)"), ("zeta1", "\u03b61"), ("pulse_width_s", "pulse width (s)"),
    ("paper_zeta", "Kawazoe's \u03b6"), ("speed_m_s", "speed (m/s)"),
    ("hits (rejected)", "hits (rejected)"), ("racket", "racket")])
def test_column_words(name, words):
    assert rp.column_words(name) == words, rp.column_words(name)


def evaluate_at_width(executable: str, page: Path, expression: str, width_px: int = 1280,
                      height_px: int = 800):
    """The JSON value of the JavaScript ``expression`` (it returns ``JSON.stringify(...)``) on
    ``page`` loaded in headless Chromium with a window ``width_px`` x ``height_px``."""
    with tempfile.TemporaryDirectory(prefix="wristshock-chromium-") as profile:
        browser = PipeBrowser(executable, profile)
        try:
            target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
            session = browser.send("Target.attachToTarget", {"targetId": target,
                                                             "flatten": True})["sessionId"]
            browser.send("Page.enable", session=session)
            browser.send("Emulation.setDeviceMetricsOverride", {
                "width": width_px, "height": height_px, "deviceScaleFactor": 1,
                "mobile": False}, session=session)
            browser.send("Page.navigate", {"url": page.resolve().as_uri()}, session=session)
            browser.wait_for("Page.loadEventFired")
            result = browser.send("Runtime.evaluate", {"expression": expression,
                                                       "returnByValue": True},
                                  session=session, timeout_s=120)
        finally:
            browser.close()
    return json.loads(result["result"]["value"])


def boxes_that_overflow(executable: str, page: Path, width_px: int = 1280) -> list[dict]:
    """Every table wrapper and preformatted block of ``page`` whose content is wider than its
    box (it would have to scroll), at a window ``width_px`` wide."""
    return evaluate_at_width(executable, page, (
        "JSON.stringify(Array.from(document.querySelectorAll('.tablewrap, pre'))"
        ".filter(e => e.scrollWidth > e.clientWidth + 1)"
        ".map(e => ({tag: e.tagName, scroll: e.scrollWidth, client: e.clientWidth,"
        " text: e.textContent.slice(0, 60)})))"), width_px)


#: every table cell's text, character by character: where a new line starts, the characters
#: either side must be a break between words (a space, or after an underscore, a comma, a
#: slash, or a hyphen between letters), never inside a word or a number
_BROKEN_WORDS_JS = r"""JSON.stringify((() => {
  const bad = [];
  for (const cell of document.querySelectorAll('td, th')) {
    const chars = [];  // every character, with its line's top (null: not drawn, as a space
    const walker = document.createTreeWalker(cell, NodeFilter.SHOW_TEXT);  // at a line end)
    for (let n = walker.nextNode(); n; n = walker.nextNode()) {
      for (let i = 0; i < n.length; i++) {
        const r = document.createRange(); r.setStart(n, i); r.setEnd(n, i + 1);
        const rects = r.getClientRects();
        chars.push([n.data[i], rects.length ? rects[0].top : null]);
      }
    }
    let lastTop = null;
    for (let i = 0; i < chars.length; i++) {
      const top = chars[i][1];
      if (top === null) continue;
      if (lastTop !== null && top > lastTop + 2) {
        const before = i > 0 ? chars[i - 1][0] : '', after = chars[i][0];
        const ok = /\s/.test(before) || /\s/.test(after) || '_,/'.includes(before) ||
          (before === '-' && i > 1 && /[A-Za-z]/.test(chars[i - 2][0]) && /[A-Za-z]/.test(after));
        if (!ok) bad.push(cell.textContent.slice(0, 50) + ' | between ' + before + ' and ' + after);
      }
      lastTop = top;
    }
  }
  return bad;
})())"""

#: where the verdict at a glance ends on the page (px from the top), and the first screen
_GLANCE_JS = r"""JSON.stringify((() => {
  const h = document.getElementById('at-a-glance');
  if (!h) return {found: false};
  let e = h.nextElementSibling;
  while (e && !e.classList.contains('tablewrap')) e = e.nextElementSibling;
  return {found: true, heading_top: h.getBoundingClientRect().top,
          table_bottom: e ? e.getBoundingClientRect().bottom : null,
          screen: window.innerHeight};
})())"""


def _assert_reads_at_a_glance(executable: str, page: Path) -> None:
    broken = evaluate_at_width(executable, page, _BROKEN_WORDS_JS)
    assert broken == [], f"{page}: table cells broken inside a word at 1280 px: {broken[:10]}"
    glance = evaluate_at_width(executable, page, _GLANCE_JS)
    assert glance["found"] and glance["table_bottom"] is not None, glance
    assert glance["table_bottom"] <= glance["screen"], (
        f"{page}: the verdict at a glance ends at {glance['table_bottom']:.0f} px, below the "
        f"first screen ({glance['screen']} px at 1280 px wide)")


@pytest.mark.browser
def test_browser_wide_tables_and_checksums_fit_their_boxes(chromium, stand_in_results, tmp_path):
    results = [_wide_model_result(stand_in_results), *stand_in_results[1:]]
    report = rs.build_report(results, settings={"speed_m_s": 30.0},
                             inputs={"IS-10_hammer.mcap": {"bytes": 10, "sha256": "ab" * 32}},
                             command="wristshock report ...")
    page = rp.write_html(report, tmp_path / "report.html")
    overflowing = boxes_that_overflow(chromium, page)
    assert overflowing == [], overflowing
    _assert_reads_at_a_glance(chromium, page)


@pytest.mark.browser
def test_browser_word_check_can_fail(chromium, tmp_path):
    """The check sees a word broken by overflow-wrap in a narrow cell, and a verdict below
    the first screen."""
    page = tmp_path / "broken.html"
    page.write_text('<!DOCTYPE html><html><body><div style="height:900px"></div>'
                    '<h2 id="at-a-glance">At a glance</h2><div class="tablewrap"><table><tr>'
                    '<td style="max-width:3em;overflow-wrap:anywhere">convolution</td></tr>'
                    "</table></div></body></html>", encoding="utf-8")
    broken = evaluate_at_width(chromium, page, _BROKEN_WORDS_JS)
    assert broken and "convolution" in broken[0], broken
    glance = evaluate_at_width(chromium, page, _GLANCE_JS)
    assert glance["table_bottom"] > glance["screen"], glance


def test_mac_caption_flags_off_diagonal_values_above_one_half():
    from wristshock import figures

    model = _stand_in_model("IS-10")
    distinct = figures.mac_caption(model, "IS-10")
    assert "No off-diagonal value exceeds 0.5" in distinct, distinct
    # mode 3 (493 Hz) given mode 1's shape (205 Hz) plus some of its own: a MAC above 0.5
    c = model.modal_constants.copy()
    g = c["response"] == "G"
    own = c.loc[g & (c["mode"] == 2), "A_per_kg"].to_numpy()
    other = c.loc[g & (c["mode"] == 0), "A_per_kg"].to_numpy()
    c.loc[g & (c["mode"] == 2), "A_per_kg"] = other + 0.6 * own * np.abs(other).max() / np.abs(own).max()
    mixed = dataclasses.replace(model, modal_constants=c)
    shapes = np.nan_to_num(mixed.constants("G").to_numpy(float).T)  # unmeasured: 0
    mac = np.abs(shapes[2] @ shapes[0]) ** 2 / ((shapes[2] @ shapes[2]) * (shapes[0] @ shapes[0]))
    caption = figures.mac_caption(mixed, "IS-10")
    expected = f"Off-diagonal values above 0.5: {mac:.2f} between 205 and 493 Hz."
    assert mac > 0.5 and expected in caption, (mac, caption)
    assert "do not tell the two modes apart" in caption, caption
