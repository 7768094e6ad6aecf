"""``wristshock racket check R.toml [--model MODEL.json]``: what follows from a racket's
properties, and whether they are possible.

The checks are the library's (:class:`predict.Racket`: impossible values are refused when the
racket is built, the inconsistent are warned with :class:`predict.catalog.RacketWarning`), so
that this command and every ``--racket-file`` apply the same rules; this module only prints
what follows from the properties:

- I_GR about the grip axis by the parallel-axis rule, ``I_GY + M (x_G - x_grip)^2``, against
  the stated one;
- the face centre and the face ellipse the predictor uses;
- the centre of percussion for the grip axis, ``x_c + I_c / (M (x_c - x_grip))``, with the
  default arm (``predict.defaults.ARM_MASS_KG`` at the grip axis), and the reduced mass at the
  face centre, free and with the arm (docs/physics.rst section 2);
- with ``--model``, the node of the first mode on the face's centre line
  (:func:`predict.first_mode_node_mm`).
"""

from __future__ import annotations

import argparse
import math

from wristshock import options

DESCRIPTION = """\
Read a racket's properties from a TOML file (the fields of Table 1, units in the keys; see
the README) and print what follows from them: I_GR by the parallel-axis rule against the
stated value, the face, the centre of percussion with the default arm, the reduced mass at
the face centre, and with --model the first mode's node on the face. Values that are
physically impossible (a centre of mass beyond the length or the face centre, a centre of
percussion beyond the tip, a mass or inertia that is not positive) are refused (exit 2)
naming the key, the value and the rule; values that are only inconsistent (a stated I_GR
that breaks the parallel-axis rule) are warned. Every --racket-file applies the same checks."""


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``racket`` group with ``check`` to the ``wristshock`` parser.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``wristshock`` parser's subcommands.

    Returns
    -------
    argparse.ArgumentParser
        The ``racket check`` parser; its ``func`` is :func:`run_check`.
    """
    group = subparsers.add_parser("racket", help="check a racket described in TOML",
                                  description="A racket of your own, described in TOML.")
    sub = group.add_subparsers(dest="racket_command", metavar="SUBCOMMAND")
    sub.required = True
    check = sub.add_parser("check", help="what follows from a racket's properties; refuses "
                                         "the impossible",
                           description=DESCRIPTION,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
    check.add_argument("file", metavar="R.toml", type=options.input_file(),
                       help="the racket's TOML file")
    check.add_argument("--model", metavar="MODEL.json", type=options.input_file(), default=None,
                       help="a modal model of the racket (wristshock ident): adds the first "
                            "mode's node on the face")
    check.set_defaults(func=run_check)
    return check


def _signed_percent(found: float, expected: float) -> str:
    return f"{100.0 * (found - expected) / expected:+.1f} %"


def describe(racket, model=None) -> list[str]:
    """The lines ``racket check`` prints for ``racket`` (a :class:`predict.Racket`) and the
    optional modal model.

    Parameters
    ----------
    racket : predict.Racket
        The racket, as built (and checked) from its properties.
    model : ident.ModalModel, optional
        A modal model of the racket; None: no line on the first mode's node.

    Returns
    -------
    list of str
        The racket's id, then indented lines (module notes): lengths and positions in mm from
        the butt, masses in g, inertias in g m^2, the face in cm^2, the first mode in Hz.
    """
    from predict import first_mode_node_mm, racket_arm
    from predict.catalog import REDUCED_MASS_TOLERANCE_G
    from predict.defaults import ARM_MASS_KG

    a_m, b_m = racket.face_semi_axes_m
    grip = racket.grip_axis_from_butt_mm
    d_mm = racket.cg_from_butt_mm - grip
    lines = [f"racket {racket.racket_id}" + (f" ({racket.name})" if racket.name else ""),
             f"  length {racket.length_mm:g} mm, mass {racket.mass_g:g} g, centre of mass "
             f"{racket.cg_from_butt_mm:g} mm from the butt, grip axis {grip:g} mm"]
    centre_from = ("as given" if racket.face_centre_from_butt_mm is not None else
                   f"from the reduced mass {racket.reduced_mass_centre_g:g} g at the centre, "
                   "1/M_r = 1/M + b^2/I_GY")
    if racket.face_centre_from_butt_mm is not None and racket.reduced_mass_centre_g is not None:
        # both given: the face centre is used, the stated reduced mass checks it
        derived = racket.reduced_mass_at_face_centre_g
        off_g = racket.reduced_mass_centre_g - derived
        verdict = ("inconsistent: beyond" if abs(off_g) > REDUCED_MASS_TOLERANCE_G
                   else "consistent within")
        centre_from += (f"; the stated reduced mass there, {racket.reduced_mass_centre_g:g} g, "
                        f"against {derived:.1f} g from it ({off_g:+.1f} g, {verdict} "
                        f"{REDUCED_MASS_TOLERANCE_G:g} g); the face centre is used")
    lines.append(f"  face centre {racket.face_centre_mm:.1f} mm from the butt ({centre_from}); "
                 f"face {racket.face_area_cm2:g} cm^2, an ellipse {2 * a_m * 1e3:.0f} x "
                 f"{2 * b_m * 1e3:.0f} mm from {racket.face_centre_mm - a_m * 1e3:.0f} to "
                 f"{racket.face_centre_mm + a_m * 1e3:.0f} mm")
    rule = (f"I_GY + M d^2 = {racket.I_GY_g_m2:g} + {racket.mass_g:g} g x ({d_mm:g} mm)^2 = "
            f"{racket.I_GR_parallel_axis_g_m2:.2f} g m^2")
    if racket.I_GR_g_m2 is None:
        lines.append(f"  I_GR about the grip axis: {rule} (none stated)")
    else:
        off = racket.consistency()
        verdict = "inconsistent: beyond 2 %" if off else "consistent within 2 %"
        lines.append(f"  I_GR about the grip axis: {rule}; stated {racket.I_GR_g_m2:g} g m^2 "
                     f"({_signed_percent(racket.I_GR_g_m2, racket.I_GR_parallel_axis_g_m2)}, "
                     f"{verdict})")
    arm = racket_arm(racket, ARM_MASS_KG)
    cop_mm = arm.centre_of_percussion_m(racket.grip_axis_m) * 1e3
    lines.append(f"  centre of percussion for the grip axis (arm {ARM_MASS_KG:g} kg at {grip:g} "
                 f"mm): {cop_mm:.1f} mm from the butt, {cop_mm - racket.face_centre_mm:+.1f} mm "
                 "from the face centre")
    free = float(racket_arm(racket, 0.0).reduced_mass_kg(racket.face_centre_m)) * 1e3
    held = float(arm.reduced_mass_kg(racket.face_centre_m)) * 1e3
    lines.append(f"  reduced mass at the face centre: {free:.1f} g free, {held:.1f} g with the "
                 "arm")
    if model is not None:
        f1 = float(model.modes["f_hz"].min()) if len(model.modes) else float("nan")
        node = first_mode_node_mm(racket, model)
        if math.isnan(node):
            lines.append(f"  first mode ({f1:.1f} Hz): its shape does not change sign on the "
                         "face's centre line between the model's points")
        else:
            lines.append(f"  first-mode node on the face ({f1:.1f} Hz): {node:.1f} mm from the "
                         f"butt, {node - racket.face_centre_mm:+.1f} mm from the face centre")
    return lines


def run_check(args) -> int:
    """Carry out ``wristshock racket check``; 0 when the racket is possible (warnings, if any,
    on stderr); an impossible one raises (exit 2).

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
        An impossible racket (``predict.catalog.RacketError``), or a ``--model`` of another
        racket.
    """
    import predict

    racket = predict.Racket.from_toml(args.file)
    model = None
    if args.model is not None:
        from ident import ModalModel

        model = ModalModel.load(args.model)
        if model.racket and model.racket.upper() != racket.racket_id.upper():
            raise ValueError(f"--model {args.model}: the modal model is of racket "
                             f"{model.racket!r}, {args.file} describes {racket.racket_id!r}")
    print(f"{args.file}: " + "\n".join(describe(racket, model)))
    findings = racket.consistency()
    print(f"{args.file}: possible" + (
        f"; {len(findings)} inconsistenc{'y' if len(findings) == 1 else 'ies'} (warned): "
        + "; ".join(f.rule.split(":")[0] for f in findings) if findings else "; consistent"))
    return 0
