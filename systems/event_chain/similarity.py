"""The paper's similarity of two event chains (Materials and Methods, "Similarity Measure").

Per pair row i and column j, D1, D2, D3 are 1 where the T/N, SSR and DSR cells differ;
diff = sqrt(D1 + D2 + D3); the shorter chain is padded by repeating its last column;
Dis = mean of diff over the 10 rows and all columns; Sim = (1 - Dis) * 100. For a SEC the
same formula runs on the T/N sub-table alone (diff = D1), so Sim is in [0, 100]; for an
ESEC diff can reach sqrt(3), so Sim is in [(1 - sqrt(3)) * 100, 100], as the paper
defines it.
"""
from __future__ import annotations

import numpy as np

from esec_drake.event_chain.port_types import Esec

SUB_TABLES = ("tn", "ssr", "dsr")


def chain_array(esec: Esec, sec: bool = False, columns: int | None = None) -> np.ndarray:
    """(k, rows, sub) array of cell strings of the first ``columns`` columns."""
    cols = esec.columns if columns is None else esec.columns[:columns]
    if not cols:
        raise ValueError("an event chain needs at least one column")
    subs = SUB_TABLES[:1] if sec else SUB_TABLES
    return np.array([[getattr(c, s) for s in subs] for c in cols], dtype=object).transpose(0, 2, 1)


def similarity_arrays(a: np.ndarray, b: np.ndarray) -> float:
    """Similarity (percent) of two chains given as (k, rows, sub) arrays."""
    p = max(len(a), len(b))
    a = np.concatenate([a, np.repeat(a[-1:], p - len(a), axis=0)]) if len(a) < p else a
    b = np.concatenate([b, np.repeat(b[-1:], p - len(b), axis=0)]) if len(b) < p else b
    diff = np.sqrt((a != b).sum(axis=2))
    return float((1.0 - diff.mean()) * 100.0)


def similarity(a: Esec, b: Esec, sec: bool = False, columns: int | None = None) -> float:
    """Sim(a, b) in percent; ``sec`` compares T/N rows only; ``columns`` compares only
    the first k columns of both (the causal comparison of prediction)."""
    return similarity_arrays(chain_array(a, sec, columns), chain_array(b, sec, columns))
