"""The oracle perception front-end: object boxes straight from SceneGraph geometry.

``GeometryOracle`` reads SceneGraph's ``QueryObject`` and outputs, per scene object, the
exact world-frame axis-aligned box (metres, world frame W, z up) of the union of all its
geometries: its bodies' proximity (collision) geometries, or, for an object that has none,
their illustration (visual) ones. No rendering; this is the fast dataset generator and the
ground truth the camera front-end (:mod:`esec_drake.perception.object_perception`) is measured against.
Both output the same :class:`ObjectObservations`; the oracle's ``clouds`` is None.

Visibility (the ground object is always visible):

- with a ``camera=(CameraInfo, X_WC)`` given, an object whose box centre lies behind the
  camera (camera-frame z <= 0) or projects outside the image is not visible;
- an object whose box lies entirely inside another non-ground object's box grown by
  ``enclosure_tolerance`` (m) on every side is enclosed and not visible (e.g. a block under
  a bottomless cover resting on the table). Two boxes that each enclose the other (the same
  box within the tolerance) do not hide each other.

Rows of objects not visible have NaN boxes. ``destroyed`` comes from the optional
``destroyed`` input (the scene's record of split objects). The frame index
is ``round(t * frame_rate)``.
"""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import QueryObject
from pydrake.systems.framework import LeafSystem

from esec_drake.perception.depth_segmentation import VTK_PIXEL_OFFSET
from esec_drake.perception.observations import GROUND, KINDS, ObjectObservations
from esec_drake.perception.shape_boxes import (
    PRIMITIVES,
    convex_hull_vertices,
    points_aabb,
    world_aabb,
)


def resolve_bodies(plant, spec: str | Sequence[str]) -> list:
    """The plant bodies named by ``spec``: a model instance name (all its bodies), a body
    name (unique in the plant), or ``"model::body"``; or a list of those."""
    specs = [spec] if isinstance(spec, str) else list(spec)
    bodies = []
    for s in specs:
        if plant.HasModelInstanceNamed(s):
            instance = plant.GetModelInstanceByName(s)
            bodies += [plant.get_body(i) for i in plant.GetBodyIndices(instance)]
        elif "::" in s and plant.HasModelInstanceNamed(s.rsplit("::", 1)[0]):
            model, body = s.rsplit("::", 1)
            bodies.append(plant.GetBodyByName(body, plant.GetModelInstanceByName(model)))
        elif plant.HasBodyNamed(s):
            bodies.append(plant.GetBodyByName(s))
        else:
            raise ValueError(f"no model instance or body named {s!r} in the plant")
    return bodies


class GeometryOracle(LeafSystem):
    """Exact object boxes from SceneGraph poses and shapes.

    .. pydrake_system::

        name: GeometryOracle
        input_ports:
        - query_object
        - destroyed (optional)
        output_ports:
        - observations

    ``destroyed`` (one value per name, > 0.5 where the scene has split that object: its
    cells read "X") may be left unconnected: then nothing is destroyed.
    """

    def __init__(self, plant, scene_graph, names: Sequence[str], kinds: Sequence[str],
                 body_names: Mapping[str, str | Sequence[str]], camera=None,
                 enclosure_tolerance: float = 0.01, frame_rate: float = 30.0):
        """
        Args:
            plant: the finalized MultibodyPlant registered with ``scene_graph`` (it need not
                be in the Diagram: a plant used as a geometry container works).
            scene_graph: the SceneGraph whose ``get_query_output_port()`` feeds this system.
            names: object ids; row i of every output array is names[i].
            kinds: "hand", "ground" or "object" per name.
            body_names: object id -> model instance name, body name, "model::body", or a
                list of those (an object made of several bodies).
            camera: optional ``(CameraInfo, X_WC)`` (X_WC a RigidTransform, Drake camera
                frame: +z forward, +x right, +y down) for the field-of-view test.
            enclosure_tolerance: m, how far a box may stick out of an enclosing box.
            frame_rate: Hz, frame = round(t * frame_rate).
        """
        super().__init__()
        self._names = tuple(str(n) for n in names)
        self._kinds = tuple(str(k) for k in kinds)
        n = len(self._names)
        if len(self._kinds) != n:
            raise ValueError(f"{n} names but {len(self._kinds)} kinds")
        bad = [k for k in self._kinds if k not in KINDS]
        if bad:
            raise ValueError(f"kinds must be among {KINDS}, got {bad}")
        missing = [name for name in self._names if name not in body_names]
        if missing:
            raise ValueError(f"body_names has no entry for {missing}")
        if not frame_rate > 0:
            raise ValueError(f"frame_rate must be > 0 Hz, got {frame_rate}")
        if not enclosure_tolerance >= 0:
            raise ValueError(f"enclosure_tolerance must be >= 0 m, got {enclosure_tolerance}")
        self._frame_rate = float(frame_rate)
        self._tolerance = float(enclosure_tolerance)
        self._is_ground = np.array([k == GROUND for k in self._kinds])

        # Per geometry: (row, id, shape or hull vertices); fixed after construction.
        inspector = scene_graph.model_inspector()
        geometries = []
        for row, name in enumerate(self._names):
            bodies = resolve_bodies(plant, body_names[name])
            ids = [g for b in bodies for g in plant.GetCollisionGeometriesForBody(b)]
            if not ids:
                ids = [g for b in bodies for g in plant.GetVisualGeometriesForBody(b)]
            if not ids:
                raise ValueError(f"object {name!r}: bodies {[b.name() for b in bodies]} have "
                                 "no proximity or illustration geometry")
            for gid in ids:
                shape = inspector.GetShape(gid)
                if isinstance(shape, PRIMITIVES):
                    geometries.append((row, gid, shape.Clone()))
                else:
                    try:
                        geometries.append((row, gid, convex_hull_vertices(shape)))
                    except (AttributeError, RuntimeError) as e:
                        raise ValueError(
                            f"object {name!r}: geometry {inspector.GetName(gid)!r} is a "
                            f"{type(shape).__name__}, which has no bounded box") from e
        self._geometries = tuple(geometries)

        self._camera = None
        if camera is not None:
            info, X_WC = camera
            X_CW = X_WC.inverse().GetAsMatrix4()
            self._camera = (np.asarray(info.intrinsic_matrix(), dtype=float), X_CW,
                            int(info.width()), int(info.height()))

        self._query_port = self.DeclareAbstractInputPort(
            "query_object", AbstractValue.Make(QueryObject()))
        # Optional: which objects the scene has destroyed (split) -> ESEC "X"; a camera
        # sees the shape change, the scene knows it. Unconnected: none.
        self._destroyed_port = self.DeclareVectorInputPort("destroyed", len(self._names))
        self.DeclareAbstractOutputPort(
            "observations",
            lambda: AbstractValue.Make(ObjectObservations.nothing_seen(self._names, self._kinds)),
            self._CalcObservations)

    def _CalcBoxes(self, query_object) -> np.ndarray:
        n = len(self._names)
        boxes = np.empty((n, 6))
        boxes[:, :3], boxes[:, 3:] = np.inf, -np.inf
        for row, gid, shape in self._geometries:
            X_WG = query_object.GetPoseInWorld(gid)
            if isinstance(shape, np.ndarray):
                box = points_aabb(shape, X_WG)
            else:
                box = world_aabb(shape, X_WG)
            np.minimum(boxes[row, :3], box[:3], out=boxes[row, :3])
            np.maximum(boxes[row, 3:], box[3:], out=boxes[row, 3:])
        return boxes

    def _CalcInView(self, boxes: np.ndarray) -> np.ndarray:
        """Whether each box centre is in front of the camera and inside the image."""
        if self._camera is None:
            return np.ones(len(boxes), dtype=bool)
        K, X_CW, width, height = self._camera
        c_W = 0.5 * (boxes[:, :3] + boxes[:, 3:])
        c_C = c_W @ X_CW[:3, :3].T + X_CW[:3, 3]
        z = c_C[:, 2]
        in_front = z > 0
        z_safe = np.where(in_front, z, 1.0)
        u = K[0, 0] * c_C[:, 0] / z_safe + K[0, 2]
        v = K[1, 1] * c_C[:, 1] / z_safe + K[1, 2]
        # Pixel i covers image coordinates i + VTK_PIXEL_OFFSET -/+ 0.5 (the rendered
        # convention, see esec_drake.perception.depth_segmentation).
        lo = VTK_PIXEL_OFFSET - 0.5
        return (in_front & (u >= lo) & (u <= width + lo) & (v >= lo) & (v <= height + lo))

    def _CalcEnclosed(self, boxes: np.ndarray) -> np.ndarray:
        """Whether each box is inside another non-ground object's grown box."""
        tol = self._tolerance
        lo, hi = boxes[:, :3], boxes[:, 3:]
        # inside[i, j]: box i lies in box j grown by tol.
        inside = ((lo[:, None, :] >= lo[None, :, :] - tol)
                  & (hi[:, None, :] <= hi[None, :, :] + tol)).all(axis=2)
        encloses = inside & ~inside.T  # mutual containment (same box) hides neither
        encloses[:, self._is_ground] = False
        return encloses.any(axis=1)

    def _Destroyed(self, context) -> np.ndarray:
        if not self._destroyed_port.HasValue(context):
            return np.zeros(len(self._names), dtype=bool)
        return np.asarray(self._destroyed_port.Eval(context)) > 0.5

    def _CalcObservations(self, context, output):
        query_object = self._query_port.Eval(context)
        boxes = self._CalcBoxes(query_object)
        visible = self._CalcInView(boxes) & ~self._CalcEnclosed(boxes)
        visible |= self._is_ground
        boxes[~visible] = np.nan
        t = float(context.get_time())
        output.set_value(ObjectObservations(
            t=t, frame=int(round(t * self._frame_rate)), names=self._names,
            kinds=self._kinds, boxes=boxes, visible=visible,
            destroyed=self._Destroyed(context), clouds=None))
