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
    min_jerk,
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
REACH_SECONDS = 3.0                             # nominal, from APPROACH_FROM
LEAVE = np.array([-0.40, 0.0, 0.24])            # and where it goes, diagonally up and away
LEAVE_SECONDS = 3.5                             # nominal
GRASP_PAUSE = 1.0    # s, nominal: the hand at rest on the object while the fingers close
RELEASE_PAUSE = 1.0  # s, nominal: ... and while they open
PHASE_PAUSE = 0.4    # s, nominal: a stop between two phases (the blade on the bread, then sawing)


class HandScript:
    """The hand's motion written phase by phase: a time cursor, submovements, grasps.

    ``move`` seconds are nominal, divided by the current phase's speed (``phase``); a
    move starts at the cursor (or ``overlap`` nominal seconds before it: overlapping
    submovements blend into one motion, or ``at`` a given time) and moves the cursor to
    its end; ``hold`` waits (seconds, not scaled), grasping or releasing an object
    halfway through (the fingers close / open).
    """

    def __init__(self, start, v: "Variation"):
        self.start = np.asarray(start, dtype=float)
        self.pos = self.start.copy()
        self.v = v
        self.speed = 1.0
        self.t = 0.0
        self.moves, self.turns, self.grasps = [], [], []
        self._held = None

    def phase(self, label: str) -> float:
        """Start phase ``label``: its speed is the variant's (returned)."""
        self.speed = self.v.phase_speed(label)
        return self.speed

    def _span(self, seconds, overlap, at):
        t0 = at if at is not None else max(0.0, self.t - overlap / self.speed)
        return t0, t0 + seconds / self.speed

    def move(self, delta, seconds: float, overlap: float = 0.0, at: float | None = None):
        t0, t1 = self._span(seconds, overlap, at)
        self.moves.append(Submovement(t0, t1, tuple(float(d) for d in delta)))
        self.pos = self.pos + np.asarray(delta, dtype=float)
        self.t = max(self.t, t1)
        return t0, t1

    def move_to(self, target, seconds: float, overlap: float = 0.0, at: float | None = None):
        return self.move(np.asarray(target, dtype=float) - self.pos, seconds, overlap, at)

    def turn(self, rotation_vector, seconds: float, overlap: float = 0.0, at: float | None = None):
        """Turn the hand (and what it holds) about its centre while the cursor runs."""
        t0, t1 = self._span(seconds, overlap, at)
        self.turns.append(Submovement(t0, t1, tuple(float(r) for r in rotation_vector)))
        self.t = max(self.t, t1)
        return t0, t1

    def hold(self, label: str, nominal: float, grasp: str | None = None,
             release: str | None = None) -> float:
        """A pause of the variant's (``nominal`` seconds in the nominal demonstration)."""
        seconds = self.v.pause(label, nominal)
        mid = self.t + 0.5 * seconds
        if grasp:
            self._held = (grasp, mid)
        if release:
            obj, t_grasp = self._held
            self.grasps.append(Grasp(obj, t_grasp, mid))
            self._held = None
        self.t += seconds
        return seconds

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

    # the style of the performance: the nominal one for every variant, at its speed
    def phase_speed(self, label: str) -> float:
        return self.speed

    def pause(self, label: str, nominal: float) -> float:
        return nominal / self.speed

    def uniform(self, lo: float, hi: float, nominal: float) -> float:
        return nominal

    def choice(self, options, nominal):
        return nominal

    def strokes(self, nominal: int) -> int:
        return nominal

    def approach(self) -> np.ndarray:
        return APPROACH_FROM.copy()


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


SIDE, TOP = "side", "top"   # how the hand grips: beside the object's -x face, or on its top


def _side_grasp(obj_centre, obj_size, hand_bottom: float):
    """Hand centre beside the -x face of an object, its bottom ``hand_bottom`` above the
    table, its front face flush with the object's: the front camera then sees the two
    faces meet (a hand set back or ahead by a centimetre looks apart in the point cloud)."""
    hx, hy, hz = (0.5 * s for s in HAND_SIZE)
    return np.array([obj_centre[0] - 0.5 * obj_size[0] - hx,
                     obj_centre[1] - 0.5 * obj_size[1] + hy, hand_bottom + hz])


def _top_grasp(obj_centre, obj_size):
    """Hand centre on the object's top, centred left-right, its front face flush with the
    object's (as the side grip's)."""
    hx, hy, hz = (0.5 * s for s in HAND_SIZE)
    return np.array([obj_centre[0], obj_centre[1] - 0.5 * obj_size[1] + hy,
                     obj_centre[2] + 0.5 * obj_size[2] + hz])


def _action(name, v: Variation, script: HandScript, objects, rest, splits=()) -> BlockWorldAction:
    extra = v.distractors()
    objects = tuple(objects) + tuple(o for o, _ in extra)
    rest = {**rest, **{o.name: c for o, c in extra}}
    chor = _mirrored(script.choreography(objects, rest, splits), v.side)
    return BlockWorldAction(name, v.variant, objects, chor)


def _carry(script: HandScript, delta_xy, lift: float, lower: float, seconds=(1.3, 1.5, 1.6),
           overlap: float = 0.6):
    """Lift by ``lift``, travel ``delta_xy`` and come down by ``lower`` in one arc: the
    travel starts with the rise, the lowering ``overlap`` nominal seconds before the
    travel ends (none if ``lower`` is 0: the carry ends in the air)."""
    rise, travel, fall = seconds
    t0, _ = script.move((0.0, 0.0, lift), rise)
    script.move((*delta_xy, 0.0), travel, at=t0)
    if lower:
        script.move((0.0, 0.0, -lower), fall, overlap=overlap)


def _reach_and_grip(v: Variation, obj: str, obj_centre, obj_size, side_bottom,
                    top: bool = True, hold: float = GRASP_PAUSE) -> HandScript:
    """The start of every action but the hide: come in from off view to the object and
    grip it, from its side with the hand's bottom ``side_bottom`` = (lowest, highest,
    nominal) above the table, or (where ``top``) from above, on its top."""
    grip = v.choice((SIDE, TOP), SIDE) if top else SIDE
    if grip == SIDE:
        grasp = _side_grasp(obj_centre, obj_size, v.uniform(*side_bottom))
    else:
        grasp = _top_grasp(obj_centre, obj_size)
    offset = v.approach()
    script = HandScript(grasp + offset, v)
    script.phase("reach")
    script.move_to(grasp, REACH_SECONDS * np.sqrt(np.linalg.norm(offset) / np.linalg.norm(APPROACH_FROM)))
    script.hold("grasp", hold, grasp=obj)
    return script


def _release_and_leave(script: HandScript, obj: str, hold: float = RELEASE_PAUSE):
    """Let go and leave: up and away from the object in one motion (up first whichever
    way the hand gripped, so it clears what it let go of)."""
    script.hold("release", hold, release=obj)
    script.phase("leave")
    script.move(LEAVE, LEAVE_SECONDS)


def _hand(): return SceneObject("hand", HAND, HAND_SIZE, RED)
def _table(): return SceneObject("table", GROUND, TABLE_SIZE)


def take_down(variant: int = 0) -> BlockWorldAction:
    """Take down: a block resting on a larger one is lifted off and set on the table.

    Gripped from the side or from above."""
    v = Variation("take_down", variant)
    base_size = v.scale((0.07, 0.07, 0.04))
    top_size = v.scale((0.04, 0.04, 0.04))
    base = np.array([0.02 + v.jitter(0.03), v.jitter(0.02), 0.5 * base_size[2]])
    top = base + np.array([0.0, 0.0, 0.5 * (base_size[2] + top_size[2])])
    h = base_size[2]
    s = _reach_and_grip(v, "top", top, top_size, (h + 0.008, h + 0.02, h + 0.015))
    s.phase("carry")
    lift = v.uniform(0.02, 0.045, 0.03)
    _carry(s, (-0.14 + v.jitter(0.02), 0.0), lift, lift + h)
    _release_and_leave(s, "top")
    objects = (_hand(), _table(), SceneObject("top", OBJECT, top_size, YELLOW),
               SceneObject("base", OBJECT, base_size, ORANGE))
    return _action("take_down", v, s, objects, {"top": top, "base": base})


def put_on_top(variant: int = 0) -> BlockWorldAction:
    """Put on top: a block on the table is lifted and set on top of a larger one.

    Gripped from the side or from above."""
    v = Variation("put_on_top", variant)
    block_size = v.scale((0.04, 0.04, 0.04))
    base_size = v.scale((0.07, 0.07, 0.04))
    block = np.array([-0.10 + v.jitter(0.02), v.jitter(0.02), 0.5 * block_size[2]])
    base = np.array([0.08 + v.jitter(0.02), block[1] + v.jitter(0.005), 0.5 * base_size[2]])
    s = _reach_and_grip(v, "block", block, block_size, (0.008, 0.02, 0.015))
    s.phase("carry")
    lift = base_size[2] + v.uniform(0.015, 0.04, 0.025)
    _carry(s, (base[0] - block[0], base[1] - block[1]), lift, lift - base_size[2])
    _release_and_leave(s, "block")
    objects = (_hand(), _table(), SceneObject("block", OBJECT, block_size, YELLOW),
               SceneObject("base", OBJECT, base_size, ORANGE))
    return _action("put_on_top", v, s, objects, {"block": block, "base": base})


def shake(variant: int = 0) -> BlockWorldAction:
    """Shake: a block is lifted, shaken in the air and put back where it was.

    Gripped from the side or from above. A stroke is one there-and-back of ``amplitude``
    (up, or to the right, from where the block is held, so that it never comes down on
    the table) at the shake's frequency; a quicker shake is a smaller one."""
    v = Variation("shake", variant)
    size = v.scale((0.045, 0.045, 0.045))
    block = np.array([0.0 + v.jitter(0.03), v.jitter(0.02), 0.5 * size[2]])
    s = _reach_and_grip(v, "block", block, size, (0.008, 0.02, 0.015))
    s.phase("lift")
    height = v.uniform(0.04, 0.08, 0.06)
    s.move((0.0, 0.0, height), 1.1)
    amplitude = 0.04 + v.jitter(0.004)
    s.hold("before shaking", PHASE_PAUSE)
    strokes = v.strokes(3)
    frequency = v.uniform(1.0, 4.0, 2.0)                      # strokes per second
    axis = v.choice(("vertical", "horizontal"), "vertical")
    amplitude *= min(1.0, 2.0 / frequency)
    there = amplitude * np.array((0.0, 0.0, 1.0) if axis == "vertical" else (1.0, 0.0, 0.0))
    half = 0.5 / frequency
    t = s.t
    for _ in range(strokes):                  # timed by the frequency, not by a phase speed
        s.moves.append(Submovement(t, t + half, tuple(there)))
        s.moves.append(Submovement(t + half, t + 2 * half, tuple(-there)))
        t += 2 * half
    s.t = t
    s.hold("after shaking", PHASE_PAUSE)
    s.phase("put back")
    s.move((0.0, 0.0, -height), 1.2)
    _release_and_leave(s, "block")
    objects = (_hand(), _table(), SceneObject("block", OBJECT, size, PURPLE))
    return _action("shake", v, s, objects, {"block": block})


def _corner_offsets(size):
    h = 0.5 * np.asarray(size, dtype=float)
    return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h


def _rot_y(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def lay(variant: int = 0) -> BlockWorldAction:
    """Lay: a tall standing block is lifted, turned a quarter turn and laid down.

    Gripped from the side only (turned about a grip on its top, the block would swing
    out from under the hand). Lift, turn and lowering are one motion: the turn starts as
    the block leaves the table, the lowering before the turn ends, and the hand lifts as
    much as the turn needs (plus a margin of the variant's), since turning the block about
    the hand swings its far bottom corner below where it started."""
    v = Variation("lay", variant)
    size = v.scale((0.04, 0.04, 0.10))
    block = np.array([-0.04 + v.jitter(0.03), v.jitter(0.02), 0.5 * size[2]])
    s = _reach_and_grip(v, "block", block, size, (0.035, 0.05, 0.05), top=False)
    speed = s.phase("lay")
    # turn about y: the block swings under the hand, its top away from the hand. The
    # hand-to-block offset (dx, 0, dz) turns into (dz, 0, -dx): the hand ends dx above
    # the lying block's centre, which is half the block's width up.
    t0, hand0 = s.t, s.pos.copy()
    offset = block - hand0
    end_z = 0.5 * size[0] + offset[0]
    lift_s, turn_at, turn_s, lower_at, lower_s = 1.0, 0.25, 2.0, 1.1, 1.5   # nominal
    margin = v.uniform(0.003, 0.012, 0.006)
    # the lowest point of block and hand over the motion, as a function of the lift:
    # lowest(t) = base(t) + lift * gain(t); the least lift keeps it above the table
    tau = np.linspace(0.0, lower_at + lower_s, 400)
    up, down = min_jerk(tau / lift_s), min_jerk((tau - lower_at) / lower_s)
    angle = 0.5 * np.pi * min_jerk((tau - turn_at) / turn_s)
    points = np.vstack([_corner_offsets(size) + offset, _corner_offsets(HAND_SIZE)])
    lowest = np.array([np.min((points @ _rot_y(a).T)[:, 2]) for a in angle])
    base = hand0[2] + lowest - (hand0[2] - end_z) * down
    gain = up - down
    need = max(0.0, float(np.max(np.where(gain > 1e-3, -base / np.maximum(gain, 1e-3), 0.0))))
    lift = need + margin
    s.move((0.0, 0.0, lift), lift_s)
    s.turn((0.0, 0.5 * np.pi, 0.0), turn_s, at=t0 + turn_at / speed)
    s.move((0.0, 0.0, end_z - hand0[2] - lift), lower_s, at=t0 + lower_at / speed)
    _release_and_leave(s, "block")
    objects = (_hand(), _table(), SceneObject("block", OBJECT, size, GREEN))
    return _action("lay", v, s, objects, {"block": block})


def push(variant: int = 0) -> BlockWorldAction:
    """Push: the hand touches a block from the side and slides it along the table.

    From the side only (pushing is from the side)."""
    v = Variation("push", variant)
    size = v.scale((0.05, 0.05, 0.05))
    block = np.array([-0.06 + v.jitter(0.03), v.jitter(0.02), 0.5 * size[2]])
    s = _reach_and_grip(v, "block", block, size, (0.008, 0.02, 0.015), top=False)
    s.phase("push")
    s.move((0.13 + v.jitter(0.02), v.jitter(0.01), 0.0), 2.5)
    _release_and_leave(s, "block")
    objects = (_hand(), _table(), SceneObject("block", OBJECT, size, ORANGE))
    return _action("push", v, s, objects, {"block": block})


def uncover(variant: int = 0) -> BlockWorldAction:
    """Uncover: a cover resting over a block is lifted off and set down beside it.

    Gripped from the side or from above (by its lid). The travel starts once the rim is
    on its way over the block's top (0.7 s into the rise, nominal): the cover's far wall
    is 9 mm from the block."""
    v = Variation("uncover", variant)
    block = np.array([0.08 + v.jitter(0.02), v.jitter(0.02), 0.5 * BLOCK_SIZE[2]])
    cover = np.array([block[0], block[1], 0.5 * COVER_SIZE[2]])
    s = _reach_and_grip(v, "cover", cover, COVER_SIZE, (0.012, 0.04, 0.02))
    speed = s.phase("carry")
    rise = BLOCK_SIZE[2] + v.uniform(0.02, 0.05, 0.03)
    t0, _ = s.move((0.0, 0.0, rise), 1.2)
    s.move((-0.17 + v.jitter(0.02), 0.0, 0.0), 1.6, at=t0 + 0.7 / speed)
    s.move((0.0, 0.0, -rise), 1.5, overlap=0.5)
    _release_and_leave(s, "cover")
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
    """Shared by cut and chop: take the knife (from the side or from above), split the
    bread, put the knife down beside it."""
    v = Variation(name, variant)
    knife, bread, pieces, objects = _knife_and_bread(v)
    s = _reach_and_grip(v, "knife", knife, KNIFE_SIZE, (0.008, 0.02, 0.015))
    on_bread = BREAD_SIZE[2]                       # knife bottom on the bread's top
    to_bread = (bread[0] - knife[0], bread[1] - knife[1])
    s.phase("carry")
    if name == "cut":
        # over to the bread and down onto it in one arc, then saw back and forth along
        # the blade (a stroke: forth and back) until the bread gives way
        clearance = v.uniform(0.01, 0.03, 0.02)
        _carry(s, to_bread, on_bread + clearance, clearance, seconds=(1.1, 1.3, 1.3), overlap=0.5)
        s.hold("before sawing", PHASE_PAUSE)
        s.phase("saw")
        length = v.uniform(0.03, 0.05, 0.04)
        for _ in range(v.strokes(4)):
            s.move((0.0, length, 0.0), 0.3)
            s.move((0.0, -length, 0.0), 0.3)
        t_split = s.t
    else:
        # over the bread, the blade raised; then one quick blow down onto it, and the
        # bread gives way as the blade lands
        height = v.uniform(0.025, 0.06, 0.035)
        _carry(s, to_bread, on_bread + height, 0.0, seconds=(1.1, 1.3, 1.3))
        s.hold("before the blow", PHASE_PAUSE)
        s.phase("blow")
        _, t_split = s.move((0.0, 0.0, -height), 0.3)
    s.hold("after splitting", PHASE_PAUSE)
    # lift the knife off the pieces, move it aside and lay it down
    s.phase("put down")
    _carry(s, (-0.10, 0.08), 0.03, 0.03 + on_bread, seconds=(1.0, 1.3, 1.3), overlap=0.5)
    _release_and_leave(s, "knife")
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
STIR_SEGMENTS = 8   # chords per circle, each overlapping the next by half: a smooth circle


def stir(variant: int = 0) -> BlockWorldAction:
    """Stir: a stick is put into an open container, circled inside it and taken out.

    Gripped from the side or from above (on its top end). A stroke is one circle about
    the bowl's centre, as one smooth motion (overlapping chords)."""
    v = Variation("stir", variant)
    stick_size = (0.015, 0.015, 0.12)
    bowl_size = v.scale((0.09, 0.09, 0.035))
    stick = np.array([-0.12 + v.jitter(0.02), v.jitter(0.02), 0.5 * stick_size[2]])
    bowl = np.array([0.06 + v.jitter(0.02), stick[1] + v.jitter(0.005), 0.5 * bowl_size[2]])
    s = _reach_and_grip(v, "stick", stick, stick_size, (0.03, 0.05, 0.038))
    inside = 0.012                                  # stick bottom above the table, in the bowl
    lift = bowl_size[2] + v.uniform(0.01, 0.03, 0.015)
    radius = v.uniform(0.016, 0.024, STIR_RADIUS)
    s.phase("carry")
    _carry(s, (bowl[0] + radius - stick[0], bowl[1] - stick[1]), lift, lift - inside,
           seconds=(1.1, 1.3, 1.3), overlap=0.5)
    s.hold("before stirring", PHASE_PAUSE)
    s.phase("stir")
    strokes = v.strokes(3)
    seg = 0.7 / STIR_SEGMENTS                        # nominal seconds per chord's half
    angles = np.linspace(0.0, 2 * np.pi * strokes, STIR_SEGMENTS * strokes + 1)
    t = s.t
    for a0, a1 in zip(angles[:-1], angles[1:]):
        chord = radius * np.array([np.cos(a1) - np.cos(a0), np.sin(a1) - np.sin(a0), 0.0])
        s.move(chord, 2 * seg, at=t)
        t += seg / s.speed
    s.hold("after stirring", PHASE_PAUSE)
    s.phase("put down")
    _carry(s, (-0.10, -0.02), lift - inside + 0.01, lift + 0.01, seconds=(1.0, 1.3, 1.3),
           overlap=0.5)
    _release_and_leave(s, "stick")
    objects = (_hand(), _table(), SceneObject("stick", OBJECT, stick_size, GREY),
               SceneObject("bowl", OBJECT, bowl_size, ORANGE, CONTAINER))
    return _action("stir", v, s, objects, {"stick": stick, "bowl": bowl})


ACTIONS = {"hide": hide, "cut": cut, "chop": chop, "take_down": take_down,
           "put_on_top": put_on_top, "shake": shake, "lay": lay, "push": push,
           "uncover": uncover, "stir": stir}
