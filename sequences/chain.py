"""Chaining two agents' actions: the paper's Figure 4 and Table 2 (human part).

    esec chain --source table1|study:DIR [--draws 10000] [--seed S] [--out DIR]

Each draw picks one realisation (duration, ESEC and SEC prediction moments) of each of
the five actions take_down, put_on_top, shake, push, hide; every draw is played in all
120 orders of the five, with the game's timing rule (systems/chain_timing.py), without
prediction, with SEC and with ESEC prediction: 10000 draws are 1.2 million cases.

Sources:
  table1     realisations drawn from Table 1 (reference/paper_tables.json): normal with
             the given mean and sd, truncated so that 0 < prediction <= duration; a
             realisation's duration and prediction moments share one quantile (see
             draw_table1).
  study:DIR  realisations from a block-world study's DIR/results.json: per variant its
             tot (duration) and the ESEC and SEC prediction moments t_pred. A trial that
             predicted nothing or the wrong action counts as no prediction (the observer
             waits for the end).

Writes OUT/chain.json, prints a Table-2 style table beside the paper's numbers, and plots
OUT/figure4_histograms.png and OUT/figure4_timeline.png. Memory grows with the draws
(about 30 kB each), so at most ``MAX_DRAWS``. A bad option, source file or output path:
exit status 2 and one line, before any work (esec_drake.cli.common).
"""
from __future__ import annotations

import itertools
import json
import math
import os
import time

import numpy as np

from esec_drake.cli.common import (
    BadInput,
    CommandParser,
    Outputs,
    in_range,
    out_folder,
    run_main,
    study_results,
    wrote,
)
from esec_drake.game.timing import completion_time, percent_time_saved, schedule
from esec_drake.output_files import save_figure, write_json
from esec_drake.resources import reference_file

ACTIONS = ("take_down", "put_on_top", "shake", "push", "hide")
PAPER_TABLES = reference_file("paper_tables.json")
ORDERS = np.array(list(itertools.permutations(range(len(ACTIONS)))))  # (120, 5)
EXAMPLE = ("hide", "shake", "take_down", "push", "put_on_top")      # Figure 4, top
MODES = ("none", "sec", "esec")
OUTPUTS = ("chain.json", "figure4_histograms.png", "figure4_timeline.png")  # in --out
MAX_DRAWS = 100_000   # 12 million cases, about 3 GB


def paper_tables() -> dict:
    with open(PAPER_TABLES) as f:
        return json.load(f)


def draw_table1(draws: int, rng) -> dict:
    """(draws, 5) arrays of duration, ESEC and SEC prediction moments from Table 1.

    One realisation of an action is one standard-normal z: its duration and both its
    prediction moments lie at that same quantile (mean + sd * z), because a realisation
    that takes longer also reaches its events later (the paper's Figure 1D: prediction
    time is linear in total time). z is redrawn until 0 < prediction <= duration.
    """
    t1 = paper_tables()["table1_human_demonstration"]
    col = lambda key: np.array([t1[a][key] for a in ACTIONS])
    keys = {"duration": ("duration", "duration_sd"), "esec": ("esec_prediction", "esec_prediction_sd"),
            "sec": ("sec_prediction", "sec_prediction_sd")}
    mean = {k: col(m) for k, (m, _) in keys.items()}
    sd = {k: col(v) for k, (_, v) in keys.items()}
    z = rng.standard_normal((draws, len(ACTIONS)))
    for _ in range(100):
        x = {k: mean[k] + sd[k] * z for k in keys}
        bad = ((x["esec"] <= 0) | (x["sec"] <= 0) | (x["esec"] > x["duration"])
               | (x["sec"] > x["duration"]))
        if not bad.any():
            break
        z[bad] = rng.standard_normal(int(bad.sum()))
    else:
        raise RuntimeError("Table 1 draws kept violating 0 < prediction <= duration")
    return {"none": x["duration"], "sec": x["sec"], "esec": x["esec"], "duration": x["duration"]}


def study_realisations(folder: str) -> dict:
    """Per action, arrays over variants of (duration, esec moment, sec moment)."""
    path, data = study_results(folder)
    trials = data["trials"]
    table = {}
    for k, trial in enumerate(trials):
        where = f"{path}: trials[{k}]"
        if not isinstance(trial, dict):
            raise BadInput(f"{where}: expected an object, got {type(trial).__name__}")
        for key in ("action", "variant", "mode", "tot", "correct", "t_pred"):
            if key not in trial:
                raise BadInput(f"{where}.{key}: missing")
        action, variant, mode = trial["action"], trial["variant"], trial["mode"]
        tot, t_pred = trial["tot"], trial["t_pred"]
        if not _number(tot) or not tot > 0:
            raise BadInput(f"{where}.tot: expected the trial's duration, a finite "
                              f"number > 0 s, got {tot!r}")
        if t_pred is not None and (not _number(t_pred) or t_pred < 0):
            raise BadInput(f"{where}.t_pred: expected null or a finite number >= 0 s, "
                              f"got {t_pred!r}")
        if not isinstance(trial["correct"], bool):
            raise BadInput(f"{where}.correct: expected true or false, got "
                              f"{trial['correct']!r}")
        if isinstance(variant, bool) or not isinstance(variant, int):
            raise BadInput(f"{where}.variant: expected an integer, got {variant!r}")
        hit = trial["correct"] and t_pred is not None
        moment = float(t_pred) if hit else float(tot)
        if action in ACTIONS and mode in ("esec", "sec"):
            row = table.setdefault(action, {}).setdefault(variant, {"duration": float(tot)})
            row[mode] = min(moment, float(tot))
    missing = [a for a in ACTIONS if a not in table]
    if missing:
        raise BadInput(f"{path}: no trials of {', '.join(missing)}")
    out = {}
    for action, variants in table.items():
        rows = [v for v in variants.values() if "esec" in v and "sec" in v]
        if not rows:
            raise BadInput(f"{path}: {action} has no variant with both an esec and a sec trial")
        out[action] = {key: np.array([r[key] for r in rows]) for key in ("duration", "esec", "sec")}
    return out


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def draw_study(folder: str, draws: int, rng) -> dict:
    """(draws, 5) arrays: one random variant of each action per draw."""
    real = study_realisations(folder)
    pick = [rng.integers(0, len(real[a]["duration"]), draws) for a in ACTIONS]
    arrays = {key: np.stack([real[a][key][p] for a, p in zip(ACTIONS, pick)], axis=1)
              for key in ("duration", "esec", "sec")}
    return {"none": arrays["duration"], "sec": arrays["sec"], "esec": arrays["esec"],
            "duration": arrays["duration"]}


def evaluate(draw: dict) -> dict:
    """Completion times (draws, 120) of every draw in every order, per mode."""
    d = draw["duration"][:, ORDERS]
    return {mode: completion_time(d, draw[mode][:, ORDERS]) for mode in MODES}


def order_index(actions) -> int:
    idx = tuple(ACTIONS.index(a) for a in actions)
    return int(np.flatnonzero((ORDERS == idx).all(axis=1))[0])


def summarise(times: dict, columns) -> dict:
    none = times["none"][:, columns]
    out = {"none": {"mean": float(none.mean()), "sd": float(none.std())}}
    for mode in ("sec", "esec"):
        t = times[mode][:, columns]
        out[mode] = {"mean": float(t.mean()), "sd": float(t.std()),
                     "P": percent_time_saved(t, none)}
    return out


def table2_text(result: dict, paper: dict) -> str:
    rows = paper["table2_sequences"]["rows"]
    head = (f"{'sequence':42} {'none':>11} {'SEC':>11} {'P':>5} {'ESEC':>11} {'P':>5}"
            f"   | paper: {'none':>10} {'SEC':>11} {'P':>5} {'ESEC':>11} {'P':>5}")
    lines = [head, "-" * len(head)]
    none_paper = paper["table2_sequences"]["human_total_without_prediction"]
    for seq, row in zip(result["sequences"], rows):
        name = f"{row['sequence']} " + ", ".join(seq["actions"])
        n, s, e = seq["none"], seq["sec"], seq["esec"]
        lines.append(
            f"{name:42} {n['mean']:5.1f} ({n['sd']:3.1f}) {s['mean']:5.1f} ({s['sd']:3.1f}) {s['P']:5.1f}"
            f" {e['mean']:5.1f} ({e['sd']:3.1f}) {e['P']:5.1f}"
            f"   | {none_paper['mean']:5.1f} ({none_paper['sd']:3.1f})"
            f" {row['human_sec']:5.1f} ({row['human_sec_sd']:3.1f}) {row['human_sec_P']:5.1f}"
            f" {row['human_esec']:5.1f} ({row['human_esec_sd']:3.1f}) {row['human_esec_P']:5.1f}")
    avg = paper["table2_sequences"]["average_P"]
    ours_sec = np.mean([s["sec"]["P"] for s in result["sequences"]])
    ours_esec = np.mean([s["esec"]["P"] for s in result["sequences"]])
    lines.append(f"{'average P over the three':42} {'':11} {'':11} {ours_sec:5.1f} {'':11} {ours_esec:5.1f}"
                 f"   | {'':11} {'':11} {avg['human_sec']:5.1f} {'':11} {avg['human_esec']:5.1f}")
    a = result["all_orders"]
    lines.append(f"{'all 120 orders':42} {a['none']['mean']:5.1f} ({a['none']['sd']:3.1f})"
                 f" {a['sec']['mean']:5.1f} ({a['sec']['sd']:3.1f}) {a['sec']['P']:5.1f}"
                 f" {a['esec']['mean']:5.1f} ({a['esec']['sd']:3.1f}) {a['esec']['P']:5.1f}")
    return "\n".join(lines)


def plot_histograms(times: dict, path: str, paper_none_mean: float) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 3.6))
    bins = np.arange(20, 95, 0.5)
    for mode, colour, label in (("none", "0.5", "no prediction"), ("sec", "tab:blue", "SEC"),
                                ("esec", "tab:red", "ESEC")):
        ax.hist(times[mode].ravel(), bins=bins, histtype="step", color=colour, label=label, lw=1.5)
    ax.annotate("", xy=(paper_none_mean, 0), xytext=(paper_none_mean, ax.get_ylim()[1] * 0.25),
                arrowprops={"arrowstyle": "->"})
    ax.set_xlabel("sequence completion time [s]")
    ax.set_ylabel("cases")
    ax.set_title(f"{times['none'].size:,} cases (all orders of the five actions)")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path, dpi=130)
    plt.close(fig)


def plot_timeline(durations, esec_moments, actions, path: str) -> float:
    """Figure 4 top: the two agents' actions with ESEC prediction; returns completion."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    starts, ends = schedule(durations, esec_moments)
    _, ends_none = schedule(durations, durations)
    fig, ax = plt.subplots(figsize=(8, 2.6))
    row = lambda k: 1 if k % 2 == 0 else 0          # agent 1 on top
    for k, a in enumerate(actions):
        ax.barh(row(k), durations[k], left=starts[k], height=0.5, edgecolor="white", lw=2,
                color="black" if row(k) else "tab:pink", alpha=0.85)
        ax.text(starts[k] + 0.3, row(k), a.replace("_", " "), va="center", color="white", fontsize=8)
        if k + 1 < len(actions):
            # the prediction of action k (dashed), and the wait when the other agent's own
            # action has not yet ended (dotted, slanted to where it really starts)
            t, y0, y1 = starts[k] + esec_moments[k], row(k), row(k + 1)
            tip = y1 + (0.3 if y1 < y0 else -0.3)
            ax.annotate("", xy=(t, tip), xytext=(t, y0 + (0.25 if y1 > y0 else -0.25)),
                        arrowprops={"arrowstyle": "->", "ls": "--", "color": "tab:red"})
            if starts[k + 1] > t + 1e-9:
                ax.annotate("", xy=(starts[k + 1], tip), xytext=(t, tip),
                            arrowprops={"arrowstyle": "->", "ls": ":", "color": "tab:red"})
    ax.set_yticks([0, 1], ["agent 2", "agent 1"])
    ax.set_xlabel("time [s]")
    done = ends.max()
    ax.set_title(f"{' - '.join(a.replace('_', ' ') for a in actions)}: {done:.1f} s with ESEC, "
                 f"{ends_none.max():.1f} s without prediction (P = {(1 - done / ends_none.max()) * 100:.1f})",
                 fontsize=9)
    fig.tight_layout()
    save_figure(fig, path, dpi=130)
    plt.close(fig)
    return float(done)


def run(source: str, draws: int, seed: int, out: str) -> dict:
    in_range(draws, "--draws", 1, MAX_DRAWS, integer=True)
    in_range(seed, "--seed", 0, None, integer=True)
    if source != "table1" and not (source.startswith("study:") and len(source) > len("study:")):
        raise BadInput(f"--source: unknown source {source!r}; valid: table1, study:DIR")
    out_folder(out)
    outputs = Outputs([os.path.join(source[len("study:"):], "results.json")]
                      if source.startswith("study:") else [])
    for name in OUTPUTS:   # a bad --out fails before the work
        outputs.add(os.path.join(out, name), "--out")
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    if source == "table1":
        draw = draw_table1(draws, rng)
    else:
        draw = draw_study(source[len("study:"):], draws, rng)
    times = evaluate(draw)
    seconds = time.perf_counter() - start

    paper = paper_tables()
    sequences = []
    for row in paper["table2_sequences"]["rows"]:
        idx = order_index(row["actions"])
        sequences.append({"actions": row["actions"], **summarise(times, [idx])})
    result = {"source": source, "seed": seed, "draws": draws, "cases": int(times["none"].size),
              "seconds": round(seconds, 3), "sequences": sequences,
              "all_orders": summarise(times, slice(None))}
    write_json(os.path.join(out, "chain.json"), result)
    plot_histograms(times, os.path.join(out, "figure4_histograms.png"),
                    paper["table2_sequences"]["human_total_without_prediction"]["mean"])
    mean_d = draw["duration"].mean(axis=0)
    mean_e = np.minimum(draw["esec"].mean(axis=0), mean_d)
    order = [ACTIONS.index(a) for a in EXAMPLE]
    plot_timeline(mean_d[order], mean_e[order], EXAMPLE, os.path.join(out, "figure4_timeline.png"))
    return result


def parser() -> CommandParser:
    p = CommandParser("chain", __doc__)
    p.add_argument("--source", default="table1", help="where the actions' durations and "
                   "prediction moments come from: table1 (the paper's Table 1, default) or "
                   "study:DIR (a block-world study's DIR/results.json)")
    p.add_argument("--draws", type=int, default=10000, help=f"draws of the five actions, "
                   f"each played in all 120 orders: 1..{MAX_DRAWS} (about 30 kB of memory "
                   "each; default 10000)")
    p.add_argument("--seed", type=int, default=0, help="seed of the draws, >= 0 (default 0)")
    p.add_argument("--out", default="out/chain", metavar="DIR",
                   help="the folder of chain.json and the two figures (default out/chain)")
    return p


def main(argv=None) -> int:
    return run_main(parser(), chain, argv)


def chain(args) -> None:
    result = run(args.source, args.draws, args.seed, args.out)
    print(f"{result['cases']:,} cases ({result['draws']} draws x 120 orders) from {args.source} "
          f"in {result['seconds']:.2f} s")
    print(table2_text(result, paper_tables()))
    wrote(os.path.join(args.out, "chain.json"), "the completion times and P as JSON")
    wrote(os.path.join(args.out, "figure4_histograms.png"), "Figure 4, the histograms")
    wrote(os.path.join(args.out, "figure4_timeline.png"), "Figure 4, the example timeline")


if __name__ == "__main__":
    raise SystemExit(main())
