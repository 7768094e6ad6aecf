"""The report's figures, drawn from the pipeline's results and returned as report blocks.

Each function takes results (:mod:`wristshock.results`, an ``ident.identify.IdentResult``)
and returns :class:`wristshock.report.Figure` blocks, already rendered (PNG at 90 dpi) and
captioned, or None when the data for the figure are missing. The figures of one racket are
drawn by ``ident.plot`` and ``predict.plot`` where those packages have them (stabilization
diagram, FRFs, mode shapes, MAC, Figure 4, face maps); the rest are drawn here.

Conventions: matplotlib ``Figure`` objects made without pyplot (nothing global is touched,
no window opens), a constrained layout; positions on the face in millimetres, x from the
butt along the long axis, y across it; the face maps are drawn with y horizontal and x
vertical, as ``predict.plot.face_map`` does. No numerical module imports this one.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from predict.defaults import SIGNALS
from predict.methods import Method
from wristshock import comparison
from wristshock.report import Figure
from wristshock.report import format_number as _fmt
from wristshock.results import RacketResult, StrokeWaves

RACKET_COLOURS = {"IS-10": "#0969da", "TSL": "#cf222e", "EOS120A": "#1a7f37"}
METHOD_STYLES = {"kawazoe": "-", "convolution": "--", "handarm": "-.", "player": "-"}
WAVEFORM_WINDOW_S = 0.030  # the measured-against-predicted figures show the first 30 ms
DPI = 90


def new_figure(width_in: float = 7.5, height_in: float = 3.6, **subplots: Any):
    """A pyplot-free matplotlib figure with a constrained layout, and its axes.

    Parameters
    ----------
    width_in, height_in : float, optional
        The figure's size in inches (default 7.5 by 3.6).
    **subplots
        Passed to ``matplotlib.figure.Figure.subplots`` (``nrows``, ``ncols``, ``sharex``,
        ``squeeze`` ...); none: one axes.

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : matplotlib.axes.Axes or numpy.ndarray of them
        As ``subplots`` returns them.
    """
    from matplotlib.figure import Figure as MplFigure

    fig = MplFigure(figsize=(width_in, height_in), layout="constrained")
    axes = fig.subplots(**subplots) if subplots else fig.subplots()
    return fig, axes


def readable_log_axis(ax: Any, which: str = "y") -> None:
    """Label a log axis at 1, 2 and 5 of each decade as plain numbers: matplotlib labels only
    the decades, so an axis spanning less than two of them shows one label or none.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Axes with a log-scaled axis.
    which : str, optional
        ``"y"`` (the default) for the vertical axis, anything else for the horizontal one.
    """
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    axis = ax.yaxis if which == "y" else ax.xaxis
    axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))
    axis.set_minor_formatter(NullFormatter())


def block(fig: Any, caption: str) -> Figure:
    """A matplotlib figure rendered into a report block.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure, rendered at once (PNG at :data:`DPI`).
    caption : str
        The block's caption, also its alternative text.

    Returns
    -------
    wristshock.report.Figure
    """
    return Figure.from_matplotlib(fig, caption, dpi=DPI)


# ------------------------------------------------------------------------------ identification
def ident_figures(ident_result) -> list[Figure]:
    """The identification's diagnostic figures, drawn by ``ident.plot``: the stabilization
    diagram, FRF fits (the driving point, the point nearest the tip, one across the face),
    the mode shapes and their auto-MAC. ``ident_result`` is ``ident.identify.IdentResult``.

    Parameters
    ----------
    ident_result : ident.identify.IdentResult
        The identification of one hammer test, with its FRFs and its poles.

    Returns
    -------
    list of wristshock.report.Figure
        The stabilization diagram, the FRFs (each point once), then the mode shapes and the
        auto-MAC when the model has modes.
    """
    from ident import plot as ident_plot

    model = ident_result.model
    racket = model.racket
    figures = [block(ident_plot.plot_stabilization(ident_result), (
        f"{racket}: stabilization diagram of the global RFP fit, the poles of each model order "
        "classified against the previous order, the selected modes as vertical lines."))]
    for response, point in _frfs_to_show(ident_result):
        figures.append(block(ident_plot.plot_frf(ident_result, response, point), (
            f"{racket}: FRF {response}/{point}, measured (H1) against the identified model, "
            "with the coherence (right axis); shaded: outside the band the model was fitted "
            f"over ({ident_result.band_hz[0]:.0f} to {ident_result.band_hz[1]:.0f} Hz), "
            "where the model's curve is an extrapolation.")))
    if model.n_modes:
        figures.append(mode_shapes(model, racket))
        figures.append(block(ident_plot.plot_mac(model), mac_caption(model, racket)))
    return figures


#: an off-diagonal auto-MAC above this is flagged in the caption
MAC_FLAG = 0.5


def mac_caption(model, racket: str) -> str:
    """The auto-MAC figure's caption: what it shows, and each off-diagonal value above
    ``MAC_FLAG`` with the pair of modes and what such a value means.

    Parameters
    ----------
    model : ident.ModalModel
        The identified model; the MAC is of the modal constants of its first response.
    racket : str
        The racket's id, which begins the caption.

    Returns
    -------
    str
        The caption; the pairs above ``MAC_FLAG`` by decreasing MAC, with their frequencies
        in Hz.
    """
    from ident.stabilization import mac_matrix

    response = model.responses[0]
    shapes = np.nan_to_num(model.constants(response).to_numpy(float).T)
    mac = mac_matrix(shapes, shapes)
    i, j = np.triu_indices(len(mac), k=1)
    high = [(mac[a, b], model.f_hz[a], model.f_hz[b]) for a, b in zip(i, j)
            if mac[a, b] > MAC_FLAG]
    text = (f"{racket}: auto-MAC of the identified mode shapes (row {response}): 1 on the "
            "diagonal; an off-diagonal value near 0 says two modes' shapes are distinct on the "
            "measured points.")
    if not high:
        return text + f" No off-diagonal value exceeds {MAC_FLAG:g}."
    pairs = "; ".join(f"{value:.2f} between {fa:.0f} and {fb:.0f} Hz"
                      for value, fa, fb in sorted(high, reverse=True))
    return (f"{text} Off-diagonal values above {MAC_FLAG:g}: {pairs}. Such a pair has nearly "
            "the same shape on these points: the points do not tell the two modes apart (too "
            "few, or where both move alike, as a bending and a torsion mode do on the "
            "centreline), or one is a spurious copy of the other; the frequencies and "
            "damping may still be right, but the modal constants of the pair, and the "
            "predicted response between the points, are less certain than the FRF fit "
            "suggests.")


#: a mode whose largest ``|phi|`` on the centreline is below this fraction of the largest of any
#: mode there is "flat" on it (its node line is the long axis)
FLAT_FRACTION = 0.05


def flat_on_centreline(model) -> list[float]:
    """The frequencies (Hz) of the modes that barely move on the centreline's points.

    Parameters
    ----------
    model : ident.ModalModel
        The identified model; the shapes are those of its first response, the centreline's
        points those at y = 0.

    Returns
    -------
    list of float
        The frequencies (Hz) of the modes whose largest ``|phi|`` there is below
        :data:`FLAT_FRACTION` of any mode's; empty with fewer than two points on the axis.
    """
    shapes = model.mode_shapes(model.responses[0])
    on_axis = [p for p in shapes.index if abs(float(model.points[p].get("y_mm", 0.0))) < 1e-6]
    if len(on_axis) < 2:
        return []
    phi = np.abs(np.nan_to_num(shapes.loc[on_axis].to_numpy(float)))
    largest = phi.max(axis=0)
    return [float(model.f_hz[k]) for k in range(model.n_modes)
            if largest[k] < FLAT_FRACTION * largest.max()]


def mode_shapes(model, racket: str) -> Figure:
    """The mass-normalised mode shapes along the centreline (``ident.plot``), the caption
    naming the modes that are flat there and why.

    Parameters
    ----------
    model : ident.ModalModel
        The identified model.
    racket : str
        The racket's id, which begins the caption.

    Returns
    -------
    wristshock.report.Figure
    """
    from ident import plot as ident_plot

    flat = flat_on_centreline(model)
    why = "" if not flat else (
        f" The modes at {', '.join(f'{f:.1f}' for f in flat)} Hz are flat lines here: they "
        "barely move on the centreline (less than "
        f"{FLAT_FRACTION:.0%} of the largest shape), as a torsion mode does, its node line being "
        "the long axis; they show on the off-axis points (the FRFs across the face) and drive "
        "off-axis impacts only.")
    return block(ident_plot.plot_mode_shapes(model), (
        f"{racket}: mass-normalised mode shapes along the centreline, phi = A_Gj / sqrt(A_GG)."
        + why))


def _frfs_to_show(ident_result) -> list:
    frfs = ident_result.frfs
    points = ident_result.model.points
    pairs = list(dict.fromkeys(zip(frfs.responses, frfs.points)))
    chosen = [pair for pair in pairs if pair[0] == pair[1]][:1]
    others = [pair for pair in pairs if pair not in chosen and pair[1] in points]
    if others:
        chosen.append(max(others, key=lambda pq: float(points[pq[1]]["x_mm"])))
        off_axis = [pq for pq in others if abs(float(points[pq[1]].get("y_mm", 0.0))) > 1.0]
        if off_axis:
            chosen.append(max(off_axis, key=lambda pq: abs(float(points[pq[1]]["y_mm"]))))
    return list(dict.fromkeys(chosen))


# ------------------------------------------------------------------------------ the fit
def fit_profile(r: RacketResult) -> Figure | None:
    """The fit's cost against the damping multiplier (grip: alpha_hh; wrist: alpha_hh alpha_w),
    one line a method with a cost profile; None when no fit kept one.

    Parameters
    ----------
    r : RacketResult
        One racket's results.

    Returns
    -------
    wristshock.report.Figure or None
    """
    profiled = {m: f for m, f in r.fits.items() if f.profile is not None}
    if not profiled:
        return None
    fig, axes = new_figure(7.5, 3.0, ncols=2, sharex=True)
    for i, (method, fit) in enumerate(profiled.items()):
        hand = fit.hand_held_multiplier.value if fit.hand_held_multiplier else None
        wrist = fit.wrist_multiplier.value if fit.wrist_multiplier else None
        for ax, column, best in ((axes[0], "grip_cost", hand),
                                 (axes[1], "wrist_cost", hand * wrist if hand and wrist else None)):
            ax.loglog(fit.profile["total_multiplier"], fit.profile[column], color=f"C{i}",
                      label=method)
            if best:
                ax.axvline(best, color=f"C{i}", lw=0.8, ls=":")
    axes[0].set_title("grip", fontsize=9)
    axes[1].set_title("wrist", fontsize=9)
    axes[0].set_ylabel("sum of squared NRMSE")
    for ax in axes:
        ax.set_xlabel("damping multiplier")
        readable_log_axis(ax, "x")
        readable_log_axis(ax, "y")
    axes[0].legend(fontsize=8)
    return block(fig, (
        f"{r.racket}: the fit's cost over the strokes against the damping multiplier (grip: "
        "zeta'/zeta; wrist: zeta''/zeta), dotted: the fitted values."))


def _variant_label(row: pd.Series) -> str:
    parts = [str(row[c]) for c in ("method", "multipliers") if c in row and pd.notna(row[c])]
    return ", ".join(parts) or "prediction"


def nrmse_boxes(r: RacketResult) -> Figure | None:
    """The wrist NRMSE per stroke of each predictor variant, as box plots.

    Parameters
    ----------
    r : RacketResult
        One racket's results.

    Returns
    -------
    wristshock.report.Figure or None
        One box a method and multipliers (default or fitted); None without metrics or
        without a wrist NRMSE in them.
    """
    m = r.metrics
    if m is None or not len(m) or "nrmse_wrist" not in m.columns:
        return None
    labels = m.apply(_variant_label, axis=1)
    groups = {label: m.loc[labels == label, "nrmse_wrist"].to_numpy(float)
              for label in dict.fromkeys(labels)}
    fig, ax = new_figure(7.0, 3.0)
    import matplotlib

    # `vert` is deprecated from matplotlib 3.11; `orientation` exists from 3.10.
    new_api = tuple(int(p) for p in matplotlib.__version__.split(".")[:2]) >= (3, 10)
    ax.boxplot(list(groups.values()),
               **({"orientation": "horizontal"} if new_api else {"vert": False}))
    ax.set_yticks(range(1, len(groups) + 1), list(groups.keys()), fontsize=8)
    ax.set_xlabel("wrist NRMSE per stroke")
    return block(fig, f"{r.racket}: wrist NRMSE per stroke, each predictor variant.")


# ------------------------------------------------------------------------------ strokes
def stroke_waves(racket: str, w: StrokeWaves) -> Figure:
    """Measured against predicted grip and wrist waveforms of one stroke (Figure 3).

    Parameters
    ----------
    racket : str
        The racket's id, which begins the caption.
    w : StrokeWaves
        The stroke's measured and predicted waveforms (m/s^2, times in s).

    Returns
    -------
    wristshock.report.Figure
        The first 30 ms (:data:`WAVEFORM_WINDOW_S`), times in ms.
    """
    fig, axes = new_figure(7.5, 4.6, nrows=2, sharex=True)
    axes[1].set_xlim(w.t_s[0] * 1e3, min(w.t_s[-1], WAVEFORM_WINDOW_S) * 1e3)
    for ax, measured, name, index in ((axes[0], w.grip_m_s2, "grip", 1),
                                      (axes[1], w.wrist_m_s2, "wrist", 2)):
        ax.plot(w.t_s * 1e3, measured, color="k", lw=1.3, label="measured")
        span = [np.nanmax(np.abs(measured))]
        for i, (label, waves) in enumerate(w.predicted.items()):
            t_pred, pred = waves[0], waves[index]
            style = "--" if Method.CONVOLUTION in label else "-"
            ax.plot(np.asarray(t_pred) * 1e3, pred, style, lw=1.0, color=f"C{i}", label=label)
            if "fitted" in label:
                span.append(np.nanmax(np.abs(pred)))
        # The axis follows the measured signal and the fitted predictions; a default
        # prediction far off leaves it (its error is in the metrics table).
        limit = 1.25 * float(np.nanmax(span))
        if np.isfinite(limit) and limit > 0:
            ax.set_ylim(-limit, limit)
        ax.set_ylabel(f"{name} (m/s^2)")
        ax.axhline(0, color="0.7", lw=0.6)
    axes[0].legend(fontsize=7, ncol=2)
    axes[1].set_xlabel("time from impact (ms)")
    return block(fig, (
        f"{racket}, {w.label}: {_fmt(w.speed_m_s)} m/s at x = {_fmt(w.x_mm, 4)} mm, "
        f"y = {_fmt(w.y_mm)} mm. Measured (black) against predicted grip and wrist "
        "acceleration (first 30 ms; the metrics use the whole window), the analogue of "
        "Kawazoe's Fig. 3. The vertical axes follow the measured signal and the fitted "
        "predictions; a default prediction far off runs out of them."))


def held_out_waves(racket: str, w: StrokeWaves, summary, paper_method: str) -> Figure | None:
    """One stroke measured against the validated (default) method's held-out prediction, and
    the paper's (``paper_method``), at the grip, the wrist and the elbow: the predictions of
    the folds' fits that never saw the stroke, each window where its fold placed it.
    ``summary``: the racket's ``ValidationSummary``; None when it holds no held-out windows of
    the stroke.

    Parameters
    ----------
    racket : str
        The racket's id, which begins the caption.
    w : StrokeWaves
        The stroke (its ``stroke`` label finds its windows; speed and place for the caption).
    summary : ValidationSummary
        The racket's held-out validation, with its ``waves``.
    paper_method : str
        The paper's method, drawn dashed when it is not the validated one and its waves hold
        the stroke.

    Returns
    -------
    wristshock.report.Figure or None
        One panel a signal that is both measured and predicted (m/s^2), the first 30 ms in
        ms.
    """
    default = summary.default_method
    waves = summary.waves.get(default)
    drawn = waves.of(w.stroke) if waves is not None and w.stroke is not None else None
    if drawn is None:
        return None
    t_cut, measured, predicted = drawn
    signals = [s for s in SIGNALS if s in measured and s in predicted]
    fig, axes = new_figure(7.5, 1.9 * len(signals) + 0.6, nrows=len(signals), sharex=True,
                           squeeze=False)
    axes = axes[:, 0]
    t_ms = waves.t_s * 1e3
    paper = summary.waves.get(paper_method) if default != paper_method else None
    paper_drawn = paper.of(w.stroke) if paper is not None else None
    for ax, signal in zip(axes, signals):
        ax.plot(t_ms, measured[signal], color="k", lw=1.3, label="measured")
        ax.plot(t_ms, predicted[signal], color="C0", lw=1.1,
                label=f"{default} (validated), held out")
        if paper_drawn is not None and signal in paper_drawn[2]:
            # the paper's fold placed the stroke a little apart: on this window's clock
            shift_ms = (paper_drawn[0] - t_cut) * 1e3
            ax.plot(t_ms + shift_ms, paper_drawn[2][signal], "--", color="C3", lw=0.9,
                    label=f"{paper_method} (the paper's), held out")
        limit = 1.25 * float(np.nanmax(np.abs(np.r_[measured[signal], predicted[signal]])))
        if np.isfinite(limit) and limit > 0:
            ax.set_ylim(-limit, limit)
        ax.set_ylabel(f"{signal} (m/s^2)")
        ax.axhline(0, color="0.7", lw=0.6)
    axes[0].legend(fontsize=7, ncol=3, loc="upper right")
    axes[-1].set_xlim(t_ms[0], min(t_ms[-1], WAVEFORM_WINDOW_S * 1e3))
    axes[-1].set_xlabel("time from the window's cut at the grip's onset (ms)")
    return block(fig, (
        f"{racket}, {w.label}: {_fmt(w.speed_m_s)} m/s at x = {_fmt(w.x_mm, 4)} mm, "
        f"y = {_fmt(w.y_mm)} mm. Measured (black) against the validated method {default}, "
        "predicted by the fit of the folds that did not hold this stroke (held out, as the "
        f"verdict scores it), and the paper's method {paper_method} held out the same way "
        "(dashed; it predicts no elbow); the analogue of Kawazoe's Fig. 3 with the elbow. "
        "First 30 ms; the metrics use the whole window. The vertical axes follow the measured "
        "signal and the validated prediction; a prediction far off runs out of them."))


def metrics_over_face(results: Sequence[RacketResult]) -> Figure | None:
    """NRMSE of the grip and the wrist per stroke over the face, one column a racket (the
    primary method, fitted).

    Parameters
    ----------
    results : sequence of RacketResult
        The rackets; those without metrics or strokes are left out.

    Returns
    -------
    wristshock.report.Figure or None
        None when no racket has both, or the metrics have no grip or wrist NRMSE.
    """
    usable = [r for r in results if r.metrics is not None and len(r.metrics)
              and r.strokes is not None and "stroke" in r.strokes.columns]
    columns = set().union(*(r.metrics.columns for r in results
                            if r.metrics is not None and len(r.metrics)))
    signals = [s for s in ("grip", "wrist") if f"nrmse_{s}" in columns]
    if not usable or not signals or "stroke" not in columns:
        return None
    fig, axes = new_figure(7.5, 2.7 * len(signals) + 0.4, nrows=len(signals),
                           ncols=len(usable), sharex=True, sharey=True, squeeze=False)
    for col, r in enumerate(usable):
        joined = r.primary_fitted_metrics.merge(r.strokes[["stroke", "x_mm", "y_mm"]],
                                                on="stroke", how="inner")
        for row, signal in enumerate(signals):
            ax = axes[row][col]
            sc = ax.scatter(joined["y_mm"], joined["x_mm"] - (r.face_centre_mm or 0.0),
                            c=joined[f"nrmse_{signal}"], cmap="viridis", s=18, vmin=0, vmax=1)
            ax.set_title(f"{r.racket}, {signal}", fontsize=9)
            if row == len(signals) - 1:
                ax.set_xlabel("y (mm)")
        axes[0][0].set_ylabel("x from face centre (mm)")
    fig.colorbar(sc, ax=axes.ravel().tolist(), label="NRMSE (1 = no better than zero)")
    return block(fig, (
        "NRMSE of the grip and the wrist per stroke over the face, the method written to "
        "fit.json with its fitted multipliers."))


# ------------------------------------------------------------------------------ the face
def figure4(r: RacketResult) -> Figure | None:
    """Predicted wrist waveforms for impacts along the long axis (``predict.plot.figure4``),
    the fitted predictor without its wrist gain.

    Parameters
    ----------
    r : RacketResult
        One racket's results: the sweep's predictor, else the primary one; at the profile's
        speed, else 30 m/s.

    Returns
    -------
    wristshock.report.Figure or None
        None without a predictor.
    """
    p = r.sweep_predictor if r.sweep_predictor is not None else r.predictor
    if p is None:
        return None
    from predict import plot as predict_plot

    speed = r.profile.speed_m_s if r.profile is not None else 30.0
    if p.method in (Method.HANDARM, Method.PLAYER):
        fig = predict_plot.figure4_of(p, speed_m_s=speed)
        how = r.sweep_method or p.method
    else:
        fig = predict_plot.figure4(p.racket, p.held_model, speed_m_s=speed, method=p.method,
                                   **p.knobs.stroke_options())
        how = f"{p.method} method, fitted multipliers, no wrist gain"
    return block(fig, (
        f"{r.racket}: predicted wrist acceleration for impacts along the long axis at "
        f"{speed:g} m/s ({how}), the analogue of Kawazoe's Fig. 4."))


def axis_profile(r: RacketResult) -> Figure | None:
    """Wrist peak-to-peak against impact location along the long axis (Figure 5), with the
    measured strokes near the axis drawn on it.

    Parameters
    ----------
    r : RacketResult
        One racket's results; the used strokes within 30 mm of the axis are drawn.

    Returns
    -------
    wristshock.report.Figure or None
        Positions in mm from the butt, peak-to-peak in m/s^2 on a log scale; None without a
        profile.
    """
    p = r.profile
    if p is None:
        return None
    fig, ax = new_figure(7.5, 4.0)
    for i, (label, pp) in enumerate(p.pp.items()):
        style = METHOD_STYLES.get(label.split(",")[0], "-")
        ax.plot(p.x_mm, pp, style, color=f"C{i}", label=f"predicted, {label}, {p.speed_m_s:g} m/s")
        gain = p.gains.get(label, 1.0)
        if gain != 1.0:
            ax.plot(p.x_mm, gain * np.asarray(pp), ":", color=f"C{i}", lw=1.0,
                    label=f"x fitted wrist gain {_fmt(gain)}")
    used = r.used_strokes
    if used is not None and {"x_mm", "wrist_pp_m_s2"} <= set(used.columns):
        near_axis = used[np.abs(used.get("y_mm", 0.0)) <= 30.0]
        if len(near_axis):
            speeds = near_axis["speed_m_s"].to_numpy(float) if "speed_m_s" in near_axis else None
            sc = ax.scatter(near_axis["x_mm"], near_axis["wrist_pp_m_s2"], c=speeds,
                            cmap="plasma", s=22, edgecolor="k", linewidth=0.4, zorder=3,
                            label="measured strokes, |y| <= 30 mm")
            if speeds is not None:
                fig.colorbar(sc, ax=ax, label="measured speed (m/s)")
            if "wrist_pp_pred_m_s2" in near_axis.columns:
                ax.scatter(near_axis["x_mm"], near_axis["wrist_pp_pred_m_s2"], facecolor="none",
                           edgecolor="0.3", s=22, zorder=2,
                           label="predicted for those strokes (fitted)")
    if r.face_centre_mm:
        ax.axvline(r.face_centre_mm, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("impact location x from the butt (mm)")
    ax.set_ylabel("wrist peak-to-peak (m/s^2)")
    ax.set_yscale("log")
    readable_log_axis(ax)
    ax.legend(fontsize=7)
    return block(fig, (
        f"{r.racket}: wrist peak-to-peak against impact location, predicted along the long "
        f"axis at {p.speed_m_s:g} m/s with each method's fitted multipliers (the analogue of "
        "Kawazoe's Fig. 5; with a fit, the wrist's fitted transmission phase is applied to its "
        "first-mode band; dotted: times the fitted wrist gain), with the measured strokes near "
        "the axis drawn on it (colour: their speed, which differs from the curve's; hollow: the "
        "prediction with gain for each of those strokes at its own speed and place). Log scale; "
        "the vertical dotted line is the face centre."))


_FACE_MAPS = (("wrist_pp_m_s2", "wrist peak-to-peak"), ("cor", "coefficient of restitution"))


def face_maps(r: RacketResult) -> list[Figure]:
    """The face maps of the sweep (``predict.plot.face_map``): the wrist peak-to-peak with the
    sweet spots, the COR with its largest value; the measured strokes' locations on both.

    Parameters
    ----------
    r : RacketResult
        One racket's results.

    Returns
    -------
    list of wristshock.report.Figure
        One a column of the sweep that there is; empty without a sweep or a racket.
    """
    sw = r.sweep
    if sw is None or sw.empty or r.racket_spec is None:
        return []
    from predict import plot as predict_plot

    speed = sw["speed_m_s"].iloc[0] if "speed_m_s" in sw.columns else float("nan")
    strokes = (r.strokes if r.strokes is not None and {"x_mm", "y_mm"} <= set(r.strokes.columns)
               else None)
    how = r.sweep_method or "the fitted multipliers"
    out = []
    for column, words in _FACE_MAPS:
        if column not in sw:
            continue
        # the sweet spots belong on the wrist map; the COR map marks only its own best point
        marks = predict_plot.FACE_MARKS if column == "wrist_pp_m_s2" else ("cor",)
        fig = predict_plot.face_map(r.racket_spec, sw, r.spots, column=column, strokes=strokes,
                                    marks=marks)
        out.append(block(fig, (
            f"{r.racket}: {words} over the face swept at {_fmt(speed)} m/s by the method "
            f"{how}; {'the sweet spots' if column == 'wrist_pp_m_s2' else 'its largest value'} "
            "marked; black dots: where the measured strokes hit. The "
            "map covers the measured area inside the face (the ellipse) only: an impact's "
            "modal constants are interpolated between the hammer test's measured points, and "
            "beyond the outermost of them the predictor would extrapolate, so it does not "
            "answer there.")))
    return out


def rackets_along_axis(rackets: Sequence[comparison.RacketData]) -> Figure | None:
    """COR, rebound power and wrist peak-to-peak of every racket along the long axis, from
    the face centre; None with fewer than two rackets that have a swept axis.

    Parameters
    ----------
    rackets : sequence of comparison.RacketData
        The rackets; those without a sweep or a face centre are left out.

    Returns
    -------
    wristshock.report.Figure or None
        One panel a quantity that every such sweep has, from -120 to +120 mm about the face
        centre; None also when no quantity is common to them.
    """
    usable = [r for r in rackets if r.sweep is not None and not r.sweep.empty
              and r.face_centre_mm is not None]
    if len(usable) < 2:
        return None
    quantities = [q for q in ("cor", "rebound_power", "wrist_pp_m_s2")
                  if all(q in r.sweep for r in usable)]
    if not quantities:
        return None
    fig, axes = new_figure(3.0 * len(quantities), 3.2, ncols=len(quantities), squeeze=False)
    dx = np.linspace(-120, 120, 121)
    for ax, q in zip(axes[0], quantities):
        for r in usable:
            ax.plot(dx, comparison.centreline(r.sweep, r.face_centre_mm, q, dx),
                    color=RACKET_COLOURS.get(r.racket), label=r.racket)
        title, unit = _ALONG_AXIS[q]
        ax.set_title(title, fontsize=9)
        ax.set_ylabel(unit)
        ax.set_xlabel("x from face centre (mm)")
    axes[0][0].legend(fontsize=8)
    return block(fig, (
        "The rackets along the long axis of the face (y = 0), from the sweeps: the coefficient "
        "of restitution (ball and racket), the rebound power (the ball's rebound speed over its "
        "incident speed, the racket at rest) and the predicted wrist peak-to-peak."))


#: the along-axis panels: title and axis label (a ratio has no unit)
_ALONG_AXIS = {"cor": ("coefficient of restitution", "COR (ratio)"),
               "rebound_power": ("rebound power", "rebound / incident speed"),
               "wrist_pp_m_s2": ("wrist peak-to-peak", "wrist peak-to-peak (m/s^2)")}


__all__ = ["METHOD_STYLES", "RACKET_COLOURS", "axis_profile", "block", "face_maps", "figure4",
           "fit_profile", "flat_on_centreline", "held_out_waves", "ident_figures",
           "metrics_over_face", "mode_shapes", "new_figure", "nrmse_boxes",
           "rackets_along_axis", "readable_log_axis", "stroke_waves"]
