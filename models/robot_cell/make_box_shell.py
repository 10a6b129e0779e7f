"""Writes box_shell.obj, the visual mesh of box.sdf: its five collision plates in one mesh.

    python models/robot_cell/make_box_shell.py

A camera pays for every rendered geometry in every frame; the box drawn as one mesh
instead of five plates renders 16 geometries fewer for the cell's four boxes. The
plates are read from box.sdf's collision elements (unit_box.obj scaled and posed), so
the shell is exactly what the box collides with; tests/robot/test_robot_models.py checks that
the committed file is what this script writes.
"""
from __future__ import annotations

import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
BOX_SDF = os.path.join(HERE, "box.sdf")
SHELL_OBJ = os.path.join(HERE, "box_shell.obj")

# a unit cube's corners and its faces (outward, counter-clockwise) with their normals
_CORNERS = np.array([[x, y, z] for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
_FACES = (((0, 1, 3, 2), (-1, 0, 0)), ((4, 6, 7, 5), (1, 0, 0)),
          ((0, 4, 5, 1), (0, -1, 0)), ((2, 3, 7, 6), (0, 1, 0)),
          ((0, 2, 6, 4), (0, 0, -1)), ((1, 5, 7, 3), (0, 0, 1)))


def collision_plates(sdf: str = BOX_SDF) -> list[tuple[np.ndarray, np.ndarray]]:
    """(X_BP as a 4x4, size xyz) of every collision plate of the box's link, in name order."""
    from pydrake.geometry import SceneGraph
    from pydrake.multibody.parsing import Parser
    from pydrake.multibody.plant import MultibodyPlant

    plant = MultibodyPlant(0.0)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    parser = Parser(plant)
    parser.package_map().Add("esec_models", os.path.dirname(HERE))
    parser.AddModels(sdf)
    plant.Finalize()
    inspector = scene_graph.model_inspector()
    plates = []
    for gid in plant.GetCollisionGeometriesForBody(plant.GetBodyByName("box")):
        shape = inspector.GetShape(gid)
        plates.append((inspector.GetName(gid), inspector.GetPoseInFrame(gid).GetAsMatrix4(),
                       np.asarray(shape.scale3(), dtype=float)))
    return [(X, size) for _, X, size in sorted(plates, key=lambda p: p[0])]


def shell_obj(plates) -> str:
    """The OBJ text of the cuboids ``plates`` (flat-shaded, 12 triangles each)."""
    lines = ["# The visual shell of box.sdf: its five collision plates as one mesh, box frame,",
             "# metres. Written by make_box_shell.py from box.sdf; do not edit by hand."]
    for _, normal in _FACES:
        lines.append("vn %d %d %d" % normal)
    for k, (X, size) in enumerate(plates):
        corners = (_CORNERS * size) @ X[:3, :3].T + X[:3, 3]
        lines += ["v %.6f %.6f %.6f" % tuple(c) for c in corners]
        base = 8 * k + 1
        for f, (quad, _) in enumerate(_FACES):
            a, b, c, d = (base + i for i in quad)
            n = f + 1
            lines.append(f"f {a}//{n} {b}//{n} {c}//{n}")
            lines.append(f"f {a}//{n} {c}//{n} {d}//{n}")
    return "\n".join(lines) + "\n"


def main() -> int:
    with open(SHELL_OBJ, "w") as f:
        f.write(shell_obj(collision_plates()))
    print(f"wrote {SHELL_OBJ}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
