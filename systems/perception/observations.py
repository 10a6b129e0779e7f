"""What a perception front-end (camera, geometry oracle or tracks file) puts on its port.

Units are SI (metres, seconds). Boxes are axis-aligned in the *world* frame (z up,
against gravity) as ``[xmin, ymin, zmin, xmax, ymax, zmax]``; the camera's right/forward
axes that left/right/front/back are measured along are a ``View``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from esec_drake.port_values import SharedWhenCopied

HAND, GROUND, OBJECT = "hand", "ground", "object"
KINDS = (HAND, GROUND, OBJECT)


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

    @staticmethod
    def nothing_seen(names=(), kinds=(), clouds=None) -> "ObjectObservations":
        """Frame 0 at t = 0 with no object visible: the model value of a port."""
        n = len(names)
        return ObjectObservations(0.0, 0, tuple(names), tuple(kinds), np.full((n, 6), np.nan),
                                  np.zeros(n, bool), np.zeros(n, bool), clouds)
