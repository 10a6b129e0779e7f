"""The paper's similarity of two event chains (Materials and Methods, "Similarity Measure").

Per pair row i and column j, D1, D2, D3 are 1 where the T/N, SSR and DSR cells differ;
diff = sqrt(D1 + D2 + D3); the shorter chain is padded by repeating its last column;
Dis = mean of diff over the 10 rows and all columns; Sim = (1 - Dis) * 100. For a SEC the
same formula runs on the T/N sub-table alone (diff = D1), so Sim is in [0, 100]; for an
ESEC diff can reach sqrt(3), so Sim is in [(1 - sqrt(3)) * 100, 100], as the paper
defines it.

The measure is computed on chains encoded as small integer arrays (k columns, 10 rows,
sub-tables): every cell string has a code, the index of its string in ``VOCABULARY``
(``vocabulary`` adds codes for any other string). The predictor
(``esec_drake.prediction.predictor_core``) compares a growing chain with a whole template
library through the same functions: ``pad`` stacks the templates padded with their last
column, ``column_diffs`` gives the sum of diff over the rows per column, and
``sims_from_sums`` turns sums of diff into Sim. ``similarity`` is the measure for two
chains, written with them.

The paper compares column j of one chain with column j of the other, so one column more
or less early in a chain (a lift that crosses the near distance, a carry that stops on
the way: how a person moves, not what they do) shifts every later column against its
counterpart. ``TemplateColumns``, ``warp_step`` and ``warped_sums`` give the same sums of
diff along the best monotone alignment of the two chains' columns instead (dynamic time
warping): a column may stand for several consecutive columns of the other chain, and
every column of both is used in order. Each such step (one chain advancing while the
other stays) costs ``WARP_STEP`` on top of the cells' diff, as much as two cells that
differ in one sub-table each: without it a chain could stay on one template column for
as long as it liked at the price of a cell or two a column (a shake's strokes waiting on
an uncover's lifted cover), and two actions that differ in what happens after the same
beginning would look alike. A chain no longer than the template is never less similar
warped than by the paper's measure.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from esec_drake.event_chain.port_types import PAIRS, Esec

# The sub-tables compared: all three for an ESEC, T/N only for a SEC.
SUB_TABLES = {"esec": ("tn", "ssr", "dsr"), "sec": ("tn",)}
# Cell strings of the three sub-tables (T/N; SSR; DSR) plus U/A/X; codes are the indices.
VOCABULARY = ("U", "A", "X", "T", "N", "O", "Ab", "Be", "Ar", "To", "Bo", "ArT", "In", "Sa",
              "Bw", "MT", "HT", "FMT", "GC", "MA", "S", "Q")
UNSEEN = -1  # code of a chain cell string that no template contains (matches no template)
_SQRT = np.sqrt(np.arange(4, dtype=float))  # diff = sqrt(D1 + D2 + D3), D-sum in 0..3


def vocabulary(chains=()) -> dict[str, int]:
    """The fixed vocabulary, extended by new codes for any other cell string in ``chains``
    (all three sub-tables), in order of first appearance."""
    vocab = {s: i for i, s in enumerate(VOCABULARY)}
    for esec in chains:
        for c in esec.columns:
            for cells in (c.tn, c.ssr, c.dsr):
                for s in cells:
                    if s not in vocab:
                        vocab[s] = len(vocab)
    return vocab


def _dtype(vocab: dict) -> type:
    return np.int8 if len(vocab) < 127 else np.int16


def encode_columns(columns, mode: str, vocab: dict[str, int] | None = None) -> np.ndarray:
    """(k, 10, sub) integer codes of the given columns (sub = 3 in ESEC mode, T/N only in
    SEC mode: ``mode`` is a key of ``SUB_TABLES``). Strings missing from ``vocab`` read
    ``UNSEEN``."""
    vocab = vocabulary() if vocab is None else vocab
    subs = SUB_TABLES[mode]
    out = np.empty((len(columns), len(PAIRS), len(subs)), dtype=_dtype(vocab))
    for k, c in enumerate(columns):
        for s, name in enumerate(subs):
            out[k, :, s] = [vocab.get(x, UNSEEN) for x in getattr(c, name)]
    return out


def pad(arrays: list[np.ndarray], length: int) -> np.ndarray:
    """Stack (k_i, ...) arrays into (n, length, ...), repeating each one's last column."""
    out = np.empty((len(arrays), length) + arrays[0].shape[1:], dtype=arrays[0].dtype)
    for i, a in enumerate(arrays):
        n = min(len(a), length)
        out[i, :n] = a[:n]
        out[i, n:] = a[n - 1]
    return out


def column_diffs(padded: np.ndarray, codes: np.ndarray, first: int) -> np.ndarray:
    """Sum over the 10 rows of diff = sqrt(D1 + D2 + D3) between chain columns
    ``first .. first + len(codes) - 1`` and the same columns of every padded template
    (a template's last column stands for all later ones): (n_templates, len(codes))."""
    k_max = padded.shape[1]
    idx = np.minimum(np.arange(first, first + len(codes)), k_max - 1)
    d = (padded[:, idx] != codes[None]).sum(axis=3)  # (n_t, k, 10): D1 + D2 + D3
    return _SQRT[d].sum(axis=2)


# Summed diff added for each step of a warped alignment that advances one chain only
# (chosen on the camera study, which the libraries' oracle training never sees: with 0,
# 1, 2, 3, 5 libraries of distance ratio 2 get 256, 266, 271, 270, 273 of its 300 right and
# 1, 2, 2, 2, 2 wrong; 2 is the smallest near the best, and the oracle study then has
# no wrong prediction; 2026-12-21)
WARP_STEP = 2.0

# Summed diff of a template column past the template's end: large enough never to be on
# a best path, finite so that running sums stay finite.
_PAST_END = 1e9


@dataclass(frozen=True)
class TemplateColumns:
    """A library's template columns, each distinct column once: ``distinct`` (u, 10, sub)
    codes, and ``ids`` (n_templates, k_max), the distinct column at each template's
    position (-1 past its end). Templates share most of their columns, so comparing a
    chain's column with the distinct ones and gathering is much cheaper than comparing it
    with every template position."""

    distinct: np.ndarray
    ids: np.ndarray

    @staticmethod
    def of(padded: np.ndarray, lengths) -> "TemplateColumns":
        n, k_max = padded.shape[:2]
        flat = padded.reshape(n * k_max, -1)
        distinct, inverse = np.unique(flat, axis=0, return_inverse=True)
        ids = inverse.reshape(n, k_max).astype(np.int64)
        ids[np.arange(k_max)[None, :] >= np.asarray(lengths)[:, None]] = -1
        return TemplateColumns(distinct.reshape((-1,) + padded.shape[2:]), ids)

    def costs_of(self, codes: np.ndarray) -> np.ndarray:
        """Sum over the 10 rows of diff between each chain column of ``codes`` (k, 10, sub)
        and each distinct template column: (k, u)."""
        return _SQRT[(codes[:, None] != self.distinct[None]).sum(axis=3)].sum(axis=2)

    def column_costs(self, distinct_costs: np.ndarray) -> np.ndarray:
        """One chain column's summed diff with every template position (n_templates,
        k_max), from its ``costs_of`` row; ``_PAST_END`` past a template's end."""
        return np.where(self.ids >= 0, distinct_costs[self.ids], _PAST_END)


def warp_step(previous: np.ndarray | None, costs: np.ndarray) -> np.ndarray:
    """The next row of the warping table: for the chain's columns so far, ending with the
    newest on template column j, the least summed diff of a monotone alignment (n_t, k_max).

    ``previous`` is the row before (None for the chain's first column), ``costs`` the
    newest column's summed diff with every template position
    (``TemplateColumns.column_costs``). A path reaches (i, j) from (i - 1, j - 1) (both
    chains advance), (i - 1, j) (the chain has a column more: it repeats template column
    j) or (i, j - 1) (the template has a column more: the chain's column i stands for it
    too, and its diff counts); the last two cost ``WARP_STEP`` more. The last kind runs
    along a row: with S the running sum of (costs + WARP_STEP) along j, row[j] = S[j] +
    min over l <= j of (entry[l] - S[l])."""
    run = np.cumsum(costs + WARP_STEP, axis=1) - WARP_STEP
    if previous is None:
        return run        # from (0, 0) along the first row only
    diagonal = np.concatenate([np.full_like(previous[:, :1], np.inf), previous[:, :-1]], axis=1)
    entry = costs + np.minimum(previous + WARP_STEP, diagonal)
    return run + np.minimum.accumulate(entry - run, axis=1)


def warped_sums(columns: TemplateColumns, codes: np.ndarray) -> np.ndarray:
    """Per template and chain prefix k = 1..len(codes): the least summed diff of an
    alignment of the prefix with any prefix of the template (n_templates, len(codes)); with
    ``sims_from_sums`` the warped similarity of the causal comparison."""
    out = np.empty((columns.ids.shape[0], len(codes)))
    row = None
    for k, costs in enumerate(columns.costs_of(codes)):
        row = warp_step(row, columns.column_costs(costs))
        out[:, k] = row.min(axis=1)
    return out


def sims_from_sums(sums: np.ndarray, k) -> np.ndarray:
    """Sim = (1 - Dis) * 100 with Dis = (sum of diff over k columns x 10 rows) / (10 k)."""
    return (1.0 - sums / (len(PAIRS) * np.asarray(k, dtype=float))) * 100.0


def similarity(a: Esec, b: Esec, sec: bool = False, columns: int | None = None) -> float:
    """Sim(a, b) in percent; ``sec`` compares T/N rows only; ``columns`` compares only
    the first k columns of both (the causal comparison of prediction)."""
    mode = "sec" if sec else "esec"
    vocab = vocabulary((a, b))
    codes = []
    for esec in (a, b):
        cols = esec.columns if columns is None else esec.columns[:columns]
        if not cols:
            raise ValueError("an event chain needs at least one column")
        codes.append(encode_columns(cols, mode, vocab))
    p = max(len(c) for c in codes)
    padded = pad(codes, p)
    return float(sims_from_sums(column_diffs(padded[1:], padded[0], 0).sum(axis=1), p)[0])


def similarity_matrix(chains: list[Esec], sec: bool = False) -> np.ndarray:
    """Sim(a, b) in percent for every pair of ``chains`` (n, n), as ``similarity`` gives
    it for each pair (the shorter padded with its last column to the longer's length),
    computed one row at a time on the chains padded once."""
    if any(not e.columns for e in chains):
        raise ValueError("an event chain needs at least one column")
    mode = "sec" if sec else "esec"
    vocab = vocabulary(chains)
    codes = [encode_columns(e.columns, mode, vocab) for e in chains]
    lengths = np.array([len(c) for c in codes])
    padded = pad(codes, int(lengths.max()))
    out = np.empty((len(chains), len(chains)))
    rows = np.arange(len(chains))
    for i in range(len(chains)):
        running = np.cumsum(column_diffs(padded, padded[i], 0), axis=1)
        k = np.maximum(lengths, lengths[i])
        out[i] = sims_from_sums(running[rows, k - 1], k)
    return out
