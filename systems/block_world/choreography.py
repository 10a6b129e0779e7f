"""Scripted, human-like motion of the block world (numpy core of ``ScriptedMotion``).

A human demonstration is modelled the way the paper's VR actions look: the hand block
moves as a superposition of minimum-jerk submovements, and an object the hand grasps
moves rigidly with it between grasp and release (an object struck and let go may glide
on alone: ``glide``). Objects never rotate in the hide, so every box stays axis-aligned.

Positions are box centres in the world frame (metres, z up; the table top is z = 0).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def min_jerk(s: np.ndarray) -> np.ndarray:
    """Minimum-jerk progress 10s^3 - 15s^4 + 6s^5 for s in [0, 1] (clipped)."""
    s = np.clip(s, 0.0, 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


def glide(s: np.ndarray) -> np.ndarray:
    """Progress s(2 - s) for s in [0, 1] (clipped): full speed at the start, slowing
    evenly to rest, as an object slides on under friction once it has been struck."""
    s = np.clip(s, 0.0, 1.0)
    return s * (2.0 - s)


PROFILES = {"min_jerk": min_jerk, "glide": glide}


@dataclass(frozen=True)
class Submovement:
    """One displacement ``delta`` over [t0, t1] seconds: metres (world xyz) for a
    position path, radians (a rotation vector) for a turn path. ``profile`` is how it
    progresses: "min_jerk" (rest to rest, a hand's reach) or "glide" (``glide``: an
    object sliding on after a hit)."""

    t0: float
    t1: float
    delta: tuple[float, ...]
    profile: str = "min_jerk"

    def __post_init__(self):
        if not self.t1 > self.t0:
            raise ValueError(f"submovement needs t1 > t0, got [{self.t0}, {self.t1}]")
        if self.profile not in PROFILES:
            raise ValueError(f"submovement profile must be one of {tuple(PROFILES)}, "
                             f"got {self.profile!r}")


@dataclass(frozen=True)
class SubmovementPath:
    """A human-like motion: ``start`` plus a superposition of submovements (minimum-jerk
    for a hand; see ``Submovement.profile``).

    Human reaching is well described as overlapping minimum-jerk submovements (Flash and
    Henis 1991): one submovement is a rest-to-rest reach with a bell-shaped speed; two
    that overlap blend into one motion that does not stop in between (an arc over an
    obstacle, a steady lowering that slows only at the landing).
    """

    start: tuple[float, ...]
    moves: tuple[Submovement, ...]

    def at(self, t: float) -> np.ndarray:
        p = np.array(self.start, dtype=float)
        for m in self.moves:
            p += PROFILES[m.profile]((t - m.t0) / (m.t1 - m.t0)) * np.asarray(m.delta,
                                                                             dtype=float)
        return p


def rotation_matrix(rotation_vector) -> np.ndarray:
    """Rodrigues: the rotation by |v| radians about v."""
    v = np.asarray(rotation_vector, dtype=float)
    angle = np.linalg.norm(v)
    if angle < 1e-12:
        return np.eye(3)
    k = v / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


# Where an object waits while it does not exist (a piece before its split) or after it
# has been destroyed: far behind and below the cameras, out of every view.
PARKED = np.array([0.0, -20.0, -5.0])


@dataclass(frozen=True)
class Grasp:
    """``obj`` moves rigidly with the hand from ``t_grasp`` to ``t_release``."""

    obj: str
    t_grasp: float
    t_release: float


@dataclass(frozen=True)
class Split:
    """At ``t`` the object ``obj`` splits into ``pieces`` (which rest where ``rest`` says):
    the original is destroyed (ESEC "X") and leaves the scene, the pieces appear."""

    obj: str
    t: float
    pieces: tuple[str, ...]


@dataclass(frozen=True)
class Choreography:
    """Where every scene object is, and how it is turned, at any time.

    ``sizes`` are box extents (m) per object name; ``paths`` (``SubmovementPath``) move
    the hand (and any object moved without the hand); ``turns`` turn them (rotation
    vector paths, radians; one fixed axis per object in practice); ``rest`` is the initial
    centre of every other object; ``grasps`` carry objects with the hand; ``splits``
    destroy objects into pieces; ``drifts`` (displacement paths starting at zero) move
    an object on its own, on top of where its rest and grasps put it: a block that slides
    on after a hit, one that topples or falls, what a pour lets go of. ``end`` is the
    length of the script, s.
    """

    sizes: dict
    rest: dict
    paths: dict
    grasps: tuple
    hand: str
    end: float
    turns: dict = field(default_factory=dict)
    splits: tuple = ()
    drifts: dict = field(default_factory=dict)

    def pose(self, name: str, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(R_WO 3x3, p_WO) of object ``name`` at time t (p is its box centre)."""
        for split in self.splits:
            if (name == split.obj and t >= split.t) or (name in split.pieces and t < split.t):
                return np.eye(3), PARKED.copy()
        turn = self.turns.get(name)
        R = rotation_matrix(turn.at(t)) if turn is not None else np.eye(3)
        if name in self.paths:
            return R, self.paths[name].at(t)
        p = np.asarray(self.rest[name], dtype=float)
        for g in self.grasps:
            if g.obj != name or t < g.t_grasp:
                continue
            # X_WO(t) = X_WH(t) X_HO, with X_HO fixed at the grasp
            R_h0, p_h0 = self.pose(self.hand, g.t_grasp)
            R_h, p_h = self.pose(self.hand, min(t, g.t_release))
            R_ho, p_ho = R_h0.T @ R, R_h0.T @ (p - p_h0)
            R, p = R_h @ R_ho, p_h + R_h @ p_ho
        drift = self.drifts.get(name)
        if drift is not None:
            p = p + drift.at(t) - np.asarray(drift.start, dtype=float)
        return R, p

    def destroyed(self, name: str, t: float) -> bool:
        return any(name == s.obj and t >= s.t for s in self.splits)

    def boxes(self, names, t: float) -> np.ndarray:
        """(n, 6) world AABBs of ``names`` at time t (of the turned boxes)."""
        out = np.empty((len(names), 6))
        for i, name in enumerate(names):
            R, c = self.pose(name, t)
            h = np.abs(R) @ (0.5 * np.asarray(self.sizes[name], dtype=float))
            out[i] = np.concatenate([c - h, c + h])
        return out
