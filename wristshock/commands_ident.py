"""Subcommands of ``wristshock`` (group: ident): modal identification of a hammer test."""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import numpy as np

from wristshock import options

#: the figures ``--plots DIR`` writes (``ident.plot.write_all``)
PLOTS = ("frf_*.png", "stabilization.png", "mode_shapes.png", "mac.png")


def register(subparsers) -> None:
    """Add this group's subcommands to the ``wristshock`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``wristshock`` parser's subcommands; ``ident`` is added, its ``func``
        :func:`run_ident`.
    """
    p = subparsers.add_parser(
        "ident",
        help="modal identification of a hammer test (or of UFF 58 FRFs) into MODEL.json",
        parents=[options.output("MODEL.json", "the modal model to write"),
                 options.identification(), options.hits(), options.progress()],
        description=(
            "Find and check the hammer hits, form H1 FRFs, fit a global rational-fraction "
            "polynomial over model orders, select the stable physical modes, fit the modal "
            "constants and write MODEL.json (format wristshock-modal/1). RECORDING is a "
            "hammer_test MCAP file or a UFF file (.uff/.unv) of FRFs (dataset 58)."
        ),
    )
    p.add_argument("recording", metavar="RECORDING", type=options.input_file(),
                   help="hammer_test MCAP recording or UFF 58 FRF file")
    p.add_argument("--plots", metavar="DIR", default=None,
                   type=options.output_file(folder=True, writes=PLOTS),
                   help="also write the FRF, stabilization, mode-shape and MAC figures into DIR")
    p.add_argument("--uff", metavar="PREFIX", default=None,
                   type=options.output_file(names=_uff_paths),
                   help="also write PREFIX_modes.uff (UFF 55) and PREFIX_frfs.uff (UFF 58)")
    p.set_defaults(func=run_ident)


def _summary(model, n_fit_lines: int | None = None) -> str:
    """The table of modes and the identification's figures; ``n_fit_lines``: the frequency
    lines of the fitted band (for the note on a capped ``--max-order``)."""
    from ident.model import interval_text

    lines = []
    header = f"{'mode':>4} {'f_hz':>10} {'95% CI f_hz':>23} {'zeta_%':>8} {'95% CI zeta_%':>17}"
    mpc_cols = [c for c in model.modes.columns if c.startswith("mpc_")]
    header += "".join(f" {c:>8}" for c in mpc_cols)
    lines.append(header)
    for k, row in model.modes.iterrows():
        # a null interval (fewer than two hits a point) prints as n/a (ident.model)
        f_ci = interval_text(row['f_ci95_lo_hz'], row['f_ci95_hi_hz'], ".3f")
        z_ci = interval_text(row['zeta_ci95_lo'], row['zeta_ci95_hi'], ".4f", scale=100)
        line = (f"{k + 1:>4} {row['f_hz']:>10.3f} {f_ci:>23} "
                f"{100 * row['zeta']:>8.4f} {z_ci:>17}")
        line += "".join(f" {row[c]:>8.4f}" for c in mpc_cols)
        lines.append(line)
    hits = model.quality.get("hits")
    if hits:
        rejected = ", ".join(f"{k} {v}" for k, v in hits["rejected"].items() if v) or "none"
        lines.append(f"hits: {hits['used']} used of {hits['detected']}; rejected: {rejected}")
    corr = model.quality.get("frf_correlation", [])
    if corr:
        worst = min(corr, key=lambda c: c["frac"])
        lines.append(f"FRF fit: worst correlation {worst['frac']:.4f} "
                     f"({worst['response']}/{worst['point']}) of {len(corr)} FRFs")
    check = model.quality.get("missing_mode_check", {})
    if check.get("modes_rescued_by_residual_hz"):
        lines.append("modes kept by the residual check (stable in frequency and damping, not "
                     "in vector): " + ", ".join(
                         f"{f:.1f} Hz" for f in check["modes_rescued_by_residual_hz"]))
    if model.quality.get("intervals", {}).get("note"):
        lines.append(model.quality["intervals"]["note"])
    if check.get("advice"):
        lines.append(f"missing-mode check: {check['advice']}")
    prov = model.provenance
    lines.append(f"band {prov['band_hz'][0]:g}-{prov['band_hz'][1]:g} Hz, max order "
                 f"{prov['max_order']}, {model.n_modes} modes")
    if n_fit_lines is not None:
        note = _order_cap_note(prov, n_fit_lines)
        if note:
            lines.append(note)
    return "\n".join(lines)


def _order_cap_note(prov: dict, n_lines: int) -> str | None:
    """The line that says ``--max-order`` was capped, at what and why (None if it was not)."""
    asked = prov.get("requested_max_order")
    used = prov.get("max_order")
    if asked is None or used is None or int(asked) <= int(used):
        return None
    lo, hi = prov.get("fit_band_hz", prov["band_hz"])
    return (f"note: --max-order {asked} was capped at {used}: the fitted band {lo:g}-{hi:g} Hz "
            f"holds {n_lines} frequency lines, and an order above half of them would have more "
            "unknowns than equations; orders far above twice the modes in the band only add "
            "spurious poles (default 60)")


def _uff_paths(prefix: str) -> tuple[Path, Path]:
    """``PREFIX_modes.uff`` (UFF 55) and ``PREFIX_frfs.uff`` (UFF 58)."""
    prefix = Path(prefix)
    return (prefix.with_name(prefix.name + "_modes.uff"),
            prefix.with_name(prefix.name + "_frfs.uff"))


def run_ident(args: argparse.Namespace) -> int:
    """Run ``wristshock ident``: write MODEL.json (and the ``--uff`` files and ``--plots``).

    Prints the table of modes and the identification's figures, then each file written.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    int
        The exit status (0).

    Raises
    ------
    ValueError
        No stable mode in the band (nothing is written), or a recording that cannot be
        identified.
    """
    from ident.identify import UFF_SUFFIXES, identify_detailed

    # every output was checked before the identification (minutes on a real hammer test):
    # wristshock.cli.check_files, by the options' types
    hit_settings = options.hit_settings_of(args)
    if hit_settings is not None and Path(args.recording).suffix.lower() in UFF_SUFFIXES:
        warnings.warn(f"{args.recording}: a UFF file holds FRFs, not hits: the options of the "
                      "hits, records and windows do not apply to it", stacklevel=2)
    result = identify_detailed(args.recording, band_hz=args.band, max_order=args.max_order,
                               progress=not args.no_progress, hit_settings=hit_settings)
    if result.model.n_modes == 0:
        band = result.model.provenance.get("band_hz")
        raise ValueError(f"{args.recording}: no stable mode found in the band {band} Hz at "
                         f"orders up to {result.model.provenance.get('max_order')}; nothing "
                         "written (try a wider --band or a higher --max-order)")
    out = result.model.save(args.output)
    lo, hi = result.model.provenance.get("fit_band_hz", result.band_hz)
    freq_hz = result.frfs.freq_hz
    print(_summary(result.model, int(np.count_nonzero((freq_hz >= lo) & (freq_hz <= hi)))))
    print(f"wrote {out}")
    if args.uff:
        from ident.uff import write_frfs, write_modes

        modes_path, frfs_path = _uff_paths(args.uff)
        if result.model.n_modes:
            print(f"wrote {write_modes(modes_path, result.model)}")
        print(f"wrote {write_frfs(frfs_path, result.frfs, points=result.model.points, band_hz=result.band_hz)}")
    if args.plots:
        from ident import plot

        for path in plot.write_all(result, args.plots):
            print(f"wrote {path}")
    sys.stdout.flush()
    return 0
