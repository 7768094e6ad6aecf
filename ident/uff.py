"""Universal File Format through ``pyuff``: FRFs (dataset 58) in and out, modes (55) out.

Notes
-----
UFF nodes are integers; wristshock points are strings (``G``, ``P01``). On writing, points are
numbered 1, 2, ... in the order of the model's ``points`` and a dataset 15 (node coordinates in
millimetres, x and y of the racket frame) goes first; the id lines carry the point id
(``point=G``). On reading, a dataset 58 node becomes the point id ``str(node)`` unless the id
line names a point. The ordinate type of dataset 58 decides the FRF kind: 12 (acceleration)
accelerance, 11 (velocity) mobility, 8 (displacement) receptance; other or missing types are
read as accelerance with a warning.
"""

from __future__ import annotations

import re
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


def write_frfs(path, frfs: FRFSet, *, points: dict | None = None) -> Path:
    """Write every FRF of ``frfs`` as a UFF dataset 58 (func_type 4), atomically."""
    names = list(dict.fromkeys(list(frfs.responses) + list(frfs.points)))
    numbers = _node_numbers(names)
    datasets = [_nodes_dataset(points or {}, numbers)]
    df = np.diff(frfs.freq_hz)
    even = frfs.freq_hz.size > 1 and np.allclose(df, df[0], rtol=1e-9, atol=0)
    for i, (r, p) in enumerate(zip(frfs.responses, frfs.points)):
        datasets.append(pyuff.prepare_58(
            binary=0, func_type=4,
            id1=f"FRF {r}/{p}", id2=f"response={r} point={p}",
            id3=f"kind={frfs.kind} exp_window_decay_1_s={frfs.decay_rate_1_s!r}",
            id4=f"averages={frfs.n_averages[i]}", id5="wristshock ident",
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


def read_frfs(path) -> tuple[FRFSet, dict]:
    """FRFs of the datasets 58 (func_type 4) in a UFF file, and the points found.

    Returns ``(frfs, points)``; ``points`` maps point id -> ``{"x_mm", "y_mm", "label"}``
    (coordinates from a dataset 15 when present, else 0 with a label saying so).
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:  # pyuff raises plain Exceptions for unreadable files
        raise UFFError(f"{path}: not a readable UFF file ({exc})") from None
    if isinstance(sets, dict):
        sets = [sets]
    frf_sets = [s for s in sets if s.get("type") == 58 and int(s.get("func_type", 0)) == 4]
    if not frf_sets:
        kinds = sorted({f"{s.get('type')}/{s.get('func_type', '-')}" for s in sets})
        raise UFFError(f"{path}: no dataset 58 with func_type 4 (FRF); found {kinds}")
    coords = {}
    for s in sets:
        if s.get("type") == 15:
            for node, x, y in zip(s["node_nums"], s["x"], s["y"]):
                coords[int(node)] = (float(x), float(y))
    freq = np.asarray(frf_sets[0]["x"], float)
    frf, rsp, pts, kinds, decay, n_avg = [], [], [], set(), set(), []
    for s in frf_sets:
        x = np.asarray(s["x"], float)
        if x.shape != freq.shape or not np.allclose(x, freq, rtol=1e-9, atol=1e-9):
            raise UFFError(f"{path}: the FRFs do not share one frequency axis "
                           f"(node {s.get('rsp_node')}/{s.get('ref_node')})")
        ident_text = " ".join(str(s.get(k, "")) for k in ("id1", "id2", "id3", "id4", "id5"))
        r = _field(ident_text, "response") or str(int(s["rsp_node"]))
        p = _field(ident_text, "point") or str(int(s["ref_node"]))
        frf.append(np.asarray(s["data"], complex))
        rsp.append(r)
        pts.append(p)
        kinds.add(_KIND_BY_ORDINATE.get(int(s.get("ordinate_spec_data_type", 0) or 0)))
        d = _field(ident_text, "exp_window_decay_1_s")
        decay.add(float(d) if d is not None else 0.0)
        a = _field(ident_text, "averages")
        n_avg.append(int(a) if a is not None else 0)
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
            points[name] = {"x_mm": coords[node][0], "y_mm": coords[node][1], "label": f"node {node}"}
        else:
            points[name] = {"x_mm": 0.0, "y_mm": 0.0, "label": f"node {node} (no coordinates in file)"}
    frfs = FRFSet(freq_hz=freq[keep], frf=np.asarray(frf)[:, keep], responses=tuple(rsp),
                  points=tuple(pts), kind=kind, decay_rate_1_s=decay.pop(),
                  n_averages=tuple(n_avg), meta={"source": str(path), "format": "UFF 58"})
    return frfs, points


def write_modes(path, model, response: str | None = None) -> Path:
    """Mode shapes of ``model`` (row ``response``, default the first) as UFF datasets 55
    (normal modes, mass-normalised, z translation), after a dataset 15 of the points."""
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
