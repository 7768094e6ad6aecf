"""One player, any racket: the held-out figures of the player's substructure on the samples.

Prints, in one run (README, "One player, any racket"):

- leave one racket out: each sample racket scored by the player fitted on the other two
  rackets' strokes (``predict.validation.racket_out.leave_racket_out``), beside the paper's
  method and the convolution at the default multipliers, the floor, and the held first mode
  against the virtual lab's truth (``hand_held_modes`` of the strokes' truth files);
- the same held-out players with each stroke cut at its true impact time (the truth's), which
  says how much of the grip's error is the onset picker's;
- another player: the ``kawazoe`` player fitted on TSL and EOS120A scoring the ``firm``
  player's IS-10 strokes, and ``firm``'s own player, K-fold on its one session;
- the same racket held out by stroke: each ``kawazoe`` session's own player, K-fold.

Usage: ``python benchmarks/bench_players.py [--folds 5]`` (a few minutes; MODEL.json of each
racket is identified from its sample hammer test first).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import pandas as pd

import ident
import predict
import recordings
from predict.held import hand_held_modes
from predict.validation import extract_strokes
from predict.validation.crossval import fold_of, score_fit, summary
from predict.validation.player import Session, fit_player, session_of
from predict.validation.racket_out import leave_racket_out

SAMPLES = Path(__file__).resolve().parents[1] / "recordings" / "samples"
RACKETS = ("IS-10", "TSL", "EOS120A")


def truth(name: str) -> dict:
    return json.loads((SAMPLES / f"{name}.truth.json").read_text())


def figures(methods: dict) -> str:
    return " / ".join(f"{methods[s]['nrmse']:.3f}" for s in ("grip", "wrist", "elbow")
                      if s in methods)


def own_kfold(label: str, strokes, predictor, truth_name: str, folds: int) -> None:
    """Print the player fitted K-fold on one session's strokes (each fold scored by the
    player fitted on the others), and the held first mode of the player fitted on them all
    against the truth's."""
    work = session_of(strokes, predictor.held_modes())
    fold = fold_of(work.strokes.n_strokes, folds, 0)
    frames = []
    t0 = time.perf_counter()
    for k in range(folds):
        fit = fit_player([Session(work.strokes.select(fold != k), work.modes)])
        test = work.strokes.select(fold == k)
        frames.append(score_fit(test, predictor.with_player(fit.player), None,
                                onset_alignment=(fit.onset_offset_s, fit.onset_sd_s)).scores)
    own = summary(pd.concat(frames))
    full = fit_player([work])
    held = hand_held_modes(predictor.held_modes(), full.player).iloc[0]
    true = truth(truth_name)["hand_held_modes"]["B1"]
    print(f"  {label}'s own player, {folds}-fold ({time.perf_counter() - t0:.0f} s): "
          f"{figures(own)}, wrist p-p {own['wrist']['pp_ratio']:.2f}; held B1 "
          f"{held['f_hz']:.1f} Hz (truth {true['f_hz']:.1f}, "
          f"{100 * (held['f_hz'] / true['f_hz'] - 1):+.2f} %), zeta {held['zeta']:.4f} "
          f"(truth {true['zeta']:.4f}, {100 * (held['zeta'] / true['zeta'] - 1):+.1f} %)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--folds", type=int, default=5)
    args = parser.parse_args()
    t0 = time.perf_counter()
    models = {r: ident.identify(recordings.read(SAMPLES / f"{r}_hammer.mcap")) for r in RACKETS}
    predictors = {r: predict.Predictor(r, models[r]) for r in RACKETS}
    strokes = {r: extract_strokes(recordings.read(SAMPLES / f"{r}_strokes.mcap"))
               for r in RACKETS}
    print(f"models and strokes read in {time.perf_counter() - t0:.1f} s")

    t1 = time.perf_counter()
    result = leave_racket_out([(strokes[r], predictors[r]) for r in RACKETS])
    print(f"\nleave one racket out ({time.perf_counter() - t1:.0f} s); NRMSE grip / wrist / "
          "elbow, wrist p-p ratio")
    for r in RACKETS:
        entry = result.rackets[r]
        held = entry["hand_held"]["mode 1"]
        true = truth(f"{r}_strokes")["hand_held_modes"]["B1"]
        print(f"  {r:8s} player {figures(entry['methods']['player'])}  p-p "
              f"{entry['methods']['player']['wrist']['pp_ratio']:.2f}  floor "
              f"{figures(entry['floor'])}")
        for m in ("kawazoe", "convolution"):
            print(f"  {'':8s} {m:11s} grip / wrist {figures(entry['methods'][m])}")
        print(f"  {'':8s} held B1 {held['f_hz']:.1f} Hz (truth {true['f_hz']:.1f}, "
              f"{100 * (held['f_hz'] / true['f_hz'] - 1):+.2f} %), zeta {held['zeta']:.4f} "
              f"(truth {true['zeta']:.4f}, {100 * (held['zeta'] / true['zeta'] - 1):+.1f} %), "
              f"multiplier {held['multiplier']:.2f}")
    print(f"  ranking by mean wrist p-p, measured {result.ranking['measured']}, predicted "
          f"{result.ranking['predicted']}")

    print("\nthe held-out players with the strokes cut at their true impact times:")
    for r in RACKETS:
        player = result.players[r]
        used = strokes[r].select(strokes[r].used)
        t_true = np.array([truth(f"{r}_strokes")["strokes"][i]["t_s"] for i in used.table.index])
        lag = float(player.fitted_on["timing"]["onset_offset_s"])
        onset = used.table["t_onset_s"].to_numpy(float)
        # the predictor's time zero sits where the training strokes put it against the truth:
        # the same lag from the true time as from the onset on average
        shift = float(np.median(onset + lag - t_true))
        res = score_fit(used.with_impact_times(t_true), predictors[r].with_player(player), None)
        print(f"  {r:8s} {figures(res.methods['player'])}   onset - true time: mean "
              f"{1e3 * np.mean(onset - t_true):+.2f} ms, sd {1e3 * np.std(onset - t_true):.2f} "
              f"ms (placement's median lag from the truth {1e3 * shift:+.2f} ms)")

    firm = extract_strokes(recordings.read(SAMPLES / "IS-10_strokes_firm.mcap"))
    kawazoe = result.players["IS-10"]
    timing = (kawazoe.fitted_on["timing"]["onset_offset_s"],
              kawazoe.fitted_on["timing"]["onset_sd_s"])
    other = score_fit(firm, predictors["IS-10"].with_player(kawazoe), None,
                      onset_alignment=timing)
    print(f"\nanother player: the kawazoe player (fitted on TSL, EOS120A) on firm's IS-10 "
          f"strokes {figures(other.methods['player'])}, wrist p-p "
          f"{other.methods['player']['wrist']['pp_ratio']:.2f}")
    own_kfold("firm on IS-10", firm, predictors["IS-10"], "IS-10_strokes_firm", args.folds)
    print("\nthe same racket held out by stroke: each kawazoe session's own player, "
          f"{args.folds}-fold")
    for r in RACKETS:
        own_kfold(r, strokes[r], predictors[r], f"{r}_strokes", args.folds)
    print(f"\ntotal {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
