"""Universal File Format through ``pyuff``: FRFs (dataset 58) in and out, modes (55) out.

Notes
-----
UFF nodes are integers; wristshock points are strings (``G``, ``P01``). On writing, points are
numbered 1, 2, ... in the order of the model's ``points`` and a dataset 15 (node coordinates in
millimetres, x and y of the racket frame) goes first; the id lines carry the point id
(``point=G``). On reading, a dataset 58 node becomes the point id ``str(node)`` unless the id
line names a point. The ordinate type of dataset 58 decides the FRF kind: 12 (acceleration)
accelerance, 11 (velocity) mobility, 8 (displacement) receptance; other or missing types are
read as accelerance with a warning. The id lines carry plain numbers, ``key=value``:
``kind``, ``exp_window_decay_1_s`` (the exponential window's decay rate), ``averages`` and,
when the FRFs come from an identification, ``band_hz=lo:hi``, its band, which ``ident`` then
takes as its default (so ``ident`` -> UFF 58 -> ``ident`` gives the same modes).
"""

from __future__ import annotations

import re
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pyuff

from ident.frf import FRFSet
from recordings.files import atomic_path

_KIND_BY_ORDINATE = {12: "accelerance", 11: "mobility", 8: "receptance"}
_ORDINATE_BY_KIND = {v: k for k, v in _KIND_BY_ORDINATE.items()}
_UNITS = {"accelerance": "m/s^2/N", "mobility": "m/s/N", "receptance": "m/N"}


class UFFError(ValueError):
    """A UFF file that cannot be used as asked (names the file and the rule)."""


def _atomic_write(path: Path, datasets: list[dict]) -> Path:
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.unlink()  # pyuff refuses to 'overwrite' nothing; let it create the file
        pyuff.UFF(str(tmp)).write_sets(datasets, mode="add")
    return path


def _node_numbers(points: list[str]) -> dict[str, int]:
    return {p: i + 1 for i, p in enumerate(points)}


def _nodes_dataset(points: dict, numbers: dict[str, int]) -> dict:
    ids = list(numbers)
    return pyuff.prepare_15(
        node_nums=[numbers[p] for p in ids],
        def_cs=[0] * len(ids), disp_cs=[0] * len(ids), color=[1] * len(ids),
        x=[float(points.get(p, {}).get("x_mm", 0.0)) for p in ids],
        y=[float(points.get(p, {}).get("y_mm", 0.0)) for p in ids],
        z=[0.0] * len(ids),
    )


def write_frfs(path, frfs: FRFSet, *, points: dict | None = None, band_hz=None) -> Path:
    """Write every FRF of ``frfs`` as a UFF dataset 58 (func_type 4), atomically.

    ``band_hz`` (lo, hi), the band the modes were identified in, goes into the id lines
    (``band_hz=lo:hi``): :func:`read_frfs` returns it in ``meta["band_hz"]`` and
    ``ident.identify`` takes it as the default band, so the file identifies as its source did.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (replaced when complete).
    frfs : FRFSet
        The FRFs, written as they are (kind, window decay rate and averages in the id lines;
        coherence, H2 and the hits' spectra are not written).
    points : dict, optional
        Point id -> ``{"x_mm", "y_mm"}``, the coordinates (mm) of the dataset 15; a point
        not in it is at 0. The nodes are numbered 1, 2, ... in the order of the responses,
        then of the force points, of ``frfs``.
    band_hz : (float, float), optional
        The identification's band ``(lo, hi)`` in Hz; None (default): not written.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    band = ""
    if band_hz is not None:
        lo, hi = (float(v) for v in band_hz)
        band = f" band_hz={lo!r}:{hi!r}"
    names = list(dict.fromkeys(list(frfs.responses) + list(frfs.points)))
    numbers = _node_numbers(names)
    datasets = [_nodes_dataset(points or {}, numbers)]
    df = np.diff(frfs.freq_hz)
    even = frfs.freq_hz.size > 1 and np.allclose(df, df[0], rtol=1e-9, atol=0)
    for i, (r, p) in enumerate(zip(frfs.responses, frfs.points)):
        datasets.append(pyuff.prepare_58(
            binary=0, func_type=4,
            id1=f"FRF {r}/{p}", id2=f"response={r} point={p}",
            # float() first: the repr of a numpy scalar is 'np.float64(5.9)', not a number
            id3=f"kind={frfs.kind} exp_window_decay_1_s={float(frfs.decay_rate_1_s)!r}",
            id4=f"averages={int(frfs.n_averages[i])}{band}", id5="wristshock ident",
            rsp_node=numbers[r], rsp_dir=3, ref_node=numbers[p], ref_dir=3,
            rsp_ent_name=r, ref_ent_name=p,
            ord_data_type=6, num_pts=frfs.freq_hz.size,
            abscissa_spacing=1 if even else 0,
            abscissa_min=float(frfs.freq_hz[0]),
            abscissa_inc=float(df[0]) if even else 0.0,
            abscissa_spec_data_type=18, abscissa_axis_units_lab="Hz",
            ordinate_spec_data_type=_ORDINATE_BY_KIND[frfs.kind],
            ordinate_axis_units_lab=_UNITS[frfs.kind],
            orddenom_spec_data_type=13, orddenom_axis_units_lab="N",
            data=np.asarray(frfs.frf[i], complex), x=np.asarray(frfs.freq_hz, float),
        ))
    return _atomic_write(path, datasets)


def _field(text: str, key: str) -> str | None:
    match = re.search(rf"{key}=(\S+)", text or "")
    return match.group(1) if match else None


_TAG = b"    -1"  # the delimiter that opens and closes every UFF dataset
_HEADER_LINES_58 = 13  # start tag, type line, five id lines, six records (ASCII and 58b)


def _tag_offsets(data: bytes) -> list[int]:
    """Offsets of the dataset delimiters, by the rule of ``pyuff.UFF.refresh``.

    pyuff pairs the delimiters (start, end, start, end, ...) and silently drops an unpaired
    last one, and everything after it: a file cut inside its last dataset then reads as an
    intact file with one dataset fewer. pyuff does not expose its block table, so the scan is
    repeated here (same rule) only to see whether a delimiter is left unpaired.
    """
    offsets, n = [], len(data)
    ind = data.find(_TAG)
    while ind != -1:
        end = ind + len(_TAG)
        if end == n or data[end] in (10, 13) or (
                ind + 80 < n and data[end:ind + 80] == b" " * 74):
            offsets.append(ind)
        ind = data.find(_TAG, ind + 1)
    return offsets


# wristshock's own export once wrote numpy scalars by their repr ('np.float64(5.9)'): read them too
_NUMPY_REPR = re.compile(r"^np\.(?:float|int)\d*\((.*)\)$")


def _id_number(path: Path, where: str, text: str, key: str, kind, default):
    """The number ``key=...`` of a dataset's id lines (``default`` when absent)."""
    value = _field(text, key)
    if value is None:
        return default
    match = _NUMPY_REPR.match(value)
    try:
        return kind(match.group(1) if match else value)
    except ValueError:
        raise UFFError(f"{path}: {where}: its id line's {key}={value} is not a number "
                       f"({kind.__name__}); write it as {key}=<number> or leave it out") from None


def _id_band(path: Path, where: str, text: str) -> tuple[float, float] | None:
    """The ``band_hz=lo:hi`` of a dataset's id lines (written by :func:`write_frfs`)."""
    value = _field(text, "band_hz")
    if value is None:
        return None
    try:
        lo, hi = (float(v) for v in value.split(":"))
    except ValueError:
        raise UFFError(f"{path}: {where}: its id line's band_hz={value} is not two numbers "
                       "lo:hi in Hz; write it as band_hz=80:1200 or leave it out") from None
    return lo, hi


def _ordinal(k: int) -> str:
    suffix = "th" if 10 <= k % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")
    return f"{k}{suffix}"


def _is_frf(s: dict) -> bool:
    return s.get("type") == 58 and int(s.get("func_type", 0) or 0) == 4


def _names(s: dict) -> tuple[str, str]:
    """(response, reference) point ids of a dataset 58: the id lines, else the node numbers."""
    ident_text = " ".join(str(s.get(k, "")) for k in ("id1", "id2", "id3", "id4", "id5"))
    r = _field(ident_text, "response") or str(int(s["rsp_node"]))
    p = _field(ident_text, "point") or str(int(s["ref_node"]))
    return r, p


def _where(k: int, s: dict, n_frf: int | None) -> str:
    """'the 3rd dataset of the file (FRF 2, response G, reference P01)'; k counts from 1."""
    try:
        r, p = _names(s)
        labels = f"response {r}, reference {p}"
    except (KeyError, TypeError, ValueError):
        labels = "response and reference unknown"
    what = f"FRF {n_frf}" if n_frf is not None else f"dataset {s.get('type')}"
    return f"the {_ordinal(k)} dataset of the file ({what}, {labels})"


def _read_fragment(fragment: bytes) -> dict | None:
    """pyuff's reading of an unterminated dataset 58 (None when pyuff cannot parse it).

    The fragment gets the end delimiter it lacks and goes through pyuff in a file of its own,
    so that header and values are read by pyuff's rules (ASCII and 58b alike); only the
    counting against the header is done here.
    """
    with tempfile.TemporaryDirectory(prefix="wristshock-uff-") as tmp:
        name = Path(tmp) / "fragment.uff"
        name.write_bytes(fragment + _TAG + b"\n")
        try:
            s = pyuff.UFF(str(name)).read_sets(0)
        except Exception:  # noqa: BLE001 - pyuff raises bare Exceptions on what it cannot parse
            return None
    return s if isinstance(s, dict) and s.get("type") == 58 else None


def _intact_summary(uff) -> str:
    """'2 complete FRF datasets (58, func_type 4) and 1 other dataset': what pyuff reads."""
    n_sets = uff.get_n_sets()
    n_frf = 0
    for i in range(n_sets):
        try:
            n_frf += _is_frf(uff.read_sets(i, header_only=True))
        except Exception:  # noqa: BLE001, S110 - an unparseable dataset counts as no FRF
            pass
    text = (f"{n_frf} complete FRF dataset{'s' if n_frf != 1 else ''} (58, func_type 4)"
            if n_frf else "no complete FRF dataset")
    n_other = n_sets - n_frf
    if n_other:
        text += f" and {n_other} other dataset{'s' if n_other != 1 else ''}"
    return text


def _data_bytes(s: dict) -> int:
    """Bytes the values of a dataset 58b take by its header (its n_bytes field is not used:
    pyuff itself writes num_pts * 8 there for complex data, half the real size)."""
    per_line = (2 if int(s.get("ord_data_type", 6)) in (5, 6) else 1) \
        + (0 if int(s.get("abscissa_spacing", 1) or 0) else 1)
    size = 4 if int(s.get("ord_data_type", 6)) in (2, 5) else 8
    return int(s.get("num_pts", 0) or 0) * per_line * size


def _truncation_error(path: Path, uff, fragment: bytes, k: int) -> UFFError:
    """The error for a file whose ``k``-th dataset (from 1), ``fragment``, has no end
    delimiter; the datasets before it are those pyuff reads."""
    lines = fragment.splitlines(True)
    whole = [line.endswith((b"\n", b"\r")) for line in lines]
    type_line = lines[1].decode("ascii", "replace") if len(lines) > 1 and whole[1] else ""
    set_type = type_line[:6].strip()
    header_ok = len(lines) >= _HEADER_LINES_58 and whole[_HEADER_LINES_58 - 1]
    s = None
    if set_type == "58" and header_ok:
        data_lines = lines[_HEADER_LINES_58:]
        if type_line[6:7].lower() != "b" and data_lines and not whole[-1]:
            # A cut ASCII line: its fixed-width fields cannot be trusted (a field cut short
            # still parses as a number), so only whole lines count as read.
            data_lines = data_lines[:-1]
        s = _read_fragment(b"".join(lines[:_HEADER_LINES_58] + data_lines))
    nth = f"the {_ordinal(k)} dataset of the file"
    if not set_type:
        detail = f"{nth} is cut before its type line is complete"
    elif set_type != "58":
        detail = f"{nth} (dataset {set_type}) is incomplete: its end marker '    -1' is missing"
    elif not header_ok:
        n_head = sum(whole[:_HEADER_LINES_58])
        detail = (f"{nth} (dataset 58) ends inside its header ({n_head} of "
                  f"{_HEADER_LINES_58} header lines), so its size cannot be known")
    elif s is None:
        detail = f"{nth} (dataset 58) is incomplete and pyuff cannot parse its header"
    else:
        n_frf = sum(_is_frf(uff.read_sets(i, header_only=True)) for i in range(k - 1)) \
            if _is_frf(s) else None
        where = _where(k, s, None if n_frf is None else n_frf + 1)
        expected, found = int(s.get("num_pts", 0) or 0), np.asarray(s["data"]).size
        if found >= expected:
            counts = f"all its {expected} frequency lines are there"
        elif s.get("binary"):
            n_bytes = len(b"".join(lines[_HEADER_LINES_58:]))
            counts = (f"its header announces {expected} frequency lines, only {found} are "
                      f"there ({n_bytes} of {_data_bytes(s)} bytes)")
        else:
            counts = f"its header announces {expected} frequency lines, only {found} are there"
        detail = f"{where} is incomplete: {counts} and its end marker '    -1' is missing"
    return UFFError(
        f"{path}: the file looks truncated: {detail}. Read intact before it: "
        f"{_intact_summary(uff)}. The whole file is refused, since an FRF left out would "
        "silently change the modal fit; copy or export the file again")


def _tail_error(path: Path, uff, tail: bytes) -> UFFError:
    """The error for bytes after the last complete dataset (a cut start marker, say)."""
    return UFFError(
        f"{path}: the file looks truncated: it ends with {len(tail)} stray byte"
        f"{'s' if len(tail) != 1 else ''} after its last complete dataset ({tail[:20]!r}), "
        "such as a cut start marker. Read intact before it: "
        f"{_intact_summary(uff)}. The whole file is "
        "refused, since an FRF left out would silently change the modal fit; copy or export "
        "the file again")


def _check_frf(path: Path, where: str, s: dict) -> tuple[np.ndarray, np.ndarray]:
    """Frequency axis and values of an intact dataset 58, checked against the rules below."""
    x = np.asarray(s["x"], float).ravel()
    data = np.asarray(s["data"], complex).ravel()
    expected = int(s.get("num_pts", data.size) or 0)
    # pyuff takes whatever numbers sit between the delimiters; the header's count is the only
    # witness of a lost line or an edited header, and an unpaired number (real without its
    # imaginary part) shows as an axis one longer than the data.
    if data.size != expected or x.size != data.size:
        unpaired = " and one unpaired number" if x.size != data.size else ""
        raise UFFError(f"{path}: {where} holds {data.size} frequency lines{unpaired} but its "
                       f"header announces {expected} (num_pts); a dataset 58 must hold "
                       "exactly the lines its header announces")
    if data.size == 0:
        raise UFFError(f"{path}: {where} holds no frequency lines")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise UFFError(f"{path}: {where}: frequency line {bad[0] + 1} is {x[bad[0]]} Hz "
                       f"({bad.size} non-finite in all); frequencies must be finite numbers")
    if x[0] < 0:
        raise UFFError(f"{path}: {where}: the first frequency is {x[0]:g} Hz; an FRF's "
                       "frequency axis cannot start below 0 Hz (a 0 Hz line is dropped)")
    step = np.diff(x)
    if np.any(step <= 0):
        i = int(np.flatnonzero(step <= 0)[0]) + 1
        inc = ""
        if int(s.get("abscissa_spacing", 0) or 0):
            inc = (f" (the header's frequency increment abscissa_inc is "
                   f"{float(s.get('abscissa_inc', 0.0)):g} Hz)")
        raise UFFError(f"{path}: {where}: the frequency axis does not increase: line {i + 1} "
                       f"is {x[i]:g} Hz after {x[i - 1]:g} Hz on line {i}{inc}; frequencies "
                       "must increase strictly")
    # An uneven axis (abscissa_spacing 0) is valid UFF, written by write_frfs for such FRF
    # sets, and the rational-fraction fit takes any increasing lines: it is not refused.
    # Only the lines that are kept (f > 0) must be finite: the 0 Hz line is dropped below,
    # and analysers often leave it as 0/0.
    bad = np.flatnonzero((x > 0) & ~np.isfinite(data))
    if bad.size:
        i = int(bad[0])
        raise UFFError(f"{path}: {where}: {bad.size} FRF value{'s are' if bad.size > 1 else ' is'}"
                       f" not finite, the first {data[i]} at {x[i]:g} Hz (line {i + 1}); an FRF "
                       "must hold finite numbers")
    return x, data


def read_frfs(path) -> tuple[FRFSet, dict]:
    """FRFs of the datasets 58 (func_type 4) in a UFF file, and the points found.

    Parameters
    ----------
    path : str or os.PathLike
        The UFF file.

    Returns
    -------
    frfs : FRFSet
        The FRFs on the lines above 0 Hz, of the kind the ordinate type gives, with the
        window's decay rate (1/s), the averages and, when every FRF names the same one, the
        band (``meta["band_hz"]``, Hz) of their id lines; no coherence, no hits.
    points : dict
        ``points`` maps point id -> ``{"x_mm", "y_mm", "label"}`` (coordinates from a
        dataset 15 when present, else 0 with a label saying so).

    Raises
    ------
    FileNotFoundError
        ``path`` is not a file.
    UFFError
        Naming the file, the dataset (counted from 1 in file order, with its response and
        reference) and the rule for a damaged file: a file cut inside a dataset (refused
        whole), a dataset pyuff cannot parse, a count of lines that disagrees with the
        header, a non-finite FRF value, a frequency axis that is not finite, starts below
        0 Hz or does not increase; also for a file with no FRF dataset, or with FRFs on
        different axes, of different kinds or with different windows.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    try:
        uff = pyuff.UFF(str(path))
        types = [int(t) for t in uff.get_set_types()]
    except Exception as exc:  # noqa: BLE001 - pyuff raises plain Exceptions for unreadable files
        raise UFFError(f"{path}: not a readable UFF file ({exc})") from None
    raw = path.read_bytes()
    tags = _tag_offsets(raw)
    if len(tags) % 2:
        # An unpaired start delimiter: the last dataset was cut (pyuff would drop it unsaid).
        raise _truncation_error(path, uff, raw[tags[-1]:], len(tags) // 2 + 1)
    tail = raw[tags[-1] + len(_TAG):].strip(b" \t\r\n\x1a") if tags else b""
    if tail:
        # A file cut inside the start marker of a dataset ("    -") keeps an even number of
        # delimiters; pyuff ignores the stray bytes. Blank lines (and a DOS end-of-file byte)
        # after the last dataset are harmless.
        raise _tail_error(path, uff, tail)
    sets = []
    for i, t in enumerate(types):
        try:
            s = uff.read_sets(i)
        except Exception as exc:  # noqa: BLE001 - pyuff's parse errors are bare Exceptions
            raise UFFError(f"{path}: not a readable UFF file: the {_ordinal(i + 1)} dataset "
                           f"(type {t}) cannot be parsed, a number or a record is malformed "
                           f"(pyuff: {exc})") from None
        sets.append(s)
    frf_sets = [s for s in sets if _is_frf(s)]
    if not frf_sets:
        kinds = sorted({f"{s.get('type')}/{s.get('func_type', '-')}" for s in sets})
        raise UFFError(f"{path}: no dataset 58 with func_type 4 (FRF); found {kinds}")
    coords = {}
    for s in sets:
        if s.get("type") == 15:
            for node, x, y in zip(s["node_nums"], s["x"], s["y"]):
                coords[int(node)] = (float(x), float(y))
    checked, wheres = [], []
    for k, s in enumerate(sets, start=1):
        if _is_frf(s):
            wheres.append(_where(k, s, len(checked) + 1))
            checked.append(_check_frf(path, wheres[-1], s))
    freq = checked[0][0]
    frf, rsp, pts, kinds, decay, n_avg, bands = [], [], [], set(), set(), [], set()
    for s, where, (x, values) in zip(frf_sets, wheres, checked):
        if x.shape != freq.shape or not np.allclose(x, freq, rtol=1e-9, atol=1e-9):
            raise UFFError(f"{path}: the FRFs do not share one frequency axis "
                           f"(node {s.get('rsp_node')}/{s.get('ref_node')})")
        ident_text = " ".join(str(s.get(k, "")) for k in ("id1", "id2", "id3", "id4", "id5"))
        r, p = _names(s)
        frf.append(values)
        rsp.append(r)
        pts.append(p)
        kinds.add(_KIND_BY_ORDINATE.get(int(s.get("ordinate_spec_data_type", 0) or 0)))
        decay.add(_id_number(path, where, ident_text, "exp_window_decay_1_s", float, 0.0))
        n_avg.append(_id_number(path, where, ident_text, "averages", int, 0))
        bands.add(_id_band(path, where, ident_text))
    if len(kinds) > 1:
        raise UFFError(f"{path}: FRFs of different kinds {sorted(map(str, kinds))}")
    kind = kinds.pop()
    if kind is None:
        warnings.warn(f"{path}: the FRFs' ordinate type is not acceleration, velocity or "
                      "displacement; reading them as accelerance (m/s^2/N)", stacklevel=2)
        kind = "accelerance"
    if len(decay) > 1:
        raise UFFError(f"{path}: FRFs carry different exponential windows {sorted(decay)}")
    keep = freq > 0
    numbers = {}
    for s, r, p in zip(frf_sets, rsp, pts):
        numbers[r] = int(s["rsp_node"])
        numbers[p] = int(s["ref_node"])
    points = {}
    for name, node in numbers.items():
        if node in coords:
            points[name] = {"x_mm": coords[node][0], "y_mm": coords[node][1],
                            "label": f"node {node}"}
        else:
            points[name] = {"x_mm": 0.0, "y_mm": 0.0,
                            "label": f"node {node} (no coordinates in file)"}
    meta = {"source": str(path), "format": "UFF 58"}
    if len(bands) == 1 and None not in bands:
        meta["band_hz"] = bands.pop()  # the band of the identification that wrote the file
    frfs = FRFSet(freq_hz=freq[keep], frf=np.asarray(frf)[:, keep], responses=tuple(rsp),
                  points=tuple(pts), kind=kind, decay_rate_1_s=decay.pop(),
                  n_averages=tuple(n_avg), meta=meta)
    return frfs, points


def write_modes(path, model, response: str | None = None) -> Path:
    """Mode shapes of ``model`` as UFF datasets 55, after a dataset 15 of the points.

    The shapes of row ``response`` (default the first), as normal modes, mass-normalised
    (1/sqrt(kg)), z translation; a shape the model cannot scale (NaN) is written as 0.

    Parameters
    ----------
    path : str or os.PathLike
        The file to write (replaced when complete).
    model : ModalModel
        The modal model (frequencies in Hz and damping ratios go into each dataset).
    response : str or None, optional
        The response row whose driving point scales the shapes; None (default): the first
        of ``model.responses``.

    Returns
    -------
    pathlib.Path
        The path written.
    """
    response = response or model.responses[0]
    shapes = model.mode_shapes(response)
    numbers = _node_numbers(list(model.points))
    datasets = [_nodes_dataset(model.points, numbers)]
    nodes = [numbers[p] for p in shapes.index]
    for k in range(model.n_modes):
        phi = shapes[k].to_numpy(float)
        phi = np.where(np.isfinite(phi), phi, 0.0)
        zeros = np.zeros(len(nodes))
        datasets.append(pyuff.prepare_55(
            id1=f"mode {k + 1} of {model.racket}", id2=f"response={response}",
            id3="wristshock ident", id4="", id5="",
            model_type=1, analysis_type=2, data_ch=2, spec_data_type=8, data_type=2,
            n_data_per_node=3, load_case=1, mode_n=k + 1,
            freq=float(model.f_hz[k]), modal_m=1.0, modal_damp_vis=float(model.zeta[k]),
            modal_damp_his=0.0, node_nums=np.asarray(nodes), r1=zeros, r2=zeros, r3=phi,
        ))
    return _atomic_write(path, datasets)
