"""The block-world actions as scripted human-like demonstrations (docs/design.md section "Block world").

Each action is a function ``(variant, timing="natural") -> BlockWorldAction``: the
objects (names, kinds, sizes, colours) and a ``Choreography`` of where they are at any
time. A variant is one demonstrator's performance, drawn from its number: positions,
sizes, the approach side and distractors (as always), and its ``Style``: the approach's
height and direction, the grip (from the side or from above, where the action allows
it) and its height, how it carries (in one arc, or lift, travel and lower one after the
other) and how high (from just clear of what is below to well beyond the ESEC's near
distance, as people do), the pauses at every grasp and release and between phases, a speed
per phase, the number of strokes of a shake, cut or stir, a shake's frequency and
axis, the hand's size and the objects' heights, and whether a tool is put back where it
was or aside. ``timing`` picks the ranges the pauses and speeds are drawn from (``TIMINGS``:
"natural", "train" or "shifted"). Variant 0 is the nominal demonstration: its geometry
and style are fixed, and in the natural regime its timing too (the hide's is the
paper's Figure 1 hide). No choreography is timed to make the encoder produce a column.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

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
class Style:
    """How one variant is performed: what its number (and the timing regime) drew.

    ``pauses`` and ``speeds`` are (what, value) in the order of the script: every pause
    in seconds (at each grasp and release, and between two phases) and every phase's
    speed factor (its nominal seconds are divided by it); the phases' speeds are drawn
    around the variant's ``tempo`` (a demonstrator is quick or slow throughout).
    ``approach`` is where the reach starts, relative to where the hand grips (m, before
    the mirroring of a variant that comes from the right, ``side`` -1); ``grip`` is
    "side" or "top" and ``grip_height`` the hand's bottom above the table when it closes
    (m). ``strokes`` counts the strokes of a shake, cut or stir (else 0), ``frequency``
    (strokes per second) and ``axis`` ("vertical" or "horizontal") are a shake's.
    ``path`` is how the variant carries: "arc" (rise, travel and lowering blend into one
    motion) or "stepwise" (each starts when the one before has stopped).
    ``motion`` holds the action's other drawn extents (m): lift heights, clearances, a
    stroke's length, the hand's edge ("hand") and the objects' sizes, and how far a tool
    travels to be put down.
    """

    timing: str
    tempo: float
    pauses: tuple[tuple[str, float], ...]
    speeds: tuple[tuple[str, float], ...]
    side: float
    approach: tuple[float, float, float]
    grip: str
    grip_height: float
    strokes: int = 0
    frequency: float = 0.0
    axis: str = ""
    motion: tuple[tuple[str, float], ...] = ()
    path: str = "arc"


@dataclass(frozen=True)
class BlockWorldAction:
    """A scripted demonstration: objects and their motion; ``duration`` in seconds;
    ``style``, what the variant drew (None for a demonstration made by hand)."""

    action: str
    variant: int
    objects: tuple[SceneObject, ...]
    choreography: Choreography
    style: Style | None = field(default=None, compare=False)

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
# m, the covers' heights over the variants (hide, uncover): a hand on the top of a cover
# exactly the near distance tall would sit on the ESEC's 10 cm threshold in every variant
COVER_HEIGHTS = (0.08, 0.12)
BLOCK_SIZE = (0.04, 0.04, 0.04)
DISTRACTOR_SIZE = (0.04, 0.04, 0.06)
GRIP_HEIGHT = 0.035     # m, hand bottom above the table while it holds the cover
LIFT_CLEARANCE = 0.018  # m, the rim passes this far over the block's top
LANDING_DROP = 0.008    # m, the last part of the lowering, done slowly
LEAVE_RUN, LEAVE_RISE = 0.40, 0.24


# m, the most a variant lifts what it carries above what it must clear: people lift a
# few centimetres or well over a hand's breadth, so carries cross the near distance (the
# ESEC's H,G and object-table relations then go to O / Q and back) in some variants
HIGH_LIFT = 0.12
ARC, STEPWISE = "arc", "stepwise"   # how a variant carries (Style.path)
# the hide's arc, nominal seconds: rise, travel (with the rise), lowering (starting this
# much before the rise ends: no stop at the top), landing (the last LANDING_DROP, slowly,
# starting this much before the lowering ends)
HIDE_ARC = (1.4, 1.5, 1.75, 0.3, 1.2, 0.45)


def _hide_lift_needed(travel_xy, margin: float = 0.002) -> float:
    """The least rise of the hide's cover (``HIDE_ARC``, travelling ``travel_xy`` from
    the cover to the block) for which its rim passes ``margin`` over the block's top
    wherever a wall is over the block (the block neither wholly outside the cover's
    outer footprint nor wholly inside its inner one)."""
    rise, travel, lower, apex, land, landing = HIDE_ARC
    t = np.linspace(0.0, rise + lower - apex, 600)
    t_low = rise - apex
    # rim height = lift * gain(t) + rest(t) (the lowering goes down by lift - LANDING_DROP)
    gain = min_jerk(t / rise) - min_jerk((t - t_low) / lower)
    rest = LANDING_DROP * (min_jerk((t - t_low) / lower) - min_jerk((t - t_low - lower + landing) / land))
    offset = np.asarray(travel_xy, dtype=float)[None, :] * (min_jerk(t / travel)[:, None] - 1.0)
    outer, inner, half = 0.5 * COVER_SIZE[0], 0.5 * COVER_SIZE[0] - WALL, 0.5 * BLOCK_SIZE[0]
    apart = np.any(np.abs(offset) >= outer + half, axis=1)        # offset: block from cover centre
    within = np.all(np.abs(offset) <= inner - half, axis=1)
    over = ~apart & ~within
    if np.any(over & (gain <= 1e-6)):
        raise ValueError("the hide's arc lowers its cover onto the block")
    need = (BLOCK_SIZE[2] + margin - rest[over]) / gain[over]
    return float(need.max()) if need.size else 0.0


def hide(variant: int = 0, timing: str = "natural") -> BlockWorldAction:
    """Hide: the hand grips the cover low on its side, carries it over the small block
    and lowers it until it rests on the table; the block disappears under it (A).

    Gripped low on its side (the paper's Figure 1, and variant 0) or, in other variants,
    on its top, as a person (or a robot) may take a cup upside down. Variant 0 grips low
    (3.5 cm) and lifts the rim 1.8 cm over the block, so that the hand stays within the
    near distance (10 cm) of the table while it carries the cover, as in Figure 1 (H,G is
    Ab throughout C1-C5); the other variants draw the grip height (2.8-4.2 cm) and the
    clearance (at least what the arc needs to clear the block, up to ``HIGH_LIFT``), so
    some leave the near zone. In the arc the cover rises and travels over the block in one
    motion (the travel starts with the rise), the lowering starts before the rise ends
    (no stop at the top); stepwise, each starts when the one before has stopped. Either
    way the cover slows for the last 8 mm to rest on the table. Variant 0 in the natural
    regime is the nominal hide: in one arc, every phase at speed 1, 1.2 s at the grasp and
    at the release.
    """
    v = Variation("hide", variant, timing, seed=17, mirror=False)
    hx, hy, hz = (0.5 * s for s in v.hand)
    cover_size = (*COVER_SIZE[:2], v.uniform(*COVER_HEIGHTS, COVER_SIZE[2], "cover height"))
    cover = np.array([-0.08 + v.jitter(0.02), v.jitter(0.02), 0.5 * cover_size[2]])
    block = np.array([0.10 + v.jitter(0.02), v.jitter(0.02), 0.5 * BLOCK_SIZE[2]])
    distractor = np.array([-0.20 + v.jitter(0.02), 0.16 + v.jitter(0.02), 0.5 * DISTRACTOR_SIZE[2]])

    # a person lifts at least as much as the arc needs to clear the block
    need = max(0.018, _hide_lift_needed(block[:2] - cover[:2]) - BLOCK_SIZE[2])
    bottom = v.uniform(0.028, 0.042, GRIP_HEIGHT)
    clearance = v.uniform(need, need + HIGH_LIFT, LIFT_CLEARANCE, "lift clearance")
    path = v.carry_path()
    v.grip = v.choice((SIDE, TOP), SIDE)
    if v.grip == SIDE:
        grip = np.array([-(0.5 * COVER_SIZE[0] + hx), -0.01, bottom + hz - 0.5 * cover_size[2]])
        v.grip_height = bottom
    else:  # on the cover's top, as a robot's hand does
        grip = _top_grasp(np.zeros(3), cover_size, v.hand)
        v.grip_height = cover_size[2]
    grasp = cover + grip                                   # hand centre at its grip
    over = block[:2] + grip[:2]                            # hand xy with the cover on the block
    lift = BLOCK_SIZE[2] + clearance

    s = _reach(v, grasp)
    s.hold("grasp", 1.2, grasp="cover")                    # fingers close
    speed = s.phase("carry")
    rise, travel, lower, apex, land, landing = HIDE_ARC
    if path == ARC:
        t0, t_top = s.move((0.0, 0.0, lift), rise)         # the rim rises over the block's top ...
        s.move((*(over - grasp[:2]), 0.0), travel, at=t0)  # ... while the cover travels over it
        _, t_low = s.move((0.0, 0.0, -(lift - LANDING_DROP)), lower, at=t_top - apex / speed)
    else:
        s.move((0.0, 0.0, lift), rise)
        s.move((*(over - grasp[:2]), 0.0), travel)
        _, t_low = s.move((0.0, 0.0, -(lift - LANDING_DROP)), lower)
    s.move((0.0, 0.0, -LANDING_DROP), land, at=t_low - landing / speed)   # slows to rest
    s.hold("release", 1.2, release="cover")
    s.phase("leave")
    s.move((-LEAVE_RUN, 0.0, LEAVE_RISE), 4.0)
    objects = (
        _hand(v),
        _table(),
        SceneObject("cover", OBJECT, cover_size, GREEN, COVER),
        SceneObject("block", OBJECT, BLOCK_SIZE, YELLOW),
        SceneObject("distractor", OBJECT, DISTRACTOR_SIZE, BLUE),
    )
    chor = s.choreography(objects, {"cover": cover, "block": block, "distractor": distractor})
    return BlockWorldAction("hide", variant, objects, chor, v.style())


# --- the other nine actions, built phase by phase ------------------------------------

PURPLE, ORANGE, GREY, BROWN = (0.55, 0.3, 0.75, 1), (0.95, 0.55, 0.15, 1), (0.55, 0.55, 0.6, 1), (0.6, 0.4, 0.25, 1)
APPROACH_FROM = np.array([-0.30, -0.10, 0.34])  # where the hand comes from, off view
REACH_SECONDS = 3.0                             # nominal, from APPROACH_FROM
LEAVE = np.array([-0.40, 0.0, 0.24])            # and where it goes, diagonally up and away
LEAVE_SECONDS = 4.0                             # nominal, as the hide's
GRASP_PAUSE = 1.0    # s, nominal: the hand at rest on the object while the fingers close
RELEASE_PAUSE = 1.0  # s, nominal: ... and while they open
PHASE_PAUSE = 0.4    # s, nominal: a stop between two phases (cut, chop, shake and stir have several)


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

    @property
    def held(self) -> tuple[str, float] | None:
        """(object, since when) of what the hand holds now, or None."""
        return self._held

    def take(self, obj: str, at: float | None = None) -> None:
        """``obj`` moves with the hand from ``at`` (default: now) on, without a pause."""
        self._held = (obj, self.t if at is None else at)

    def let_go(self, at: float | None = None) -> None:
        """What the hand holds stops moving with it at ``at`` (default: now), without a
        pause: it slips out of the hand (over an edge, after a strike)."""
        obj, t_grasp = self._held
        self.grasps.append(Grasp(obj, t_grasp, self.t if at is None else at))
        self._held = None

    def choreography(self, objects, rest: dict, splits=(), drifts=None,
                     turns=None) -> Choreography:
        """The script as a Choreography; ``drifts`` and ``turns`` {object: [Submovement]}
        move and turn objects on their own (a hit block sliding on, a toppling one)."""
        paths = {"hand": SubmovementPath(tuple(self.start), tuple(self.moves))}
        own = {"hand": self.turns} if self.turns else {}
        own.update(turns or {})
        turned = {k: SubmovementPath((0.0, 0.0, 0.0), tuple(m)) for k, m in own.items()}
        drifted = {k: SubmovementPath((0.0, 0.0, 0.0), tuple(m)) for k, m in (drifts or {}).items()}
        rest = {"table": (0.0, 0.0, -0.5 * TABLE_SIZE[2]), **rest}
        return Choreography({o.name: o.size for o in objects}, rest, paths, tuple(self.grasps),
                            "hand", self.t + 0.5 / self.speed, turned, tuple(splits), drifted)


@dataclass(frozen=True)
class TimingRegime:
    """Where a variant's pauses and phase speeds are drawn from.

    ``pauses``: ranges in seconds; each pause picks one of them (with equal chance) and
    a uniform value in it. ``speeds``: ranges of a phase's speed factor; a variant picks
    one (with equal chance) and its tempo, uniform in it, and each phase's speed is
    drawn uniformly within ``PHASE_SPREAD`` of the tempo, inside that range.
    """

    pauses: tuple[tuple[float, float], ...]
    speeds: tuple[tuple[float, float], ...]


TIMINGS = {
    # how people vary (issue 12): a pause 0.1-1.5 s, a phase 0.7-1.4x
    "natural": TimingRegime(pauses=((0.1, 1.5),), speeds=((0.7, 1.4),)),
    # the training variants of the timing-shifted evaluation
    "train": TimingRegime(pauses=((0.2, 1.0),), speeds=((0.8, 1.2),)),
    # its evaluation variants: outside the training ranges, on both sides
    "shifted": TimingRegime(pauses=((0.05, 0.2), (1.0, 2.0)), speeds=((0.6, 0.8), (1.2, 1.5))),
}
# A phase's speed lies within this factor of the variant's tempo: one demonstrator's
# phases vary, but a quick one is quick throughout. Drawn independently over the whole
# range, a demonstration's phases average out: durations spread by 9-13 % over 30
# variants (measured), where Table 1's spread by 15-25 %; with the tempo, by 14-19 %.
PHASE_SPREAD = 1.15


def check_timing(timing: str) -> str:
    """``timing`` if it names a regime of ``TIMINGS``, else ValueError naming them."""
    if timing not in TIMINGS:
        raise ValueError(f"unknown timing {timing!r}; valid: {', '.join(TIMINGS)}")
    return timing


class Variation:
    """A variant's seeded draws (variant 0 is the nominal demonstration).

    Three streams, all from (action, variant): the geometry (positions, sizes, side,
    distractors: the draws of before, in their order), the style (approach, grip,
    strokes, a shake's frequency and axis, the motion's extents) and the timing (tempo,
    pauses, phase speeds, drawn from ``TIMINGS[timing]``), so that a variant's geometry
    and style are the same in every timing regime. Variant 0 keeps the nominal geometry
    and style in every regime, and the nominal timing (speed 1, the nominal pauses) in
    the natural one.
    """

    def __init__(self, action: str, variant: int, timing: str = "natural", seed: int | None = None,
                 mirror: bool = True):
        check_timing(timing)
        seed = sum(map(ord, action)) if seed is None else seed
        self.rng = np.random.default_rng([seed, variant])
        self._style_rng = np.random.default_rng([seed, variant, 1])
        self._timing_rng = np.random.default_rng([seed, variant, 2])
        self._size_rng = np.random.default_rng([seed, variant, 3])
        self.variant, self.timing = variant, timing
        self.nominal = variant == 0
        self.nominal_timing = self.nominal and timing == "natural"
        self.jitter(0.12)   # was the variant's one global speed; drawn still, so that
        #                     positions, sizes, side and distractors are those of before
        self.side = 1.0 if not mirror or self.nominal or self.rng.random() < 0.5 else -1.0
        regime = TIMINGS[timing]
        self._pause_ranges = regime.pauses
        self._speed_range = regime.speeds[int(self._timing_rng.integers(len(regime.speeds)))]
        lo, hi = self._speed_range
        tempo = float(self._timing_rng.uniform(lo, hi))
        self.tempo = 1.0 if self.nominal_timing else tempo
        self._pauses, self._speeds, self._motion = [], [], {}
        self.offset = APPROACH_FROM.copy()
        self.grip, self.grip_height = SIDE, 0.0
        self.strokes, self.frequency, self.axis = 0, 0.0, ""
        self.path = ARC
        # hands differ (the held-out recordings' is a 7 cm cube): a bigger hand's top
        # and far side reach past the near distance sooner
        edge = self.extent(0.045, 0.08, HAND_SIZE[0], "hand")
        self.hand = (edge, edge, edge)

    def jitter(self, size: float) -> float:
        return 0.0 if self.nominal else float(self.rng.uniform(-size, size))

    def scale(self, size, spread: float = 0.08):
        """Horizontal extents scaled by up to +-spread (heights are drawn by ``tall``)."""
        return (size[0] * (1 + self.jitter(spread)), size[1] * (1 + self.jitter(spread)), size[2])

    def extent(self, lo: float, hi: float, nominal: float, name: str) -> float:
        """An object's (or the hand's) extent, uniform in [lo, hi] (``nominal`` in variant
        0), from a stream of its own: the sizes were drawn after the positions and the
        style, so adding them left both as they were. Kept in the style's motion."""
        value = float(self._size_rng.uniform(lo, hi))
        value = nominal if self.nominal else value
        self.note(name, value)
        return value

    def tall(self, size, lo: float, hi: float, name: str):
        """``size`` with its height drawn by ``extent`` (objects on a table differ in
        height as much as in footprint; a grip on the side is placed from the height)."""
        return (size[0], size[1], self.extent(lo, hi, size[2], name))

    def distractors(self, keep_out_y: float = 0.12):
        """0-3 blocks (1 in the nominal variant) in the back strip of the table, never touched."""
        count = 1 if self.nominal else int(self.rng.integers(0, 4))
        out = []
        for k in range(count):
            size = (0.04 + self.jitter(0.01), 0.04 + self.jitter(0.01), 0.05 + self.jitter(0.015))
            centre = (-0.22 + 0.15 * k + self.jitter(0.02), keep_out_y + 0.07 + self.jitter(0.01), 0.5 * size[2])
            out.append((SceneObject(f"distractor_{k + 1}", OBJECT, size, BLUE), centre))
        return out

    # --- timing ----------------------------------------------------------------------
    def phase_speed(self, label: str) -> float:
        """The speed factor of phase ``label`` (1 in the nominal timing)."""
        lo, hi = self._speed_range
        speed = float(self._timing_rng.uniform(max(lo, self.tempo / PHASE_SPREAD),
                                               min(hi, self.tempo * PHASE_SPREAD)))
        speed = 1.0 if self.nominal_timing else speed
        self._speeds.append((label, speed))
        return speed

    def pause(self, label: str, nominal: float) -> float:
        """The seconds of pause ``label`` (``nominal`` in the nominal timing)."""
        lo, hi = self._pause_ranges[int(self._timing_rng.integers(len(self._pause_ranges)))]
        seconds = nominal if self.nominal_timing else float(self._timing_rng.uniform(lo, hi))
        self._pauses.append((label, seconds))
        return seconds

    # --- style -----------------------------------------------------------------------
    def uniform(self, lo: float, hi: float, nominal: float, name: str | None = None) -> float:
        """Uniform in [lo, hi] (``nominal`` in variant 0); kept in the style's motion
        under ``name`` if given."""
        value = float(self._style_rng.uniform(lo, hi))
        value = nominal if self.nominal else value
        if name:
            self.note(name, value)
        return value

    def note(self, name: str, value: float) -> None:
        """Keep a drawn extent in the style's ``motion``."""
        self._motion[name] = value

    def choice(self, options, nominal):
        value = options[int(self._style_rng.integers(len(options)))]
        return nominal if self.nominal else value

    def carry_path(self) -> str:
        """How this variant carries, ``ARC`` or ``STEPWISE`` (``ARC`` in variant 0): one
        demonstrator's habit, drawn once."""
        self.path = self.choice((ARC, STEPWISE), ARC)
        return self.path

    def lift(self, lo: float, nominal: float, name: str) -> float:
        """A carry's height above what it must clear: ``lo`` to ``lo + HIGH_LIFT``
        (``nominal`` in variant 0)."""
        return self.uniform(lo, lo + HIGH_LIFT, nominal, name)

    def stroke_count(self, nominal: int) -> int:
        """2-6 strokes (``nominal`` in variant 0)."""
        count = int(self._style_rng.integers(2, 7))
        self.strokes = nominal if self.nominal else count
        return self.strokes

    def approach(self) -> np.ndarray:
        """Where the reach starts relative to the grip: up 0.24-0.40 m, 0.26-0.36 m out,
        from 35 degrees to the front to 5 degrees to the back of straight from the left
        (APPROACH_FROM in variant 0: up 0.34 m, 0.32 m out, 18 degrees to the front)."""
        height, out, azimuth = self._style_rng.uniform((0.24, 0.26, -35.0), (0.40, 0.36, 5.0))
        azimuth = np.radians(azimuth)
        drawn = np.array([-out * np.cos(azimuth), out * np.sin(azimuth), height])
        self.offset = APPROACH_FROM.copy() if self.nominal else drawn
        return self.offset

    def style(self) -> Style:
        return Style(timing=self.timing, tempo=self.tempo, pauses=tuple(self._pauses),
                     speeds=tuple(self._speeds), side=self.side,
                     approach=tuple(float(x) for x in self.offset), grip=self.grip,
                     grip_height=float(self.grip_height), strokes=self.strokes,
                     frequency=self.frequency, axis=self.axis,
                     motion=tuple(sorted(self._motion.items())), path=self.path)


def _mirrored(chor: Choreography, side: float) -> Choreography:
    """The same demonstration mirrored left-right (x -> -x) when the hand comes from the right."""
    if side > 0:
        return chor
    flip = np.array([-1.0, 1.0, 1.0])
    axial = np.array([1.0, -1.0, -1.0])   # a rotation vector is axial: v -> -M v
    move = lambda p, f: SubmovementPath(tuple(np.asarray(p.start) * f),
                                        tuple(replace(m, delta=tuple(np.asarray(m.delta) * f))
                                              for m in p.moves))
    return Choreography(chor.sizes, {k: tuple(np.asarray(v) * flip) for k, v in chor.rest.items()},
                        {k: move(p, flip) for k, p in chor.paths.items()}, chor.grasps, chor.hand,
                        chor.end, {k: move(p, axial) for k, p in chor.turns.items()}, chor.splits,
                        {k: move(p, flip) for k, p in chor.drifts.items()})


SIDE, TOP = "side", "top"   # how the hand grips: beside the object's -x face, or on its top
# m: what the hand does not hold, and what it carries, keeps at least this far from what
# it passes over (the table, the object under the one it grips): closer than the ESEC's
# 1 cm, two bodies touch
CLEAR = 0.012


def _side_grasp(obj_centre, obj_size, hand_bottom: float, hand_size):
    """Hand centre beside the -x face of an object, its bottom ``hand_bottom`` above the
    table, its front face flush with the object's: the front camera then sees the two
    faces meet (a hand set back or ahead by a centimetre looks apart in the point cloud)."""
    hx, hy, hz = (0.5 * s for s in hand_size)
    return np.array([obj_centre[0] - 0.5 * obj_size[0] - hx,
                     obj_centre[1] - 0.5 * obj_size[1] + hy, hand_bottom + hz])


def _top_grasp(obj_centre, obj_size, hand_size):
    """Hand centre on the object's top, centred left-right, its front face flush with the
    object's (as the side grip's)."""
    hx, hy, hz = (0.5 * s for s in hand_size)
    return np.array([obj_centre[0], obj_centre[1] - 0.5 * obj_size[1] + hy,
                     obj_centre[2] + 0.5 * obj_size[2] + hz])


def _action(name, v: Variation, script: HandScript, objects, rest, splits=(), drifts=None,
            turns=None) -> BlockWorldAction:
    extra = v.distractors()
    objects = tuple(objects) + tuple(o for o, _ in extra)
    rest = {**rest, **{o.name: c for o, c in extra}}
    chor = _mirrored(script.choreography(objects, rest, splits, drifts, turns), v.side)
    return BlockWorldAction(name, v.variant, objects, chor, v.style())


def _carry(script: HandScript, delta_xy, lift: float, lower: float, seconds=(1.3, 1.5, 1.6),
           overlap: float = 0.6, travel_after: float = 0.0):
    """Lift by ``lift``, travel ``delta_xy`` and come down by ``lower`` (none if 0: the
    carry ends in the air), the variant's way (``Style.path``): in one arc, the travel
    starting ``travel_after`` nominal seconds into the rise (with it by default: what is
    carried must then not be low beside a wall) and the lowering ``overlap`` nominal
    seconds before the travel ends, or stepwise, each when the one before has stopped."""
    rise, travel, fall = seconds
    arc = script.v.path == ARC
    t0, _ = script.move((0.0, 0.0, lift), rise)
    script.move((*delta_xy, 0.0), travel, at=t0 + travel_after / script.speed if arc else None)
    if lower:
        script.move((0.0, 0.0, -lower), fall, overlap=overlap if arc else 0.0)


def _reach_and_grip(v: Variation, obj: str, obj_centre, obj_size, side_bottom,
                    top: bool = True, hold: float = GRASP_PAUSE) -> HandScript:
    """The start of every action but the hide: come in from off view to the object and
    grip it, from its side with the hand's bottom ``side_bottom`` = (lowest, highest,
    nominal) above the table, or (where ``top``) from above, on its top."""
    v.carry_path()
    v.grip = v.choice((SIDE, TOP), SIDE) if top else SIDE
    if v.grip == SIDE:
        v.grip_height = v.uniform(*side_bottom)
        grasp = _side_grasp(obj_centre, obj_size, v.grip_height, v.hand)
    else:
        v.grip_height = obj_centre[2] + 0.5 * obj_size[2]
        grasp = _top_grasp(obj_centre, obj_size, v.hand)
    script = _reach(v, grasp)
    script.hold("grasp", hold, grasp=obj)
    return script


def _reach(v: Variation, grasp) -> HandScript:
    """The hand comes in from off view (the variant's approach) to ``grasp``, in one
    reach whose nominal duration grows with the square root of its length."""
    offset = v.approach()
    script = HandScript(grasp + offset, v)
    script.phase("reach")
    script.move_to(grasp, REACH_SECONDS * np.sqrt(np.linalg.norm(offset) / np.linalg.norm(APPROACH_FROM)))
    return script


def _release_and_leave(script: HandScript, obj: str, hold: float = RELEASE_PAUSE):
    """Let go and leave: up and away from the object in one straight motion (rising from
    its start, so the hand clears what it let go of, whichever way it gripped it)."""
    script.hold("release", hold, release=obj)
    script.phase("leave")
    script.move(LEAVE, LEAVE_SECONDS)


def _hand(v: Variation): return SceneObject("hand", HAND, v.hand, RED)
def _table(): return SceneObject("table", GROUND, TABLE_SIZE)


def take_down(variant: int = 0, timing: str = "natural") -> BlockWorldAction:
    """Take down: a block resting on a larger one is lifted off and set on the table.

    Gripped from the side or from above."""
    v = Variation("take_down", variant, timing)
    base_size = v.scale((0.07, 0.07, 0.04))
    top_size = v.scale((0.04, 0.04, 0.04))
    base_size, top_size = v.tall(base_size, 0.03, 0.07, "base height"), v.tall(top_size, 0.03, 0.06, "top height")
    base = np.array([0.02 + v.jitter(0.03), v.jitter(0.02), 0.5 * base_size[2]])
    top = base + np.array([0.0, 0.0, 0.5 * (base_size[2] + top_size[2])])
    h = base_size[2]
    s = _reach_and_grip(v, "top", top, top_size, (h + CLEAR, h + 0.022, h + 0.015))
    s.phase("carry")
    lift = v.lift(0.02, 0.03, "lift")
    _carry(s, (-0.14 + v.jitter(0.02), 0.0), lift, lift + h)
    _release_and_leave(s, "top")
    objects = (_hand(v), _table(), SceneObject("top", OBJECT, top_size, YELLOW),
               SceneObject("base", OBJECT, base_size, ORANGE))
    return _action("take_down", v, s, objects, {"top": top, "base": base})


def put_on_top(variant: int = 0, timing: str = "natural") -> BlockWorldAction:
    """Put on top: a block on the table is lifted and set on top of a larger one.

    Gripped from the side or from above."""
    v = Variation("put_on_top", variant, timing)
    block_size = v.scale((0.04, 0.04, 0.04))
    base_size = v.scale((0.07, 0.07, 0.04))
    block_size, base_size = v.tall(block_size, 0.03, 0.06, "block height"), v.tall(base_size, 0.03, 0.07, "base height")
    block = np.array([-0.10 + v.jitter(0.02), v.jitter(0.02), 0.5 * block_size[2]])
    base = np.array([0.08 + v.jitter(0.02), block[1] + v.jitter(0.005), 0.5 * base_size[2]])
    s = _reach_and_grip(v, "block", block, block_size, (CLEAR, 0.022, 0.015))
    s.phase("carry")
    lift = base_size[2] + v.lift(0.015, 0.025, "clearance")
    _carry(s, (base[0] - block[0], base[1] - block[1]), lift, lift - base_size[2])
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, block_size, YELLOW),
               SceneObject("base", OBJECT, base_size, ORANGE))
    return _action("put_on_top", v, s, objects, {"block": block, "base": base})


def shake(variant: int = 0, timing: str = "natural") -> BlockWorldAction:
    """Shake: a block is lifted, shaken in the air and put back where it was.

    Gripped from the side or from above. A stroke is one there-and-back of ``amplitude``
    at the shake's frequency, vertical (up from where the block is held, so that it never
    comes down on the table) or horizontal (along the table, away from the approach
    side); a quicker shake is a smaller one. The strokes are timed by the frequency, the
    other phases by their speeds."""
    v = Variation("shake", variant, timing)
    size = v.tall(v.scale((0.045, 0.045, 0.045)), 0.035, 0.065, "block height")
    block = np.array([0.0 + v.jitter(0.03), v.jitter(0.02), 0.5 * size[2]])
    s = _reach_and_grip(v, "block", block, size, (CLEAR, 0.022, 0.015))
    s.phase("lift")
    height = v.lift(0.04, 0.06, "lift")
    s.move((0.0, 0.0, height), 0.9)
    amplitude = 0.04 + v.jitter(0.004)
    s.hold("before shaking", PHASE_PAUSE)
    strokes = v.stroke_count(3)
    frequency = v.frequency = v.uniform(1.0, 4.0, 2.0)        # strokes per second
    axis = v.axis = v.choice(("vertical", "horizontal"), "vertical")
    amplitude *= min(1.0, 2.0 / frequency)
    there = amplitude * np.array((0.0, 0.0, 1.0) if axis == "vertical" else (1.0, 0.0, 0.0))
    half = 0.5 / frequency
    t = s.t
    for _ in range(strokes):
        s.moves.append(Submovement(t, t + half, tuple(there)))
        s.moves.append(Submovement(t + half, t + 2 * half, tuple(-there)))
        t += 2 * half
    s.t = t
    s.hold("after shaking", PHASE_PAUSE)
    s.phase("put back")
    s.move((0.0, 0.0, -height), 1.0)
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, PURPLE))
    return _action("shake", v, s, objects, {"block": block})


def _corner_offsets(size):
    h = 0.5 * np.asarray(size, dtype=float)
    return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h


def _rot_y(angle):
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def lay(variant: int = 0, timing: str = "natural") -> BlockWorldAction:
    """Lay: a tall standing block is lifted, turned a quarter turn and laid down.

    Gripped from the side only (turned about a grip on its top, the block would swing
    out from under the hand). In the arc, lift, turn and lowering are one motion: the turn
    starts as the block leaves the table, the lowering before the turn ends; stepwise,
    each starts when the one before has stopped. The hand lifts as much as the turn needs
    plus a margin (1.2 cm up to ``HIGH_LIFT`` more), since turning the block about the
    hand swings its far bottom corner below where it started."""
    v = Variation("lay", variant, timing)
    size = v.tall(v.scale((0.04, 0.04, 0.10)), 0.08, 0.15, "block height")
    block = np.array([-0.04 + v.jitter(0.03), v.jitter(0.02), 0.5 * size[2]])
    s = _reach_and_grip(v, "block", block, size, (0.035, 0.05, 0.05), top=False)
    speed = s.phase("lay")
    # turn about y: the block swings under the hand, its top away from the hand. The
    # hand-to-block offset (dx, 0, dz) turns into (dz, 0, -dx): the hand ends dx above
    # the lying block's centre, which is half the block's width up.
    t0, hand0 = s.t, s.pos.copy()
    offset = block - hand0
    end_z = 0.5 * size[0] + offset[0]
    lift_s, turn_at, turn_s, lower_at, lower_s = 1.0, 0.25, 2.0, 1.1, 1.5   # nominal, arc
    if v.path == STEPWISE:   # lift, then turn, then lower
        turn_at, lower_at = lift_s, lift_s + turn_s
    margin = v.lift(CLEAR, 0.02, "turn clearance")
    # the lowest point of block and hand over the motion, as a function of the lift:
    # lowest(t) = base(t) + lift * gain(t); the least lift keeps it above the table
    tau = np.linspace(0.0, lower_at + lower_s, 400)
    up, down = min_jerk(tau / lift_s), min_jerk((tau - lower_at) / lower_s)
    angle = 0.5 * np.pi * min_jerk((tau - turn_at) / turn_s)
    points = np.vstack([_corner_offsets(size) + offset, _corner_offsets(v.hand)])
    lowest = np.array([np.min((points @ _rot_y(a).T)[:, 2]) for a in angle])
    base = hand0[2] + lowest - (hand0[2] - end_z) * down
    gain = up - down
    need = max(0.0, float(np.max(np.where(gain > 1e-3, -base / np.maximum(gain, 1e-3), 0.0))))
    lift = need + margin
    s.move((0.0, 0.0, lift), lift_s)
    s.turn((0.0, 0.5 * np.pi, 0.0), turn_s, at=t0 + turn_at / speed)
    s.move((0.0, 0.0, end_z - hand0[2] - lift), lower_s, at=t0 + lower_at / speed)
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, GREEN))
    return _action("lay", v, s, objects, {"block": block})


def push(variant: int = 0, timing: str = "natural") -> BlockWorldAction:
    """Push: the hand touches a block and slides it along the table.

    From the side, or from above: a hand on its top presses it along, as one slides a
    book or a phone across a table."""
    v = Variation("push", variant, timing)
    size = v.tall(v.scale((0.05, 0.05, 0.05)), 0.03, 0.07, "block height")
    block = np.array([-0.06 + v.jitter(0.03), v.jitter(0.02), 0.5 * size[2]])
    s = _reach_and_grip(v, "block", block, size, (CLEAR, 0.022, 0.015))
    s.phase("push")
    s.move((0.13 + v.jitter(0.02), v.jitter(0.01), 0.0), 3.0)
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, ORANGE))
    return _action("push", v, s, objects, {"block": block})


def uncover(variant: int = 0, timing: str = "natural") -> BlockWorldAction:
    """Uncover: a cover resting over a block is lifted off and set down beside it.

    Gripped from the side or from above (by its lid). In the arc the travel starts once
    the rim is on its way over the block's top (0.7 s into the rise, nominal: the
    cover's far wall is 9 mm from the block); stepwise, once the rise has ended."""
    v = Variation("uncover", variant, timing)
    block = np.array([0.08 + v.jitter(0.02), v.jitter(0.02), 0.5 * BLOCK_SIZE[2]])
    cover_size = v.tall(COVER_SIZE, *COVER_HEIGHTS, "cover height")
    cover = np.array([block[0], block[1], 0.5 * cover_size[2]])
    s = _reach_and_grip(v, "cover", cover, cover_size, (CLEAR, 0.04, 0.02))
    speed = s.phase("carry")
    rise = BLOCK_SIZE[2] + v.lift(0.02, 0.03, "clearance")
    arc = v.path == ARC
    t0, _ = s.move((0.0, 0.0, rise), 1.2)
    s.move((-0.17 + v.jitter(0.02), 0.0, 0.0), 1.6, at=t0 + 0.7 / speed if arc else None)
    s.move((0.0, 0.0, -rise), 1.5, overlap=0.5 if arc else 0.0)
    _release_and_leave(s, "cover")
    objects = (_hand(v), _table(), SceneObject("cover", OBJECT, cover_size, GREEN, COVER),
               SceneObject("block", OBJECT, BLOCK_SIZE, YELLOW))
    return _action("uncover", v, s, objects, {"cover": cover, "block": block})


KNIFE_SIZE = (0.015, 0.10, 0.03)
BREAD_SIZE = (0.06, 0.05, 0.04)


def _knife_and_bread(v: Variation):
    """Knife and bread, sized by the variant, and the two pieces the bread splits into.

    The pieces part by less than the blade is thick, so that the knife rests on both
    inner edges (on top of them, To) rather than exactly in the gap, where a camera's
    noisy boxes would flip it between "on" and "beside". (A blade that goes on through
    to the table, as on a board, touches the table: another event chain, which no
    variant has; see docs/design.md "Block world".)"""
    knife_size = (KNIFE_SIZE[0], v.extent(0.08, 0.16, KNIFE_SIZE[1], "knife length"),
                  v.extent(0.025, 0.05, KNIFE_SIZE[2], "knife height"))
    bread_size = v.tall(BREAD_SIZE, 0.03, 0.06, "bread height")
    knife = np.array([-0.12 + v.jitter(0.02), v.jitter(0.02), 0.5 * knife_size[2]])
    bread = np.array([0.06 + v.jitter(0.02), knife[1] + v.jitter(0.005), 0.5 * bread_size[2]])
    gap = knife_size[0] - 0.006
    half = (0.5 * (bread_size[0] - gap), bread_size[1], bread_size[2])
    pieces = {"piece_1": bread + np.array([-0.5 * (half[0] + gap), 0, 0]),
              "piece_2": bread + np.array([0.5 * (half[0] + gap), 0, 0])}
    objects = (SceneObject("knife", OBJECT, knife_size, GREY),
               SceneObject("bread", OBJECT, bread_size, BROWN),
               SceneObject("piece_1", OBJECT, half, BROWN), SceneObject("piece_2", OBJECT, half, BROWN))
    return knife, knife_size, bread, bread_size, pieces, objects


def _put_back_or_aside(v: Variation, back, aside) -> tuple[float, float]:
    """Where a tool goes when the work is done: ``back`` where it was taken from, or
    ``aside``, next to the work (the nominal way); the travel (x, y), m. Drawn last of
    the style, so that the draws before it are those of before."""
    travel = v.choice((tuple(back), tuple(aside)), tuple(aside))
    v.note("put-down travel", float(np.hypot(*travel)))
    return travel


def _cut_or_chop(name: str, variant: int, timing: str) -> BlockWorldAction:
    """Shared by cut and chop: take the knife (from the side or from above), split the
    bread, put the knife back where it was or down beside the pieces."""
    v = Variation(name, variant, timing)
    knife, knife_size, bread, bread_size, pieces, objects = _knife_and_bread(v)
    s = _reach_and_grip(v, "knife", knife, knife_size, (CLEAR, 0.022, 0.015))
    on_bread = bread_size[2]                       # knife bottom on the bread's top
    to_bread = (bread[0] - knife[0], bread[1] - knife[1])
    s.phase("carry")
    if name == "cut":
        # over to the bread and down onto it in one arc, then saw back and forth along
        # the blade (a stroke: forth and back) until the bread gives way
        clearance = v.lift(CLEAR, 0.02, "clearance")
        _carry(s, to_bread, on_bread + clearance, clearance, seconds=(1.0, 1.2, 1.2), overlap=0.5)
        s.hold("before sawing", PHASE_PAUSE)
        s.phase("saw")
        length = v.uniform(0.03, 0.05, 0.04, "stroke length")
        for _ in range(v.stroke_count(4)):
            s.move((0.0, length, 0.0), 0.25)
            s.move((0.0, -length, 0.0), 0.25)
        t_split = s.t
    else:
        # over the bread, the blade raised; then one quick blow down onto it, and the
        # bread gives way as the blade lands
        height = v.lift(0.025, 0.035, "blow height")
        _carry(s, to_bread, on_bread + height, 0.0, seconds=(1.1, 1.3, 1.3))
        s.hold("before the blow", PHASE_PAUSE)
        s.phase("blow")
        _, t_split = s.move((0.0, 0.0, -height), 0.3)
    s.hold("after splitting", PHASE_PAUSE)
    # lift the knife off the pieces, move it back or aside and lay it down
    s.phase("put down")
    lift = v.lift(0.02, 0.03, "put-down lift")
    # aside: the knife's far end where the nominal knife's is
    aside = (-0.10, 0.08 - 0.5 * (knife_size[1] - KNIFE_SIZE[1]))
    travel = _put_back_or_aside(v, (-to_bread[0], -to_bread[1]), aside)
    _carry(s, travel, lift, lift + on_bread, seconds=(1.0, 1.2, 1.2), overlap=0.5)
    _release_and_leave(s, "knife")
    rest = {"knife": knife, "bread": bread, **pieces}
    return _action(name, v, s, (_hand(v), _table()) + objects, rest,
                   splits=(Split("bread", t_split, tuple(pieces)),))


def cut(variant: int = 0, timing: str = "natural") -> BlockWorldAction:
    """Cut: a thin knife block saws back and forth on a block until it splits in two."""
    return _cut_or_chop("cut", variant, timing)


def chop(variant: int = 0, timing: str = "natural") -> BlockWorldAction:
    """Chop: the knife comes down on the block in one stroke and splits it."""
    return _cut_or_chop("chop", variant, timing)


STIR_RADIUS = 0.022
STIR_SEGMENTS = 8   # chords per circle, each overlapping the next by half: a smooth circle


def _travel_after(rise: float, travel: float, lift: float, need: float, clear_at: float,
                  margin: float = 0.003) -> float:
    """The least delay (nominal s, in steps of 0.05) of an arc's travel after its rise
    starts for which what is carried is ``need`` + ``margin`` up by the time the travel
    has covered the fraction ``clear_at`` of its length (where a wall begins); both
    min-jerk, ``rise`` and ``travel`` seconds long, the rise ``lift`` high. People lift
    over a wall before they move across it, as much as they must."""
    t = np.linspace(0.0, rise + travel, 600)
    height = lift * min_jerk(t / rise)
    for delay in np.arange(0.0, rise, 0.05):
        past = min_jerk((t - delay) / travel) >= clear_at
        if np.all(height[past] >= need + margin):
            return float(delay)
    return rise


def stir(variant: int = 0, timing: str = "natural") -> BlockWorldAction:
    """Stir: a stick is put into an open container, circled inside it and taken out.

    Gripped from the side or from above (on its top end). A stroke is one circle about
    the bowl's centre, as one smooth motion (overlapping chords)."""
    v = Variation("stir", variant, timing)
    bowl_size = v.tall(v.scale((0.09, 0.09, 0.035)), 0.03, 0.08, "bowl height")
    # long enough to stand in the bowl and be held above its rim
    stick_size = (0.015, 0.015, v.extent(max(0.12, bowl_size[2] + 0.08), 0.20, 0.12, "stick length"))
    stick = np.array([-0.12 + v.jitter(0.02), v.jitter(0.02), 0.5 * stick_size[2]])
    bowl = np.array([0.06 + v.jitter(0.02), stick[1] + v.jitter(0.005), 0.5 * bowl_size[2]])
    inside = 0.012                                  # stick bottom above the table, in the bowl
    # gripped from the side, the hand stays over the bowl's rim while the stick is in it
    lowest = bowl_size[2] + CLEAR - inside
    s = _reach_and_grip(v, "stick", stick, stick_size, (lowest, max(0.05, lowest + 0.015), 0.038))
    lift = bowl_size[2] + v.lift(CLEAR, 0.015, "clearance")
    radius = v.uniform(0.016, 0.024, STIR_RADIUS, "radius")
    s.phase("carry")
    # in the arc the stick moves across once its bottom will pass over the bowl's rim
    into = bowl[0] + radius - stick[0]
    wall = (bowl[0] - 0.5 * bowl_size[0]) - (stick[0] + 0.5 * stick_size[0])
    _carry(s, (into, bowl[1] - stick[1]), lift, lift - inside, seconds=(1.0, 1.2, 1.2),
           overlap=0.5, travel_after=_travel_after(1.0, 1.2, lift, bowl_size[2], wall / into))
    s.hold("before stirring", PHASE_PAUSE)
    s.phase("stir")
    strokes = v.stroke_count(3)
    seg = 0.6 / STIR_SEGMENTS                        # nominal seconds per chord's half
    angles = np.linspace(0.0, 2 * np.pi * strokes, STIR_SEGMENTS * strokes + 1)
    t = s.t
    for a0, a1 in zip(angles[:-1], angles[1:]):
        chord = radius * np.array([np.cos(a1) - np.cos(a0), np.sin(a1) - np.sin(a0), 0.0])
        s.move(chord, 2 * seg, at=t)
        t += seg / s.speed
    s.hold("after stirring", PHASE_PAUSE)
    s.phase("put down")
    travel = _put_back_or_aside(v, (stick[0] - bowl[0] - radius, stick[1] - bowl[1]), (-0.10, -0.02))
    # from the stick's left face to the bowl's left wall, inside
    wall = (bowl[0] + radius - 0.5 * stick_size[0]) - (bowl[0] - 0.5 * bowl_size[0] + WALL)
    rise = lift - inside + 0.01
    _carry(s, travel, rise, lift + 0.01, seconds=(1.0, 1.2, 1.2), overlap=0.5,
           travel_after=_travel_after(1.0, 1.2, rise, bowl_size[2] - inside, wall / -travel[0]))
    _release_and_leave(s, "stick")
    objects = (_hand(v), _table(), SceneObject("stick", OBJECT, stick_size, GREY),
               SceneObject("bowl", OBJECT, bowl_size, ORANGE, CONTAINER))
    return _action("stir", v, s, objects, {"stick": stick, "bowl": bowl})


ACTIONS = {"hide": hide, "cut": cut, "chop": chop, "take_down": take_down,
           "put_on_top": put_on_top, "shake": shake, "lay": lay, "push": push,
           "uncover": uncover, "stir": stir}
