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

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ident.frf import correct_poles, poles_to_f_zeta

STATUS_LABELS = {"new": "new pole", "f": "stable frequency", "fd": "stable frequency and damping",
                 "fv": "stable frequency and vector", "s": "stable"}


def mac(a: np.ndarray, b: np.ndarray) -> float:
    """Modal assurance criterion of two complex vectors.

    Parameters
    ----------
    a, b : array_like of complex
        Two vectors of the same length (any unit; the MAC does not depend on their scale).

    Returns
    -------
    float
        ``|a^H b|^2 / (a^H a b^H b)``, from 0 to 1; 0 when either vector is zero.
    """
    a = np.asarray(a, complex)
    b = np.asarray(b, complex)
    den = np.vdot(a, a).real * np.vdot(b, b).real
    return float(abs(np.vdot(a, b)) ** 2 / den) if den > 0 else 0.0


def mac_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC between the rows of a (n, d) and of b (k, d).

    Parameters
    ----------
    a : (n, d) array_like of complex
        One vector a row (a 1-D array is one row).
    b : (k, d) array_like of complex
        One vector a row, of the same length d.

    Returns
    -------
    (n, k) ndarray of float
        Entry ``[i, j]`` the MAC of ``a[i]`` and ``b[j]``, from 0 to 1; 0 where either is
        zero.
    """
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


@dataclass(frozen=True)
class Diagram:
    """The stabilization diagram in arrays, one entry a pole, sorted by order then frequency.

    ``order``; ``f_hz``, ``zeta`` (the structure's, window removed); ``pole_re``, ``pole_im``
    (the windowed data's pole, rad/s); ``stable_f``, ``stable_zeta``, ``stable_vector``
    (against the previous order); ``shapes`` (n_poles, n_frf) the modal vectors.
    :meth:`frame` gives the table (pandas costs more than the classification itself, so it is
    built only when asked for).
    """

    order: np.ndarray
    f_hz: np.ndarray
    zeta: np.ndarray
    pole_re: np.ndarray
    pole_im: np.ndarray
    stable_f: np.ndarray
    stable_zeta: np.ndarray
    stable_vector: np.ndarray
    shapes: np.ndarray

    @property
    def status(self) -> np.ndarray:
        """``new``, ``f``, ``fd``, ``fv`` or ``s`` per pole (see STATUS_LABELS)."""
        f, z, v = self.stable_f, self.stable_zeta, self.stable_vector
        return np.where(f & z & v, "s", np.where(f & z, "fd", np.where(
            f & v, "fv", np.where(f, "f", "new"))))

    def frame(self) -> pd.DataFrame:
        return pd.DataFrame({"order": self.order.astype(int), "f_hz": self.f_hz,
                             "zeta": self.zeta, "pole_re": self.pole_re,
                             "pole_im": self.pole_im, "stable_f": self.stable_f,
                             "stable_zeta": self.stable_zeta,
                             "stable_vector": self.stable_vector, "status": self.status})


def classify_poles(per_order, *, decay_rate_1_s: float = 0.0, tol_f: float = 0.01,
                   tol_zeta: float = 0.05, tol_mac: float = 0.98) -> Diagram:
    """Classify the poles of each order against the previous one (see the module notes).

    ``per_order``: list of ``(order, poles_measured (rad/s), shapes (n_poles, n_frf))``, each
    order's poles sorted by frequency. All orders are compared in one pass: every pole
    against a table of the previous order's frequencies, padded with infinity.

    Parameters
    ----------
    per_order : iterable of tuple
        ``(order, poles_measured, shapes)`` per order, ascending (as
        :func:`ident.rfp.poles_over_orders` returns them); each pole is compared with the
        pole nearest in frequency of the entry before.
    decay_rate_1_s : float, optional
        The exponential window's decay rate ``1/tau`` in 1/s, removed from the poles before
        they are compared (default 0).
    tol_f : float, optional
        Relative tolerance in natural frequency (default 0.01).
    tol_zeta : float, optional
        Tolerance in damping ratio, relative to the pole's own (default 0.05).
    tol_mac : float, optional
        The lowest MAC of the two modal vectors (default 0.98).

    Returns
    -------
    Diagram
        Every pole with its order, the structure's ``f_hz`` (Hz) and ``zeta``, the measured
        pole (rad/s), its three stability flags (damping and vector only for a pole stable in
        frequency) and its modal vector.
    """
    per_order = list(per_order)
    n_frf = per_order[0][2].shape[1] if per_order else 0
    counts = np.array([len(p) for _, p, _ in per_order], int)
    total = int(counts.sum())
    poles_all = (np.concatenate([np.asarray(p, complex) for _, p, _ in per_order]) if total
                 else np.zeros(0, complex))
    shapes_all = (np.concatenate([s for _, _, s in per_order]) if total
                  else np.zeros((0, n_frf), complex))
    f_all, z_all = poles_to_f_zeta(correct_poles(poles_all, decay_rate_1_s))
    orders = np.array([int(m) for m, _, _ in per_order], int)
    which = np.repeat(np.arange(len(per_order)), counts)
    starts = np.cumsum(counts) - counts
    width = int(counts.max()) if total else 0
    table = np.full((len(per_order) + 1, max(width, 1)), np.inf)  # row 0: no previous order
    slot = np.arange(total) - starts[which]
    table[which + 1, slot] = f_all
    prev = table[which]  # the previous order's frequencies for every pole (its own row - 1)
    with np.errstate(invalid="ignore"):
        rel = np.abs(f_all[:, None] - prev) / f_all[:, None]
    j = np.argmin(rel, axis=1) if total else np.zeros(0, int)
    st_f = rel[np.arange(total), j] <= tol_f if total else np.zeros(0, bool)
    near = np.where(st_f, starts[np.maximum(which - 1, 0)] + j, 0)
    st_z = st_f & (np.abs(z_all - z_all[near]) <= tol_zeta * np.abs(z_all))
    st_v = st_f & (_row_mac(shapes_all, shapes_all[near]) >= tol_mac)
    return Diagram(np.repeat(orders, counts), f_all, z_all, poles_all.real, poles_all.imag,
                   st_f, st_z, st_v, shapes_all)


def stabilization_diagram(per_order, *, decay_rate_1_s: float = 0.0, tol_f: float = 0.01,
                          tol_zeta: float = 0.05, tol_mac: float = 0.98):
    """Classify the poles of each order against the previous one, as a table.

    Parameters
    ----------
    per_order : iterable of tuple
        ``(order, poles_measured (rad/s), shapes (n_poles, n_frf))`` per order.
    decay_rate_1_s, tol_f, tol_zeta, tol_mac : float, optional
        As :func:`classify_poles`.

    Returns
    -------
    diagram : DataFrame
        One row a pole: ``order``, ``f_hz``, ``zeta`` (structure), ``pole_re``, ``pole_im``
        (measured, rad/s), ``stable_f``, ``stable_zeta``, ``stable_vector``, ``status``
        (new, f, fd, fv, s).
    shapes : (n_rows, n_frf) ndarray of complex
        Row i the modal vector of diagram row i.
    """
    d = classify_poles(per_order, decay_rate_1_s=decay_rate_1_s, tol_f=tol_f,
                       tol_zeta=tol_zeta, tol_mac=tol_mac)
    return d.frame(), d.shapes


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


MODE_COLUMNS = ("f_hz", "zeta", "f_spread_hz", "zeta_spread", "n_stable", "first_order",
                "pole_re", "pole_im", "row")
_INT_COLUMNS = ("n_stable", "first_order", "row")


def _group_starts(keys: np.ndarray) -> np.ndarray:
    """Indices where a sorted key array changes (the first element of every run)."""
    return np.flatnonzero(np.concatenate([[True], keys[1:] != keys[:-1]])) if keys.size else \
        np.zeros(0, int)


def select_mode_arrays(diagram, *, min_fraction: float = 0.4,
                       cluster_tol: float = 0.003, min_count: int = 3,
                       decay_rate_1_s: float = 0.0, statuses=("s", "fv"),
                       estimate: str = "highest") -> dict:
    """:func:`select_modes` as a dict of arrays, one entry a mode.

    The keys are the columns of ``MODE_COLUMNS``. ``diagram`` is a :class:`Diagram` or its
    table.

    Every step is a sort or a grouped reduction over all clusters at once (a loop over the
    clusters spends more in numpy's per-call cost than in the work).

    Parameters
    ----------
    diagram : Diagram or DataFrame
        The stabilization diagram.
    min_fraction, cluster_tol : float, optional
        As :func:`select_modes` (defaults 0.4 and 0.003).
    min_count : int, optional
        As :func:`select_modes` (default 3).
    decay_rate_1_s : float, optional
        As :func:`select_modes` (1/s, default 0).
    statuses : tuple of str, optional
        As :func:`select_modes` (default ``s`` and ``fv``).
    estimate : {"highest", "median"}, optional
        As :func:`select_modes` (default ``highest``).

    Returns
    -------
    dict of str to ndarray
        Column name -> (n_modes,) array, in the units of :func:`select_modes`' table (empty
        arrays when no mode is found).
    """
    if isinstance(diagram, Diagram):
        order_all, f_all, z_all = diagram.order, diagram.f_hz, diagram.zeta
        mask = np.isin(diagram.status, np.asarray(statuses))
    else:
        order_all = diagram["order"].to_numpy()
        f_all = diagram["f_hz"].to_numpy()
        z_all = diagram["zeta"].to_numpy()
        mask = np.isin(diagram["status"].to_numpy(), np.asarray(statuses, object))
    empty = {c: np.zeros(0, np.int64 if c in _INT_COLUMNS else float) for c in MODE_COLUMNS}
    if not mask.any():
        return empty
    n_orders = int(np.unique(order_all).size)
    need = max(int(min_count), int(np.ceil(min_fraction * n_orders)))
    rows = np.flatnonzero(mask)
    f, z, order = f_all[rows], z_all[rows], order_all[rows]
    labels = _cluster_1d(np.log(f), cluster_tol)
    n_lab = int(labels.max()) + 1
    # the median frequency of every cluster: sort by (label, f), take the middle element(s)
    by_f = np.lexsort((f, labels))
    size = np.bincount(labels, minlength=n_lab)
    first = np.concatenate([[0], np.cumsum(size)[:-1]])
    fs = f[by_f]
    med = 0.5 * (fs[first + (size - 1) // 2] + fs[first + size // 2])
    # one pole an order and cluster: the nearest to the cluster's median
    pick = np.lexsort((np.abs(f - med[labels]), order, labels))
    pick = pick[_group_starts(labels[pick] * (int(order.max()) + 1) + order[pick])]
    lab = labels[pick]  # sorted by label, then order
    n_st = np.bincount(lab, minlength=n_lab)
    good = n_st >= need
    bounds = np.concatenate([[0], np.cumsum(n_st)])
    top = pick[bounds[1:] - 1]  # the cluster's highest order (order ascending within a label)
    low = pick[bounds[:-1]]  # every cluster keeps at least one pole: its lowest order
    # spreads: standard deviations of the kept poles about their cluster's mean
    def spread(x):
        mean = np.bincount(lab, x[pick], n_lab) / np.maximum(n_st, 1)
        return np.sqrt(np.bincount(lab, (x[pick] - mean[lab]) ** 2, n_lab) / np.maximum(n_st, 1))

    if estimate == "median":
        f_hz = np.array([np.median(f[pick[lab == k]]) if good[k] else np.nan
                         for k in range(n_lab)])
        zeta = np.array([np.median(z[pick[lab == k]]) if good[k] else np.nan
                         for k in range(n_lab)])
    else:  # the highest order of the cluster: the fit with the most freedom
        f_hz, zeta = f[top], z[top]
    good &= (zeta > 0) & (zeta < 1)
    keep = np.flatnonzero(good)
    keep = keep[np.argsort(f_hz[keep], kind="stable")]
    omega = 2 * np.pi * f_hz[keep]
    pole = -zeta[keep] * omega + 1j * omega * np.sqrt(1 - zeta[keep] ** 2) - decay_rate_1_s
    out = {"f_hz": f_hz[keep], "zeta": zeta[keep], "f_spread_hz": spread(f)[keep],
           "zeta_spread": spread(z)[keep], "n_stable": n_st[keep].astype(np.int64),
           "first_order": order[low][keep].astype(np.int64), "pole_re": pole.real,
           "pole_im": pole.imag, "row": rows[top][keep].astype(np.int64)}
    return out if keep.size else empty


def modes_frame(arrays: dict) -> pd.DataFrame:
    """The table of :func:`select_mode_arrays`.

    Parameters
    ----------
    arrays : dict of str to ndarray
        The arrays of :func:`select_mode_arrays`.

    Returns
    -------
    DataFrame
        One row a mode, the columns ``MODE_COLUMNS`` in that order.
    """
    return pd.DataFrame({c: arrays[c] for c in MODE_COLUMNS})


def select_modes(diagram, shapes=None, *, min_fraction: float = 0.4,
                 cluster_tol: float = 0.003, min_count: int = 3,
                 decay_rate_1_s: float = 0.0, statuses=("s", "fv"),
                 estimate: str = "highest") -> pd.DataFrame:
    """Physical modes from the diagram, without any frequency given by the user.

    Poles stable in frequency and modal vector (``statuses``, default ``s`` and ``fv``: the
    damping of very lightly damped modes on a coarse frequency grid wanders between orders
    more than its 5 % tolerance, and the spread reports it) are clustered in relative
    frequency (neighbours closer than ``cluster_tol``, see :func:`_cluster_1d`); a cluster
    with at most one pole an order (the one nearest the cluster median) that spans at least
    ``max(min_count, min_fraction * n_orders)`` orders is a mode.

    Parameters
    ----------
    diagram : DataFrame or Diagram
        ``diagram`` is the table of :func:`stabilization_diagram` or a :class:`Diagram`.
    shapes : optional
        ``shapes`` is not needed (kept for callers that pass it).
    min_fraction : float, optional
        The fraction of the diagram's orders a mode must span (default 0.4).
    cluster_tol : float, optional
        The gap in log frequency (about relative) that separates two clusters (default
        0.003).
    min_count : int, optional
        The fewest orders a mode must span (default 3).
    decay_rate_1_s : float, optional
        The exponential window's decay rate ``1/tau`` in 1/s, put back into ``pole_re``
        (default 0).
    statuses : tuple of str, optional
        The statuses of the poles that are clustered (default ``s`` and ``fv``).
    estimate : {"highest", "median"}, optional
        How ``f_hz`` and ``zeta`` are taken from a cluster (default ``highest``).

    Returns
    -------
    DataFrame
        One row a mode, sorted by frequency: ``f_hz`` (Hz), ``zeta`` (``estimate``:
        ``highest``, the pole at the cluster's highest order, or ``median`` over its
        orders), ``f_spread_hz``, ``zeta_spread`` (standard deviations across orders),
        ``n_stable``, ``first_order``, ``pole_re``, ``pole_im`` (the windowed data's pole,
        rad/s, at ``f_hz`` and ``zeta``) and ``row`` (the diagram row, at the cluster's
        highest order, that represents the mode, for its modal vector).
    """
    return modes_frame(select_mode_arrays(
        diagram, min_fraction=min_fraction, cluster_tol=cluster_tol, min_count=min_count,
        decay_rate_1_s=decay_rate_1_s, statuses=statuses, estimate=estimate))
