"""The block-world actions as scripted human-like demonstrations (DESIGN section 7).

Each action is a function ``(variant) -> BlockWorldAction``: the objects (names, kinds,
sizes, colours) and a ``Choreography`` of where they are at any time. Variant 0 is the
nominal demonstration; other variants are seeded perturbations of positions, approach
and speed that keep the action's event structure.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from systems.choreography import Choreography, Grasp, Submovement, SubmovementPath
from systems.port_types import GROUND, HAND, OBJECT

TABLE_SIZE = (0.60, 0.50, 0.04)  # the table top is the plane z = 0


BOX, COVER, CONTAINER = "box", "cover", "container"   # solid, open-bottom, open-top
WALL = 0.006  # m, wall thickness of covers and containers


@dataclass(frozen=True)
class SceneObject:
    """One block of the block world: ``name`` is also its model and body name;
    ``size`` is its outer box extent in metres; ``shape`` is a solid box, an open-bottom
    cover or an open-top container (walls ``WALL`` thick); ``colour`` is RGBA. The table
    (kind ground) comes from models/block_world/table.sdf."""

    name: str
    kind: str
    size: tuple[float, float, float]
    colour: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)
    shape: str = BOX


@dataclass(frozen=True)
class BlockWorldAction:
    """A scripted demonstration: objects and their motion; ``duration`` in seconds."""

    action: str
    variant: int
    objects: tuple[SceneObject, ...]
    choreography: Choreography

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.objects)

    @property
    def kinds(self) -> tuple[str, ...]:
        return tuple(o.kind for o in self.objects)

    @property
    def duration(self) -> float:
        return self.choreography.end


RED, GREEN, YELLOW, BLUE = (0.85, 0.1, 0.1, 1), (0.2, 0.7, 0.3, 1), (0.95, 0.8, 0.1, 1), (0.2, 0.35, 0.85, 1)
HAND_SIZE = (0.05, 0.05, 0.05)
COVER_SIZE = (0.07, 0.07, 0.10)   # open-bottom: walls 6 mm, inner 58 mm
BLOCK_SIZE = (0.04, 0.04, 0.04)
DISTRACTOR_SIZE = (0.04, 0.04, 0.06)
GRIP_HEIGHT = 0.035     # m, hand bottom above the table while it holds the cover
LIFT_CLEARANCE = 0.018  # m, the rim passes this far over the block's top
LANDING_DROP = 0.008    # m, the last part of the lowering, done slowly
LEAVE_RUN, LEAVE_RISE = 0.40, 0.24


@dataclass(frozen=True)
class HideTiming:
    """Seconds of each phase of the nominal hide (variants scale them by a speed)."""

    approach: float = 3.0    # from out of view to the cover's side
    hold: float = 1.2        # fingers close
    lift: float = 1.4        # the rim rises over the block's top ...
    transfer: float = 1.5    # ... while the cover travels over the block
    apex_overlap: float = 0.3  # the lowering starts before the lift ends: no stop at the top
    lower: float = 1.75      # the cover comes down over the block ...
    land: float = 1.2        # ... and slows to rest on the table
    land_overlap: float = 0.45  # the landing starts before the lowering ends
    release: float = 1.2
    leave: float = 4.0


def hide(variant: int = 0, timing: HideTiming = HideTiming()) -> BlockWorldAction:
    """Hide: the hand grips the cover low on its side, arcs it over the small block and
    lowers it until it rests on the table; the block disappears under it (A).

    The grip is low so that the hand stays within the near distance (10 cm) of the table
    while it carries the cover, as in Figure 1 (H,G is Ab throughout C1-C5); it is high
    enough that the hand is above, not beside, the block once the cover is over it.
    """
    rng = np.random.default_rng([17, variant])
    jitter = (lambda s: rng.uniform(-s, s)) if variant else (lambda s: 0.0)
    speed = 1.0 + jitter(0.12)
    T = lambda seconds: seconds / speed

    hx, hy, hz = (0.5 * s for s in HAND_SIZE)
    cover = np.array([-0.08 + jitter(0.02), jitter(0.02), 0.5 * COVER_SIZE[2]])
    block = np.array([0.10 + jitter(0.02), jitter(0.02), 0.5 * BLOCK_SIZE[2]])
    distractor = np.array([-0.20 + jitter(0.02), 0.16 + jitter(0.02), 0.5 * DISTRACTOR_SIZE[2]])

    grip = np.array([-(0.5 * COVER_SIZE[0] + hx), -0.01, GRIP_HEIGHT + hz - 0.5 * COVER_SIZE[2]])
    grasp = cover + grip                                   # hand centre on the cover's -x side
    start = grasp + np.array([-0.30, -0.10, 0.34])         # off to the left, high up
    over = block[:2] + grip[:2]                            # hand xy with the cover on the block
    lift = BLOCK_SIZE[2] + LIFT_CLEARANCE

    t_touch = T(timing.approach)
    t_lift = t_touch + T(timing.hold)
    t_lower = t_lift + T(timing.lift) - T(timing.apex_overlap)
    t_land = t_lower + T(timing.lower) - T(timing.land_overlap)
    t_down = t_land + T(timing.land)
    t_release = t_down + T(timing.release)
    t_gone = t_release + T(timing.leave)
    landing = LANDING_DROP

    hand = SubmovementPath(tuple(start), (
        Submovement(0.0, t_touch, tuple(grasp - start)),
        Submovement(t_lift, t_lift + T(timing.lift), (0.0, 0.0, lift)),
        Submovement(t_lift, t_lift + T(timing.transfer), (*(over - grasp[:2]), 0.0)),
        Submovement(t_lower, t_lower + T(timing.lower), (0.0, 0.0, -(lift - landing))),
        Submovement(t_land, t_down, (0.0, 0.0, -landing)),
        Submovement(t_release, t_gone, (-LEAVE_RUN, 0.0, LEAVE_RISE)),
    ))
    objects = (
        SceneObject("hand", HAND, HAND_SIZE, RED),
        SceneObject("table", GROUND, TABLE_SIZE),
        SceneObject("cover", OBJECT, COVER_SIZE, GREEN, COVER),
        SceneObject("block", OBJECT, BLOCK_SIZE, YELLOW),
        SceneObject("distractor", OBJECT, DISTRACTOR_SIZE, BLUE),
    )
    chor = Choreography(
        sizes={o.name: o.size for o in objects},
        rest={"table": (0.0, 0.0, -0.5 * TABLE_SIZE[2]), "cover": cover, "block": block,
              "distractor": distractor},
        paths={"hand": hand},
        grasps=(Grasp("cover", t_touch + 0.5 * T(timing.hold), t_down + 0.5 * T(timing.release)),),
        hand="hand",
        end=t_gone + T(0.5),
    )
    return BlockWorldAction("hide", variant, objects, chor)


ACTIONS = {"hide": hide}
