#!/usr/bin/env python3
"""Independent held-out recordings of the ten block-world manipulation actions.

Usage:  generate.py OUT_DIR

Writes one ``esec-tracks/1`` JSON file per recording (boxes only, no point clouds),
named ``<action>_<demonstrator>_<take>.json``: 10 actions x 4 demonstrators x 2 takes.
Deterministic: the same OUT_DIR contents on every run (numpy + standard library only).

How a recording is made
-----------------------
Every object is a rigid body made of one or more boxes ("parts", in the body's own
frame) with a pose (position, rotation) in the world frame: x, y horizontal, z up,
table top at z = 0. The hand is a box; an object that is held moves rigidly with it
(its pose relative to the hand is frozen at the moment of contact). Hollow objects are
several parts: a cover is four walls and a top, a bowl four walls and a bottom, a knife a
thin blade and a thicker handle. The box written to the file for a body is the
axis-aligned bounding box of its parts. Motions are minimum-jerk, along straight lines
or cubic Bezier arcs; every planned move is checked against all other bodies' parts and
raised until it is free. A block that is being cut has a kerf (slit) where the blade has
been; when the blade reaches the bottom the block is replaced by two pieces (new
objects) and marked destroyed. A block under a cover is dropped from the frames while
the demonstrator's camera could not see any of its corners past the cover.
"""
from __future__ import annotations

import json
import math
import os
import sys
import zlib

import numpy as np

FPS = 30
ACTIONS = ("hide", "cut", "chop", "take_down", "put_on_top", "shake", "lay", "push",
           "uncover", "stir")
DEMONSTRATORS = ("anna", "ben", "chen", "dora")
TAKES = (1, 2)
I3 = np.eye(3)
EX, EY, EZ = I3[0].copy(), I3[1].copy(), I3[2].copy()
SIDES = ((0, -1), (1, 0), (0, 1), (-1, 0))

# --------------------------------------------------------------------------------------
# The demonstrators. Every number is a habit of that person; a take draws inside it.
# --------------------------------------------------------------------------------------
STYLES = {
    # Careful and slow. Big hand, grips objects from the front (camera) side at their
    # middle, lifts high, moves like a crane (straight up, across, straight down), long
    # pauses after every touch. Her hand is in view the whole time, resting in front.
    "anna": dict(
        hand=(0.080, 0.070, 0.060), speed=0.8, phase_jitter=(0.92, 1.08),
        pause=(0.8, 1.5), release_pause=(0.7, 1.3),
        grip="side", side_pref=((0, -1),), grip_level="mid", squeeze=0.0,
        lift=(0.15, 0.21), carry="lml", curve=0.0, dwell=(0.15, 0.3),
        entry="rest", approach_dist=(0.06, 0.09), final_dur=(0.6, 0.9), hesitate=False,
        tool_end="back",
        cut_strokes=(6, 7), cut_amp=(0.03, 0.04), cut_freq=(0.8, 1.0), cut_to_table=True,
        knife_len=(0.16, 0.22),
        chop_blows=(3, 3), chop_raise=(0.06, 0.09), chop_to_table=False, chop_aim=True,
        chop_blow_dur=(0.2, 0.28),
        stir_circles=(4, 5), stir_period=(1.1, 1.4), stir_tilt=(0.0, 6.0),
        stir_gap=(0.008, 0.015), stir_ellipse=1.0, stir_dir=1, bowl_height=(0.08, 0.11),
        shake_cycles=(3, 4), shake_mode="vertical", shake_amp=(0.035, 0.05),
        shake_freq=(1.3, 1.7), shake_wobble=0.0,
        push_dir=((0, 1),), push_dist=(0.12, 0.18), push_height=(0.008, 0.012),
        push_lateral=0.0,
        cover_margin=(0.012, 0.02), cover_extra=(0.03, 0.05),
        distractors=(0, 1), table=(-0.60, -0.40, 0.60, 0.40, 0.030),
        view=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)), camera=(1.25, 0.75),
        clock=(0.0, 0.0), preroll=(0.6, 1.2), postroll=(0.6, 1.0),
        order=("hand", "ground", "object"),
    ),
    # Fast and economical. Small hand, grips from above, lifts only a few centimetres
    # and carries in one smooth low arc, hardly pauses. Enters from the right, off the
    # table, and leaves the camera's view to the right. Several distractors on his
    # table. Tools are dropped next to the result. One chop to the table.
    "ben": dict(
        hand=(0.055, 0.050, 0.050), speed=1.15, phase_jitter=(0.9, 1.1),
        pause=(0.1, 0.3), release_pause=(0.1, 0.25),
        grip="top", side_pref=((1, 0),), grip_level="mid", squeeze=0.0004,
        lift=(0.03, 0.06), carry="arc", curve=0.01, dwell=(0.0, 0.05),
        entry="right", approach_dist=(0.03, 0.05), final_dur=(0.2, 0.35), hesitate=False,
        tool_end="beside",
        cut_strokes=(3, 4), cut_amp=(0.02, 0.03), cut_freq=(1.8, 2.2), cut_to_table=True,
        knife_len=(0.11, 0.14),
        chop_blows=(1, 1), chop_raise=(0.10, 0.16), chop_to_table=True, chop_aim=False,
        chop_blow_dur=(0.1, 0.14),
        stir_circles=(2, 3), stir_period=(0.45, 0.6), stir_tilt=(15.0, 25.0),
        stir_gap=(0.0, 0.0), stir_ellipse=1.0, stir_dir=-1, bowl_height=(0.05, 0.065),
        shake_cycles=(5, 7), shake_mode="lateral", shake_amp=(0.02, 0.03),
        shake_freq=(3.0, 3.8), shake_wobble=0.0,
        push_dir=((-1, 0),), push_dist=(0.20, 0.30), push_height=(0.004, 0.006),
        push_lateral=0.0,
        cover_margin=(0.004, 0.008), cover_extra=(0.006, 0.012),
        distractors=(2, 3), table=(-0.50, -0.35, 0.50, 0.35, 0.025),
        view=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)), camera=(1.0, 0.9),
        clock=(1000.0, 2000.0), preroll=(0.3, 0.6), postroll=(0.2, 0.4),
        order=("ground", "hand", "object"),
    ),
    # Methodical. Medium hand; small things from above, tall things from the side at
    # their upper part (from the right). Comes down into the scene from above and
    # leaves upwards. Medium lifts, smooth arcs, medium pauses. Tilts the spoon, turns
    # the block a little while shaking it. Recorded with a camera on the right side of
    # the table (another view), tracker-style object ids.
    "chen": dict(
        hand=(0.070, 0.060, 0.050), speed=1.0, phase_jitter=(0.9, 1.1),
        pause=(0.4, 0.8), release_pause=(0.3, 0.6),
        grip="auto", side_pref=((1, 0),), grip_level="high", squeeze=0.0002,
        lift=(0.08, 0.12), carry="arc", curve=0.02, dwell=(0.05, 0.15),
        entry="above", approach_dist=(0.05, 0.08), final_dur=(0.4, 0.6), hesitate=False,
        tool_end="beside",
        cut_strokes=(4, 5), cut_amp=(0.025, 0.035), cut_freq=(1.2, 1.5),
        cut_to_table=False, knife_len=(0.14, 0.18),
        chop_blows=(2, 2), chop_raise=(0.12, 0.18), chop_to_table=True, chop_aim=False,
        chop_blow_dur=(0.12, 0.18),
        stir_circles=(3, 3), stir_period=(0.8, 1.0), stir_tilt=(18.0, 25.0),
        stir_gap=(0.004, 0.01), stir_ellipse=1.0, stir_dir=1, bowl_height=(0.06, 0.09),
        shake_cycles=(4, 5), shake_mode="vertical", shake_amp=(0.03, 0.04),
        shake_freq=(2.2, 2.6), shake_wobble=12.0,
        push_dir=((-1, 0), (0, 1)), push_dist=(0.15, 0.22), push_height=(0.010, 0.015),
        push_lateral=0.1,
        cover_margin=(0.006, 0.012), cover_extra=(0.01, 0.03),
        distractors=(1, 2), table=(-0.65, -0.45, 0.75, 0.45, 0.040),
        view=((0.0, 1.0, 0.0), (-1.0, 0.0, 0.0)), camera=(1.3, 0.8),
        clock=(0.0, 0.0), preroll=(0.4, 0.8), postroll=(0.3, 0.6),
        order=("object", "ground", "hand"),
    ),
    # Hesitant and uneven. Large hand, reaches in from the far side of the table and
    # grips objects from that side, low down near the table. Big high arcs, wobbly
    # paths, stops short of an object and corrects before touching it, uneven pauses
    # and uneven speed. Many short saw strokes, several chops, elliptic stirring,
    # irregular shaking in several directions. Puts tools back where they were.
    "dora": dict(
        hand=(0.090, 0.080, 0.070), speed=0.9, phase_jitter=(0.7, 1.3),
        pause=(0.2, 1.5), release_pause=(0.2, 1.4),
        grip="side", side_pref=((0, 1),), grip_level="low", squeeze=0.0005,
        lift=(0.18, 0.26), carry="arc", curve=0.04, dwell=(0.0, 0.2),
        entry="far", approach_dist=(0.06, 0.10), final_dur=(0.5, 0.8), hesitate=True,
        tool_end="back",
        cut_strokes=(7, 8), cut_amp=(0.015, 0.02), cut_freq=(1.6, 2.0), cut_to_table=True,
        knife_len=(0.12, 0.20),
        chop_blows=(4, 4), chop_raise=(0.04, 0.08), chop_to_table=True, chop_aim=False,
        chop_blow_dur=(0.14, 0.22),
        stir_circles=(5, 6), stir_period=(0.7, 0.9), stir_tilt=(5.0, 12.0),
        stir_gap=(0.01, 0.02), stir_ellipse=0.6, stir_dir=-1, bowl_height=(0.07, 0.12),
        shake_cycles=(6, 8), shake_mode="mixed", shake_amp=(0.02, 0.05),
        shake_freq=(2.0, 2.8), shake_wobble=0.0,
        push_dir=((0, -1),), push_dist=(0.08, 0.14), push_height=(0.003, 0.005),
        push_lateral=0.2,
        cover_margin=(0.01, 0.018), cover_extra=(0.02, 0.06),
        distractors=(0, 2), table=(-0.55, -0.40, 0.55, 0.45, 0.030),
        view=((1.0, 0.0, 0.0), (0.0, 1.0, 0.0)), camera=(1.1, 0.5),
        clock=(0.533, 0.533), preroll=(0.5, 1.5), postroll=(0.4, 1.2),
        order=("hand", "object", "ground"),
    ),
}


class PlanError(RuntimeError):
    """No collision-free motion found (the take is retried with another draw)."""


# --------------------------------------------------------------------------------------
# Geometry
# --------------------------------------------------------------------------------------
def rotation(axis, angle):
    a = np.asarray(axis, float)
    a = a / np.linalg.norm(a)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def clean(R):
    """Snap entries that are within 1e-9 of an integer (exact 90 degree turns)."""
    Rr = np.round(R)
    return np.where(np.abs(R - Rr) < 1e-9, Rr, R)


def axis_angle(Q):
    c = (np.trace(Q) - 1.0) / 2.0
    ang = math.acos(max(-1.0, min(1.0, c)))
    if ang < 1e-9:
        return EZ.copy(), 0.0
    if math.pi - ang < 1e-6:
        M = (Q + np.eye(3)) / 2.0
        i = int(np.argmax(np.diag(M)))
        return M[:, i] / math.sqrt(M[i, i]), ang
    ax = np.array([Q[2, 1] - Q[1, 2], Q[0, 2] - Q[2, 0], Q[1, 0] - Q[0, 1]])
    return ax / (2.0 * math.sin(ang)), ang


def rot_path(R0, R1=None):
    R0 = np.array(R0, float)
    if R1 is None:
        return lambda s: R0
    R1 = np.array(R1, float)
    ax, ang = axis_angle(R1 @ R0.T)
    if ang < 1e-9:
        return lambda s: R0

    def f(s):
        if s <= 0.0:
            return R0
        if s >= 1.0:
            return R1
        return rotation(ax, ang * s) @ R0
    return f


def minjerk(t):
    t = min(max(t, 0.0), 1.0)
    return t * t * t * (10.0 - 15.0 * t + 6.0 * t * t)


def window(t, a, b):
    if b <= a:
        return 1.0 if t >= b else 0.0
    return minjerk((t - a) / (b - a))


def aligned(R, tol=1e-9):
    A = np.abs(R)
    return bool(np.all((A < tol) | (np.abs(A - 1.0) < tol)))


def overlap_matrix(A, B):
    """Penetration depth (>0) or separation (<0) for every part pair of A x B.

    A, B: (centres (k,3), rotations (k,3,3), half sizes (k,3)). Exact for boxes
    (separating axis theorem over the 15 axes); AABB test where both are axis-aligned.
    """
    cA, RA, hA = A
    cB, RB, hB = B
    m, n = len(cA), len(cB)
    if m == 0 or n == 0:
        return np.full((m, n), -1.0)
    eA = np.einsum("kij,kj->ki", np.abs(RA), hA)
    eB = np.einsum("kij,kj->ki", np.abs(RB), hB)
    d = cB[None, :, :] - cA[:, None, :]
    ov = np.min(eA[:, None, :] + eB[None, :, :] - np.abs(d), axis=2)
    rotA = np.array([not aligned(R) for R in RA])
    rotB = np.array([not aligned(R) for R in RB])
    cand = (rotA[:, None] | rotB[None, :]) & (ov > -0.0101)
    if cand.any():
        ia, ib = np.nonzero(cand)
        ov[ia, ib] = sat_pairs(cA[ia], RA[ia], hA[ia], cB[ib], RB[ib], hB[ib])
    return ov


def sat_pairs(cA, RA, hA, cB, RB, hB):
    A = np.swapaxes(RA, 1, 2)   # rows: the box axes
    B = np.swapaxes(RB, 1, 2)
    cr = np.cross(A[:, :, None, :], B[:, None, :, :]).reshape(-1, 9, 3)
    L = np.concatenate([A, B, cr], axis=1)
    nrm = np.linalg.norm(L, axis=2)
    ok = nrm > 1e-6
    L = L / np.where(ok, nrm, 1.0)[:, :, None]
    ra = np.einsum("kj,klj->kl", hA, np.abs(np.einsum("kld,kjd->klj", L, A)))
    rb = np.einsum("kj,klj->kl", hB, np.abs(np.einsum("kld,kjd->klj", L, B)))
    dist = np.abs(np.einsum("kld,kd->kl", L, cB - cA))
    ov = np.where(ok, ra + rb - dist, np.inf)
    return ov.min(axis=1)


def seg_hits_box(P, Q, c, R, h):
    o = R.T @ (P - c)
    d = R.T @ (Q - P)
    t0, t1 = 0.0, 1.0
    for k in range(3):
        if abs(d[k]) < 1e-12:
            if abs(o[k]) > h[k]:
                return False
        else:
            ta, tb = (-h[k] - o[k]) / d[k], (h[k] - o[k]) / d[k]
            if ta > tb:
                ta, tb = tb, ta
            t0, t1 = max(t0, ta), min(t1, tb)
            if t0 > t1:
                return False
    return True


# --------------------------------------------------------------------------------------
# Bodies and motions
# --------------------------------------------------------------------------------------
class Body:
    def __init__(self, name, kind, parts, p, R=None, role=""):
        self.name, self.kind, self.role = name, kind, role
        self.set_parts(parts)
        self.p = np.array(p, float)
        self.R = np.eye(3) if R is None else np.array(R, float)
        self.exists = True      # physically in the scene
        self.visible = True     # seen by the camera
        self.destroyed = False

    def set_parts(self, parts):
        self.pc = np.array([c for c, _ in parts], float).reshape(-1, 3)
        self.ph = np.array([h for _, h in parts], float).reshape(-1, 3)

    def world(self):
        c = self.p + self.pc @ self.R.T
        R = np.repeat(self.R[None], len(c), axis=0)
        return c, R, self.ph

    def aabb(self):
        c, _, h = self.world()
        e = h @ np.abs(self.R).T
        return np.concatenate([(c - e).min(axis=0), (c + e).max(axis=0)])


def box(size):
    return [((0.0, 0.0, 0.0), tuple(np.asarray(size, float) / 2.0))]


def cover_parts(ox, oy, oh, w, t):
    """Open-bottom box, origin at the centre of its outer box."""
    zc, zh = -t / 2.0, (oh - t) / 2.0
    return [((0, 0, oh / 2 - t / 2), (ox / 2, oy / 2, t / 2)),
            ((ox / 2 - w / 2, 0, zc), (w / 2, oy / 2, zh)),
            ((-ox / 2 + w / 2, 0, zc), (w / 2, oy / 2, zh)),
            ((0, oy / 2 - w / 2, zc), (ox / 2 - w, w / 2, zh)),
            ((0, -oy / 2 + w / 2, zc), (ox / 2 - w, w / 2, zh))]


def bowl_parts(ox, oy, oh, w, b):
    """Open-top container, origin at the centre of its outer box."""
    zc, zh = b / 2.0, (oh - b) / 2.0
    return [((0, 0, -oh / 2 + b / 2), (ox / 2, oy / 2, b / 2)),
            ((ox / 2 - w / 2, 0, zc), (w / 2, oy / 2, zh)),
            ((-ox / 2 + w / 2, 0, zc), (w / 2, oy / 2, zh)),
            ((0, oy / 2 - w / 2, zc), (ox / 2 - w, w / 2, zh)),
            ((0, -oy / 2 + w / 2, zc), (ox / 2 - w, w / 2, zh))]


def knife_parts(Lb, hb, tb, Lh, hh, th):
    """Local x along the knife (blade at -x, handle at +x), z up to the spine (z=0),
    edge at z=-hb, y across the blade; origin at the spine where blade meets handle."""
    return [((-Lb / 2, 0, -hb / 2), (Lb / 2, tb / 2, hb / 2)),
            ((Lh / 2, 0, -hh / 2), (Lh / 2, th / 2, hh / 2))]


def line(p0, p1, R0, R1=None, rwin=(0.0, 1.0)):
    p0, p1 = np.array(p0, float), np.array(p1, float)
    rp = rot_path(R0, R1)

    def fn(t):
        s = minjerk(t)
        return p0 + (p1 - p0) * s, rp(window(t, *rwin))
    return fn


def bezier(P, R0, R1=None, rwin=(0.0, 1.0)):
    P = [np.array(q, float) for q in P]
    rp = rot_path(R0, R1)

    def fn(t):
        s = minjerk(t)
        u = 1.0 - s
        p = u ** 3 * P[0] + 3 * u * u * s * P[1] + 3 * u * s * s * P[2] + s ** 3 * P[3]
        return p, rp(window(t, *rwin))
    return fn


def hold(p, R):
    p, R = np.array(p, float), np.array(R, float)
    return lambda t: (p, R)


def concat(motions):
    motions = [(d, f) for d, f in motions if d > 0]
    total = sum(d for d, _ in motions)
    starts = np.cumsum([0.0] + [d for d, _ in motions])[:-1]

    def fn(t):
        x = t * total
        for (d, f), s in zip(motions, starts):
            if x <= s + d + 1e-12:
                return f(min(1.0, max(0.0, (x - s) / d)))
        return motions[-1][1](1.0)
    return total, fn


def path_length(fn, n=40):
    pts = [fn(i / n)[0] for i in range(n + 1)]
    return float(sum(np.linalg.norm(b - a) for a, b in zip(pts, pts[1:])))


# --------------------------------------------------------------------------------------
# Names (each demonstrator's tracker names objects its own way)
# --------------------------------------------------------------------------------------
COLORS = ("yellow", "blue", "green", "orange", "purple", "white", "black", "pink", "gray")


class Namer:
    def __init__(self, demo, rng):
        self.demo, self.rng = demo, rng
        self.used = set()
        self.count = 0
        self.colors = [str(c) for c in rng.permutation(COLORS)]

    def _unique(self, name):
        base, k = name, 2
        while name in self.used:
            name = f"{base}{k}"
            k += 1
        self.used.add(name)
        return name

    def hand(self):
        return self._unique({"anna": "hand", "ben": "h", "chen": "right_hand",
                             "dora": "Hand"}[self.demo])

    def table(self):
        return self._unique({"anna": "table", "ben": "table", "chen": "tabletop",
                             "dora": "Table"}[self.demo])

    def obj(self, hint):
        if self.demo == "anna":
            return self._unique(f"{hint}_{self.colors[len(self.used) % len(self.colors)]}")
        if self.demo == "ben":
            self.count += 1
            return self._unique(f"o{self.count}")
        if self.demo == "chen":
            while True:
                name = f"trk{int(self.rng.integers(10, 100)):02d}"
                if name not in self.used:
                    return self._unique(name)
        return self._unique(hint.capitalize())

    def piece(self, parent, k):
        if self.demo == "anna":
            return self._unique(f"{parent}_{'ab'[k]}")
        if self.demo == "dora":
            return self._unique(f"{parent}-{k + 1}")
        return self.obj("piece")


# --------------------------------------------------------------------------------------
# A take: the scene, the hand, the frames
# --------------------------------------------------------------------------------------
class Take:
    def __init__(self, action, demo, take_no, attempt=0):
        self.action, self.demo, self.take_no = action, demo, take_no
        self.st = st = STYLES[demo]
        seed = zlib.crc32(f"heldout2/{action}/{demo}/{take_no}/{attempt}".encode())
        self.rng = rng = np.random.default_rng(seed)
        self.names = Namer(demo, rng)
        self.speed_take = float(rng.uniform(0.9, 1.1))
        x0, y0, x1, y1, th = st["table"]
        self.tb = (x0, y0, x1, y1)
        self.bodies = []
        self.attached = []          # (body, r_rel, R_rel, grasp normal in the hand frame)
        self.hooks = []
        self.frames = []
        self.expect_touch = []      # bodies the hand must touch
        self.tool_touch = []        # (a, b): a held object must touch b at some time
        self.notes = []
        self.table = self.add(Body(self.names.table(), "ground",
                                   box((x1 - x0, y1 - y0, th)),
                                   ((x0 + x1) / 2, (y0 + y1) / 2, -th / 2)))
        self.hh = np.array(st["hand"], float) / 2.0
        self.hand = Body(self.names.hand(), "hand", box(st["hand"]), (0, 0, 1))
        right, forward = (np.array(v, float) for v in st["view"])
        self.view = dict(right=right, forward=forward, up=EZ.copy())
        D, H = st["camera"]
        centre = np.array([(x0 + x1) / 2, (y0 + y1) / 2, 0.0])
        self.camera = centre - D * forward + H * EZ
        self.volume = (np.array([x0 - 0.08, y0 - 0.08, -0.01]),
                       np.array([x1 + 0.08, y1 + 0.08, 0.60]))
        self.t0 = float(rng.uniform(*st["clock"]))
        self.hooks.append(self._hand_visibility)
        self.start, self.exit = self._entry_poses()
        self.entered = False
        self.hand.p = self.start.copy()
        self._hand_visibility(self)

    # ---- scene --------------------------------------------------------------------
    def add(self, body):
        self.bodies.append(body)
        return body

    def U(self, lo, hi=None):
        if hi is None:
            lo, hi = lo
        return float(self.rng.uniform(lo, hi))

    def work_area(self, margin_x=0.13, margin_y=0.11):
        x0, y0, x1, y1 = self.tb
        return x0 + margin_x, y0 + margin_y, x1 - margin_x, y1 - margin_y

    def _entry_poses(self):
        x0, y0, x1, y1 = self.tb
        e, hz = self.st["entry"], self.hh[2]
        U = self.U
        if e == "rest":
            start = np.array([x0 + U(0.16, 0.26), y0 + U(0.035, 0.05), U(0.09, 0.11) + hz])
            exit_ = np.array([x0 + U(0.16, 0.30), y0 + U(0.035, 0.05), U(0.09, 0.12) + hz])
        elif e == "right":
            start = np.array([x1 + U(0.2, 0.28), U(y0 + 0.1, y1 - 0.1), U(0.12, 0.2)])
            exit_ = np.array([x1 + U(0.2, 0.28), U(y0 + 0.1, y1 - 0.1), U(0.12, 0.22)])
        elif e == "above":
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            start = np.array([cx + U(-0.15, 0.15), cy + U(-0.1, 0.1), U(0.75, 0.8)])
            exit_ = np.array([cx + U(-0.15, 0.15), cy + U(-0.1, 0.1), U(0.75, 0.8)])
        else:  # far side
            start = np.array([U(x0 + 0.2, x1 - 0.2), y1 + U(0.22, 0.3), U(0.15, 0.25)])
            exit_ = np.array([U(x0 + 0.2, x1 - 0.2), y1 + U(0.22, 0.3), U(0.15, 0.28)])
        return start, exit_

    def entry_keepout(self):
        """Table region under a resting hand (distractors stay out of it)."""
        if self.st["entry"] != "rest":
            return []
        boxes = []
        for p in (self.start, self.exit):
            boxes.append((p[:2] - self.hh[:2] - 0.03, p[:2] + self.hh[:2] + 0.03))
        return boxes

    def _hand_visibility(self, tk):
        lo, hi = self.volume
        self.hand.visible = bool(np.all(self.hand.p >= lo) and np.all(self.hand.p <= hi))

    # ---- frames -------------------------------------------------------------------
    def snapshot(self):
        rec = {}
        for b in [self.hand] + self.bodies:
            if not b.exists:
                continue
            c, R, h = b.world()
            rec[b.name] = (b.visible, b.aabb(), c.copy(), R.copy(), h.copy())
        self.frames.append((rec, [b.name for b in self.bodies if b.destroyed]))

    def pose(self):
        return self.hand.p.copy(), self.hand.R.copy()

    def set_hand(self, p, R):
        self.hand.p = np.array(p, float)
        self.hand.R = np.array(R, float)
        for b, r, Rr, _ in self.attached:
            b.R = self.hand.R @ Rr
            b.p = self.hand.p + self.hand.R @ r

    def run(self, motion):
        dur, fn = motion
        n = max(1, int(round(dur * FPS)))
        for i in range(1, n + 1):
            self.set_hand(*fn(i / n))
            for hook in self.hooks:
                hook(self)
            self.snapshot()

    def idle(self, dur):
        p, R = self.pose()
        self.run((dur, hold(p, R)))

    def attach(self, body, normal):
        r = self.hand.R.T @ (body.p - self.hand.p)
        Rr = self.hand.R.T @ body.R
        self.attached.append((body, r, Rr, self.hand.R.T @ np.asarray(normal, float)))

    def detach(self):
        normals = [self.hand.R @ n for _, _, _, n in self.attached]
        self.attached = []
        return normals[0] if normals else EZ.copy()

    def hand_for(self, p_obj, R_obj):
        _, r, Rr, _ = self.attached[0]
        Rh = clean(np.asarray(R_obj, float) @ Rr.T)
        return np.asarray(p_obj, float) - Rh @ r, Rh

    # ---- timing -------------------------------------------------------------------
    def dur(self, length, base=0.35, k=1.9):
        f = self.U(self.st["phase_jitter"])
        return max(0.2, (base + k * length) / (self.st["speed"] * self.speed_take) * f)

    def pause(self):
        return self.U(self.st["pause"])

    # ---- collision ----------------------------------------------------------------
    def _stack(self, bodies):
        cs, Rs, hs = [], [], []
        for b in bodies:
            c, R, h = b.world()
            cs.append(c)
            Rs.append(R)
            hs.append(h)
        if not cs:
            return np.zeros((0, 3)), np.zeros((0, 3, 3)), np.zeros((0, 3))
        return np.concatenate(cs), np.concatenate(Rs), np.concatenate(hs)

    def collides(self, motion):
        dur, fn = motion
        movers = [self.hand] + [b for b, _, _, _ in self.attached]
        statics = [b for b in self.bodies if b.exists and b not in movers]
        S = self._stack(statics)
        saved = [(b.p.copy(), b.R.copy()) for b in movers]

        def ov(t):
            self.set_hand(*fn(t))
            return overlap_matrix(self._stack(movers), S)
        try:
            o0, o1 = ov(0.0), ov(1.0)
            contact = (o0 > -1e-4) | (o1 > -1e-4)
            lim = np.where(contact, 7e-4, -np.minimum(0.008, 0.5 * np.minimum(-o0, -o1)))
            n = max(2, int(round(dur * FPS)))
            for i in range(1, n):
                if np.any(ov(i / n) > lim):
                    return True
            return False
        finally:
            for b, (p, R) in zip(movers, saved):
                b.p, b.R = p, R

    def free_pose_of(self, body, p, R=None, margin=0.02, ignore=()):
        """Would body at pose (p, R) stay clear (margin) of all other bodies (not the table)?"""
        saved = body.p.copy(), body.R.copy()
        body.p = np.array(p, float)
        if R is not None:
            body.R = np.array(R, float)
        lo_hi = body.aabb()
        body.p, body.R = saved
        lo, hi = lo_hi[:3], lo_hi[3:]
        x0, y0, x1, y1 = self.tb
        if lo[0] < x0 + 0.04 or lo[1] < y0 + 0.04 or hi[0] > x1 - 0.04 or hi[1] > y1 - 0.04:
            return False
        for b in self.bodies:
            if b is body or b is self.table or not b.exists or b in ignore:
                continue
            q = b.aabb()
            if np.all(lo - margin < q[3:]) and np.all(q[:3] < hi + margin):
                return False
        return True

    # ---- planning -----------------------------------------------------------------
    def _lateral(self, a, b):
        d = np.asarray(b, float) - np.asarray(a, float)
        d[2] = 0.0
        n = np.linalg.norm(d)
        if n < 1e-6 or self.st["curve"] <= 0:
            return np.zeros(3)
        perp = np.array([-d[1], d[0], 0.0]) / n
        return perp * self.U(-self.st["curve"], self.st["curve"])

    def plan_reach(self, target, arrive, R_target=None, depart=None, base=0.35):
        """Free hand (or with a held object) along an arc to target, arriving along -arrive."""
        p0, R0 = self.pose()
        target = np.asarray(target, float)
        if depart is None and not self.entered:
            depart = self.first_depart()
        if depart is None:
            d = target - p0
            d[2] = 0.0
            depart = 0.25 * d + EZ * 0.05
        self.entered = True
        lat = self._lateral(p0, target)
        for k in range(24):
            up = EZ * (0.025 * k)
            P = [p0, p0 + depart + up + lat, target + np.asarray(arrive) + up + lat, target]
            fn = bezier(P, R0, R_target, (0.1, 0.9))
            motion = (self.dur(path_length(fn), base=base), fn)
            if not self.collides(motion):
                return motion
        raise PlanError(f"reach {self.action}/{self.demo}")

    def plan_carry(self, p_obj, R_obj=None, rwin=(0.15, 0.85), lift=None, hover=None,
                   style=None, base=0.45):
        """Move the held body to (p_obj, R_obj); hover: finish with a vertical descent."""
        body = self.attached[0][0]
        R_obj = body.R.copy() if R_obj is None else R_obj
        ph1, Rh1 = self.hand_for(p_obj, R_obj)
        p0, R0 = self.pose()
        style = style or self.st["carry"]
        lift = self.U(self.st["lift"]) if lift is None else lift
        end = ph1 + EZ * hover if hover else ph1
        lat = self._lateral(p0, end)
        for k in range(24):
            h = lift + 0.02 * k
            if style == "arc":
                hc = h / 0.75
                P = [p0, p0 + EZ * hc + lat, end + EZ * hc + lat, end]
                fn = bezier(P, R0, Rh1, rwin)
                parts = [(self.dur(path_length(fn), base=base), fn)]
            else:
                ztop = max(p0[2] + h, end[2] + 0.4 * h)
                W1 = np.array([p0[0], p0[1], ztop])
                W2 = np.array([end[0], end[1], ztop])
                parts = [(self.dur(ztop - p0[2], base=0.3), line(p0, W1, R0)),
                         (self.U(self.st["dwell"]), hold(W1, R0)),
                         (self.dur(np.linalg.norm(W2 - W1), base=0.35), line(W1, W2, R0, Rh1)),
                         (self.U(self.st["dwell"]), hold(W2, Rh1)),
                         (self.dur(ztop - end[2], base=0.3), line(W2, end, Rh1))]
            if hover:
                parts += [(self.U(self.st["dwell"]), hold(end, Rh1)),
                          (self.dur(hover, base=0.4, k=3.0), line(end, ph1, Rh1))]
            motion = concat(parts)
            if not self.collides(motion):
                return motion
        raise PlanError(f"carry {self.action}/{self.demo}")

    def plan_line(self, target, R_target=None, base=0.3, k=1.9, check=True):
        p0, R0 = self.pose()
        fn = line(p0, target, R0, R_target)
        motion = (self.dur(np.linalg.norm(np.asarray(target) - p0), base=base, k=k), fn)
        if check and self.collides(motion):
            raise PlanError(f"line {self.action}/{self.demo}")
        return motion

    # ---- grasping -----------------------------------------------------------------
    def grip_mode(self, body):
        g = self.st["grip"]
        lo_hi = body.aabb()
        if g == "auto":
            return "top" if lo_hi[5] - lo_hi[2] < 0.06 else "side"
        return g

    def side_contact(self, body, n):
        lo_hi = body.aabb()
        lo, hi = lo_hi[:3], lo_hi[3:]
        hh, sq = self.hh, self.st["squeeze"]
        i = 0 if n[0] else 1
        sgn = n[i]
        j = 1 - i
        p = (lo + hi) / 2.0
        p[i] = (hi[i] if sgn > 0 else lo[i]) + sgn * (hh[i] - sq)
        p[j] += self.U(-0.2, 0.2) * max(0.0, (hi[j] - lo[j]) - 0.01)
        H = hi[2] - lo[2]
        level = self.st["grip_level"]
        if level == "low":
            b = self.U(0.003, 0.006)
        elif level == "mid":
            b = H / 2 - hh[2] + self.U(-0.003, 0.003)
        else:
            b = H - 0.6 * min(H, 2 * hh[2]) + self.U(-0.003, 0.003)
        b = min(max(b, 0.003), H - 0.012)
        p[2] = lo[2] + b + hh[2]
        return p

    def top_contact(self, body):
        lo_hi = body.aabb()
        lo, hi = lo_hi[:3], lo_hi[3:]
        p = (lo + hi) / 2.0
        for a in (0, 1):
            p[a] += self.U(-0.2, 0.2) * (hi[a] - lo[a])
        p[2] = hi[2] + self.hh[2] - self.st["squeeze"]
        return p

    def side_free(self, body, n, p):
        """Is the hand box at p (and on its way in along n) clear of other bodies?"""
        n3 = np.array([n[0], n[1], 0.0])
        for q in (p, p + n3 * 0.05, p + n3 * 0.10):
            lo = q - self.hh - np.array([0.02, 0.02, 0.002])
            hi = q + self.hh + np.array([0.02, 0.02, 0.002])
            for b in self.bodies:
                if b is body or b is self.table or not b.exists:
                    continue
                bb = b.aabb()
                if np.all(lo < bb[3:]) and np.all(bb[:3] < hi):
                    return False
        return True

    def choose_side(self, body, prefs):
        cands = list(prefs) + [s for s in SIDES if s not in prefs]
        for n in cands:
            p = self.side_contact(body, n)
            if self.side_free(body, n, p):
                return n, p
        raise PlanError("no free side")

    def grasp(self, body, mode=None, side=None):
        """Reach, touch body and hold it; returns nothing (normal kept with the grip)."""
        st = self.st
        mode = mode or self.grip_mode(body)
        lo_hi = body.aabb()
        if mode == "side" and lo_hi[5] - lo_hi[2] < 0.02:
            mode = "top"
        if mode == "top":
            n = EZ.copy()
            pc = self.top_contact(body)
            pre = pc + EZ * self.U(st["approach_dist"])
            arrive = EZ * 0.08
        else:
            if side is None:
                side, pc = self.choose_side(body, st["side_pref"])
            else:
                pc = self.side_contact(body, side)
            n = np.array([side[0], side[1], 0.0])
            pre = pc + n * self.U(st["approach_dist"]) + EZ * self.U(0.0, 0.01)
            arrive = n * 0.06 + EZ * 0.03
        self.run(self.plan_reach(pre, arrive))
        if st["hesitate"]:
            self.idle(self.U(0.25, 0.6))
            jitter = np.array([self.U(-0.015, 0.015), self.U(-0.015, 0.015), self.U(0.0, 0.015)])
            self.run(self.plan_line(pre + jitter, base=0.25))
            self.idle(self.U(0.1, 0.3))
        p0, R0 = self.pose()
        motion = (self.U(st["final_dur"]), line(p0, pc, R0))
        if self.collides(motion):
            raise PlanError("final approach")
        self.run(motion)
        self.attach(body, n)
        self.expect_touch.append(body)
        self.idle(self.pause())

    def release_and_leave(self):
        st = self.st
        self.idle(self.U(st["release_pause"]))
        n = self.detach()
        p, R = self.pose()
        d = self.U(0.04, 0.07)
        up = 0.0 if abs(n[2]) > 0.7 else 0.01
        target = p + n * d + EZ * up
        self.run(self.plan_line(target, base=0.25))
        self.leave()

    def leave(self):
        p0, _ = self.pose()
        e = self.st["entry"]
        ex = self.exit
        if e == "rest":
            arrive = EZ * 0.06
        elif e == "right":
            arrive = -EX * 0.15
        elif e == "above":
            arrive = -EZ * 0.2
        else:
            arrive = -EY * 0.15
        depart = EZ * 0.06 + 0.15 * (ex - p0) * np.array([1, 1, 0])
        self.run(self.plan_reach(ex, arrive, R_target=I3, depart=depart))
        self.idle(self.U(self.st["postroll"]))

    def enter(self):
        self.snapshot()  # frame 0
        self.idle(self.U(self.st["preroll"]))

    def first_depart(self):
        e = self.st["entry"]
        return {"rest": EZ * 0.05, "right": -EX * 0.15, "above": -EZ * 0.15,
                "far": -EY * 0.15}[e]

    # ---- placement ----------------------------------------------------------------
    def sample_xy(self, half_xy, area=None, avoid=(), margin=0.03, tries=400):
        """A free spot in area for a footprint of half sizes half_xy."""
        x0, y0, x1, y1 = area or self.work_area()
        half_xy = np.asarray(half_xy, float)
        for _ in range(tries):
            c = np.array([self.U(x0 + half_xy[0], max(x0 + half_xy[0], x1 - half_xy[0])),
                          self.U(y0 + half_xy[1], max(y0 + half_xy[1], y1 - half_xy[1]))])
            if all(not rect_hit(c - half_xy - margin, c + half_xy + margin, lo, hi)
                   for lo, hi in avoid):
                return c
        raise PlanError("no free spot")

    def spot_near(self, centre, dist, half_xy, avoid=(), margin=0.03, tries=400,
                  inside=0.05, dirs=None):
        x0, y0, x1, y1 = self.tb
        half_xy = np.asarray(half_xy, float)
        for _ in range(tries):
            if dirs is not None:
                a = self.rng.choice(dirs)
                a = float(a) + self.U(-0.35, 0.35)
            else:
                a = self.U(0, 2 * math.pi)
            c = np.asarray(centre, float)[:2] + self.U(*dist) * np.array([math.cos(a), math.sin(a)])
            if (c[0] - half_xy[0] < x0 + inside or c[0] + half_xy[0] > x1 - inside
                    or c[1] - half_xy[1] < y0 + inside or c[1] + half_xy[1] > y1 - inside):
                continue
            if all(not rect_hit(c - half_xy - margin, c + half_xy + margin, lo, hi)
                   for lo, hi in avoid):
                return c
        raise PlanError("no spot near")

    def footprints(self, bodies=None):
        out = []
        for b in bodies if bodies is not None else self.bodies:
            if b is self.table or not b.exists:
                continue
            q = b.aabb()
            out.append((q[:2], q[3:5]))
        return out

    def add_distractors(self, keepout):
        lo_n, hi_n = self.st["distractors"]
        n = int(self.rng.integers(lo_n, hi_n + 1))
        x0, y0, x1, y1 = self.tb
        area = (x0 + 0.05, y0 + 0.05, x1 - 0.05, y1 - 0.05)
        avoid = list(keepout) + self.footprints() + self.entry_keepout()
        for _ in range(n):
            size = np.array([self.U(0.025, 0.08), self.U(0.025, 0.08), self.U(0.02, 0.10)])
            try:
                c = self.sample_xy(size[:2] / 2, area=area, avoid=avoid, margin=0.05)
            except PlanError:
                continue
            self.add(Body(self.names.obj("box"), "object", box(size),
                              (c[0], c[1], size[2] / 2), role="distractor"))
            avoid.append((c - size[:2] / 2, c + size[:2] / 2))
        self.notes.append(f"{n} distractor(s)")

    # ---- output -------------------------------------------------------------------
    def to_json(self):
        kinds = {"hand": [], "ground": [], "object": []}
        for b in [self.hand] + self.bodies:
            kinds[b.kind].append(b.name)
        order = [n for k in self.st["order"] for n in kinds[k]]
        frames = []
        for k, (rec, destroyed) in enumerate(self.frames):
            boxes = {}
            for name in order:
                if name in rec and rec[name][0]:
                    boxes[name] = [round(float(v), 5) + 0.0 for v in rec[name][1]]
            fr = {"t": round(self.t0 + k / FPS, 6), "boxes": boxes}
            if destroyed:
                fr["destroyed"] = destroyed
            frames.append(fr)
        kind_of = {b.name: b.kind for b in [self.hand] + self.bodies}
        return {
            "format": "esec-tracks/1", "fps": FPS, "units": "m",
            "view": {k: [float(c) + 0.0 for c in v] for k, v in self.view.items()},
            "objects": [{"id": n, "kind": kind_of[n]} for n in order],
            "frames": frames,
            "meta": {"set": "heldout2", "action": self.action, "demonstrator": self.demo,
                     "take": self.take_no, "notes": self.notes},
        }


def rect_hit(lo1, hi1, lo2, hi2):
    return bool(np.all(lo1 < hi2) and np.all(lo2 < hi1))


def corridor(a, b, half):
    a, b = np.asarray(a, float)[:2], np.asarray(b, float)[:2]
    return (np.minimum(a, b) - half, np.maximum(a, b) + half)


def footprint(c, size, extra=0.0):
    c, size = np.asarray(c, float)[:2], np.asarray(size, float)[:2]
    return (c - size / 2 - extra, c + size / 2 + extra)


# --------------------------------------------------------------------------------------
# The ten actions
# --------------------------------------------------------------------------------------
def block_on_table(tk, hint, size, xy, role):
    size = np.asarray(size, float)
    return tk.add(Body(tk.names.obj(hint), "object", box(size),
                       (xy[0], xy[1], size[2] / 2), role=role))


def act_put_on_top(tk, take_down=False):
    U = tk.U
    base = np.array([U(0.06, 0.12), U(0.06, 0.12), U(0.025, 0.08)])
    cube = np.array([U(0.035, 0.055), U(0.035, 0.055), U(0.03, 0.06)])
    cube[:2] = np.minimum(cube[:2], base[:2] - 0.01)
    cb = tk.sample_xy(base[:2] / 2 + 0.04)
    off = np.array([U(-0.3, 0.3), U(-0.3, 0.3)]) * (base[:2] - cube[:2]) / 2
    cc = tk.spot_near(cb, (0.16, 0.30), cube[:2] / 2 + 0.04, avoid=[footprint(cb, base)])
    B = block_on_table(tk, "base", base, cb, "base")
    if take_down:
        A = tk.add(Body(tk.names.obj("cube"), "object", box(cube),
                        (cb[0] + off[0], cb[1] + off[1], base[2] + cube[2] / 2), role="moved"))
        target = np.array([cc[0], cc[1], cube[2] / 2])
    else:
        A = block_on_table(tk, "cube", cube, cc, "moved")
        target = np.array([cb[0] + off[0], cb[1] + off[1], base[2] + cube[2] / 2])
    keep = [corridor(cb, cc, 0.08), footprint(cb, base, 0.05), footprint(cc, cube, 0.08)]
    tk.add_distractors(keep)
    tk.tool_touch.append((A, B))
    tk.enter()
    tk.grasp(A)
    tk.run(tk.plan_carry(target))
    tk.release_and_leave()


def act_take_down(tk):
    act_put_on_top(tk, take_down=True)


def act_push(tk):
    U, st = tk.U, tk.st
    size = np.array([U(0.04, 0.08), U(0.04, 0.08), U(0.035, 0.07)])
    dist = U(st["push_dist"])
    prefs = list(st["push_dir"])
    d2 = np.array(prefs[int(tk.rng.integers(len(prefs)))], float)
    lat = np.array([-d2[1], d2[0]]) * U(-st["push_lateral"], st["push_lateral"])
    move = d2 * dist + lat * dist
    x0, y0, x1, y1 = tk.work_area(0.10, 0.09)
    lo = np.array([x0, y0]) + size[:2] / 2 - np.minimum(move, 0)
    hi = np.array([x1, y1]) - size[:2] / 2 - np.maximum(move, 0)
    if np.any(lo > hi):
        raise PlanError("push too long")
    c = np.array([U(lo[0], hi[0]), U(lo[1], hi[1])])
    Bk = block_on_table(tk, "block", size, c, "pushed")
    end = c + move
    keep = [corridor(c - d2 * 0.12, end, np.max(size[:2]) / 2 + 0.06)]
    tk.add_distractors(keep)
    tk.enter()
    # contact on the face opposite to the push
    side = (int(-d2[0]), int(-d2[1]))
    pc = tk.side_contact(Bk, side)
    hb = U(st["push_height"])
    pc[2] = min(hb, size[2] - 0.012) + tk.hh[2]
    n = np.array([side[0], side[1], 0.0])
    pre = pc + n * U(st["approach_dist"]) + EZ * U(0.0, 0.01)
    tk.run(tk.plan_reach(pre, n * 0.06 + EZ * 0.04))
    if st["hesitate"]:
        tk.idle(U(0.25, 0.6))
    p0, R0 = tk.pose()
    tk.run((U(st["final_dur"]), line(p0, pc, R0)))
    tk.attach(Bk, n)
    tk.expect_touch.append(Bk)
    tk.idle(tk.pause())
    p0, R0 = tk.pose()
    target = p0 + np.array([move[0], move[1], 0.0])
    if st["push_lateral"] > 0:
        bend = np.array([-d2[1], d2[0], 0.0]) * U(-0.02, 0.02)
        fn = bezier([p0, p0 + (target - p0) / 3 + bend, p0 + 2 * (target - p0) / 3 + bend,
                     target], R0)
    else:
        fn = line(p0, target, R0)
    motion = (tk.dur(dist, base=0.5, k=3.0), fn)
    if tk.collides(motion):
        raise PlanError("push path")
    tk.run(motion)
    tk.release_and_leave()


def act_shake(tk):
    U, st = tk.U, tk.st
    size = np.array([U(0.035, 0.065), U(0.035, 0.065), U(0.035, 0.08)])
    c = tk.sample_xy(size[:2] / 2 + 0.05)
    Bk = block_on_table(tk, "cube", size, c, "shaken")
    tk.add_distractors([footprint(c, size, 0.12)])
    tk.enter()
    tk.grasp(Bk)
    amp = U(st["shake_amp"])
    freq = U(st["shake_freq"])
    cycles = int(tk.rng.integers(st["shake_cycles"][0], st["shake_cycles"][1] + 1))
    wob = math.radians(st["shake_wobble"])
    mode = st["shake_mode"]
    lift = max(U(st["lift"]), (amp if mode != "lateral" else 0.0) + 0.03 + wob * 0.08)
    p0, R0 = tk.pose()
    up = p0 + EZ * lift + np.array([U(-0.02, 0.02), U(-0.02, 0.02), 0.0])
    tk.run(tk.plan_line(up, base=0.35))
    T = cycles / freq
    axis_h = np.array([U(-1, 1), U(-1, 1), 0.0])
    axis_h /= np.linalg.norm(axis_h)
    lat_dir = np.array([axis_h[1], -axis_h[0], 0.0])
    ph = [U(0, 2 * math.pi) for _ in range(3)]
    amps = [U(0.5, 1.0) * amp for _ in range(3)]
    pu, Ru = tk.pose()

    def fn(t):
        env = window(t, 0.0, 0.12) * (1.0 - window(t, 0.88, 1.0))
        w = 2 * math.pi * cycles * t
        if mode == "vertical":
            off = EZ * amp * math.sin(w)
        elif mode == "lateral":
            off = lat_dir * amp * math.sin(w)
        else:
            off = (EZ * amps[0] * math.sin(w + ph[0])
                   + lat_dir * amps[1] * math.sin(1.3 * w + ph[1])
                   + axis_h * amps[2] * math.sin(0.7 * w + ph[2]))
        R = Ru if wob == 0 else rotation(axis_h, wob * env * math.sin(w)) @ Ru
        return pu + env * off, R
    motion = (T, fn)
    if tk.collides(motion):
        raise PlanError("shake")
    tk.run(motion)
    back = np.array([c[0] + U(-0.03, 0.03), c[1] + U(-0.03, 0.03), size[2] / 2])
    if not tk.free_pose_of(Bk, back, margin=0.02):
        back = np.array([c[0], c[1], size[2] / 2])
    tk.run(tk.plan_carry(back, lift=0.02, style="arc"))
    tk.release_and_leave()


def act_lay(tk):
    U, st = tk.U, tk.st
    a, b = U(0.03, 0.055), U(0.03, 0.06)
    H = U(0.10, 0.16)
    size = np.array([a, b, H])
    c = tk.sample_xy(size[:2] / 2 + 0.10)
    Bk = block_on_table(tk, "bar", size, c, "laid")
    mode = tk.grip_mode(Bk)
    # where it will tip: for a side grip away from the hand, for a top grip any free way
    if mode == "side":
        side, _ = tk.choose_side(Bk, st["side_pref"])
        n = np.array([side[0], side[1], 0.0])
        axis = np.cross(n, EZ)
        tip = -n
    else:
        side = None
        d = SIDES[int(tk.rng.integers(4))]
        tip = np.array([d[0], d[1], 0.0])
        axis = np.cross(EZ, tip)
    R1 = clean(rotation(axis, math.pi / 2))
    ext = np.abs(R1) @ size
    dist = H / 2 + size[:2] @ np.abs(tip[:2]) / 2 + U(0.0, 0.06)
    target = np.array([c[0] + tip[0] * dist, c[1] + tip[1] * dist, ext[2] / 2])
    target[:2] += np.array([-tip[1], tip[0]]) * U(-0.03, 0.03)
    keep = [footprint(c, size, 0.1), footprint(target, ext, 0.1)]
    tk.add_distractors(keep)
    if not tk.free_pose_of(Bk, target, R1, margin=0.02, ignore=(Bk,)):
        raise PlanError("lay target")
    tk.enter()
    tk.grasp(Bk, mode=mode, side=side)
    lift = U(st["lift"]) if st["carry"] != "lml" else U(st["lift"]) * 0.6
    tk.run(tk.plan_carry(target, R1, rwin=(0.12, 0.8), lift=lift))
    tk.release_and_leave()


def occluded_hook(block, cover, camera):
    def hook(tk):
        if not block.exists:
            return
        q = block.aabb()
        c = cover.aabb()
        # hidden only while fully enclosed: the cover rests on the table around it
        # (and then, of course, no corner of the block can be seen past its walls)
        if not (np.all(c[:2] <= q[:2]) and np.all(q[3:5] <= c[3:5]) and abs(c[2]) < 1e-6
                and c[5] > q[5]):
            block.visible = True
            return
        lo, hi = q[:3] + 1e-4, q[3:] - 1e-4
        cc, RR, hh = cover.world()
        for corner in np.array(np.meshgrid(*zip(lo, hi), indexing="ij")).reshape(3, -1).T:
            if not any(seg_hits_box(corner, camera, cc[k], RR[k], hh[k])
                       for k in range(len(cc))):
                block.visible = True
                return
        block.visible = False
    return hook


def act_hide(tk, uncover=False):
    U, st = tk.U, tk.st
    bs = np.array([U(0.03, 0.055), U(0.03, 0.055), U(0.03, 0.06)])
    gap = np.array([U(st["cover_margin"]), U(st["cover_margin"])])
    w, t = U(0.004, 0.009), U(0.004, 0.009)
    oxy = bs[:2] + 2 * (gap + w)
    oh = bs[2] + t + U(st["cover_extra"])
    oh = max(oh, 0.045)
    cs = np.array([oxy[0], oxy[1], oh])
    cb = tk.sample_xy(cs[:2] / 2 + 0.05)
    Bk = block_on_table(tk, "block", bs, cb, "hidden")
    off = np.array([U(-1, 1) * (gap[0] - 0.002), U(-1, 1) * (gap[1] - 0.002)])
    cc = tk.spot_near(cb, (0.18, 0.32), cs[:2] / 2 + 0.04, avoid=[footprint(cb, cs)])
    over = np.array([cb[0] + off[0], cb[1] + off[1], oh / 2])
    away = np.array([cc[0], cc[1], oh / 2])
    Cv = tk.add(Body(tk.names.obj("cover"), "object",
                     cover_parts(cs[0], cs[1], oh, w, t), over if uncover else away,
                     role="cover"))
    keep = [corridor(cb, cc, 0.1), footprint(cb, cs, 0.07), footprint(cc, cs, 0.07)]
    tk.add_distractors(keep)
    hook = occluded_hook(Bk, Cv, tk.camera)
    tk.hooks.append(hook)
    hook(tk)
    tk.tool_touch.append((Cv, Bk))
    tk.notes.append(f"cover {cs[0]:.3f}x{cs[1]:.3f}x{oh:.3f} m over a "
                    f"{bs[0]:.3f}x{bs[1]:.3f}x{bs[2]:.3f} m block")
    tk.enter()
    tk.grasp(Cv)
    if uncover:
        p0, _ = tk.pose()
        rise = bs[2] + U(0.01, 0.03)
        tk.run(tk.plan_line(p0 + EZ * rise, base=0.35, k=2.5))
        tk.run(tk.plan_carry(away + np.array([0, 0, 0.0])))
    else:
        tk.run(tk.plan_carry(over, hover=bs[2] + U(0.01, 0.03)))
    tk.release_and_leave()


def act_uncover(tk):
    act_hide(tk, uncover=True)


def act_stir(tk):
    U, st = tk.U, tk.st
    ox, oy = U(0.11, 0.17), U(0.11, 0.17)
    oh = U(st["bowl_height"])
    w, bt = U(0.004, 0.008), U(0.005, 0.009)
    cb = tk.sample_xy(np.array([ox, oy]) / 2 + 0.05)
    Bw = tk.add(Body(tk.names.obj("bowl"), "object", bowl_parts(ox, oy, oh, w, bt),
                     (cb[0], cb[1], oh / 2), role="container"))
    s = U(0.010, 0.016)
    iu = int(tk.rng.integers(2))
    sgn = float(tk.rng.choice([-1.0, 1.0]))      # which end the hand takes
    u = I3[iu] * sgn
    e_along = 2 * tk.hh[iu]
    gap = U(st["stir_gap"])
    tip_z = bt + gap
    tilt = math.radians(U(st["stir_tilt"]))
    L = (oh - tip_z) / math.cos(tilt) + e_along + 0.025 + U(0.03, 0.08)
    size = np.zeros(3)
    size[iu] = L
    size[1 - iu] = s
    size[2] = s
    cs = tk.spot_near(cb, (max(ox, oy) / 2 + 0.06, max(ox, oy) / 2 + 0.16), size[:2] / 2 + 0.02,
                      avoid=[footprint(cb, (ox, oy))], margin=0.04)
    Sk = tk.add(Body(tk.names.obj("spoon"), "object", box(size), (cs[0], cs[1], s / 2),
                     role="stirrer"))
    rest_pose = Sk.p.copy()
    keep = [footprint(cb, (ox, oy), 0.08), footprint(cs, size, 0.08), corridor(cb, cs, 0.08)]
    tk.add_distractors(keep)
    tk.tool_touch.append((Sk, Bw))
    tk.enter()
    # grip from above near the end +u
    pc = np.array([cs[0], cs[1], s + tk.hh[2] - st["squeeze"]])
    pc[:2] += u[:2] * (L / 2 - e_along / 2 - U(0.0, 0.015))
    pc[1 - iu] += U(-0.004, 0.004)
    tk.run(tk.plan_reach(pc + EZ * U(st["approach_dist"]), EZ * 0.08))
    if st["hesitate"]:
        tk.idle(U(0.25, 0.6))
    p0, R0 = tk.pose()
    tk.run((U(st["final_dur"]), line(p0, pc, R0)))
    tk.attach(Sk, EZ)
    tk.expect_touch.append(Sk)
    tk.idle(tk.pause())
    # stand it up (hand end up), tilted by `tilt` from the vertical
    axis = np.cross(EZ, u)
    phi = math.pi / 2 - tilt
    Rs = clean(rotation(axis, -phi))
    tip_local = -u * L / 2          # the stick's frame is the world frame at rest
    shift = -u * 0.5 * (oh - tip_z) * math.tan(tilt)
    tip_stir = np.array([cb[0], cb[1], tip_z]) + shift
    p_stir = tip_stir - Rs @ tip_local
    p_stir[2] += tip_z - (p_stir[2] - (np.abs(Rs) @ (size / 2))[2])   # lowest corner at tip_z
    rim_clear = U(0.02, 0.05)
    p_ready = p_stir + EZ * (oh - tip_z + rim_clear)
    tk.run(tk.plan_carry(p_ready, Rs, rwin=(0.1, 0.75), lift=U(0.03, 0.08)))
    hs, _ = tk.hand_for(p_stir, Rs)
    tk.run(tk.plan_line(hs, base=0.4, k=2.5))
    # stirring: the largest circle that keeps the stick clear of the walls
    Rh = tk.hand.R.copy()
    ell = st["stir_ellipse"]
    ph0 = U(0, 2 * math.pi)

    def circle(r, ang):
        return hs + r * np.array([math.cos(ang), ell * math.sin(ang), 0.0])

    def clear(r):
        saved = tk.pose()
        try:
            for k in range(24):
                tk.set_hand(circle(r, 2 * math.pi * k / 24), Rh)
                ov = overlap_matrix(tk._stack([Sk]), tk._stack([Bw]))
                if gap > 0 and np.any(ov > -0.003):
                    return False
                if gap == 0 and np.any(ov[:, 1:] > -0.003):
                    return False
            return True
        finally:
            tk.set_hand(*saved)
    lo_r, hi_r = 0.0, 0.1
    for _ in range(20):
        mid = (lo_r + hi_r) / 2
        lo_r, hi_r = (mid, hi_r) if clear(mid) else (lo_r, mid)
    r = lo_r * U(0.55, 0.85)
    if r < 0.004:
        raise PlanError("bowl too small to stir")
    n_c = int(tk.rng.integers(st["stir_circles"][0], st["stir_circles"][1] + 1))
    period = U(st["stir_period"])
    sense = st["stir_dir"]

    def stir(t):
        rr = r * window(t, 0.0, 0.15) * (1.0 - window(t, 0.85, 1.0))
        ang = ph0 + sense * 2 * math.pi * n_c * (t - math.sin(2 * math.pi * t) / (2 * math.pi))
        p = hs + rr * np.array([math.cos(ang), ell * math.sin(ang), 0.0])
        if st["stir_ellipse"] < 1.0:
            p = p + EZ * 0.003 * (1 - math.cos(2 * math.pi * 2 * n_c * t)) * 0.5
        return p, Rh
    tk.run((n_c * period, stir))
    tk.run(tk.plan_line(hs + EZ * (oh - tip_z + U(0.02, 0.05)), base=0.35, k=2.5))
    # put the spoon down
    if st["tool_end"] == "back":
        down = rest_pose + np.array([U(-0.01, 0.01), U(-0.01, 0.01), 0.0])
        if not tk.free_pose_of(Sk, down, I3, margin=0.01, ignore=(Sk,)):
            down = rest_pose
    else:
        avoid = tk.footprints([b for b in tk.bodies if b is not Sk])
        c2 = tk.spot_near(cb, (max(ox, oy) / 2 + 0.05, max(ox, oy) / 2 + 0.12),
                          size[:2] / 2 + 0.01, avoid=avoid, margin=0.03)
        down = np.array([c2[0], c2[1], s / 2])
    tk.run(tk.plan_carry(down, I3, rwin=(0.1, 0.8), lift=0.05, hover=0.03))
    tk.release_and_leave()


class Kerf:
    """The slit a blade makes in a block; splits the block when the slit is through."""

    def __init__(self, tk, target, knife, iw, w_c, tb, split_gap):
        self.tk, self.target, self.knife = tk, target, knife
        q = target.aabb()
        self.lo, self.hi = q[:3].copy(), q[3:].copy()
        self.H = self.hi[2] - self.lo[2]
        self.iw, self.w_c, self.tb, self.split_gap = iw, w_c, tb, split_gap
        self.depth = 0.0
        self.active = False
        self.split_frame = None
        self.pieces = []

    def boxes(self):
        iw, a, b = self.iw, self.w_c - self.tb / 2, self.w_c + self.tb / 2
        left_hi = self.hi.copy()
        left_hi[iw] = a
        right_lo = self.lo.copy()
        right_lo[iw] = b
        out = [(self.lo.copy(), left_hi), (right_lo, self.hi.copy())]
        rest = self.H - self.depth
        if rest > 1e-7:
            blo, bhi = self.lo.copy(), self.hi.copy()
            blo[iw], bhi[iw] = a, b
            bhi[2] = self.lo[2] + rest
            out.append((blo, bhi))
        return out

    def __call__(self, tk):
        if not self.active or self.split_frame is not None:
            return
        c, R, h = self.knife.world()
        edge = c[0][2] - (np.abs(R[0]) @ h[0])[2]
        d = self.hi[2] - edge
        if d > self.depth + 1e-12:
            self.depth = min(d, self.H)
            p = self.target.p
            self.target.set_parts([((lo + hi) / 2 - p, (hi - lo) / 2) for lo, hi in self.boxes()])
        if self.depth >= self.H - self.split_gap - 1e-9:
            self.target.exists = False
            self.target.visible = False
            self.target.destroyed = True
            for k, (lo, hi) in enumerate(self.boxes()[:2]):
                piece = tk.add(Body(tk.names.piece(self.target.name, k), "object",
                                    box(hi - lo), (lo + hi) / 2, role="piece"))
                self.pieces.append(piece)
            self.split_frame = len(tk.frames)


def act_cut(tk, chop=False):
    U, st = tk.U, tk.st
    iu = int(tk.rng.integers(2))        # the knife lies along axis iu
    iw = 1 - iu                          # the cut runs across axis iw
    su = float(tk.rng.choice([-1.0, 1.0]))   # the handle points to su along iu
    size = np.zeros(3)
    size[iw] = U(0.09, 0.15)
    size[iu] = U(0.045, 0.075)
    size[2] = U(0.03, 0.06)
    if chop:
        Lb, hb, tb = U(0.10, 0.15), U(0.05, 0.075), U(0.003, 0.005)
        amp = 0.0
    else:
        Lb = max(U(st["knife_len"]) - 0.10, size[iu] + 0.04)
        hb, tb = U(0.026, 0.04), U(0.0015, 0.003)
        amp = min(U(st["cut_amp"]), (Lb - size[iu] - 0.015) / 2)
    Lh, hh, th = U(0.09, 0.12), U(0.018, 0.023), U(0.016, 0.021)
    hb = max(hb, hh + 0.007)
    ct = tk.sample_xy(size[:2] / 2 + 0.05, area=tk.work_area(0.2, 0.13))
    T = block_on_table(tk, "carrot" if chop else "bread", size, ct, "cut")
    # the knife: cutting pose R_cut (blade vertical, edge down), lying pose R_flat
    xu = I3[iu] * su
    R_cut = np.column_stack([xu, np.cross(EZ, xu), EZ])
    rho = float(tk.rng.choice([-1.0, 1.0]))
    R_flat = clean(R_cut @ rotation(EX, rho * math.pi / 2))
    Kn = tk.add(Body(tk.names.obj("cleaver" if chop else "knife"), "object",
                     knife_parts(Lb, hb, tb, Lh, hh, th), (0, 0, 0), R_flat, role="blade"))
    # rest: lying flat beside the block, parallel to the cut
    e = tk.hh * 2
    spine = R_flat @ EZ                       # horizontal, from the edge towards the spine
    e_u, e_s = e[iu], e[iw]
    a_h = max(e_u / 2 + 0.006, min(Lh - e_u / 2, Lh * U(0.45, 0.6)))
    delta = U(0.002, hh - 0.013)
    off_s = e_s / 2 - hh + delta
    hand_rel = xu * a_h + spine * off_s       # hand centre (horizontal) from the knife origin
    sw = float(tk.rng.choice([-1.0, 1.0]))    # which side of the block the knife lies
    Kn.p = np.array([0.0, 0.0, th / 2])
    q0 = Kn.aabb()
    hc0 = Kn.p + hand_rel
    lo0 = np.minimum(q0[:2], hc0[:2] - tk.hh[:2])     # knife + hand footprint, at p = 0
    hi0 = np.maximum(q0[3:5], hc0[:2] + tk.hh[:2])
    x0, y0, x1, y1 = tk.tb

    def on_table(p):
        lo2, hi2 = lo0 + p[:2], hi0 + p[:2]
        return not (lo2[0] < x0 + 0.04 or lo2[1] < y0 + 0.04 or hi2[0] > x1 - 0.04
                    or hi2[1] > y1 - 0.04)
    found = None
    for _ in range(200):
        p = np.array([0.0, 0.0, th / 2])
        p[iu] = ct[iu] - (lo0[iu] + hi0[iu]) / 2 + U(-0.04, 0.04)
        gapw = U(0.04, 0.10)
        if sw > 0:
            p[iw] = ct[iw] + size[iw] / 2 + gapw - lo0[iw]
        else:
            p[iw] = ct[iw] - size[iw] / 2 - gapw - hi0[iw]
        if not on_table(p):
            sw = -sw
            continue
        found = p
        break
    if found is None:
        raise PlanError("knife rest")
    Kn.p = found
    rest_p = found.copy()
    q = Kn.aabb()
    hand_fp = (found + hand_rel)[:2]
    keep = [footprint(ct, size, 0.1), (np.minimum(q[:2], hand_fp - tk.hh[:2]) - 0.08,
                                       np.maximum(q[3:5], hand_fp + tk.hh[:2]) + 0.08),
            corridor(ct, found, 0.1)]
    tk.add_distractors(keep)
    tk.tool_touch.append((Kn, T))
    w_c = ct[iw] + U(-0.2, 0.2) * size[iw]
    split_gap = 0.0015
    kerf = Kerf(tk, T, Kn, iw, w_c, tb, split_gap)
    tk.hooks.append(kerf)
    tk.enter()
    # grip the handle from above, offset towards the spine
    pc = found + hand_rel
    pc[2] = th + tk.hh[2] - st["squeeze"]
    tk.run(tk.plan_reach(pc + EZ * U(st["approach_dist"]), EZ * 0.08))
    if st["hesitate"]:
        tk.idle(U(0.25, 0.6))
    p0, R0 = tk.pose()
    tk.run((U(st["final_dur"]), line(p0, pc, R0)))
    tk.attach(Kn, EZ)
    tk.expect_touch.append(Kn)
    tk.idle(tk.pause())
    # over the block, blade across it, handle beyond the block by the stroke and a margin
    top = size[2]
    o = np.zeros(3)
    o[iw] = w_c
    o[iu] = ct[iu] + su * (size[iu] / 2 + amp + U(0.01, 0.02))
    raise_h = U(st["chop_raise"]) if chop else U(0.02, 0.05)
    o[2] = top + hb + raise_h
    tk.run(tk.plan_carry(o, R_cut, rwin=(0.1, 0.7), lift=max(U(st["lift"]), 0.05)))
    p_ready, R_h = tk.pose()
    touch = p_ready - EZ * raise_h
    if not chop or st["chop_aim"]:
        tk.run((tk.dur(raise_h, base=0.4, k=3.0), line(p_ready, touch, R_h)))
        tk.idle(tk.pause() * (0.5 if chop else 1.0))
    kerf.active = True
    bottom = top if (st["cut_to_table"] if not chop else st["chop_to_table"]) else top - split_gap
    if not chop:
        n_s = int(tk.rng.integers(st["cut_strokes"][0], st["cut_strokes"][1] + 1))
        f = U(st["cut_freq"])
        Tsaw = n_s / f
        mix = U(0.2, 0.5)

        def saw(t):
            env = window(t, 0.0, 0.1) * (1.0 - window(t, 0.92, 1.0))
            du = amp * env * math.sin(2 * math.pi * n_s * t)
            g = mix * minjerk(t) + (1 - mix) * t
            return touch + xu * du - EZ * bottom * min(1.0, g), R_h
        tk.run((Tsaw, saw))
    else:
        if st["chop_aim"]:
            tk.run((tk.dur(raise_h, base=0.3), line(touch, p_ready, R_h)))
            tk.idle(U(0.1, 0.3))
        n_b = int(tk.rng.integers(st["chop_blows"][0], st["chop_blows"][1] + 1))
        depths = [bottom] if n_b == 1 else list(
            np.sort(np.array([U(0.15, 0.8) for _ in range(n_b - 1)]) * bottom)) + [bottom]
        for k, dk in enumerate(depths):
            p_up, _ = tk.pose()
            hit = touch - EZ * dk
            hit[iu] = p_up[iu]
            tk.run((U(st["chop_blow_dur"]), line(p_up, hit, R_h)))
            tk.idle(U(0.1, 0.35))
            if k < len(depths) - 1:
                up = hit + EZ * (U(st["chop_raise"]) + dk)
                if tk.demo == "dora":
                    up[iu] += U(-0.004, 0.004)
                tk.run((tk.dur(up[2] - hit[2], base=0.3), line(hit, up, R_h)))
                tk.idle(U(0.05, 0.3))
    tk.idle(U(0.2, 0.8))
    kerf.active = False
    if kerf.split_frame is None:
        raise PlanError("no split")
    tk.notes.append(f"split at frame {kerf.split_frame}")
    # out of the kerf, straight up, then put the knife down
    p_k, R_h = tk.pose()
    out = p_k + EZ * (bottom + U(0.02, 0.05))
    tk.run((tk.dur(out[2] - p_k[2], base=0.35), line(p_k, out, R_h)))
    if st["tool_end"] == "back":
        down = rest_p
    else:
        avoid = tk.footprints([b for b in tk.bodies if b is not Kn])
        found2 = None
        for _ in range(300):
            p = rest_p.copy()
            p[iw] = U(ct[iw] - 0.25, ct[iw] + 0.25)
            p[iu] = U(ct[iu] - 0.12, ct[iu] + 0.12)
            if not on_table(p):
                continue
            if any(rect_hit(lo0 + p[:2] - 0.03, hi0 + p[:2] + 0.03, lo, hi) for lo, hi in avoid):
                continue
            if np.linalg.norm(p[:2] - rest_p[:2]) < 0.08:
                continue
            found2 = p
            break
        down = found2 if found2 is not None else rest_p
    tk.run(tk.plan_carry(down, R_flat, rwin=(0.15, 0.8), lift=0.05, hover=0.03))
    tk.release_and_leave()


def act_chop(tk):
    act_cut(tk, chop=True)


ACT = {"hide": act_hide, "cut": act_cut, "chop": act_chop, "take_down": act_take_down,
       "put_on_top": act_put_on_top, "shake": act_shake, "lay": act_lay, "push": act_push,
       "uncover": act_uncover, "stir": act_stir}


def build(action, demo, take_no):
    """The finished Take (frames recorded). Retries with a new draw if planning fails."""
    last = None
    for attempt in range(12):
        tk = Take(action, demo, take_no, attempt)
        try:
            ACT[action](tk)
            return tk
        except PlanError as e:
            last = e
    raise RuntimeError(f"{action}_{demo}_{take_no}: {last}")


def recordings():
    for action in ACTIONS:
        for demo in DEMONSTRATORS:
            for take_no in TAKES:
                yield action, demo, take_no


def main(argv):
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    out = argv[1]
    os.makedirs(out, exist_ok=True)
    for action, demo, take_no in recordings():
        tk = build(action, demo, take_no)
        name = f"{action}_{demo}_{take_no}.json"
        data = tk.to_json()
        tmp = os.path.join(out, name + ".tmp")
        with open(tmp, "w") as f:
            json.dump(data, f, separators=(",", ":"))
        os.replace(tmp, os.path.join(out, name))
        n = len(data["frames"])
        print(f"{name}: {n} frames, {n / FPS:.1f} s, {len(data['objects'])} objects")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
