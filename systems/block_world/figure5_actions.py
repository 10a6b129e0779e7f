"""The 35 single-hand actions of the paper's Figure 5 in the block world (issue 15;
docs/design.md, "The 35 actions").

Ten of them are the block world's own (``actions.ACTIONS``: lay, push/pull, stir, shake,
cut, chop, take down, uncover by pick & place, put on top and put over, the hide); the
others are written here the same way: a function ``(variant, timing="natural") ->
BlockWorldAction`` with the variability of ``actions.Variation`` (positions, sizes,
approach, grip, carry, pauses, speeds, distractors). ``FIGURE5`` lists all 35 by the
caption's number; ``ALL_ACTIONS`` maps every name to its function. Each script says what
happens to the objects, as a person would do it; none is sized or timed for the
encoder.
"""
from __future__ import annotations

import numpy as np

from esec_drake.block_world.actions import (
    ACTIONS,
    BLOCK_SIZE,
    BLUE,
    BROWN,
    CLEAR,
    CONTAINER,
    COVER,
    COVER_HEIGHTS,
    COVER_SIZE,
    GRASP_PAUSE,
    GREEN,
    GREY,
    LEAVE,
    LEAVE_SECONDS,
    ORANGE,
    PURPLE,
    RELEASE_PAUSE,
    SIDE,
    TOP,
    WALL,
    YELLOW,
    SceneObject,
    Variation,
    _action,
    _carry,
    _hand,
    _reach,
    _reach_and_grip,
    _release_and_leave,
    _side_grasp,
    _table,
    _top_grasp,
)
from esec_drake.block_world.choreography import Grasp, Split, Submovement
from esec_drake.perception.observations import OBJECT

RED_BROWN = (0.7, 0.3, 0.2, 1)


def _block(v: Variation, name: str, x: float, y: float = 0.0, size=(0.045, 0.045, 0.045),
           heights=(0.035, 0.06), spread: float = 0.02):
    """A block's size and centre resting on the table near (x, y), drawn by the variant."""
    size = v.tall(v.scale(size), *heights, f"{name} height")
    return size, np.array([x + v.jitter(spread), y + v.jitter(spread), 0.5 * size[2]])


def _slide(v: Variation, s, delta, seconds: float, label: str = "push"):
    """The hand (with what it holds) slides ``delta`` along the table in one motion."""
    s.phase(label)
    s.move((*delta, 0.0), seconds)


def pick_and_place(variant: int = 0, timing: str = "natural"):
    """Pick & place: a block is lifted off the table, carried and set down elsewhere on
    it. Gripped from the side or from above."""
    v = Variation("pick_and_place", variant, timing)
    size, block = _block(v, "block", -0.08)
    s = _reach_and_grip(v, "block", block, size, (CLEAR, 0.022, 0.015))
    s.phase("carry")
    lift = v.lift(0.02, 0.03, "lift")
    _carry(s, (0.16 + v.jitter(0.03), v.jitter(0.04)), lift, lift)
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, PURPLE))
    return _action("pick_and_place", v, s, objects, {"block": block})


def push_together(variant: int = 0, timing: str = "natural"):
    """Push together: a block is slid along the table until it meets another."""
    v = Variation("push_together", variant, timing)
    size, block = _block(v, "block", -0.08)
    other_size, other = _block(v, "other", 0.0)
    gap = v.uniform(0.05, 0.12, 0.08, "gap")
    other[0] = block[0] + 0.5 * (size[0] + other_size[0]) + gap
    other[1] = block[1] + v.jitter(0.008)
    s = _reach_and_grip(v, "block", block, size, (CLEAR, 0.022, 0.015))
    _slide(v, s, (gap - v.uniform(0.0, 0.003, 0.001), 0.0), 2.2)
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, ORANGE),
               SceneObject("other", OBJECT, other_size, YELLOW))
    return _action("push_together", v, s, objects, {"block": block, "other": other})


def push_apart(variant: int = 0, timing: str = "natural"):
    """Push apart: of two blocks side by side, touching, one is slid away from the other
    (the hand on its outer side, drawing it along the table)."""
    v = Variation("push_apart", variant, timing)
    size, block = _block(v, "block", -0.05)
    other_size, other = _block(v, "other", 0.0)
    other[0] = block[0] + 0.5 * (size[0] + other_size[0]) + v.uniform(0.0, 0.003, 0.0)
    other[1] = block[1] + v.jitter(0.008)
    s = _reach_and_grip(v, "block", block, size, (CLEAR, 0.022, 0.015), top=True)
    _slide(v, s, (-(0.07 + v.uniform(0.0, 0.06, 0.03)), v.jitter(0.02)), 2.2)
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, ORANGE),
               SceneObject("other", OBJECT, other_size, YELLOW))
    return _action("push_apart", v, s, objects, {"block": block, "other": other})


def push_from_x_to_y(variant: int = 0, timing: str = "natural"):
    """Push from x to y: a block standing against a lower one behind it is slid along
    the table, away from it, until it meets another, also lower. The hand presses on the
    block's top (a hand beside it would brush the block behind, being the larger)."""
    v = Variation("push_from_x_to_y", variant, timing)
    size, block = _block(v, "block", -0.10, size=(0.045, 0.045, 0.06), heights=(0.05, 0.07))
    low = (0.045, 0.045, 0.03)
    x_size, x = _block(v, "x", 0.0, size=low, heights=(0.02, size[2] - 0.02))
    y_size, y = _block(v, "y", 0.0, size=low, heights=(0.02, size[2] - 0.02))
    # x behind the block, its front face on the block's back face
    x[0] = block[0] + v.jitter(0.01)
    x[1] = block[1] + 0.5 * (size[1] + x_size[1]) + v.uniform(0.0, 0.002, 0.0)
    travel = v.uniform(0.10, 0.16, 0.13, "travel")
    y[0] = block[0] + travel + 0.5 * (size[0] + y_size[0]) + v.uniform(0.0, 0.003, 0.001)
    y[1] = block[1] + v.jitter(0.01)
    v.carry_path()
    v.grip, v.grip_height = TOP, float(size[2])
    s = _reach(v, _top_grasp(block, size, v.hand))
    s.hold("grasp", GRASP_PAUSE, grasp="block")
    _slide(v, s, (travel, 0.0), 2.6)
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, ORANGE),
               SceneObject("x", OBJECT, x_size, YELLOW), SceneObject("y", OBJECT, y_size, GREEN))
    return _action("push_from_x_to_y", v, s, objects, {"block": block, "x": x, "y": y})


def put_inside(variant: int = 0, timing: str = "natural"):
    """Put inside: a block is taken by its top, carried over an open container and let
    down into it, to its floor; the hand rises out of the container and leaves."""
    v = Variation("put_inside", variant, timing)
    size, block = _block(v, "block", -0.10, size=(0.04, 0.04, 0.035), heights=(0.025, 0.04))
    bowl_size = v.tall(v.scale((0.13, 0.13, 0.06)), size[2] + 0.02, 0.08, "bowl height")
    bowl = np.array([0.08 + v.jitter(0.02), block[1] + v.jitter(0.01), 0.5 * bowl_size[2]])
    v.carry_path()
    v.grip, v.grip_height = TOP, float(size[2])
    grasp = _top_grasp(block, size, v.hand)
    s = _reach(v, grasp)
    s.hold("grasp", GRASP_PAUSE, grasp="block")
    s.phase("carry")
    floor = 0.006                                       # the container's bottom wall
    lift = bowl_size[2] + v.lift(CLEAR, 0.02, "clearance")
    _carry(s, (bowl[0] - block[0], bowl[1] - block[1]), lift, lift - floor)
    s.hold("release", RELEASE_PAUSE, release="block")
    s.phase("leave")
    s.move((0.0, 0.0, bowl_size[2] + 0.02), 1.0)        # out of the container first
    s.move(LEAVE, LEAVE_SECONDS, overlap=0.4)
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, YELLOW),
               SceneObject("bowl", OBJECT, bowl_size, ORANGE, CONTAINER))
    return _action("put_inside", v, s, objects, {"block": block, "bowl": bowl})


def poke(variant: int = 0, timing: str = "natural"):
    """Poke: the hand comes to a block, presses on it for a moment and draws back;
    the block does not move. From the side or from above."""
    v = Variation("poke", variant, timing)
    size, block = _block(v, "block", -0.02, size=(0.05, 0.05, 0.05), heights=(0.03, 0.07))
    v.carry_path()
    v.grip = v.choice((SIDE, TOP), SIDE)
    if v.grip == SIDE:
        v.grip_height = v.uniform(CLEAR, 0.022, 0.015)
        touch = _side_grasp(block, size, v.grip_height, v.hand)
        back = np.array([-v.uniform(0.03, 0.08, 0.05), 0.0, 0.0])
    else:
        v.grip_height = float(size[2])
        touch = _top_grasp(block, size, v.hand)
        back = np.array([0.0, 0.0, v.uniform(0.03, 0.08, 0.05)])
    s = _reach(v, touch)
    s.hold("press", v.uniform(0.3, 0.8, 0.5, "press"))
    s.phase("draw back")
    s.move(back, 0.6)
    s.phase("leave")
    s.move(LEAVE, LEAVE_SECONDS, overlap=0.2)
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, GREEN))
    return _action("poke", v, s, objects, {"block": block})


def knead(variant: int = 0, timing: str = "natural"):
    """Knead: the hand presses down on a soft block again and again, lifting off it a
    little between two presses (2-6 of them); the block stays where it is."""
    v = Variation("knead", variant, timing)
    size, dough = _block(v, "dough", -0.02, size=(0.07, 0.06, 0.04), heights=(0.03, 0.05))
    v.carry_path()
    v.grip, v.grip_height = TOP, float(size[2])
    top = _top_grasp(dough, size, v.hand)
    s = _reach(v, top)
    s.phase("knead")
    lift = v.uniform(0.015, 0.04, 0.025, "knead lift")
    presses = v.stroke_count(3)
    for k in range(presses):
        s.hold(f"press {k + 1}", v.uniform(0.25, 0.6, 0.4))
        if k < presses - 1:
            s.move((0.0, 0.0, lift), 0.35)
            s.move((0.0, 0.0, -lift), 0.35)
    s.phase("leave")
    s.move(LEAVE, LEAVE_SECONDS)
    objects = (_hand(v), _table(), SceneObject("dough", OBJECT, size, RED_BROWN))
    return _action("knead", v, s, objects, {"dough": dough})


def push_on_top(variant: int = 0, timing: str = "natural"):
    """Push on top: a block is slid along the table and up onto a low, flat one (a
    board or a book 0.5-2.5 cm high, a step the hand lifts it over), where it stays."""
    v = Variation("push_on_top", variant, timing)
    size, block = _block(v, "block", -0.10)
    board_size = (v.uniform(0.10, 0.14, 0.12, "board length"), 0.10,
                  v.uniform(0.005, 0.025, 0.02, "board height"))
    gap = v.uniform(0.02, 0.06, 0.04, "gap")
    board = np.array([block[0] + 0.5 * size[0] + gap + 0.5 * board_size[0],
                      block[1] + v.jitter(0.01), 0.5 * board_size[2]])
    h = board_size[2]
    s = _reach_and_grip(v, "block", block, size, (h + CLEAR, h + 0.022, h + 0.015))
    s.phase("push")
    # along the table to the board's edge, a ramp's worth up onto it, on along its top
    s.move((gap, 0.0, 0.0), 1.2)
    s.move((0.03, 0.0, board_size[2]), 0.5, overlap=0.15)
    s.move((v.uniform(0.02, 0.05, 0.03), 0.0, 0.0), 0.8, overlap=0.15)
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, ORANGE),
               SceneObject("board", OBJECT, board_size, BROWN))
    return _action("push_on_top", v, s, objects, {"block": block, "board": board})


def push_down(variant: int = 0, timing: str = "natural"):
    """Push down: a block on a larger one is slid off its edge and falls onto the table
    beside it (it leaves the hand as it tips over the edge)."""
    v = Variation("push_down", variant, timing)
    base_size = v.tall(v.scale((0.08, 0.08, 0.05)), 0.03, 0.07, "base height")
    base = np.array([0.0 + v.jitter(0.02), v.jitter(0.02), 0.5 * base_size[2]])
    size = v.tall(v.scale((0.04, 0.04, 0.04)), 0.03, 0.05, "block height")
    block = base + np.array([-0.5 * (base_size[0] - size[0]) + 0.005, 0.0,
                             0.5 * (base_size[2] + size[2])])
    h = base_size[2]
    s = _reach_and_grip(v, "block", block, size, (h + CLEAR, h + 0.022, h + 0.015), top=False)
    s.phase("push")
    # until its centre is past the edge: then it tips off, out of the hand, and falls
    past = v.uniform(0.003, 0.012, 0.006, "past the edge")
    over = base_size[0] - 0.005 - 0.5 * size[0] + past
    _, t_off = s.move((over, 0.0, 0.0), 2.2)
    s.let_go()
    fall = v.uniform(0.3, 0.45, 0.35, "fall seconds")
    off = 0.5 * size[0] + 0.004                       # clear of the edge, then down
    drifts = {"block": [Submovement(t_off, t_off + 0.15, (off, 0.0, 0.0)),
                        Submovement(t_off + 0.1, t_off + fall, (0.01, 0.0, -h))]}
    s.hold("watch", v.uniform(0.2, 0.8, 0.4))
    s.phase("leave")
    s.move(LEAVE, LEAVE_SECONDS)
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, YELLOW),
               SceneObject("base", OBJECT, base_size, ORANGE))
    return _action("push_down", v, s, objects, {"block": block, "base": base}, drifts=drifts)


def hit_flick(variant: int = 0, timing: str = "natural"):
    """Hit / flick: the hand strikes a block from the side, following through for a
    moment (50-100 ms in contact), and the block slides on alone across the table and
    stops; the hand stops where it struck and leaves."""
    v = Variation("hit_flick", variant, timing)
    size, block = _block(v, "block", -0.06)
    v.carry_path()
    v.grip, v.grip_height = SIDE, v.uniform(CLEAR, 0.022, 0.015)
    touch = _side_grasp(block, size, v.grip_height, v.hand)
    start = touch - np.array([0.06, 0.0, 0.0])
    s = _reach(v, start)                             # comes in to strike from 6 cm
    s.phase("strike")
    contact = v.uniform(0.05, 0.1, 0.07, "contact")
    s.move((0.06, 0.0, 0.0), 0.35)                   # the strike (a reach, to rest)
    follow = v.uniform(0.015, 0.03, 0.02, "follow through")
    s.take("block")                                  # the block moves with the hand ...
    s.move((follow, 0.0, 0.0), contact * s.speed)    # ... while it follows through
    s.let_go()
    slide = v.uniform(0.06, 0.14, 0.10, "slide")
    glide = v.uniform(0.6, 1.2, 0.9, "glide seconds")
    drifts = {"block": [Submovement(s.t, s.t + glide, (slide, 0.0, 0.0), "glide")]}
    s.hold("after the hit", v.uniform(0.3, 0.9, 0.5))
    s.phase("leave")
    s.move(LEAVE, LEAVE_SECONDS)
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, ORANGE))
    return _action("hit_flick", v, s, objects, {"block": block}, drifts=drifts)


def uncover_by_push(variant: int = 0, timing: str = "natural"):
    """Uncover by push: a cover resting over a block is slid along the table off it,
    until the block stands free beside it."""
    v = Variation("uncover_by_push", variant, timing)
    block = np.array([0.06 + v.jitter(0.02), v.jitter(0.02), 0.5 * BLOCK_SIZE[2]])
    cover_size = v.tall(COVER_SIZE, *COVER_HEIGHTS, "cover height")
    cover = np.array([block[0], block[1], 0.5 * cover_size[2]])
    s = _reach_and_grip(v, "cover", cover, cover_size, (CLEAR, 0.04, 0.02))
    travel = COVER_SIZE[0] + BLOCK_SIZE[0] / 2 + v.uniform(0.01, 0.05, 0.02, "beyond")
    _slide(v, s, (-travel, v.jitter(0.01)), 2.6)
    _release_and_leave(s, "cover")
    objects = (_hand(v), _table(), SceneObject("cover", OBJECT, cover_size, GREEN, COVER),
               SceneObject("block", OBJECT, BLOCK_SIZE, YELLOW))
    return _action("uncover_by_push", v, s, objects, {"cover": cover, "block": block})


def break_rip_off(variant: int = 0, timing: str = "natural"):
    """Break / rip off: the hand grips the top of one object and pulls until the top
    breaks away; it carries the broken-off part aside and sets it down on the table.
    The object (one box) is destroyed (X) as it breaks, and its two parts appear: the
    one in the hand and the one left standing."""
    v = Variation("break_rip_off", variant, timing)
    base_size = v.tall(v.scale((0.07, 0.07, 0.05)), 0.03, 0.07, "base height")
    part_size = v.tall((base_size[0], base_size[1], 0.03), 0.02, 0.05, "part height")
    whole_size = (base_size[0], base_size[1], base_size[2] + part_size[2])
    whole = np.array([0.02 + v.jitter(0.02), v.jitter(0.02), 0.5 * whole_size[2]])
    base = np.array([whole[0], whole[1], 0.5 * base_size[2]])
    part = np.array([whole[0], whole[1], base_size[2] + 0.5 * part_size[2]])
    h = base_size[2]
    s = _reach_and_grip(v, "whole", whole, whole_size, (h + CLEAR, h + 0.015, h + 0.01))
    s.phase("rip")
    s.hold("pull", v.uniform(0.3, 0.9, 0.5))          # pulling hard before it gives way
    t_break = s.t
    s.let_go()
    s.take("part")
    s.move((0.0, 0.0, v.uniform(0.015, 0.03, 0.02)), 0.2)   # it comes away at once
    s.phase("carry")
    lift = v.lift(0.02, 0.03, "lift")
    _carry(s, (-0.14 + v.jitter(0.02), v.jitter(0.02)), lift, lift + h + 0.02)
    _release_and_leave(s, "part")
    objects = (_hand(v), _table(), SceneObject("whole", OBJECT, whole_size, BROWN),
               SceneObject("part", OBJECT, part_size, RED_BROWN),
               SceneObject("base", OBJECT, base_size, BROWN))
    return _action("break_rip_off", v, s, objects, {"whole": whole, "part": part, "base": base},
                   splits=(Split("whole", t_break, ("part", "base")),))


def take_and_invert(variant: int = 0, timing: str = "natural"):
    """Take & invert: a tall block (a bottle) is gripped at mid-height from the side,
    lifted, turned upside down in the air (half a turn about the hand) and set down
    where it was. A box turned by half a turn has the box it had: only the lift and the
    turn in the air are seen."""
    v = Variation("take_and_invert", variant, timing)
    size, block = _block(v, "block", -0.02, size=(0.045, 0.045, 0.11), heights=(0.10, 0.14))
    mid = max(CLEAR, 0.5 * size[2] - 0.5 * v.hand[2])    # the hand's bottom, centred
    s = _reach_and_grip(v, "block", block, size, (mid, mid + 1e-9, mid), top=False)
    s.phase("lift")
    # turned about the hand's centre, the block's far corners sweep a circle below it
    r = 0.5 * (size[0] + v.hand[0])
    sweep = np.hypot(r + 0.5 * size[0], 0.5 * size[2])
    hand_z = mid + 0.5 * v.hand[2]
    lift = max(0.0, sweep - hand_z) + v.lift(CLEAR, 0.02, "turn clearance")
    s.move((0.0, 0.0, lift), 1.0)
    s.phase("invert")
    s.turn((0.0, np.pi, 0.0), v.uniform(1.0, 2.0, 1.4, "turn seconds"))
    s.phase("put down")
    # half a turn puts the block on the hand's other side, as high as before when the
    # grip was centred: the hand moves across to set it back where it was
    dz = block[2] - hand_z
    s.move((2 * r, 0.0, -lift + 2 * dz), 1.2)
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, PURPLE))
    return _action("take_and_invert", v, s, objects, {"block": block})


def lever(variant: int = 0, timing: str = "natural"):
    """Lever: a flat bar on the table is taken by one end, its other end slid under a
    block's edge and the bar tipped up, so that the block lifts off the table on it; the
    bar is lowered again, drawn out and set down."""
    v = Variation("lever", variant, timing)
    bar_size = (v.uniform(0.12, 0.18, 0.15, "bar length"), 0.03, 0.01)
    bar = np.array([-0.14 + v.jitter(0.02), v.jitter(0.01), 0.5 * bar_size[2]])
    size, block = _block(v, "block", 0.0, size=(0.05, 0.05, 0.05), heights=(0.03, 0.06))
    block[0] = bar[0] + 0.5 * bar_size[0] + 0.05 + 0.5 * size[0]
    block[1] = bar[1]
    v.carry_path()
    v.grip, v.grip_height = TOP, float(bar_size[2])
    end = bar + np.array([-0.5 * bar_size[0] + 0.5 * v.hand[0], 0.0, 0.0])
    s = _reach(v, _top_grasp(end, (v.hand[0], bar_size[1], bar_size[2]), v.hand))
    s.hold("grasp", GRASP_PAUSE, grasp="bar")
    s.phase("slide under")
    under = 0.05 + v.uniform(0.01, 0.02, 0.015, "under")   # the bar's tip under the block
    s.move((under, 0.0, 0.0), 1.2)
    s.phase("lever")
    t0 = s.t
    raise_by = v.uniform(0.015, 0.03, 0.02, "lever lift")
    s.move((0.0, 0.0, raise_by), 0.8)                  # the bar (and the block on it) rise
    s.hold("hold up", v.uniform(0.3, 1.0, 0.5))
    _, t1 = s.move((0.0, 0.0, -raise_by), 0.8)
    s.grasps.append(Grasp("block", t0, t1))            # the block rides on the bar's tip
    s.phase("draw out")
    s.move((-under, 0.0, 0.0), 1.0)
    _release_and_leave(s, "bar")
    objects = (_hand(v), _table(), SceneObject("bar", OBJECT, bar_size, GREY),
               SceneObject("block", OBJECT, size, YELLOW))
    return _action("lever", v, s, objects, {"bar": bar, "block": block})


def _take_tool(v: Variation, name: str, tool, tool_size, grasp, target, target_size):
    """Take a stick-like tool standing on the table at ``tool`` by its top (the hand's
    centre at ``grasp``) and carry it over ``target``, its tip set on the target's top."""
    v.carry_path()
    v.grip, v.grip_height = TOP, float(tool_size[2])
    s = _reach(v, grasp)
    s.hold("grasp", GRASP_PAUSE, grasp=name)
    s.phase("carry")
    lift = target_size[2] + v.lift(CLEAR, 0.02, "clearance")
    _carry(s, (target[0] - tool[0], target[1] - tool[1]), lift, lift - target_size[2])
    return s


def _put_tool_down(v: Variation, s, name: str, target_size):
    """Lift the tool off the target, put it down aside on the table and leave."""
    s.phase("put down")
    back = v.lift(0.02, 0.03, "put-down lift")
    _carry(s, (-0.10 + v.jitter(0.02), -0.05 + v.jitter(0.02)), back, back + target_size[2])
    _release_and_leave(s, name)


def _tool_on(v: Variation, name: str, tool_size, target, target_size, strokes_len, seconds):
    """Take a stick-like tool standing on the table by its top, set its tip on
    ``target``'s top, move it there in strokes (each ``strokes_len`` (dx, dy) forth and
    back), lift it off and put it down aside."""
    tool = np.array([-0.14 + v.jitter(0.02), v.jitter(0.02), 0.5 * tool_size[2]])
    s = _take_tool(v, name, tool, tool_size, _top_grasp(tool, tool_size, v.hand), target,
                   target_size)
    s.hold("before the strokes", v.uniform(0.1, 0.6, 0.3))
    s.phase("strokes")
    for _ in range(v.stroke_count(3)):
        s.move((*strokes_len, 0.0), seconds)
        s.move((-strokes_len[0], -strokes_len[1], 0.0), seconds)
    s.hold("after the strokes", v.uniform(0.1, 0.6, 0.3))
    _put_tool_down(v, s, name, target_size)
    return s, tool


def scratch(variant: int = 0, timing: str = "natural"):
    """Scratch: a stick is taken, its tip set on a block and scraped back and forth over
    its top (2-6 strokes), then put down aside."""
    v = Variation("scratch", variant, timing)
    stick_size = (0.012, 0.012, v.extent(0.10, 0.16, 0.12, "stick length"))
    board_size = v.tall(v.scale((0.10, 0.08, 0.03)), 0.02, 0.05, "board height")
    board = np.array([0.08 + v.jitter(0.02), v.jitter(0.02), 0.5 * board_size[2]])
    length = v.uniform(0.02, 0.04, 0.03, "stroke length")
    s, stick = _tool_on(v, "stick", stick_size, board, board_size, (0.0, length), 0.3)
    objects = (_hand(v), _table(), SceneObject("stick", OBJECT, stick_size, GREY),
               SceneObject("board", OBJECT, board_size, BROWN))
    return _action("scratch", v, s, objects, {"stick": stick, "board": board})


def draw(variant: int = 0, timing: str = "natural"):
    """Draw: a pencil is taken, its tip set on a sheet of paper lying on the table and
    drawn over it in strokes (2-6), then put down aside. The sheet is a few millimetres
    thin: the pencil's tip is as near the table as it is to the paper."""
    v = Variation("draw", variant, timing)
    pencil_size = (0.01, 0.01, v.extent(0.12, 0.18, 0.15, "pencil length"))
    paper_size = (v.uniform(0.14, 0.2, 0.16, "paper width"), 0.12,
                  v.uniform(0.001, 0.004, 0.002, "paper thickness"))
    paper = np.array([0.08 + v.jitter(0.02), v.jitter(0.02), 0.5 * paper_size[2]])
    length = v.uniform(0.03, 0.06, 0.04, "stroke length")
    s, pencil = _tool_on(v, "pencil", pencil_size, paper, paper_size, (length, 0.0), 0.35)
    objects = (_hand(v), _table(), SceneObject("pencil", OBJECT, pencil_size, BLUE),
               SceneObject("paper", OBJECT, paper_size, (0.95, 0.95, 0.9, 1)))
    return _action("draw", v, s, objects, {"pencil": pencil, "paper": paper})


def bore_rub_rotate(variant: int = 0, timing: str = "natural"):
    """Bore / rub / rotate: a stick (a drill) is taken, set upright on a block and
    turned about its own axis there (a quarter to two turns), then lifted off and put
    down aside. It does not move across the block."""
    v = Variation("bore_rub_rotate", variant, timing)
    drill_size = (0.014, 0.014, v.extent(0.10, 0.16, 0.12, "drill length"))
    block_size = v.tall(v.scale((0.08, 0.08, 0.04)), 0.03, 0.06, "block height")
    block = np.array([0.08 + v.jitter(0.02), v.jitter(0.02), 0.5 * block_size[2]])
    drill = np.array([-0.14 + v.jitter(0.02), v.jitter(0.02), 0.5 * drill_size[2]])
    # the hand centred on the drill's axis: turning, it turns the drill about that axis
    grasp = drill + np.array([0.0, 0.0, 0.5 * (drill_size[2] + v.hand[2])])
    s = _take_tool(v, "drill", drill, drill_size, grasp, block, block_size)
    s.phase("turn")
    s.turn((0.0, 0.0, v.uniform(0.5 * np.pi, 4 * np.pi, np.pi, "turn")), 1.6)
    _put_tool_down(v, s, "drill", block_size)
    objects = (_hand(v), _table(), SceneObject("drill", OBJECT, drill_size, GREY),
               SceneObject("block", OBJECT, block_size, BROWN))
    return _action("bore_rub_rotate", v, s, objects, {"drill": drill, "block": block})


def _pour_script(name: str, variant: int, timing: str, into_cup: bool, lift=None):
    """The pour's script (see ``_pour``) with the cup lifted ``lift`` above the landing
    place's top (the table, or the other cup's rim; None: the variant's draw):
    (variant, script, objects, rest, when the liquid leaves the cup, the landing place's
    top, the other cup's centre)."""
    v = Variation(name, variant, timing)
    cup_size = v.tall(v.scale((0.06, 0.06, 0.07)), 0.06, 0.09, "cup height")
    cup = np.array([-0.10 + v.jitter(0.02), v.jitter(0.02), 0.5 * cup_size[2]])
    liquid_size = (cup_size[0] - 0.016, cup_size[1] - 0.016, 0.035)
    liquid = np.array([cup[0], cup[1], cup_size[2] + 0.015 - 0.5 * liquid_size[2]])
    target_size = v.tall(v.scale((0.11, 0.11, 0.05)), 0.04, 0.07, "target cup height")
    target = np.array([0.10 + v.jitter(0.02), cup[1] + v.jitter(0.01), 0.5 * target_size[2]])
    s = _reach_and_grip(v, "cup", cup, cup_size, (CLEAR, 0.025, 0.015), top=False)
    t_grab = s.held[1]
    s.phase("carry")
    floor = target_size[2] if into_cup else 0.0
    drawn = v.lift(0.06, 0.08, "lift")
    up = (drawn if lift is None else lift) + floor
    # over to beside the landing place: the cup's rim a little short of it
    over = target[0] - cup[0] - 0.5 * cup_size[0] - v.uniform(0.0, 0.02, 0.01)
    _carry(s, (over, target[1] - cup[1]), up, 0.0)
    s.phase("tip")
    t0, t1 = s.turn((0.0, np.radians(110), 0.0), v.uniform(0.8, 1.6, 1.0, "tip seconds"))
    t_out = t0 + 0.75 * (t1 - t0)      # past level: the liquid runs out
    s.grasps.append(Grasp("liquid", t_grab, t_out))
    s.hold("pouring", v.uniform(0.5, 1.2, 0.8))
    s.phase("tip back")
    s.turn((0.0, -np.radians(110), 0.0), 1.0)
    s.phase("put down")
    s.move((-over, 0.0, -up), 1.6)
    _release_and_leave(s, "cup")
    objects = (_hand(v), _table(), SceneObject("cup", OBJECT, cup_size, BLUE, CONTAINER),
               SceneObject("liquid", OBJECT, liquid_size, (0.3, 0.5, 0.9, 1)))
    rest = {"cup": cup, "liquid": liquid}
    if into_cup:
        objects += (SceneObject("target", OBJECT, target_size, ORANGE, CONTAINER),)
        rest["target"] = target
    return v, s, objects, rest, t_out, floor, target


def _pour(name: str, variant: int, timing: str, into_cup: bool, together: bool):
    """The four pours: a cup holding a heap of "liquid" (a block standing a little above
    its rim, so a camera sees it) is taken from the side, lifted, carried to beside where
    it is poured and tipped (110 degrees) towards there; past level the liquid runs out
    and comes to rest on the ground beside or in a second, wider cup (where a camera
    no longer sees it); the cup is turned back, set down and let go. v1 (``together``
    False): the cup is held 4-8 cm above the landing place; the liquid leaves it, falls
    and lands. v2: the cup is held low (its lowest corner 1.5 cm above the landing
    place), the liquid runs down from its mouth until it reaches the landing place while
    it still touches the cup, and then moves off the cup onto (or into) it."""
    v, s, objects, rest, t_out, floor, target = _pour_script(name, variant, timing, into_cup)
    boxes = lambda script: script.choreography(objects, rest).boxes(["liquid", "cup"], t_out)
    liquid, cup = boxes(s)
    drawn = dict(v.style().motion)["lift"]
    gap = v.uniform(0.04, 0.08, 0.05, "fall height")
    # the same variant again, the cup lifted so that the pour starts where it should
    lift = drawn + ((floor + 0.015 - cup[2]) if together else (floor + gap - liquid[2]))
    v, s, objects, rest, t_out, floor, target = _pour_script(name, variant, timing,
                                                             into_cup, lift)
    liquid, cup = boxes(s)
    # drawn again and unused: this second pass's later draws must be the first pass's
    v.uniform(0.04, 0.08, 0.05, "fall height")
    centre = 0.5 * (liquid[:3] + liquid[3:])
    width = liquid[3] - liquid[0]
    if into_cup:   # onto the other cup's floor, in its middle
        away, rest_z = target[0] - centre[0], WALL
    else:          # on the table, clear of the cup as it turns back
        away, rest_z = width + v.uniform(0.04, 0.07, 0.05, "landing"), 0.0
    fall = v.uniform(0.3, 0.5, 0.4, "fall seconds")
    if together:   # down from the mouth to the landing place's top, then off the cup
        reach = floor + 0.004 - liquid[2]
        moves = [Submovement(t_out, t_out + fall, (0.0, 0.0, reach)),
                 Submovement(t_out + fall, t_out + fall + 0.4,
                             (away, 0.0, rest_z - floor - 0.004 if into_cup else -0.004))]
    else:          # out of the mouth first, then down
        moves = [Submovement(t_out, t_out + 0.15, (0.02, 0.0, 0.0)),
                 Submovement(t_out + 0.1, t_out + 0.1 + fall,
                             (away - 0.02, 0.0, rest_z - liquid[2]))]
    return _action(name, v, s, objects, rest, drifts={"liquid": moves})


def pour_to_ground_v1(variant: int = 0, timing: str = "natural"):
    """Pour to ground (v1): the liquid leaves the cup, then touches the ground."""
    return _pour("pour_to_ground_v1", variant, timing, into_cup=False, together=False)


def pour_to_ground_v2(variant: int = 0, timing: str = "natural"):
    """Pour to ground (v2): the liquid touches the ground while it still touches the cup."""
    return _pour("pour_to_ground_v2", variant, timing, into_cup=False, together=True)


def pour_to_cup_v1(variant: int = 0, timing: str = "natural"):
    """Pour to cup (v1): the liquid leaves the cup, then lands in another."""
    return _pour("pour_to_cup_v1", variant, timing, into_cup=True, together=False)


def pour_to_cup_v2(variant: int = 0, timing: str = "natural"):
    """Pour to cup (v2): the liquid reaches the other cup while it still touches the first."""
    return _pour("pour_to_cup_v2", variant, timing, into_cup=True, together=True)


def push_over(variant: int = 0, timing: str = "natural"):
    """Push over: the hand pushes a tall block standing on the table high on its side
    until it tips over its far bottom edge; it falls onto its side on the table (a
    quarter turn) while the hand stays where it pushed, then leaves."""
    v = Variation("push_over", variant, timing)
    size, block = _block(v, "block", -0.04, size=(0.035, 0.04, 0.12), heights=(0.10, 0.16))
    v.carry_path()
    v.grip = SIDE
    v.grip_height = v.uniform(0.6, 0.8, 0.7, "push height") * size[2] - 0.5 * v.hand[2]
    touch = _side_grasp(block, size, v.grip_height, v.hand)
    s = _reach(v, touch)
    s.hold("grasp", v.uniform(0.2, 0.6, 0.3), grasp="block")
    s.phase("push")
    tilt = v.uniform(0.01, 0.02, 0.015, "push")       # tipping it past its balance
    s.move((tilt, 0.0, 0.0), 0.4)
    t0 = s.t
    s.let_go()
    fall = v.uniform(0.4, 0.7, 0.5, "fall seconds")
    # a quarter turn about its far bottom edge: the centre goes round that edge
    w, h = size[0], size[2]
    pivot_to_centre = lambda a: np.array([-0.5 * w * np.cos(a) + 0.5 * h * np.sin(a), 0.0,
                                          0.5 * w * np.sin(a) + 0.5 * h * np.cos(a)])
    angles = 0.5 * np.pi * np.linspace(0.0, 1.0, 9)
    points = [pivot_to_centre(a) for a in angles]
    step = fall / (len(angles) - 1)
    drifts = {"block": [Submovement(t0 + k * step, t0 + (k + 1) * step,
                                    tuple(points[k + 1] - points[k]))
                        for k in range(len(angles) - 1)]}
    turns = {"block": [Submovement(t0, t0 + fall, (0.0, 0.5 * np.pi, 0.0))]}
    s.hold("watch", v.uniform(0.3, 0.9, 0.5))
    s.phase("leave")
    s.move(LEAVE, LEAVE_SECONDS)
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, GREEN))
    return _action("push_over", v, s, objects, {"block": block}, drifts=drifts, turns=turns)


def squash(variant: int = 0, timing: str = "natural"):
    """Squash: the hand comes down on a soft block from above and presses it flat; the
    block as it was is gone (destroyed, X) and a flat one lies in its place; the hand
    lifts off and leaves."""
    v = Variation("squash", variant, timing)
    size, soft = _block(v, "soft", -0.02, size=(0.05, 0.05, 0.05), heights=(0.04, 0.07))
    flat_size = (size[0] * 1.4, size[1] * 1.4, v.uniform(0.01, 0.02, 0.015, "flat height"))
    flat = np.array([soft[0], soft[1], 0.5 * flat_size[2]])
    v.carry_path()
    v.grip, v.grip_height = TOP, float(size[2])
    top = _top_grasp(soft, size, v.hand)
    s = _reach(v, top)
    s.hold("press", v.uniform(0.2, 0.6, 0.3))
    s.phase("squash")
    press = v.uniform(0.4, 0.9, 0.6, "squash seconds")
    _, t_flat = s.move((0.0, 0.0, flat_size[2] - size[2]), press)
    s.hold("hold down", v.uniform(0.2, 0.8, 0.4))
    s.phase("lift off")
    s.move((0.0, 0.0, 0.05), 0.6)
    s.phase("leave")
    s.move(LEAVE, LEAVE_SECONDS, overlap=0.2)
    objects = (_hand(v), _table(), SceneObject("soft", OBJECT, size, RED_BROWN),
               SceneObject("flat", OBJECT, flat_size, RED_BROWN))
    # the block gives way as the hand comes down: flat by the end of the press
    return _action("squash", v, s, objects, {"soft": soft, "flat": flat},
                   splits=(Split("soft", t_flat - 0.3 / s.speed, ("flat",)),))


def rotate_align(variant: int = 0, timing: str = "natural"):
    """Rotate-align: a long block lying askew beside another is turned about the
    vertical (by 25-60 degrees) with the hand on its top until it lies square to the
    other, and slid the last few millimetres against it."""
    v = Variation("rotate_align", variant, timing)
    size, block = _block(v, "block", -0.06, size=(0.10, 0.035, 0.04), heights=(0.035, 0.05))
    angle = v.uniform(np.radians(25), np.radians(60), np.radians(40), "angle")
    v.carry_path()
    v.grip, v.grip_height = TOP, float(size[2])
    # the hand on the block's middle: turning it, it turns the block about its centre
    hand_at = block + np.array([0.0, 0.0, 0.5 * (size[2] + v.hand[2])])
    s = _reach(v, hand_at)
    s.hold("grasp", GRASP_PAUSE, grasp="block")
    s.phase("turn")
    # the block starts askew by ``angle`` (its own initial turn), the hand turns it back
    s.turn((0.0, 0.0, -angle), v.uniform(1.0, 1.8, 1.4, "turn seconds"))
    # the other block, lower (the hand on top passes over it), clear of the block askew;
    # square now, the block is slid the rest of the way against it
    other_size, other = _block(v, "other", 0.0, size=(0.12, 0.05, 0.015), heights=(0.012, 0.02))
    askew = 0.5 * (size[0] * np.sin(angle) + size[1] * np.cos(angle))
    clear = v.uniform(0.008, 0.02, 0.012, "clearance")
    other[0] = block[0] + v.jitter(0.01)
    other[1] = block[1] + askew + clear + 0.5 * other_size[1]
    gap = askew + clear - 0.5 * size[1]
    s.phase("align")
    s.move((0.0, gap - v.uniform(0.0, 0.003, 0.001), 0.0), 0.8)
    _release_and_leave(s, "block")
    objects = (_hand(v), _table(), SceneObject("block", OBJECT, size, ORANGE),
               SceneObject("other", OBJECT, other_size, YELLOW))
    # askew at rest: turned about the vertical by ``angle`` (the hand's turn undoes it)
    turns = {"block": [Submovement(0.0, 1e-3, (0.0, 0.0, angle))]}
    return _action("rotate_align", v, s, objects, {"block": block, "other": other}, turns=turns)


def scoop(variant: int = 0, timing: str = "natural"):
    """Scoop: a spoon (a stick) is taken by its top end and dipped into an open bowl
    beside a heap of grain, down to the bowl's floor, and lifted out with the grain on
    it; the spoon and its load are carried aside and set down on the table. The heap
    stands a little above the rim (so a camera sees it)."""
    v = Variation("scoop", variant, timing)
    bowl_size = v.tall(v.scale((0.10, 0.10, 0.05)), 0.04, 0.07, "bowl height")
    bowl = np.array([0.08 + v.jitter(0.02), v.jitter(0.02), 0.5 * bowl_size[2]])
    spoon_size = (0.014, 0.014, v.extent(0.12, 0.18, 0.15, "spoon length"))
    spoon = np.array([-0.14 + v.jitter(0.02), v.jitter(0.02), 0.5 * spoon_size[2]])
    grain_size = (0.035, 0.035, bowl_size[2] + 0.012 - WALL)
    # the spoon goes down at the bowl's middle, the grain just beyond it
    grain = np.array([bowl[0] + 0.5 * (spoon_size[0] + grain_size[0]) + 0.002, bowl[1],
                      WALL + 0.5 * grain_size[2]])
    v.carry_path()
    v.grip, v.grip_height = TOP, float(spoon_size[2])
    s = _reach(v, spoon + np.array([0.0, 0.0, 0.5 * (spoon_size[2] + v.hand[2])]))
    s.hold("grasp", GRASP_PAUSE, grasp="spoon")
    s.phase("carry")
    lift = bowl_size[2] + 0.015 + v.lift(CLEAR, 0.02, "clearance")
    _carry(s, (bowl[0] - spoon[0], bowl[1] - spoon[1]), lift, lift - WALL)
    t_in = s.t
    s.hold("scoop", v.uniform(0.2, 0.8, 0.4))
    s.phase("lift out")
    out = bowl_size[2] + 0.01 + v.lift(CLEAR, 0.02, "lift out")
    s.move((0.0, 0.0, out), 1.2)
    s.phase("set down")
    s.move((-0.05 + v.jitter(0.02), -0.10 + v.jitter(0.02), 0.0), 1.4)
    _, t_down = s.move((0.0, 0.0, -(WALL + out)), 1.4, overlap=0.5 if v.path == "arc" else 0.0)
    s.grasps.append(Grasp("grain", t_in, t_down))      # the grain rides on the spoon
    _release_and_leave(s, "spoon")
    objects = (_hand(v), _table(), SceneObject("spoon", OBJECT, spoon_size, GREY),
               SceneObject("bowl", OBJECT, bowl_size, ORANGE, CONTAINER),
               SceneObject("grain", OBJECT, grain_size, YELLOW))
    return _action("scoop", v, s, objects, {"spoon": spoon, "bowl": bowl, "grain": grain})


# The caption of the paper's Figure 5: number -> action (the ten of the block world under
# their own names)
FIGURE5 = {1: "hit_flick", 2: "poke", 3: "bore_rub_rotate", 4: "lay", 5: "push",
           6: "stir", 7: "knead", 8: "lever", 9: "push_from_x_to_y", 10: "take_and_invert",
           11: "shake", 12: "rotate_align", 13: "pick_and_place", 14: "pour_to_ground_v1",
           15: "pour_to_ground_v2", 16: "pour_to_cup_v1", 17: "pour_to_cup_v2", 18: "cut",
           19: "chop", 20: "scratch", 21: "squash", 22: "draw", 23: "scoop",
           24: "take_down", 25: "push_down", 26: "push_apart", 27: "break_rip_off",
           28: "uncover", 29: "uncover_by_push", 30: "put_on_top", 31: "put_inside",
           32: "push_on_top", 33: "push_together", 34: "hide", 35: "push_over"}

NEW_ACTIONS = {f.__name__: f for f in (
    hit_flick, poke, bore_rub_rotate, knead, lever, push_from_x_to_y, take_and_invert,
    pick_and_place, scratch, draw, scoop, push_down, push_apart, break_rip_off, uncover_by_push,
    put_inside, push_on_top, push_together, pour_to_ground_v1, pour_to_ground_v2,
    pour_to_cup_v1, pour_to_cup_v2, push_over, squash, rotate_align)}


def known_actions() -> dict:
    """Every action that can be simulated, {name: function}: the block world's ten (and
    whatever else ``actions.ACTIONS`` holds now, read at the call) and those written
    here."""
    return {**ACTIONS, **NEW_ACTIONS}


def figure5_actions() -> list[str]:
    """The actions of the caption that can be simulated, in its order (``--actions
    all``); those not written yet are left out."""
    known = known_actions()
    return [name for name in FIGURE5.values() if name in known]
