"""Physical sanity of a block-world choreography, checked on its boxes (no simulation).

Each object is a set of boxes: a solid box is one, a cover or a container its five
plates (walls ``WALL`` thick, as ``diagrams.block_world.block_sdf`` builds them).
``penetrations`` gives, per pair of objects, the deepest interpenetration over the
script (separating-axis test of the turned boxes); ``rest_errors`` how far each object
that the hand does not hold floats above or sinks into what it rests on (the table or
an object under it), at the start, at each release, after a split and at the end;
``grip_gaps`` the gap between the hand and the object at each grasp and release.
"""
from __future__ import annotations

import numpy as np

from esec_drake.block_world.actions import BOX, COVER, WALL
from esec_drake.block_world.choreography import PARKED


def plates(obj):
    """(offset from the body centre, half extents) of the boxes that make ``obj``."""
    sx, sy, sz = obj.size
    if obj.shape == BOX:
        return [(np.zeros(3), 0.5 * np.asarray(obj.size))]
    w = WALL
    lid_z = 0.5 * sz - 0.5 * w if obj.shape == COVER else -0.5 * sz + 0.5 * w
    wall_z = -0.5 * w if obj.shape == COVER else 0.5 * w
    parts = [((0, 0, lid_z), (sx, sy, w)),
             ((-0.5 * sx + 0.5 * w, 0, wall_z), (w, sy, sz - w)),
             ((0.5 * sx - 0.5 * w, 0, wall_z), (w, sy, sz - w)),
             ((0, -0.5 * sy + 0.5 * w, wall_z), (sx - 2 * w, w, sz - w)),
             ((0, 0.5 * sy - 0.5 * w, wall_z), (sx - 2 * w, w, sz - w))]
    return [(np.asarray(c, float), 0.5 * np.asarray(s, float)) for c, s in parts]


def exists(chor, name, t):
    return not np.allclose(chor.pose(name, t)[1], PARKED)


def obb_penetration(ca, Ra, ha, cb, Rb, hb) -> float:
    """Depth of the overlap of two turned boxes (0 if they are apart): the smallest
    overlap along the separating axes (their faces' normals and the edges' crosses)."""
    axes = [Ra[:, i] for i in range(3)] + [Rb[:, i] for i in range(3)]
    for i in range(3):
        for j in range(3):
            c = np.cross(Ra[:, i], Rb[:, j])
            n = np.linalg.norm(c)
            if n > 1e-6:
                axes.append(c / n)
    d = cb - ca
    depth = np.inf
    for L in axes:
        ra = np.sum(ha * np.abs(L @ Ra))
        rb = np.sum(hb * np.abs(L @ Rb))
        overlap = ra + rb - abs(L @ d)
        if overlap <= 0:
            return 0.0
        depth = min(depth, overlap)
    return float(depth)


def world_boxes(action, name, t):
    """[(centre, R, half extents)] of ``name``'s boxes at t."""
    obj = next(o for o in action.objects if o.name == name)
    R, p = action.choreography.pose(name, t)
    return [(p + R @ off, R, h) for off, h in plates(obj)]


def penetrations(action, rate: float = 50.0) -> dict:
    """{(a, b): deepest interpenetration in m} over the script, sampled at ``rate`` Hz
    (and at every submovement's start, middle and end)."""
    chor = action.choreography
    times = set(np.round(np.arange(0.0, chor.end, 1.0 / rate), 6))
    for path in list(chor.paths.values()) + list(chor.turns.values()):
        for m in path.moves:
            times.update((m.t0, m.t1, 0.5 * (m.t0 + m.t1)))
    names = action.names
    worst = {}
    for t in sorted(times):
        live = [n for n in names if exists(chor, n, t)]
        boxes = {n: world_boxes(action, n, t) for n in live}
        aabbs = {n: [(c - np.abs(R) @ h, c + np.abs(R) @ h) for c, R, h in boxes[n]] for n in live}
        for i, a in enumerate(live):
            for b in live[i + 1:]:
                depth = 0.0
                for x, (xl, xh) in zip(boxes[a], aabbs[a]):
                    for y, (yl, yh) in zip(boxes[b], aabbs[b]):
                        d = float(np.min(np.minimum(xh, yh) - np.maximum(xl, yl)))
                        if d <= 0:
                            continue
                        turned = not (np.allclose(x[1], np.eye(3)) and np.allclose(y[1], np.eye(3)))
                        depth = max(depth, obb_penetration(*x, *y) if turned else d)
                if depth > worst.get((a, b), 0.0):
                    worst[(a, b)] = depth
    return worst


def lowest_point(action, name, t) -> float:
    R, p = action.choreography.pose(name, t)
    obj = next(o for o in action.objects if o.name == name)
    h = 0.5 * np.asarray(obj.size)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    return float(np.min((corners @ R.T + p)[:, 2]))


def support_height(action, name, t) -> float:
    """The highest top, under ``name``'s footprint, of the table and the other objects
    (the hand excluded) at t: what ``name`` rests on."""
    chor = action.choreography
    box = chor.boxes([name], t)[0]
    best = 0.0
    for o in action.objects:
        if o.name in (name,) or o.kind in ("hand", "ground") or not exists(chor, o.name, t):
            continue
        b = chor.boxes([o.name], t)[0]
        overlap = np.all(np.minimum(box[3:5], b[3:5]) - np.maximum(box[:2], b[:2]) > 1e-4)
        if overlap and b[5] <= box[2] + 0.003:
            best = max(best, b[5])
    return best


def held(chor, name, t) -> bool:
    return any(g.obj == name and g.t_grasp <= t <= g.t_release for g in chor.grasps)


def rest_errors(action) -> dict:
    """{(name, t): lowest point minus what it rests on, m} for every object the hand does
    not hold, at the start, at every release (just after), after each split and at the end."""
    chor = action.choreography
    checks = [0.0, chor.end] + [g.t_release + 1e-3 for g in chor.grasps] + \
             [s.t + 1e-3 for s in chor.splits]
    out = {}
    for t in checks:
        for o in action.objects:
            if o.kind in ("hand", "ground") or not exists(chor, o.name, t) or held(chor, o.name, t):
                continue
            out[(o.name, round(t, 3))] = lowest_point(action, o.name, t) - support_height(action, o.name, t)
    return out


def box_gap(a, b) -> float:
    """Distance between two axis-aligned boxes (0 when they touch or overlap)."""
    d = np.maximum(0.0, np.maximum(a[:3] - b[3:], b[:3] - a[3:]))
    return float(np.linalg.norm(d))


def grip_gaps(action) -> dict:
    """{(obj, "grasp"|"release"): gap between the hand and the object} at those times."""
    chor = action.choreography
    out = {}
    for g in chor.grasps:
        for label, t in (("grasp", g.t_grasp), ("release", g.t_release)):
            hand, obj = chor.boxes([chor.hand, g.obj], t)
            out[(g.obj, label)] = box_gap(hand, obj)
    return out
