"""Collision and visual solids in the spirit of Hanavan's model, built with trimesh.

Shapes only: the inertial parameters come from de Leva 1996 (``segments.py``), never from these
solids. Limbs are frusta, the trunk parts elliptic cylinders, the head an ellipsoid joined to a
neck disc, the hand an ellipsoid; the rear foot and the toes are boxes so that the soles are
flat. Sizes not in the tables are set from the segment's mass at a uniform shape density.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import trimesh

from dhm.body.segments import Segment, Vec3
from dhm.body.skeleton import Skeleton

#: Density used only to size the solids from segment masses [kg/m^3] (about that of water;
#: whole-body density is close to it).
SHAPE_DENSITY_KG_M3 = 1000.0
#: Distal/proximal radius ratio of the limb frusta (assumption; shapes only).
FRUSTUM_TAPER = 0.7
#: Thorax shape width as a fraction of the biacromial breadth (assumption; shapes only).
THORAX_WIDTH_PER_BIACROMIAL = 0.80
#: Head height, breadth and length (depth) as fractions of stature, and neck radius
#: (assumptions close to adult head proportions; shapes only).
HEAD_HEIGHT_PER_STATURE = 0.13
HEAD_BREADTH_PER_STATURE = 0.087
HEAD_LENGTH_PER_STATURE = 0.112
NECK_RADIUS_PER_STATURE = 0.034
#: Hand breadth as a fraction of stature (assumption; shapes only).
HAND_BREADTH_PER_STATURE = 0.049
_SECTIONS = 24


@dataclass(frozen=True)
class BoxShape:
    """A box primitive.

    Attributes:
        center_m: Box centre in the link frame [m].
        size_m: Edge lengths along the link axes [m].
    """

    center_m: Vec3
    size_m: Vec3


@dataclass(frozen=True, eq=False)
class MeshShape:
    """A convex triangle mesh in link coordinates [m].

    Attributes:
        vertices_m: (n, 3) vertex positions in the link frame [m].
        faces: (k, 3) vertex indices, counter-clockwise seen from outside.
    """

    vertices_m: npt.NDArray[np.float64]
    faces: npt.NDArray[np.int64]

    @property
    def volume_m3(self) -> float:
        """Enclosed volume [m^3]."""
        return float(trimesh.Trimesh(self.vertices_m, self.faces, process=False).volume)


Shape = BoxShape | MeshShape


def _hull(points: npt.NDArray[np.float64]) -> MeshShape:
    hull = trimesh.Trimesh(vertices=points, process=False).convex_hull
    return MeshShape(np.asarray(hull.vertices, dtype=float), np.asarray(hull.faces, dtype=np.int64))


def _ring(center: npt.ArrayLike, rx: float, ry: float) -> npt.NDArray[np.float64]:
    a = np.linspace(0.0, 2.0 * math.pi, _SECTIONS, endpoint=False)
    c = np.asarray(center, dtype=float)
    return np.column_stack([c[0] + rx * np.cos(a), c[1] + ry * np.sin(a), np.full_like(a, c[2])])


def frustum(length_m: float, r_top_m: float, r_bottom_m: float) -> MeshShape:
    """A frustum hanging from the origin along -z, radii at z = 0 and z = -length."""
    return _hull(np.vstack([_ring((0, 0, 0), r_top_m, r_top_m),
                            _ring((0, 0, -length_m), r_bottom_m, r_bottom_m)]))


def ellipsoid_points(center_m: npt.ArrayLike,
                     semi_axes_m: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Vertices of an ellipsoid (scaled icosphere)."""
    sphere = trimesh.creation.icosphere(subdivisions=2)
    return np.asarray(sphere.vertices) * np.asarray(semi_axes_m) + np.asarray(center_m)


def _limb(seg: Segment) -> MeshShape:
    # Radii from the segment volume at the shape density: V = pi L (r0^2 + r0 r1 + r1^2) / 3.
    volume = seg.mass_kg / SHAPE_DENSITY_KG_M3
    k = FRUSTUM_TAPER
    r0 = math.sqrt(3.0 * volume / (math.pi * seg.length_m * (1.0 + k + k * k)))
    return frustum(seg.length_m, r0, k * r0)


def _trunk_rings(seg: Segment, width_m: float) -> npt.NDArray[np.float64]:
    # Depth from the volume of an elliptic cylinder: V = pi (w/2) (d/2) L.
    volume = seg.mass_kg / SHAPE_DENSITY_KG_M3
    half_depth = volume / (math.pi * 0.5 * width_m * seg.length_m)
    return np.vstack([_ring((0, 0, 0.0), half_depth, 0.5 * width_m),
                      _ring((0, 0, seg.length_m), half_depth, 0.5 * width_m)])


def trunk_vertices(skeleton: Skeleton) -> dict[str, npt.NDArray[np.float64]]:
    """The vertices of the pelvis, abdomen and thorax solids in their link frames [m].

    The same points :func:`link_shapes` takes the hulls of (its elliptic cylinders' two end
    rings), without building the meshes.
    """
    d = skeleton.dimensions
    seg = {s.name: s for s in skeleton.segments}
    widths = {"pelvis": d.hip_breadth_m, "abdomen": d.bicristal_m,
              "thorax": THORAX_WIDTH_PER_BIACROMIAL * d.biacromial_m}
    return {link: _trunk_rings(seg[link], width) for link, width in widths.items()}


def link_shapes(skeleton: Skeleton) -> dict[str, tuple[Shape, ...]]:
    """Collision and visual solids of every segment link, keyed by link name."""
    d, h = skeleton.dimensions, skeleton.subject.stature_m
    seg = {s.name: s for s in skeleton.segments}
    out: dict[str, tuple[Shape, ...]] = {link: (_hull(points),)
                                         for link, points in trunk_vertices(skeleton).items()}
    half_height = 0.5 * HEAD_HEIGHT_PER_STATURE * h
    head_center = (0.0, 0.0, d.head_neck_m - half_height)
    out["head"] = (_hull(np.vstack([
        ellipsoid_points(head_center, (0.5 * HEAD_LENGTH_PER_STATURE * h,
                                       0.5 * HEAD_BREADTH_PER_STATURE * h, half_height)),
        _ring((0, 0, 0), NECK_RADIUS_PER_STATURE * h, NECK_RADIUS_PER_STATURE * h),
    ])),)
    for side in ("r", "l"):
        for name in ("upper_arm", "forearm", "thigh", "shank"):
            out[f"{side}_{name}"] = (_limb(seg[f"{side}_{name}"]),)
        hand = seg[f"{side}_hand"]
        a_z = 0.5 * d.hand_full_m
        a_x = 0.5 * HAND_BREADTH_PER_STATURE * h
        a_y = 3.0 * hand.mass_kg / SHAPE_DENSITY_KG_M3 / (4.0 * math.pi * a_x * a_z)
        out[f"{side}_hand"] = (_hull(ellipsoid_points((0.0, 0.0, -a_z), (a_x, a_y, a_z))),)
        rear = d.mtp_x_m - d.heel_x_m
        out[f"{side}_foot"] = (BoxShape(
            (0.5 * (d.mtp_x_m + d.heel_x_m), 0.0, -0.5 * d.ankle_height_m),
            (rear, d.foot_width_m, d.ankle_height_m)),)
        toe_len = seg[f"{side}_toes"].length_m
        out[f"{side}_toes"] = (BoxShape((0.5 * toe_len, 0.0, 0.0),
                                        (toe_len, d.foot_width_m, d.toe_height_m)),)
    return out
