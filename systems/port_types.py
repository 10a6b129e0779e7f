"""The values that cross the ports of the ESEC pipeline.

Every stage passes one of these small frozen dataclasses on an abstract-valued port:

    perception (camera / oracle / tracks)  --ObjectObservations-->  Relations
    Relations  --RelationFrame-->  EsecAccumulator  --Esec-->  (predictor, writers)

Units are SI (metres, seconds). Boxes are axis-aligned in the *world* frame (z up,
against gravity) as ``[xmin, ymin, zmin, xmax, ymax, zmax]``; the camera's right/forward
axes that left/right/front/back are measured along are a ``View``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

HAND, GROUND, OBJECT = "hand", "ground", "object"


class SharedWhenCopied:
    """Mixin for values that are never changed after construction.

    Drake copies abstract values (deepcopy, in Python) whenever it clones a Context or
    prepares a state update; for these immutable values a copy may be the value itself,
    which keeps per-frame updates cheap. Their numpy arrays must not be written to.
    """

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self
KINDS = (HAND, GROUND, OBJECT)

# The ten role pairs of an ESEC, in the paper's row order (Figure 1).
PAIRS = ("H,1", "H,2", "H,3", "H,G", "1,2", "1,3", "1,G", "2,3", "2,G", "3,G")
ROLES = ("H", "1", "2", "3", "G")


@dataclass(frozen=True)
class View:
    """Unit axes of the observing camera, in the world frame.

    ``right`` orders left/right (L, R), ``forward`` (away from the camera) orders
    front/back (F, Ba) and ``up`` (against gravity) orders above/below (Ab, Be).
    """

    right: tuple[float, float, float] = (1.0, 0.0, 0.0)
    forward: tuple[float, float, float] = (0.0, 1.0, 0.0)
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)

    def rotation(self) -> np.ndarray:
        """3x3 matrix whose rows map world vectors to (right, forward, up)."""
        return np.array([self.right, self.forward, self.up], dtype=float)


@dataclass(frozen=True)
class ObjectObservations(SharedWhenCopied):
    """What a perception front-end saw of every scene object in one frame.

    Attributes:
        t: time of the frame, seconds (the simulator's or the tracks file's clock).
        frame: frame index, counting from 0.
        names: object ids, fixed for a whole run; row i of every array is names[i].
        kinds: "hand", "ground" or "object" per name (exactly one hand, one ground).
        boxes: (n, 6) float, metres, world frame; rows of objects not visible are NaN.
        visible: (n,) bool, whether the object was seen in this frame.
        destroyed: (n,) bool, the object has been split or lost its shape (ESEC "X").
        clouds: per-object (k, 3) world-frame points in metres, or None where the
            front-end only knows boxes (oracle, tracks files without a cloud file).
    """

    t: float
    frame: int
    names: tuple[str, ...]
    kinds: tuple[str, ...]
    boxes: np.ndarray
    visible: np.ndarray
    destroyed: np.ndarray
    clouds: tuple[np.ndarray | None, ...] | None = None

    def index(self, name: str) -> int:
        return self.names.index(name)


@dataclass(frozen=True)
class RelationFrame(SharedWhenCopied):
    """Relations between every pair of scene objects in one frame.

    ``touching``, ``ssr`` and ``dsr`` are (n, n) arrays indexed like ``names``.
    ``touching`` is symmetric. ``ssr[i, j]`` reads "object i is <ssr> object j" (e.g. "Ab":
    i is above j; "To": i is on top of and touches j). ``dsr`` is symmetric. Entries that
    involve an object not visible now are meaningless (the accumulator writes A, U or X).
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


@dataclass(frozen=True)
class EsecColumn(SharedWhenCopied):
    """One event column: the full state of all 30 cells (no blanks).

    ``t`` (seconds) and ``frame`` are the onset of the change that created the column; the
    accumulator confirms a column ``min_duration`` after it (flicker suppression).
    """

    t: float
    frame: int
    tn: tuple[str, ...]
    ssr: tuple[str, ...]
    dsr: tuple[str, ...]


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

    def tn_matrix(self) -> list[tuple[str, ...]]:
        return [c.tn for c in self.columns]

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


# --- the robot cell's commands and reports ---------------------------------------------

@dataclass(frozen=True)
class ActionTargets:
    """Which objects an action uses in a configuration (the scenario YAML's ``actions``).

    ``object`` is what the hand takes; ``onto`` the box a block is put on (put_on_top) or
    the block a box is put over (hide); ``to`` the table spot (x, y) a block is taken down
    to (take_down); ``by`` the displacement (x, y) of a push.
    """

    object: str = ""
    onto: str = ""
    to: tuple = ()
    by: tuple = ()


IDLE, RUNNING, DONE, FAILED = "idle", "running", "done", "failed"


@dataclass(frozen=True)
class RobotCommand(SharedWhenCopied):
    """Perform ``action`` on ``targets``; a new ``serial`` starts a new action (0: none)."""

    serial: int = 0
    action: str = ""
    targets: ActionTargets = field(default_factory=ActionTargets)


@dataclass(frozen=True)
class RobotStatus(SharedWhenCopied):
    """How a robot's current action goes: ``state`` idle / running / done / failed;
    ``start``/``end`` sim times (``end`` planned while running); ``object`` it takes and
    ``goal``, where that object's centre is to end up; ``holding`` the object the hand
    holds now ("" when none); ``closure`` of the hand (0 open .. 1 closed); ``reason``
    why it failed; ``phases`` ``(kind, motion, t0, t1)`` in sim time."""

    serial: int = 0
    state: str = IDLE
    action: str = ""
    object: str = ""
    start: float = 0.0
    end: float = 0.0
    goal: tuple = ()
    holding: str = ""
    closure: float = 0.0
    reason: str = ""
    phases: tuple = ()
