"""Writes prism16.obj, the camera's shape of every cylinder the arms and hands show it.

    python models/robot_cell/make_prism.py

A CPU renderer (Mesa's llvmpipe, this machine's EGL) pays per triangle: VTK draws a
cylinder with about 200, and the robots' 48 cylinders over the table doubled the time of
a camera frame (4 ms against 2 ms per image, docs/performance.md). This prism has 16
sides (60 triangles). Its axis is z, its height 1, centred like Drake's Cylinder; scaled
by (r, r, length) in the SDF it stands for a cylinder of radius r: its polygon has the
circle's area (its corners 1.3 % of r outside the circle, its edges' middles 0.7 %
inside: under 1 mm for the arm's 7 cm links, a third of a pixel at the table).
tests/robot/test_robot_models.py checks that the committed file is what this script
writes.
"""
from __future__ import annotations

import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
PRISM_OBJ = os.path.join(HERE, "prism16.obj")
SIDES = 16


def prism_obj(sides: int = SIDES) -> str:
    """The OBJ text: corners, one normal per face, outward counter-clockwise triangles."""
    # the polygon of the unit circle's area: (sides / 2) sin(2 pi / sides) R^2 = pi
    radius = math.sqrt(2 * math.pi / (sides * math.sin(2 * math.pi / sides)))
    lines = [f"# {sides}-sided prism, the area of the unit circle, height 1 "
             "(models/robot_cell/make_prism.py)"]
    for z in (-0.5, 0.5):
        for k in range(sides):
            a = 2 * math.pi * k / sides
            lines.append(f"v {radius * math.cos(a):.6f} {radius * math.sin(a):.6f} {z:.1f}")
    for k in range(sides):
        a = 2 * math.pi * (k + 0.5) / sides
        lines.append(f"vn {math.cos(a):.6f} {math.sin(a):.6f} 0.0")
    lines += ["vn 0.0 0.0 -1.0", "vn 0.0 0.0 1.0"]
    bottom, top = sides + 1, sides + 2      # the caps' normals
    for k in range(sides):                  # (OBJ counts from 1)
        a, b = k + 1, (k + 1) % sides + 1
        lines.append(f"f {a}//{k + 1} {b}//{k + 1} {b + sides}//{k + 1}")
        lines.append(f"f {a}//{k + 1} {b + sides}//{k + 1} {a + sides}//{k + 1}")
    for k in range(1, sides - 1):           # the caps as fans around the first corner
        lines.append(f"f 1//{bottom} {k + 2}//{bottom} {k + 1}//{bottom}")
        lines.append(f"f {sides + 1}//{top} {sides + k + 1}//{top} {sides + k + 2}//{top}")
    return "\n".join(lines) + "\n"


def main() -> int:
    with open(PRISM_OBJ, "w") as f:
        f.write(prism_obj())
    print(f"wrote {PRISM_OBJ}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
