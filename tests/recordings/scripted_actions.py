"""Held-out block-world recordings of the paper's ten actions, scripted from its text.

Written from the paper's action descriptions (Woergoetter et al., "Action prediction in
humans and robots": Results, Materials and Methods) and the ``esec-tracks/1`` file
contract only, without reading the project's own block-world scripts, encoder or
templates; see README.md in this folder for the modelling choices.

Every recording is boxes only (no point clouds), 30 fps, world frame z up with the table
top at z = 0 (the ground object ``table``), view right = +x, forward = +y (away from the
camera). The hand is a 7 cm block that enters from off the table or from above, grips an
object from the side (its box beside the object's box, sharing the side face), and moves
in minimum-jerk point-to-point segments. Two parameters vary:

* ``pause`` (s): the hand rests this long between touching an object and the object's
  first move, and again between the object's last move and letting go. Not scaled.
* ``speed``: every other duration (motions and short holds) is divided by it.

The layouts are fixed per action (no random numbers): the same (action, pause, speed)
always gives the same file.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from esec_drake.perception.tracks_file import Tracks, tracks_from_arrays, tracks_to_json

ACTIONS = ("hide", "cut", "chop", "take_down", "put_on_top", "shake", "lay", "push",
           "uncover", "stir")
FPS = 30.0
HAND_SIZE = 0.07                       # the hand block's edge, m
TABLE = (-0.6, -0.45, -0.03, 0.6, 0.45, 0.0)
CLEARANCE = 0.015                      # gripping hand's bottom above the object's bottom, m
DECIMALS = 6                           # boxes are written to the micrometre

# Durations at speed 1, seconds (divided by the speed factor).
T_LEAD = 0.3        # scene without the hand, for hands that come in from off the table
T_SETTLE = 0.3      # hand just visible, before it moves
T_APPROACH = 1.9    # entry point -> pre-grasp point
T_REACH = 0.6       # pre-grasp -> touching the side face
T_LIFT = 1.0
T_CARRY = 1.6
T_LOWER = 1.1
T_RETREAT = 0.6
T_EXIT = 1.8
T_TAIL = 0.4


def minimum_jerk(tau: float) -> float:
    """Position fraction of a minimum-jerk point-to-point move at phase tau in [0, 1]."""
    tau = min(max(tau, 0.0), 1.0)
    return tau ** 3 * (10.0 - 15.0 * tau + 6.0 * tau * tau)


def box_at(x: float, y: float, size, zmin: float = 0.0) -> np.ndarray:
    """A box of ``size`` (sx, sy, sz) centred at (x, y) in plan, bottom at ``zmin``."""
    sx, sy, sz = size
    return np.array([x - sx / 2, y - sy / 2, zmin, x + sx / 2, y + sy / 2, zmin + sz])


def hand_at(x: float, y: float, z: float) -> np.ndarray:
    """The hand box centred at (x, y, z)."""
    h = HAND_SIZE / 2
    return np.array([x - h, y - h, z - h, x + h, y + h, z + h])


def side_grip(obj: np.ndarray, side: str, clearance: float = CLEARANCE, along: float = 0.0,
              top_flush: bool = False) -> np.ndarray:
    """The hand box beside ``obj`` touching its ``side`` face ("-x", "+x", "-y", "+y").

    The hand's bottom is ``clearance`` above the object's bottom (or its top flush with
    the object's top), centred on the face sideways, shifted by ``along`` along it.
    """
    s = HAND_SIZE
    zmin = obj[5] - s if top_flush else obj[2] + clearance
    zr = (zmin, zmin + s)
    if side in ("-x", "+x"):
        yc = (obj[1] + obj[4]) / 2 + along
        yr = (yc - s / 2, yc + s / 2)
        xr = (obj[0] - s, obj[0]) if side == "-x" else (obj[3], obj[3] + s)
    else:
        xc = (obj[0] + obj[3]) / 2 + along
        xr = (xc - s / 2, xc + s / 2)
        yr = (obj[1] - s, obj[1]) if side == "-y" else (obj[4], obj[4] + s)
    return np.array([xr[0], yr[0], zr[0], xr[1], yr[1], zr[1]])


def _normal(side: str) -> np.ndarray:
    axis = "xyz".index(side[1])
    n = np.zeros(3)
    n[axis] = -1.0 if side[0] == "-" else 1.0
    return n


def _offset(box: np.ndarray, d) -> np.ndarray:
    d = np.asarray(d, dtype=float)
    return box + np.concatenate([d, d])


@dataclass
class Scene:
    """A timeline of boxes, built frame by frame at ``FPS``."""

    pause: float
    speed: float
    objects: list = field(default_factory=lambda: [("hand", "hand"), ("table", "ground")])
    state: dict = field(default_factory=dict)       # id -> box (np array) or None (unseen)
    destroyed: set = field(default_factory=set)
    frames: list = field(default_factory=list)      # (state copy, destroyed copy)

    def __post_init__(self):
        self.state["hand"] = None
        self.state["table"] = np.array(TABLE)

    def add(self, oid: str, box=None) -> None:
        """Declare an object; ``box`` None = not visible (yet)."""
        self.objects.append((oid, "object"))
        self.state[oid] = None if box is None else np.array(box, dtype=float)

    def _n(self, seconds: float, scaled: bool) -> int:
        if scaled:
            seconds = seconds / self.speed
        return max(1, int(round(seconds * FPS)))

    def snapshot(self) -> None:
        self.frames.append(({k: (None if v is None else v.copy()) for k, v in self.state.items()},
                            set(self.destroyed)))

    def hold(self, seconds: float, scaled: bool = True) -> None:
        if seconds <= 0:
            return
        for _ in range(self._n(seconds, scaled)):
            self.snapshot()

    def wait(self) -> None:
        """The pause parameter (touch -> first move, last move -> release)."""
        self.hold(self.pause, scaled=False)

    def animate(self, seconds: float, update, scaled: bool = True) -> None:
        """Frames at phase tau = j/n (j = 1..n); ``update(tau)`` sets ``self.state``."""
        n = self._n(seconds, scaled)
        for j in range(1, n + 1):
            update(j / n)
            self.snapshot()

    def move(self, seconds: float, ids, delta, on_frame=None) -> None:
        """Minimum-jerk translation of the boxes ``ids`` (all by the same ``delta``)."""
        start = {i: self.state[i].copy() for i in ids}
        delta = np.asarray(delta, dtype=float)

        def update(tau):
            s = minimum_jerk(tau)
            for i in ids:
                self.state[i] = _offset(start[i], s * delta)
            if on_frame is not None:
                on_frame(self)
        self.animate(seconds, update)

    def move_hand_to(self, seconds: float, target: np.ndarray) -> None:
        self.move(seconds, ["hand"], target[:3] - self.state["hand"][:3])
        self.state["hand"] = np.array(target, dtype=float)  # exactly there
        self.frames[-1][0]["hand"] = self.state["hand"].copy()

    # --- phrases -----------------------------------------------------------------------

    def enter(self, start: np.ndarray, off_table: bool) -> None:
        """The hand comes in: after a short empty lead when it comes from off the table."""
        if off_table:
            self.snapshot()  # t = 0: the scene alone
            self.hold(T_LEAD)
        self.state["hand"] = np.array(start, dtype=float)
        self.snapshot()  # from above, the hand is there from t = 0
        self.hold(T_SETTLE)

    def grasp(self, obj: str, side: str, **grip) -> None:
        """Approach a pre-grasp point 5 cm off the face (and 3 cm up), reach in, touch,
        pause."""
        target = side_grip(self.state[obj], side, **grip)
        pre = _offset(target, 0.05 * _normal(side) + np.array([0.0, 0.0, 0.03]))
        self.move_hand_to(T_APPROACH, pre)
        self.move_hand_to(T_REACH, target)
        self.wait()

    def release(self, side: str) -> None:
        """Pause, then back off 5 cm from the face and 3 cm up."""
        self.wait()
        self.move(T_RETREAT, ["hand"], 0.05 * _normal(side) + np.array([0.0, 0.0, 0.03]))

    def leave(self, end: np.ndarray, off_table: bool) -> None:
        """The hand goes away; off the table it then vanishes from the view."""
        self.move_hand_to(T_EXIT, end)
        if off_table:
            self.hold(T_TAIL / 2)
            self.state["hand"] = None
        self.hold(T_TAIL)

    def to_tracks(self, path: str = "<memory>") -> Tracks:
        names = [o for o, _ in self.objects]
        kinds = [k for _, k in self.objects]
        boxes = np.full((len(self.frames), len(names), 6), np.nan)
        destroyed = np.zeros((len(self.frames), len(names)), dtype=bool)
        for k, (state, gone) in enumerate(self.frames):
            for i, name in enumerate(names):
                if state.get(name) is not None:
                    boxes[k, i] = state[name]
                destroyed[k, i] = name in gone
        boxes = np.round(boxes, DECIMALS)
        times = np.round(np.arange(len(self.frames)) / FPS, 9)
        return tracks_from_arrays(names, kinds, times, boxes, fps=FPS, destroyed=destroyed,
                                  path=path)


# --- the ten actions ------------------------------------------------------------------------

def _distractors(scene: Scene, specs) -> None:
    for k, (x, y, size) in enumerate(specs):
        scene.add(f"distractor{k + 1}", box_at(x, y, size))


def _bottom_to(scene: Scene, oid: str, z: float) -> float:
    """The z displacement that puts ``oid``'s bottom at ``z``."""
    return z - scene.state[oid][2]


def hide(scene: Scene) -> None:
    # An open-bottom cover is lifted over a small block and lowered onto the table; once
    # it encloses the block (its rim down at the block's bottom) the block is out of sight.
    scene.add("cover", box_at(0.16, 0.06, (0.12, 0.11, 0.10)))
    scene.add("block", box_at(-0.09, 0.10, (0.045, 0.04, 0.04)))
    _distractors(scene, [(-0.30, 0.28, (0.05, 0.05, 0.06))])
    scene.enter(hand_at(0.45, -0.62, 0.24), off_table=True)
    scene.grasp("cover", "+x", clearance=0.02)
    held = ["hand", "cover"]
    scene.move(T_LIFT, held, (0, 0, 0.09))
    cover, block = scene.state["cover"], scene.state["block"]
    dx = (block[0] + block[3]) / 2 - (cover[0] + cover[3]) / 2
    dy = (block[1] + block[4]) / 2 - (cover[1] + cover[4]) / 2
    scene.move(T_CARRY, held, (dx, dy, 0))

    def hide_when_enclosed(s):
        if s.state["block"] is not None and s.state["cover"][2] <= s.state["block"][2]:
            s.state["block"] = None
    scene.move(T_LOWER * 1.2, held, (0, 0, _bottom_to(scene, "cover", 0.0)),
               on_frame=hide_when_enclosed)
    scene.release("+x")
    scene.leave(hand_at(0.70, -0.60, 0.30), off_table=True)


def uncover(scene: Scene) -> None:
    # The reverse of hide: the cover rests over the block (block unseen), is lifted off
    # (the block is seen again as soon as the rim leaves the table), moved aside and set
    # down.
    scene.add("cover", box_at(0.04, 0.09, (0.11, 0.12, 0.09)))
    scene.add("block", None)
    block_box = box_at(0.04, 0.09, (0.04, 0.05, 0.035))
    _distractors(scene, [(-0.28, -0.12, (0.06, 0.04, 0.05)), (0.36, 0.27, (0.05, 0.05, 0.05))])
    scene.enter(hand_at(0.02, -0.05, 0.55), off_table=False)
    scene.grasp("cover", "-y", clearance=0.02)
    held = ["hand", "cover"]

    def show_when_lifted(s):
        if s.state["block"] is None and s.state["cover"][2] > block_box[2]:
            s.state["block"] = block_box.copy()
    scene.move(T_LIFT * 1.2, held, (0, 0, 0.035 + 0.06), on_frame=show_when_lifted)
    scene.move(T_CARRY, held, (0.23, -0.04, 0))
    scene.move(T_LOWER, held, (0, 0, _bottom_to(scene, "cover", 0.0)))
    scene.release("-y")
    scene.leave(hand_at(0.30, -0.10, 0.62), off_table=False)


def put_on_top(scene: Scene) -> None:
    scene.add("cube", box_at(-0.19, -0.06, (0.05, 0.05, 0.05)))
    scene.add("base", box_at(0.12, 0.11, (0.08, 0.085, 0.065)))
    _distractors(scene, [(0.33, -0.20, (0.05, 0.06, 0.04))])
    scene.enter(hand_at(-0.35, -0.62, 0.20), off_table=True)
    scene.grasp("cube", "-y")
    held = ["hand", "cube"]
    top = scene.state["base"][5]
    scene.move(T_LIFT, held, (0, 0, top + 0.06))
    cube, base = scene.state["cube"], scene.state["base"]
    scene.move(T_CARRY, held, ((base[0] + base[3]) / 2 - (cube[0] + cube[3]) / 2,
                               (base[1] + base[4]) / 2 - (cube[1] + cube[4]) / 2, 0))
    scene.move(T_LOWER, held, (0, 0, _bottom_to(scene, "cube", top)))
    scene.release("-y")
    scene.leave(hand_at(0.05, -0.64, 0.26), off_table=True)


def take_down(scene: Scene) -> None:
    scene.add("bottom", box_at(0.10, 0.12, (0.09, 0.08, 0.06)))
    scene.add("top", box_at(0.095, 0.115, (0.05, 0.05, 0.045), zmin=0.06))
    _distractors(scene, [(-0.32, 0.25, (0.04, 0.06, 0.07))])
    scene.enter(hand_at(0.15, 0.20, 0.58), off_table=False)
    scene.grasp("top", "+y")
    held = ["hand", "top"]
    scene.move(T_LIFT, held, (0, 0, 0.07))
    scene.move(T_CARRY, held, (-0.23, -0.10, 0))
    scene.move(T_LOWER * 1.2, held, (0, 0, _bottom_to(scene, "top", 0.0)))
    scene.release("+y")
    scene.leave(hand_at(-0.15, 0.15, 0.62), off_table=False)


def push(scene: Scene) -> None:
    scene.add("block", box_at(-0.16, 0.04, (0.06, 0.065, 0.05)))
    scene.enter(hand_at(-0.72, 0.02, 0.16), off_table=True)
    scene.grasp("block", "-x")
    scene.move(T_CARRY * 1.2, ["hand", "block"], (0.24, 0.03, 0))
    scene.release("-x")
    scene.leave(hand_at(-0.72, -0.20, 0.22), off_table=True)


def shake(scene: Scene) -> None:
    scene.add("block", box_at(0.07, -0.03, (0.05, 0.06, 0.05)))
    _distractors(scene, [(-0.25, 0.20, (0.06, 0.06, 0.05)), (0.32, 0.26, (0.04, 0.04, 0.08))])
    scene.enter(hand_at(0.20, -0.05, 0.56), off_table=False)
    scene.grasp("block", "+x")
    held = ["hand", "block"]
    scene.move(T_LIFT, held, (0, 0, 0.14))
    amplitude, strokes = 0.04, 6
    scene.move(0.2, held, (amplitude, 0, 0.01))
    for k in range(strokes - 1):
        sign = -1.0 if k % 2 == 0 else 1.0
        scene.move(0.24, held, (sign * 2 * amplitude, 0, -sign * 0.02))
    final = scene.state["block"]
    back = box_at(0.07, -0.03, (0.05, 0.06, 0.05))
    scene.move(0.3, held, (back[0] - final[0], 0, 0.14 - final[2]))
    scene.hold(0.2)
    scene.move(T_LOWER, held, (0, 0, _bottom_to(scene, "block", 0.0)))
    scene.release("+x")
    scene.leave(hand_at(0.25, 0.05, 0.62), off_table=False)


def lay(scene: Scene) -> None:
    # A standing tall block is gripped on its front face near its right edge, lifted,
    # turned 90 degrees about the y axis (the face normal) and laid down lying along x.
    size = np.array([0.04, 0.05, 0.14])
    scene.add("pillar", box_at(-0.04, 0.10, size))
    _distractors(scene, [(0.30, -0.15, (0.05, 0.05, 0.05))])
    scene.enter(hand_at(0.10, -0.62, 0.22), off_table=True)
    scene.grasp("pillar", "-y", clearance=0.035, along=0.03)
    held = ["hand", "pillar"]
    scene.move(T_LIFT, held, (0, 0, 0.11))
    start = scene.state["pillar"].copy()
    center = (start[:3] + start[3:]) / 2
    half = size / 2
    grip = np.array([0.03, 0.0, 0.0])                     # hand centre - block centre
    ymin, ymax = start[1], start[4]

    def turn(tau):
        th = -math.pi / 2 * minimum_jerk(tau)
        c, s = abs(math.cos(th)), abs(math.sin(th))
        hx, hz = c * half[0] + s * half[2], s * half[0] + c * half[2]
        scene.state["pillar"] = np.array([center[0] - hx, ymin, center[2] - hz,
                                          center[0] + hx, ymax, center[2] + hz])
        gx = grip[0] * math.cos(th) + grip[2] * math.sin(th)
        gz = -grip[0] * math.sin(th) + grip[2] * math.cos(th)
        hand = hand_at(center[0] + gx, 0.0, center[2] + gz)
        hand[1], hand[4] = ymin - HAND_SIZE, ymin
        scene.state["hand"] = hand
    scene.animate(1.4, turn)
    scene.move(T_LOWER, held, (0, 0, _bottom_to(scene, "pillar", 0.0)))
    scene.release("-y")
    scene.leave(hand_at(-0.40, -0.62, 0.24), off_table=True)


def _knife_pieces(scene: Scene, food: str, knife: str) -> None:
    """Split ``food`` at the knife: the original is destroyed (and no longer seen), two
    pieces appear on either side of the blade, touching it."""
    f, k = scene.state[food], scene.state[knife]
    scene.state[f"{food}_left"] = np.array([f[0], f[1], f[2], k[0], f[4], f[5]])
    scene.state[f"{food}_right"] = np.array([k[3], f[1], f[2], f[3], f[4], f[5]])
    scene.state[food] = None
    scene.destroyed.add(food)


def cut(scene: Scene) -> None:
    # A thin knife (1 cm x 15 cm x 3 cm, on edge) is gripped at its handle end, put on
    # top of the loaf and sawn back and forth along y while it sinks in; after the strokes
    # the loaf splits into two pieces either side of the blade.
    scene.add("knife", box_at(-0.20, -0.16, (0.01, 0.15, 0.03)))
    scene.add("loaf", box_at(0.08, 0.08, (0.13, 0.07, 0.055)))
    scene.add("loaf_left", None)
    scene.add("loaf_right", None)
    _distractors(scene, [(0.34, -0.22, (0.05, 0.05, 0.05))])
    scene.enter(hand_at(-0.35, -0.63, 0.20), off_table=True)
    scene.grasp("knife", "-y")
    held = ["hand", "knife"]
    loaf = scene.state["loaf"]
    scene.move(T_LIFT, held, (0, 0, loaf[5] + 0.05))
    knife = scene.state["knife"]
    cut_x = loaf[0] + 0.055
    scene.move(T_CARRY, held, (cut_x - (knife[0] + knife[3]) / 2,
                               (loaf[1] + loaf[4]) / 2 - (knife[1] + knife[4]) / 2, 0))
    scene.move(T_LOWER * 0.8, held, (0, 0, _bottom_to(scene, "knife", loaf[5])))
    scene.hold(0.2)
    amplitude, strokes = 0.025, 7
    depth = 0.75 * (loaf[5] - loaf[2])
    sink = depth / (strokes + 1)
    scene.move(0.3, held, (0, amplitude, -sink / 2))
    for k in range(strokes):
        sign = -1.0 if k % 2 == 0 else 1.0
        scene.move(0.42, held, (0, sign * 2 * amplitude, -sink))
    scene.move(0.3, held, (0, amplitude, -sink / 2))   # back to the middle (strokes odd)
    _knife_pieces(scene, "loaf", "knife")
    scene.hold(0.3)
    scene.move(T_LIFT, held, (0, 0, _bottom_to(scene, "knife", loaf[5] + 0.05)))
    back = box_at(-0.20, -0.16, (0.01, 0.15, 0.03))
    knife = scene.state["knife"]
    scene.move(T_CARRY, held, (back[0] - knife[0], back[1] - knife[1], 0))
    scene.move(T_LOWER, held, (0, 0, _bottom_to(scene, "knife", 0.0)))
    scene.release("-y")
    scene.leave(hand_at(-0.50, -0.64, 0.22), off_table=True)


def chop(scene: Scene) -> None:
    # A cleaver (1.2 cm x 13 cm x 6 cm) is raised above a block and brought down in one
    # fast stroke through it to the table; the block splits there.
    blade = (0.012, 0.13, 0.06)
    scene.add("cleaver", box_at(0.22, -0.12, blade))
    scene.add("carrot", box_at(-0.05, 0.10, (0.15, 0.05, 0.045)))
    scene.add("carrot_left", None)
    scene.add("carrot_right", None)
    scene.enter(hand_at(0.18, -0.20, 0.58), off_table=False)
    scene.grasp("cleaver", "-y")
    held = ["hand", "cleaver"]
    carrot = scene.state["carrot"]
    scene.move(T_LIFT, held, (0, 0, carrot[5] + 0.10))
    cleaver = scene.state["cleaver"]
    cut_x = carrot[0] + 0.06
    scene.move(T_CARRY, held, (cut_x - (cleaver[0] + cleaver[3]) / 2,
                               (carrot[1] + carrot[4]) / 2 - (cleaver[1] + cleaver[4]) / 2, 0))
    scene.hold(0.4)
    scene.move(0.35, held, (0, 0, _bottom_to(scene, "cleaver", 0.0)))
    _knife_pieces(scene, "carrot", "cleaver")
    scene.hold(0.4)
    scene.move(T_LIFT, held, (0, 0, carrot[5] + 0.06))
    back = box_at(0.22, -0.12, blade)
    cleaver = scene.state["cleaver"]
    scene.move(T_CARRY, held, (back[0] - cleaver[0], back[1] - cleaver[1], 0))
    scene.move(T_LOWER, held, (0, 0, _bottom_to(scene, "cleaver", 0.0)))
    scene.release("-y")
    scene.leave(hand_at(0.30, -0.10, 0.62), off_table=False)


def stir(scene: Scene) -> None:
    # A standing stick (1.6 x 1.6 x 18 cm), gripped at its top, is lifted into an open
    # container (12 x 12 x 8 cm box) and circled three times with its lower part inside.
    stick_size = (0.016, 0.016, 0.18)
    scene.add("stick", box_at(-0.13, 0.00, stick_size))
    scene.add("bowl", box_at(0.11, 0.12, (0.12, 0.12, 0.08)))
    _distractors(scene, [(-0.33, 0.25, (0.05, 0.05, 0.05)), (0.36, -0.20, (0.06, 0.05, 0.04))])
    scene.enter(hand_at(-0.45, -0.62, 0.26), off_table=True)
    scene.grasp("stick", "-x", top_flush=True)
    held = ["hand", "stick"]
    bowl = scene.state["bowl"]
    scene.move(T_LIFT, held, (0, 0, bowl[5] + 0.04))
    stick = scene.state["stick"]
    bx, by = (bowl[0] + bowl[3]) / 2, (bowl[1] + bowl[4]) / 2
    scene.move(T_CARRY, held, (bx - (stick[0] + stick[3]) / 2, by - (stick[1] + stick[4]) / 2, 0))
    scene.move(T_LOWER, held, (0, 0, _bottom_to(scene, "stick", 0.015)))
    radius, turns = 0.03, 3
    scene.move(0.4, held, (radius, 0, 0))
    start = {i: scene.state[i].copy() for i in held}

    def circle(tau):
        phi = 2 * math.pi * turns * minimum_jerk(tau)
        d = np.array([radius * (math.cos(phi) - 1.0), radius * math.sin(phi), 0.0])
        for i in held:
            scene.state[i] = _offset(start[i], d)
    scene.animate(0.95 * turns, circle)
    scene.move(0.4, held, (-radius, 0, 0))
    scene.move(T_LIFT, held, (0, 0, _bottom_to(scene, "stick", bowl[5] + 0.04)))
    back = box_at(-0.13, 0.00, stick_size)
    stick = scene.state["stick"]
    scene.move(T_CARRY, held, (back[0] - stick[0], back[1] - stick[1], 0))
    scene.move(T_LOWER, held, (0, 0, _bottom_to(scene, "stick", 0.0)))
    scene.release("-x")
    scene.leave(hand_at(-0.72, -0.30, 0.30), off_table=True)


SCRIPTS = {"hide": hide, "cut": cut, "chop": chop, "take_down": take_down,
           "put_on_top": put_on_top, "shake": shake, "lay": lay, "push": push,
           "uncover": uncover, "stir": stir}


def make_tracks(action: str, pause: float = 0.4, speed: float = 1.0,
                path: str = "<memory>") -> Tracks:
    """The recording of ``action`` with the given grasp/release pause (s) and speed."""
    if action not in SCRIPTS:
        raise ValueError(f"unknown action {action!r}; expected one of {', '.join(ACTIONS)}")
    if not speed > 0 or pause < 0:
        raise ValueError(f"expected speed > 0 and pause >= 0, got {speed}, {pause}")
    scene = Scene(pause=pause, speed=speed)
    SCRIPTS[action](scene)
    return scene.to_tracks(path)


def make_json(action: str, pause: float = 0.4, speed: float = 1.0) -> dict:
    """The ``esec-tracks/1`` dict of ``make_tracks`` (with the parameters noted)."""
    data = tracks_to_json(make_tracks(action, pause, speed))
    data["recording"] = {"action": action, "pause": pause, "speed": speed,
                         "source": "tests/recordings/scripted_actions.py"}
    return data


def _number(value: float) -> str:
    return f"{value:.1f}" if round(value, 1) == value else f"{value:g}"


def file_name(action: str, pause: float, speed: float) -> str:
    """``<action>_p<pause>_s<speed>.json``, e.g. ``hide_p0.4_s1.0.json``."""
    return f"{action}_p{_number(pause)}_s{_number(speed)}.json"


def touches(a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> bool:
    """Two boxes touch or overlap (gap <= tol on every axis)."""
    return bool(np.all(a[:3] <= b[3:] + tol) and np.all(b[:3] <= a[3:] + tol))


def hand_contacts(tracks: Tracks) -> set[str]:
    """Objects (not the ground) whose box the hand's box touches in some frame."""
    hand = tracks.kinds.index("hand")
    out = set()
    for i, (name, kind) in enumerate(zip(tracks.names, tracks.kinds)):
        if kind != "object":
            continue
        both = tracks.visible[:, hand] & tracks.visible[:, i]
        for k in np.flatnonzero(both):
            if touches(tracks.boxes[k, hand], tracks.boxes[k, i]):
                out.add(name)
                break
    return out
