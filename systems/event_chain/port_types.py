"""The values that cross the ports of the event chain.

    perception (camera / oracle / tracks)  --ObjectObservations-->  Relations
    Relations  --RelationFrame-->  EsecAccumulator  --Esec-->  (predictor, writers)

``ObjectObservations`` is perception's (``esec_drake.perception.observations``); the
relation frame and the chain itself are defined here. Times are seconds.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from esec_drake.port_values import SharedWhenCopied

# The ten role pairs of an ESEC, in the paper's row order (Figure 1).
PAIRS = ("H,1", "H,2", "H,3", "H,G", "1,2", "1,3", "1,G", "2,3", "2,G", "3,G")
ROLES = ("H", "1", "2", "3", "G")



@dataclass(frozen=True)
class RelationFrame(SharedWhenCopied):
    """Relations between every pair of scene objects in one frame.

    ``touching``, ``ssr`` and ``dsr`` are (n, n) arrays indexed like ``names``.
    ``touching`` is symmetric. ``ssr[i, j]`` reads "object i is <ssr> object j" (e.g. "Ab":
    i is above j; "To": i is on top of and touches j). ``dsr`` is symmetric. Entries that
    involve an object not visible now are meaningless (the accumulator writes A, U or X).
    ``moved`` is (n,): whether each object's box moved more than the stable distance over
    the DSR window (what its DSR cells are made of; the ground never moves). None when
    not known (frames written by hand): the event chain then sees no hit.
    """

    t: float
    frame: int
    names: tuple[str, ...]
    kinds: tuple[str, ...]
    visible: np.ndarray
    destroyed: np.ndarray
    touching: np.ndarray
    ssr: np.ndarray
    dsr: np.ndarray
    moved: np.ndarray | None = None


@dataclass(frozen=True)
class EsecColumn(SharedWhenCopied):
    """One event column: the full state of all 30 cells (no blanks).

    ``t`` (seconds) and ``frame`` are the onset of the change that created the column; the
    accumulator makes the column once no later change can be dated into it
    (``esec_core``: merge window, flicker time and DSR window after ``t``).
    """

    t: float
    frame: int
    tn: tuple[str, ...]
    ssr: tuple[str, ...]
    dsr: tuple[str, ...]

    @property
    def cells(self) -> tuple[str, ...]:
        """All 30 cells: the T/N rows, then SSR, then DSR."""
        return self.tn + self.ssr + self.dsr


@dataclass(frozen=True)
class Esec(SharedWhenCopied):
    """An Enriched Semantic Event Chain (``esec/1``).

    ``roles`` maps each role (H, 1, 2, 3, G) to an object id or None; ``tot`` is the time
    from the hand's first to its last appearance, seconds (None while still observing).
    """

    roles: dict[str, str | None]
    columns: tuple[EsecColumn, ...]
    tot: float | None = None
    pairs: tuple[str, ...] = field(default=PAIRS)

    def sec(self) -> "Esec":
        """The SEC: only the columns where the T/N sub-table changes (the paper's older
        Semantic Event Chain); compare SECs on their T/N rows."""
        cols = [c for k, c in enumerate(self.columns) if k == 0 or c.tn != self.columns[k - 1].tn]
        return Esec(dict(self.roles), tuple(cols), self.tot, self.pairs)

    def to_json(self) -> dict:
        return {
            "format": "esec/1",
            "pairs": list(self.pairs),
            "roles": dict(self.roles),
            "columns": [
                {"t": round(c.t, 6), "frame": c.frame, "tn": list(c.tn),
                 "ssr": list(c.ssr), "dsr": list(c.dsr)}
                for c in self.columns
            ],
            "tot": None if self.tot is None else round(self.tot, 6),
        }

    @staticmethod
    def from_json(data: dict) -> "Esec":
        if data.get("format") != "esec/1":
            raise ValueError(f"format: expected 'esec/1', got {data.get('format')!r}")
        cols = tuple(
            EsecColumn(float(c["t"]), int(c["frame"]), tuple(c["tn"]), tuple(c["ssr"]),
                       tuple(c["dsr"]))
            for c in data["columns"]
        )
        return Esec(dict(data["roles"]), cols, data.get("tot"), tuple(data["pairs"]))
