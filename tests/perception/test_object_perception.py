"""ObjectPerception in a Diagram: RgbdSensor (EGL) -> ObjectPerception, beside the
GeometryOracle that is its ground truth."""
from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.rendering import MultibodyPositionToGeometryPose
from pydrake.systems.sensors import CameraInfo, ImageDepth32F, ImageLabel16I, RgbdSensor

from esec_drake.perception.depth_segmentation import DepthNoise
from esec_drake.perception.geometry_oracle import GeometryOracle
from esec_drake.perception.object_perception import ObjectPerception
from esec_drake.perception.observations import ObjectObservations

NAMES = ("table", "cube", "tall", "hidden")
KINDS = ("ground", "object", "object", "object")
SIZES = {"table": (0.8, 0.6, 0.04), "cube": (0.05,) * 3, "tall": (0.15, 0.05, 0.2),
         "hidden": (0.04,) * 3}
# The cube rests on the table in view; "hidden" stands behind the tall box.
POSES = {"cube": [0.1, 0.0, 0.025], "tall": [-0.15, 0.0, 0.1], "hidden": [-0.15, 0.1, 0.02]}


def _model(name, size):
    g = "<geometry><box><size>{} {} {}</size></box></geometry>".format(*size)
    return (f'<?xml version="1.0"?><sdf version="1.7"><model name="{name}"><link name="{name}">'
            f'<collision name="c">{g}</collision><visual name="v">{g}</visual>'
            f'</link></model></sdf>')


def _look_at(p_WC, target):
    z = np.asarray(target, float) - p_WC
    z /= np.linalg.norm(z)
    x = np.cross(z, [0, 0, 1.0])
    x /= np.linalg.norm(x)
    return RigidTransform(RotationMatrix(np.column_stack([x, np.cross(z, x), z])), p_WC)


class Loop:
    """Plant (geometry only) + SceneGraph + RgbdSensor -> ObjectPerception, and an oracle."""

    def __init__(self, noise=None, min_points=12):
        builder = DiagramBuilder()
        self.plant = MultibodyPlant(0.0)
        scene_graph = builder.AddSystem(SceneGraph())
        self.plant.RegisterAsSourceForSceneGraph(scene_graph)
        parser = Parser(self.plant)
        for name in NAMES:
            parser.AddModelsFromString(_model(name, SIZES[name]), "sdf")
        self.plant.WeldFrames(self.plant.world_frame(), self.plant.GetFrameByName("table"),
                              RigidTransform([0, 0, -0.02]))
        self.plant.Finalize()
        to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(self.plant))
        builder.Connect(to_pose.get_output_port(),
                        scene_graph.get_source_pose_port(self.plant.get_source_id()))
        scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams(backend="EGL")))
        info = CameraInfo(320, 240, np.deg2rad(50))
        core = RenderCameraCore("vtk", info, ClippingRange(0.05, 5.0), RigidTransform())
        X_WC = _look_at(np.array([0.0, -0.9, 0.45]), [0, 0, 0])
        sensor = builder.AddSystem(RgbdSensor(
            scene_graph.world_frame_id(), X_WC, ColorRenderCamera(core, False),
            DepthRenderCamera(core, DepthRange(0.05, 5.0))))
        builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
        label_to_row = {int(self.plant.GetBodyByName(n).index()): i for i, n in enumerate(NAMES)}
        self.perception = builder.AddSystem(ObjectPerception(
            NAMES, KINDS, label_to_row, info, X_WC, min_points=min_points, noise=noise))
        builder.Connect(sensor.depth_image_32F_output_port(),
                        self.perception.GetInputPort("depth_image"))
        builder.Connect(sensor.label_image_output_port(),
                        self.perception.GetInputPort("label_image"))
        oracle = builder.AddSystem(GeometryOracle(
            self.plant, scene_graph, NAMES, KINDS, {n: n for n in NAMES}, camera=(info, X_WC)))
        builder.Connect(scene_graph.get_query_output_port(),
                        oracle.GetInputPort("query_object"))
        builder.ExportInput(to_pose.get_input_port(), "q")
        builder.ExportOutput(self.perception.GetOutputPort("observations"), "camera")
        builder.ExportOutput(oracle.GetOutputPort("observations"), "oracle")
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        self.plant_context = self.plant.CreateDefaultContext()
        self.set_poses(POSES)

    def set_poses(self, poses):
        for name, p in poses.items():
            self.plant.SetFreeBodyPose(self.plant_context, self.plant.GetBodyByName(name),
                                       RigidTransform(p))
        self.diagram.GetInputPort("q").FixValue(self.context,
                                                self.plant.GetPositions(self.plant_context))

    def observe(self, t=0.0, which="camera") -> ObjectObservations:
        self.context.SetTime(t)
        return self.diagram.GetOutputPort(which).Eval(self.context)


@pytest.fixture(scope="module")
def loop():
    return Loop()


def test_ports_and_empty_default():
    system = ObjectPerception(("g", "a"), ("ground", "object"), {1: 1},
                              CameraInfo(32, 24, 0.8), RigidTransform())
    assert [system.get_input_port(i).get_name() for i in range(system.num_input_ports())] == [
        "depth_image", "label_image", "destroyed"]
    assert system.get_output_port(0).get_name() == "observations"
    context = system.CreateDefaultContext()
    depth, label = ImageDepth32F(32, 24), ImageLabel16I(32, 24)
    depth.mutable_data[:] = np.inf
    system.GetInputPort("depth_image").FixValue(context, depth)
    system.GetInputPort("label_image").FixValue(context, label)
    context.SetTime(0.5)
    obs = system.GetOutputPort("observations").Eval(context)
    assert obs.t == 0.5 and obs.frame == 15 and not obs.visible.any()
    assert np.isnan(obs.boxes).all() and not obs.destroyed.any()
    system.GetInputPort("destroyed").FixValue(context, [0.0, 1.0])   # the scene split "a"
    assert list(system.GetOutputPort("observations").Eval(context).destroyed) == [False, True]
    with pytest.raises(ValueError, match="kinds"):
        ObjectPerception(("a",), ("thing",), {}, CameraInfo(32, 24, 0.8), RigidTransform())


def test_wrong_image_size_raises():
    system = ObjectPerception(("g",), ("ground",), {1: 0}, CameraInfo(32, 24, 0.8),
                              RigidTransform())
    context = system.CreateDefaultContext()
    system.GetInputPort("depth_image").FixValue(context, ImageDepth32F(16, 12))
    system.GetInputPort("label_image").FixValue(context, ImageLabel16I(16, 12))
    with pytest.raises(ValueError, match="16x12"):
        system.GetOutputPort("observations").Eval(context)


@pytest.mark.camera
def test_camera_boxes_match_oracle_on_visible_faces(loop):
    obs = loop.observe(t=1.0)
    truth = loop.observe(t=1.0, which="oracle")
    assert obs.names == NAMES and obs.kinds == KINDS and obs.t == 1.0 and obs.frame == 30
    np.testing.assert_array_equal(obs.visible, [True, True, True, False])
    np.testing.assert_array_equal(truth.visible, [True, True, True, True])
    cube = NAMES.index("cube")
    box, true = obs.boxes[cube], truth.boxes[cube]
    np.testing.assert_allclose(true, [0.075, -0.025, 0.0, 0.125, 0.025, 0.05], atol=1e-12)
    assert (box[:3] >= true[:3] - 2e-4).all() and (box[3:] <= true[3:] + 2e-4).all()
    for i, tol in (("xmin", 5e-3), ("xmax", 5e-3), ("ymin", 1e-3), ("zmax", 1e-3)):
        k = ("xmin", "ymin", "zmin", "xmax", "ymax", "zmax").index(i)
        assert abs(box[k] - true[k]) < tol, (i, box[k], true[k])
    assert np.isnan(obs.boxes[NAMES.index("hidden")]).all()
    assert obs.clouds is not None and len(obs.clouds[cube]) > 200
    assert len(obs.clouds[NAMES.index("hidden")]) == 0
    # The hidden cube comes into view when the tall box moves away.
    loop.set_poses({"tall": [-0.3, 0.2, 0.1]})
    try:
        assert loop.observe(t=1.0).visible[NAMES.index("hidden")]
    finally:
        loop.set_poses(POSES)


@pytest.mark.camera
def test_noise_is_deterministic_per_frame():
    noisy = Loop(noise=DepthNoise(sigma=0.002, dropout=0.2, seed=7))
    a, b = noisy.observe(t=0.1), noisy.observe(t=0.1)
    assert a.frame == b.frame == 3
    np.testing.assert_array_equal(a.boxes, b.boxes)
    c = noisy.observe(t=0.2)
    assert not np.array_equal(a.boxes[1], c.boxes[1])
    again = Loop(noise=DepthNoise(sigma=0.002, dropout=0.2, seed=7)).observe(t=0.1)
    np.testing.assert_array_equal(a.boxes, again.boxes)
    clean = Loop().observe(t=0.1)
    cube = NAMES.index("cube")
    assert np.abs(a.boxes[cube] - clean.boxes[cube]).max() < 0.012
    assert 0.7 * len(clean.clouds[cube]) < len(a.clouds[cube]) < 0.9 * len(clean.clouds[cube])


@pytest.mark.camera
def test_min_points_hides_small_objects():
    obs = Loop(min_points=100000).observe()
    assert not obs.visible.any()
