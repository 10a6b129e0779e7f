"""The block-world study (the paper's VR study, re-created): how early is an action known?

    python -m sequences.study [--variants 30] [--train 20] [--seed S]
                              [--perception camera|oracle] [--noise-mm SIGMA] [--dropout F]
                              [--actions a,b,...] [--jobs 2] [--out DIR]
                              [--library PATH] [--build-library] [--sweep]

Every action of ``systems.block_world_actions.ACTIONS`` (or the ``--actions`` given) is
simulated in ``--variants`` evaluation variants, ids ``seed * 100000 + 0 .. N-1``, and
each chain is predicted against the template libraries in both modes (ESEC and SEC).

Libraries: ``--library PATH`` names a pair of ``esec-library/1`` files, one per mode,
``<stem>_esec.json`` and ``<stem>_sec.json`` where the stem is PATH without ``.json``
(and without a trailing ``_esec`` / ``_sec``); a directory PATH stands for
``PATH/block_world.json``. The default PATH is the committed
``libraries/block_world.json``, i.e. ``libraries/block_world_esec.json`` and
``libraries/block_world_sec.json``. ``--build-library`` first simulates the training
variants (ids ``50000 + seed * 100000 + 0 .. T-1``, never evaluated) with the geometry
oracle, calibrates both libraries (``predictor_core.calibrate``, 20 templates per class)
and writes them there.

Chains are cached as ``esec/1`` JSON under
``DIR/chains/<perception>-s<sigma mm>-d<dropout>/<action>-<variant>.json`` and re-used
when present and made by the same code: each file carries ``source_fingerprint``, a hash
of the files that decide a chain (``chain_fingerprint``: systems/ without the predictor,
diagrams/, models/, sequences/scenes/); a file with another fingerprint is simulated
again. A library records the fingerprint of its training chains too, and evaluating with
a library of other code prints a warning. The
camera's depth noise of a trial is seeded with ``crc32("<action>/<variant>")``, the same
for every noise level (common random numbers across the sweep).

Per trial and mode: ``t_pred`` = time of the deciding column minus the time of the chain's
first column (the hand's first appearance); ``P = (1 - t_pred / tot) * 100`` for a correct
prediction, null otherwise; ``oracle_column`` = the earliest column where the trial's
chain prefix is unique among all evaluated chains of the other actions
(``predictor_core.oracle_columns``; SEC chains in SEC mode). A wrong or missing
prediction is an error: it stays in every accuracy denominator.

Writes ``DIR/results.json`` (trials and summary), prints a per-action table and plots
``DIR/figure3a_P.png``, ``DIR/figure1d_times.png``, ``DIR/confusion_esec.png``,
``DIR/confusion_sec.png``. ``--sweep`` instead runs the camera at sigma = 0, 1, 2, 4 mm
and at 2 mm with 5 % pixel dropout and writes ``DIR/sweep.json`` with a table of accuracy
and median P per mode. Bad options end with exit status 2 and one line on stderr.
"""
from __future__ import annotations

import argparse
import functools
import hashlib
import json
import math
import os
import statistics
import sys
import time
import traceback
import zlib

from esec_drake.prediction.library import (
    DEFAULT_LIBRARY,
    LibraryError,
    library_paths,
    load_library,
    save_library,
)
from esec_drake.prediction.predictor_core import predictive_power

MODES = ("esec", "sec")
PERCEPTIONS = ("camera", "oracle")
EVAL_BASE = 100000          # evaluation variant = seed * EVAL_BASE + i
TRAIN_OFFSET = 50000        # training variant = TRAIN_OFFSET + seed * EVAL_BASE + i
TEMPLATES_PER_CLASS = 20
SWEEP = ((0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (4.0, 0.0), (2.0, 0.05))  # (sigma mm, dropout)
UNKNOWN = "unknown"
# What makes a chain: a cached chain is re-used only if these files are unchanged.
CHAIN_SOURCES = ("systems", "diagrams", "models", os.path.join("sequences", "scenes"))
# Modules that only read chains, and the robot cell's and the game's own files (their models,
# Systems and scenarios decide no block-world chain).
NOT_CHAIN_SOURCES = {"predictor.py", "predictor_core.py", "chain_timing.py", "similarity.py",
                     "esec_table.py",
                     "robot_cell", "robot_cell.py", "robot_cell.yaml", "robot_actions.py",
                     "robot_demonstrations.py", "dmp_core.py", "dmp_trajectory_source.py",
                     "joint_path.py", "hand_geometry.py", "hand_controller.py",
                     "grasp_monitor.py",
                     "observation_gate.py", "sequencer.py", "sequencer_core.py",
                     "robot_game.py"}
EXIT_BAD_INPUT = 2
EXIT_FAILED = 1


class StudyInputError(Exception):
    """Bad options or input files: one line on stderr, exit status 2."""


class StudyFailed(Exception):
    """A simulation failed: one line on stderr (after the worker's traceback), exit 1."""


# ----------------------------------------------------------------------------- variants

def eval_variants(seed: int, n: int) -> list[int]:
    return [seed * EVAL_BASE + i for i in range(n)]


def train_variants(seed: int, n: int) -> list[int]:
    return [TRAIN_OFFSET + seed * EVAL_BASE + i for i in range(n)]


def noise_seed(action: str, variant: int) -> int:
    """The depth-noise seed of one trial (independent of the noise level)."""
    return zlib.crc32(f"{action}/{variant}".encode())


def available_actions() -> list[str]:
    """The actions of the block world, read now (others add to ACTIONS over time)."""
    from esec_drake.block_world.actions import ACTIONS
    return list(ACTIONS)


# ----------------------------------------------------------------------------- chains

@functools.lru_cache(maxsize=1)
def chain_fingerprint() -> str:
    """A hash of the files that decide a simulated chain (CHAIN_SOURCES: the Systems, the
    Diagram builders, the models and the scenario, without the predictor and other
    modules that only read chains). Stored in every cached chain."""
    h = hashlib.sha256()
    for top in CHAIN_SOURCES:
        for root, dirs, files in os.walk(os.path.join(REPO, top)):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__" and d not in NOT_CHAIN_SOURCES)
            for name in sorted(files):
                if name in NOT_CHAIN_SOURCES or name.endswith((".pyc", ".tmp")):
                    continue
                path = os.path.join(root, name)
                h.update(os.path.relpath(path, REPO).encode() + b"\0")
                with open(path, "rb") as f:
                    h.update(f.read() + b"\0")
    return h.hexdigest()[:16]


def chain_folder(out: str, perception: str, sigma_mm: float, dropout: float) -> str:
    return os.path.join(out, "chains", f"{perception}-s{sigma_mm:g}-d{dropout:g}")


def chain_file(folder: str, action: str, variant: int) -> str:
    return os.path.join(folder, f"{action}-{variant}.json")


def _simulate_task(task):
    """Worker: simulate one (action, variant, perception, sigma_mm, dropout)."""
    action, variant, perception, sigma_mm, dropout = task
    try:
        from esec_drake.diagrams.block_world import DepthNoiseConfig, simulate_scene
        noise = DepthNoiseConfig(sigma_mm / 1000.0, dropout, noise_seed(action, variant))
        run = simulate_scene(action, variant, perception, noise=noise)
        return task, run.esec.to_json(), None
    except Exception as e:  # reported by the parent with the worker's traceback
        return task, None, (f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}",
                            traceback.format_exc())


def _worker_init():
    import esec_drake.diagrams.block_world  # noqa: F401  (Drake and the scene once per worker)


class Progress:
    """A one-line progress bar on stderr: label, done/total, elapsed, ETA."""

    def __init__(self, label: str, total: int, stream=None):
        self.label, self.total, self.done = label, total, 0
        self.stream = stream or sys.stderr
        # redrawn on every step on a terminal; in a log file every 10 s at most
        self.period = 0.0 if getattr(self.stream, "isatty", lambda: False)() else 10.0
        self.start = self.shown = time.perf_counter()
        self.closed = False
        self.show()

    def show(self, end: str = "") -> None:
        now = time.perf_counter()
        if not end and self.done and now - self.shown < self.period:
            return
        self.shown = now
        elapsed = now - self.start
        eta = elapsed / self.done * (self.total - self.done) if self.done else float("nan")
        width = 24
        filled = int(width * self.done / self.total) if self.total else width
        bar = "#" * filled + "." * (width - filled)
        eta_text = "--" if math.isnan(eta) else f"{eta:.0f}s"
        self.stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total}  "
                          f"elapsed {elapsed:.0f}s  ETA {eta_text}   {end}")
        self.stream.flush()

    def step(self) -> None:
        self.done += 1
        self.show()

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self.show("\n")


class ChainSource:
    """Simulates chains (in a worker pool when jobs > 1) and caches them as esec/1 files."""

    def __init__(self, out: str, jobs: int):
        self.out, self.jobs, self._pool = out, jobs, None
        self.log = []  # per call of chains(): folder, chains, cached, simulated, seconds

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self._pool is not None:
            if exc[0] is None:
                self._pool.close()
            else:
                self._pool.terminate()
            self._pool.join()
            self._pool = None

    def _map(self, tasks):
        if self.jobs == 1 or len(tasks) == 1:
            return map(_simulate_task, tasks)
        if self._pool is None:
            import multiprocessing
            ctx = multiprocessing.get_context("spawn")  # Drake/EGL: no fork after import
            self._pool = ctx.Pool(self.jobs, initializer=_worker_init)
        return self._pool.imap_unordered(_simulate_task, tasks, chunksize=1)

    def chains(self, actions, variants, perception: str, sigma_mm: float = 0.0,
               dropout: float = 0.0, label: str = "") -> dict:
        """{action: [Esec per variant, in order]}, simulating what is not cached."""
        from esec_drake.event_chain.port_types import Esec
        from esec_drake.output_files import write_json
        folder = chain_folder(self.out, perception, sigma_mm, dropout)
        fingerprint = chain_fingerprint()
        found, tasks, stale = {}, [], 0
        for action in actions:
            for variant in variants:
                path = chain_file(folder, action, variant)
                try:
                    with open(path) as f:
                        data = json.load(f)
                    if data.get("source_fingerprint") == fingerprint:
                        found[(action, variant)] = Esec.from_json(data)
                        continue
                    stale += 1  # made by other code: simulate again
                except FileNotFoundError:
                    pass
                except (ValueError, KeyError, TypeError, AttributeError):
                    stale += 1  # unreadable: simulate again
                tasks.append((action, variant, perception, sigma_mm, dropout))
        total = len(actions) * len(variants)
        label = label or os.path.basename(folder)
        note = f" (re-simulating {stale} made by other code)" if stale else ""
        print(f"{label}: {total} chains, {len(found)} cached in {folder}, "
              f"{len(tasks)} to simulate{note}", file=sys.stderr)
        start = time.perf_counter()
        if tasks:
            bar = Progress(label, len(tasks))
            try:
                for task, data, error in self._map(tasks):
                    action, variant = task[:2]
                    if error is not None:
                        bar.close()
                        sys.stderr.write(error[1])
                        raise StudyFailed(f"simulating {action} variant {variant} "
                                          f"({perception}): {error[0]}")
                    write_json(chain_file(folder, action, variant),
                                          {**data, "source_fingerprint": fingerprint})
                    found[(action, variant)] = Esec.from_json(data)
                    bar.step()
            finally:
                bar.close()
        self.log.append({"folder": folder, "chains": total, "cached": total - len(tasks),
                         "simulated": len(tasks), "stale": stale, "fingerprint": fingerprint,
                         "seconds": round(time.perf_counter() - start, 2)})
        return {a: [found[(a, v)] for v in variants] for a in actions}


# ----------------------------------------------------------------------------- trials

def trial_record(action: str, variant: int, mode: str, esec, prediction,
                 oracle_column: int | None) -> dict:
    """One row of results.json: ``esec`` is the full chain (its first column is the
    hand's first appearance), ``prediction`` a predictor_core.Prediction in ``mode``."""
    predicted = prediction.action if prediction.action is not None else UNKNOWN
    correct = predicted == action
    t0 = esec.columns[0].t if esec.columns else 0.0
    t_pred = None if prediction.t is None else float(prediction.t) - t0
    tot = None if esec.tot is None else float(esec.tot)
    chain = esec.sec() if mode == "sec" else esec
    return {"action": action, "variant": int(variant), "mode": mode, "predicted": predicted,
            "correct": bool(correct), "prediction_column": prediction.column,
            "oracle_column": oracle_column, "t_pred": _round(t_pred), "tot": _round(tot),
            "P": _round(predictive_power(t_pred, tot) if correct else None),
            "columns": len(chain.columns)}


def _round(x, digits: int = 6):
    return None if x is None else round(float(x), digits)


def evaluate(chains: dict, variants: list[int], libraries: dict) -> list[dict]:
    """Trials (one per action, variant and mode) of ``chains`` {action: [Esec]} against
    ``libraries`` {mode: TemplateLibrary}; oracle columns over all of ``chains``."""
    from esec_drake.prediction.predictor_core import oracle_columns, predict
    trials = []
    for mode in MODES:
        library = libraries[mode]
        oracle = oracle_columns(chains, mode)
        for action, esecs in chains.items():
            for i, (variant, esec) in enumerate(zip(variants, esecs)):
                chain = esec.sec() if mode == "sec" else esec
                trials.append(trial_record(action, variant, mode, esec,
                                           predict(library, chain), oracle[(action, i)]))
    return trials


# ----------------------------------------------------------------------------- summary

def _median(values):
    values = [v for v in values if v is not None]
    return float(statistics.median(values)) if values else None


def _mean(values):
    values = [v for v in values if v is not None]
    return float(statistics.fmean(values)) if values else None


def mode_stats(trials: list[dict]) -> dict:
    """Accuracy, P and timing against the oracle over the trials of one mode.

    accuracy = correct / all trials (wrong and unknown predictions stay in the
    denominator). median_P is over correct predictions (P is null otherwise);
    median_P_all counts every other trial as P = 0 (the observer waits for the end).
    median_prediction_column is over correct predictions, median_oracle_column over the
    trials whose prefix becomes unique at all. ``later``: correct predictions whose column
    is after the oracle column, plus the never-predicted ("unknown") trials;
    later_share = later / (correct + unknown) (wrong predictions are errors, counted in
    the accuracy, not here). ``earlier``: correct predictions before the oracle column.
    """
    n = len(trials)
    correct = [t for t in trials if t["correct"]]
    unknown = [t for t in trials if t["predicted"] == UNKNOWN]
    wrong = n - len(correct) - len(unknown)
    known = [t for t in correct if t["oracle_column"] is not None]
    late = [t["prediction_column"] - t["oracle_column"] for t in known
            if t["prediction_column"] > t["oracle_column"]]
    earlier = sum(t["prediction_column"] < t["oracle_column"] for t in known)
    base = len(correct) + len(unknown)
    P = [t["P"] for t in correct]
    return {
        "trials": n, "correct": len(correct), "wrong": wrong, "unknown": len(unknown),
        "accuracy": len(correct) / n if n else None,
        "median_P": _median(P), "mean_P": _mean(P),
        "median_P_all": _median(P + [0.0] * (n - len(correct))) if n else None,
        "median_t_pred": _median([t["t_pred"] for t in correct]),
        "median_tot": _median([t["tot"] for t in trials]),
        "median_prediction_column": _median([t["prediction_column"] for t in correct]),
        "median_oracle_column": _median([t["oracle_column"] for t in trials]),
        "oracle_never_unique": sum(t["oracle_column"] is None for t in trials),
        "later": len(late) + len(unknown),
        "later_share": (len(late) + len(unknown)) / base if base else None,
        "later_by_columns_mean": _mean(late),
        "later_by_columns_max": max(late) if late else None,
        "earlier": int(earlier),
    }


def confusion(trials: list[dict], actions: list[str], classes=()) -> dict:
    """Counts: rows the true actions, columns the predicted classes and "unknown"."""
    predicted = list(dict.fromkeys([*actions, *classes,
                                    *sorted({t["predicted"] for t in trials} - {UNKNOWN})]))
    predicted.append(UNKNOWN)
    counts = [[0] * len(predicted) for _ in actions]
    for t in trials:
        counts[actions.index(t["action"])][predicted.index(t["predicted"])] += 1
    return {"true": list(actions), "predicted": predicted, "counts": counts}


def summarise(trials: list[dict], actions: list[str] | None = None,
              classes: dict | None = None) -> dict:
    """The study's summary: per action and overall, per mode (see ``mode_stats``), the
    confusion matrices and the checks against the issue's targets."""
    actions = actions or list(dict.fromkeys(t["action"] for t in trials))
    classes = classes or {}
    by = lambda mode, action=None: [t for t in trials if t["mode"] == mode
                                    and (action is None or t["action"] == action)]
    per_action = {a: {m: mode_stats(by(m, a)) for m in MODES} for a in actions}
    overall = {m: mode_stats(by(m)) for m in MODES}
    p_order = {a: (per_action[a]["esec"]["median_P"], per_action[a]["sec"]["median_P"])
               for a in actions}
    checks = {
        "esec_median_P_ge_sec": {a: (e is not None and (s is None or e >= s - 1e-9))
                                 for a, (e, s) in p_order.items()},
        "later_share_le_10pct": {m: overall[m]["later_share"] is not None
                                 and overall[m]["later_share"] <= 0.10 for m in MODES},
    }
    return {"per_action": per_action, "overall": overall,
            "confusion": {m: confusion(by(m), actions, classes.get(m, ())) for m in MODES},
            "checks": checks}


def _pct(x):
    return "   -  " if x is None else f"{100 * x:5.1f}%"


def _num(x, fmt="5.1f"):
    if x is None:
        width = int(fmt.split(".")[0] or 5)
        return "-".rjust(max(width, 1) - 2).ljust(max(width, 1))
    return format(x, fmt)


def _cols(stats):
    p, o = stats["median_prediction_column"], stats["median_oracle_column"]
    return f"{_num(p, '4.1f')} / {_num(o, '4.1f')}"


def _late(stats) -> str:
    mean, top = stats["later_by_columns_mean"], stats["later_by_columns_max"]
    late = stats["later"] - stats["unknown"]
    text = f"{late} correct by {mean:.1f} columns on average, at most {top}" if late else \
        "no correct prediction late"
    return f"{text}; {stats['unknown']} never predicted"


def format_table(summary: dict) -> str:
    """The per-action table: accuracy, median P, median prediction vs oracle column and
    the share of trials later than the oracle, ESEC beside SEC."""
    head = (f"{'action':<12} {'n':>4}  {'acc ESEC':>8} {'acc SEC':>8}  {'P ESEC':>6} "
            f"{'P SEC':>6}  {'col ESEC/oracle':>15} {'col SEC/oracle':>15}  "
            f"{'later ESEC':>10} {'later SEC':>10}")
    lines = [head, "-" * len(head)]
    rows = list(summary["per_action"].items()) + [("all", summary["overall"])]
    for name, s in rows:
        e, c = s["esec"], s["sec"]
        if name == "all":
            lines.append("-" * len(head))
        lines.append(
            f"{name:<12} {e['trials']:>4}  {_pct(e['accuracy']):>8} {_pct(c['accuracy']):>8}  "
            f"{_num(e['median_P']):>6} {_num(c['median_P']):>6}  {_cols(e):>15} {_cols(c):>15}  "
            f"{_pct(e['later_share']):>10} {_pct(c['later_share']):>10}")
    o = summary["overall"]
    for m in MODES:
        s = o[m]
        lines.append(f"{m.upper():>4}: {s['correct']}/{s['trials']} correct, {s['wrong']} wrong, "
                     f"{s['unknown']} unknown; later than the oracle in {s['later']} "
                     f"({_late(s)}), "
                     f"earlier in {s['earlier']}")
    bad = [a for a, ok in summary["checks"]["esec_median_P_ge_sec"].items() if not ok]
    lines.append("ESEC median P >= SEC median P for every action" if not bad else
                 f"ESEC median P < SEC median P (or no ESEC P) for: {', '.join(bad)}")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- plots

def table1_text(summary: dict) -> str:
    """Our median durations and prediction moments beside the paper's Table 1 (seconds;
    the paper's numbers are means, with standard deviations)."""
    from esec_drake.resources import reference_file
    with open(reference_file("paper_tables.json")) as f:
        paper = json.load(f)["table1_human_demonstration"]
    per = summary["per_action"]
    lines = [f"{'Table 1':11} {'duration':>9} {'paper':>11} {'ESEC pred.':>11} {'paper':>10}"
             f" {'SEC pred.':>10} {'paper':>10}"]
    for action, row in paper.items():
        if action not in per:
            continue
        e, s = per[action]["esec"], per[action]["sec"]
        lines.append(f"{action:11} {_num(e['median_tot'], '9.1f')} {row['duration']:5.1f} ({row['duration_sd']:3.1f})"
                     f" {_num(e['median_t_pred'], '11.1f')} {row['esec_prediction']:4.1f} ({row['esec_prediction_sd']:3.1f})"
                     f" {_num(s['median_t_pred'], '10.1f')} {row['sec_prediction']:4.1f} ({row['sec_prediction_sd']:3.1f})")
    return "\n".join(lines)


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def plot_figure3a(trials: list[dict], summary: dict, path: str) -> None:
    """Median P per action, ESEC (red) and SEC (blue) side by side, rank-ordered by the
    ESEC median, with every correct trial's P as a point."""
    import numpy as np
    plt = _pyplot()
    per = summary["per_action"]
    key = lambda a: -(per[a]["esec"]["median_P"] if per[a]["esec"]["median_P"] is not None else -1e9)
    actions = sorted(per, key=key)
    x = np.arange(len(actions))
    fig, ax = plt.subplots(figsize=(max(5.0, 1.0 * len(actions) + 2), 4.2))
    rng = np.random.default_rng(0)
    for shift, mode, colour in ((-0.2, "esec", "tab:red"), (0.2, "sec", "tab:blue")):
        med = [per[a][mode]["median_P"] or 0.0 for a in actions]
        ax.bar(x + shift, med, width=0.38, color=colour, alpha=0.55, label=mode.upper())
        for i, a in enumerate(actions):
            ps = [t["P"] for t in trials if t["action"] == a and t["mode"] == mode and t["P"] is not None]
            ax.scatter(x[i] + shift + rng.uniform(-0.12, 0.12, len(ps)), ps, s=6,
                       color=colour, edgecolor="black", linewidth=0.2, zorder=3)
    ax.set_xticks(x, actions, rotation=30, ha="right")
    ax.set_ylabel("predictive power P [%]")
    ax.set_ylim(0, 100)
    ax.set_title("Predictive power per action (median; points: correct trials)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_figure1d(trials: list[dict], path: str) -> None:
    """Prediction time vs total time, one panel per action: ESEC red dots, SEC open blue
    circles (correct predictions), crosses for wrong ones; the dashed line is t = Tot."""
    import numpy as np
    plt = _pyplot()
    actions = list(dict.fromkeys(t["action"] for t in trials))
    cols = min(5, len(actions))
    rows = int(np.ceil(len(actions) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.0 * cols, 2.8 * rows), squeeze=False)
    for ax, action in zip(axes.flat, actions):
        mine = [t for t in trials if t["action"] == action and t["tot"] is not None]
        # SEC as open blue circles under filled red ESEC dots: equal moments stay visible
        for mode, colour, size in (("sec", "tab:blue", 26), ("esec", "tab:red", 9)):
            for ok, marker in ((True, "o"), (False, "x")):
                pts = [(t["tot"], t["t_pred"]) for t in mine if t["mode"] == mode
                       and t["t_pred"] is not None and t["correct"] == ok]
                if not pts:
                    continue
                tot, tp = zip(*pts)
                style = ({"facecolors": "none", "edgecolors": colour} if mode == "sec" and ok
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
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_confusion(matrix: dict, mode: str, path: str) -> None:
    import numpy as np
    plt = _pyplot()
    counts = np.array(matrix["counts"])
    fig, ax = plt.subplots(figsize=(1.0 + 0.6 * len(matrix["predicted"]),
                                    1.2 + 0.5 * len(matrix["true"])))
    ax.imshow(counts, cmap="Reds" if mode == "esec" else "Blues", vmin=0)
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
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_plots(trials: list[dict], summary: dict, out: str) -> list[str]:
    paths = [os.path.join(out, n) for n in ("figure3a_P.png", "figure1d_times.png",
                                            "confusion_esec.png", "confusion_sec.png")]
    plot_figure3a(trials, summary, paths[0])
    plot_figure1d(trials, paths[1])
    for mode, path in zip(MODES, paths[2:]):
        plot_confusion(summary["confusion"][mode], mode, path)
    return paths


# ----------------------------------------------------------------------------- command

def parse_args(argv):
    p = argparse.ArgumentParser(prog="python -m sequences.study",
                                description=__doc__.split("\n\n")[0])
    p.add_argument("--variants", type=int, default=30,
                   help="evaluation variants per action (ids seed*100000 + 0..N-1; default 30)")
    p.add_argument("--train", type=int, default=20,
                   help="training variants per action for --build-library "
                        "(ids 50000 + seed*100000 + 0..N-1; default 20)")
    p.add_argument("--seed", type=int, default=0, help="variant and template seed (default 0)")
    p.add_argument("--perception", default="oracle", help="oracle (default) or camera")
    p.add_argument("--noise-mm", type=float, default=0.0, help="camera depth noise sigma, mm")
    p.add_argument("--dropout", type=float, default=0.0, help="camera pixel dropout fraction")
    p.add_argument("--actions", help="comma-separated actions (default: all of ACTIONS)")
    p.add_argument("--jobs", type=int, default=2, help="simulation processes (default 2)")
    p.add_argument("--out", default=os.path.join("out", "study"), help="output folder")
    p.add_argument("--library", default=DEFAULT_LIBRARY,
                   help="library PATH: <stem>_esec.json and <stem>_sec.json "
                        "(default libraries/block_world.json)")
    p.add_argument("--build-library", action="store_true",
                   help="simulate the training variants (oracle), calibrate and write the "
                        "libraries to --library, then evaluate")
    p.add_argument("--sweep", action="store_true",
                   help="camera noise sweep (sigma 0,1,2,4 mm; 2 mm + 5%% dropout) -> "
                        "sweep.json, instead of the single study (ignores --perception, "
                        "--noise-mm, --dropout)")
    return p.parse_args(argv)


def check_args(args) -> list[str]:
    """Validate the options; returns the actions to study."""
    known = available_actions()
    if args.actions is None:
        actions = known
    else:
        actions = [a.strip() for a in args.actions.split(",") if a.strip()]
        if not actions:
            raise StudyInputError("--actions: give at least one action")
        bad = [a for a in actions if a not in known]
        if bad:
            raise StudyInputError(f"--actions: unknown action {bad[0]!r}; valid: {', '.join(known)}")
        actions = list(dict.fromkeys(actions))
    if not 1 <= args.variants <= TRAIN_OFFSET:
        raise StudyInputError(f"--variants must be in 1..{TRAIN_OFFSET}, got {args.variants}")
    if not 1 <= args.train <= TRAIN_OFFSET:
        raise StudyInputError(f"--train must be in 1..{TRAIN_OFFSET}, got {args.train}")
    if args.seed < 0:
        raise StudyInputError(f"--seed must be >= 0, got {args.seed}")
    if args.perception not in PERCEPTIONS:
        raise StudyInputError(f"--perception: expected camera or oracle, got {args.perception!r}")
    if not (math.isfinite(args.noise_mm) and args.noise_mm >= 0):
        raise StudyInputError(f"--noise-mm must be >= 0, got {args.noise_mm}")
    if not (0.0 <= args.dropout < 1.0):
        raise StudyInputError(f"--dropout must be in [0, 1), got {args.dropout}")
    if args.perception == "oracle" and (args.noise_mm or args.dropout) and not args.sweep:
        raise StudyInputError("--noise-mm/--dropout act on the camera: add --perception camera")
    if args.jobs < 1:
        raise StudyInputError(f"--jobs must be >= 1, got {args.jobs}")
    return actions


def build_libraries(source: ChainSource, args, actions: list[str]) -> dict:
    """Simulate the training variants with the oracle, calibrate both modes, write them."""
    from esec_drake.prediction.predictor_core import calibrate
    variants = train_variants(args.seed, args.train)
    chains = source.chains(actions, variants, "oracle", label="training (oracle)")
    meta = {"built_by": "python -m sequences.study --build-library",
            "perception": "oracle", "actions": actions, "seed": args.seed,
            "train_variants": [variants[0], variants[-1]], "train_per_class": args.train,
            "source_fingerprint": chain_fingerprint()}
    libraries, files = {}, library_paths(args.library)
    for mode in MODES:
        start = time.perf_counter()
        libraries[mode] = calibrate(chains, mode, TEMPLATES_PER_CLASS, args.seed, meta)
        save_library(libraries[mode], files[mode])
        cal = libraries[mode].meta.get("calibration", {})
        print(f"{mode.upper()} library: high {libraries[mode].high:g}, gap {libraries[mode].gap:g}, "
              f"{cal.get('errors', '?')} training errors, {cal.get('unknown', '?')} unknown "
              f"({time.perf_counter() - start:.1f} s) -> {files[mode]}")
    return libraries


def get_libraries(source: ChainSource, args, actions: list[str]) -> dict:
    if args.build_library:
        return build_libraries(source, args, actions)
    libraries = {mode: load_library(args.library, mode) for mode in MODES}
    for mode, lib in libraries.items():
        made = lib.meta.get("source_fingerprint")
        if made != chain_fingerprint():
            print(f"warning: {library_paths(args.library)[mode]} was built from chains of "
                  f"other code (fingerprint {made}, now {chain_fingerprint()}); rebuild it "
                  "with --build-library", file=sys.stderr)
        missing = [a for a in actions if a not in lib.classes]
        if missing:
            raise StudyInputError(
                f"{library_paths(args.library)[mode]}: no class {missing[0]!r} (classes: "
                f"{', '.join(lib.classes)}); rebuild it with --build-library")
    return libraries


def _config(args, actions, libraries, perception, sigma_mm, dropout) -> dict:
    variants = eval_variants(args.seed, args.variants)
    return {"actions": actions, "variants": args.variants,
            "variant_ids": [variants[0], variants[-1]], "seed": args.seed,
            "perception": perception, "noise_mm": sigma_mm, "dropout": dropout,
            "library": {m: library_paths(args.library)[m] for m in MODES},
            "thresholds": {m: {"high": libraries[m].high, "low": libraries[m].low} for m in MODES},
            "library_classes": list(libraries["esec"].classes)}


def run_study(source, args, actions, libraries, perception, sigma_mm, dropout, label=""):
    variants = eval_variants(args.seed, args.variants)
    chains = source.chains(actions, variants, perception, sigma_mm, dropout, label)
    trials = evaluate(chains, variants, libraries)
    classes = {m: libraries[m].classes for m in MODES}
    return trials, summarise(trials, actions, classes)


def run(args) -> dict:
    actions = check_args(args)
    started = time.perf_counter()
    with ChainSource(args.out, args.jobs) as source:
        libraries = get_libraries(source, args, actions)
        if args.sweep:
            return run_sweep(source, args, actions, libraries, started)
        trials, summary = run_study(source, args, actions, libraries, args.perception,
                                    args.noise_mm, args.dropout)
    summary["chains"] = source.log
    summary["config"] = _config(args, actions, libraries, args.perception, args.noise_mm,
                                args.dropout)
    summary["wall_time_s"] = round(time.perf_counter() - started, 2)
    from esec_drake.output_files import write_json
    results = {"format": "esec-study/1", "trials": trials, "summary": summary}
    path = os.path.join(args.out, "results.json")
    write_json(path, results)
    noise = (f", sigma {args.noise_mm:g} mm, dropout {args.dropout:g}"
             if args.perception == "camera" else "")
    print(f"\n{len(actions)} actions x {args.variants} variants, {args.perception}{noise}; "
          f"P and columns are medians (columns 0-based)")
    print(format_table(summary))
    print()
    print(table1_text(summary))
    for p in write_plots(trials, summary, args.out):
        print(f"wrote {p}")
    print(f"wrote {path} ({summary['wall_time_s']:.1f} s)")
    return results


def run_sweep(source, args, actions, libraries, started) -> dict:
    levels = []
    for sigma_mm, dropout in SWEEP:
        label = f"camera sigma {sigma_mm:g} mm" + (f" dropout {dropout:g}" if dropout else "")
        trials, summary = run_study(source, args, actions, libraries, "camera", sigma_mm,
                                    dropout, label)
        levels.append({"sigma_mm": sigma_mm, "dropout": dropout,
                       "overall": summary["overall"], "per_action": summary["per_action"],
                       "confusion": summary["confusion"], "trials": trials})
    config = _config(args, actions, libraries, "camera", None, None)
    data = {"format": "esec-sweep/1", "config": config, "levels": levels, "chains": source.log,
            "wall_time_s": round(time.perf_counter() - started, 2)}
    from esec_drake.output_files import write_json
    path = os.path.join(args.out, "sweep.json")
    write_json(path, data)
    print()
    print(format_sweep(levels))
    print(f"wrote {path} ({data['wall_time_s']:.1f} s)")
    return data


def format_sweep(levels: list[dict]) -> str:
    head = (f"{'camera noise':<22} {'acc ESEC':>8} {'acc SEC':>8}  {'P ESEC':>6} {'P SEC':>6}  "
            f"{'later ESEC':>10} {'later SEC':>10}")
    lines = [head, "-" * len(head)]
    for lv in levels:
        name = f"sigma {lv['sigma_mm']:g} mm" + (f" + {100 * lv['dropout']:g}% dropout"
                                                  if lv["dropout"] else "")
        e, s = lv["overall"]["esec"], lv["overall"]["sec"]
        lines.append(f"{name:<22} {_pct(e['accuracy']):>8} {_pct(s['accuracy']):>8}  "
                     f"{_num(e['median_P']):>6} {_num(s['median_P']):>6}  "
                     f"{_pct(e['later_share']):>10} {_pct(s['later_share']):>10}")
    return "\n".join(lines)


def main(argv=None) -> int:
    try:
        run(parse_args(argv))
    except (StudyInputError, LibraryError) as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except StudyFailed as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_FAILED
    return 0


if __name__ == "__main__":
    sys.exit(main())
