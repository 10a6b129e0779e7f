"""Scripted, human-like motion of the block world (numpy core of ``ScriptedMotion``).

A human demonstration is modelled the way the paper's VR actions look: the hand block
moves as a superposition of minimum-jerk submovements, and an object the hand grasps
moves rigidly with it between grasp and release. Objects never rotate in the hide, so
every box stays axis-aligned.

Positions are box centres in the world frame (metres, z up; the table top is z = 0).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def min_jerk(s: np.ndarray) -> np.ndarray:
    """Minimum-jerk progress 10s^3 - 15s^4 + 6s^5 for s in [0, 1] (clipped)."""
    s = np.clip(s, 0.0, 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


@dataclass(frozen=True)
class Submovement:
    """One minimum-jerk displacement ``delta`` (m, world xyz) over [t0, t1] seconds."""

    t0: float
    t1: float
    delta: tuple[float, float, float]

    def __post_init__(self):
        if not self.t1 > self.t0:
            raise ValueError(f"submovement needs t1 > t0, got [{self.t0}, {self.t1}]")


@dataclass(frozen=True)
class SubmovementPath:
    """A human-like motion: ``start`` plus a superposition of minimum-jerk submovements.

    Human reaching is well described as overlapping minimum-jerk submovements (Flash and
    Henis 1991): one submovement is a rest-to-rest reach with a bell-shaped speed; two
    that overlap blend into one motion that does not stop in between (an arc over an
    obstacle, a steady lowering that slows only at the landing).
    """

    start: tuple[float, float, float]
    moves: tuple[Submovement, ...]

    def at(self, t: float) -> np.ndarray:
        p = np.array(self.start, dtype=float)
        for m in self.moves:
            p += min_jerk((t - m.t0) / (m.t1 - m.t0)) * np.asarray(m.delta, dtype=float)
        return p


@dataclass(frozen=True)
class Grasp:
    """``obj`` moves with ``hand`` from ``t_grasp`` to ``t_release`` (rigid offset)."""

    obj: str
    t_grasp: float
    t_release: float


@dataclass(frozen=True)
class Choreography:
    """Where every scene object is at any time.

    ``sizes`` are box extents (m) per object name; ``paths`` (``SubmovementPath``) move
    the hand (and any object moved without the hand); ``rest`` is the initial centre of every other object;
    ``grasps`` carry objects with the hand. ``end`` is the length of the script, s.
    """

    sizes: dict
    rest: dict
    paths: dict
    grasps: tuple
    hand: str
    end: float

    def centre(self, name: str, t: float) -> np.ndarray:
        if name in self.paths:
            return self.paths[name].at(t)
        pos = np.asarray(self.rest[name], dtype=float)
        for g in self.grasps:
            if g.obj != name or t < g.t_grasp:
                continue
            offset = pos - self.centre(self.hand, g.t_grasp)
            pos = self.centre(self.hand, min(t, g.t_release)) + offset
        return pos

    def boxes(self, names, t: float) -> np.ndarray:
        """(n, 6) world AABBs of ``names`` at time t."""
        out = np.empty((len(names), 6))
        for i, name in enumerate(names):
            c, h = self.centre(name, t), 0.5 * np.asarray(self.sizes[name], dtype=float)
            out[i] = np.concatenate([c - h, c + h])
        return out
