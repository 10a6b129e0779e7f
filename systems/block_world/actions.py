"""The block-world actions as scripted human-like demonstrations (docs/design.md section "Block world").

Each action is a function ``(variant) -> BlockWorldAction``: the objects (names, kinds,
sizes, colours) and a ``Choreography`` of where they are at any time. Variant 0 is the
nominal demonstration; other variants are seeded perturbations of positions, approach
and speed that keep the action's event structure.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from esec_drake.block_world.choreography import (
    Choreography,
    Grasp,
    Split,
    Submovement,
    SubmovementPath,
)
from esec_drake.perception.observations import GROUND, HAND, OBJECT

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


# --- the other nine actions, built phase by phase ------------------------------------

PURPLE, ORANGE, GREY, BROWN = (0.55, 0.3, 0.75, 1), (0.95, 0.55, 0.15, 1), (0.55, 0.55, 0.6, 1), (0.6, 0.4, 0.25, 1)
APPROACH_FROM = np.array([-0.30, -0.10, 0.34])  # where the hand comes from, off view
LEAVE = np.array([-0.40, 0.0, 0.24])           # and where it goes, diagonally up and away
LEAVE_SECONDS = 3.0


class HandScript:
    """The hand's motion written phase by phase: a time cursor, submovements, grasps.

    Seconds are nominal; a variant's ``speed`` divides them. ``move`` starts at the
    cursor (or ``start`` seconds, nominal, before it: overlapping submovements blend into
    one motion) and moves the cursor to its end; ``hold`` waits, grasping or releasing an
    object halfway through (the fingers close / open).
    """

    def __init__(self, start, speed: float):
        self.start = np.asarray(start, dtype=float)
        self.pos = self.start.copy()
        self.speed = speed
        self.t = 0.0
        self.moves, self.turns, self.grasps = [], [], []
        self._held = None

    def move(self, delta, seconds: float, overlap: float = 0.0):
        t0 = max(0.0, self.t - overlap / self.speed)
        t1 = t0 + seconds / self.speed
        self.moves.append(Submovement(t0, t1, tuple(float(d) for d in delta)))
        self.pos = self.pos + np.asarray(delta, dtype=float)
        self.t = max(self.t, t1)
        return t0, t1

    def move_to(self, target, seconds: float, overlap: float = 0.0):
        return self.move(np.asarray(target, dtype=float) - self.pos, seconds, overlap)

    def turn(self, rotation_vector, seconds: float, overlap: float = 0.0):
        """Turn the hand (and what it holds) about its centre while the cursor runs."""
        t0 = max(0.0, self.t - overlap / self.speed)
        t1 = t0 + seconds / self.speed
        self.turns.append(Submovement(t0, t1, tuple(float(r) for r in rotation_vector)))
        self.t = max(self.t, t1)

    def hold(self, seconds: float, grasp: str | None = None, release: str | None = None):
        mid = self.t + 0.5 * seconds / self.speed
        if grasp:
            self._held = (grasp, mid)
        if release:
            obj, t_grasp = self._held
            self.grasps.append(Grasp(obj, t_grasp, mid))
            self._held = None
        self.t += seconds / self.speed

    def choreography(self, objects, rest: dict, splits=()) -> Choreography:
        paths = {"hand": SubmovementPath(tuple(self.start), tuple(self.moves))}
        turns = {"hand": SubmovementPath((0.0, 0.0, 0.0), tuple(self.turns))} if self.turns else {}
        rest = {"table": (0.0, 0.0, -0.5 * TABLE_SIZE[2]), **rest}
        return Choreography({o.name: o.size for o in objects}, rest, paths, tuple(self.grasps),
                            "hand", self.t + 0.5 / self.speed, turns, tuple(splits))


class Variation:
    """A variant's seeded perturbations (variant 0 is the nominal demonstration)."""

    def __init__(self, action: str, variant: int):
        self.rng = np.random.default_rng([sum(map(ord, action)), variant])
        self.variant = variant
        self.nominal = variant == 0
        self.speed = 1.0 + self.jitter(0.12)
        self.side = 1.0 if self.nominal or self.rng.random() < 0.5 else -1.0   # approach side

    def jitter(self, size: float) -> float:
        return 0.0 if self.nominal else float(self.rng.uniform(-size, size))

    def scale(self, size, spread: float = 0.08):
        """Horizontal extents scaled by up to +-spread (heights are kept: grips rely on them)."""
        return (size[0] * (1 + self.jitter(spread)), size[1] * (1 + self.jitter(spread)), size[2])

    def distractors(self, keep_out_y: float = 0.12):
        """0-3 blocks (1 in the nominal variant) in the back strip of the table, never touched."""
        count = 1 if self.nominal else int(self.rng.integers(0, 4))
        out = []
        for k in range(count):
            size = (0.04 + self.jitter(0.01), 0.04 + self.jitter(0.01), 0.05 + self.jitter(0.015))
            centre = (-0.22 + 0.15 * k + self.jitter(0.02), keep_out_y + 0.07 + self.jitter(0.01), 0.5 * size[2])
            out.append((SceneObject(f"distractor_{k + 1}", OBJECT, size, BLUE), centre))
        return out


def _mirrored(chor: Choreography, side: float) -> Choreography:
    """The same demonstration mirrored left-right (x -> -x) when the hand comes from the right."""
    if side > 0:
        return chor
    flip = np.array([-1.0, 1.0, 1.0])
    axial = np.array([1.0, -1.0, -1.0])   # a rotation vector is axial: v -> -M v
    move = lambda p, f: SubmovementPath(tuple(np.asarray(p.start) * f),
                                        tuple(Submovement(m.t0, m.t1, tuple(np.asarray(m.delta) * f))
                                              for m in p.moves))
    return Choreography(chor.sizes, {k: tuple(np.asarray(v) * flip) for k, v in chor.rest.items()},
                        {k: move(p, flip) for k, p in chor.paths.items()}, chor.grasps, chor.hand,
                        chor.end, {k: move(p, axial) for k, p in chor.turns.items()}, chor.splits)


def _side_grasp(obj_centre, obj_size, hand_bottom: float):
    """Hand centre beside the -x face of an object, its bottom ``hand_bottom`` above the
    table, its front face flush with the object's: the front camera then sees the two
    faces meet (a hand set back or ahead by a centimetre looks apart in the point cloud)."""
    hx, hy, hz = (0.5 * s for s in HAND_SIZE)
    return np.array([obj_centre[0] - 0.5 * obj_size[0] - hx,
                     obj_centre[1] - 0.5 * obj_size[1] + hy, hand_bottom + hz])


def _action(name, v: Variation, script: HandScript, objects, rest, splits=()) -> BlockWorldAction:
    extra = v.distractors()
    objects = tuple(objects) + tuple(o for o, _ in extra)
    rest = {**rest, **{o.name: c for o, c in extra}}
    chor = _mirrored(script.choreography(objects, rest, splits), v.side)
    return BlockWorldAction(name, v.variant, objects, chor)


def _carry(script: HandScript, delta_xy, lift: float, lower: float, seconds=(1.3, 1.5, 1.6)):
    """Lift by ``lift``, travel ``delta_xy`` and come down by ``lower`` in one arc."""
    rise, travel, fall = seconds
    t0, _ = script.move((0.0, 0.0, lift), rise)
    script.t = t0
    script.move((*delta_xy, 0.0), travel)
    script.move((0.0, 0.0, -lower), fall, overlap=0.6)


def _reach_and_grip(v: "Variation", obj: str, obj_centre, obj_size, hand_bottom: float,
                    hold: float = 1.2) -> HandScript:
    """The start of every action: come in from off view to the object's side and grip it."""
    grasp = _side_grasp(obj_centre, obj_size, hand_bottom)
    script = HandScript(grasp + APPROACH_FROM, v.speed)
    script.move_to(grasp, 3.0)
    script.hold(hold, grasp=obj)
    return script


def _withdraw_and_leave(script: HandScript):
    """Let go sideways first (so the release is seen on its own), then leave."""
    script.move((-0.05, 0.0, 0.03), 1.2)
    script.move(LEAVE, LEAVE_SECONDS, overlap=0.6)


def _hand(): return SceneObject("hand", HAND, HAND_SIZE, RED)
def _table(): return SceneObject("table", GROUND, TABLE_SIZE)


def take_down(variant: int = 0) -> BlockWorldAction:
    """Take down: a block resting on a larger one is lifted off and set on the table."""
    v = Variation("take_down", variant)
    base_size = v.scale((0.07, 0.07, 0.04))
    top_size = v.scale((0.04, 0.04, 0.04))
    base = np.array([0.02 + v.jitter(0.03), v.jitter(0.02), 0.5 * base_size[2]])
    top = base + np.array([0.0, 0.0, 0.5 * (base_size[2] + top_size[2])])
    s = _reach_and_grip(v, "top", top, top_size, base_size[2] + 0.015)
    _carry(s, (-0.14 + v.jitter(0.02), 0.0), 0.03, 0.03 + base_size[2])
    s.hold(1.2, release="top")
    _withdraw_and_leave(s)
    objects = (_hand(), _table(), SceneObject("top", OBJECT, top_size, YELLOW),
               SceneObject("base", OBJECT, base_size, ORANGE))
    return _action("take_down", v, s, objects, {"top": top, "base": base})


def put_on_top(variant: int = 0) -> BlockWorldAction:
    """Put on top: a block on the table is lifted and set on top of a larger one."""
    v = Variation("put_on_top", variant)
    block_size = v.scale((0.04, 0.04, 0.04))
    base_size = v.scale((0.07, 0.07, 0.04))
    block = np.array([-0.10 + v.jitter(0.02), v.jitter(0.02), 0.5 * block_size[2]])
    base = np.array([0.08 + v.jitter(0.02), block[1] + v.jitter(0.005), 0.5 * base_size[2]])
    s = _reach_and_grip(v, "block", block, block_size, 0.015)
    lift = base_size[2] + 0.025
    _carry(s, (base[0] - block[0], base[1] - block[1]), lift, lift - base_size[2])
    s.hold(1.2, release="block")
    _withdraw_and_leave(s)
    objects = (_hand(), _table(), SceneObject("block", OBJECT, block_size, YELLOW),
               SceneObject("base", OBJECT, base_size, ORANGE))
    return _action("put_on_top", v, s, objects, {"block": block, "base": base})


def shake(variant: int = 0) -> BlockWorldAction:
    """Shake: a block is lifted, shaken up and down in the air and put back."""
    v = Variation("shake", variant)
    size = v.scale((0.045, 0.045, 0.045))
    block = np.array([0.0 + v.jitter(0.03), v.jitter(0.02), 0.5 * size[2]])
    s = _reach_and_grip(v, "block", block, size, 0.015)
    s.move((0.0, 0.0, 0.06), 1.3)
    amplitude = 0.04 + v.jitter(0.004)
    # one slow, deliberate shake: each stroke outlasts the chain's 0.5 s (with the DSR
    # window's 1/3 s), so the ESEC sees it move down and up
    s.hold(0.8)                                  # brief pauses keep the strokes apart
    s.move((0.0, 0.0, -amplitude), 1.5)
    s.hold(0.4)
    s.move((0.0, 0.0, amplitude), 1.5)
    s.hold(0.4)
    s.move((0.0, 0.0, -0.06), 1.4)
    s.hold(1.2, release="block")
    _withdraw_and_leave(s)
    objects = (_hand(), _table(), SceneObject("block", OBJECT, size, PURPLE))
    return _action("shake", v, s, objects, {"block": block})


def lay(variant: int = 0) -> BlockWorldAction:
    """Lay: a tall standing block is lifted, turned a quarter turn and laid down."""
    v = Variation("lay", variant)
    size = v.scale((0.04, 0.04, 0.10))
    block = np.array([-0.04 + v.jitter(0.03), v.jitter(0.02), 0.5 * size[2]])
    s = _reach_and_grip(v, "block", block, size, 0.05)
    # Lift it clear first and hold it up a moment: turning about the hand, which holds
    # it by its side, its far bottom corner swings some 2.5 cm below where it started
    # before the block lies, and the block in the air is an event of its own, outlasting
    # the chain's 0.5 s, also for a camera whose motion cells flicker.
    s.move((0.0, 0.0, 0.045), 1.2)
    s.hold(0.5)
    # turn about y: the block swings under the hand, its top away from the hand; from
    # midway through the turn the hand lowers it so that it lands lying, its centre half
    # its width up. The hand-to-block offset (dx, 0, dz) turns into (dz, 0, -dx): the
    # hand ends dx above the lying block's centre.
    t_turn = s.t
    s.turn((0.0, 0.5 * np.pi, 0.0), 2.2)
    s.t = t_turn + 0.9 / s.speed
    dx = block[0] - s.pos[0]
    lying_centre_z = 0.5 * size[0]
    s.move((0.0, 0.0, lying_centre_z + dx - s.pos[2]), 1.6)
    s.hold(1.2, release="block")
    _withdraw_and_leave(s)
    objects = (_hand(), _table(), SceneObject("block", OBJECT, size, GREEN))
    return _action("lay", v, s, objects, {"block": block})


def push(variant: int = 0) -> BlockWorldAction:
    """Push: the hand touches a block from the side and slides it along the table."""
    v = Variation("push", variant)
    size = v.scale((0.05, 0.05, 0.05))
    block = np.array([-0.06 + v.jitter(0.03), v.jitter(0.02), 0.5 * size[2]])
    s = _reach_and_grip(v, "block", block, size, 0.015, hold=1.0)
    s.move((0.13 + v.jitter(0.02), v.jitter(0.01), 0.0), 2.5)
    s.hold(1.0, release="block")
    _withdraw_and_leave(s)
    objects = (_hand(), _table(), SceneObject("block", OBJECT, size, ORANGE))
    return _action("push", v, s, objects, {"block": block})


def uncover(variant: int = 0) -> BlockWorldAction:
    """Uncover: a cover resting over a block is lifted off and set down beside it."""
    v = Variation("uncover", variant)
    block = np.array([0.08 + v.jitter(0.02), v.jitter(0.02), 0.5 * BLOCK_SIZE[2]])
    cover = np.array([block[0], block[1], 0.5 * COVER_SIZE[2]])
    s = _reach_and_grip(v, "cover", cover, COVER_SIZE, 0.02)
    # straight up first, steadily and slowly through the first 6 cm, where the cover is
    # still seen over the block (touching it)
    s.move((0.0, 0.0, 0.07), 3.0)
    s.move((-0.17 + v.jitter(0.02), 0.0, 0.0), 1.6, overlap=0.2)
    s.move((0.0, 0.0, -0.07), 1.8, overlap=0.3)
    s.hold(1.2, release="cover")
    _withdraw_and_leave(s)
    objects = (_hand(), _table(), SceneObject("cover", OBJECT, COVER_SIZE, GREEN, COVER),
               SceneObject("block", OBJECT, BLOCK_SIZE, YELLOW))
    return _action("uncover", v, s, objects, {"cover": cover, "block": block})


KNIFE_SIZE = (0.015, 0.10, 0.03)
BREAD_SIZE = (0.06, 0.05, 0.04)


def _knife_and_bread(v: Variation):
    knife = np.array([-0.12 + v.jitter(0.02), v.jitter(0.02), 0.5 * KNIFE_SIZE[2]])
    bread = np.array([0.06 + v.jitter(0.02), knife[1] + v.jitter(0.005), 0.5 * BREAD_SIZE[2]])
    # the pieces part by less than the blade is thick, so the knife rests on both inner
    # edges (on top of them, To) rather than exactly in the gap, where a camera's noisy
    # boxes would flip it between "on" and "beside"
    gap = KNIFE_SIZE[0] - 0.006
    half = (0.5 * (BREAD_SIZE[0] - gap), BREAD_SIZE[1], BREAD_SIZE[2])
    pieces = {"piece_1": bread + np.array([-0.5 * (half[0] + gap), 0, 0]),
              "piece_2": bread + np.array([0.5 * (half[0] + gap), 0, 0])}
    objects = (SceneObject("knife", OBJECT, KNIFE_SIZE, GREY),
               SceneObject("bread", OBJECT, BREAD_SIZE, BROWN),
               SceneObject("piece_1", OBJECT, half, BROWN), SceneObject("piece_2", OBJECT, half, BROWN))
    return knife, bread, pieces, objects


def _cut_or_chop(name: str, variant: int) -> BlockWorldAction:
    """Shared by cut and chop: take the knife, split the bread, put the knife down."""
    v = Variation(name, variant)
    knife, bread, pieces, objects = _knife_and_bread(v)
    s = _reach_and_grip(v, "knife", knife, KNIFE_SIZE, 0.015)
    on_bread = BREAD_SIZE[2]                       # knife bottom on the bread's top
    if name == "cut":
        # hold the knife over the bread, set the blade on it, then saw: the knife coming
        # to rest, the blade on the bread and the sawing are events of their own, each
        # outlasting the chain's 0.5 s, however the touch and the strokes are perceived
        _carry(s, (bread[0] - knife[0], bread[1] - knife[1]), on_bread + 0.02, 0.0)
        s.move((0.0, 0.0, -0.02), 0.4)
        s.hold(0.5)
        s.move((0.0, 0.04, 0.0), 1.3)              # saw back and forth along the blade,
        s.move((0.0, -0.04, 0.0), 1.3)             # each stroke long enough to be seen
        t_split = s.t
        s.hold(1.3)
    else:
        _carry(s, (bread[0] - knife[0], bread[1] - knife[1]), on_bread + 0.035, 0.0)
        t0, t1 = s.move((0.0, 0.0, -0.035), 0.3)    # one fast stroke down; the block
        t_split = t1 + 0.2 / s.speed                # gives way a moment after the blow
        s.hold(1.3)
    # lift the knife off the pieces, move it aside and lay it down (a travel long enough
    # for the knife in the air to outlast the chain's 0.5 s once it is off the pieces)
    _carry(s, (-0.10, 0.08), 0.03, 0.03 + on_bread, seconds=(1.0, 2.0, 1.5))
    s.hold(1.2, release="knife")
    _withdraw_and_leave(s)
    rest = {"knife": knife, "bread": bread, **pieces}
    return _action(name, v, s, (_hand(), _table()) + objects, rest,
                   splits=(Split("bread", t_split, tuple(pieces)),))


def cut(variant: int = 0) -> BlockWorldAction:
    """Cut: a thin knife block saws back and forth on a block until it splits in two."""
    return _cut_or_chop("cut", variant)


def chop(variant: int = 0) -> BlockWorldAction:
    """Chop: the knife comes down on the block in one stroke and splits it."""
    return _cut_or_chop("chop", variant)


STIR_RADIUS = 0.022


def stir(variant: int = 0) -> BlockWorldAction:
    """Stir: a stick is put into an open container, circled inside it and taken out."""
    v = Variation("stir", variant)
    stick_size = (0.015, 0.015, 0.12)
    bowl_size = v.scale((0.09, 0.09, 0.035))
    stick = np.array([-0.12 + v.jitter(0.02), v.jitter(0.02), 0.5 * stick_size[2]])
    bowl = np.array([0.06 + v.jitter(0.02), stick[1] + v.jitter(0.005), 0.5 * bowl_size[2]])
    s = _reach_and_grip(v, "stick", stick, stick_size, 0.038)
    inside = 0.012                                  # stick bottom above the table, in the bowl
    lift = bowl_size[2] + 0.015
    _carry(s, (bowl[0] + STIR_RADIUS - stick[0], bowl[1] - stick[1]), lift, lift - inside)
    s.hold(0.4)                                     # in the bowl, a moment before stirring
    for a0 in np.arange(4) * 0.5 * np.pi:           # one slow circle about the bowl's
        a1 = a0 + 0.5 * np.pi                       # centre, a quarter at a time
        s.move(STIR_RADIUS * np.array([np.cos(a1) - np.cos(a0), np.sin(a1) - np.sin(a0), 0.0]), 1.0)
    _carry(s, (-0.10, -0.02), lift - inside + 0.01, lift + 0.01, seconds=(1.2, 1.5, 1.5))
    s.hold(1.2, release="stick")
    _withdraw_and_leave(s)
    objects = (_hand(), _table(), SceneObject("stick", OBJECT, stick_size, GREY),
               SceneObject("bowl", OBJECT, bowl_size, ORANGE, CONTAINER))
    return _action("stir", v, s, objects, {"stick": stick, "bowl": bowl})


ACTIONS = {"hide": hide, "cut": cut, "chop": chop, "take_down": take_down,
           "put_on_top": put_on_top, "shake": shake, "lay": lay, "push": push,
           "uncover": uncover, "stir": stir}
