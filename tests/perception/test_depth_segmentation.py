"""DepthSegmenter: back-projection, grouping, visibility and seeded noise, on synthetic
images and on images rendered by Drake's EGL camera."""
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
    RenderLabel,
    SceneGraph,
)
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.rendering import MultibodyPositionToGeometryPose
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from esec_drake.perception.depth_segmentation import (
    VTK_PIXEL_OFFSET,
    DepthNoise,
    DepthSegmenter,
)

# --- synthetic images ---------------------------------------------------------------------


def segment_depth(depth, label, K, X_WC, label_to_row, n_objects, min_points=12, noise=None,
                  frame=0, return_clouds=True, pixel_offset=VTK_PIXEL_OFFSET):
    """One frame through a DepthSegmenter made for it (as ObjectPerception makes one)."""
    segmenter = DepthSegmenter(K, np.asarray(depth).shape[:2], X_WC, label_to_row, n_objects,
                               min_points, noise, pixel_offset)
    return segmenter(depth, label, frame, return_clouds)


H, W = 60, 80
K = np.array([[100.0, 0, (W - 1) / 2], [0, 100.0, (H - 1) / 2], [0, 0, 1]])
EMPTY = int(RenderLabel.kEmpty)


def _images(depth_value=2.0):
    depth = np.full((H, W), np.inf, np.float32)
    label = np.full((H, W), EMPTY, np.int16)
    depth[10:20, 30:50] = depth_value
    label[10:20, 30:50] = 7           # object row 0
    depth[40:42, 5:7] = 1.0
    label[40:42, 5:7] = 8             # 4 pixels, row 1
    depth[30:50, 60:70] = 3.0
    label[30:50, 60:70] = 9           # row 2
    label[30:35, 60:70] = 10          # also row 2 (object of two bodies)
    return depth, label


L2R = {7: 0, 8: 1, 9: 2, 10: 2}


def _expected_plane_box(rows, cols, z, X=np.eye(4), offset=VTK_PIXEL_OFFSET):
    vv, uu = np.meshgrid(np.arange(*rows) + offset, np.arange(*cols) + offset, indexing="ij")
    p_C = np.stack([(uu - K[0, 2]) / K[0, 0] * z, (vv - K[1, 2]) / K[1, 1] * z,
                    np.full(uu.shape, z)], -1).reshape(-1, 3)
    p_W = p_C @ X[:3, :3].T + X[:3, 3]
    return np.r_[p_W.min(0), p_W.max(0)], p_W


def test_back_projection_and_grouping():
    depth, label = _images()
    boxes, visible, clouds = segment_depth(depth, label, K, np.eye(4), L2R, 4, min_points=5)
    np.testing.assert_array_equal(visible, [True, False, True, False])
    expected, points = _expected_plane_box((10, 20), (30, 50), 2.0)
    np.testing.assert_allclose(boxes[0], expected, atol=1e-12)
    np.testing.assert_allclose(boxes[2], _expected_plane_box((30, 50), (60, 70), 3.0)[0],
                               atol=1e-12)
    assert np.isnan(boxes[1]).all() and np.isnan(boxes[3]).all()
    assert [len(c) for c in clouds] == [200, 0, 200, 0]
    np.testing.assert_allclose(np.sort(clouds[0], axis=0), np.sort(points, axis=0),
                               atol=1e-12)
    assert not clouds[0].flags.writeable


def test_camera_pose_is_applied():
    depth, label = _images()
    X = RigidTransform(RollPitchYaw(0.2, -0.5, 1.0), [0.3, -1.0, 0.5]).GetAsMatrix4()
    boxes, _, _ = segment_depth(depth, label, K, X, L2R, 3)
    np.testing.assert_allclose(boxes[0], _expected_plane_box((10, 20), (30, 50), 2.0, X)[0],
                               atol=1e-12)
    boxes_rt, _, _ = segment_depth(depth, label, K, RigidTransform(X), L2R, 3)
    np.testing.assert_array_equal(boxes, boxes_rt)


def test_pixel_offset_zero_is_the_opencv_convention():
    depth, label = _images()
    boxes, _, _ = segment_depth(depth, label, K, np.eye(4), L2R, 3, pixel_offset=0.0)
    np.testing.assert_allclose(
        boxes[0], _expected_plane_box((10, 20), (30, 50), 2.0, offset=0.0)[0], atol=1e-12)
    # Pixel (row 10, column 30) .. (19, 49): the box spans pixel centres 30..49 at z = 2.
    np.testing.assert_allclose(boxes[0, [0, 3]], (np.array([30, 49]) - K[0, 2]) / 100 * 2)


def test_min_points_and_ignored_pixels():
    depth, label = _images()
    # Row 1 has 4 pixels: visible only with min_points <= 4.
    assert segment_depth(depth, label, K, np.eye(4), L2R, 3, min_points=4)[1][1]
    assert not segment_depth(depth, label, K, np.eye(4), L2R, 3, min_points=5)[1][1]
    # No-return pixels (inf, 0, NaN) and unlisted labels contribute nothing.
    depth[10, 30], depth[10, 31], depth[10, 32] = np.inf, 0.0, np.nan
    label[11, 30] = 99
    _, _, clouds = segment_depth(depth, label, K, np.eye(4), L2R, 3)
    assert len(clouds[0]) == 200 - 4
    assert np.isfinite(clouds[0]).all()


def test_hidden_rows_between_visible_ones_do_not_leak():
    """A row with too few points, sorted between two visible rows, must not widen them."""
    depth, label = _images()
    l2r = {7: 0, 8: 1, 9: 2, 10: 2}
    boxes, visible, _ = segment_depth(depth, label, K, np.eye(4), l2r, 3, min_points=10)
    assert visible.tolist() == [True, False, True]
    np.testing.assert_allclose(boxes[0], _expected_plane_box((10, 20), (30, 50), 2.0)[0])
    np.testing.assert_allclose(boxes[2], _expected_plane_box((30, 50), (60, 70), 3.0)[0])


def test_label_dtypes_and_channel_axis():
    depth, label = _images()
    ref = segment_depth(depth, label, K, np.eye(4), L2R, 3)[0]
    for lab in (label.astype(np.int32), label.astype(np.uint16), label[:, :, None]):
        np.testing.assert_array_equal(
            segment_depth(depth[:, :, None], lab, K, np.eye(4), L2R, 3)[0], ref)


def test_return_clouds_false_and_errors():
    depth, label = _images()
    boxes, visible, clouds = segment_depth(depth, label, K, np.eye(4), L2R, 3,
                                           return_clouds=False)
    assert clouds is None and visible[0]
    with pytest.raises(ValueError, match="row 5"):
        segment_depth(depth, label, K, np.eye(4), {7: 5}, 3)
    seg = DepthSegmenter(K, (H, W), np.eye(4), L2R, 3)
    with pytest.raises(ValueError, match="must both be"):
        seg(depth[:10], label[:10])
    with pytest.raises(ValueError):
        DepthNoise(sigma=-1)
    with pytest.raises(ValueError):
        DepthNoise(dropout=1.5)


def test_noise_is_seeded_per_frame():
    depth, label = _images()
    noise = DepthNoise(sigma=0.01, seed=3)

    def run(noise, frame):
        return segment_depth(depth, label, K, np.eye(4), L2R, 3, noise=noise, frame=frame)

    a, b = run(noise, 5), run(noise, 5)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[2][0], b[2][0])
    assert not np.array_equal(a[0], run(noise, 6)[0])
    assert not np.array_equal(a[0], run(DepthNoise(sigma=0.01, seed=4), 5)[0])
    z = a[2][0][:, 2]
    assert abs(z.mean() - 2.0) < 0.003 and 0.008 < z.std() < 0.012
    dropped = run(DepthNoise(dropout=0.5, seed=1), 0)[2][2]
    assert 0.35 * 200 < len(dropped) < 0.65 * 200
    assert len(run(DepthNoise(dropout=1.0), 0)[2][0]) == 0


# --- rendered images ----------------------------------------------------------------------

CUBE = 0.05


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


class RenderedScene:
    """Table (welded, top at z = 0), a resting cube, a tall box and a cube hidden behind it,
    seen by a 320x240 camera from the -y side and above."""

    POSES = {"cube": [0.1, 0.0, CUBE / 2], "tall": [-0.15, 0.0, 0.1],
             "hidden": [-0.15, 0.1, 0.02]}
    SIZES = {"cube": (CUBE,) * 3, "tall": (0.15, 0.05, 0.2), "hidden": (0.04,) * 3}

    def __init__(self):
        builder = DiagramBuilder()
        self.plant = MultibodyPlant(0.0)
        scene_graph = builder.AddSystem(SceneGraph())
        self.plant.RegisterAsSourceForSceneGraph(scene_graph)
        parser = Parser(self.plant)
        parser.AddModelsFromString(_model("table", (0.8, 0.6, 0.04)), "sdf")
        for name, size in self.SIZES.items():
            parser.AddModelsFromString(_model(name, size), "sdf")
        self.plant.WeldFrames(self.plant.world_frame(), self.plant.GetFrameByName("table"),
                              RigidTransform([0, 0, -0.02]))
        self.plant.Finalize()
        to_pose = builder.AddSystem(MultibodyPositionToGeometryPose(self.plant))
        builder.Connect(to_pose.get_output_port(),
                        scene_graph.get_source_pose_port(self.plant.get_source_id()))
        scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams(backend="EGL")))
        self.info = CameraInfo(320, 240, np.deg2rad(50))
        core = RenderCameraCore("vtk", self.info, ClippingRange(0.05, 5.0), RigidTransform())
        self.X_WC = _look_at(np.array([0.0, -0.9, 0.45]), [0, 0, 0])
        sensor = builder.AddSystem(RgbdSensor(
            scene_graph.world_frame_id(), self.X_WC, ColorRenderCamera(core, False),
            DepthRenderCamera(core, DepthRange(0.05, 5.0))))
        builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
        builder.ExportInput(to_pose.get_input_port(), "q")
        builder.ExportOutput(sensor.depth_image_32F_output_port(), "depth")
        builder.ExportOutput(sensor.label_image_output_port(), "label")
        self.diagram = builder.Build()
        self.context = self.diagram.CreateDefaultContext()
        plant_context = self.plant.CreateDefaultContext()
        for name, p in self.POSES.items():
            self.plant.SetFreeBodyPose(plant_context, self.plant.GetBodyByName(name),
                                       RigidTransform(p))
        self.diagram.get_input_port(0).FixValue(self.context,
                                                self.plant.GetPositions(plant_context))
        self.names = ("table", "cube", "tall", "hidden")
        self.label_to_row = {int(self.plant.GetBodyByName(n).index()): i
                             for i, n in enumerate(self.names)}

    def images(self):
        depth = self.diagram.GetOutputPort("depth").Eval(self.context).data[:, :, 0].copy()
        label = self.diagram.GetOutputPort("label").Eval(self.context).data[:, :, 0].copy()
        return depth, label

    def true_box(self, name):
        p, s = np.array(self.POSES[name]), np.array(self.SIZES[name]) / 2
        return np.r_[p - s, p + s]


@pytest.fixture(scope="module")
def rendered():
    scene = RenderedScene()
    return scene, scene.images()


def _segment(scene, depth, label, **kw):
    return segment_depth(depth, label, scene.info.intrinsic_matrix(), scene.X_WC,
                         scene.label_to_row, len(scene.names), **kw)


@pytest.mark.camera
def test_rendered_cube_box_matches_its_visible_faces(rendered):
    scene, (depth, label) = rendered
    boxes, visible, clouds = _segment(scene, depth, label)
    np.testing.assert_array_equal(visible, [True, True, True, False])
    box, true = boxes[1], scene.true_box("cube")
    # Every point lies on the cube's surface ...
    assert (box[:3] >= true[:3] - 2e-4).all() and (box[3:] <= true[3:] + 2e-4).all()
    # ... and the faces the camera sees (front -y, top, the x silhouette) are measured.
    for i, tol in ((0, 5e-3), (3, 5e-3), (1, 1e-3), (5, 1e-3), (2, 5e-3)):
        assert abs(box[i] - true[i]) < tol, (i, box[i], true[i])
    # The table top (z = 0) back-projects flat only with the renderer's pixel offset.
    table = clouds[0][clouds[0][:, 1] > -0.29]
    table = table[table[:, 2] > -0.01]
    assert np.abs(table[:, 2]).max() < 1e-4
    assert abs(boxes[0, 5] - 0.0) < 1e-4
    assert len(clouds[1]) > 200


@pytest.mark.camera
def test_rendered_noise_moves_boxes_by_about_sigma(rendered):
    scene, (depth, label) = rendered
    clean = _segment(scene, depth, label)
    sigma = 0.002
    noisy = _segment(scene, depth, label, noise=DepthNoise(sigma=sigma, seed=1), frame=3)
    again = _segment(scene, depth, label, noise=DepthNoise(sigma=sigma, seed=1), frame=3)
    other = _segment(scene, depth, label, noise=DepthNoise(sigma=sigma, seed=1), frame=4)
    np.testing.assert_array_equal(noisy[0], again[0])
    assert not np.array_equal(noisy[0], other[0])
    change = np.abs(noisy[0][1] - clean[0][1])
    assert change.max() > 0.2 * sigma and change.max() < 6 * sigma, change
    # Points move along the rays by ~sigma: the cube's front face (y = ymin) spreads.
    front = noisy[2][1][:, 1]
    assert np.percentile(front, 5) < clean[0][1][1] - 0.5 * sigma * 0.5
    dropped = _segment(scene, depth, label, noise=DepthNoise(dropout=0.3, seed=1))
    n_clean, n_dropped = len(clean[2][1]), len(dropped[2][1])
    assert 0.6 * n_clean < n_dropped < 0.8 * n_clean
