"""The camera perception front-end: depth + label images -> :class:`ObjectObservations`.

``ObjectPerception`` reads one fixed RgbdSensor's depth image (``ImageDepth32F``, metres,
``inf`` = no return) and label image (``ImageLabel16I``, one ``RenderLabel`` per pixel;
MultibodyPlant labels geometry with its body index) and, per scene object, back-projects its
pixels into a world-frame point cloud and an axis-aligned box (metres, world frame W, z up).
The numpy core is :mod:`esec_drake.perception.depth_segmentation`.

Frames: ``X_WC`` is the pose of the sensor's camera frame C in W (Drake's camera
convention, +z forward, +x right, +y down): pass the same pose the RgbdSensor was built
with (for a sensor on a moving frame this front-end does not apply).

Boxes only cover the surfaces the camera sees; an object with fewer than ``min_points``
returning pixels is not visible (NaN box, empty cloud). ``destroyed`` comes from the optional
``destroyed`` input (the scene's record of split objects).
The output frame index is ``round(t * frame_rate)``; it also seeds the optional depth noise,
so the output is a pure function of the input images and the time.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import CameraInfo, ImageDepth32F, ImageLabel16I

from esec_drake.perception.depth_segmentation import VTK_PIXEL_OFFSET, DepthNoise, DepthSegmenter
from esec_drake.perception.observations import KINDS, ObjectObservations


class ObjectPerception(LeafSystem):
    """Per-object point clouds and boxes from one depth camera.

    .. pydrake_system::

        name: ObjectPerception
        input_ports:
        - depth_image
        - label_image
        - destroyed (optional)
        output_ports:
        - observations

    ``destroyed`` (one value per name, > 0.5 where the scene has split that object: its
    cells read "X") may be left unconnected: then nothing is destroyed.
    """

    def __init__(self, names: Sequence[str], kinds: Sequence[str],
                 label_to_row: dict[int, int], camera_info: CameraInfo, X_WC: RigidTransform,
                 min_points: int = 12, noise: DepthNoise | None = None,
                 frame_rate: float = 30.0, pixel_offset: float = VTK_PIXEL_OFFSET):
        """
        Args:
            names: object ids; row i of every output array is names[i].
            kinds: "hand", "ground" or "object" per name.
            label_to_row: render label (body index by default) -> row in ``names``; an
                object may own several labels. Unlisted labels are background.
            camera_info: intrinsics of the sensor's depth camera (image size, K).
            X_WC: pose of the depth camera frame in the world.
            min_points: fewest returning pixels for an object to be visible.
            noise: optional depth noise (Gaussian sigma in m, dropout fraction, seed).
            frame_rate: Hz, frame = round(t * frame_rate).
            pixel_offset: image coordinate of a pixel centre minus its index; 0.5 for
                Drake's RenderEngineVtk (see :mod:`esec_drake.perception.depth_segmentation`).
        """
        super().__init__()
        self._names = tuple(str(n) for n in names)
        self._kinds = tuple(str(k) for k in kinds)
        if len(self._kinds) != len(self._names):
            raise ValueError(f"{len(self._names)} names but {len(self._kinds)} kinds")
        bad = [k for k in self._kinds if k not in KINDS]
        if bad:
            raise ValueError(f"kinds must be among {KINDS}, got {bad}")
        if not frame_rate > 0:
            raise ValueError(f"frame_rate must be > 0 Hz, got {frame_rate}")
        self._frame_rate = float(frame_rate)
        self._width, self._height = int(camera_info.width()), int(camera_info.height())
        self._segmenter = DepthSegmenter(
            camera_info.intrinsic_matrix(), (self._height, self._width),
            X_WC.GetAsMatrix4(), label_to_row, len(self._names), min_points, noise,
            pixel_offset)

        self._depth_port = self.DeclareAbstractInputPort(
            "depth_image", AbstractValue.Make(ImageDepth32F()))
        self._label_port = self.DeclareAbstractInputPort(
            "label_image", AbstractValue.Make(ImageLabel16I()))
        # Optional: which objects the scene has destroyed (split) -> ESEC "X"; a camera
        # sees the shape change, the scene knows it. Unconnected: none.
        self._destroyed_port = self.DeclareVectorInputPort("destroyed", len(self._names))
        self.DeclareAbstractOutputPort(
            "observations", lambda: AbstractValue.Make(ObjectObservations.nothing_seen(
                self._names, self._kinds, tuple(np.empty((0, 3)) for _ in self._names))),
            self._CalcObservations)

    def _Destroyed(self, context) -> np.ndarray:
        if not self._destroyed_port.HasValue(context):
            return np.zeros(len(self._names), dtype=bool)
        return np.asarray(self._destroyed_port.Eval(context)) > 0.5

    def _CalcObservations(self, context, output):
        depth = self._depth_port.Eval(context)
        label = self._label_port.Eval(context)
        for name, image in (("depth_image", depth), ("label_image", label)):
            if (image.width(), image.height()) != (self._width, self._height):
                raise ValueError(
                    f"ObjectPerception: {name} is {image.width()}x{image.height()}, the "
                    f"camera_info says {self._width}x{self._height}")
        t = float(context.get_time())
        frame = int(round(t * self._frame_rate))
        boxes, visible, clouds = self._segmenter(depth.data, label.data, frame)
        output.set_value(ObjectObservations(
            t=t, frame=frame, names=self._names, kinds=self._kinds, boxes=boxes,
            visible=visible, destroyed=self._Destroyed(context), clouds=clouds))
