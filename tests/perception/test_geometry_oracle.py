"""GeometryOracle and shape_boxes: exact boxes of (rotated, multi-geometry) objects,
enclosure and field-of-view visibility. No rendering."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from pydrake.geometry import (
    Box,
    Capsule,
    Convex,
    Cylinder,
    Ellipsoid,
    HalfSpace,
    Mesh,
    SceneGraph,
    Sphere,
)
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.rendering import MultibodyPositionToGeometryPose
from pydrake.systems.sensors import CameraInfo

from esec_drake.perception.geometry_oracle import GeometryOracle
from esec_drake.perception.shape_boxes import world_aabb


def _box_geom(size):
    return "<geometry><box><size>{} {} {}</size></box></geometry>".format(*size)


def _model(name, plates):
    """SDF of a one-link model; plates: list of (size, xyz) boxes (collision + visual)."""
    parts = []
    for i, (size, xyz) in enumerate(plates):
        pose = "<pose>{} {} {} 0 0 0</pose>".format(*xyz)
        parts.append(f'<collision name="c{i}">{pose}{_box_geom(size)}</collision>'
                     f'<visual name="v{i}">{pose}{_box_geom(size)}</visual>')
    return (f'<?xml version="1.0"?><sdf version="1.7"><model name="{name}">'
            f'<link name="{name}">{"".join(parts)}</link></model></sdf>')


def _cover_plates(outer, t):
    """Open-bottom box with outer size ``outer`` and wall thickness t, origin at its centre."""
    sx, sy, sz = outer
    return [((sx, sy, t), (0, 0, sz / 2 - t / 2)),
            ((t, sy, sz - t), (sx / 2 - t / 2, 0, -t / 2)),
            ((t, sy, sz - t), (-sx / 2 + t / 2, 0, -t / 2)),
            ((sx - 2 * t, t, sz - t), (0, sy / 2 - t / 2, -t / 2)),
            ((sx - 2 * t, t, sz - t), (0, -sy / 2 + t / 2, -t / 2))]


TALL = (0.10, 0.04, 0.20)
COVER = (0.12, 0.12, 0.10)
BLOCK = (0.04, 0.04, 0.04)
NAMES = ("table", "tall", "cover", "block")
KINDS = ("ground", "object", "object", "object")


def _look_at(p_WC, target):
    """Drake camera pose (+z forward, +y down) at p_WC looking at target, world z up."""
    z = np.asarray(target, float) - p_WC
    z /= np.linalg.norm(z)
    x = np.cross(z, [0, 0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return RigidTransform(RotationMatrix(np.column_stack([x, y, z])), p_WC)


CAMERA = (CameraInfo(320, 240, np.deg2rad(50)), _look_at(np.array([0, -0.9, 0.45]), [0, 0, 0]))


class Scene:
    def __init__(self, camera=CAMERA, enclosure_tolerance=0.01):
        builder = DiagramBuilder()
        self.plant = MultibodyPlant(0.0)
        scene_graph = builder.AddSystem(SceneGraph())
        self.plant.RegisterAsSourceForSceneGraph(scene_graph)
        parser = Parser(self.plant)
        parser.AddModelsFromString(_model("table", [((0.8, 0.6, 0.04), (0, 0, 0))]), "sdf")
        parser.AddModelsFromString(_model("tall", [(TALL, (0, 0, 0))]), "sdf")
        parser.AddModelsFromString(_model("cover", _cover_plates(COVER, 0.01)), "sdf")
        parser.AddModelsFromString(_model("block", [(BLOCK, (0, 0, 0))]), "sdf")
        self.plant.WeldFrames(self.plant.world_frame(), self.plant.GetFrameByName("table"),
                              RigidTransform([0, 0, -0.02]))
        self.plant.Finalize()
        to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(self.plant))
        builder.Connect(to_pose.get_output_port(),
                        scene_graph.get_source_pose_port(self.plant.get_source_id()))
        self.oracle = builder.AddSystem(GeometryOracle(
            self.plant, scene_graph, NAMES, KINDS,
            {"table": "table", "tall": "tall", "cover": "cover", "block": "block::block"},
            camera=camera, enclosure_tolerance=enclosure_tolerance))
        builder.Connect(scene_graph.get_query_output_port(),
                        self.oracle.GetInputPort("query_object"))
        builder.ExportInput(to_pose.get_input_port(), "q")
        builder.ExportOutput(self.oracle.GetOutputPort("observations"), "observations")
        self.diagram = builder.Build()
        self.plant_context = self.plant.CreateDefaultContext()
        self.context = self.diagram.CreateDefaultContext()
        self.poses = {}

    def observe(self, t=0.0, **poses):
        defaults = {"tall": RigidTransform([-0.2, 0.1, 0.1]),
                    "cover": RigidTransform([0.15, 0.0, 0.3]),
                    "block": RigidTransform([0.15, 0.0, 0.02])}
        defaults.update(poses)
        self.poses = defaults
        for name, X in defaults.items():
            self.plant.SetFreeBodyPose(self.plant_context, self.plant.GetBodyByName(name), X)
        self.context.SetTime(t)
        self.diagram.get_input_port(0).FixValue(self.context,
                                                self.plant.GetPositions(self.plant_context))
        return self.diagram.get_output_port(0).Eval(self.context)


def _corners_aabb(size, X):
    corners = np.array(list(itertools.product(*[(-s / 2, s / 2) for s in size])))
    p = corners @ X.rotation().matrix().T + X.translation()
    return np.concatenate([p.min(0), p.max(0)])


@pytest.fixture(scope="module")
def scene():
    return Scene()


def test_rotated_box_is_exact_aabb(scene):
    X = RigidTransform(RollPitchYaw(0.3, -0.7, 1.1), [-0.2, 0.1, 0.15])
    obs = scene.observe(tall=X)
    assert obs.names == NAMES and obs.kinds == KINDS and obs.clouds is None
    np.testing.assert_allclose(obs.boxes[NAMES.index("tall")], _corners_aabb(TALL, X),
                               atol=1e-12)
    np.testing.assert_allclose(obs.boxes[0], [-0.4, -0.3, -0.04, 0.4, 0.3, 0.0], atol=1e-12)
    assert obs.visible.all() and not obs.destroyed.any()


def test_multi_geometry_body_is_union_of_its_plates(scene):
    X = RigidTransform(RollPitchYaw(0, 0, 0.4), [0.15, 0.0, 0.3])
    obs = scene.observe(cover=X)
    np.testing.assert_allclose(obs.boxes[NAMES.index("cover")], _corners_aabb(COVER, X),
                               atol=1e-12)


def test_enclosed_block_is_hidden(scene):
    block = NAMES.index("block")
    obs = scene.observe(cover=RigidTransform([0.15, 0.0, 0.3]))
    assert obs.visible[block]
    np.testing.assert_allclose(obs.boxes[block], [0.13, -0.02, 0.0, 0.17, 0.02, 0.04],
                               atol=1e-12)
    # Lowered until it rests on the table: the block is inside the cover.
    obs = scene.observe(cover=RigidTransform([0.15, 0.0, COVER[2] / 2]))
    assert not obs.visible[block] and np.isnan(obs.boxes[block]).all()
    assert obs.visible[NAMES.index("cover")] and obs.visible[0]  # ground stays visible


def test_enclosure_tolerance():
    # The block pokes 5 mm out of the cover's side: hidden with 1 cm tolerance, not 1 mm.
    cover = RigidTransform([0.15, 0.0, COVER[2] / 2])
    block = RigidTransform([0.15 + COVER[0] / 2 - BLOCK[0] / 2 + 0.005, 0.0, 0.02])
    i = NAMES.index("block")
    assert not Scene(enclosure_tolerance=0.01).observe(cover=cover, block=block).visible[i]
    assert Scene(enclosure_tolerance=0.001).observe(cover=cover, block=block).visible[i]


def test_smaller_inside_larger_is_hidden_not_the_reverse(scene):
    X = RigidTransform([0.15, 0.0, 0.02])
    obs = scene.observe(block=X, tall=X, cover=RigidTransform([0.15, 0.2, 0.3]))
    assert not obs.visible[NAMES.index("block")] and obs.visible[NAMES.index("tall")]


def test_equal_boxes_do_not_hide_each_other(scene):
    boxes = np.array([[-1, -1, -1, 1, 1, 0], [0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1.005],
                      [0.2, 0.2, 0.2, 0.3, 0.3, 0.3]], dtype=float)
    # Ground (row 0) encloses everything but hides nothing; rows 1, 2 are the same box
    # within the tolerance; row 3 is inside both.
    np.testing.assert_array_equal(scene.oracle._CalcEnclosed(boxes),
                                  [False, False, False, True])


def test_out_of_frustum_and_behind_camera_are_hidden(scene):
    tall = NAMES.index("tall")
    assert not scene.observe(tall=RigidTransform([3.0, 0.0, 0.1])).visible[tall]
    assert not scene.observe(tall=RigidTransform([0.0, -1.5, 0.45])).visible[tall]
    assert scene.observe(tall=RigidTransform([0.0, 0.0, 0.1])).visible[tall]


def test_ground_always_visible_and_no_camera_means_no_frustum():
    away = (CAMERA[0], _look_at(np.array([0, -0.9, 0.45]), [0, -2.0, 0.45]))
    obs = Scene(camera=away).observe(tall=RigidTransform([0.0, 0.0, 0.1]))
    assert obs.visible[0] and not obs.visible[1:].any()
    obs = Scene(camera=None).observe(tall=RigidTransform([3.0, 0.0, 0.1]))
    assert obs.visible.all()


def test_time_and_frame(scene):
    obs = scene.observe(t=1.0)
    assert obs.t == 1.0 and obs.frame == 30


def test_bad_body_name_raises(scene):
    sg = SceneGraph()
    plant = MultibodyPlant(0.0)
    plant.RegisterAsSourceForSceneGraph(sg)
    Parser(plant).AddModelsFromString(_model("block", [(BLOCK, (0, 0, 0))]), "sdf")
    plant.Finalize()
    with pytest.raises(ValueError, match="no model instance or body named"):
        GeometryOracle(plant, sg, ("b",), ("object",), {"b": "nope"})


# --- shape_boxes --------------------------------------------------------------------------

def _sphere_dirs(k=4000, seed=0):
    d = np.random.default_rng(seed).standard_normal((k, 3))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _sampled_aabb(points_G, X):
    p = points_G @ X.rotation().matrix().T + X.translation()
    return np.concatenate([p.min(0), p.max(0)])


X_ROT = RigidTransform(RollPitchYaw(0.5, 0.9, -0.4), [0.1, -0.2, 0.3])


def _check_tight(box, sampled, tol):
    assert (box[:3] <= sampled[:3] + 1e-12).all() and (box[3:] >= sampled[3:] - 1e-12).all()
    np.testing.assert_allclose(box, sampled, atol=tol)


def test_world_aabb_sphere_and_ellipsoid():
    box = world_aabb(Sphere(0.1), X_ROT)
    np.testing.assert_allclose(box, np.r_[X_ROT.translation() - 0.1,
                                          X_ROT.translation() + 0.1])
    s = np.array([0.1, 0.05, 0.2])
    pts = _sphere_dirs(200000) * s
    _check_tight(world_aabb(Ellipsoid(*s), X_ROT), _sampled_aabb(pts, X_ROT), 1e-3)


def test_world_aabb_cylinder_and_capsule():
    r, L = 0.05, 0.3
    phi = np.linspace(0, 2 * np.pi, 20001)
    rim = np.c_[r * np.cos(phi), r * np.sin(phi), np.zeros_like(phi)]
    cyl = np.r_[rim + [0, 0, L / 2], rim - [0, 0, L / 2]]
    _check_tight(world_aabb(Cylinder(r, L), X_ROT), _sampled_aabb(cyl, X_ROT), 1e-6)
    ball = _sphere_dirs(200000) * r
    cap = np.r_[ball + [0, 0, L / 2], ball - [0, 0, L / 2]]
    _check_tight(world_aabb(Capsule(r, L), X_ROT), _sampled_aabb(cap, X_ROT), 1e-4)
    # Upright cylinder: exact radius and half-length.
    np.testing.assert_allclose(world_aabb(Cylinder(r, L), RigidTransform()),
                               [-r, -r, -L / 2, r, r, L / 2])


def test_world_aabb_box_accepts_matrix_pose():
    size = (0.1, 0.2, 0.3)
    np.testing.assert_allclose(world_aabb(Box(*size), X_ROT.GetAsMatrix4()),
                               _corners_aabb(size, X_ROT), atol=1e-12)


def test_world_aabb_mesh_uses_hull(tmp_path):
    obj = tmp_path / "cube.obj"
    obj.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in
                           itertools.product((-1, 1), repeat=3))
                   + "f 1 2 4 3\nf 5 6 8 7\nf 1 2 6 5\nf 3 4 8 7\nf 1 3 7 5\nf 2 4 8 6\n")
    for shape_type in (Mesh, Convex):
        box = world_aabb(shape_type(str(obj), scale=0.05), X_ROT)
        np.testing.assert_allclose(box, _corners_aabb((0.1, 0.1, 0.1), X_ROT), atol=1e-12)


def test_world_aabb_unsupported_shape():
    with pytest.raises(ValueError, match="unsupported shape HalfSpace"):
        world_aabb(HalfSpace(), RigidTransform())
