"""The options that several commands share, as argparse parent parsers.

A command lists the groups it takes (``parents=[options.racket(), options.multipliers()]``),
so an option is spelled, checked and explained once. Defaults are never written here: the
model's come from ``predict.defaults`` (the module the library reads too), the multiplier
fit's from ``predict.validation.FitOptions``, the pipeline's own (the speed of the sweep)
from the fields of ``wristshock.pipeline.Settings``; the help shows them with
``%(default)s``, so ``--help`` says the value that is used.
"""

from __future__ import annotations

import argparse
import math
import os
import re
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path


def _parser() -> argparse.ArgumentParser:
    return argparse.ArgumentParser(add_help=False)


# ------------------------------------------------------------------ files read and written
class FileOption:
    """The ``type`` of an option that names a file or a folder: argparse turns the text into a
    ``Path`` through it, and it says what the command does there, so that ``wristshock.cli``
    checks every file option of every command in one place before the command runs
    (:func:`file_options`): each output can be written, and none is one of the inputs."""

    def __call__(self, text: str) -> Path | None:
        return Path(text)

    def __repr__(self) -> str:  # argparse names the type in its messages
        return type(self).__name__


class InputFile(FileOption):
    """A file (or, with ``reads``, a folder) that the command reads.

    ``reads``: the names (globs, relative to the folder, ``*`` within one folder level) of
    the files read in a folder; ``none``: a text that means "no file here" (the option's
    value is then None), as ``-`` in ``report --racket-file``.
    """

    def __init__(self, *, reads: Sequence[str] = (), none: str | None = None):
        self.reads = tuple(reads)
        self.none = none

    def __call__(self, text: str) -> Path | None:
        return None if self.none is not None and text == self.none else Path(text)

    def paths(self, value: Path) -> list[Path]:
        """The existing files this value names (a missing one is its command's error).

        Parameters
        ----------
        value : pathlib.Path
            The option's value.

        Returns
        -------
        list of pathlib.Path
            With ``reads``: the files in the folder ``value`` that ``reads`` names (none when
            ``value`` is not a folder); else ``value`` itself when it is a file, else none.
        """
        if self.reads:
            return _matching(value, self.reads) if value.is_dir() else []
        return [value] if value.is_file() else []


class OutputFile(FileOption):
    """A file (or, with ``folder``, a folder) that the command writes.

    ``names``: the files written for a value (default: the value itself), as ``ident
    --uff PREFIX`` writes ``PREFIX_modes.uff`` and ``PREFIX_frfs.uff``. ``folder``: the value
    is a folder, always (True) or when the option of that name is set (``synth --all``);
    ``writes`` the names (globs as in :class:`InputFile`) of the files written in it.
    """

    def __init__(self, *, names: Callable[[Path], Sequence[Path]] | None = None,
                 folder: bool | str = False, writes: Sequence[str] = ()):
        self.names = names
        self.folder = folder
        self.writes = tuple(writes)

    def is_folder(self, args: argparse.Namespace) -> bool:
        """Whether the value is a folder for the command that ``args`` runs.

        Parameters
        ----------
        args : argparse.Namespace
            The parsed options (read when ``folder`` names one of them).

        Returns
        -------
        bool
            ``folder`` itself when it is a bool, else whether the option it names is set.
        """
        return bool(getattr(args, self.folder)) if isinstance(self.folder, str) \
            else bool(self.folder)

    def files(self, value: Path, args: argparse.Namespace) -> list[Path]:
        """The files this value names (those of a folder: that exist, by ``writes``).

        Parameters
        ----------
        value : pathlib.Path
            The option's value.
        args : argparse.Namespace
            The parsed options (:meth:`is_folder`).

        Returns
        -------
        list of pathlib.Path
            For a folder, its existing files that ``writes`` names (none when ``value`` is
            not a folder); else ``names(value)``, or ``value`` itself without ``names``.
        """
        if self.is_folder(args):
            return _matching(value, self.writes) if value.is_dir() else []
        return list(self.names(value)) if self.names is not None else [value]


_REST_ROLE = re.compile(r":(?:func|mod|class|meth|data|attr|doc|ref):`~?([^`]+)`")


def plain_text(text: str) -> str:
    """A module docstring's paragraph as plain ``--help`` text: reST literals and roles
    (double backquotes, ``:func:`x```) reduced to their words.

    Parameters
    ----------
    text : str
        The paragraph, reST.

    Returns
    -------
    str
        ``text`` with every ``:func:``, ``:mod:``, ``:class:``, ``:meth:``, ``:data:``,
        ``:attr:``, ``:doc:`` and ``:ref:`` role replaced by its target's name and every
        double backquote removed.
    """
    return _REST_ROLE.sub(r"\1", text).replace("``", "")


def _matching(folder: Path, patterns: Sequence[str]) -> list[Path]:
    """The existing files in ``folder`` that ``patterns`` name (globs relative to it)."""
    return [path for pattern in patterns for path in folder.glob(pattern) if path.is_file()]


def input_file(**kwargs) -> InputFile:
    """The ``type`` of an option naming a file the command reads (:class:`InputFile`).

    Parameters
    ----------
    **kwargs
        :class:`InputFile`'s arguments: ``reads`` (globs, for a folder) and ``none`` (the
        text that means no file).

    Returns
    -------
    InputFile
    """
    return InputFile(**kwargs)


def output_file(**kwargs) -> OutputFile:
    """The ``type`` of an option naming a file the command writes (:class:`OutputFile`).

    Parameters
    ----------
    **kwargs
        :class:`OutputFile`'s arguments: ``names``, ``folder`` and ``writes``.

    Returns
    -------
    OutputFile
    """
    return OutputFile(**kwargs)


# ------------------------------------------------------------------ numbers and their rules
class Number:
    """The ``type`` of a numeric option with the rule its values follow: argparse turns the
    text into a number through it (a text that is not one is argparse's error), and
    ``wristshock.cli.check_values`` checks the rule before the command runs, naming the option
    (``--n-boot``), not the library's argument (``n_boot``).

    ``kind``: ``float`` (finite) or ``int``; ``low``/``high``: the bounds, excluded with
    ``low_open``/``high_open``; ``rising``: the names of the values of one option that must
    rise (``("LO", "HI")`` for ``--band LO HI``); ``unit`` follows the bounds, ``why`` the rule
    (``0 = free racket``).
    """

    def __init__(self, kind: type = float, *, low: float | None = None,
                 high: float | None = None, low_open: bool = False, high_open: bool = False,
                 rising: Sequence[str] = (), unit: str = "", why: str = ""):
        self.kind, self.low, self.high = kind, low, high
        self.low_open, self.high_open, self.rising = low_open, high_open, tuple(rising)
        self.unit, self.why = unit, why

    def __call__(self, text: str):
        return self.kind(text)

    def __repr__(self) -> str:  # argparse names the type in "invalid ... value"
        return "integer" if self.kind is int else "number"

    @property
    def rule(self) -> str:
        """The rule in words: ``a finite number > 0 and <= 80 m/s``, ``an integer >= 20``."""
        def shown(bound):
            return f"{int(bound)}" if self.kind is int else f"{bound:g}"

        bounds = []
        if self.low is not None:
            bounds.append(f"{'>' if self.low_open else '>='} {shown(self.low)}")
        if self.high is not None:
            bounds.append(f"{'<' if self.high_open else '<='} {shown(self.high)}")
        text = "an integer" if self.kind is int else "a finite number"
        if bounds:
            text += " " + " and ".join(bounds) + (f" {self.unit}" if self.unit else "")
        return text + (f" ({self.why})" if self.why else "")

    def problem(self, values) -> str | None:
        """What is wrong with the values given (one, or a list for ``nargs``), or None.

        Parameters
        ----------
        values : int, float, or list or tuple of them
            The option's value as argparse made it (through :meth:`__call__`).

        Returns
        -------
        str or None
            ``must be <rule>, got <value>`` for the first value that is not finite or lies
            out of bounds, ``must satisfy LO < HI, got ...`` when ``rising`` values do not
            rise; None when the values follow the rule.
        """
        import math

        values = list(values) if isinstance(values, (list, tuple)) else [values]
        for value in values:
            bad = not math.isfinite(value) or (
                self.low is not None and (value <= self.low if self.low_open
                                          else value < self.low)) or (
                self.high is not None and (value >= self.high if self.high_open
                                           else value > self.high))
            if bad:
                return f"must be {self.rule}, got {value:g}"
        if self.rising and any(b <= a for a, b in zip(values, values[1:])):
            return (f"must satisfy {' < '.join(self.rising)}, got "
                    + " ".join(f"{v:g}" for v in values))
        return None


def seed() -> Number:
    """The type of a ``--seed``: numpy's generators take an integer >= 0."""
    return Number(int, low=0)


def speed() -> Number:
    """The type of a ``--speed`` (m/s relative to the racket): the ball model's range,
    ``0 < V <= predict.impact.MAX_SPEED_M_S``."""
    from predict.impact import MAX_SPEED_M_S

    return Number(low=0.0, low_open=True, high=MAX_SPEED_M_S, unit="m/s",
                  why="the ball model's range")


def number_options(parser: argparse.ArgumentParser, args: argparse.Namespace
                   ) -> Iterator[tuple[str, Number, object]]:
    """``(option, its Number, the value given)`` for every numeric option with a rule of the
    command that ``args`` runs (unset ones left out).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The ``wristshock`` parser (with its subcommands).
    args : argparse.Namespace
        The options ``parser`` parsed.

    Yields
    ------
    option : str
        The option as the user spells it (:func:`option_name`).
    kind : Number
        Its ``type``, which carries the rule.
    value : int, float or list
        Its value (a list for ``nargs``); options that are None or an empty list are left
        out.
    """
    for action in chosen_parser(parser, args)._actions:
        if isinstance(action.type, Number):
            value = getattr(args, action.dest, None)
            if value is not None and value != []:
                yield option_name(action), action.type, value


def chosen_parser(parser: argparse.ArgumentParser,
                  args: argparse.Namespace) -> argparse.ArgumentParser:
    """The (sub)parser of the command that ``args`` runs (``recordings import`` ...).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The ``wristshock`` parser (with its subcommands).
    args : argparse.Namespace
        The options ``parser`` parsed.

    Returns
    -------
    argparse.ArgumentParser
        The innermost subparser that ``args`` chose, ``parser`` itself when it has none.
    """
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            name = getattr(args, action.dest, None)
            if name in action.choices:
                return chosen_parser(action.choices[name], args)
    return parser


def option_name(action: argparse.Action) -> str:
    """How the user spells an option: ``-o``, ``--fit``, or a positional's metavar.

    Parameters
    ----------
    action : argparse.Action
        The option, as its parser holds it.

    Returns
    -------
    str
        Its first option string; for a positional its metavar, else its ``dest``.
    """
    if action.option_strings:
        return action.option_strings[0]
    return str(action.metavar or action.dest)


def file_options(parser: argparse.ArgumentParser, args: argparse.Namespace
                 ) -> Iterator[tuple[str, FileOption, Path]]:
    """``(option, its FileOption, a path given)`` for every file option of the command that
    ``args`` runs, once a value (an option repeated: one a value; unset ones left out).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The ``wristshock`` parser (with its subcommands).
    args : argparse.Namespace
        The options ``parser`` parsed.

    Yields
    ------
    option : str
        The option as the user spells it (:func:`option_name`).
    kind : FileOption
        Its ``type``: an :class:`InputFile` or an :class:`OutputFile`.
    path : pathlib.Path
        One value given (a value that is not a path, such as None, is left out).
    """
    for action in chosen_parser(parser, args)._actions:
        if not isinstance(action.type, FileOption):
            continue
        value = getattr(args, action.dest, None)
        for item in value if isinstance(value, (list, tuple)) else [value]:
            if isinstance(item, (str, os.PathLike)):
                yield option_name(action), action.type, Path(item)


def settings_default(name: str):
    """The default of the field ``name`` of ``wristshock.pipeline.Settings``.

    Parameters
    ----------
    name : str
        The field's name, such as ``speed_m_s``.

    Returns
    -------
    object
        The field's default (the default settings' value, also for the options that a
        ``default_factory`` makes, ``fit`` and ``validation``).

    Raises
    ------
    AttributeError
        ``Settings`` has no field ``name``.
    """
    from wristshock.pipeline import Settings

    return getattr(Settings(), name)


def racket(*, from_recording: bool = False) -> argparse.ArgumentParser:
    """``--racket ID`` and ``--racket-file R.toml`` (the catalogue or a described racket).

    Parameters
    ----------
    from_recording : bool, optional
        The command falls back on the recording's racket: ``--racket``'s help says so.

    Returns
    -------
    argparse.ArgumentParser
        A parent parser holding ``--racket`` (``args.racket``: str or None) and
        ``--racket-file`` (``args.racket_file``: a ``pathlib.Path`` or None); both default
        to None.
    """
    from predict import CATALOG

    p = _parser()
    ids = ", ".join(sorted(CATALOG))
    p.add_argument("--racket", metavar="ID", help=f"catalogue racket: {ids}" + (
        " (default: the recording's racket)" if from_recording else ""))
    p.add_argument("--racket-file", metavar="R.toml", type=input_file(),
                   help="a racket described in TOML (Table 1 fields, units in the keys) "
                        "instead of the catalogue")
    return p


def racket_of(args: argparse.Namespace, rec=None):
    """The racket that ``racket()``'s options name: ``--racket-file``, else ``--racket``, else
    the recording's own (``rec``): the catalogue's, else the recording's racket record.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options, with those of :func:`racket`.
    rec : recordings.Recording, optional
        The recording the command reads (``recordings.read``): its ``racket_id`` when there is
        no ``--racket``, its racket record when the id is not in the catalogue. Needed unless
        ``--racket-file`` or ``--racket`` is given.

    Returns
    -------
    predict.Racket
        The racket read from ``--racket-file`` (``--racket`` is then not looked at), else the
        catalogue's of the id, else the one of ``rec``'s racket record.

    Raises
    ------
    predict.RacketError
        The id is not in the catalogue and ``rec`` has no racket record of it, or the
        ``--racket-file`` is not a valid racket.
    """
    import predict
    from predict.catalog import racket_of_recordings

    if args.racket_file:
        return predict.Racket.from_toml(args.racket_file)
    return racket_of_recordings(args.racket or rec.racket_id, [rec])


def model_file() -> argparse.ArgumentParser:
    """``--model MODEL.json``, required."""
    p = _parser()
    p.add_argument("--model", metavar="MODEL.json", type=input_file(), required=True,
                   help="the racket's modal model (wristshock-modal/1, from wristshock ident)")
    return p


def model_files() -> argparse.ArgumentParser:
    """``--model MODEL.json...``, required: one model a strokes recording, in their order
    (repeat ``--model`` or give several after it)."""
    p = _parser()
    p.add_argument("--model", metavar="MODEL.json", type=input_file(), required=True,
                   nargs="+", action="extend",
                   help="the modal model (wristshock-modal/1) of each strokes recording's "
                        "racket, in the order of the recordings")
    return p


def racket_files() -> argparse.ArgumentParser:
    """``--racket-file R.toml...``: one a strokes recording, ``-`` for one that needs none."""
    p = _parser()
    p.add_argument("--racket-file", metavar="R.toml", nargs="+", action="extend", default=[],
                   type=input_file(none="-"),
                   help="the racket's properties (TOML) of each strokes recording, in their "
                        "order; '-' for a recording whose racket is in the catalogue or in its "
                        "racket record (default: the catalogue, else the recording's record)")
    return p


def player_file(*, what: str) -> argparse.ArgumentParser:
    """``--player PLAYER.json``: a player's substructure (``wristshock player fit``); ``what``
    says what the command does with it.

    Parameters
    ----------
    what : str
        The end of the option's help.

    Returns
    -------
    argparse.ArgumentParser
        A parent parser holding ``--player`` (``args.player``: a ``pathlib.Path``, default
        None).
    """
    p = _parser()
    p.add_argument("--player", metavar="PLAYER.json", type=input_file(), default=None,
                   help=f"a player (wristshock-player/1, from wristshock player fit): {what}")
    return p


def method(*, default: str | None, what: str, modal: bool = False) -> argparse.ArgumentParser:
    """``--method`` (``predict.defaults.METHODS``, or with ``modal`` only the modal ones);
    ``what`` says what it chooses (and, with ``default`` None, what the default is).

    Parameters
    ----------
    default : str or None
        The method used without the option (None: the command chooses; the help then shows
        no default).
    what : str
        The start of the option's help.
    modal : bool, optional
        Offer only ``predict.defaults.MODAL_METHODS`` (``kawazoe``, ``convolution``).

    Returns
    -------
    argparse.ArgumentParser
        A parent parser holding ``--method`` (``args.method``: str, one of the choices, or
        ``default``).
    """
    from predict.defaults import METHODS, MODAL_METHODS

    p = _parser()
    choices = MODAL_METHODS if modal else METHODS
    said = "" if default is None else "; default %(default)s"
    p.add_argument("--method", choices=choices, default=default,
                   help=f"{what}: kawazoe (the paper's equation 2), convolution (the exact "
                        "modal response)" + ("" if modal else ", handarm (convolution and the "
                                             "hand-arm models of a fit), player (the racket "
                                             "coupled to the player of --player)") + said)
    return p


def fitted() -> argparse.ArgumentParser:
    """``--fit FIT.json``: a fit's knobs and hand-arm models for the predictor."""
    p = _parser()
    p.add_argument("--fit", metavar="FIT.json", type=input_file(), default=None,
                   help="predict with this fit (wristshock fit-damping): its knobs and, when it "
                        "has them, its hand-arm models (the handarm method)")
    return p


def arm_mass(note: str = "") -> argparse.ArgumentParser:
    """``--arm-mass-kg M`` (``predict.defaults.ARM_MASS_KG``), >= 0 with 0 the free racket in
    every command; ``note`` ends its help.

    Parameters
    ----------
    note : str, optional
        Added at the end of the help (none by default).

    Returns
    -------
    argparse.ArgumentParser
        A parent parser holding ``--arm-mass-kg`` (``args.arm_mass_kg``: float, the arm's
        equivalent mass at the grip axis in kilograms; a :class:`Number` >= 0).
    """
    from predict.defaults import ARM_MASS_KG

    p = _parser()
    p.add_argument("--arm-mass-kg", type=Number(low=0.0, unit="kg", why="0 = free racket"),
                   default=ARM_MASS_KG, metavar="M",
                   help="equivalent arm mass at the grip axis, kg (default %(default)s; 0 = free "
                        "racket" + (f"; {note})" if note else ")"))
    return p


def multipliers() -> argparse.ArgumentParser:
    """``--hand-multiplier A`` and ``--wrist-multiplier B`` (``predict.defaults``)."""
    from predict.defaults import HAND_MULTIPLIER, WRIST_MULTIPLIER

    p = _parser()
    p.add_argument("--hand-multiplier", type=Number(low=0.0, low_open=True),
                   default=HAND_MULTIPLIER, metavar="A",
                   help="hand-held damping / modal-test damping (default %(default)s)")
    p.add_argument("--wrist-multiplier", type=Number(low=0.0, low_open=True),
                   default=WRIST_MULTIPLIER, metavar="B",
                   help="wrist damping / grip damping (default %(default)s)")
    return p


def clock(*, n_samples_default: int | None | str = "N_SAMPLES") -> argparse.ArgumentParser:
    """``--fs-hz``, ``--n-samples`` of a predicted waveform, and ``--self-consistent``;
    ``n_samples_default`` None: the method's own window (``Predictor.default_clock``).

    Parameters
    ----------
    n_samples_default : int, str or None, optional
        None: ``--n-samples`` defaults to None (the method's own window, which its help
        describes); any other value, the default ``"N_SAMPLES"`` included: it defaults to
        ``predict.defaults.N_SAMPLES`` (the value given is not used).

    Returns
    -------
    argparse.ArgumentParser
        A parent parser holding ``--fs-hz`` (``args.fs_hz``: float, the sample rate in Hz,
        default ``predict.defaults.FS_HZ``), ``--n-samples`` (``args.n_samples``: int, 2 to
        ``predict.stroke.MAX_N_SAMPLES`` samples from the contact's start, or None) and
        ``--self-consistent`` (``args.self_consistent``: bool).
    """
    from predict.defaults import FS_HZ, HANDARM_WINDOW_S, N_SAMPLES
    from predict.stroke import MAX_N_SAMPLES

    samples = Number(int, low=2, high=MAX_N_SAMPLES)
    p = _parser()
    p.add_argument("--fs-hz", type=Number(low=0.0, low_open=True, unit="Hz"), default=FS_HZ,
                   help="sample rate of the predicted waveforms, Hz (default %(default)s)")
    if n_samples_default is None:
        p.add_argument("--n-samples", type=samples, default=None,
                       help=f"samples per waveform from contact start (default: {N_SAMPLES} "
                            f"at {FS_HZ:g} Hz, i.e. {N_SAMPLES / FS_HZ * 1e3:.0f} ms, and "
                            f"{HANDARM_WINDOW_S * 1e3:.0f} ms with the handarm method)")
    else:
        p.add_argument("--n-samples", type=samples, default=N_SAMPLES,
                       help="samples per waveform from contact start (default %(default)s)")
    p.add_argument("--self-consistent", action="store_true",
                   help="iterate impulse and COR to self-consistency (off in the paper)")
    return p


def identification() -> argparse.ArgumentParser:
    """``--band LO HI`` and ``--max-order N`` of the identification (None: ident's own)."""
    from ident.identify import DEFAULT_MAX_ORDER

    p = _parser()
    p.add_argument("--band", nargs=2, type=Number(low=0.0, rising=("LO", "HI"), unit="Hz"),
                   metavar=("LO", "HI"), default=None,
                   help="fitted band in Hz (default: 80 Hz to min(1200 Hz, 0.4 fs) for a "
                        "recording, all lines of a FRF file)")
    p.add_argument("--max-order", type=Number(int, low=2), default=None, metavar="N",
                   help="highest model order of the stabilization diagram (poles; default "
                        f"{DEFAULT_MAX_ORDER})")
    return p


def _positive(option: str, *, zero: bool = False):
    """An argparse ``type``: a finite number > 0 (or >= 0 with ``zero``)."""
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not (math.isfinite(value) and (value >= 0 if zero else value > 0)):
            rule = ">= 0" if zero else "> 0"
            raise argparse.ArgumentTypeError(f"{option} must be a number {rule}, got {text!r}")
        return value
    return parse


def _exp_window(text: str) -> float | None:
    """``auto`` -> None, ``none`` -> inf (no window), else a time constant > 0 in seconds."""
    word = text.strip().lower()
    if word == "auto":
        return None
    if word == "none":
        return math.inf
    return _positive("--exp-window TAU_S")(text)


def hits() -> argparse.ArgumentParser:
    """The hit detection's, quality checks' and windows' options of ``wristshock ident``
    (``ident.hits.OPTIONS`` names them, ``ident.hits.HitSettings`` holds their defaults; an
    option left out keeps the default). :func:`hit_settings_of` turns them into settings."""
    from ident import hits as h

    d = h.HitSettings()
    o = h.OPTIONS
    p = _parser()
    g = p.add_argument_group(
        "hits, records and windows (a rejected hit's message names the option that changes "
        "it)")
    ms = 1e3
    g.add_argument(o["pretrigger_s"], dest="pretrigger_s", type=_positive(o["pretrigger_s"]),
                   metavar="S", default=None,
                   help=f"how much of a hit's record comes before its trigger, s (default "
                        f"{d.pretrigger_s:g}); a hit with less data before it (a triggered "
                        f"acquisition, the start of a file) uses what it has, down to "
                        f"{o['min_pretrigger_s']}")
    g.add_argument(o["min_pretrigger_s"], dest="min_pretrigger_s", metavar="S", default=None,
                   type=_positive(o["min_pretrigger_s"], zero=True),
                   help=f"the least data a hit needs before its trigger, s (default "
                        f"{d.min_pretrigger_s:g}); less is short_pretrigger")
    g.add_argument(o["trigger_n"], dest="trigger_n", type=_positive(o["trigger_n"]),
                   metavar="N", default=None,
                   help=f"trigger level above the force's baseline, N (default: "
                        f"{d.trigger_noise_factor:g} x the force's noise, and at least "
                        f"{100 * d.trigger_min_fraction:g} %% of the strongest hit: weaker "
                        "pulses are noise, not hits)")
    g.add_argument(o["record_s"], dest="record_s", type=_positive(o["record_s"]), metavar="S",
                   default=None,
                   help=f"length of every hit's record, s (default: {h.RECORD_GAP_FRACTION:g} x "
                        f"the shortest time between two hits less the pre-trigger, at most "
                        f"{d.max_record_s:g} s and at most what the data hold after the median "
                        "hit's start: a triggered file's length)")
    g.add_argument(o["exp_window_tau_s"], dest="exp_window_tau_s", type=_exp_window,
                   metavar="TAU_S|auto|none", default=None,
                   help=f"the exponential window's time constant, s; none: no window (default "
                        f"auto: the weakest window that brings the records' tails to "
                        f"{100 * d.exp_window_target:g} %% of their start, none when they are "
                        "there; its added damping is taken off the poles)")
    g.add_argument(o["force_window_s"], dest="force_window_s", type=_positive(o["force_window_s"]),
                   metavar="S", default=None,
                   help=f"the force window's length after the trigger, s, then a "
                        f"{ms * d.force_taper_s:g} ms half-cosine taper to 0 (default: "
                        f"{h.FORCE_WINDOW_PULSES:g} x the longest accepted pulse + "
                        f"{ms * h.FORCE_WINDOW_MARGIN_S:g} ms)")
    g.add_argument(o["double_window_s"], dest="double_window_s", metavar="S", default=None,
                   type=_positive(o["double_window_s"]),
                   help=f"pulses closer than this, s, are one hit (default "
                        f"{d.double_window_s:g})")
    g.add_argument(o["double_fraction"], dest="double_fraction", metavar="F", default=None,
                   type=_positive(o["double_fraction"]),
                   help=f"a later pulse of a hit above this fraction of its peak makes it a "
                        f"double_hit (default {d.double_fraction:g})")
    g.add_argument(o["low_force_fraction"], dest="low_force_fraction", metavar="F", default=None,
                   type=_positive(o["low_force_fraction"], zero=True),
                   help=f"a peak below this fraction of the median peak is low_force (default "
                        f"{d.low_force_fraction:g})")
    g.add_argument(o["not_decayed_ratio"], dest="not_decayed_ratio", metavar="R", default=None,
                   type=_positive(o["not_decayed_ratio"]),
                   help=f"a response whose RMS over the record's last 5 %% exceeds this "
                        f"fraction of its peak is not_decayed (default {d.not_decayed_ratio:g})")
    return p


def hit_settings_of(args: argparse.Namespace):
    """``ident.hits.HitSettings`` from :func:`hits`'s options (None for every one left out:
    ident's defaults); an inconsistent pair is refused with the options' names.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options, with those of :func:`hits` (an attribute missing counts as left
        out).

    Returns
    -------
    ident.hits.HitSettings or None
        The settings with the options given and ident's defaults for the others; None when
        no option was given.

    Raises
    ------
    ValueError
        The values given do not go together (``ident.hits.HitError``), the message naming
        the options.
    """
    from ident import hits as h

    given = {name: getattr(args, name) for name in h.OPTIONS
             if getattr(args, name, None) is not None}
    if not given:
        return None
    try:
        return h.HitSettings(**given)
    except h.HitError as exc:
        text = str(exc)
        for name, option in h.OPTIONS.items():
            text = text.replace(f"HitSettings.{name}", option).replace(f"({name}", f"({option}")
        text = text.replace("pretrigger_s (", f"{h.OPTIONS['pretrigger_s']} (")
        raise ValueError(text) from None


def _fit_default(name: str):
    """The default of the multiplier fit's option ``name`` (``predict.validation.FitOptions``,
    the fit's one home of its defaults)."""
    from predict.validation.options import FitOptions

    return getattr(FitOptions(), name)


def fit_switches(*, arm_mass: bool = False) -> argparse.ArgumentParser:
    """What the fit of the damping multipliers frees besides them: ``--fit-wrist-gain``,
    ``--fit-frequency`` and, with ``arm_mass``, ``--fit-arm-mass``.

    Parameters
    ----------
    arm_mass : bool, optional
        Also hold ``--fit-arm-mass``.

    Returns
    -------
    argparse.ArgumentParser
        A parent parser holding the switches (each with its ``--no-`` form):
        ``args.fit_wrist_gain``, ``args.fit_frequency`` and, with ``arm_mass``,
        ``args.fit_arm_mass``, bools defaulting to ``predict.validation.FitOptions``'.
    """
    def said(name: str) -> str:
        return "yes" if _fit_default(name) else "no"

    p = _parser()
    if arm_mass:
        p.add_argument("--fit-arm-mass", action=argparse.BooleanOptionalAction,
                       default=_fit_default("fit_arm_mass"),
                       help=f"fit the arm mass too (default: {said('fit_arm_mass')}; slower, "
                            "the bootstrap refits)")
    p.add_argument("--fit-wrist-gain", action=argparse.BooleanOptionalAction,
                   default=_fit_default("fit_wrist_gain"),
                   help=f"fit a gain on the wrist signal (default: {said('fit_wrist_gain')}; "
                        "the wrist accelerometer sits behind soft tissue)")
    p.add_argument("--fit-frequency", action=argparse.BooleanOptionalAction,
                   default=_fit_default("fit_frequency"),
                   help=f"fit one scale on the modal frequencies (default: "
                        f"{said('fit_frequency')}; the hand shifts the modes a little, and a "
                        "waveform fit with frequencies off by 1 %% over-estimates the damping)")
    return p


def objective() -> argparse.ArgumentParser:
    """``--objective`` of the multiplier fit."""
    from predict.validation.options import OBJECTIVES

    p = _parser()
    p.add_argument("--objective", choices=OBJECTIVES, default=_fit_default("objective"),
                   help="decay: fit the decay of the first mode (grip and wrist band-passed "
                        "around it, after the contact, each stroke its own amplitude); "
                        "waveform: fit the whole windows (least NRMSE); default %(default)s")
    return p


def bootstrap() -> argparse.ArgumentParser:
    """``--n-boot N`` and ``--seed`` of the fit's bootstrap."""
    from predict.validation.options import MIN_N_BOOT

    p = _parser()
    p.add_argument("--n-boot", type=Number(int, low=MIN_N_BOOT, why="a 95 % interval needs "
                                           f"{MIN_N_BOOT} replicates or more"),
                   default=_fit_default("n_boot"), metavar="N",
                   help=f"bootstrap replicates over strokes, {MIN_N_BOOT} or more (default "
                        "%(default)s)")
    p.add_argument("--seed", type=seed(), default=_fit_default("seed"),
                   help="seed of the bootstrap, an integer >= 0 (default %(default)s)")
    return p


def jobs(what: str = "rackets analysed in parallel processes (default: one a racket, at "
                    "most one a core)") -> argparse.ArgumentParser:
    """``--jobs N``: parallel processes (``what`` says of what).

    Parameters
    ----------
    what : str, optional
        The option's help (by default: rackets in parallel, at most one a core).

    Returns
    -------
    argparse.ArgumentParser
        A parent parser holding ``--jobs`` (``args.jobs``: int >= 1, default None: the
        command chooses).
    """
    p = _parser()
    p.add_argument("--jobs", type=Number(int, low=1), default=None, metavar="N", help=what)
    return p


def progress() -> argparse.ArgumentParser:
    """``--no-progress``: the command passes ``progress=not args.no_progress`` on."""
    p = _parser()
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    return p


def output(metavar: str, help: str, *, required: bool = True, default: str | None = None,
           **kind) -> argparse.ArgumentParser:
    """``-o/--output``: the file (or folder) the command writes; ``kind``: the
    :class:`OutputFile` arguments (``folder=True, writes=(...)`` for a folder).

    Parameters
    ----------
    metavar : str
        The value's name in the usage (``FIT.json``, ``OUT``).
    help : str
        The option's help; ``(default: ...)`` is added when there is a ``default``.
    required : bool, optional
        The option must be given (True by default).
    default : str or None, optional
        The value without the option (None: none).
    **kind
        :class:`OutputFile`'s arguments (``names``, ``folder``, ``writes``).

    Returns
    -------
    argparse.ArgumentParser
        A parent parser holding ``-o``/``--output`` (``args.output``: a ``pathlib.Path``,
        ``default`` made one, or None).
    """
    p = _parser()
    if default is not None:
        help = f"{help} (default: %(default)s)"
    p.add_argument("-o", "--output", metavar=metavar, required=required, default=default,
                   type=output_file(**kind), help=help)
    return p


__all__ = ["FileOption", "InputFile", "Number", "OutputFile", "arm_mass", "bootstrap",
           "chosen_parser", "clock", "file_options", "fit_switches", "hit_settings_of", "hits",
           "identification", "input_file", "jobs", "method", "model_file", "model_files",
           "multipliers", "number_options", "objective", "option_name", "output",
           "output_file", "player_file", "progress", "racket", "racket_files", "racket_of",
           "seed", "settings_default", "speed"]
