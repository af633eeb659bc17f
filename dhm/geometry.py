"""Plane and box geometry shared by every layer: box corners and 2-D convex hulls.

numpy only, so that any layer may import it (docs/architecture.md, the lowest layer with
``errors`` and ``output``). Frames follow the project's convention (z up); box orientations are
URDF roll-pitch-yaw angles, R = Rz(yaw) Ry(pitch) Rx(roll) (the URDF specification's ``rpy``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

#: The 8 corner sign patterns of a box, x slowest and z fastest.
_CORNER_SIGNS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)],
                         dtype=float)


def rpy_matrix(rpy_rad: Sequence[float]) -> FloatArray:
    """Rotation matrix of URDF roll, pitch, yaw angles [rad]: Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (float(a) for a in rpy_rad)
    rx = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(r), -math.sin(r)],
                   [0.0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0.0, math.sin(p)], [0.0, 1.0, 0.0],
                   [-math.sin(p), 0.0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0.0], [math.sin(y), math.cos(y), 0.0],
                   [0.0, 0.0, 1.0]])
    return rz @ ry @ rx


def box_corners(center_m: Sequence[float], size_m: Sequence[float],
                rpy_deg: Sequence[float] = (0.0, 0.0, 0.0)) -> FloatArray:
    """The 8 corners of a box [m], (8, 3), x-sign slowest.

    Args:
        center_m: Box centre [m].
        size_m: Full sizes along the box's own axes [m].
        rpy_deg: Roll, pitch, yaw of the box axes [deg] (URDF order).
    """
    rotation = rpy_matrix(np.radians(np.asarray(rpy_deg, dtype=float)))
    half = 0.5 * np.asarray(size_m, dtype=float)
    return np.asarray(center_m, dtype=float) + (_CORNER_SIGNS * half) @ rotation.T


def _box_excess(points_m: npt.ArrayLike, center_m: Sequence[float], rot: FloatArray,
                half_size_m: Sequence[float]
                ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """The points in the box frame and their excess over the half sizes [m].

    Returns the local points, the per-axis excess, its positive part and that part's length
    (the distance of the points outside the box).
    """
    local = (np.asarray(points_m, dtype=float).reshape(-1, 3) - np.asarray(center_m)) @ rot
    excess = np.abs(local) - np.asarray(half_size_m, dtype=float)
    outside = np.maximum(excess, 0.0)
    return local, excess, outside, np.linalg.norm(outside, axis=1)


def box_distance(points_m: npt.ArrayLike, center_m: Sequence[float], rotation: npt.ArrayLike,
                 half_size_m: Sequence[float]) -> FloatArray:
    """The distances of :func:`box_signed_distance` alone (no gradient) [m]."""
    _, excess, _, dist_out = _box_excess(points_m, center_m, np.asarray(rotation, dtype=float),
                                         half_size_m)
    return np.where(dist_out <= 0.0, np.max(excess, axis=1), dist_out)


def box_signed_distance(points_m: npt.ArrayLike, center_m: Sequence[float],
                        rotation: npt.ArrayLike, half_size_m: Sequence[float]
                        ) -> tuple[FloatArray, FloatArray]:
    """Signed distance of points to an oriented box and its gradient.

    Outside the box the distance is to the nearest surface point and the gradient the unit
    vector from it to the point; inside it is minus the depth below the nearest face and the
    gradient that face's outward normal.

    Args:
        points_m: (n, 3) points [m].
        center_m: Box centre [m].
        rotation: (3, 3) box axes in the world (columns).
        half_size_m: Half edge lengths along the box axes [m].

    Returns:
        (n,) distances [m] (negative inside) and (n, 3) unit gradients in the world.
    """
    rot = np.asarray(rotation, dtype=float)
    local, excess, outside, dist_out = _box_excess(points_m, center_m, rot, half_size_m)
    grad_local = np.sign(local) * outside / np.maximum(dist_out, 1e-12)[:, None]
    inside = dist_out <= 0.0
    if np.any(inside):
        face = np.argmax(excess[inside], axis=1)
        normal = np.zeros((int(inside.sum()), 3))
        normal[np.arange(face.size), face] = np.where(
            np.take_along_axis(local[inside], face[:, None], axis=1)[:, 0] >= 0.0, 1.0, -1.0)
        grad_local[inside] = normal
    dist = np.where(inside, np.max(excess, axis=1), dist_out)
    return dist, grad_local @ rot.T


def _cross(o: FloatArray, a: FloatArray, b: FloatArray) -> float:
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def convex_hull_ccw(points_xy: npt.ArrayLike) -> FloatArray:
    """Convex hull of 2-D points, its vertices counter-clockwise (Andrew's monotone chain).

    Collinear and repeated points are dropped; the first vertex is the lowest x (then lowest y).
    Fewer than three distinct points are returned as they are, sorted.

    Args:
        points_xy: (n, 2) points.

    Returns:
        (k, 2) hull vertices.
    """
    pts = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    order = np.lexsort((pts[:, 1], pts[:, 0]))
    unique: list[FloatArray] = []
    for p in pts[order]:
        if not unique or not np.array_equal(p, unique[-1]):
            unique.append(p)
    if len(unique) < 3:
        return np.asarray(unique, dtype=float).reshape(-1, 2)

    def chain(seq: Sequence[FloatArray]) -> list[FloatArray]:
        out: list[FloatArray] = []
        for p in seq:
            while len(out) >= 2 and _cross(out[-2], out[-1], p) <= 0.0:
                out.pop()
            out.append(p)
        return out

    lower, upper = chain(unique), chain(unique[::-1])
    return np.asarray(lower[:-1] + upper[:-1], dtype=float)
