"""The HMM baseline the paper compares ESEC prediction with (issue 15; docs/design.md,
"HMM baseline"; no Drake here).

One hidden Markov model per class over the per-frame relation states, classifying a
growing observation online by the forward likelihood, as a standard HMM action
recogniser does:

* **Observations.** A chain's 30 cells (T/N, SSR and DSR of the ten role pairs) as they
  stand at every frame of ``FRAME_RATE`` (10 Hz), from the hand's first appearance to its
  last (``frame_states``): the state of the newest column whose onset has passed. The
  cells are the chain's debounced relations, so the HMM and the ESEC predictor read the
  same relations; the HMM sees their durations too, the ESEC predictor only their order.
  Relations change only at columns, so 10 Hz keeps every column but those that follow
  another within 0.1 s, and costs a third of 30 Hz.
* **Emissions.** Given the hidden state the 30 cells are independent categoricals (a
  cell's value is one of the (cell, value) features seen in training, or the cell's
  "other" feature). hmmlearn's ``MultinomialHMM`` fitted on one-hot rows (30 ones a row)
  estimates exactly these: its M-step gives feature f of state s the weighted count of f
  over 30 times the state's weight, i.e. the cell's categorical divided by 30, and the
  multinomial coefficient is the same for every row. ``_CellHMM`` therefore drops the
  coefficient from the frame log-likelihood (``X @ log(e).T``), which changes no fit and
  makes each EM step a matrix product instead of a scipy call per state. After the fit
  every categorical is smoothed, ``(1 - SMOOTHING) p + SMOOTHING / values``: a value a
  state never showed in training costs about log(SMOOTHING / values) instead of
  ruling the class out, as a new demonstrator's relations would at once.
* **Topology.** Left to right (Bakis): from state s to s, s + 1 or s + 2, starting in
  state 0, as for gestures and actions that unfold in one order; as many states as the
  class's median number of chain columns (one per event segment), at least 2 and at
  most ``MAX_STATES``. A flat start (every training sequence cut into equal segments)
  initialises the emissions; EM then runs ``N_ITER`` iterations at most.
* **Decision.** At every frame the log-likelihood of the observation so far under each
  class (the forward algorithm, ``HmmLibrary.curves``); the class is predicted at the
  first frame where its log-likelihood exceeds every other class's by ``margin`` nats
  (the log posterior odds against the runner-up with equal priors); the first decision
  stands, and an observation that never gives such a lead is unknown.
* **Calibration** (``train``), as the ESEC predictor's: every training chain is
  predicted by models that did not see it, and the margin minimises ``error_cost`` x
  wrong + unknown, then the mean fraction of the action elapsed at the decision (unknown
  = 1), taking the middle (in log scale) of the margins that do equally well. Models that
  never saw a chain come from ``FOLDS``-fold cross-validation (each class's chains dealt
  into five folds; the models of a fold are fitted on the other four): leaving out one
  chain at a time would refit every class's model once per chain (1000 fits for the
  block world's 100 training variants a class, half an hour here) for thresholds that four
  fifths of the data already fix.

The library (``esec-hmm/1`` JSON) holds the features, each class's start, transition
and smoothed emission log-probabilities and the margin; predicting needs numpy only,
training needs hmmlearn.
"""
from __future__ import annotations

import json
import logging
import warnings
from dataclasses import dataclass, field

import numpy as np

from esec_drake.event_chain.port_types import PAIRS, Esec
from esec_drake.output_files import write_text
from esec_drake.prediction.predictor_core import Prediction, read_library_json

HMM_FORMAT = "esec-hmm/1"
MODE = "hmm"
FRAME_RATE = 10.0     # Hz, observations per second
CELLS = 3 * len(PAIRS)
MAX_STATES = 24
N_ITER = 30           # EM iterations at most (tol 0.01 nats of the training likelihood)
SMOOTHING = 1e-3
FOLDS = 5
# the calibration's margins, nats: 0.25 ... 1000, 60 to a factor of 10
MARGINS = np.geomspace(0.25, 1000.0, 217)


def frame_states(esec: Esec, rate: float = FRAME_RATE) -> tuple[np.ndarray, np.ndarray]:
    """(times, column): the observation's frame times from the chain's first column to
    ``tot`` after it (to its last column while ``tot`` is unknown), ``rate`` a second,
    and per frame the index of the column in effect (the newest whose onset has come)."""
    if not esec.columns:
        raise ValueError("an event chain needs at least one column")
    t0 = esec.columns[0].t
    span = esec.tot if esec.tot is not None else esec.columns[-1].t - t0
    times = t0 + np.arange(int(np.floor(max(span, 0.0) * rate + 1e-9)) + 1) / rate
    onsets = np.array([c.t for c in esec.columns])
    return times, np.searchsorted(onsets, times + 1e-9, side="right") - 1


def _feature_index(features) -> dict:
    return {(int(i), v): k for k, (i, v) in enumerate(features)}


def _observed(esec: Esec, index: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(times, column, features): per frame its 30 feature indices (frames, 30)."""
    times, column = frame_states(esec)
    per_column = np.array([[index.get((i, v), index[(i, None)]) for i, v in enumerate(c.cells)]
                           for c in esec.columns], dtype=np.int64)
    return times, column, per_column[column]


def _features(chains) -> list:
    """Every (cell, value) of the chains, in order of first appearance, then one "other"
    feature (value None) per cell."""
    seen = {}
    for esec in chains:
        for c in esec.columns:
            for i, v in enumerate(c.cells):
                seen.setdefault((i, v), None)
    return list(seen) + [(i, None) for i in range(CELLS)]


@dataclass(frozen=True)
class ClassModel:
    """One class's HMM, log-probabilities: ``start`` (S,), ``transitions`` (S, S) and
    ``emissions`` (S, F) over the library's features (each cell's values sum to 1)."""

    start: np.ndarray
    transitions: np.ndarray
    emissions: np.ndarray


@dataclass(frozen=True)
class HmmLibrary:
    """Per-class HMMs over the per-frame relation states and the calibrated margin
    (nats). ``features`` lists the (cell, value) pairs the emissions are over (value None:
    any other value of that cell)."""

    classes: tuple[str, ...]
    features: tuple[tuple[int, str | None], ...]
    models: dict[str, ClassModel]
    margin: float
    meta: dict = field(default_factory=dict)
    mode: str = MODE

    def __post_init__(self):
        if not self.classes or set(self.classes) != set(self.models):
            raise ValueError(f"classes: {self.classes} must name each model once")
        if not (np.isfinite(self.margin) and self.margin >= 0):
            raise ValueError(f"margin: need a number >= 0, got {self.margin!r}")
        index = _feature_index(self.features)
        if any((i, None) not in index for i in range(CELLS)):
            raise ValueError("features: need an 'other' feature (value null) for every cell")
        for name, m in self.models.items():
            s = len(m.start)
            if m.transitions.shape != (s, s) or m.emissions.shape != (s, len(self.features)):
                raise ValueError(f"models[{name!r}]: start, transitions and emissions "
                                 f"disagree in shape ({s} states, {len(self.features)} features)")

    def curves(self, esec: Esec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(times, column, loglik): per frame of the observation its time, the chain column
        in effect and the log-likelihood of the observation up to and including it under
        each class, (classes, frames), by the scaled forward algorithm."""
        times, column, feats = _observed(esec, _feature_index(self.features))
        out = np.empty((len(self.classes), len(times)))
        for c, name in enumerate(self.classes):
            m = self.models[name]
            frame_ll = m.emissions[:, feats].sum(axis=2).T           # (frames, S)
            top = frame_ll.max(axis=1, keepdims=True)
            likelihood = np.exp(frame_ll - top)
            trans = np.exp(m.transitions)
            alpha = np.exp(m.start) * likelihood[0]
            total = 0.0
            for t in range(len(times)):
                if t:
                    alpha = (alpha @ trans) * likelihood[t]
                scale = alpha.sum()
                if scale <= 0:        # impossible under this model (cannot happen smoothed)
                    out[c, t:] = -np.inf
                    break
                alpha = alpha / scale
                total += np.log(scale) + top[t, 0]
                out[c, t] = total
        return times, column, out

    def predict(self, esec: Esec) -> Prediction:
        """The online decision over a complete chain: ``column`` is the chain column in
        effect at the deciding frame, ``t`` the frame's time."""
        times, column, loglik = self.curves(esec)
        frame, best = first_decision(loglik, self.margin)
        if frame is None:
            return Prediction(mode=self.mode)
        return Prediction(self.classes[best], int(column[frame]), float(times[frame]),
                          mode=self.mode)

    # --- JSON
    def to_json(self) -> dict:
        r = lambda a: np.round(a, 5).tolist()
        return {"format": HMM_FORMAT, "mode": self.mode, "margin": float(self.margin),
                "frame_rate": FRAME_RATE, "meta": self.meta,
                "features": [[i, v] for i, v in self.features],
                "models": {c: {"start": r(m.start), "transitions": r(m.transitions),
                               "emissions": r(m.emissions)} for c, m in self.models.items()}}

    @staticmethod
    def from_json(data, source: str = "<data>") -> "HmmLibrary":
        def bad(name, why):
            return ValueError(f"{source}: field {name!r}: {why}")

        if not isinstance(data, dict) or data.get("format") != HMM_FORMAT:
            got = data.get("format") if isinstance(data, dict) else type(data).__name__
            raise bad("format", f"expected {HMM_FORMAT!r}, got {got!r}")
        if data.get("frame_rate") != FRAME_RATE:
            raise bad("frame_rate", f"expected {FRAME_RATE}, got {data.get('frame_rate')!r}")
        try:
            features = tuple((int(i), v) for i, v in data["features"])
            models = {c: ClassModel(*(np.asarray(m[k], dtype=float) for k in
                                      ("start", "transitions", "emissions")))
                      for c, m in data["models"].items()}
            return HmmLibrary(tuple(models), features, models, float(data["margin"]),
                              dict(data.get("meta", {})))
        except (KeyError, TypeError, ValueError, AttributeError) as err:
            raise bad("models", str(err).splitlines()[0] or type(err).__name__) from None

    @staticmethod
    def load(path) -> "HmmLibrary":
        """Read a library written by ``save_hmm_library``; a bad file raises a one-line
        ValueError naming the file and the field."""
        return HmmLibrary.from_json(read_library_json(path), str(path))


def _lead(loglik: np.ndarray) -> np.ndarray:
    """Per frame, how far the leading class's log-likelihood is above the runner-up's
    (0 with one class; NaN read as no lead)."""
    if len(loglik) < 2:
        return np.zeros(loglik.shape[1])
    top2 = np.sort(loglik, axis=0)[-2:]
    return np.nan_to_num(top2[1] - top2[0], nan=-np.inf)


def first_decision(loglik: np.ndarray, margin: float) -> tuple[int | None, int | None]:
    """(frame, class) of the first frame where one class's log-likelihood exceeds every
    other's by ``margin``, or (None, None)."""
    if len(loglik) < 2:
        return (0, 0) if loglik.shape[1] else (None, None)
    hits = np.flatnonzero(_lead(loglik) >= margin)
    if not len(hits):
        return None, None
    return int(hits[0]), int(np.argmax(loglik[:, hits[0]]))


# ----------------------------------------------------------------------------- training

def _cell_hmm():
    """hmmlearn's MultinomialHMM with the per-row multinomial coefficient dropped (see
    the module's docstring), imported only to train."""
    from hmmlearn.hmm import MultinomialHMM

    class _CellHMM(MultinomialHMM):
        def _compute_log_likelihood(self, X):
            # a feature a state never emitted: log(tiny), not -inf (0 x -inf is NaN)
            return X @ np.log(np.maximum(self.emissionprob_, np.finfo(float).tiny)).T

        def _compute_likelihood(self, X):
            return np.exp(self._compute_log_likelihood(X))

    return _CellHMM


def _bakis(n: int) -> np.ndarray:
    """Left-to-right transitions: stay 0.8, next 0.15, skip one 0.05 (renormalised at
    the end); EM keeps the zeros."""
    t = np.zeros((n, n))
    for s in range(n):
        for step, p in ((0, 0.8), (1, 0.15), (2, 0.05)):
            if s + step < n:
                t[s, s + step] = p
    return t / t.sum(axis=1, keepdims=True)


def fit_class(chains: list[Esec], features, n_states: int, seed: int = 0) -> ClassModel:
    """One class's HMM from its training chains (see the module's docstring)."""
    index = _feature_index(features)
    n_feat, n = len(features), int(n_states)
    rows = []
    for esec in chains:
        feats = _observed(esec, index)[2]
        x = np.zeros((len(feats), n_feat), dtype=np.int64)
        np.put_along_axis(x, feats, 1, axis=1)
        rows.append(x)
    counts = np.full((n, n_feat), 1e-3)        # flat start: equal segments per sequence
    for x in rows:
        segment = np.minimum(np.arange(len(x)) * n // len(x), n - 1)
        np.add.at(counts, segment, x)
    quiet = logging.getLogger("hmmlearn")
    level = quiet.level
    quiet.setLevel(logging.ERROR)     # MultinomialHMM announces its changed meaning
    try:
        model = _cell_hmm()(n_components=n, n_trials=CELLS, n_iter=N_ITER, tol=1e-2,
                            params="ste", init_params="", random_state=seed,
                            implementation="log")
        model.startprob_ = np.eye(n)[0]
        model.transmat_ = _bakis(n)
        model.emissionprob_ = counts / counts.sum(axis=1, keepdims=True)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model.fit(np.concatenate(rows), [len(x) for x in rows])
    finally:
        quiet.setLevel(level)
    cell = np.array([i for i, _ in features])
    values = np.bincount(cell, minlength=CELLS)[cell]
    per_cell = model.emissionprob_ * CELLS     # each cell's values sum to 1 (one a row)
    smoothed = (1.0 - SMOOTHING) * per_cell + SMOOTHING / values[None, :]
    with np.errstate(divide="ignore"):
        return ClassModel(np.log(model.startprob_), np.log(model.transmat_), np.log(smoothed))


def _states_of(chains: list[Esec]) -> int:
    return int(np.clip(np.median([len(e.columns) for e in chains]), 2, MAX_STATES))


def fit_models(training: dict[str, list[Esec]], features, seed: int = 0) -> dict:
    return {name: fit_class(chains, features, _states_of(chains), seed)
            for name, chains in training.items()}


def _outcomes(curves, margins: np.ndarray):
    """Per margin: wrong, unknown, mean elapsed fraction (unknown = 1) over the
    cross-validated ``curves`` [(true class index, times, loglik, tot)]."""
    wrong = np.zeros(len(margins))
    unknown = np.zeros(len(margins))
    elapsed = np.zeros(len(margins))
    for truth, times, loglik, span in curves:
        lead = _lead(loglik)
        # the first frame at which the lead reaches each margin: from the running maximum
        running = np.maximum.accumulate(lead)
        frame = np.searchsorted(running, margins, side="left")
        hit = frame < len(lead)
        best = np.argmax(loglik[:, np.minimum(frame, len(lead) - 1)], axis=0)
        wrong += hit & (best != truth)
        unknown += ~hit
        fraction = (times[np.minimum(frame, len(lead) - 1)] - times[0]) / max(span, 1e-9)
        elapsed += np.where(hit, np.minimum(fraction, 1.0), 1.0)
    return wrong, unknown, elapsed / max(len(curves), 1)


def train(training: dict[str, list[Esec]], seed: int = 0, meta: dict | None = None,
          error_cost: float = 8.0, folds: int = FOLDS, margins=MARGINS) -> HmmLibrary:
    """Fit every class's HMM on all its training chains and calibrate the margin on
    cross-validated predictions (see the module's docstring)."""
    if not training or any(not chains for chains in training.values()):
        raise ValueError("training: need at least one chain for every class")
    classes = tuple(training)
    all_chains = [e for name in classes for e in training[name]]
    features = tuple(_features(all_chains))
    rng = np.random.default_rng(seed)
    fold_of = {name: rng.permutation(len(chains)) % folds for name, chains in training.items()}
    curves = []
    for k in range(folds):
        kept = {name: [e for e, f in zip(training[name], fold_of[name]) if f != k]
                for name in classes}
        if all(len(kept[name]) == len(training[name]) for name in classes):
            continue          # fewer chains than folds: this fold holds none out
        if any(not chains for chains in kept.values()):
            continue          # a class with one chain: no model without it
        library = HmmLibrary(classes, features, fit_models(kept, features, seed), 0.0)
        for c, name in enumerate(classes):
            for e, f in zip(training[name], fold_of[name]):
                if f == k:
                    times, _, loglik = library.curves(e)
                    curves.append((c, times, loglik, e.tot or (times[-1] - times[0])))
    margins = np.asarray(margins, dtype=float)
    wrong, unknown, elapsed = _outcomes(curves, margins)
    score = np.stack([error_cost * wrong + unknown, np.round(elapsed, 12)], axis=1)
    best = np.all(score == score[np.lexsort(score.T[::-1])[0]], axis=1)
    margin = float(np.exp(np.median(np.log(margins[best])))) if curves else float(margins[0])
    pick = int(np.argmin(np.abs(np.log(margins) - np.log(margin))))
    info = dict(meta or {})
    info.update({"mode": MODE, "seed": seed, "training": {n: len(c) for n, c in training.items()},
                 "states": {n: _states_of(c) for n, c in training.items()},
                 "calibration": {"rule": f"{folds}-fold cross-validation, min {error_cost:g} x "
                                         "wrong + unknown, earliest mean elapsed fraction, "
                                         "middle of the optimal margins",
                                 "errors": int(wrong[pick]), "unknown": int(unknown[pick]),
                                 "mean_elapsed": float(elapsed[pick]),
                                 "held_out_chains": len(curves)}})
    return HmmLibrary(classes, features, fit_models(training, features, seed), margin, info)


def save_hmm_library(library: HmmLibrary, file: str) -> None:
    write_text(file, json.dumps(library.to_json(), separators=(",", ":")) + "\n")
