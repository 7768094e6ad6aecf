"""``wristshock recordings synth``: the virtual lab on the command line.

``synth --racket ID|--racket-file R.toml --kind hammer_test|strokes -o OUT.mcap [--player NAME]
[--seed N] [--noise-scale S]`` simulates one session and writes OUT.mcap with OUT.truth.json
beside it. The racket is a catalogue racket (``--racket``) or one described in a TOML file
(``--racket-file``: the catalogue's fields and a ``[modes]`` table of ``f_hz`` and ``zeta`` to
which the lab tunes its frame, ``lab.catalogue.racket_from_toml``); ``--player`` names one of
the lab's players (``lab.players.PLAYERS``, strokes only; default the first); ``--noise-scale``
multiplies the sensors' noise RMS, for hard cases; the truth records all of them. ``synth --all
-o DIR`` makes the sample recordings (:data:`SAMPLES`: one hammer test and one stroke session
per catalogue racket, and IS-10's strokes swung by the firm player; fixed seeds, noise scale 1)
with ``DIR/MANIFEST.json`` (file, command, seed, sha256 of each). Both print how long they
took. An existing OUT.mcap (or its truth) is refused unless ``--overwrite`` is given; ``--all``
remakes the samples in DIR, which is its purpose.
"""

from __future__ import annotations

import errno
import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from recordings.files import sha256_file, write_text_atomic
from wristshock import options


@dataclass(frozen=True)
class Sample:
    """One sample recording of ``--all``: racket, kind, player (strokes) and its fixed seed."""

    racket: str
    kind: str
    seed: int
    player: str | None = None  # None: a hammer test, which has no player

    @property
    def file(self) -> str:
        """``IS-10_hammer.mcap``, ``TSL_strokes.mcap``; another player than the default adds
        its name: ``IS-10_strokes_firm.mcap``."""
        from lab.players import DEFAULT_PLAYER

        suffix = _FILE_SUFFIX[self.kind]
        if self.player is not None and self.player != DEFAULT_PLAYER:
            suffix += f"_{self.player}"
        return f"{self.racket}_{suffix}.mcap"

    def command(self) -> str:
        return single_command(self.racket, self.kind, self.file, self.seed, player=self.player)


_FILE_SUFFIX = {"hammer_test": "hammer", "strokes": "strokes"}
#: The sample recordings, in the manifest's order, with their fixed seeds.
SAMPLES = (
    Sample("IS-10", "hammer_test", 101), Sample("TSL", "hammer_test", 102),
    Sample("EOS120A", "hammer_test", 103),
    Sample("IS-10", "strokes", 201, "kawazoe"), Sample("TSL", "strokes", 202, "kawazoe"),
    Sample("EOS120A", "strokes", 203, "kawazoe"), Sample("IS-10", "strokes", 204, "firm"),
)


def single_command(racket: str, kind: str, out: str, seed: int, noise_scale: float = 1.0, *,
                   player: str | None = None, racket_file: str | None = None) -> str:
    """The command that makes this recording (the recording's ``generator``); the noise scale
    appears only when it is not the default, so the samples' commands stay as they were; the
    player (strokes) always, so that the command remakes the session whatever the default.

    Parameters
    ----------
    racket : str
        The catalogue racket (``--racket``); not used when ``racket_file`` is given.
    kind : str
        ``"hammer_test"`` or ``"strokes"``.
    out : str
        The recording's name (``-o``), as it is to appear in the command.
    seed : int
        The random seed.
    noise_scale : float, optional
        The factor on the sensors' noise RMS (default 1, left out of the command); written
        with ``%g`` when that gives it back exactly, else with its ``repr``.
    player : str, optional
        The lab's player (strokes); None: no ``--player``.
    racket_file : str, optional
        The racket's TOML file, given as ``--racket-file`` instead of ``--racket``.

    Returns
    -------
    str
        ``wristshock recordings synth ...``, one line.
    """
    short = f"{noise_scale:g}"
    text = short if float(short) == noise_scale else repr(noise_scale)  # remakes it exactly
    scale = f" --noise-scale {text}" if noise_scale != 1.0 else ""
    which = f"--racket-file {racket_file}" if racket_file else f"--racket {racket}"
    who = f" --player {player}" if player else ""
    return (f"wristshock recordings synth {which} --kind {kind}{who} -o {out} "
            f"--seed {seed}{scale}")


def register(subparsers) -> None:
    """Add ``synth`` to the ``wristshock recordings`` subcommands.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The subcommands of the ``wristshock recordings`` parser; ``synth``'s ``func`` is
        :func:`run_synth`.
    """
    from lab.catalogue import RACKETS
    from lab.players import DEFAULT_PLAYER, PLAYERS

    p = subparsers.add_parser(
        "synth", help="simulate a hammer test or a stroke session (the virtual lab)",
        parents=[options.progress()],
        description="Simulate a roving-hammer test or a session of strokes of a catalogue "
        "racket or one described in a TOML file, swung by one of the lab's players, and write "
        "it as a recording, with the ground truth in OUT.truth.json beside it (only tests read "
        "the truth). --all makes the sample recordings and their MANIFEST.json in the "
        "directory given by -o.")
    p.add_argument("--racket", choices=sorted(RACKETS),
                   help="catalogue racket (this or --racket-file is required, unless --all)")
    p.add_argument("--racket-file", metavar="R.toml", type=options.input_file(),
                   help="a racket described in TOML instead: the catalogue's fields (units in "
                   "the keys) and a [modes] table (f_hz = [...], zeta = [...], optionally "
                   "kind = [...]; Tables 2 and 3) to which the lab tunes its frame")
    p.add_argument("--kind", choices=("hammer_test", "strokes"),
                   help="what to simulate (required, unless --all)")
    p.add_argument("--player", metavar="NAME", default=None,
                   help=f"strokes: the lab's player, one of {', '.join(PLAYERS)} (default "
                   f"{DEFAULT_PLAYER}; lab/README.md says who each is)")
    p.add_argument("-o", "--output", required=True, metavar="OUT",
                   type=options.output_file(names=_written, folder="all"),
                   help="the recording to write (.mcap); with --all a directory")
    p.add_argument("--seed", type=options.seed(), default=0,
                   help="random seed, an integer >= 0 (default 0)")
    p.add_argument("--noise-scale", type=options.Number(low=0.0, low_open=True), default=1.0,
                   metavar="S",
                   help="multiply the RMS of the hammer's and the accelerometers' noise by S "
                   "(> 0; default 1, the samples'); the truth records S")
    p.add_argument("--all", action="store_true",
                   help="make all sample recordings (fixed seeds) into the directory OUT")
    p.add_argument("--only", choices=("hammer_test", "strokes"), default=None,
                   help="with --all: make only this kind (the manifest keeps the others)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing OUT.mcap and its OUT.truth.json (without it, an "
                   "existing recording is refused; --all always remakes the samples in DIR)")
    p.set_defaults(func=run_synth)


def _truth_path(out: Path) -> Path:
    """``OUT.truth.json`` beside ``OUT.mcap`` (the name ``lab.session.write_session`` uses)."""
    return out.with_name(out.name[:-5] + ".truth.json")


def _written(out: Path) -> list[Path]:
    """The files ``synth -o OUT.mcap`` writes: the recording and its truth."""
    return [out, _truth_path(out)] if out.suffix == ".mcap" else [out]


def _check_single_output(out: Path, overwrite: bool) -> None:
    """Before the simulation: ``-o`` is a ``.mcap`` name (that it can be written was checked
    by ``wristshock.cli.check_files``), and neither it nor its truth file exists unless
    ``--overwrite`` says to replace them."""
    if out.suffix != ".mcap":
        raise ValueError(f"-o must name a .mcap file, got {str(out)!r}")
    if not overwrite:
        existing = [str(p) for p in (out, _truth_path(out)) if p.exists()]
        if existing:
            raise FileExistsError(errno.EEXIST, f"{' and '.join(existing)} already exist"
                                  f"{'s' if len(existing) == 1 else ''}; give --overwrite to "
                                  "replace the recording and its truth, or another -o; nothing "
                                  "was written", str(out))


def _one(racket: str, kind: str, out: Path, seed: int, command: str,
         noise_scale: float = 1.0, **options) -> list[str]:
    """Simulate and write one recording; ``options``: ``player`` (a name, strokes) and
    ``racket_file`` (a path, instead of the catalogue's ``racket``)."""
    from lab.catalogue import racket_from_toml
    from lab.session import make_session, write_session

    if out.suffix != ".mcap":
        raise ValueError(f"-o must name a .mcap file, got {str(out)!r}")
    racket_file = options.get("racket_file")
    which = racket_from_toml(racket_file) if racket_file else racket
    session = make_session(which, kind, seed, noise_scale=noise_scale,
                           player=options.get("player"))
    write_session(session, out, generator=command)
    return list(session.notes)


def _check_choice(args) -> None:
    """The racket (one of --racket, --racket-file), the kind and the player, before any work."""
    from lab.players import PLAYERS

    if args.racket is not None and args.racket_file is not None:
        raise ValueError("--racket and --racket-file are mutually exclusive: give the catalogue "
                         "racket or the racket's file, not both")
    if (args.racket is None and args.racket_file is None) or args.kind is None:
        raise ValueError("synth needs --racket (or --racket-file) and --kind (or --all)")
    if args.player is not None:
        if args.player not in PLAYERS:
            raise ValueError(f"--player must be one of {list(PLAYERS)}, got {args.player!r}")
        if args.kind != "strokes":
            raise ValueError(f"--player {args.player} is for --kind strokes (a hammer test has "
                             "no player)")


def run_synth(args) -> int:
    """Run ``wristshock recordings synth``: one recording and its truth, or the ``--all`` set.

    Prints the lab's notes and how long it took (module notes).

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
        Options that do not go together (``--all`` with ``--racket``, ``--racket-file``,
        ``--player`` or a noise scale other than 1; ``--only`` without ``--all``), a missing
        racket or kind, an unknown player, or an ``-o`` that is not a ``.mcap`` name.
    FileExistsError
        OUT.mcap or its truth exists and ``--overwrite`` is not given; nothing is written.
    """
    t0 = time.perf_counter()
    if args.all and args.noise_scale != 1.0:
        raise ValueError(f"--noise-scale {args.noise_scale:g} makes one recording; --all "
                         "makes the samples, whose noise scale is 1")
    if args.all:
        for option in ("racket", "racket_file", "player"):
            if getattr(args, option) is not None:
                raise ValueError(f"--{option.replace('_', '-')} makes one recording; --all "
                                 "makes the samples, whose rackets and players are fixed")
        out_dir = Path(args.output)
        out_dir.mkdir(parents=True, exist_ok=True)
        manifest_path = out_dir / "MANIFEST.json"
        old = {}
        if manifest_path.exists():
            old = {e["file"]: e for e in json.loads(manifest_path.read_text())["recordings"]}
        entries = []
        notes: list[str] = []
        todo = [s for s in SAMPLES if args.only is None or s.kind == args.only]
        bar = tqdm(total=len(todo), desc="synth", unit="recording", file=sys.stderr,
                   disable=args.no_progress)
        for sample in SAMPLES:
            name = sample.file
            path = out_dir / name
            if sample in todo:
                t1 = time.perf_counter()
                bar.set_postfix_str(name)
                notes += _one(sample.racket, sample.kind, path, sample.seed, sample.command(),
                              **({"player": sample.player} if sample.player else {}))
                bar.update()
                tqdm.write(f"{name}: {os.path.getsize(path) / 1e6:.2f} MB in "
                           f"{time.perf_counter() - t1:.1f} s", file=sys.stdout)
            if path.exists():
                truth = path.with_name(name[:-5] + ".truth.json")
                entries.append({"file": name, "truth": truth.name, "racket": sample.racket,
                                "kind": sample.kind,
                                **({"player": sample.player} if sample.player else {}),
                                "seed": sample.seed, "command": sample.command(),
                                "bytes": os.path.getsize(path), "sha256": sha256_file(path),
                                "truth_sha256": sha256_file(truth)})
            elif name in old:
                entries.append(old[name])
        manifest = {"description": "sample recordings of the virtual lab (lab/); "
                    "run the command in this directory to remake a file",
                    "all_command": f"wristshock recordings synth --all -o {args.output}",
                    "recordings": entries}
        bar.close()
        write_text_atomic(manifest_path, json.dumps(manifest, indent=1) + "\n")
        total = sum(e["bytes"] for e in entries)
        for n in dict.fromkeys(notes):
            print(f"note: {n}")
        print(f"{len(entries)} recordings, {total / 1e6:.2f} MB in all; "
              f"took {time.perf_counter() - t0:.1f} s", file=sys.stdout)
        return 0
    if args.only is not None:
        raise ValueError(f"--only {args.only} works with --all (one recording is chosen with "
                         "--racket and --kind)")
    _check_choice(args)
    out = Path(args.output)
    _check_single_output(out, args.overwrite)
    options = {}
    if args.kind == "strokes":
        from lab.players import DEFAULT_PLAYER

        options["player"] = args.player or DEFAULT_PLAYER
    label = args.racket
    if args.racket_file is not None:
        from lab.catalogue import racket_from_toml

        # read before the simulation, so that a bad file is refused at once
        label = racket_from_toml(args.racket_file).racket_id
        options["racket_file"] = args.racket_file
    command = single_command(label, args.kind, args.output, args.seed, args.noise_scale,
                             player=options.get("player"), racket_file=args.racket_file)
    # one step with no count to show: a line that says it is working, and for how long
    with tqdm(desc=f"synth {label} {args.kind}", bar_format="{desc} [{elapsed}]",
              file=sys.stderr, disable=args.no_progress, leave=False):
        notes = _one(label, args.kind, out, args.seed, command, args.noise_scale, **options)
    for n in notes:
        print(f"note: {n}")
    print(f"wrote {out} ({os.path.getsize(out) / 1e6:.2f} MB) and "
          f"{out.name[:-5]}.truth.json; took {time.perf_counter() - t0:.1f} s")
    return 0
