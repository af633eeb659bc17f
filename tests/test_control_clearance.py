"""The trunk kept clear of a table's edge by the posture solver, checked with Pinocchio."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from dhm.body.engines import load_pinocchio
from dhm.control.clearance import BODY_CLEARANCE_M, ClearanceBox, trunk_points
from dhm.control.posture import reach_posture, standing_posture
from dhm.geometry import box_signed_distance

KEY = ("female", 5)


def _trunk_distance(model, data, points, box: ClearanceBox, q) -> float:
    """Smallest signed distance of the trunk solids' vertices to the box [m] (Pinocchio)."""
    pin.framesForwardKinematics(model, data, np.asarray(q))
    world = []
    for link, local in points.items():
        placement = data.oMf[model.getFrameId(link)]
        world.append(local @ placement.rotation.T + placement.translation)
    d, _ = box_signed_distance(np.vstack(world), box.center_m, box.rotation, box.half_size_m)
    return float(d.min())


def _lean_deg(model, data, q) -> float:
    pin.framesForwardKinematics(model, data, np.asarray(q))
    up = data.oMf[model.getFrameId("thorax")].rotation[:, 2]
    return float(np.degrees(np.arctan2(up[0], up[2])))


@pytest.fixture(scope="module")
def setting(skeletons, urdf_paths):
    sk, urdf = skeletons[KEY], urdf_paths[KEY]
    model = load_pinocchio(urdf)
    stand = standing_posture(urdf, sk)
    # A table whose near edge is 17 cm ahead of the ankles, its top at 0.62 x stature (the
    # abdomen's height for this 1.52 m woman), and a part 42 cm beyond the edge.
    h = sk.subject.stature_m
    table = ClearanceBox.from_rpy([0.37, 0.0, 0.62 * h - 0.02], [0.40, 0.80, 0.04])
    target = [0.59, -sk.dimensions.shoulder_half_spacing_m, 0.62 * h + 0.15]
    return sk, urdf, model, stand, table, target


def test_a_reach_over_a_table_edge_keeps_the_trunk_clear_by_leaning(setting):
    sk, urdf, model, stand, table, target = setting
    data = model.createData()
    points = trunk_points(sk)
    at_rest = _trunk_distance(model, data, points, table, stand.q)
    assert at_rest > BODY_CLEARANCE_M  # standing, the trunk is clear of the edge
    blind = reach_posture(urdf, sk, target, start=stand)
    seen = reach_posture(urdf, sk, target, start=stand, obstacles=[table])
    # Without the box, the hips push forward and the abdomen comes within 1 cm of the edge.
    assert _trunk_distance(model, data, points, table, blind.q) < 0.01
    assert _trunk_distance(model, data, points, table, seen.q) >= BODY_CLEARANCE_M - 1e-4
    assert seen.residual_m < 0.01
    assert _lean_deg(model, data, seen.q) > _lean_deg(model, data, blind.q) + 1.0


def test_a_box_far_from_the_body_changes_nothing(setting):
    sk, urdf, _, stand, _, target = setting
    far = ClearanceBox.from_rpy([0.6, 0.0, 0.3], [0.2, 0.2, 0.2])
    a = reach_posture(urdf, sk, target, start=stand)
    b = reach_posture(urdf, sk, target, start=stand, obstacles=[far])
    assert np.allclose(a.q, b.q, atol=1e-9)


def test_a_reach_only_possible_through_the_box_is_solved_as_without_it(setting):
    sk, urdf, _, stand, _, _ = setting
    h = sk.subject.stature_m
    # A wall 2.5 cm in front of the standing trunk, as high as the body, and a part 74 cm
    # ahead at 0.8 x stature: reached only with the trunk inside the wall (within 3 cm of it,
    # the 70 cm part is reached leaning back from it); the box is dropped, not the reach.
    wall = ClearanceBox.from_rpy([0.25, 0.0, 0.5 * h], [0.10, 1.0, h])
    target = [0.74, -sk.dimensions.shoulder_half_spacing_m, 0.8 * h]
    blind = reach_posture(urdf, sk, target, start=stand)
    seen = reach_posture(urdf, sk, target, start=stand, obstacles=[wall])
    assert np.allclose(blind.q, seen.q, atol=1e-9)
