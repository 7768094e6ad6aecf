"""A self-contained HTML report: a list of typed blocks rendered by one renderer.

The shape follows MNE-Python's ``mne.report``: a report is an ordered list of blocks
(``Heading``, ``Paragraph``, ``Table``, ``Figure``, ``Code``); one function,
:func:`render_html`, turns the list into one HTML page, and :func:`write_html` writes it
atomically. The page needs nothing from elsewhere: the style sheet is inline, figures are
embedded as base64 PNG (``data:`` URLs) or as inline SVG, there is no script and no web font,
so a lab can publish the one file, mail it, or open it offline years later.

Why by hand: the HTML renderers of the allowed libraries either fetch assets (MNE's report
pulls Bootstrap from a CDN unless told otherwise, and MNE is not a dependency) or render only
one kind of block (``DataFrame.to_html``); the renderer here is a few string templates around
``html.escape`` and ``DataFrame.to_html``.

Examples
--------
>>> import pandas as pd
>>> from wristshock import report
>>> r = report.Report("Validation").add(
...     report.Heading("Modes"), report.Table(pd.DataFrame({"f_hz": [205.0]}), caption="modes"))
>>> html = report.render_html(r)
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import io
import math
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from wristshock import __version__


class ReportError(ValueError):
    """A block or a report that cannot be rendered (bad argument, empty figure, ...)."""


def _slug(text: str) -> str:
    slug = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
    return slug or "section"


# --------------------------------------------------------------------------------- blocks
@dataclass(frozen=True)
class Heading:
    """A section heading; ``level`` 1 to 4 (``<h1>`` is the report's title, so 2 is usual).

    Headings of level 2 and 3 make the table of contents.
    """

    text: str
    level: int = 2
    anchor: str | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.level, int) or not 1 <= self.level <= 4:
            raise ReportError(f"Heading level must be an int 1..4, got {self.level!r}")
        if not str(self.text).strip():
            raise ReportError("Heading text must not be empty")


@dataclass(frozen=True)
class Paragraph:
    """Plain text (escaped; blank lines start new paragraphs).

    ``kind`` styles it: ``"text"``, ``"note"`` (a shaded box), ``"verdict"`` (a conclusion
    drawn from the data, a highlighted box) or ``"warning"``.
    """

    text: str
    kind: str = "text"

    def __post_init__(self) -> None:
        if self.kind not in ("text", "note", "verdict", "warning"):
            raise ReportError(
                f"Paragraph kind must be one of text, note, verdict, warning; got {self.kind!r}"
            )


@dataclass(frozen=True)
class Table:
    """A table from a DataFrame, rendered with ``DataFrame.to_html``.

    Floats are shown with ``significant`` significant digits (NaN as an empty cell, so a
    missing interval reads as missing, not as zero), or with ``digits[column]`` in the
    columns it names (an estimate and its interval need as many as tell them apart:
    :func:`separating_digits`). ``index`` shows the DataFrame's index.
    """

    frame: pd.DataFrame
    caption: str = ""
    significant: int = 4
    index: bool = False
    digits: Mapping[str, int] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.frame, pd.DataFrame):
            raise ReportError(f"Table frame must be a pandas DataFrame, got {type(self.frame).__name__}")
        if not isinstance(self.significant, int) or not 1 <= self.significant <= 15:
            raise ReportError(f"Table significant must be an int 1..15, got {self.significant!r}")
        for column, n in (self.digits or {}).items():
            if column not in self.frame.columns:
                raise ReportError(f"Table digits names column {column!r}, which the frame "
                                  f"lacks (columns {list(self.frame.columns)})")
            if not isinstance(n, (int, np.integer)) or not 1 <= n <= 15:
                raise ReportError(f"Table digits[{column!r}] must be an int 1..15, got {n!r}")


@dataclass(frozen=True)
class Figure:
    """An embedded image: PNG bytes (as a ``data:`` URL) or SVG text (inline).

    Build it with :meth:`from_matplotlib`, which renders the figure at once, so the caller
    may close the matplotlib figure afterwards.
    """

    data: bytes | str
    fmt: str = "png"
    caption: str = ""
    alt: str = ""

    def __post_init__(self) -> None:
        if self.fmt not in ("png", "svg"):
            raise ReportError(f"Figure fmt must be 'png' or 'svg', got {self.fmt!r}")
        if self.fmt == "png":
            if not isinstance(self.data, bytes) or not self.data.startswith(b"\x89PNG\r\n\x1a\n"):
                raise ReportError("Figure data for fmt='png' must be PNG bytes (signature \\x89PNG)")
        else:
            if not isinstance(self.data, str) or "<svg" not in self.data:
                raise ReportError("Figure data for fmt='svg' must be SVG text containing '<svg'")

    @classmethod
    def from_matplotlib(cls, fig: Any, caption: str = "", *, alt: str = "", fmt: str = "png",
                        dpi: float = 96.0, close: bool = True) -> Figure:
        """Render a matplotlib Figure now (PNG at ``dpi``, or SVG) and close it unless told not.

        Parameters
        ----------
        fig : matplotlib.figure.Figure
            The figure; rendered with a tight bounding box unless its layout is constrained.
        caption : str, optional
            The caption under it.
        alt : str, optional
            The image's alternative text; empty: the caption.
        fmt : str, optional
            ``"png"`` (the default) or ``"svg"``.
        dpi : float, optional
            Dots per inch of the PNG (default 96).
        close : bool, optional
            Close a pyplot-managed figure after rendering (default True); a figure made
            without pyplot needs no closing.

        Returns
        -------
        Figure
            The PNG bytes, or the SVG text without its XML prolog; no date or software tag
            in either, so that the same figure gives the same bytes.

        Raises
        ------
        ReportError
            ``fig`` is not a matplotlib figure, or ``fmt`` is neither format.
        """
        if not hasattr(fig, "savefig"):
            raise ReportError(f"from_matplotlib needs a matplotlib Figure, got {type(fig).__name__}")
        if fmt not in ("png", "svg"):
            raise ReportError(f"Figure fmt must be 'png' or 'svg', got {fmt!r}")
        buffer = io.BytesIO()
        # metadata None-values keep the files reproducible (no creation date, no software tag).
        metadata = {"Software": None} if fmt == "png" else {"Date": None, "Creator": None}
        # A constrained layout already fits everything in; other figures (legends outside the
        # axes) need the tight bounding box, which costs a second draw.
        engine = fig.get_layout_engine() if hasattr(fig, "get_layout_engine") else None
        tight = {} if type(engine).__name__ == "ConstrainedLayoutEngine" else {"bbox_inches": "tight"}
        fig.savefig(buffer, format=fmt, dpi=dpi, metadata=metadata, **tight)
        if close and getattr(fig.canvas, "manager", None) is not None:
            # Only pyplot-managed figures need closing; a bare matplotlib.figure.Figure is
            # freed with its last reference.
            import matplotlib.pyplot as plt

            plt.close(fig)
        data = buffer.getvalue()
        if fmt == "svg":
            text = data.decode("utf-8")
            # An inline SVG must not carry the XML prolog or DOCTYPE.
            text = text[text.index("<svg"):]
            return cls(text, fmt="svg", caption=caption, alt=alt or caption)
        return cls(data, fmt="png", caption=caption, alt=alt or caption)


@dataclass(frozen=True)
class Code:
    """Preformatted text: a command line, parameters, checksums."""

    text: str
    caption: str = ""


@dataclass(frozen=True)
class Contents:
    """Where the table of contents goes (after the blocks a reader must see first, such as
    the verdict at a glance); without one, it follows the title."""


Block = Heading | Paragraph | Table | Figure | Code | Contents
_BLOCK_TYPES = (Heading, Paragraph, Table, Figure, Code, Contents)


@dataclass(frozen=True)
class Report:
    """An ordered, immutable list of blocks; :meth:`add` returns a new report."""

    title: str
    blocks: tuple = ()
    subtitle: str = ""

    def __post_init__(self) -> None:
        for i, block in enumerate(self.blocks):
            if not isinstance(block, _BLOCK_TYPES):
                raise ReportError(
                    f"report block {i} must be one of Heading, Paragraph, Table, Figure, Code, "
                    "Contents; "
                    f"got {type(block).__name__}"
                )

    def add(self, *blocks: Block | Iterable[Block]) -> Report:
        """A new report with ``blocks`` (or lists of blocks) appended.

        Parameters
        ----------
        *blocks : Block or iterable of Block
            Blocks, or iterables of them (a section's list), in order.

        Returns
        -------
        Report
            This report's title and subtitle with the blocks after its own; this report is
            unchanged.

        Raises
        ------
        ReportError
            An iterable holds something that is not a block.
        """
        flat: list = []
        for block in blocks:
            if isinstance(block, _BLOCK_TYPES):
                flat.append(block)
            else:
                flat.extend(block)
        return Report(self.title, self.blocks + tuple(flat), self.subtitle)

    @property
    def figures(self) -> list[Figure]:
        return [b for b in self.blocks if isinstance(b, Figure)]


# ------------------------------------------------------------------------------ rendering
_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;
margin:0;color:#1d232a;background:#fff;line-height:1.45}
main{max-width:1100px;margin:0 auto;padding:1.5rem 2rem 4rem}
h1{font-size:1.9rem;margin:.2rem 0}h2{border-bottom:2px solid #d0d7de;padding-bottom:.2rem;
margin-top:2.4rem}h3{margin-top:1.8rem}h4{margin-top:1.2rem}
.subtitle{color:#57606a;margin:0 0 1rem}
nav.toc{background:#f6f8fa;border:1px solid #d0d7de;border-radius:6px;padding:.6rem 1.2rem;
margin:1rem 0}nav.toc ul{margin:.2rem 0;padding-left:1.2rem}nav.toc .l3{font-size:.92em}
table{border-collapse:collapse;margin:.5rem 0 .2rem;font-size:.86rem;font-variant-numeric:
tabular-nums}th,td{border:1px solid #d0d7de;padding:.2rem .5rem;text-align:left}
th{background:#f6f8fa}.num{text-align:right}
.tablewrap{overflow-x:auto;max-width:100%}td{max-width:30rem;min-width:2.5rem}
td.num,.nw{white-space:nowrap}
figure{margin:1rem 0}figure img,figure svg{max-width:100%;height:auto}
figcaption,.caption{color:#57606a;font-size:.88rem;margin-top:.2rem}
pre{background:#f6f8fa;border:1px solid #d0d7de;border-radius:6px;padding:.6rem;
overflow-x:auto;font-size:.82rem;white-space:pre-wrap;overflow-wrap:anywhere}
.note{background:#f6f8fa;border-left:4px solid #8c959f;padding:.4rem .8rem}
.verdict{background:#ddf4ff;border-left:4px solid #0969da;padding:.4rem .8rem;font-weight:500}
.warning{background:#fff8c5;border-left:4px solid #bf8700;padding:.4rem .8rem}
footer{color:#57606a;font-size:.8rem;margin-top:3rem;border-top:1px solid #d0d7de;
padding-top:.5rem}
"""


def separating_digits(estimate, *bounds, minimum: int = 3, maximum: int = 12) -> int:
    """The fewest significant digits (at least ``minimum``) that show every estimate apart
    from each of its bounds, row by row (``205.002 [204.999, 205.004]``, not ``205 [205,
    205]``): an interval printed equal to its estimate claims a precision it does not have.

    ``estimate`` and each of ``bounds`` are numbers or arrays of one shape; pairs that are
    equal in value, or not finite, need no digits. At most ``maximum``.

    Parameters
    ----------
    estimate : float or array_like
        The estimates.
    *bounds : float or array_like
        Their bounds (the interval's low and high ends), each broadcast to ``estimate``.
    minimum, maximum : int, optional
        The fewest and the most digits (default 3 and 12).

    Returns
    -------
    int
        The digits for a ``Table``'s ``digits`` or a ``%g`` format.

    Examples
    --------
    >>> from wristshock.report import separating_digits
    >>> separating_digits(205.002, 204.999, 205.004)
    6
    """
    est = np.atleast_1d(np.asarray(estimate, float))
    pairs = [(e, b) for bound in bounds
             for e, b in zip(est, np.broadcast_to(np.asarray(bound, float), est.shape))
             if np.isfinite(e) and np.isfinite(b) and e != b]
    for n in range(minimum, maximum + 1):
        if all(f"{e:.{n}g}" != f"{b:.{n}g}" for e, b in pairs):
            return n
    return maximum


def format_number(value: Any, digits: int = 3) -> str:
    """A number for running text: ``digits`` significant digits, ``1054`` rather than
    ``1.05e+03``, ``n/a`` when not finite; anything that is not a number as ``str``.

    Parameters
    ----------
    value : object
        A number, or anything else.
    digits : int, optional
        Significant digits (default 3); a number below 10 million in magnitude is written
        without an exponent, whole, when it has more digits than that.

    Returns
    -------
    str

    Examples
    --------
    >>> from wristshock.report import format_number
    >>> format_number(1054.4), format_number(0.012345), format_number(float("nan"))
    ('1054', '0.0123', 'n/a')
    """
    try:
        value = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(value):
        return "n/a"
    text = f"{value:.{digits}g}"
    return f"{value:.0f}" if "e+" in text and abs(value) < 1e7 else text


def _format_cell(value: Any, significant: int) -> str:
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(float(value)):
            return "" if math.isnan(float(value)) else ("inf" if value > 0 else "-inf")
        text = f"{float(value):.{significant}g}"
        if "e+" in text and abs(float(value)) < 1e7:  # 1054 rather than 1.05e+03
            text = f"{float(value):.0f}"
        return text
    if isinstance(value, (list, tuple)):
        return ", ".join(_format_cell(v, significant) for v in value)
    return str(value)


def _render_table(block: Table) -> str:
    # By hand rather than DataFrame.to_html: numeric columns get class "num" (right-aligned,
    # tabular figures) and text columns stay left-aligned, which to_html cannot express.
    frame = block.frame.reset_index() if block.index else block.frame
    numeric = [pd.api.types.is_numeric_dtype(frame[c]) and not pd.api.types.is_bool_dtype(frame[c])
               for c in frame.columns]
    head = "".join(f'<th{" class=num" if n else ""}>{_header_text(c)}</th>'
                   for c, n in zip(frame.columns, numeric))
    digits = [(block.digits or {}).get(c, block.significant) for c in frame.columns]
    rows = []
    for values in frame.itertuples(index=False, name=None):
        cells = "".join(
            f'<td{" class=num" if n else ""}>{_cell_text(_format_cell(v, d))}</td>'
            for v, n, d in zip(values, numeric, digits))
        rows.append(f"<tr>{cells}</tr>")
    caption = f'<div class="caption">{html.escape(block.caption)}</div>' if block.caption else ""
    return (f'<div class="tablewrap"><table><thead><tr>{head}</tr></thead>'
            f'<tbody>{"".join(rows)}</tbody></table></div>{caption}')


#: column-name words that read differently in a header (the rest are kept as they are)
_WORDS = {"zeta": "\u03b6", "pp": "peak-to-peak", "ci95": "95 %", "lo": "low",
          "hi": "high", "nrmse": "NRMSE", "cor": "COR", "corr": "correlation", "err": "error",
          "pred": "predicted", "mpc": "MPC", "paper": "Kawazoe's", "alpha": "\u03b1",
          "hh": "hand-held", "fs": "sampling rate", "n": "number of", "pct": "%",
          "centre": "at the centre"}
#: unit suffixes of the project's names (``_m_s2``: m/s^2), the longest first
_UNITS = (("_m_s2", "m/s\u00b2"), ("_m_s", "m/s"), ("_kg_m2", "kg m\u00b2"), ("_per_kg", "1/kg"),
          ("_hz", "Hz"), ("_mm", "mm"), ("_ms", "ms"), ("_kg", "kg"), ("_deg", "\u00b0"),
          ("_n", "N"), ("_g", "g"), ("_s", "s"))


def column_words(column: Any) -> str:
    """A column's name as a header in words with its unit: ``f_ci95_lo_hz`` -> ``f 95 % low
    (Hz)``, ``wrist_pp_m_s2_face_mean`` -> ``wrist peak-to-peak mean over the face (m/s^2)``,
    ``zeta1`` -> ``zeta1`` in Greek. A name that already has a space (``hits (rejected)``) is
    taken as words and kept.

    Parameters
    ----------
    column : object
        The column's name (turned into ``str``).

    Returns
    -------
    str
        The header, the unit (the first of the project's unit suffixes found, Unicode as in
        ``m/s²``) in parentheses at the end.
    """
    name = str(column)
    if " " in name:
        return name
    unit = ""
    for suffix, words in _UNITS:
        # a unit is a suffix, or sits before a trailing qualifier (``_m_s2_face_mean``)
        at = name.find(suffix + "_") if suffix + "_" in name else (
            len(name) - len(suffix) if name.endswith(suffix) else -1)
        if at > 0:
            unit, name = words, name[:at] + name[at + len(suffix):]
            break
    tokens = []
    for token in name.split("_"):
        stem, digit = (token[:-1], token[-1]) if token[-1:].isdigit() and token[:-1] in _WORDS \
            else (token, "")
        tokens.append(_WORDS.get(stem, stem) + digit)
    text = " ".join(t for t in tokens if t).replace("face mean", "mean over the face")
    return f"{text} ({unit})" if unit else text


def _header_text(column: Any) -> str:
    """A column's header in words (:func:`column_words`), escaped."""
    return html.escape(column_words(column))


#: a hyphen that is not between two letters (``IS-10``, ``2025-12-06``, ``--kind``, ``-1.5``)
_NUMBER_HYPHEN = re.compile(r"-(?![A-Za-z])|(?<![A-Za-z])-")


def _cell_text(text: str) -> str:
    """A text cell, escaped, that may break at spaces, after the underscores and commas of a
    code name (``grip_pitch_c_n_m_s_rad``, ``low_force,not_decayed``) and at the hyphens of
    words (``peak-to-peak``), nowhere else: a token with another hyphen (a racket's name,
    a date, an option, a negative number) is kept whole."""
    out = []
    for token in re.split(r"(\s+)", text):
        if _NUMBER_HYPHEN.search(token):
            out.append(f'<span class="nw">{html.escape(token)}</span>')
        else:
            out.append(html.escape(token).replace("_", "_<wbr>").replace(",", ",<wbr>"))
    return "".join(out)


def _render_paragraph(block: Paragraph) -> str:
    parts = [p.strip() for p in re.split(r"\n\s*\n", block.text) if p.strip()]
    css = "" if block.kind == "text" else f' class="{block.kind}"'
    return "".join(f"<p{css}>{html.escape(p)}</p>" for p in parts)


def _render_figure(block: Figure, number: int) -> str:
    if block.fmt == "png":
        encoded = base64.b64encode(block.data).decode("ascii")
        image = (f'<img src="data:image/png;base64,{encoded}" '
                 f'alt="{html.escape(block.alt or block.caption or f"figure {number}")}">')
    else:
        image = block.data
    caption = html.escape(block.caption)
    return (f'<figure id="figure-{number}">{image}'
            f"<figcaption>Figure {number}. {caption}</figcaption></figure>")


def render_html(report: Report, *, generated: str | None = None) -> str:
    """The report as one self-contained HTML page (a string).

    ``generated`` is the time stamp in the footer (ISO text; default now, UTC); pass a fixed
    one for a reproducible file.

    Parameters
    ----------
    report : Report
        The blocks; headings of level 2 and 3 make the table of contents, placed at the
        :class:`Contents` block or after the title, and figures are numbered in order.
    generated : str, optional
        The footer's time stamp; None: now.

    Returns
    -------
    str
        The page, from ``<!DOCTYPE html>`` to a final newline.

    Raises
    ------
    ReportError
        ``report`` is not a :class:`Report`.
    """
    if not isinstance(report, Report):
        raise ReportError(f"render_html needs a Report, got {type(report).__name__}")
    generated = generated or _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat()
    body: list[str] = []
    toc: list[tuple[str, list[str]]] = []  # a level-2 entry and its level-3 entries
    used_anchors: set[str] = set()
    figure_number = 0
    contents_at = 0  # where in ``body`` the contents go: after the title unless placed
    for block in report.blocks:
        if isinstance(block, Heading):
            anchor = block.anchor or _slug(block.text)
            base, n = anchor, 2
            while anchor in used_anchors:
                anchor, n = f"{base}-{n}", n + 1
            used_anchors.add(anchor)
            body.append(f'<h{block.level} id="{html.escape(anchor)}">{html.escape(block.text)}'
                        f"</h{block.level}>")
            link = f'<a href="#{html.escape(anchor)}">{html.escape(block.text)}</a>'
            if block.level == 2 or block.level == 3 and not toc:
                toc.append((link, []))
            elif block.level == 3:
                toc[-1][1].append(link)
        elif isinstance(block, Paragraph):
            body.append(_render_paragraph(block))
        elif isinstance(block, Table):
            body.append(_render_table(block))
        elif isinstance(block, Figure):
            figure_number += 1
            body.append(_render_figure(block, figure_number))
        elif isinstance(block, Code):
            caption = f'<div class="caption">{html.escape(block.caption)}</div>' if block.caption else ""
            body.append(f"<pre>{html.escape(block.text)}</pre>{caption}")
        elif isinstance(block, Contents):
            contents_at = len(body)
    # the level-3 entries run on after their section's, so that the list stays short
    entries = "".join(f'<li>{link}{": " if subs else ""}<span class="l3">{" · ".join(subs)}'
                      "</span></li>" for link, subs in toc)
    if toc:
        body.insert(contents_at,
                    f'<nav class="toc"><strong>Contents</strong><ul>{entries}</ul></nav>')
    subtitle = f'<p class="subtitle">{html.escape(report.subtitle)}</p>' if report.subtitle else ""
    title = html.escape(report.title)
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        # No request may leave the page: a strict CSP documents it and makes the browser enforce it.
        "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
        "img-src data:; style-src 'unsafe-inline'\">"
        f'<meta name="generator" content="wristshock {html.escape(__version__)}">'
        f"<title>{title}</title><style>{_CSS}</style></head>\n<body><main>"
        f"<h1>{title}</h1>{subtitle}\n" + "\n".join(body) +
        f"\n<footer>Written by wristshock {html.escape(__version__)} on {html.escape(generated)}. "
        "Self-contained: every figure is embedded; the page fetches nothing.</footer>"
        "</main></body></html>\n"
    )


def write_html(report: Report, path: str | os.PathLike, *, generated: str | None = None) -> Path:
    """Render ``report`` and write it to ``path`` atomically (temporary file, then rename).

    Parameters
    ----------
    report : Report
        The report.
    path : str or os.PathLike
        The HTML file; missing folders are created, an existing file is replaced.
    generated : str, optional
        The footer's time stamp (:func:`render_html`); None: now.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ReportError
        ``path`` is a directory.
    """
    from recordings.files import write_text_atomic

    path = Path(path)
    if path.is_dir():
        raise ReportError(f"report output {path} is a directory; give a file name such as report.html")
    return write_text_atomic(path, render_html(report, generated=generated))


__all__ = ["Block", "Code", "Contents", "Figure", "Heading", "Paragraph", "Report", "ReportError",
           "Table", "column_words", "format_number", "render_html", "separating_digits",
           "write_html"]
