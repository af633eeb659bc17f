"""The support polygon of the feet and the centre of mass that keeps a body on it.

Used by the posture solver (``dhm.control.posture``) to place the CoM where the centre of
pressure stays inside the feet, also under a hand force.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
import pinocchio as pin
from scipy.spatial import ConvexHull

from dhm.body.skeleton import Skeleton
from dhm.body.urdf import urdf_document
from dhm.errors import InputError, ReachError, SimulationError

FloatArray = npt.NDArray[np.float64]

#: Sole frames that carry the body in every posture here.
FOOT_FRAMES: tuple[str, str] = ("r_sole", "l_sole")
GRAVITY_M_S2 = 9.81


def _ccw_hull(points_xy: FloatArray) -> FloatArray:
    hull = ConvexHull(points_xy)
    return points_xy[hull.vertices]  # scipy gives 2-D hull vertices counter-clockwise


def support_polygon(skeleton: Skeleton, q: FloatArray,
                    model: pin.Model | None = None) -> FloatArray:
    """Convex hull of the 8 sole corners projected on the ground, counter-clockwise.

    Args:
        skeleton: The body (gives the sole corners in the sole frames).
        q: (46,) Pinocchio configuration.
        model: Pinocchio model of ``skeleton``'s URDF; built from the skeleton when None.

    Returns:
        (k, 2) hull vertices in world x, y [m], counter-clockwise seen from above.
    """
    if model is None:
        model = pin.buildModelFromXML(urdf_document(skeleton).text, pin.JointModelFreeFlyer())
    data = model.createData()
    pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
    pts = []
    for sole in FOOT_FRAMES:
        placement = data.oMf[model.getFrameId(sole)]
        for corner in skeleton.sole_corners_m[sole]:
            pts.append(placement.act(np.asarray(corner))[:2])
    return _ccw_hull(np.asarray(pts))


def polygon_edges(polygon_xy: FloatArray) -> tuple[FloatArray, FloatArray]:
    """The start vertices and unit inward normals of a convex counter-clockwise polygon's edges.

    For :func:`edges_signed_distance`, when one polygon is tested against many points.
    """
    a = polygon_xy
    b = np.roll(polygon_xy, -1, axis=0)
    edge = b - a
    inward = np.stack([-edge[:, 1], edge[:, 0]], axis=1)  # left normal of a CCW edge
    inward /= np.linalg.norm(inward, axis=1, keepdims=True)
    return a, inward


def edges_signed_distance(edges: tuple[FloatArray, FloatArray], point_xy: Sequence[float]
                          ) -> float:
    """:func:`polygon_signed_distance` from the polygon's :func:`polygon_edges`."""
    a, inward = edges
    p = np.asarray(point_xy, dtype=float)
    return float(np.min(np.einsum("ij,ij->i", inward, p - a)))


def polygon_signed_distance(polygon_xy: FloatArray, point_xy: Sequence[float]) -> float:
    """Distance [m] from ``point_xy`` to the edges of a convex counter-clockwise polygon.

    Positive inside, negative outside (then the largest edge violation, a lower bound on the
    true outside distance that is exact near an edge).
    """
    return edges_signed_distance(polygon_edges(polygon_xy), point_xy)


def loaded_com_polygon(polygon_xy: FloatArray, mass_kg: float, point_m: Sequence[float],
                       force_n: Sequence[float]) -> tuple[FloatArray, float]:
    """CoM positions that keep the centre of pressure inside a polygon under a hand force.

    In static equilibrium with gravity on the CoM ``c`` and a force ``f`` on the body at
    ``p``, the ground reaction's centre of pressure is
    ``r = (m g c_h + p_z f_h - p_h f_z) / (m g - f_z)`` (h: the horizontal x, y components;
    moments about ``r``). ``r`` is affine in ``c_h``, so ``r`` inside the polygon is ``c_h``
    inside the polygon scaled by ``s = (m g - f_z) / (m g)`` and shifted by
    ``(p_h f_z - p_z f_h) / (m g)``; distances to its edges scale by ``s`` too.

    Args:
        polygon_xy: (k, 2) convex support polygon, counter-clockwise [m].
        mass_kg: Body mass [kg].
        point_m: (3,) where the force acts [m].
        force_n: (3,) the force on the body [N] (a push against a clip gives the reaction).

    Returns:
        The CoM polygon (k, 2) [m] and the scale ``s`` (a CoP margin ``d`` is a CoM margin
        ``s * d``).

    Raises:
        InputError: The force lifts the body (``f_z >= m g``).
    """
    weight_n = mass_kg * GRAVITY_M_S2
    p, f = np.asarray(point_m, dtype=float), np.asarray(force_n, dtype=float)
    if not f[2] < weight_n:
        raise InputError(f"a hand force with {f[2]:.0f} N upward lifts a {mass_kg:.0f} kg body")
    scale = (weight_n - f[2]) / weight_n
    shift = (p[:2] * f[2] - p[2] * f[:2]) / weight_n
    return scale * np.asarray(polygon_xy, dtype=float) + shift, float(scale)


def largest_common_slack(regions: Sequence[tuple[FloatArray, float]]) -> float:
    """Largest ``t`` with a point at least ``margin + t`` inside every (polygon, margin) [m].

    Negative when no CoM satisfies all the regions at once (a linear programme over the
    polygons' edge half-planes).
    """
    from scipy.optimize import linprog

    rows, rhs = [], []
    for polygon, margin in regions:
        a = np.asarray(polygon, dtype=float)
        edge = np.roll(a, -1, axis=0) - a
        inward = np.stack([-edge[:, 1], edge[:, 0]], axis=1)
        inward /= np.linalg.norm(inward, axis=1, keepdims=True)
        # inward . (c - a_i) >= margin + t  <=>  -inward . c + t <= -inward . a_i - margin
        rows.append(np.hstack([-inward, np.ones((len(a), 1))]))
        rhs.append(-np.einsum("ij,ij->i", inward, a) - margin)
    res = linprog(c=[0.0, 0.0, -1.0], A_ub=np.vstack(rows), b_ub=np.concatenate(rhs),
                  bounds=[(None, None), (None, None), (None, 1.0)], method="highs")
    if res.status != 0:
        raise SimulationError(f"support region check failed ({res.message})")
    return float(-res.fun)


def support_regions(skeleton: Skeleton, model: pin.Model, q_start: FloatArray, hand: str,
                     target: FloatArray, com_margin_m: float,
                     hand_force_n: Sequence[float] | None) -> list[tuple[FloatArray, float]]:
    """The (polygon, margin) regions the CoM must stay in: the feet, and under a hand force.

    Args:
        skeleton: The body (its sole corners).
        model: Its Pinocchio model.
        q_start: The configuration whose feet carry the body.
        hand: The palm the force acts at (for messages).
        target: Where the force acts [m].
        com_margin_m: Margin of the CoM (and the centre of pressure) inside the feet [m].
        hand_force_n: The force on the body [N], or None.

    Raises:
        InputError: A malformed force.
        ReachError: No CoM balances the force with the feet where they are.
    """
    polygon = support_polygon(skeleton, q_start, model)
    regions = [(polygon, com_margin_m)]
    if hand_force_n is not None:
        force = np.asarray(hand_force_n, dtype=float)
        if force.shape != (3,) or not np.all(np.isfinite(force)):
            raise InputError(f"hand_force_n must be 3 finite numbers, got {hand_force_n!r}")
        loaded, scale = loaded_com_polygon(polygon, pin.computeTotalMass(model), target,
                                           force)
        regions.append((loaded, scale * com_margin_m))
        slack = largest_common_slack(regions)
        if slack < 0.0:
            raise ReachError(
                f"{hand} target ({target[0]:.3f}, {target[1]:.3f}, {target[2]:.3f}) m: a "
                f"{np.linalg.norm(force):.0f} N hand force there cannot be balanced with the "
                f"feet where they are (the CoM would need to be {-slack:.3f} m beyond the "
                "support margin); lower the force, lower the target or widen the stance")
    return regions
