"""Per-object point clouds and world-frame boxes from a depth + label image pair.

This is the numpy core of :class:`esec_drake.perception.object_perception.ObjectPerception`; it needs no
Diagram and is tested on its own.

Units and frames:
    depth: metres along the camera's optical axis (Drake's ``ImageDepth32F``); ``inf``
        (too far), ``0`` (too close) and NaN are "no return" and are ignored.
    label: one ``RenderLabel`` value per pixel (``ImageLabel16I``). MultibodyPlant labels
        each geometry with its body index by default; the reserved labels
        (``RenderLabel.kEmpty`` etc., >= 32764) are never listed in ``label_to_row`` and so
        are ignored, like any other unlisted label.
    K: 3x3 pinhole intrinsics in pixels (``CameraInfo.intrinsic_matrix()``).
    pixel_offset: the image coordinate of pixel (row j, column i)'s centre is
        ``(i + pixel_offset, j + pixel_offset)``. ``CameraInfo``'s documentation puts it at
        ``(i, j)`` (offset 0, the OpenCV convention), but Drake's RenderEngineVtk (drake
        1.51.1, measured: a table top back-projects flat to 0.1 mm only with 0.5; see also
        RobotLocomotion/drake#10190) renders pixel centres at ``(i + 0.5, j + 0.5)``, so
        the default is :data:`VTK_PIXEL_OFFSET` = 0.5. Use 0 for OpenCV-calibrated images.
    X_WC: 4x4 pose of the camera frame C in the world W. C is Drake's camera convention:
        +z forward (optical axis), +x right, +y down in the image.
    boxes: (n, 6) ``[xmin, ymin, zmin, xmax, ymax, zmax]`` in metres, world frame,
        axis-aligned; only the faces the camera sees are measured, so a box is smaller
        than the object on its hidden sides.
    clouds: per object a (k, 3) float64 array of world points in metres: read-only,
        non-contiguous views of one (3, N) array (copy one before writing to it).

Noise (:class:`DepthNoise`) is drawn from ``np.random.default_rng([seed, frame])`` (first
one uniform per pixel for dropout, then one normal per remaining return), so the same frame
of the same run gets the same noise and no generator state is carried around.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

# Labels are 16-bit in Drake's label image; a lookup table over all 2**16 values maps a
# label (viewed as uint16) to an object row in one gather.
_LUT_SIZE = 1 << 16

#: Pixel-centre offset (pixels) of images rendered by Drake's RenderEngineVtk; see above.
VTK_PIXEL_OFFSET = 0.5


@dataclass(frozen=True)
class DepthNoise:
    """A simple depth-sensor noise model.

    Attributes:
        sigma: m, standard deviation of zero-mean Gaussian noise added to each depth.
        dropout: fraction of returning pixels (0..1) turned into "no return".
        seed: base seed; frame ``f`` uses ``np.random.default_rng([seed, f])``.
    """

    sigma: float = 0.0
    dropout: float = 0.0
    seed: int = 0

    def __post_init__(self):
        if not self.sigma >= 0:
            raise ValueError(f"DepthNoise.sigma must be >= 0 m, got {self.sigma}")
        if not 0 <= self.dropout <= 1:
            raise ValueError(f"DepthNoise.dropout must be in [0, 1], got {self.dropout}")

    @property
    def active(self) -> bool:
        return self.sigma > 0 or self.dropout > 0


def _key(a) -> tuple[float, ...]:
    return tuple(float(x) for x in np.asarray(a, dtype=float).reshape(-1))


@lru_cache(maxsize=16)
def _world_rays_cached(K: tuple, height: int, width: int, X: tuple,
                       offset: float) -> np.ndarray:
    K = np.array(K).reshape(3, 3)
    X = np.array(X).reshape(4, 4)
    u = (np.arange(width, dtype=np.float64) + offset - K[0, 2]) / K[0, 0]
    v = (np.arange(height, dtype=np.float64) + offset - K[1, 2]) / K[1, 1]
    rays_C = np.empty((3, height, width))
    rays_C[0] = u[None, :]
    rays_C[1] = v[:, None]
    rays_C[2] = 1.0
    rays_W = X[:3, :3] @ rays_C.reshape(3, -1)
    rays_W.flags.writeable = False
    return rays_W


def pixel_rays_in_world(K: np.ndarray, shape: tuple[int, int], X_WC,
                        pixel_offset: float = VTK_PIXEL_OFFSET) -> np.ndarray:
    """(3, H*W) world-frame direction of every pixel's ray, scaled so that its camera-frame
    z is 1 (pixels row-major; cached, read-only).

    A pixel with depth d sees the world point ``X_WC.translation() + d * ray``.
    """
    K = np.asarray(K, dtype=float)
    if K.shape != (3, 3):
        raise ValueError(f"K must be 3x3, got shape {K.shape}")
    return _world_rays_cached(_key(K), int(shape[0]), int(shape[1]),
                              _key(_as_matrix4(X_WC)), float(pixel_offset))


def label_lookup(label_to_row: dict[int, int], n_objects: int) -> np.ndarray:
    """(2**16,) int16 table: label (as uint16) -> object row, -1 for unlisted labels."""
    lut = np.full(_LUT_SIZE, -1, dtype=np.int16)
    for label, row in label_to_row.items():
        label, row = int(label), int(row)
        if not 0 <= row < n_objects:
            raise ValueError(f"label_to_row: row {row} of label {label} is outside "
                             f"0..{n_objects - 1}")
        if not -(1 << 15) <= label < (1 << 16):
            raise ValueError(f"label_to_row: label {label} does not fit in 16 bits")
        lut[label & 0xFFFF] = row
    return lut


def _as_matrix4(X_WC) -> np.ndarray:
    if hasattr(X_WC, "GetAsMatrix4"):
        return np.asarray(X_WC.GetAsMatrix4(), dtype=float)
    X = np.asarray(X_WC, dtype=float)
    if X.shape != (4, 4):
        raise ValueError(f"X_WC must be a 4x4 homogeneous transform, got shape {X.shape}")
    return X


def _label_rows(label: np.ndarray, lut: np.ndarray) -> np.ndarray:
    """Object row per pixel (flattened), -1 where the label is not an object's."""
    label = np.asarray(label)
    if label.dtype in (np.int16, np.uint16):
        return lut[label.reshape(-1).view(np.uint16)]
    flat = label.reshape(-1).astype(np.int64)
    ok = (flat >= 0) & (flat < _LUT_SIZE)
    return np.where(ok, lut[np.where(ok, flat, 0)], np.int16(-1))


class DepthSegmenter:
    """Back-projects depth images of one fixed camera and groups their points by object.

    Holds what does not change between frames (pixel rays in the world, label table).
    Immutable after construction; a call is a pure function of its arguments.

    Args:
        K: 3x3 camera intrinsics, pixels.
        shape: (H, W) of the images, rows and columns.
        X_WC: camera pose in world, 4x4 homogeneous (or a ``RigidTransform``); camera axes
            +z forward, +x right, +y down.
        label_to_row: render label -> object row; several labels may share a row (an
            object made of several bodies). Unlisted labels are ignored.
        n_objects: number of object rows n.
        min_points: an object with fewer returning pixels is not visible.
        noise: optional depth noise, seeded with ``[noise.seed, frame]``.
        pixel_offset: pixel (i, j)'s centre is at image coordinates (i + offset, j + offset);
            0.5 for Drake's RenderEngineVtk, 0 for the OpenCV convention (module docstring).
    """

    def __init__(self, K: np.ndarray, shape: tuple[int, int], X_WC,
                 label_to_row: dict[int, int], n_objects: int, min_points: int = 12,
                 noise: DepthNoise | None = None, pixel_offset: float = VTK_PIXEL_OFFSET):
        self.shape = (int(shape[0]), int(shape[1]))
        self.n_objects = int(n_objects)
        self.min_points = int(min_points)
        self.noise = noise
        X = _as_matrix4(X_WC)
        rays = pixel_rays_in_world(K, self.shape, X, pixel_offset)
        self._rays = tuple(rays[k] for k in range(3))
        self._p_WC = X[:3, 3].copy()
        self._lut = label_lookup(label_to_row, self.n_objects)
        self._lut.flags.writeable = False

    def __call__(self, depth: np.ndarray, label: np.ndarray, frame: int = 0,
                 return_clouds: bool = True):
        """Segments one frame.

        Args:
            depth: (H, W) (or (H, W, 1)) float depth in metres, inf / 0 / NaN = no return.
            label: (H, W) (or (H, W, 1)) integer render labels.
            frame: frame index (only seeds the noise).
            return_clouds: when False, ``clouds`` is None (saves the per-object views).

        Returns:
            ``(boxes, visible, clouds)``: boxes (n, 6) world AABBs ``[xmin, ymin, zmin,
            xmax, ymax, zmax]`` in metres, NaN rows for objects not visible; visible (n,)
            bool; clouds a tuple of n (k, 3) world-point arrays (empty (0, 3) for objects
            not visible), or None.
        """
        n = self.n_objects
        depth = np.asarray(depth)
        if depth.ndim == 3:
            depth = depth[:, :, 0]
        label = np.asarray(label)
        if label.ndim == 3:
            label = label[:, :, 0]
        if depth.shape != self.shape or label.shape != self.shape:
            raise ValueError(f"depth {depth.shape} and label {label.shape} images must both "
                             f"be {self.shape} (rows, columns)")

        rows = _label_rows(label, self._lut)
        z = depth.reshape(-1)
        with np.errstate(invalid="ignore"):
            valid = (rows >= 0) & (z > 0) & (z < np.inf)
        noise = self.noise
        rng = None
        if noise is not None and noise.active:
            rng = np.random.default_rng([int(noise.seed), int(frame)])
            if noise.dropout > 0:
                # Drawn for every pixel so that which pixels drop depends on the frame only.
                valid &= rng.random(valid.shape[0], dtype=np.float32) >= noise.dropout
        idx = np.flatnonzero(valid)
        rows = rows[idx]
        # One stable (radix, for int16) sort groups the returning pixels by object row.
        order = np.argsort(rows, kind="stable")
        idx, rows = idx[order], rows[order]
        z = z[idx].astype(np.float64)
        if rng is not None and noise.sigma > 0:
            z += noise.sigma * rng.standard_normal(z.shape[0])
            keep = z > 0
            if not keep.all():
                idx, z, rows = idx[keep], z[keep], rows[keep]

        starts = np.searchsorted(rows, np.arange(n + 1))
        counts = np.diff(starts)
        starts = starts[:-1]
        # (3, N) world points: camera origin + depth * world ray of the pixel.
        p_W = np.empty((3, z.shape[0]))
        for k in range(3):
            np.multiply(self._rays[k][idx], z, out=p_W[k])
            p_W[k] += self._p_WC[k]
        p_W.flags.writeable = False

        visible = counts >= max(self.min_points, 1)
        boxes = np.full((n, 6), np.nan)
        seen = np.flatnonzero(visible)
        if seen.size:
            s = starts[seen]
            # reduceat reduces [b_i, b_{i+1}); interleave each segment's end so that the
            # pixels of objects not visible (between visible ones) are skipped.
            bounds = np.empty(2 * s.size, dtype=np.intp)
            bounds[0::2], bounds[1::2] = s, s + counts[seen]
            if bounds[-1] == p_W.shape[1]:
                bounds = bounds[:-1]
            boxes[seen, :3] = np.minimum.reduceat(p_W, bounds, axis=1)[:, 0::2].T
            boxes[seen, 3:] = np.maximum.reduceat(p_W, bounds, axis=1)[:, 0::2].T

        clouds = None
        if return_clouds:
            empty = np.empty((0, 3))
            points = p_W.T  # (N, 3) view; each cloud is a view of it
            clouds = tuple(points[starts[i]:starts[i] + counts[i]] if visible[i] else empty
                           for i in range(n))
        return boxes, visible, clouds
