"""Per-trial records and the study's summary: accuracy, predictive power P, timing
against the oracle limit, and the confusion matrices.

A trial is one chain predicted in one mode (ESEC, SEC, or the HMM baseline). ``t_pred``
= time of the deciding column (the HMM's: of the deciding frame) minus the time of the
chain's first column (the hand's first appearance); ``P = (1 - t_pred / tot) * 100`` for
a correct prediction, null otherwise; ``oracle_column`` = the earliest column where the
trial's chain prefix is unique among all evaluated chains of the other actions
(``predictor_core.oracle_columns``; SEC chains in SEC mode, the ESEC's for the HMM, whose
``prediction_column`` is the chain column in effect at its deciding frame). A wrong or
missing prediction is an error: it stays in every accuracy denominator.
"""
from __future__ import annotations

import statistics

from esec_drake.prediction.predictor_core import predictive_power

UNKNOWN = "unknown"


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
    ``libraries`` {mode: TemplateLibrary or HmmLibrary}, in the libraries' order; oracle
    columns over all of ``chains``."""
    from esec_drake.prediction.library import predict_chain
    from esec_drake.prediction.predictor_core import oracle_columns
    trials = []
    oracles = {}
    for mode, library in libraries.items():
        chain_mode = "sec" if mode == "sec" else "esec"   # the HMM's limit is the ESEC's
        if chain_mode not in oracles:
            oracles[chain_mode] = oracle_columns(chains, chain_mode)
        for action, esecs in chains.items():
            for i, (variant, esec) in enumerate(zip(variants, esecs)):
                trials.append(trial_record(action, variant, mode, esec,
                                           predict_chain(library, esec),
                                           oracles[chain_mode][(action, i)]))
    return trials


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


def summary_modes(summary: dict) -> list[str]:
    """The modes of a summary, in the study's order (a summary from before ``modes`` was
    kept: its ``overall`` keys)."""
    return summary.get("modes") or list(summary["overall"])


def _p_at_least(per_action: dict, first: str, second: str, strict: bool = False) -> dict:
    """Per action: ``first``'s median P at least (``strict``: above) ``second``'s; a mode
    with no correct trial has no P (it loses, and the other wins)."""
    out = {}
    for a, s in per_action.items():
        p, q = s[first]["median_P"], s[second]["median_P"]
        out[a] = p is not None and (q is None or (p > q if strict else p >= q - 1e-9))
    return out


def summarise(trials: list[dict], actions: list[str] | None = None,
              classes: dict | None = None) -> dict:
    """The study's summary: per action and overall, per mode of the trials (see
    ``mode_stats``), the confusion matrices and the checks against the issues' targets
    (ESEC's median P at least SEC's and above the HMM's, per action, where both ran)."""
    actions = actions or list(dict.fromkeys(t["action"] for t in trials))
    modes = list(dict.fromkeys(t["mode"] for t in trials))
    classes = classes or {}
    by = lambda mode, action=None: [t for t in trials if t["mode"] == mode
                                    and (action is None or t["action"] == action)]
    per_action = {a: {m: mode_stats(by(m, a)) for m in modes} for a in actions}
    overall = {m: mode_stats(by(m)) for m in modes}
    checks = {"later_share_le_10pct": {m: overall[m]["later_share"] is not None
                                       and overall[m]["later_share"] <= 0.10 for m in modes}}
    if {"esec", "sec"} <= set(modes):
        checks["esec_median_P_ge_sec"] = _p_at_least(per_action, "esec", "sec")
    if {"esec", "hmm"} <= set(modes):
        checks["esec_median_P_gt_hmm"] = _p_at_least(per_action, "esec", "hmm", strict=True)
    return {"modes": modes, "per_action": per_action, "overall": overall,
            "confusion": {m: confusion(by(m), actions, classes.get(m, ())) for m in modes},
            "checks": checks}
