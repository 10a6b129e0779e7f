"""The robots' demonstrations: one hand path per motion, from which a DMP is learned.

The paper recorded its five robot actions and the two supportive motions (approach and
leave an object) by kinesthetic guidance and encoded each as a DMP. Here a demonstration
is the path a person would guide the hand (the grasp frame, world metres) along: rest-to-
rest minimum-jerk moves (overlapping ones blend into one arc, as in the block world's
human scripts, esec_drake.block_world.choreography) separated by holds. Each demonstration starts at the
origin; a DMP learned from it is replayed from the hand's actual start to a goal taken
from the perceived objects (esec_drake.robot.action_plans).

``Demonstration.pieces`` records the rest intervals: the replayed path is cut there and
every piece is timed on its own (a path that stops and turns back, like the shake's
strokes, cannot be timed as one spline), the holds keep their demonstrated length.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from esec_drake.block_world.choreography import Submovement, SubmovementPath
from esec_drake.robot import dmp_core

SAMPLE_RATE = 100.0  # Hz, of the recorded demonstrations
REST_FRACTION = 0.05  # of a demonstration's length, appended as a rest before fitting


@dataclass(frozen=True)
class Move:
    """Submovements that together take the hand from rest to rest: each is
    ``(delta_xyz, start, seconds)`` relative to the move's beginning."""

    parts: tuple[tuple[tuple[float, float, float], float, float], ...]

    @property
    def seconds(self) -> float:
        return max(start + seconds for _, start, seconds in self.parts)


@dataclass(frozen=True)
class Hold:
    seconds: float


@dataclass(frozen=True)
class Demonstration:
    """A recorded hand path: ``times`` (s), ``positions`` (N x 3, m, starting at the
    origin) and ``pieces``: ``("move" | "hold", t0, t1)`` in order, covering the path."""

    name: str
    times: np.ndarray
    positions: np.ndarray
    pieces: tuple[tuple[str, float, float], ...]

    @property
    def duration(self) -> float:
        return float(self.times[-1])

    @property
    def goal(self) -> np.ndarray:
        return self.positions[-1]


def record(name: str, phases) -> Demonstration:
    """Sample ``phases`` (Moves and Holds) into a Demonstration."""
    moves, pieces, t = [], [], 0.0
    for phase in phases:
        if isinstance(phase, Hold):
            pieces.append(("hold", t, t + phase.seconds))
            t += phase.seconds
            continue
        for delta, start, seconds in phase.parts:
            moves.append(Submovement(t + start, t + start + seconds, tuple(delta)))
        pieces.append(("move", t, t + phase.seconds))
        t += phase.seconds
    path = SubmovementPath((0.0, 0.0, 0.0), tuple(moves))
    times = np.linspace(0.0, t, int(round(t * SAMPLE_RATE)) + 1)
    positions = np.array([path.at(s) for s in times])
    return Demonstration(name, times, positions, tuple(pieces))


def _arc(delta_xy, lift: float, lower: float, seconds=(1.2, 1.6, 1.4),
         travel_from: float = 0.5) -> Move:
    """Up by ``lift``, across by ``delta_xy`` (from ``travel_from`` of the rise on) and
    down by ``lower`` in one blended arc (a person carrying something over an obstacle
    does not stop at the top)."""
    rise, travel, fall = seconds
    t_travel = travel_from * rise
    return Move((((0.0, 0.0, lift), 0.0, rise),
                 ((*delta_xy, 0.0), t_travel, travel),
                 ((0.0, 0.0, -lower), t_travel + travel - 0.5 * fall, fall)))


PRE_GRASP_HEIGHT = 0.08   # m, the hand comes down onto an object vertically over this
BOX_HEIGHT = 0.065        # m, of the cell's bottomless boxes (models/robot_cell/box.sdf)
CLEARANCE = 0.015         # m, a carried object passes this far over what it clears

# The demonstrations (recorded once; their goals are only examples: the DMP generalises).
# A carried object stays low, as a person's does: the hand's lowest point (its fingertips,
# 1 cm under the grasp) keeps within the ESEC's near distance (0.10 m) of the table.
DEMONSTRATIONS = {
    # approach: from up and away to above the object, then straight down onto it
    "approach": (Move((((0.30, 0.0, -0.22), 0.0, 2.4), ((0.0, 0.0, -PRE_GRASP_HEIGHT), 1.9, 1.4))),),
    # leave: straight up off the object, then back and up, away from it
    "leave": (Move((((0.0, 0.0, PRE_GRASP_HEIGHT), 0.0, 1.4), ((-0.30, 0.0, 0.22), 0.9, 2.4))),),
    # take down: just off the box it rests on (straight up first, so it is seen apart
    # from the box as soon as it is seen moving), across and down onto the table
    "take_down": (_arc((-0.15, 0.0), CLEARANCE, CLEARANCE + BOX_HEIGHT, travel_from=0.8),),
    # put on top: up over the box and down onto its top in one arc, as a person puts
    # something down (no level stretch, no stop in the air)
    "put_on_top": (Move((((0.0, 0.0, BOX_HEIGHT + 0.02), 0.0, 1.2), ((0.18, 0.0, 0.0), 0.0, 1.6),
                         ((0.0, 0.0, -0.02), 1.0, 0.7))),),
    # hide: the box's rim rises over the block and travels over it; the box is lowered
    # over the block slowly and carefully, the lowering starting before the lift and
    # the travel end (one blended arc, no stop in the air, as the block world's human
    # hide). Geometry: the rim clears the block by about 5 mm, and the box is over the
    # block, lower than the 2 cm that counts as enclosing touch, for about a second
    # before the camera loses the block under its rim (the touch must outlast the
    # chain's 0.2 s flicker time to be an event before the block reads A).
    "hide": (Move((((0.0, 0.0, 0.05 + CLEARANCE), 0.0, 1.0), ((0.22, 0.0, 0.0), 0.0, 1.2),
                   ((0.0, 0.0, -(0.05 + CLEARANCE)), 0.5, 2.8))),),
    # push: slide the object along the table
    "push": (Move((((0.12, 0.0, 0.0), 0.0, 2.5),)),),
    # shake: lift, one deliberate shake (down and back up, each half timed on its own:
    # a path that stops and turns back is not one spline), put it back
    "shake": (Move((((0.0, 0.0, 0.06), 0.0, 1.3),)), Hold(0.4),
              Move((((0.0, 0.0, -0.045), 0.0, 1.3),)), Hold(0.3),
              Move((((0.0, 0.0, 0.045), 0.0, 1.3),)), Hold(0.3),
              Move((((0.0, 0.0, -0.06), 0.0, 1.3),))),
}
MOTIONS = tuple(DEMONSTRATIONS)


@lru_cache(maxsize=None)
def demonstration(name: str) -> Demonstration:
    if name not in DEMONSTRATIONS:
        raise ValueError(f"no demonstration {name!r}; valid: {', '.join(MOTIONS)}")
    return record(name, DEMONSTRATIONS[name])


@lru_cache(maxsize=None)
def learned_dmp(name: str):
    """The DMP learned (locally weighted regression) from the named demonstration."""
    demo = demonstration(name)
    # a short rest at the goal leaves no forcing at tau (else the hand drifts off the
    # goal and back afterwards: 1.5 cm for the shake)
    return dmp_core.fit(demo.times, demo.positions, rest=REST_FRACTION * demo.duration)
