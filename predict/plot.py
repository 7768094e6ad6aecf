"""Figures of the predictor: the paper's Figures 4 and 5, and a face map with the sweet spots.

Every function returns the matplotlib Figure; ``path`` (optional) writes it atomically.
"""

from __future__ import annotations


import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from predict.catalog import Racket  # noqa: E402
from recordings.files import atomic_path  # noqa: E402
from predict.stroke import predict_strokes  # noqa: E402
from predict.sweep import SweetSpots  # noqa: E402


def _save(fig, path):
    if path is None:
        return
    with atomic_path(path) as tmp:
        # tight: legends and colour bars outside the axes are kept
        fig.savefig(tmp, dpi=120, bbox_inches="tight")


def close(*figures) -> None:
    """Release figures (a long-running process that makes many should).

    Parameters
    ----------
    *figures : matplotlib.figure.Figure
        The figures to close (``matplotlib.pyplot.close`` of each).
    """
    for fig in figures:
        plt.close(fig)


def figure4(racket: Racket, model, x_mm=None, *, speed_m_s: float = 30.0, path=None,
            duration_s: float = 0.02, **options):
    """Predicted wrist waveforms at several impact locations along the centreline (Fig. 4).

    Parameters
    ----------
    racket : Racket
        The racket's properties.
    model : ident.ModalModel
        Its modal model.
    x_mm : array_like, optional
        Impact points on the centreline, mm from the butt, one panel each; None: 5 points from
        0.6 of the face's semi-axis before its centre to 0.6 beyond it, rounded to the mm.
    speed_m_s : float, optional
        Impact speed, m/s.
    path : str or os.PathLike, optional
        Where to write the figure (PNG, ... by its suffix); None: not written.
    duration_s : float, optional
        The time shown from the contact's start, s (default 0.02).
    **options
        As :func:`predict.predict_strokes` (method, multipliers, arm mass, clock ...).

    Returns
    -------
    matplotlib.figure.Figure
        One panel a point: the wrist acceleration in m/s^2 (and g on the right) against the
        time in ms.
    """
    if x_mm is None:
        a, _ = racket.face_semi_axes_m
        c = racket.face_centre_mm
        x_mm = np.round(np.linspace(c - 0.6 * a * 1e3, c + 0.6 * a * 1e3, 5))
    x_mm = np.asarray(x_mm, float)
    batch = predict_strokes(racket, model, speed_m_s, x_mm, 0.0, **options)
    keep = batch.t_s <= duration_s
    fig, axes = plt.subplots(len(x_mm), 1, sharex=True, figsize=(7, 1.6 * len(x_mm) + 1),
                             squeeze=False)
    for ax, i in zip(axes[:, 0], range(len(x_mm))):
        ax.plot(batch.t_s[keep] * 1e3, batch.wrist_m_s2[i, keep], lw=1.0)
        ax.set_ylabel("m/s$^2$")
        _g_axis(ax)
        pp = batch.wrist_pp_m_s2[i]
        ax.text(0.99, 0.85, f"x = {x_mm[i]:.0f} mm, p-p {pp:.0f} m/s$^2$ ({pp / G0:.0f} g)",
                transform=ax.transAxes, ha="right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time from contact start (ms)")
    fig.suptitle(f"{racket.racket_id}: predicted wrist shock at {speed_m_s:g} m/s "
                 f"({batch.method})")
    fig.tight_layout()
    _save(fig, path)
    return fig


def figure4_of(predictor, x_mm=None, *, speed_m_s: float = 30.0, path=None,
               duration_s: float = 0.02):
    """``figure4`` for a ``predict.Predictor`` of any method (its wrist signal on its default
    clock: with ``handarm`` the hand-arm model's wrist, with ``player`` the held racket's).

    Parameters
    ----------
    predictor : predict.Predictor
        Its racket, model, method and knobs.
    x_mm, speed_m_s, path, duration_s
        As :func:`figure4`.

    Returns
    -------
    matplotlib.figure.Figure
        As :func:`figure4`.
    """
    racket = predictor.racket
    if x_mm is None:
        a, _ = racket.face_semi_axes_m
        c = racket.face_centre_mm
        x_mm = np.round(np.linspace(c - 0.6 * a * 1e3, c + 0.6 * a * 1e3, 5))
    x_mm = np.asarray(x_mm, float)
    t_s, fs_hz = predictor.default_clock()
    wrist = predictor.signals(speed_m_s, x_mm, np.zeros_like(x_mm), t_s, fs_hz=fs_hz)["wrist"]
    pp = np.ptp(wrist, axis=1)
    keep = t_s <= duration_s
    fig, axes = plt.subplots(len(x_mm), 1, sharex=True, figsize=(7, 1.6 * len(x_mm) + 1),
                             squeeze=False)
    for ax, i in zip(axes[:, 0], range(len(x_mm))):
        ax.plot(t_s[keep] * 1e3, wrist[i, keep], lw=1.0)
        ax.set_ylabel("m/s$^2$")
        _g_axis(ax)
        ax.text(0.99, 0.85, f"x = {x_mm[i]:.0f} mm, p-p {pp[i]:.0f} m/s$^2$ ({pp[i] / G0:.0f} g)",
                transform=ax.transAxes, ha="right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time from contact start (ms)")
    fig.suptitle(f"{racket.racket_id}: predicted wrist shock at {speed_m_s:g} m/s "
                 f"({predictor.method})")
    fig.tight_layout()
    _save(fig, path)
    return fig


#: standard gravity, m/s^2: the paper's figures are in g, so the figures show g beside m/s^2
G0 = 9.80665


def _label(column: str) -> str:
    if column.endswith("_pp_m_s2"):
        return f"{column[:-len('_pp_m_s2')]} peak-to-peak (m/s$^2$)"
    return {"cor": "coefficient of restitution", "rebound_power": "rebound power"}.get(column,
                                                                                      column)


def _g_axis(ax) -> None:
    """A secondary axis on the right in g (the paper's unit) beside the m/s^2 on the left."""
    ax.secondary_yaxis("right", functions=(lambda a: a / G0, lambda g: g * G0)).set_ylabel("g")


def figure5(sweeps: dict[str, pd.DataFrame], *, path=None, column: str = "wrist_pp_m_s2"):
    """Wrist peak-to-peak against impact location on the centreline, one line a racket (Fig. 5).

    ``sweeps`` maps a label (racket id) to its centreline sweep (SWEEP.csv rows with y = 0;
    other rows are ignored).

    Parameters
    ----------
    sweeps : dict
        Label -> ``pandas.DataFrame`` with ``x_mm``, ``y_mm``, ``speed_m_s`` and ``column``; a
        sweep at several speeds gives one line a speed.
    path : str or os.PathLike, optional
        Where to write the figure; None: not written.
    column : str, optional
        The sweep's column plotted (default ``"wrist_pp_m_s2"``; a column in m/s^2 gets a g
        axis too).

    Returns
    -------
    matplotlib.figure.Figure
        The figure, ``column`` against x in mm from the butt.
    """
    fig, ax = plt.subplots(figsize=(7, 4))
    for label, sweep in sweeps.items():
        line = sweep[sweep["y_mm"] == 0].sort_values("x_mm")
        for speed, rows in line.groupby("speed_m_s"):
            name = label if line["speed_m_s"].nunique() == 1 else f"{label} {speed:g} m/s"
            ax.plot(rows["x_mm"], rows[column], marker=".", ms=3, label=name)
    ax.set_xlabel("impact location from the butt (mm)")
    ax.set_ylabel(_label(column))
    if column.endswith("_m_s2"):
        _g_axis(ax)
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title("Predicted wrist shock along the face centreline")
    fig.tight_layout()
    _save(fig, path)
    return fig


#: the marks a face map can carry (``face_map``'s ``marks``)
FACE_MARKS = ("feel", "node", "cop", "cor")


def face_map(racket: Racket, sweep: pd.DataFrame, spots: SweetSpots | None = None, *,
             path=None, column: str = "wrist_pp_m_s2", strokes: pd.DataFrame | None = None,
             marks=FACE_MARKS):
    """Map of ``column`` (the wrist peak-to-peak by default) over the face from a grid sweep
    at one speed, with the sweet spots of ``spots`` named in ``marks`` (``feel``: the least
    wrist peak-to-peak and the region within 20 % of it, outlined; ``node``: the first mode's
    node; ``cop``: the centre of percussion; ``cor``: the largest COR) and the impact points
    of ``strokes`` (``x_mm``, ``y_mm``). The map covers the sweep's points only: the measured
    area inside the face (the predictor answers nowhere else).

    Layout: the colour bar is as tall as the face's axes and carries m/s^2 on its left and g
    on its right, so the two scales' ticks never share a side; the legend sits under the
    axes it explains.

    Parameters
    ----------
    racket : Racket
        The racket, for its face outline.
    sweep : pandas.DataFrame
        A grid sweep (``x_mm``, ``y_mm`` in mm, ``speed_m_s``, and ``column``).
    spots : SweetSpots, optional
        Its sweet spots; None: no marks.
    path : str or os.PathLike, optional
        Where to write the figure; None: not written.
    column : str, optional
        The sweep's column mapped (default ``"wrist_pp_m_s2"``).
    strokes : pandas.DataFrame, optional
        Measured impact points (``x_mm``, ``y_mm``, mm) drawn over the map.
    marks : sequence of str, optional
        Which of :data:`FACE_MARKS` to draw (default all).

    Returns
    -------
    matplotlib.figure.Figure
        The face with x (mm from the butt) upwards and y (mm across) to the right.
    """
    from matplotlib import patheffects
    from matplotlib.lines import Line2D

    fig, ax = plt.subplots(figsize=(5.6, 7.0))
    values = sweep[column].to_numpy(float)
    art = ax.tricontourf(sweep["y_mm"], sweep["x_mm"], values, levels=20, cmap="viridis")
    xo, yo = racket.face_outline_mm()
    ax.plot(yo, xo, color="k", lw=1)
    ax.set_aspect("equal")
    # the bar is an inset of the (aspect-shrunk) axes box, so it is exactly as tall as the map
    cax = ax.inset_axes([1.04, 0.0, 0.045, 1.0])
    bar = fig.colorbar(art, cax=cax)
    if column.endswith("_m_s2"):
        cax.yaxis.set_ticks_position("left")
        cax.yaxis.set_label_position("left")
        bar.set_label(_label(column), labelpad=2)
        _g_axis(cax)
    else:
        bar.set_label(_label(column))
    handles = []
    outline = [patheffects.withStroke(linewidth=3.2, foreground="k")]
    if spots is not None and "feel" in marks:
        best = float(np.nanmin(values))
        # the 20 % region outlined (white over a black stroke shows on every colour)
        ax.tricontour(sweep["y_mm"], sweep["x_mm"], values, levels=[1.2 * best], colors="w",
                      linewidths=1.6, linestyles="--").set(path_effects=outline)
        handles.append(Line2D([], [], color="w", lw=1.6, ls="--", path_effects=outline,
                              label="within 20 % of the best feel"))
        handles += ax.plot(spots.feel_y_mm, spots.feel_x_mm, "w*", ms=15, mec="k",
                           label="best feel (least wrist peak-to-peak)")
    if spots is not None and "node" in marks and np.isfinite(spots.node_x_mm):
        handles += ax.plot(0, spots.node_x_mm, "rs", ms=8, mec="k", label="first-mode node")
    if spots is not None and "cop" in marks:
        handles += ax.plot(0, spots.cop_x_mm, "c^", ms=8, mec="k",
                           label="centre of percussion (grip)")
    if spots is not None and "cor" in marks:
        handles += ax.plot(spots.max_cor_y_mm, spots.max_cor_x_mm, "mo", ms=8, mec="k",
                           label="largest COR")
    if strokes is not None and len(strokes):
        handles += ax.plot(strokes["y_mm"], strokes["x_mm"], "o", mfc="k", mec="w", mew=0.5,
                           ms=3.5, alpha=0.9, label="measured strokes")
    if handles:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.08), ncol=2,
                  fontsize=7, frameon=False)
    ax.set_xlabel("y across the face (mm)")
    ax.set_ylabel("x from the butt (mm)")
    speeds = sweep["speed_m_s"].unique()
    ax.set_title(f"{racket.racket_id} at {', '.join(f'{s:g}' for s in speeds)} m/s")
    _save(fig, path)
    return fig
