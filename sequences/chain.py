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
OUT/figure4_histograms.png and OUT/figure4_timeline.png.
"""
from __future__ import annotations

import argparse
import itertools
import json
import os
import sys
import time

import numpy as np

from esec_drake.cli.main import prog as command_prog
from esec_drake.game.timing import completion_time, percent_time_saved, schedule
from esec_drake.output_files import OutputError, check_output_path, save_figure, write_json
from esec_drake.resources import reference_file

ACTIONS = ("take_down", "put_on_top", "shake", "push", "hide")
PAPER_TABLES = reference_file("paper_tables.json")
ORDERS = np.array(list(itertools.permutations(range(len(ACTIONS)))))  # (120, 5)
EXAMPLE = ("hide", "shake", "take_down", "push", "put_on_top")      # Figure 4, top
MODES = ("none", "sec", "esec")
OUTPUTS = ("chain.json", "figure4_histograms.png", "figure4_timeline.png")  # in --out


class SourceError(Exception):
    """A bad --source, --draws or --out: reported as one line, exit status 2."""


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
    path = os.path.join(folder, "results.json")
    try:
        with open(path) as f:
            trials = json.load(f)["trials"]
    except FileNotFoundError:
        raise SourceError(f"{path}: no such file (run esec study --out {folder})")
    except (json.JSONDecodeError, KeyError, TypeError) as e:
        raise SourceError(f"{path}: not a study results file ({e})")
    table = {}
    for k, trial in enumerate(trials):
        try:
            action, variant, mode = trial["action"], int(trial["variant"]), trial["mode"]
            tot = float(trial["tot"])
            hit = trial["correct"] and trial["t_pred"] is not None
            moment = float(trial["t_pred"]) if hit else tot
        except (KeyError, TypeError, ValueError) as e:
            raise SourceError(f"{path}: trials[{k}]: {e}")
        if action in ACTIONS and mode in ("esec", "sec"):
            row = table.setdefault(action, {}).setdefault(variant, {"duration": tot})
            row[mode] = min(moment, tot)
    missing = [a for a in ACTIONS if a not in table]
    if missing:
        raise SourceError(f"{path}: no trials of {', '.join(missing)}")
    out = {}
    for action, variants in table.items():
        rows = [v for v in variants.values() if "esec" in v and "sec" in v]
        if not rows:
            raise SourceError(f"{path}: {action} has no variant with both an esec and a sec trial")
        out[action] = {key: np.array([r[key] for r in rows]) for key in ("duration", "esec", "sec")}
    return out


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
    if draws < 1:
        raise SourceError(f"--draws must be >= 1, got {draws}")
    for name in OUTPUTS:   # a bad --out fails before the work
        try:
            check_output_path(os.path.join(out, name))
        except OutputError as e:
            raise SourceError(str(e)) from None
    rng = np.random.default_rng(seed)
    start = time.perf_counter()
    if source == "table1":
        draw = draw_table1(draws, rng)
    elif source.startswith("study:") and len(source) > len("study:"):
        draw = draw_study(source[len("study:"):], draws, rng)
    else:
        raise SourceError(f"unknown source {source!r}; valid: table1, study:DIR")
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


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog=command_prog("chain"), description=__doc__.split("\n\n")[0])
    p.add_argument("--source", default="table1", help="table1 (default) or study:DIR")
    p.add_argument("--draws", type=int, default=10000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="out/chain")
    args = p.parse_args(argv)
    try:
        result = run(args.source, args.draws, args.seed, args.out)
    except SourceError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{result['cases']:,} cases ({result['draws']} draws x 120 orders) from {args.source} "
          f"in {result['seconds']:.2f} s")
    print(table2_text(result, paper_tables()))
    print(f"wrote {os.path.join(args.out, 'chain.json')}, figure4_histograms.png, figure4_timeline.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
