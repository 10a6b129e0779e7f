"""From an experiment file's answers to the paper's human figures.

Each counted trial (not training) becomes one record: participant, action, variant,
press time on the stimulus's clock (None: no press), chosen action, correct, P = (1 -
T / Tot) x 100 with T the press time after the hand's first appearance (``t0``) and Tot
the ESEC study's (both from the stimulus's ESEC summary), the ESEC column current at the
press (the last one whose onset is not after it) and its offset from the ESEC's
prediction column (0: the participant pressed during the column at which the ESEC
decided; None when the ESEC made no correct prediction). P is given for correct answers
with a press, as the paper's. ``served`` counts how often the trial was sent to the
browser: more than 1 after a reload in the middle of a trial, when the participant had
seen its start before.

Figures (matplotlib, as the study's):

* 2A: P per trial of one action for up to five participants, the ESEC's median P dashed;
* 2B: each participant's mean P against their number of recognition errors;
* 2C: mean P over participants against trial index (learning);
* 3A: the ESEC's median P per action as bars, the participants' mean P as dots;
* 3B: per action, the histogram of the press column relative to the ESEC's.
"""
from __future__ import annotations

import bisect
import os
import statistics

from esec_drake.prediction.predictor_core import predictive_power

FIGURES = {
    "figure2a": "figure2a_P_per_trial.png",
    "figure2b": "figure2b_P_against_errors.png",
    "figure2c": "figure2c_learning.png",
    "figure3a": "figure3a_human_and_esec_P.png",
    "figure3b": "figure3b_press_columns.png",
}


# s: times on the stimulus's clock are frames (33 ms apart) written to 6 decimals, so two
# times this close are the same frame
SAME_FRAME = 1e-4


def press_column(columns: list[float], press_time: float) -> int:
    """The index of the column current at ``press_time``: the last with onset <= it."""
    return max(0, bisect.bisect_right(columns, press_time + SAME_FRAME) - 1)


def trial_records(answers: list[dict], stimuli: dict[int, dict]) -> list[dict]:
    """One record per counted (not training) answer, in participant and trial order;
    ``trial`` is the counted trial's number for its participant, 1, 2, ..."""
    records, counted = [], {}
    for a in answers:
        if a["training"]:
            continue
        esec = stimuli[a["stimulus_id"]]["esec"]
        counted[a["participant"]] = counted.get(a["participant"], 0) + 1
        correct = a["chosen"] == a["action"]
        press = a["press_time"]
        column = offset = P = None
        if press is not None:
            column = press_column(esec["columns"], press)
            # a press before the hand appeared is at T = 0 (P = 100): a guess from the
            # start situation, column 0
            T = max(0.0, press - esec["t0"])
            P = predictive_power(T, esec["tot"]) if correct else None
            pred = esec["prediction"]
            if pred["action"] == a["action"] and pred["column"] is not None:
                offset = column - pred["column"]
        esec_P = None
        if esec["prediction"]["action"] == a["action"] and esec["prediction"]["t"] is not None:
            esec_P = predictive_power(esec["prediction"]["t"] - esec["t0"], esec["tot"])
        records.append({
            "participant": a["participant"], "trial": counted[a["participant"]],
            "trial_index": a["trial_index"], "action": a["action"], "variant": a["variant"],
            "press_time": press, "chosen": a["chosen"], "correct": correct,
            "P": None if P is None else round(P, 3), "tot": esec["tot"], "t0": esec["t0"],
            "esec_column": column, "esec_prediction_column": esec["prediction"]["column"],
            "column_offset": offset, "esec_P": None if esec_P is None else round(esec_P, 3),
            "served": a.get("served", 1)})
    return records


def _mean(values):
    values = [v for v in values if v is not None]
    return statistics.fmean(values) if values else None


def _median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def summarise(records: list[dict], actions: list[str]) -> dict:
    """Per action and per participant: trials, correct, mean and median P, the ESEC's
    median P, and the press columns' offsets from the ESEC's."""
    per_action = {}
    for action in actions:
        rs = [r for r in records if r["action"] == action]
        offsets = [r["column_offset"] for r in rs if r["column_offset"] is not None]
        esec_by_variant = {r["variant"]: r["esec_P"] for r in rs}
        per_action[action] = {
            "trials": len(rs), "correct": sum(r["correct"] for r in rs),
            "pressed": sum(r["press_time"] is not None for r in rs),
            "human_P_median": _median(r["P"] for r in rs),
            "human_P_mean": _mean(r["P"] for r in rs),
            "esec_P_median": _median(esec_by_variant.values()),
            "offset_median": _median(offsets), "offsets": offsets}
    per_participant = {}
    for number in sorted({r["participant"] for r in records}):
        rs = [r for r in records if r["participant"] == number]
        per_participant[str(number)] = {"trials": len(rs),
                                        "errors": sum(not r["correct"] for r in rs),
                                        "P_mean": _mean(r["P"] for r in rs)}
    return {"actions": per_action, "participants": per_participant,
            "trials": len(records), "correct": sum(r["correct"] for r in records)}


def format_summary(summary: dict) -> str:
    def num(x, fmt="5.1f"):
        return "    -" if x is None else format(x, fmt)
    lines = ["action        trials  correct  human P (median)  ESEC P (median)  press column - ESEC's (median)"]
    for action, s in summary["actions"].items():
        if not s["trials"]:
            continue
        lines.append(f"{action:12s}  {s['trials']:6d}  {s['correct']:7d}  {num(s['human_P_median']):>16s}"
                     f"  {num(s['esec_P_median']):>15s}  {num(s['offset_median'], '+.1f'):>8s}")
    lines.append(f"{len(summary['participants'])} participants, {summary['trials']} trials, "
                 f"{summary['correct']} correct")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- figures

def _pyplot():
    from esec_drake.study.plots import _pyplot as pyplot
    return pyplot()


def _save(fig, path: str, **savefig_args) -> str:
    from esec_drake.output_files import save_figure
    save_figure(fig, path, dpi=120, **savefig_args)
    _pyplot().close(fig)
    return path


def figure2a(records, action: str | None, path: str) -> str:
    """P per trial of ``action`` (default: the one with the most correct presses) for up
    to five participants."""
    plt = _pyplot()
    if action is None:
        counts = {}
        for r in records:
            if r["P"] is not None:
                counts[r["action"]] = counts.get(r["action"], 0) + 1
        action = max(counts, key=counts.get) if counts else (records[0]["action"] if records else "")
    rs = [r for r in records if r["action"] == action]
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for number in sorted({r["participant"] for r in rs})[:5]:
        mine = [r for r in rs if r["participant"] == number]
        ax.plot(range(1, len(mine) + 1), [r["P"] if r["P"] is not None else float("nan")
                                          for r in mine], "o-", label=f"participant {number}")
    esec = _median(r["esec_P"] for r in rs)
    if esec is not None:
        ax.axhline(esec, ls="--", color="k", label="ESEC (median)")
    ax.set(xlabel=f"trial of {action.replace('_', ' ')}", ylabel="P (%)",
           title=f"Figure 2A: predictive power per trial, {action.replace('_', ' ')}")
    ax.legend(fontsize="small")
    return _save(fig, path, bbox_inches="tight")


def figure2b(summary, path: str) -> str:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.0, 4.0))
    parts = summary["participants"]
    xs = [p["errors"] for p in parts.values()]
    ys = [p["P_mean"] if p["P_mean"] is not None else float("nan") for p in parts.values()]
    ax.scatter(xs, ys)
    for number, x, y in zip(parts, xs, ys):
        ax.annotate(number, (x, y), fontsize="x-small", xytext=(3, 3), textcoords="offset points")
    ax.set(xlabel="recognition errors", ylabel="mean P (%)",
           title="Figure 2B: each participant's P and errors")
    return _save(fig, path, bbox_inches="tight")


def figure2c(records, path: str) -> str:
    plt = _pyplot()
    by_trial: dict[int, list] = {}
    for r in records:
        by_trial.setdefault(r["trial"], []).append(r["P"])
    trials = sorted(by_trial)
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    means = [_mean(by_trial[t]) for t in trials]
    ax.plot(trials, [m if m is not None else float("nan") for m in means], ".-")
    ax.set(xlabel="trial (in the order each participant saw them)", ylabel="mean P (%)",
           title="Figure 2C: learning, mean P over participants per trial")
    return _save(fig, path, bbox_inches="tight")


def figure3a(records, summary, path: str) -> str:
    plt = _pyplot()
    actions = [a for a, s in summary["actions"].items() if s["trials"]]
    fig, ax = plt.subplots(figsize=(8.0, 4.0))
    esec = [summary["actions"][a]["esec_P_median"] for a in actions]
    ax.bar(range(len(actions)), [e if e is not None else 0.0 for e in esec], color="#9ecae1",
           label="ESEC (median P)")
    for i, action in enumerate(actions):
        for number in sorted({r["participant"] for r in records}):
            p = _mean(r["P"] for r in records if r["action"] == action and r["participant"] == number)
            if p is not None:
                ax.plot(i + (number * 7 % 21 - 10) / 50.0, p, "k.", alpha=0.7)   # jittered
    ax.plot([], [], "k.", label="a participant's mean P")
    ax.set_xticks(range(len(actions)), [a.replace("_", " ") for a in actions], rotation=30)
    ax.set(ylabel="P (%)", title="Figure 3A: predictive power, ESEC and people")
    ax.legend(fontsize="small")
    return _save(fig, path, bbox_inches="tight")


def figure3b(summary, path: str) -> str:
    plt = _pyplot()
    actions = [a for a, s in summary["actions"].items() if s["trials"]]
    cols = 5
    rows = max(1, (len(actions) + cols - 1) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(12.0, 2.6 * rows), squeeze=False)
    for ax in axes.flat[len(actions):]:
        ax.axis("off")
    for ax, action in zip(axes.flat, actions):
        offsets = summary["actions"][action]["offsets"]
        if offsets:
            lo, hi = min(min(offsets), -1), max(max(offsets), 1)
            ax.hist(offsets, bins=[b - 0.5 for b in range(lo, hi + 2)], color="#6baed6")
        ax.axvline(0, color="k", lw=0.8)
        ax.set_title(action.replace("_", " "), fontsize="small")
        ax.set_xlabel("press column - ESEC's", fontsize="x-small")
    fig.suptitle("Figure 3B: the column people pressed in, relative to the ESEC's prediction")
    fig.tight_layout()
    return _save(fig, path)


def write_figures(records, summary, out: str, action: str | None = None) -> list[str]:
    return [figure2a(records, action, os.path.join(out, FIGURES["figure2a"])),
            figure2b(summary, os.path.join(out, FIGURES["figure2b"])),
            figure2c(records, os.path.join(out, FIGURES["figure2c"])),
            figure3a(records, summary, os.path.join(out, FIGURES["figure3a"])),
            figure3b(summary, os.path.join(out, FIGURES["figure3b"]))]
