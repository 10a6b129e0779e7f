"""Exact world-frame axis-aligned boxes of Drake geometry shapes.

``world_aabb(shape, X_WG)`` returns ``[xmin, ymin, zmin, xmax, ymax, zmax]`` in metres, in
the world frame W, of a ``pydrake.geometry`` shape whose geometry frame G has pose
``X_WG`` in W (Drake's shape conventions: every shape is centred on G's origin; cylinders
and capsules lie along G's z axis).

The box is the tightest one of the rotated shape, not the rotated box of the shape:

- Box (size s): half-extent ``|R| @ (s / 2)`` (element-wise absolute rotation matrix).
- Sphere (radius r): ``r`` on every axis.
- Cylinder (radius r, length L, axis a = R's z column): ``r * sqrt(1 - a_i^2) + L/2 |a_i|``
  (the two end discs' extents plus half the axis).
- Capsule: ``r + L/2 |a_i|`` (the two end spheres).
- Ellipsoid (semi-axes a, b, c): ``sqrt(sum_j (R_ij s_j)^2)``.
- Mesh / Convex: the box of the convex hull's vertices (scale included), transformed.

HalfSpace (unbounded) and other shapes raise ``ValueError``.
"""
from __future__ import annotations

import numpy as np
from pydrake.geometry import Box, Capsule, Convex, Cylinder, Ellipsoid, Mesh, Sphere


def _pose(X_WG) -> tuple[np.ndarray, np.ndarray]:
    if hasattr(X_WG, "rotation") and hasattr(X_WG, "translation"):
        return (np.asarray(X_WG.rotation().matrix(), dtype=float),
                np.asarray(X_WG.translation(), dtype=float))
    X = np.asarray(X_WG, dtype=float)
    if X.shape != (4, 4):
        raise ValueError(f"X_WG must be a RigidTransform or a 4x4 matrix, got {X.shape}")
    return X[:3, :3], X[:3, 3]


def local_half_extent(shape, R_WG: np.ndarray) -> np.ndarray:
    """(3,) world half-extents (metres) of a centred primitive shape rotated by R_WG."""
    if isinstance(shape, Box):
        return np.abs(R_WG) @ (0.5 * np.asarray(shape.size(), dtype=float))
    if isinstance(shape, Sphere):
        return np.full(3, float(shape.radius()))
    if isinstance(shape, Cylinder):
        a = R_WG[:, 2]
        r, half_length = float(shape.radius()), 0.5 * float(shape.length())
        return r * np.sqrt(np.clip(1.0 - a * a, 0.0, 1.0)) + half_length * np.abs(a)
    if isinstance(shape, Capsule):
        a = R_WG[:, 2]
        return float(shape.radius()) + 0.5 * float(shape.length()) * np.abs(a)
    if isinstance(shape, Ellipsoid):
        s = np.array([shape.a(), shape.b(), shape.c()], dtype=float)
        return np.sqrt(((R_WG * s[None, :]) ** 2).sum(axis=1))
    raise ValueError(f"no half-extent formula for {type(shape).__name__}")


PRIMITIVES = (Box, Sphere, Cylinder, Capsule, Ellipsoid)


def convex_hull_vertices(shape) -> np.ndarray:
    """(k, 3) vertices (m, geometry frame, scale applied) of a Mesh's or Convex's hull."""
    hull = shape.GetConvexHull()
    return np.array([hull.vertex(i) for i in range(hull.num_vertices())], dtype=float)


def points_aabb(p_G: np.ndarray, X_WG) -> np.ndarray:
    """(6,) world AABB (m) of the (k, 3) points ``p_G`` given in a frame G at pose X_WG."""
    R, p = _pose(X_WG)
    p_W = np.asarray(p_G, dtype=float) @ R.T + p
    return np.concatenate((p_W.min(axis=0), p_W.max(axis=0)))


def world_aabb(shape, X_WG) -> np.ndarray:
    """(6,) world AABB ``[xmin, ymin, zmin, xmax, ymax, zmax]`` (m) of ``shape`` at X_WG."""
    if isinstance(shape, PRIMITIVES):
        R, p = _pose(X_WG)
        h = local_half_extent(shape, R)
        return np.concatenate((p - h, p + h))
    if isinstance(shape, (Mesh, Convex)):
        return points_aabb(convex_hull_vertices(shape), X_WG)
    raise ValueError(
        f"world_aabb: unsupported shape {type(shape).__name__} (supported: Box, Sphere, "
        "Cylinder, Capsule, Ellipsoid, Mesh, Convex; a HalfSpace is unbounded)")
