#!/usr/bin/env python3
"""Sanity checks of the held-out recordings.

Usage:  check.py OUT_DIR        (run with /work/main/.venv/bin/python)

For every recording generate.py would write:
  * the file loads with esec_drake's ``load_tracks``;
  * its boxes are exactly the bounding boxes of the generator's bodies (the scene is
    rebuilt in memory, deterministically, to get the bodies' parts: the walls of a cover,
    the blade and handle of a knife, ...);
  * on the file's boxes ("touching" = sharing a face or overlapping): the hand touches
    the object it has to move; it never touches the table, a distractor or anything
    else; the moved object touches the object it is used on; the hand touches nothing at
    its first and last visible frame; an object only moves while the hand touches it, and
    then rigidly with it (same displacement) unless it turns; every object that is not
    held rests on the table or on another object; an object leaves the frames only when
    it is destroyed (cut) or enclosed by a cover; a cut object is replaced by two pieces
    in the frame it disappears;
  * on the bodies' parts (boxes, possibly rotated; separating-axis test): no two bodies
    interpenetrate by more than 1 mm in any frame (hidden objects included).
Box overlaps of more than 1 mm that are not penetrations (an object inside a hollow
cover or bowl, a blade in its kerf, rotated boxes) are counted and reported by reason.
"""
from __future__ import annotations

import os
import sys
from collections import Counter

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import generate  # noqa: E402

from esec_drake.perception.tracks_file import load_tracks  # noqa: E402

TOUCH_TOL = 1e-6        # boxes whose gap is at most this share a face
PENETRATION = 1e-3      # the brief's 1 mm
MUST_TOUCH = {"moved", "pushed", "shaken", "laid", "cover", "stirrer", "blade"}


def touching(a, b, tol=TOUCH_TOL):
    return bool(np.all(a[:3] <= b[3:] + tol) and np.all(b[:3] <= a[3:] + tol))


def box_overlap(a, b):
    """Smallest per-axis overlap of two AABBs (negative: gap)."""
    return float(np.min(np.minimum(a[3:], b[3:]) - np.maximum(a[:3], b[:3])))


def penetration(c1, R1, h1, c2, R2, h2):
    """Penetration depth of two boxes (<= 0: apart), separating axis theorem."""
    A, B = R1.T, R2.T      # rows = axes
    axes = list(A) + list(B)
    for a in A:
        for b in B:
            c = np.cross(a, b)
            n = np.linalg.norm(c)
            if n > 1e-6:
                axes.append(c / n)
    d = c2 - c1
    best = np.inf
    for L in axes:
        r1 = np.sum(h1 * np.abs(A @ L))
        r2 = np.sum(h2 * np.abs(B @ L))
        best = min(best, r1 + r2 - abs(d @ L))
        if best <= 0:
            return best
    return best


def size_same_or_none(B, k, i):
    s1 = B[k, i][3:] - B[k, i][:3]
    s0 = B[k - 1, i][3:] - B[k - 1, i][:3]
    return bool(np.max(np.abs(s1 - s0)) < 2e-5)


def is_aligned(R):
    A = np.abs(R)
    return bool(np.all((A < 1e-9) | (np.abs(A - 1) < 1e-9)))


def check_one(path, tk):
    errors, info = [], Counter()
    tr = load_tracks(path)
    names = list(tr.names)
    kinds = dict(zip(tr.names, tr.kinds))
    hand = names[tr.kinds.index("hand")]
    ground = names[tr.kinds.index("ground")]
    bodies = {b.name: b for b in [tk.hand] + tk.bodies}
    role = {n: bodies[n].role for n in names}
    if set(names) != set(bodies):
        errors.append(f"objects differ from the generator: {sorted(set(names) ^ set(bodies))}")
        return errors, info
    F = tr.frame_count
    if F != len(tk.frames):
        errors.append(f"{F} frames, generator has {len(tk.frames)}")
        return errors, info
    idx = {n: i for i, n in enumerate(names)}
    B = tr.boxes
    vis = tr.visible

    # the file is the generator's geometry
    for k, (rec, destroyed) in enumerate(tk.frames):
        for n in names:
            shown = n in rec and rec[n][0]
            if shown != bool(vis[k, idx[n]]):
                errors.append(f"frame {k}: visibility of {n} differs from the generator")
                return errors, info
            if shown and np.max(np.abs(rec[n][1] - B[k, idx[n]])) > 1.1e-5:
                errors.append(f"frame {k}: box of {n} differs from the generator")
                return errors, info

    # touching on the file's boxes
    def touch(k, a, b):
        ia, ib = idx[a], idx[b]
        return bool(vis[k, ia] and vis[k, ib] and touching(B[k, ia], B[k, ib]))

    must = [n for n in names if role[n] in MUST_TOUCH]
    for n in must:
        if not any(touch(k, hand, n) for k in range(F)):
            errors.append(f"the hand never touches {n} ({role[n]})")
    for n in names:
        if n == hand or n in must:
            continue
        ks = [k for k in range(F) if touch(k, hand, n)]
        if ks:
            errors.append(f"the hand touches {n} ({kinds[n]}, {role[n] or 'ground'}) "
                          f"in {len(ks)} frames, first {ks[0]}")
    for a, b in tk.tool_touch:
        if not any(touch(k, a.name, b.name) for k in range(F)):
            errors.append(f"{a.name} ({a.role}) never touches {b.name} ({b.role})")
    hv = np.flatnonzero(vis[:, idx[hand]])
    if hv.size == 0:
        errors.append("the hand is never visible")
        return errors, info
    for k in (hv[0], hv[-1]):
        hit = [n for n in names if n != hand and touch(k, hand, n)]
        if hit:
            errors.append(f"frame {k}: the hand touches {hit} at its first/last frame")

    # motion only while held, and rigidly
    for n in names:
        if n in (hand, ground):
            continue
        i = idx[n]
        for k in range(1, F):
            if not (vis[k, i] and vis[k - 1, i]):
                continue
            d = B[k, i] - B[k - 1, i]
            if np.max(np.abs(d)) < 1e-6:
                continue
            held = touch(k, hand, n) or touch(k - 1, hand, n)
            if not held:
                errors.append(f"frame {k}: {n} moves without the hand touching it")
                break
            info["moving frames"] += 1
            # rigid: the object's pose in the hand's frame does not change while held
            if touch(k, hand, n) and touch(k - 1, hand, n):
                rel = []
                for kk in (k - 1, k):
                    rec = tk.frames[kk][0]
                    ch, Rh = rec[hand][2][0], rec[hand][3][0]
                    co, Ro = rec[n][2][0], rec[n][3][0]
                    rel.append((Rh.T @ (co - ch), Rh.T @ Ro))
                if (np.max(np.abs(rel[0][0] - rel[1][0])) > 1e-7
                        or np.max(np.abs(rel[0][1] - rel[1][1])) > 1e-7):
                    errors.append(f"frame {k}: {n} does not move rigidly with the hand")
                    break
                if not np.allclose(tk.frames[k][0][n][3][0], tk.frames[k - 1][0][n][3][0]):
                    info["turning frames"] += 1
            elif not size_same_or_none(B, k, i):
                errors.append(f"frame {k}: {n} changes shape while moving")
                break

    # support: everything not held rests on the table or on another object
    for k in range(F):
        for n in names:
            if n in (hand, ground) or not vis[k, idx[n]]:
                continue
            if touch(k, hand, n):
                continue
            b = B[k, idx[n]]
            if abs(b[2]) < 1e-6:
                continue
            ok = False
            for m in names:
                if m in (n, hand) or not vis[k, idx[m]]:
                    continue
                c = B[k, idx[m]]
                if (abs(c[5] - b[2]) < 1e-6 and np.all(b[:2] < c[3:5]) and np.all(c[:2] < b[3:5])):
                    ok = True
                    break
            if not ok:
                errors.append(f"frame {k}: {n} floats (zmin {b[2]:.4f}) without support")
                break

    # leaving the frames: destroyed or enclosed; pieces appear where the cut one went
    for k in range(1, F):
        rec = tk.frames[k][0]
        destroyed = set(tr.names[i] for i in np.flatnonzero(tr.destroyed[k]))
        gone = [n for n in names if vis[k - 1, idx[n]] and not vis[k, idx[n]] and n != hand]
        new = [n for n in names if not vis[k - 1, idx[n]] and vis[k, idx[n]] and n != hand]
        for n in gone:
            if n in destroyed:
                born = [m for m in new if m not in tk.frames[k - 1][0]]
                if len(born) != 2:
                    errors.append(f"frame {k}: {n} destroyed but {len(born)} pieces appear")
                info["splits"] += 1
                continue
            if n not in rec:
                errors.append(f"frame {k}: {n} vanished")
                continue
            q = rec[n][1]      # where it really is
            encl = [m for m in names if m not in (n, hand, ground) and vis[k, idx[m]]
                    and np.all(B[k, idx[m]][:2] <= q[:2]) and np.all(q[3:5] <= B[k, idx[m]][3:5])
                    and B[k, idx[m]][2] <= q[2] + 0.02 and B[k, idx[m]][5] >= q[5]]
            if not encl:
                errors.append(f"frame {k}: {n} disappears but nothing covers it")
            info["hidden"] += 1
        for n in new:
            if n in tk.frames[k - 1][0] and not tk.frames[k - 1][0][n][0]:
                info["reappears"] += 1

    # physical penetration on the parts (hidden objects included)
    for k, (rec, _) in enumerate(tk.frames):
        present = list(rec)
        for a_i in range(len(present)):
            for b_i in range(a_i + 1, len(present)):
                a, b = present[a_i], present[b_i]
                ra, rb = rec[a], rec[b]
                if box_overlap(ra[1], rb[1]) <= PENETRATION:
                    continue
                worst = 0.0
                for pa in range(len(ra[2])):
                    for pb in range(len(rb[2])):
                        worst = max(worst, penetration(ra[2][pa], ra[3][pa], ra[4][pa],
                                                       rb[2][pb], rb[3][pb], rb[4][pb]))
                if worst > PENETRATION:
                    errors.append(f"frame {k}: {a} and {b} interpenetrate by "
                                  f"{worst * 1000:.1f} mm")
                    return errors, info
                # a box overlap that is not a penetration: say why
                if not (all(is_aligned(R) for R in ra[3]) and all(is_aligned(R) for R in rb[3])):
                    info["box overlap >1mm: rotated"] += 1
                elif role.get(a) in ("cover", "container") or role.get(b) in ("cover", "container"):
                    info["box overlap >1mm: inside a hollow object"] += 1
                elif role.get(a) == "blade" or role.get(b) == "blade":
                    info["box overlap >1mm: blade in its kerf"] += 1
                else:
                    errors.append(f"frame {k}: unexplained box overlap {a} / {b}")
                    return errors, info
    info["tot"] = round(tr.tot, 2)
    return errors, info


def main(argv):
    if len(argv) != 2:
        print("usage: check.py OUT_DIR", file=sys.stderr)
        return 2
    out = argv[1]
    expected = [f"{a}_{d}_{t}.json" for a, d, t in generate.recordings()]
    extra = sorted(set(f for f in os.listdir(out) if f.endswith(".json")) - set(expected))
    bad = 0
    totals = Counter()
    tots = {}
    for (a, d, t), name in zip(generate.recordings(), expected):
        path = os.path.join(out, name)
        if not os.path.exists(path):
            print(f"{name}: MISSING")
            bad += 1
            continue
        tk = generate.build(a, d, t)
        errors, info = check_one(path, tk)
        tots[name] = info.pop("tot", None)
        totals.update(info)
        if errors:
            bad += 1
            print(f"{name}: FAIL")
            for e in errors[:8]:
                print(f"    {e}")
        else:
            print(f"{name}: ok  tot {tots[name]:5.2f} s  " +
                  ", ".join(f"{k} {v}" for k, v in sorted(info.items())))
    if extra:
        print(f"unexpected files: {extra}")
    print()
    for k, v in sorted(totals.items()):
        print(f"  {k}: {v}")
    vals = [v for v in tots.values() if v is not None]
    if vals:
        print(f"  hand-visible duration (Tot): mean {np.mean(vals):.2f} s, "
              f"sd {np.std(vals):.2f}, min {min(vals):.2f}, max {max(vals):.2f}")
    print(f"{len(expected) - bad} of {len(expected)} recordings pass")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
