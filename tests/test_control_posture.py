"""Standing and reaching postures, checked with Pinocchio on the returned q (not with PlaCo)."""

from __future__ import annotations

import re

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial import ConvexHull

from dhm.body.engines import load_pinocchio
from dhm.control.posture import (
    UPRIGHT_BOUNDED_JOINTS,
    PostureSolution,
    loaded_com_polygon,
    polygon_signed_distance,
    reach_posture,
    standing_posture,
    support_polygon,
)
from dhm.control.upright import TRUNK_MAX_INCLINATION_RAD, TRUNK_MIN_INCLINATION_RAD
from dhm.errors import InputError, ReachError

BODIES = [("female", 5), ("male", 95)]
FEET = ("r_sole", "l_sole")
UPPER_BODY = ("lumbar", "thoracic", "cervical", "shoulder", "elbow", "forearm", "wrist")
COM_MARGIN_M = 0.02


def table_target(skeleton) -> np.ndarray:
    """0.4 m in front of the pelvis, in line with the right shoulder, at table height.

    Table height is 0.51 x stature: 0.954 m for the male p95 (1.870 m), 0.778 m for the female
    p5 (1.525 m).
    """
    return np.array([0.4, -skeleton.dimensions.shoulder_half_spacing_m,
                     0.51 * skeleton.subject.stature_m])


class Kin:
    """Pinocchio forward kinematics of one body."""

    def __init__(self, urdf) -> None:
        self.model = load_pinocchio(urdf)
        self.data = self.model.createData()

    def frame(self, q, name) -> pin.SE3:
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q))
        return self.data.oMf[self.model.getFrameId(name)].copy()

    def com(self, q) -> np.ndarray:
        return pin.centerOfMass(self.model, self.data, np.asarray(q)).copy()

    def joint(self, q, name) -> float:
        return float(q[self.model.joints[self.model.getJointId(name)].idx_q])

    def neutral(self, skeleton) -> np.ndarray:
        q = pin.neutral(self.model)
        q[0:3] = skeleton.neutral_base_position_m
        return q

    def assert_within_limits(self, q) -> None:
        lo, hi = self.model.lowerPositionLimit[7:], self.model.upperPositionLimit[7:]
        assert np.all(q[7:] >= lo - 1e-9), np.asarray(self.model.names[2:])[q[7:] < lo - 1e-9]
        assert np.all(q[7:] <= hi + 1e-9), np.asarray(self.model.names[2:])[q[7:] > hi + 1e-9]
        assert abs(np.linalg.norm(q[3:7]) - 1.0) < 1e-12

    def support_hull(self, skeleton, q) -> ConvexHull:
        pts = [self.frame(q, sole).act(np.asarray(c))[:2]
               for sole in FEET for c in skeleton.sole_corners_m[sole]]
        return ConvexHull(np.asarray(pts))


def inside_distance(hull: ConvexHull, point_xy) -> float:
    """Distance from a point to the hull edges, positive inside (scipy: n.x + d <= 0 inside)."""
    return float(-np.max(hull.equations[:, :2] @ np.asarray(point_xy) + hull.equations[:, 2]))


def pose_error(a: pin.SE3, b: pin.SE3) -> tuple[float, float]:
    return (float(np.linalg.norm(a.translation - b.translation)),
            float(np.linalg.norm(pin.log3(a.rotation.T @ b.rotation))))


@pytest.fixture(scope="module")
def kin(urdf_paths) -> dict[tuple[str, int], Kin]:
    return {key: Kin(urdf_paths[key]) for key in BODIES}


@pytest.fixture(scope="module")
def standing(skeletons, urdf_paths) -> dict[tuple[str, int], PostureSolution]:
    return {key: standing_posture(urdf_paths[key], skeletons[key]) for key in BODIES}


@pytest.fixture(scope="module")
def reaching(skeletons, urdf_paths, standing) -> dict[tuple[str, int], PostureSolution]:
    return {key: reach_posture(urdf_paths[key], skeletons[key], table_target(skeletons[key]),
                               start=standing[key], com_margin_m=COM_MARGIN_M)
            for key in BODIES}


@pytest.mark.parametrize("key", BODIES)
def test_standing_feet_flat_at_their_neutral_pose(key, kin, skeletons, standing):
    k, q = kin[key], standing[key].q
    q0 = k.neutral(skeletons[key])
    for sole in FEET:
        pos_err, rot_err = pose_error(k.frame(q, sole), k.frame(q0, sole))
        assert pos_err < 1e-6 and rot_err < 1e-6
        placement = k.frame(q, sole)
        assert abs(placement.translation[2]) < 1e-6
        assert np.degrees(np.arccos(min(1.0, placement.rotation[2, 2]))) < 1e-4  # level


@pytest.mark.parametrize("key", BODIES)
def test_standing_com_over_the_support_centre(key, kin, standing):
    k, sol = kin[key], standing[key]
    centre = 0.5 * (k.frame(sol.q, "r_sole").translation + k.frame(sol.q, "l_sole").translation)
    com = k.com(sol.q)
    assert np.linalg.norm(com[:2] - centre[:2]) < 1e-4
    np.testing.assert_allclose(sol.com_m, com, atol=1e-12)
    assert sol.residual_m == 0.0


@pytest.mark.parametrize("key", BODIES)
def test_standing_knees_bent_trunk_upright_arms_hanging(key, kin, standing):
    k, q = kin[key], standing[key].q
    for side in "rl":
        assert abs(k.joint(q, f"{side}_knee_flexion") - 0.10) < 1e-9
        # Hip and ankle take up the knee flexion: thigh and shank angles sum to the knee angle.
        hip, ankle = k.joint(q, f"{side}_hip_flexion"), k.joint(q, f"{side}_ankle_flexion")
        assert abs(hip + ankle - 0.10) < 1e-3
    for name in k.model.names[2:]:
        if name.removeprefix("r_").removeprefix("l_").startswith(UPPER_BODY):
            assert abs(k.joint(q, name)) < 1e-9, name
    assert np.linalg.norm(pin.log3(k.frame(q, "thorax").rotation)) < 1e-6
    vertex, pelvis = k.frame(q, "vertex").translation, q[0:3]
    assert np.linalg.norm(vertex[:2] - pelvis[:2]) < 1e-6
    k.assert_within_limits(q)


@pytest.mark.parametrize("key", BODIES)
def test_standing_is_lower_than_straight_legs_by_the_knee_bend(key, kin, skeletons, standing):
    # With the thigh and shank each about 0.05 rad off vertical the pelvis drops a few mm.
    drop = skeletons[key].neutral_base_position_m[2] - standing[key].q[2]
    assert 0.0005 < drop < 0.01


def test_standing_with_com_offset_and_more_knee_flexion(kin, skeletons, urdf_paths):
    key = ("male", 95)
    sol = standing_posture(urdf_paths[key], skeletons[key], knee_flexion_rad=0.25,
                           com_offset_m=(0.03, -0.02))
    k = kin[key]
    q0 = k.neutral(skeletons[key])
    for sole in FEET:
        pos_err, rot_err = pose_error(k.frame(sol.q, sole), k.frame(q0, sole))
        assert pos_err < 1e-6 and rot_err < 1e-6
    centre = 0.5 * (k.frame(q0, "r_sole").translation + k.frame(q0, "l_sole").translation)
    np.testing.assert_allclose(k.com(sol.q)[:2], centre[:2] + [0.03, -0.02], atol=1e-4)
    assert abs(k.joint(sol.q, "l_knee_flexion") - 0.25) < 1e-9
    k.assert_within_limits(sol.q)


def test_standing_rejects_bad_requests(skeletons, urdf_paths):
    key = ("female", 5)
    with pytest.raises(InputError, match="knee"):
        standing_posture(urdf_paths[key], skeletons[key], knee_flexion_rad=-0.1)
    with pytest.raises(ReachError, match="outside the support polygon"):
        standing_posture(urdf_paths[key], skeletons[key], com_offset_m=(0.5, 0.0))


@pytest.mark.parametrize("key", BODIES)
def test_reach_table_target_within_1_cm(key, kin, skeletons, reaching):
    k, sol = kin[key], reaching[key]
    residual = np.linalg.norm(k.frame(sol.q, "r_palm").translation - table_target(skeletons[key]))
    assert residual < 0.01
    assert abs(residual - sol.residual_m) < 1e-12
    np.testing.assert_allclose(sol.frame_positions_m["r_palm"],
                               k.frame(sol.q, "r_palm").translation, atol=1e-12)


@pytest.mark.parametrize("key", BODIES)
def test_reach_keeps_feet_and_balance(key, kin, skeletons, standing, reaching):
    k, q, q_start = kin[key], reaching[key].q, standing[key].q
    for sole in FEET:
        pos_err, rot_err = pose_error(k.frame(q, sole), k.frame(q_start, sole))
        assert pos_err < 1e-6 and rot_err < 1e-6
    hull = k.support_hull(skeletons[key], q)
    assert inside_distance(hull, k.com(q)[:2]) >= COM_MARGIN_M - 1e-6
    k.assert_within_limits(q)


@pytest.mark.parametrize("key", BODIES)
def test_reach_is_done_with_the_arm_and_a_lean_not_a_crouch(key, kin, standing, reaching):
    k, q, q0 = kin[key], reaching[key].q, standing[key].q

    def moved(name: str) -> float:
        return abs(np.degrees(k.joint(q, name) - k.joint(q0, name)))

    assert moved("r_shoulder_flexion") > 15.0
    assert moved("r_shoulder_flexion") > 2.0 * moved("lumbar_flexion")
    assert moved("r_knee_flexion") < 1.0 and moved("l_knee_flexion") < 1.0
    assert max(moved(f"l_{j}") for j in ("shoulder_flexion", "shoulder_abduction",
                                          "elbow_flexion")) < 1.0
    assert abs(q[2] - q0[2]) < 0.01  # the pelvis does not drop


@pytest.mark.parametrize("key", BODIES)
def test_a_reach_to_elbow_height_does_not_lean_the_trunk_back(key, kin, skeletons, urdf_paths,
                                                              standing):
    # 0.34 m ahead at 0.66 x stature (1.08 m for a 1.63 m woman): unbounded, the cheapest
    # solution extended the trunk 12-22 deg (a hand below the lumbar joint swings forward).
    k, q0 = kin[key], standing[key].q
    target = [0.34, -skeletons[key].dimensions.shoulder_half_spacing_m,
              0.66 * skeletons[key].subject.stature_m]
    q = reach_posture(urdf_paths[key], skeletons[key], target, start=standing[key]).q
    for j in UPRIGHT_BOUNDED_JOINTS:
        assert k.joint(q, j) >= min(0.0, k.joint(q0, j)) - 1e-6, j
    thorax_z = k.frame(q, "thorax").rotation[:, 2]
    assert np.degrees(np.arctan2(thorax_z[0], thorax_z[2])) > -5.0  # forward is positive
    assert np.degrees(k.joint(q, "r_elbow_flexion")) > 45.0  # the elbow flexes instead


def _thorax_inclination_deg(k, q) -> float:
    up = k.frame(q, "thorax").rotation[:, 2]
    return float(np.degrees(np.arctan2(up[0], up[2])))


@pytest.mark.parametrize("key", BODIES)
def test_the_thorax_never_inclines_back_but_leans_forward_where_the_reach_needs_it(
        key, kin, skeletons, urdf_paths, standing):
    # Chest, overhead and a two-handed-like push: the pelvis tilting back with the legs used to
    # incline the thorax back (-2.7 to -4.9 deg in shipped references) with the spine joints
    # upright; the bound is on the thorax's up axis itself.
    k, sk = kin[key], skeletons[key]
    h = sk.subject.stature_m
    y = -sk.dimensions.shoulder_half_spacing_m
    floor = np.degrees(TRUNK_MIN_INCLINATION_RAD)
    for target, force in (([0.34, y, 0.66 * h], [-20.0, 0.0, 0.0]),
                          ([0.30, y, 1.05 * h], None), ([0.40, 0.0, 0.70 * h], [-40.0, 0, 0])):
        sol = reach_posture(urdf_paths[key], sk, target, start=standing[key], hand_force_n=force)
        assert _thorax_inclination_deg(k, sol.q) >= floor - 1e-3, target
    # A low target within the ceiling's reach: leant forward, at most the ceiling
    # (ISO 11226's acceptable zone, 0-20 deg, less a 2 deg tracking margin).
    ceiling = np.degrees(TRUNK_MAX_INCLINATION_RAD)
    bin_pick = reach_posture(urdf_paths[key], sk, [0.38, y, 0.42 * h], start=standing[key])
    forward = float(k.frame(bin_pick.q, "thorax").rotation[0, 2])  # the up axis's x part
    assert _thorax_inclination_deg(k, bin_pick.q) > 5.0
    assert forward <= np.sin(TRUNK_MAX_INCLINATION_RAD) + 1e-6
    # A target the ceiling cannot reach: solved again without it, leant as far as it needs.
    low = reach_posture(urdf_paths[key], sk, [0.45, y, 0.35 * h], start=standing[key])
    assert _thorax_inclination_deg(k, low.q) > ceiling + 2.0


def test_joint_targets_and_limits_shape_the_arm_and_leave_no_state(kin, skeletons, urdf_paths,
                                                                    standing):
    key = BODIES[0]
    k, sk = kin[key], skeletons[key]
    target = table_target(sk)
    free = reach_posture(urdf_paths[key], sk, target, start=standing[key])
    lo = np.radians(40.0)
    narrowed = reach_posture(urdf_paths[key], sk, target, start=standing[key],
                             joint_limits={"r_elbow_flexion": (lo, np.radians(150.0))})
    assert k.joint(narrowed.q, "r_elbow_flexion") >= lo - 1e-6
    pulled = reach_posture(urdf_paths[key], sk, target, start=standing[key],
                           joint_targets={"r_wrist_flexion": (np.radians(-20.0), 1.0)})
    assert (abs(k.joint(pulled.q, "r_wrist_flexion") - np.radians(-20.0))
            < abs(k.joint(free.q, "r_wrist_flexion") - np.radians(-20.0)))
    again = reach_posture(urdf_paths[key], sk, target, start=standing[key])
    np.testing.assert_allclose(again.q, free.q, atol=1e-9)  # the narrowing did not stay
    with pytest.raises(InputError, match="joint_limits: unknown joint"):
        reach_posture(urdf_paths[key], sk, target, start=standing[key],
                      joint_limits={"tail": (0.0, 1.0)})


def test_loaded_com_polygon_is_the_cop_condition_of_static_equilibrium():
    # Independent check: solve the moment balance about a ground point numerically for the
    # centre of pressure and compare its edge distances with the mapped polygon's.
    rng = np.random.default_rng(7)
    square = np.array([[0.1, 0.1], [-0.05, 0.1], [-0.05, -0.1], [0.1, -0.1]])[::-1]  # CCW
    mass, g = 70.0, 9.81
    for _ in range(20):
        c = np.r_[rng.uniform(-0.1, 0.15, 2), 0.9]
        p = np.r_[rng.uniform(0.2, 0.5), rng.uniform(-0.3, 0.3), rng.uniform(0.8, 1.7)]
        f = rng.uniform(-60.0, 60.0, 3)
        weight = np.array([0.0, 0.0, -mass * g])

        def moment_xy(r_xy, c=c, p=p, f=f, weight=weight):
            r = np.r_[r_xy, 0.0]
            return (np.cross(c - r, weight) + np.cross(p - r, f))[:2]

        # The moment is affine in r: two columns of its Jacobian give r in closed form.
        m0 = moment_xy(np.zeros(2))
        jac = np.stack([moment_xy(e) - m0 for e in np.eye(2)], axis=1)
        cop = np.linalg.solve(jac, -m0)
        mapped, scale = loaded_com_polygon(square, mass, p, f)
        assert polygon_signed_distance(mapped, c[:2]) == pytest.approx(
            scale * polygon_signed_distance(square, cop), abs=1e-9)


def test_a_push_is_posed_leaning_into_it_with_the_cop_inside_the_feet(kin, skeletons,
                                                                     urdf_paths, standing):
    key = ("female", 5)
    sk = skeletons[key]
    target = [0.4, -sk.dimensions.shoulder_half_spacing_m, 0.7 * sk.subject.stature_m]
    push = np.array([-40.0, 0.0, 0.0])  # the panel pushing back on the hand
    free = reach_posture(urdf_paths[key], sk, target, start=standing[key])
    loaded = reach_posture(urdf_paths[key], sk, target, start=standing[key], hand_force_n=push)
    polygon = support_polygon(sk, standing[key].q)
    mass = pin.computeTotalMass(kin[key].model)
    cop = loaded.com_m[:2] + target[2] * push[:2] / (mass * 9.81)  # f_z = 0
    assert polygon_signed_distance(polygon, cop) >= COM_MARGIN_M - 1e-6
    assert polygon_signed_distance(polygon, loaded.com_m[:2]) >= COM_MARGIN_M - 1e-6
    # The unloaded posture would put the CoP behind the heels' margin.
    cop_free = free.com_m[:2] + target[2] * push[:2] / (mass * 9.81)
    assert polygon_signed_distance(polygon, cop_free) < COM_MARGIN_M
    assert loaded.com_m[0] > free.com_m[0] + 0.02
    assert loaded.residual_m < 0.01


def test_a_push_too_strong_to_balance_is_a_reach_error(skeletons, urdf_paths, standing):
    key = ("female", 5)
    sk = skeletons[key]
    target = [0.4, -sk.dimensions.shoulder_half_spacing_m, 0.7 * sk.subject.stature_m]
    with pytest.raises(ReachError, match="cannot be balanced with the feet where they are"):
        reach_posture(urdf_paths[key], sk, target, start=standing[key],
                      hand_force_n=[-150.0, 0.0, 0.0])


def test_reach_with_the_left_hand_mirrors_the_right(kin, skeletons, urdf_paths, standing,
                                                     reaching):
    key = ("male", 95)
    target = table_target(skeletons[key]) * [1.0, -1.0, 1.0]
    left = reach_posture(urdf_paths[key], skeletons[key], target, hand="l_palm",
                         start=standing[key])
    right = reaching[key]
    k = kin[key]
    assert abs(left.residual_m - right.residual_m) < 1e-6
    for side_a, side_b in (("l_", "r_"), ("r_", "l_")):
        for dof in ("shoulder_flexion", "shoulder_abduction", "elbow_flexion", "hip_flexion"):
            assert abs(k.joint(left.q, side_a + dof) - k.joint(right.q, side_b + dof)) < 1e-4


def test_a_held_hand_keeps_its_pose_while_the_other_reaches(kin, skeletons, urdf_paths,
                                                             standing):
    # The left hand first takes a part on the table's left; then the right one reaches to the
    # right. Unheld, the trunk's lean and twist carry the left palm away; held, it stays.
    key = ("female", 5)
    sk, urdf, k = skeletons[key], urdf_paths[key], kin[key]
    left = reach_posture(urdf, sk, table_target(sk) * [1.0, -1.0, 1.0], hand="l_palm",
                         start=standing[key])
    right_target = table_target(sk) + [0.15, -0.1, 0.0]
    free = reach_posture(urdf, sk, right_target, start=left)
    held = reach_posture(urdf, sk, right_target, start=left, hold_hands=("l_palm",))
    before = k.frame(left.q, "l_palm")
    for sol in (free, held):
        assert np.linalg.norm(k.frame(sol.q, "r_palm").translation - right_target) < 0.01
        k.assert_within_limits(sol.q)
    moved = {name: np.linalg.norm(k.frame(sol.q, "l_palm").translation - before.translation)
             for name, sol in (("free", free), ("held", held))}
    assert moved["free"] > 0.02 and moved["held"] < 2e-3, moved
    turned = pin.log3(before.rotation.T @ k.frame(held.q, "l_palm").rotation)
    assert np.degrees(np.linalg.norm(turned)) < 2.0
    with pytest.raises(InputError, match="hold_hands"):
        reach_posture(urdf, sk, right_target, start=left, hold_hands=("r_palm",))


def test_reach_is_deterministic(skeletons, urdf_paths, standing, reaching):
    key = ("female", 5)
    again = reach_posture(urdf_paths[key], skeletons[key], table_target(skeletons[key]),
                          start=standing[key], com_margin_m=COM_MARGIN_M)
    np.testing.assert_array_equal(again.q, reaching[key].q)
    assert again.iterations == reaching[key].iterations


@pytest.mark.parametrize("key", BODIES)
def test_reach_2_m_ahead_raises_with_target_and_residual(key, skeletons, urdf_paths, standing):
    z = 0.51 * skeletons[key].subject.stature_m
    with pytest.raises(ReachError) as info:
        reach_posture(urdf_paths[key], skeletons[key], [2.0, -0.2, z], start=standing[key])
    message = str(info.value)
    assert "\n" not in message
    assert f"(2.000, -0.200, {z:.3f}) m" in message
    residual = float(re.search(r"stays (\d+\.\d+) m away", message).group(1))
    # The best-effort posture leans as far as balance allows: the palm gets to about 1.2 m
    # (male p95) and 0.9 m (female p5) ahead, so 0.8-1.1 m stay.
    assert 0.6 < residual < 1.5
    assert "closer" in message


def test_reach_rejects_bad_requests(skeletons, urdf_paths, standing):
    key = ("female", 5)
    args = (urdf_paths[key], skeletons[key])
    with pytest.raises(InputError, match="hand"):
        reach_posture(*args, [0.3, 0.0, 1.0], hand="r_foot", start=standing[key])
    with pytest.raises(InputError, match="3 finite"):
        reach_posture(*args, [0.3, 0.0], start=standing[key])
    with pytest.raises(InputError, match="rotation"):
        reach_posture(*args, [0.3, 0.0, 1.0], start=standing[key],
                      target_rotation=2.0 * np.eye(3))


@pytest.mark.parametrize("key", BODIES)
def test_support_polygon_is_the_outer_sole_rectangle(key, kin, skeletons, standing):
    sk, q = skeletons[key], standing[key].q
    poly = support_polygon(sk, q, kin[key].model)
    x, y = poly[:, 0], poly[:, 1]
    area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))  # > 0: counter-clockwise
    c = np.asarray(sk.sole_corners_m["r_sole"])
    length, width = c[0, 0] - c[1, 0], c[0, 1] - c[3, 1]
    left, right = (kin[key].frame(q, f).translation for f in ("l_sole", "r_sole"))
    assert len(poly) == 4
    assert area == pytest.approx(length * (left[1] - right[1] + width), rel=1e-9)
    np.testing.assert_allclose(support_polygon(sk, q), poly, atol=1e-12)  # model built from sk


def test_a_reused_body_keeps_no_state_between_solves(kin, skeletons, urdf_paths, standing):
    # The loaded body is cached per URDF, and a reach narrows the trunk's limits on it (to
    # upright for a start leaning forward). A later reach from a start leaning back must not
    # inherit that: it equals the same reach on a fresh load, bit for bit.
    from dhm.control import posture_solver

    key = ("male", 95)
    k, sk, urdf = kin[key], skeletons[key], urdf_paths[key]
    target = [0.35, -sk.dimensions.shoulder_half_spacing_m, 1.2]

    def start_with_lumbar(angle):
        q = np.array(standing[key].q)
        q[k.model.joints[k.model.getJointId("lumbar_flexion")].idx_q] = angle
        return PostureSolution(q, standing[key].com_m, standing[key].frame_positions_m, 0.0, 0)

    back = start_with_lumbar(-0.1)
    posture_solver.cached_body.cache_clear()
    fresh = reach_posture(urdf, sk, target, start=back)
    reach_posture(urdf, sk, target, start=start_with_lumbar(0.3))
    reused = reach_posture(urdf, sk, target, start=back)
    assert posture_solver.cached_body.cache_info().hits >= 2
    np.testing.assert_array_equal(reused.q, fresh.q)


def test_a_joint_held_by_one_solve_is_free_again_in_the_next(kin, skeletons, urdf_paths,
                                                             standing):
    # A via-point solve while the other hand holds its part keeps the trunk at its start
    # angles (dhm.sim.cycle_detours). The next reach, which narrows nothing there, must find
    # the posture a fresh load finds: resetting only the joints the current solve narrowed
    # left the trunk held, and the two-handed cycle's left-hand postures changed.
    from dhm.control import posture_solver

    key = BODIES[0]
    k, sk, urdf = kin[key], skeletons[key], urdf_paths[key]
    target = table_target(sk)
    posture_solver.cached_body.cache_clear()
    fresh = reach_posture(urdf, sk, target, start=standing[key])
    held = {j: (k.joint(standing[key].q, j) - 1e-4, k.joint(standing[key].q, j) + 1e-4)
            for j in ("lumbar_flexion", "thoracic_flexion", "r_hip_flexion",
                      "l_hip_flexion", "lumbar_rotation", "thoracic_rotation",
                      "lumbar_lateral_bending", "thoracic_lateral_bending")}
    pinned = reach_posture(urdf, sk, target, start=standing[key], joint_limits=held)
    for j, (lo, hi) in held.items():
        assert lo - 1e-9 <= k.joint(pinned.q, j) <= hi + 1e-9, j
    assert np.max(np.abs(pinned.q - fresh.q)) > 1e-3  # the held joints mattered
    again = reach_posture(urdf, sk, target, start=standing[key])
    np.testing.assert_array_equal(again.q, fresh.q)


def test_a_polygons_precomputed_edges_give_its_signed_distances():
    # The reach merit tests the CoM against each support region's edges, computed once per
    # solve: the same distances as from the polygon itself, bit for bit, in and out.
    from dhm.control.support import edges_signed_distance, polygon_edges

    hexagon = np.array([[0.0, 0.0], [0.2, 0.0], [0.25, 0.1], [0.2, 0.3], [0.0, 0.3],
                        [-0.05, 0.1]])
    edges = polygon_edges(hexagon)
    points = np.random.default_rng(3).uniform(-0.2, 0.4, size=(200, 2))
    signs = set()
    for p in points:
        d = polygon_signed_distance(hexagon, p)
        signs.add(d > 0.0)
        assert edges_signed_distance(edges, p) == d
    assert signs == {True, False}
    assert polygon_signed_distance(hexagon, [0.1, 0.05]) == pytest.approx(0.05)  # the bottom edge
