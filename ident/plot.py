"""Figures a modal engineer looks at: FRF with coherence and the fit, stabilization diagram,
mode shapes along the racket, MAC matrix. Matplotlib with the Agg backend, files written
atomically (temporary name in the same folder, then renamed)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ident.stabilization import mac_matrix
from recordings.files import atomic_path


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    path = Path(path)
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=110)
    finally:
        _plt().close(fig)
    return path


def plot_frf(result, response: str, point: str, ax=None):
    """Magnitude of one measured FRF, the synthesized fit over the band, and the coherence.

    Parameters
    ----------
    result : IdentResult
        An identification (:func:`ident.identify.identify_detailed`).
    response : str
        The FRF's response point id.
    point : str
        The FRF's force point id.
    ax : matplotlib.axes.Axes, optional
        The axes to draw in; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure: ``|H|`` in the data's unit (m/s^2/N for accelerance) over frequency in
        Hz, the model's natural frequencies as lines, the lines outside the reported band
        shaded, the coherence (0 to 1) on a right axis.
    """
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(8, 4.5))
    else:
        fig = ax.figure
    frfs = result.frfs
    i = frfs.index(response, point)
    unit = {"accelerance": "m/s$^2$/N", "mobility": "m/s/N", "receptance": "m/N"}[frfs.kind]
    ax.semilogy(frfs.freq_hz, np.abs(frfs.frf[i]), color="0.3", lw=0.8, label="measured")
    fit = result.constants
    if fit is not None:
        j = [k for k, (r, p) in enumerate(zip(fit.responses, fit.points))
             if r == response and p == point][0]
        frac = fit.correlation["frac"].iloc[j]
        ax.semilogy(fit.freq_hz, np.abs(fit.synthesized[j]), color="C3", lw=1.0,
                    label=f"model (correlation {frac:.4f})")
        for f in result.model.f_hz:
            ax.axvline(f, color="C0", lw=0.5, alpha=0.5)
    right = min(frfs.freq_hz[-1], 1.3 * result.band_hz[1])
    ax.set_xlim(0, right)
    # outside the fitted band the model is an extrapolation: shaded, so no one reads it as fit
    lo, hi = (float(f) for f in result.band_hz)
    ax.axvspan(0, lo, color="0.88", zorder=0, lw=0)
    ax.axvspan(hi, max(right, hi), color="0.88", zorder=0, lw=0,
               label=f"outside the fitted band ({lo:.0f} to {hi:.0f} Hz)")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"|H| ({unit})")
    ax.set_title(f"FRF {response}/{point}")
    ax.legend(loc="upper left", fontsize=8)
    if frfs.coherence is not None:
        ax2 = ax.twinx()
        ax2.plot(frfs.freq_hz, frfs.coherence[i], color="C2", lw=0.6, alpha=0.7)
        ax2.set_ylim(0, 1.05)
        ax2.set_ylabel("coherence", color="C2")
    return fig


def plot_stabilization(result, ax=None):
    """The stabilization diagram: poles per order over the RMS of all FRFs in the band.

    Poles stable in frequency and vector (``s``, ``fv``) filled, those stable in frequency
    (``f``, ``fd``) hollow, new ones crosses; selected modes lines, the missing-mode check's
    unexplained peaks dashed.

    Parameters
    ----------
    result : IdentResult
        An identification (:func:`ident.identify.identify_detailed`).
    ax : matplotlib.axes.Axes, optional
        The axes to draw in; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure: model order over frequency in Hz, across the reported band.
    """
    plt = _plt()
    if ax is None:
        fig, ax = plt.subplots(figsize=(9, 5))
    else:
        fig = ax.figure
    d = result.rfp.diagram_
    styles = {"new": ("x", "0.6"), "f": ("o", "0.6"), "fd": ("s", "C1"), "fv": ("^", "C0"),
              "s": ("o", "C3")}
    labels = {"new": "new", "f": "stable f", "fd": "stable f, zeta", "fv": "stable f, vector",
              "s": "stable"}
    for status, (marker, color) in styles.items():
        sel = d[d["status"] == status]
        if len(sel):
            if marker == "x":
                ax.scatter(sel["f_hz"], sel["order"], marker=marker, s=14, c=color,
                           label=labels[status], linewidths=0.8)
            else:
                filled = status in ("s", "fv")
                ax.scatter(sel["f_hz"], sel["order"], marker=marker, s=14,
                           facecolors=color if filled else "none", edgecolors=color,
                           label=labels[status], linewidths=0.8)
    for f in result.model.f_hz:
        ax.axvline(f, color="C3", lw=0.6, alpha=0.4)
    missing = getattr(result, "missing", None)
    for i, f in enumerate(missing.unexplained_hz if missing is not None else []):
        ax.axvline(f, color="k", ls="--", lw=0.9,
                   label="residual peak no mode explains" if i == 0 else None)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("model order")
    ax.set_xlim(*result.band_hz)
    ax.legend(loc="lower right", fontsize=8)
    ax2 = ax.twinx()
    frfs = result.frfs.band(result.band_hz)
    ax2.semilogy(frfs.freq_hz, np.sqrt(np.mean(np.abs(frfs.frf) ** 2, axis=0)), color="0.5", lw=0.6)
    ax2.set_yticks([])
    ax.set_title("stabilization diagram (RMS of all FRFs behind)")
    return fig


def plot_mode_shapes(model, response: str | None = None, ax=None):
    """Mass-normalised mode shapes of the centreline points (y = 0) along the racket.

    Parameters
    ----------
    model : ModalModel
        The modal model.
    response : str or None, optional
        The response row whose driving point scales the shapes; None (default): the first
        of ``model.responses``.
    ax : matplotlib.axes.Axes, optional
        The axes to draw in; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure: phi in 1/sqrt(kg) over x from the butt in mm, one line a mode (every
        point when fewer than two lie on the centreline).
    """
    plt = _plt()
    response = response or model.responses[0]
    shapes = model.mode_shapes(response)
    if ax is None:
        fig, ax = plt.subplots(figsize=(8, 4.5))
    else:
        fig = ax.figure
    x = np.array([model.points[p]["x_mm"] for p in shapes.index])
    y = np.array([model.points[p].get("y_mm", 0.0) for p in shapes.index])
    on_axis = np.abs(y) < 1e-6
    order = np.argsort(x)
    order = order[on_axis[order]] if on_axis.sum() >= 2 else order
    for k in range(model.n_modes):
        phi = shapes[k].to_numpy(float)
        ax.plot(x[order], phi[order], marker="o", ms=3, label=f"{model.f_hz[k]:.1f} Hz")
    ax.axhline(0, color="0.5", lw=0.5)
    ax.set_xlabel("x from the butt (mm)")
    ax.set_ylabel(r"$\phi$ (1/$\sqrt{kg}$)")
    ax.set_title(f"mode shapes (row {response})")
    ax.legend(fontsize=7, ncol=2)
    return fig


def plot_mac(model, response: str | None = None, ax=None):
    """Auto-MAC of the identified mode shapes.

    Parameters
    ----------
    model : ModalModel
        The modal model.
    response : str or None, optional
        The response row whose modal constants are the shapes; None (default): the first of
        ``model.responses``.
    ax : matplotlib.axes.Axes, optional
        The axes to draw in; default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure: the MAC (0 to 1) of every pair of modes, labelled by frequency in Hz.
    """
    plt = _plt()
    response = response or model.responses[0]
    shapes = model.constants(response).to_numpy(float).T
    m = mac_matrix(shapes, shapes)
    if ax is None:
        fig, ax = plt.subplots(figsize=(5.5, 4.8))
    else:
        fig = ax.figure
    im = ax.imshow(m, vmin=0, vmax=1, cmap="viridis")
    labels = [f"{f:.0f}" for f in model.f_hz]
    ax.set_xticks(range(len(labels)), labels, rotation=90, fontsize=7)
    ax.set_yticks(range(len(labels)), labels, fontsize=7)
    for i in range(m.shape[0]):
        for j in range(m.shape[1]):
            ax.text(j, i, f"{m[i, j]:.2f}", ha="center", va="center", fontsize=6,
                    color="w" if m[i, j] < 0.5 else "k")
    fig.colorbar(im, ax=ax)
    ax.set_title(f"auto-MAC (row {response})")
    return fig


def write_all(result, directory) -> list[Path]:
    """All figures of one identification into ``directory``; returns the paths written.

    Parameters
    ----------
    result : IdentResult
        An identification (:func:`ident.identify.identify_detailed`).
    directory : str or os.PathLike
        The folder to write to (made when missing).

    Returns
    -------
    list of pathlib.Path
        The PNG files: ``frf_<response>_<point>.png`` for every FRF of the model's
        responses (the first response's driving point first), ``stabilization.png`` and,
        when the model has modes, ``mode_shapes.png`` and ``mac.png`` (first response).
    """
    directory = Path(directory)
    out = []
    model = result.model
    response = model.responses[0]
    driving = response if response in result.frfs.points else result.frfs.points[0]
    out.append(_save(plot_frf(result, response, driving), directory / f"frf_{response}_{driving}.png"))
    for r in model.responses:
        for p in dict.fromkeys(result.frfs.points):
            if (r, p) != (response, driving):
                out.append(_save(plot_frf(result, r, p), directory / f"frf_{r}_{p}.png"))
    out.append(_save(plot_stabilization(result), directory / "stabilization.png"))
    if model.n_modes:
        out.append(_save(plot_mode_shapes(model, response), directory / "mode_shapes.png"))
        out.append(_save(plot_mac(model, response), directory / "mac.png"))
    return out
