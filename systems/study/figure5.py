"""The paper's Figure 5 from a study: at which event column each action's chain becomes
unique (5A), and how the actions group by the similarity of their chains (5B).

The paper (Results, Figure 5, after Aksoy et al.'s 35 single-hand actions): every action
becomes unique at a known column (hit/flick, poke, bore/rub/rotate and lay at column 2,
none later than column 7), on average after 56 % of the action (P 43.94), and a
dendrogram of the actions' similarities, cut at 0.5, groups them roughly as people
would. Here, from the ESEC trials of an ``esec study``:

* **Columns** are counted from 1 as the paper's Figure 1 does (C1 the hand's first
  appearance, our column 0). An action's ``unique_at_column`` is the median over its
  trials of the oracle limit (the first column at which the trial's chain differs from
  every chain of every other action, ``predictor_core.oracle_columns``), the higher
  median where two are in the middle: a column every other trial has reached.
  ``predicted_at_column`` is the same for the column the ESEC predictor decides at
  (correct trials), ``median_P`` its median predictive power and
  ``mean_elapsed_fraction`` the mean of t_pred / tot over the correct trials (1 - P/100).
* **Similarity** is the project's one measure (``event_chain.similarity``, the paper's:
  Sim = (1 - Dis) x 100 with Dis the mean over cells of sqrt(D1 + D2 + D3)). The paper
  prints that sqrt; the authors' code divides it by sqrt(3), so that a cell differing in
  all three sub-tables counts 1 and Dis lies in [0, 1]. The dendrogram is cut on that
  normalised scale, ``dissimilarity = (1 - Sim / 100) / sqrt(3)``: only there is 0.5 the
  middle of the range, the meaning a threshold of 0.5 has; on the printed scale, whose
  maximum is sqrt(3), the same cut would join actions that share not even half of
  their relations. The class-mean dissimilarity of actions i and j is the mean over all
  pairs of a trial of i and a trial of j.
* **Linkage: average (UPGMA).** With classes of equal size the average linkage of two
  clusters is the mean dissimilarity over all pairs of their trials, the same quantity
  the leaves are built from, so the tree's heights read on the one scale the threshold
  is set on; single linkage would chain actions through one close pair, complete
  linkage would keep apart actions that differ in one trial.
"""
from __future__ import annotations

import statistics

import numpy as np

from esec_drake.event_chain.similarity import similarity_matrix

THRESHOLD = 0.5
LINKAGE = "average"
SCALE = "normalised: (1 - Sim/100) / sqrt(3), in [0, 1] (the authors' code)"
# The paper's figures for Aksoy et al.'s 35 actions (Results, Figure 5)
PAPER = {"mean_elapsed_fraction": 0.56, "mean_P": 43.94, "latest_column": 7,
         "hmm_P_below": 35.0, "esec_P_above": 60.0}


def _median_high(values):
    return statistics.median_high(values) if values else None


def recognition(trials: list[dict], actions: list[str]) -> dict:
    """Per action (ESEC trials): unique_at_column, its range, never_unique,
    predicted_at_column, median_P, mean_elapsed_fraction, correct and trials."""
    out = {}
    for action in actions:
        mine = [t for t in trials if t["mode"] == "esec" and t["action"] == action]
        unique = [t["oracle_column"] + 1 for t in mine if t["oracle_column"] is not None]
        correct = [t for t in mine if t["correct"]]
        fractions = [t["t_pred"] / t["tot"] for t in correct if t["tot"]]
        out[action] = {
            "trials": len(mine), "correct": len(correct),
            "unique_at_column": _median_high(unique),
            "unique_at_column_range": [min(unique), max(unique)] if unique else None,
            "never_unique": len(mine) - len(unique),
            "predicted_at_column": _median_high([t["prediction_column"] + 1 for t in correct]),
            "median_P": statistics.median([t["P"] for t in correct]) if correct else None,
            "mean_elapsed_fraction": float(np.mean(fractions)) if fractions else None,
        }
    return out


def class_dissimilarity(chains: dict) -> tuple[list[str], np.ndarray, np.ndarray]:
    """(actions, between, within): the class-mean normalised dissimilarity of every pair
    of actions of ``chains`` {action: [Esec]} (actions x actions, zero diagonal) and each
    action's mean over pairs of its own distinct trials (NaN with one trial)."""
    actions = list(chains)
    flat = [e for a in actions for e in chains[a]]
    dis = (1.0 - similarity_matrix(flat) / 100.0) / np.sqrt(3.0)
    bounds = np.cumsum([0] + [len(chains[a]) for a in actions])
    n = len(actions)
    between, within = np.zeros((n, n)), np.full(n, np.nan)
    for i in range(n):
        for j in range(n):
            block = dis[bounds[i]:bounds[i + 1], bounds[j]:bounds[j + 1]]
            if i != j:
                between[i, j] = block.mean()
            elif len(block) > 1:
                within[i] = block[~np.eye(len(block), dtype=bool)].mean()
    between = (between + between.T) / 2   # Sim is symmetric; guard the float sums
    return actions, between, within


def clusters(actions: list[str], between: np.ndarray, threshold: float = THRESHOLD):
    """(linkage matrix, clusters): average linkage of the class-mean dissimilarities and
    the groups of actions joined below ``threshold`` (each in the actions' order, the
    groups by their first action)."""
    from scipy.cluster.hierarchy import fcluster, linkage
    from scipy.spatial.distance import squareform
    if len(actions) < 2:
        return np.zeros((0, 4)), [list(actions)]
    z = linkage(squareform(between, checks=False), method=LINKAGE)
    labels = fcluster(z, t=threshold, criterion="distance")
    groups: dict = {}
    for action, label in zip(actions, labels):
        groups.setdefault(int(label), []).append(action)
    return z, list(groups.values())


def figure5(trials: list[dict], chains: dict) -> dict:
    """The content of figure5.json (see the module's docstring)."""
    actions = list(chains)
    per_action = recognition(trials, actions)
    names, between, within = class_dissimilarity(chains)
    z, groups = clusters(names, between)
    esec = [t for t in trials if t["mode"] == "esec"]
    correct = [t for t in esec if t["correct"]]
    fractions = [t["t_pred"] / t["tot"] for t in correct if t["tot"]]
    columns = [a["unique_at_column"] for a in per_action.values() if a["unique_at_column"]]
    return {
        "format": "esec-figure5/1",
        "actions": per_action,
        "overall": {
            "trials": len(esec), "correct": len(correct),
            "mean_elapsed_fraction": float(np.mean(fractions)) if fractions else None,
            "mean_P": float(np.mean([t["P"] for t in correct])) if correct else None,
            "median_P": statistics.median([t["P"] for t in correct]) if correct else None,
            "latest_unique_at_column": max(columns) if columns else None,
            "never_unique": sum(a["never_unique"] for a in per_action.values()),
        },
        "dendrogram": {"scale": SCALE, "linkage": LINKAGE, "threshold": THRESHOLD,
                       "clusters": groups, "actions": names,
                       "dissimilarity": np.round(between, 6).tolist(),
                       "within_class": [None if np.isnan(w) else round(float(w), 6)
                                        for w in within],
                       "linkage_matrix": np.round(z, 6).tolist()},
        "paper": PAPER,
    }


# ----------------------------------------------------------------------------- plots

def plot_figure5a(data: dict, path: str) -> None:
    """Actions grouped by the column at which their chains become unique, one column of
    names per event column (as the paper draws Figure 5A), each with its median P."""
    from esec_drake.output_files import save_figure
    from esec_drake.study.plots import _pyplot
    plt = _pyplot()
    per = data["actions"]
    by_column: dict = {}
    for action, a in per.items():
        by_column.setdefault(a["unique_at_column"], []).append(action)
    known = [c for c in by_column if c is not None]
    # every column from the first to the last, empty ones too, as the paper's axis
    slots = (list(range(min(known), max(known) + 1)) if known else []) \
        + ([None] if None in by_column else [])
    tallest = max(len(v) for v in by_column.values())
    fig, ax = plt.subplots(figsize=(1.6 + 1.7 * len(slots), 1.4 + 0.42 * tallest))
    for x, column in enumerate(slots):
        for y, action in enumerate(sorted(by_column.get(column, ()))):
            p = per[action]["median_P"]
            ax.text(x, -y, f"{action}\n(P {p:.0f})" if p is not None else f"{action}\n(no P)",
                    ha="center", va="center", fontsize=8,
                    bbox={"boxstyle": "round", "facecolor": "#fde0dd", "edgecolor": "grey"})
    ax.set_xticks(range(len(slots)),
                  [f"column {c}" if c is not None else "never unique" for c in slots])
    ax.set_xlim(-0.6, len(slots) - 0.4)
    ax.set_ylim(-tallest + 0.4, 0.6)
    ax.set_yticks([])
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    o = data["overall"]
    frac = o["mean_elapsed_fraction"]
    ax.set_title("Figure 5A: the column at which each action's ESEC becomes unique"
                 + (f"\nrecognised after {100 * frac:.0f} % of the action on average "
                    f"(paper 56 %), mean P {o['mean_P']:.1f} (paper 43.94)" if frac else ""),
                 fontsize=9)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_figure5b(data: dict, path: str) -> None:
    """The dendrogram of the class-mean dissimilarities, cut at the threshold."""
    from scipy.cluster.hierarchy import dendrogram

    from esec_drake.output_files import save_figure
    from esec_drake.study.plots import _pyplot
    plt = _pyplot()
    d = data["dendrogram"]
    fig, ax = plt.subplots(figsize=(4.0 + 0.22 * len(d["actions"]), 0.9 + 0.3 * len(d["actions"])))
    if len(d["actions"]) > 1:
        dendrogram(np.array(d["linkage_matrix"]), labels=d["actions"], orientation="right",
                   color_threshold=d["threshold"], above_threshold_color="grey", ax=ax)
    ax.axvline(d["threshold"], color="black", linestyle="--", linewidth=0.8)
    ax.set_xlabel("class-mean dissimilarity, (1 - Sim/100) / sqrt(3)")
    ax.set_title(f"Figure 5B: {d['linkage']} linkage, cut at {d['threshold']:g} "
                 f"({len(d['clusters'])} clusters)", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
