"""Early action prediction from a growing event chain (docs/design.md section
"Prediction"; no Drake here).

The paper (Materials and Methods, "Action prediction and quantification measure"):
as the columns of an action's chain arrive one after the other, its first k columns are
compared with the first k columns of every template of a library (20 per class); per
class the mean similarity (esec_drake.event_chain.similarity, the paper's measure) is taken, and the
action is *predicted* at the first column where one class is still high while every other
class has dropped low:

    best class mean >= high  and  every other class mean <= min(low, best - gap)   (percent)

The library calibrates ``high`` and ``gap`` (``low`` left at 100): "dropped low" is read
relative to the leading class. With prefix-averaged similarity a single distinguishing
column moves a mean by only a few points (Hide and Stir differ in 2 of the 50 cells of
their first five columns: 96 %), so an absolute "low" must either sit above such values,
inviting errors elsewhere, or below them, predicting late; a gap to the leader does not.
``calibrate(..., rule="absolute")`` gives the absolute form (``gap`` 0).

A library's ``ratio`` r >= 1 asks more of a leader that is itself far from every
template: with the distances d = 100 - mean, every other class must be at least r times
as far as the leader, plus the gap,

    d_other >= r * d_best + gap     (r = 1: the gap rule above)

-- the nearest-neighbour distance-ratio test. A demonstration like the training ones has
a leader near 100 and is decided by the gap; one made by someone else (another hand,
other heights, another way of moving) has every class lower, its ranking is less sure,
and it needs a lead in proportion. Leave-one-out calibration cannot see that (every
training chain has near copies among the templates), so ``ratio`` is given, not fitted.

A library's ``alignment`` says how the columns meet: "columns" compares the first k
columns with the first k of each template, as the paper does; "warped" compares them with
the template along their best monotone alignment (any prefix of the template), so that a
demonstration with a column more or less early on (a lift above the near distance, a
stop on the way) is not shifted against every later column of the template.

The first decision stands: a prediction that later turns out wrong is not revised. A
chain that never satisfies the rule stays "unknown" (``action is None``).

SEC mode compares Semantic Event Chains: every chain (templates and the observed one) is
first reduced to its T/N-changing columns with ``Esec.sec()`` and only the T/N sub-table
is compared; column indices are then indices into that reduced chain.

Chains are encoded once as small integer arrays (k, 10 rows, sub-tables) with the
vocabulary of cell strings of ``esec_drake.event_chain.similarity``, and compared with its
functions (the measure exists there only); the templates of a library are padded into one
(n_templates, k_max, 10, sub) array so that one new column costs a few numpy operations.
"""
from __future__ import annotations

import functools
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from esec_drake.event_chain.port_types import PAIRS, Esec, EsecColumn
from esec_drake.event_chain.similarity import (
    VOCABULARY,
    TemplateColumns,
    column_diffs,
    encode_columns,
    pad,
    sims_from_sums,
    vocabulary,
    warp_step,
    warped_sums,
)
from esec_drake.port_values import SharedWhenCopied

MODES = ("esec", "sec")
# How a growing chain's columns meet a template's: column k with column k (the paper's), or
# along the best monotone alignment (esec_drake.event_chain.similarity, warped_sums)
ALIGNMENTS = ("columns", "warped")
LIBRARY_FORMAT = "esec-library/1"

# Comparisons with the thresholds allow this much rounding (class means of equal values).
THRESHOLD_EPS = 1e-9


# ----------------------------------------------------------------------------- encoding

def mode_chain(esec: Esec, mode: str) -> Esec:
    """The chain as the mode compares it: the SEC (T/N-changing columns) in SEC mode."""
    _check_mode(mode)
    return esec.sec() if mode == "sec" else esec


def _class_means(sims: np.ndarray, bounds: tuple, skip: int | None = None,
                 neighbours: int = 0) -> np.ndarray:
    """Per-class mean over template rows ``bounds[c]:bounds[c + 1]`` of ``sims`` (n_t, ...);
    with ``neighbours`` k > 0 only over the class's k most similar templates; ``skip``
    leaves one template row out (leave-one-out); an empty class is NaN."""
    out = []
    for c in range(len(bounds) - 1):
        rows = np.arange(bounds[c], bounds[c + 1])
        if skip is not None:
            rows = rows[rows != skip]
        if not len(rows):
            out.append(np.full(sims.shape[1:], np.nan))
            continue
        values = sims[rows]
        if 0 < neighbours < len(rows):
            values = -np.partition(-values, neighbours - 1, axis=0)[:neighbours]
        out.append(values.mean(axis=0))
    return np.array(out)


def _ceiling(best, gap: float, ratio: float):
    """The highest mean another class may have beside a leader at ``best``: its distance
    from 100 at least ``ratio`` times the leader's, plus ``gap``."""
    if ratio == 1.0:   # (the grid's padding has best = -inf: no 0 * inf)
        return best - gap
    return best - gap - (ratio - 1.0) * (100.0 - best)


def _decide(means: np.ndarray, high: float, low: float, gap: float = 0.0,
            ratio: float = 1.0) -> int | None:
    """Index of the predicted class, or None: the best mean >= high, all others
    <= min(low, best - gap - (ratio - 1) (100 - best))."""
    best = int(np.argmax(means))
    if means[best] < high - THRESHOLD_EPS:
        return None
    others = np.delete(means, best)
    ceiling = min(low, _ceiling(means[best], gap, ratio))
    return best if np.all(others <= ceiling + THRESHOLD_EPS) else None


def _check_mode(mode: str) -> None:
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {MODES}, got {mode!r}")


# ----------------------------------------------------------------------------- library

@dataclass(frozen=True)
class _Arrays:
    vocab: dict
    padded: np.ndarray  # (n_templates, k_max, 10, sub), templates grouped by class
    lengths: np.ndarray  # (n_templates,) columns of each (mode) template
    bounds: tuple  # class c owns template rows bounds[c]:bounds[c + 1]

    @functools.cached_property
    def columns(self) -> TemplateColumns:
        """The distinct template columns (for the warped alignment)."""
        return TemplateColumns.of(self.padded, self.lengths)


@dataclass(frozen=True)
class TemplateLibrary:
    """Templates of known actions and the prediction thresholds (percent).

    ``templates`` maps each class of ``classes`` to its template chains, stored as full
    ESECs (in SEC mode they are reduced with ``Esec.sec()`` when compared). A class's
    similarity is the mean over its templates (the paper's), or with ``neighbours`` k > 0
    over its k most similar templates: a class demonstrated in several styles (a grip
    from the side or from above, a carry high or low) is then as near as its nearest
    demonstrations, not the average of all. ``alignment`` (one of ``ALIGNMENTS``) and
    ``ratio`` are the comparison and the decision rule of the module's docstring.
    ``meta`` says how the library was built
    (seed, variants, perception, calibration figures...); it must be JSON-serialisable
    to be saved.
    """

    mode: str
    classes: tuple[str, ...]
    templates: dict[str, tuple[Esec, ...]]
    high: float
    low: float
    meta: dict = field(default_factory=dict)
    gap: float = 0.0
    neighbours: int = 0
    alignment: str = "columns"
    ratio: float = 1.0

    def __post_init__(self):
        _check_mode(self.mode)
        if self.alignment not in ALIGNMENTS:
            raise ValueError(f"alignment: expected one of {ALIGNMENTS}, got {self.alignment!r}")
        if not float(self.ratio) >= 1.0 or not np.isfinite(self.ratio):
            raise ValueError(f"ratio: need a number >= 1, got {self.ratio!r}")
        if not self.classes or set(self.classes) != set(self.templates) \
                or len(set(self.classes)) != len(self.classes):
            raise ValueError(f"classes: {self.classes} must name each class of templates "
                             f"{tuple(self.templates)} once")
        for name in self.classes:
            chains = self.templates[name]
            if not chains:
                raise ValueError(f"templates[{name!r}]: a class needs at least one template")
            if any(not isinstance(e, Esec) or not e.columns for e in chains):
                raise ValueError(f"templates[{name!r}]: every template must be an Esec "
                                 "with at least one column")
        if not (float(self.low) < float(self.high) or float(self.gap) > 0):
            raise ValueError(f"high/low: need low < high, got high={self.high}, low={self.low}")
        if not float(self.gap) >= 0:
            raise ValueError(f"gap: need gap >= 0, got {self.gap}")
        if isinstance(self.neighbours, bool) or not isinstance(self.neighbours, int) \
                or self.neighbours < 0:
            raise ValueError(f"neighbours: need an integer >= 0, got {self.neighbours!r}")

    @functools.cached_property
    def arrays(self) -> _Arrays:
        """The templates encoded and padded once (cached; the arrays are read-only)."""
        chains = [mode_chain(e, self.mode) for name in self.classes
                  for e in self.templates[name]]
        vocab = vocabulary(chains)
        codes = [encode_columns(e.columns, self.mode, vocab) for e in chains]
        lengths = np.array([len(c) for c in codes])
        padded = pad(codes, int(lengths.max()))
        padded.setflags(write=False)
        counts = [len(self.templates[name]) for name in self.classes]
        return _Arrays(vocab, padded, lengths, tuple(np.concatenate([[0], np.cumsum(counts)])))

    def template_count(self) -> int:
        return sum(len(self.templates[c]) for c in self.classes)

    # --- JSON
    def to_json(self) -> dict:
        return {"format": LIBRARY_FORMAT, "mode": self.mode, "high": float(self.high),
                "low": float(self.low), "gap": float(self.gap),
                "neighbours": int(self.neighbours), "alignment": self.alignment,
                "ratio": float(self.ratio),
                "meta": self.meta,
                "templates": {c: [e.to_json() for e in self.templates[c]] for c in self.classes}}

    @staticmethod
    def from_json(data, source: str = "<data>") -> "TemplateLibrary":
        def bad(fieldname, why):
            return ValueError(f"{source}: field {fieldname!r}: {why}")

        if not isinstance(data, dict):
            raise bad("format", f"expected a JSON object, got {type(data).__name__}")
        if data.get("format") != LIBRARY_FORMAT:
            raise bad("format", f"expected {LIBRARY_FORMAT!r}, got {data.get('format')!r}")
        if data.get("mode") not in MODES:
            raise bad("mode", f"expected one of {MODES}, got {data.get('mode')!r}")
        values = {}
        for name in ("high", "low"):
            v = data.get(name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
                raise bad(name, f"expected a number, got {v!r}")
            values[name] = float(v)
        gap = data.get("gap", 0.0)
        if isinstance(gap, bool) or not isinstance(gap, (int, float)) or not gap >= 0:
            raise bad("gap", f"expected a number >= 0, got {gap!r}")
        neighbours = data.get("neighbours", 0)
        if isinstance(neighbours, bool) or not isinstance(neighbours, int) or neighbours < 0:
            raise bad("neighbours", f"expected an integer >= 0, got {neighbours!r}")
        alignment = data.get("alignment", "columns")   # libraries from before it existed
        if alignment not in ALIGNMENTS:
            raise bad("alignment", f"expected one of {ALIGNMENTS}, got {alignment!r}")
        ratio = data.get("ratio", 1.0)
        if isinstance(ratio, bool) or not isinstance(ratio, (int, float)) \
                or not (np.isfinite(ratio) and ratio >= 1):
            raise bad("ratio", f"expected a number >= 1, got {ratio!r}")
        meta = data.get("meta", {})
        if not isinstance(meta, dict):
            raise bad("meta", f"expected an object, got {type(meta).__name__}")
        raw = data.get("templates")
        if not isinstance(raw, dict) or not raw:
            raise bad("templates", "expected a non-empty object {class: [esec/1, ...]}")
        templates = {}
        for name, chains in raw.items():
            where = f"templates.{name}"
            if not isinstance(chains, list) or not chains:
                raise bad(where, "expected a non-empty list of esec/1 chains")
            parsed = []
            for i, c in enumerate(chains):
                try:
                    e = Esec.from_json(c)
                    if not e.columns or any(len(x) != len(PAIRS) for col in e.columns
                                            for x in (col.tn, col.ssr, col.dsr)):
                        raise ValueError(f"need >= 1 column of {len(PAIRS)} cells per sub-table")
                except (ValueError, KeyError, TypeError, AttributeError) as err:
                    msg = str(err).splitlines()[0] if str(err) else type(err).__name__
                    if isinstance(err, KeyError):
                        msg = f"missing key {msg}"
                    raise bad(f"{where}[{i}]", msg) from None
                parsed.append(e)
            templates[name] = tuple(parsed)
        if values["low"] >= values["high"] and not gap > 0:
            raise bad("low", f"need low < high, got low={values['low']}, high={values['high']}")
        return TemplateLibrary(data["mode"], tuple(templates), templates, values["high"],
                               values["low"], meta, float(gap), neighbours, alignment,
                               float(ratio))

    @staticmethod
    def load(path) -> "TemplateLibrary":
        """Read a library written by ``save``; a bad file raises a one-line ValueError
        naming the file and the field."""
        return TemplateLibrary.from_json(read_library_json(path), str(path))


def read_library_json(path) -> object:
    """The JSON document of a library file; a one-line ValueError naming the file if it
    cannot be read or is not JSON."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except OSError as err:
        raise ValueError(f"{path}: cannot read: {err.strerror or err}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"{path}: field 'format': not JSON ({str(err).splitlines()[0]})") \
            from None


# ----------------------------------------------------------------------------- prediction

def predictive_power(t_pred: float | None, tot: float | None) -> float | None:
    """The paper's P of one prediction: (1 - t_pred / tot) * 100, with ``t_pred`` the
    prediction moment after the hand appeared and ``tot`` the action's duration (seconds);
    None without a prediction moment or a duration."""
    if t_pred is None or tot is None or not tot > 0:
        return None
    return (1.0 - t_pred / tot) * 100.0


@dataclass(frozen=True)
class Prediction(SharedWhenCopied):
    """What the predictor has decided so far.

    ``action`` is the predicted class, None while (or if, at the end) unknown; ``column``
    the 0-based index of the deciding column (of the SEC in SEC mode) and ``t`` its time
    (s; the column's onset, ``EsecColumn.t``); ``similarities`` holds, per column compared
    so far (up to and including the deciding one), the class -> mean similarity.
    """

    action: str | None = None
    column: int | None = None
    t: float | None = None
    similarities: tuple[dict[str, float], ...] = ()
    mode: str = "esec"


@dataclass(frozen=True)
class PredictState(SharedWhenCopied):
    """The causal predictor's memory: the current Prediction, how many columns of the input
    chain were processed (``columns_seen``), how many were compared (``compared``; fewer in
    SEC mode), the comparison so far (read-only array: per template the running sum of
    diff over the compared columns, or in a warped library the last row of the warping
    table, per template column) and the T/N of the last processed column (SEC
    reduction)."""

    prediction: Prediction
    columns_seen: int = 0
    compared: int = 0
    sums: np.ndarray | None = None
    last_tn: tuple | None = None


def initial_state(library: TemplateLibrary) -> PredictState:
    sums = None if library.alignment == "warped" else np.zeros(library.template_count())
    if sums is not None:
        sums.setflags(write=False)
    return PredictState(Prediction(mode=library.mode), 0, 0, sums, None)


def advance(library: TemplateLibrary, state: PredictState, esec: Esec) -> PredictState:
    """Process the columns of ``esec`` not yet seen, one by one; stops at the first
    decision (which then stands: later columns are ignored). Returns ``state`` itself when
    nothing changed. ``esec`` must extend the chain the state has seen."""
    if state.prediction.action is not None or len(esec.columns) <= state.columns_seen:
        return state
    arr = library.arrays
    pred = state.prediction
    seen, compared, sums, last_tn = state.columns_seen, state.compared, state.sums, state.last_tn
    sims_log = list(pred.similarities)
    decided = None
    for col in esec.columns[seen:]:
        seen += 1
        if library.mode == "sec" and last_tn is not None and col.tn == last_tn:
            continue  # not a SEC column: T/N unchanged
        last_tn = col.tn
        codes = encode_columns((col,), library.mode, arr.vocab)
        if library.alignment == "warped":
            sums = warp_step(sums, arr.columns.column_costs(arr.columns.costs_of(codes)[0]))
            best = sums.min(axis=1)
        else:
            sums = best = sums + column_diffs(arr.padded, codes, compared)[:, 0]
        compared += 1
        means = _class_means(sims_from_sums(best, compared), arr.bounds,
                             neighbours=library.neighbours)
        sims_log.append({c: float(m) for c, m in zip(library.classes, means)})
        best = _decide(means, library.high, library.low, library.gap, library.ratio)
        if best is not None:
            decided = (library.classes[best], compared - 1, float(col.t))
            break
    if sums is not None:
        sums.setflags(write=False)
    if decided is None:
        pred = Prediction(None, None, None, tuple(sims_log), library.mode)
    else:
        pred = Prediction(*decided, tuple(sims_log), library.mode)
    return PredictState(pred, seen, compared, sums, last_tn)


def predict(library: TemplateLibrary, esec: Esec) -> Prediction:
    """The causal prediction over a complete chain (column by column, first decision
    stands; similarities recorded up to the deciding column or to the end)."""
    return advance(library, initial_state(library), esec).prediction


# ----------------------------------------------------------------------------- calibration

def _choose_templates(training: dict, per_class: int, rng) -> dict[str, list[int]]:
    chosen = {}
    for name, chains in training.items():
        n = len(chains)
        chosen[name] = (list(range(n)) if n <= per_class
                        else sorted(int(i) for i in rng.choice(n, size=per_class, replace=False)))
    return chosen


def _loo_curves(library: TemplateLibrary, training: dict, chosen: dict):
    """Per training chain: best class mean, its class index and the best other class mean,
    per column (k = 1..len), each chain against the templates without itself."""
    arr = library.arrays
    row_of = {}  # (class, training index) -> template row
    for c, name in enumerate(library.classes):
        for j, i in enumerate(chosen[name]):
            row_of[(name, i)] = arr.bounds[c] + j
    out = []
    for c, name in enumerate(library.classes):
        for i, esec in enumerate(training[name]):
            codes = encode_columns(mode_chain(esec, library.mode).columns, library.mode, arr.vocab)
            k = np.arange(1, len(codes) + 1)
            if library.alignment == "warped":
                sums = warped_sums(arr.columns, codes)
            else:
                sums = np.cumsum(column_diffs(arr.padded, codes, 0), axis=1)
            sims = sims_from_sums(sums, k)
            means = _class_means(sims, arr.bounds, skip=row_of.get((name, i)),
                                 neighbours=library.neighbours)  # (n_c, K)
            filled = np.where(np.isnan(means), -np.inf, means)
            best = np.argmax(filled, axis=0)
            top = filled[best, np.arange(len(k))]
            rest = filled.copy()
            rest[best, np.arange(len(k))] = -np.inf
            out.append((name, i, c, top, best, rest.max(axis=0)))
    return out


def _grid_outcomes(curves, highs: np.ndarray, lows: np.ndarray, relative: bool = False,
                   ratio: float = 1.0):
    """For every (high, low) of the grid -- (high, gap) when ``relative`` -- : wrong count,
    unknown count, mean relative prediction column ((column + 1) / columns; an unknown
    chain counts 1); with the library's ``ratio``."""
    n = len(curves)
    k_max = max(len(top) for *_, top, _, _ in curves)
    top = np.full((n, k_max), -np.inf)
    other = np.full((n, k_max), np.inf)
    right = np.zeros((n, k_max), bool)
    lengths = np.zeros(n)
    for r, (_, _, c, t, best, o) in enumerate(curves):
        top[r, :len(t)], other[r, :len(t)], right[r, :len(t)] = t, o, best == c
        lengths[r] = len(t)
    wrong = np.zeros((len(highs), len(lows)), int)
    unknown = np.zeros_like(wrong)
    position = np.zeros((len(highs), len(lows)))
    if relative:   # every other class at least ``gap`` (and the ratio) below the best
        low_ok = other[None] <= _ceiling(top[None], lows[:, None, None], ratio) + THRESHOLD_EPS
    else:
        low_ok = (other[None] <= lows[:, None, None] + THRESHOLD_EPS) \
            & (other[None] <= _ceiling(top[None], 0.0, ratio) + THRESHOLD_EPS)  # (n_low, n, k)
    for h, high in enumerate(highs):
        ok = low_ok & (top >= high - THRESHOLD_EPS)[None]
        any_ = ok.any(axis=2)
        first = ok.argmax(axis=2)  # (n_low, n)
        hit_right = np.take_along_axis(right[None].repeat(len(lows), 0), first[..., None], 2)[..., 0]
        wrong[h] = (any_ & ~hit_right).sum(axis=1)
        unknown[h] = (~any_).sum(axis=1)
        position[h] = np.where(any_, (first + 1) / lengths[None], 1.0).mean(axis=1)
    return wrong, unknown, position


def calibrate(training: dict[str, list[Esec]], mode: str, templates_per_class: int = 20,
              seed: int = 0, meta: dict | None = None, highs=None, lows=None,
              rule: str = "gap", neighbours: int = 0,
              error_cost: float | None = None, alignment: str = "columns",
              ratio: float = 1.0) -> TemplateLibrary:
    """Build a library from training chains and calibrate its thresholds.

    Templates: per class, ``templates_per_class`` chains drawn without replacement with
    ``numpy.random.default_rng(seed)`` (classes in the dict's order), or all of them if
    the class has fewer.

    Thresholds (``rule="gap"``, the default): a grid search over ``highs`` (default 40,
    41, ..., 100) and gaps (``lows``; default 0.5, 1.0, ..., 40); ``low`` is then 100.
    With ``rule="absolute"``: over ``highs`` and ``lows`` (default 0, 1, ..., 99; only
    pairs with low < high), gap 0. Every training chain (template or
    not) is predicted causally against the templates *excluding itself* (leave-one-out:
    a template never predicts itself; a class left without templates has no mean and
    cannot win). The pair chosen minimises, lexicographically:
      1. the number of wrong predictions on the training chains,
      2. the number of chains left "unknown",
      3. the mean relative prediction column, (column + 1) / columns (unknown = 1),
      4. then, among the pairs equal on 1-3, the one nearest their centre (mean high,
         mean low), so that a new variant has room on both sides of both thresholds.
    With ``error_cost`` c, 1 and 2 become one cost, c x wrong + unknown: with many varied
    training chains, the one hardest pair of chains would otherwise set the thresholds
    so high that most new ones stay unknown. ``neighbours`` is the library's (see
    ``TemplateLibrary``), and so are ``alignment`` and ``ratio`` (given, not searched:
    see the module's docstring).
    The outcome is kept in ``meta["calibration"]`` (errors, unknown, mean relative
    column, grid, leave-one-out), with the seed, templates_per_class and the training
    counts, merged over the caller's ``meta``.
    """
    _check_mode(mode)
    if not training or any(not chains for chains in training.values()):
        raise ValueError("training: need at least one chain for every class")
    rng = np.random.default_rng(seed)
    chosen = _choose_templates(training, templates_per_class, rng)
    templates = {name: tuple(training[name][i] for i in chosen[name]) for name in training}
    highs = np.arange(40.0, 101.0) if highs is None else np.asarray(highs, float)
    if rule not in ("gap", "absolute"):
        raise ValueError(f"rule: expected 'gap' or 'absolute', got {rule!r}")
    relative = rule == "gap"
    if lows is None:
        lows = np.arange(0.5, 40.01, 0.5) if relative else np.arange(0.0, 100.0)
    lows = np.asarray(lows, float)
    probe = TemplateLibrary(mode, tuple(training), templates, 100.0, 0.0,
                            neighbours=neighbours, alignment=alignment, ratio=ratio)
    curves = _loo_curves(probe, training, chosen)
    wrong, unknown, position = _grid_outcomes(curves, highs, lows, relative, ratio)
    hh, ll = np.meshgrid(highs, lows, indexing="ij")
    valid = (ll > 0) if relative else (ll < hh)
    if not valid.any():
        raise ValueError("highs/lows: the grid has no pair with low < high")
    # 1-3 lexicographically; among the pairs that do equally well, the one nearest their
    # centre, so that a new variant has room on both sides of both thresholds
    if error_cost is None:
        score = np.stack([wrong[valid], unknown[valid], np.round(position[valid], 12)], axis=1)
    else:  # a wrong prediction costs error_cost unknown ones
        score = np.stack([error_cost * wrong[valid] + unknown[valid],
                          np.round(position[valid], 12)], axis=1)
    order = np.lexsort(score.T[::-1])
    optimal = np.all(score == score[order[0]], axis=1)
    h_opt, l_opt = hh[valid][optimal], ll[valid][optimal]
    centre = np.array([h_opt.mean(), l_opt.mean()])
    distance = np.hypot(hh[valid] - centre[0], ll[valid] - centre[1])
    best = int(np.flatnonzero(optimal)[np.argmin(distance[optimal])])
    h, l = float(hh[valid][best]), float(ll[valid][best])
    info = dict(meta or {})
    info.update({
        "seed": seed, "templates_per_class": templates_per_class, "mode": mode,
        "neighbours": neighbours, "alignment": alignment, "ratio": ratio,
        "training": {name: len(chains) for name, chains in training.items()},
        "templates_chosen": {name: chosen[name] for name in training},
        "calibration": {"rule": "leave-one-out grid search: min errors, min unknown, "
                                "earliest mean relative column, centre of the optimal pairs",
                        "errors": int(wrong[valid][best]),
                        "unknown": int(unknown[valid][best]),
                        "mean_relative_column": float(position[valid][best]),
                        "highs": [float(highs.min()), float(highs.max()), len(highs)],
                        "lows": [float(lows.min()), float(lows.max()), len(lows)]},
    })
    if relative:
        info["calibration"]["rule"] = info["calibration"]["rule"].replace("grid search", "grid search (high, gap)")
        return TemplateLibrary(mode, tuple(training), templates, h, 100.0, info, l, neighbours,
                               alignment, ratio)
    return TemplateLibrary(mode, tuple(training), templates, h, l, info, 0.0, neighbours,
                           alignment, ratio)


# ----------------------------------------------------------------------------- oracle

def _column_ids(codes: list[np.ndarray], k_max: int) -> np.ndarray:
    """(n, k_max) id per column (equal ids = equal columns over the used sub-tables),
    each chain padded by repeating its last column."""
    padded = pad(codes, k_max)
    flat = padded.reshape(len(codes) * k_max, -1)
    _, ids = np.unique(flat, axis=0, return_inverse=True)
    return ids.reshape(len(codes), k_max)


def _oracle(ids: np.ndarray, lengths: np.ndarray, i: int, others: np.ndarray) -> int | None:
    """Earliest column of chain ``i`` from which its prefix differs from every chain in
    ``others``: the latest over them of the first differing column within chain i."""
    if len(others) == 0:
        return 0
    n = int(lengths[i])
    differs = ids[others, :n] != ids[i, :n][None]
    if not differs.any(axis=1).all():
        return None
    return int(differs.argmax(axis=1).max())


def oracle_column(chain: Esec, others: list[Esec], mode: str) -> int | None:
    """The earliest 0-based column k at which the chain's first k + 1 columns differ from
    the first k + 1 columns of every chain in ``others`` (the chains of the other
    classes), cells compared exactly over the mode's sub-tables (SEC chains in SEC mode).
    A shorter other chain is padded by repeating its last column, as in the similarity
    measure; None if some other chain matches the whole chain (never unique)."""
    chains = [mode_chain(e, mode) for e in [chain, *others]]
    vocab = vocabulary(chains)
    codes = [encode_columns(e.columns, mode, vocab) for e in chains]
    lengths = np.array([len(c) for c in codes])
    ids = _column_ids(codes, int(lengths.max()))
    return _oracle(ids, lengths, 0, np.arange(1, len(codes)))


def oracle_columns(chains_by_class: dict[str, list[Esec]], mode: str) -> dict:
    """``oracle_column`` of every chain against all chains of the other classes, as
    {(class, index): column or None}; columns are encoded once and compared as ids."""
    keys = [(name, i) for name, chains in chains_by_class.items() for i in range(len(chains))]
    if not keys:
        return {}
    chains = [mode_chain(chains_by_class[name][i], mode) for name, i in keys]
    vocab = vocabulary(chains)
    codes = [encode_columns(e.columns, mode, vocab) for e in chains]
    lengths = np.array([len(c) for c in codes])
    ids = _column_ids(codes, int(lengths.max()))
    names = list(chains_by_class)
    cls = np.array([names.index(name) for name, _ in keys])
    return {key: _oracle(ids, lengths, r, np.flatnonzero(cls != cls[r]))
            for r, key in enumerate(keys)}


# ----------------------------------------------------------------------------- benchmark

def _random_chain(rng, k: int, vocab_size: int = 12) -> Esec:
    cells = np.array(VOCABULARY[:vocab_size])
    cols = tuple(EsecColumn(float(j), j, *(tuple(cells[rng.integers(0, vocab_size, len(PAIRS))])
                                          for _ in range(3)))
                 for j in range(k))
    return Esec({"H": "hand", "1": "a", "2": "b", "3": None, "G": "table"}, cols, float(k))


def bench_update(n_templates: int = 200, k: int = 8, repeats: int = 200) -> float:
    """Seconds per column of the causal update (``advance`` by one column, the Predictor's
    work per new column) for a chain at its k-th column against ``n_templates`` random
    ESEC templates of k + 4 columns in 10 classes; the median of ``repeats`` runs."""
    rng = np.random.default_rng(0)
    n_classes = 10
    templates = {f"c{c}": tuple(_random_chain(rng, k + 4) for _ in range(n_templates // n_classes))
                 for c in range(n_classes)}
    library = TemplateLibrary("esec", tuple(templates), templates, 100.0, -1000.0)
    chain = _random_chain(rng, k)
    state = advance(library, initial_state(library), Esec(chain.roles, chain.columns[:k - 1]))
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        advance(library, state, chain)
        times.append(time.perf_counter() - t0)
    return float(np.median(times))
