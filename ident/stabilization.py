"""Stabilization diagram over model orders and automatic selection of the physical poles.

Notes
-----
A pole at order m is *stable* when the previous order has a pole within ``tol_f`` (relative)
in frequency, within ``tol_zeta`` (relative) in damping ratio, and with a modal vector of MAC
at least ``tol_mac`` with it. Physical modes are the clusters of fully stable poles that
persist over a good part of the diagram (``min_fraction`` of the orders); each is reported by
the median over its orders, with the spread (standard deviation) across them. Frequencies and
damping ratios here are the structure's (the exponential window's ``1/tau`` removed).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ident.frf import correct_poles, poles_to_f_zeta

STATUS_LABELS = {"new": "new pole", "f": "stable frequency", "fd": "stable frequency and damping",
                 "fv": "stable frequency and vector", "s": "stable"}


def mac(a: np.ndarray, b: np.ndarray) -> float:
    """Modal assurance criterion of two complex vectors."""
    a = np.asarray(a, complex)
    b = np.asarray(b, complex)
    den = np.vdot(a, a).real * np.vdot(b, b).real
    return float(abs(np.vdot(a, b)) ** 2 / den) if den > 0 else 0.0


def mac_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC between the rows of a (n, d) and of b (k, d)."""
    a = np.atleast_2d(np.asarray(a, complex))
    b = np.atleast_2d(np.asarray(b, complex))
    num = np.abs(np.conj(a) @ b.T) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=1), np.sum(np.abs(b) ** 2, axis=1))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / den, 0.0)


def _row_mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC of corresponding rows of a and b (n, d)."""
    num = np.abs(np.sum(np.conj(a) * b, axis=1)) ** 2
    den = np.sum(np.abs(a) ** 2, axis=1) * np.sum(np.abs(b) ** 2, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / den, 0.0)


def stabilization_diagram(per_order, *, decay_rate_1_s: float = 0.0, tol_f: float = 0.01,
                          tol_zeta: float = 0.05, tol_mac: float = 0.98):
    """Classify the poles of each order against the previous one.

    Parameters
    ----------
    per_order : list of ``(order, poles_measured (rad/s), shapes (n_poles, n_frf))``.

    Returns
    -------
    diagram : DataFrame, one row a pole: ``order``, ``f_hz``, ``zeta`` (structure),
        ``pole_re``, ``pole_im`` (measured, rad/s), ``stable_f``, ``stable_zeta``,
        ``stable_vector``, ``status`` (new, f, fd, fv, s).
    shapes : (n_rows, n_frf) complex, row i the modal vector of diagram row i.
    """
    # plain numpy over the orders, one DataFrame at the end (pandas per order costs more than
    # the comparisons themselves)
    per_order = list(per_order)
    n_frf = per_order[0][2].shape[1] if per_order else 0
    counts = np.array([len(p) for _, p, _ in per_order], int)
    total = int(counts.sum())
    poles_all = (np.concatenate([np.asarray(p, complex) for _, p, _ in per_order]) if per_order
                 else np.zeros(0, complex))
    shapes_all = (np.concatenate([s for _, _, s in per_order]) if per_order
                  else np.zeros((0, n_frf), complex))
    f_all, z_all = poles_to_f_zeta(correct_poles(poles_all, decay_rate_1_s))
    st_f = np.zeros(total, bool)
    st_z = np.zeros(total, bool)
    st_v = np.zeros(total, bool)
    ends = np.cumsum(counts)
    starts = ends - counts
    # for every pole of order i (i >= 1) the nearest pole (in relative frequency) of order i-1
    near = np.zeros(total, int)
    has_prev = np.zeros(total, bool)
    for i in range(1, len(per_order)):
        a0, a1, b0, b1 = starts[i], ends[i], starts[i - 1], ends[i - 1]
        if a1 == a0 or b1 == b0:
            continue
        f_hz = f_all[a0:a1]
        rel = np.abs(f_hz[:, None] - f_all[None, b0:b1]) / f_hz[:, None]
        j = np.argmin(rel, axis=1)
        near[a0:a1] = b0 + j
        has_prev[a0:a1] = rel[np.arange(a1 - a0), j] <= tol_f
    if total:
        st_f = has_prev
        st_z = st_f & (np.abs(z_all - z_all[near]) <= tol_zeta * np.abs(z_all))
        st_v = st_f & (_row_mac(shapes_all, shapes_all[near]) >= tol_mac)
    status = np.where(st_f & st_z & st_v, "s", np.where(st_f & st_z, "fd", np.where(
        st_f & st_v, "fv", np.where(st_f, "f", "new"))))
    order_col = np.repeat(np.array([int(m) for m, _, _ in per_order], int), counts)
    diagram = pd.DataFrame({"order": order_col.astype(int), "f_hz": f_all, "zeta": z_all,
                            "pole_re": poles_all.real, "pole_im": poles_all.imag,
                            "stable_f": st_f, "stable_zeta": st_z, "stable_vector": st_v,
                            "status": status})
    return diagram, shapes_all


def _cluster_1d(x: np.ndarray, tol: float) -> np.ndarray:
    """Labels of the runs of the sorted values ``x`` whose neighbours are closer than ``tol``.

    Single linkage in one dimension (sorting is all it takes; scipy.cluster does this in
    general dimensions and costs half a second to import): the poles of one mode over the
    orders scatter a little, and a gap wider than ``tol`` separates two modes.
    """
    order = np.argsort(x)
    gaps = np.diff(x[order]) > tol
    labels = np.empty(x.size, int)
    labels[order] = np.concatenate([[0], np.cumsum(gaps)])
    return labels


def select_modes(diagram: pd.DataFrame, shapes: np.ndarray, *, min_fraction: float = 0.4,
                 cluster_tol: float = 0.003, min_count: int = 3,
                 decay_rate_1_s: float = 0.0, statuses=("s", "fv"),
                 estimate: str = "highest") -> pd.DataFrame:
    """Physical modes from the diagram, without any frequency given by the user.

    Poles stable in frequency and modal vector (``statuses``, default ``s`` and ``fv``: the
    damping of very lightly damped modes on a coarse frequency grid wanders between orders
    more than its 5 % tolerance, and the spread reports it) are clustered in relative
    frequency (neighbours closer than ``cluster_tol``, see :func:`_cluster_1d`); a cluster
    with at most one pole an order (the one nearest the cluster median) that spans at least
    ``max(min_count, min_fraction * n_orders)`` orders is a mode. Returns one row a mode,
    sorted by frequency: ``f_hz``, ``zeta`` (``estimate``: ``highest``, the pole at the
    cluster's highest order, or ``median`` over its orders), ``f_spread_hz``, ``zeta_spread``
    (standard deviations across orders), ``n_stable``, ``first_order``, ``pole_re``,
    ``pole_im`` (the windowed data's pole at the medians) and ``row`` (the diagram row, at
    the cluster's highest order, that represents the mode, for its modal vector).
    """
    columns = ["f_hz", "zeta", "f_spread_hz", "zeta_spread", "n_stable", "first_order",
               "pole_re", "pole_im", "row"]
    order_all = diagram["order"].to_numpy()
    n_orders = int(np.unique(order_all).size) if order_all.size else 0
    mask = np.isin(diagram["status"].to_numpy(), np.asarray(statuses, object))
    if not mask.any():
        return pd.DataFrame(columns=columns)
    need = max(int(min_count), int(np.ceil(min_fraction * n_orders)))
    rows = np.flatnonzero(mask)
    f = diagram["f_hz"].to_numpy()[rows]
    z = diagram["zeta"].to_numpy()[rows]
    order = order_all[rows]
    labels = _cluster_1d(np.log(f), cluster_tol)
    found = []  # (f_hz, zeta, f_spread, zeta_spread, n_stable, first_order, row)
    # the clusters in one sort: by label, then order, then distance to the cluster median
    by_label = np.argsort(labels, kind="stable")
    bounds = np.flatnonzero(np.diff(labels[by_label])) + 1
    for idx in np.split(by_label, bounds):
        o = order[idx]
        if np.unique(o).size < need:
            continue
        fi = f[idx]
        med = np.median(fi)
        # one pole an order: the nearest to the median
        idx = idx[np.lexsort((np.abs(fi - med), o))]
        o = order[idx]
        idx = idx[np.concatenate([[True], o[1:] != o[:-1]])]
        top = idx[np.argmax(order[idx])]
        if estimate == "median":
            f_hz, zeta = float(np.median(f[idx])), float(np.median(z[idx]))
        else:  # the highest order of the cluster: the fit with the most freedom
            f_hz, zeta = float(f[top]), float(z[top])
        if not (0 < zeta < 1):
            continue
        found.append((f_hz, zeta, float(np.std(f[idx])), float(np.std(z[idx])), int(idx.size),
                      int(order[idx].min()), int(rows[top])))
    if not found:
        return pd.DataFrame(columns=columns)
    found.sort(key=lambda t: t[0])
    f_hz, zeta, f_sp, z_sp, n_st, first, row = (np.array(v) for v in zip(*found))
    omega = 2 * np.pi * f_hz
    pole = -zeta * omega + 1j * omega * np.sqrt(1 - zeta**2) - decay_rate_1_s
    return pd.DataFrame({"f_hz": f_hz, "zeta": zeta, "f_spread_hz": f_sp, "zeta_spread": z_sp,
                         "n_stable": n_st.astype(np.int64), "first_order": first.astype(np.int64),
                         "pole_re": pole.real, "pole_im": pole.imag,
                         "row": row.astype(np.int64)})


def attach_measured_poles(modes: pd.DataFrame, decay_rate_1_s: float) -> pd.DataFrame:
    """Add ``pole_re``, ``pole_im``: the windowed data's pole (rad/s) of each mode's medians."""
    omega = 2 * np.pi * modes["f_hz"].to_numpy(float)
    zeta = modes["zeta"].to_numpy(float)
    pole = -zeta * omega + 1j * omega * np.sqrt(1 - zeta**2) - decay_rate_1_s
    return modes.assign(pole_re=pole.real, pole_im=pole.imag)
