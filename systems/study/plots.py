"""The study's figures: predictive power per action (the paper's Figure 3a), prediction
time against total time (Figure 1d) and the confusion matrices, as PNG files written
through ``output_files.save_figure``."""
from __future__ import annotations

import os

from esec_drake.output_files import save_figure
from esec_drake.study.metrics import summary_modes

# Each mode's colour (and colour map of its confusion matrix)
COLOURS = {"esec": ("tab:red", "Reds"), "sec": ("tab:blue", "Blues"),
           "hmm": ("tab:green", "Greens")}


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_figure3a(trials: list[dict], summary: dict, path: str) -> None:
    """Median P per action, the modes side by side (ESEC red, SEC blue, HMM green),
    rank-ordered by the first mode's median, with every correct trial's P as a point."""
    import numpy as np
    plt = _pyplot()
    per = summary["per_action"]
    modes = summary_modes(summary)
    first = lambda a: per[a][modes[0]]["median_P"]
    actions = sorted(per, key=lambda a: -(first(a) if first(a) is not None else -1e9))
    x = np.arange(len(actions))
    width = 0.76 / len(modes)
    fig, ax = plt.subplots(figsize=(max(5.0, 1.0 * len(actions) + 2), 4.2))
    rng = np.random.default_rng(0)
    for k, mode in enumerate(modes):
        shift, colour = (k - (len(modes) - 1) / 2) * width, COLOURS[mode][0]
        med = [per[a][mode]["median_P"] or 0.0 for a in actions]
        ax.bar(x + shift, med, width=width, color=colour, alpha=0.55, label=mode.upper())
        for i, a in enumerate(actions):
            ps = [t["P"] for t in trials if t["action"] == a and t["mode"] == mode and t["P"] is not None]
            ax.scatter(x[i] + shift + rng.uniform(-0.3, 0.3, len(ps)) * width, ps, s=6,
                       color=colour, edgecolor="black", linewidth=0.2, zorder=3)
    ax.set_xticks(x, actions, rotation=30, ha="right")
    ax.set_ylabel("predictive power P [%]")
    ax.set_ylim(0, 100)
    ax.set_title("Predictive power per action (median; points: correct trials)")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_figure1d(trials: list[dict], path: str) -> None:
    """Prediction time vs total time, one panel per action: ESEC red dots, SEC open blue
    circles, HMM green squares (correct predictions), crosses for wrong ones; the dashed
    line is t = Tot."""
    import numpy as np
    plt = _pyplot()
    actions = list(dict.fromkeys(t["action"] for t in trials))
    cols = min(5, len(actions))
    rows = int(np.ceil(len(actions) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 2.8 * rows), squeeze=False)
    for ax, action in zip(axes.flat, actions):
        mine = [t for t in trials if t["action"] == action and t["tot"] is not None]
        # SEC as open blue circles under filled red ESEC dots: equal moments stay visible
        for mode, size, shape in (("hmm", 16, "s"), ("sec", 26, "o"), ("esec", 9, "o")):
            colour = COLOURS[mode][0]
            for ok, marker in ((True, shape), (False, "x")):
                pts = [(t["tot"], t["t_pred"]) for t in mine if t["mode"] == mode
                       and t["t_pred"] is not None and t["correct"] == ok]
                if not pts:
                    continue
                tot, tp = zip(*pts)
                style = ({"facecolors": "none", "edgecolors": colour} if mode != "esec" and ok
                         else {"color": colour})
                ax.scatter(tot, tp, s=size, marker=marker, linewidths=0.8,
                           label=f"{mode.upper()}{'' if ok else ' wrong'}", **style)
        tots = [t["tot"] for t in mine]
        if tots:
            lo, hi = min(tots), max(tots)
            ax.plot([lo, hi], [lo, hi], color="grey", linewidth=0.6, linestyle="--")
        ax.set_title(action)
        ax.set_xlabel("total time [s]")
        ax.set_ylabel("prediction time [s]")
        ax.set_ylim(bottom=0)
    for ax in list(axes.flat)[len(actions):]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        axes.flat[0].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_confusion(matrix: dict, mode: str, path: str) -> None:
    """A confusion matrix (``metrics.confusion``) as a heat map in the mode's colours."""
    import numpy as np
    plt = _pyplot()
    counts = np.array(matrix["counts"])
    fig, ax = plt.subplots(figsize=(1.0 + 0.6 * len(matrix["predicted"]),
                                    1.2 + 0.5 * len(matrix["true"])))
    ax.imshow(counts, cmap=COLOURS[mode][1], vmin=0)
    ax.set_xticks(range(len(matrix["predicted"])), matrix["predicted"], rotation=45, ha="right")
    ax.set_yticks(range(len(matrix["true"])), matrix["true"])
    top = counts.max() if counts.size else 0
    for i in range(counts.shape[0]):
        for j in range(counts.shape[1]):
            if counts[i, j]:
                ax.text(j, i, str(counts[i, j]), ha="center", va="center", fontsize=8,
                        color="white" if counts[i, j] > 0.6 * top else "black")
    ax.set_xlabel("predicted")
    ax.set_ylabel("true action")
    ax.set_title(f"{mode.upper()} confusion")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_names(modes) -> list[str]:
    """The file names of a study's figures with ``modes``."""
    return ["figure3a_P.png", "figure1d_times.png", *(f"confusion_{m}.png" for m in modes)]


def write_plots(trials: list[dict], summary: dict, out: str) -> list[str]:
    """The figures of a study in folder ``out`` (Figure 3A, Figure 1D, a confusion matrix
    per mode); returns their paths."""
    modes = summary_modes(summary)
    paths = [os.path.join(out, n) for n in plot_names(modes)]
    plot_figure3a(trials, summary, paths[0])
    plot_figure1d(trials, paths[1])
    for mode, path in zip(modes, paths[2:]):
        plot_confusion(summary["confusion"][mode], mode, path)
    return paths
