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
"""
from __future__ import annotations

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
