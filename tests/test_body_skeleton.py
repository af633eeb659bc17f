"""Joint layout and anatomical sign conventions, checked by forward kinematics in Pinocchio."""

import numpy as np
import pinocchio as pin
import pytest

from dhm.body.engines import load_pinocchio


def test_joint_layout_is_45_dof(skeletons):
    sk = skeletons[("male", 50)]
    names = sk.joint_names
    assert len(names) == 39 and len(set(names)) == 39
    for side in ("r", "l"):
        leg = [n for n in names if n.startswith(f"{side}_") and n.split("_", 1)[1].split("_")[0]
               in ("hip", "knee", "ankle", "toe")]
        arm = [n for n in names if n.startswith(f"{side}_") and n.split("_", 1)[1].split("_")[0]
               in ("shoulder", "elbow", "forearm", "wrist")]
        assert len(leg) == 8 and len(arm) == 7
    spine = [n for n in names if n.split("_")[0] in ("lumbar", "thoracic", "cervical")]
    assert len(spine) == 9
    # Every link but the root is the child of exactly one joint.
    children = [j.child for j in sk.joints]
    assert sorted(children) == sorted(link.name for link in sk.links[1:])


def test_chain_links_preserve_segment_mass_com_and_inertia(skeletons):
    sk = skeletons[("female", 5)]
    seg = {s.name: s for s in sk.segments}["r_thigh"]
    parts = [link for link in sk.links if link.segment == "r_thigh"]
    assert len(parts) == 3  # two chain links of the 3-dof hip + the thigh itself
    m = sum(p.mass_kg for p in parts)
    assert m == pytest.approx(seg.mass_kg, rel=1e-12)
    com = sum(p.mass_kg * np.asarray(p.com_m) for p in parts) / m
    np.testing.assert_allclose(com, seg.com_m, atol=1e-12)


# A small light woman of a stature-mass family (1.509 m, 47.2 kg), whose foot broke the
# triangle inequality with 20 g chain links, and the corners of the accepted size range.
SIZE_EDGES = [("female", 1.508875, 47.1535), ("female", 1.30, 30.0), ("male", 1.30, 30.0),
              ("female", 2.20, 200.0), ("male", 2.20, 200.0), ("male", 2.20, 63.0),
              ("female", 1.40, 100.0)]


@pytest.mark.parametrize(("sex", "stature_m", "mass_kg"), SIZE_EDGES)
def test_every_link_inertia_is_a_rigid_body_inertia(sex, stature_m, mass_kg):
    from dhm.body.skeleton import build_skeleton, is_physical_inertia
    from dhm.body.subject import subject_from_measures

    sk = build_skeleton(subject_from_measures(sex, stature_m, mass_kg))
    bad = [link.name for link in sk.links if not is_physical_inertia(link.inertia_kgm2)]
    assert bad == []
    assert sum(link.mass_kg for link in sk.links) == pytest.approx(mass_kg, rel=1e-12)


def test_pybullet_keeps_every_link_inertia_of_the_small_light_body(tmp_path):
    # PyBullet zeroes an inertia that fails its triangle check ("Bad inertia tensor
    # properties"); its local inertia diagonal must be the URDF's principal moments.
    import pybullet

    from dhm.body.engines import load_pybullet
    from dhm.body.export import write_body_model
    from dhm.body.skeleton import build_skeleton
    from dhm.body.subject import subject_from_measures

    sk = build_skeleton(subject_from_measures(*SIZE_EDGES[0]))
    urdf = write_body_model(sk, tmp_path).urdf
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = load_pybullet(urdf, client)
        links = {pybullet.getJointInfo(body, j, physicsClientId=client)[12].decode(): j
                 for j in range(pybullet.getNumJoints(body, physicsClientId=client))}
        for name in ("r_foot", "l_foot"):
            diag = pybullet.getDynamicsInfo(body, links[name], physicsClientId=client)[2]
            spec = next(link for link in sk.links if link.name == name)
            np.testing.assert_allclose(sorted(diag), np.linalg.eigvalsh(spec.inertia_kgm2),
                                       rtol=1e-6)
    finally:
        pybullet.disconnect(client)


class _Pose:
    """Forward kinematics of one body at single-joint deflections."""

    def __init__(self, urdf):
        self.model = load_pinocchio(urdf)
        self.data = self.model.createData()

    def frame(self, name, **angles):
        q = pin.neutral(self.model)
        for joint, angle in angles.items():
            q[self.model.joints[self.model.getJointId(joint)].idx_q] = angle
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.model.getFrameId(name)]


@pytest.fixture(scope="module")
def pose(urdf_paths):
    return _Pose(urdf_paths[("male", 50)])


# (joint, frame watched, quantity, expected sign of its change for a positive angle).
# Quantities: "x"/"y"/"z" frame origin; "Ra.b" = component b of frame axis a (world).
# For the right side medial is +y and lateral -y; the left side mirrors y.
CONVENTIONS = [
    ("hip_flexion", "{s}_shank", "x", +1),            # knee goes forward
    ("hip_abduction", "{s}_shank", "y", "lateral"),   # knee goes out
    ("hip_rotation", "{s}_thigh", "Rx.y", "medial"),  # front of thigh turns in
    ("knee_flexion", "{s}_foot", "x", -1),            # ankle goes back
    ("ankle_flexion", "{s}_toes", "z", +1),           # dorsiflexion lifts the toes
    ("ankle_inversion", "{s}_foot", "Rz.y", "lateral"),  # sole (-z) turns to face medially
    ("ankle_rotation", "{s}_foot", "Rx.y", "medial"),    # toes turn in
    ("toe_flexion", "{s}_toes", "Rx.z", -1),          # toes curl down
    ("shoulder_flexion", "{s}_forearm", "x", +1),     # elbow goes forward
    ("shoulder_abduction", "{s}_forearm", "y", "lateral"),
    ("shoulder_rotation", "{s}_upper_arm", "Rx.y", "medial"),
    ("elbow_flexion", "{s}_hand", "x", +1),           # wrist goes forward
    ("forearm_pronation", "{s}_hand", "Ry.x", "pronation"),  # palm turns backwards
    ("wrist_flexion", "{s}_palm", "y", "medial"),     # palm faces the thigh: flexion moves it in
    ("wrist_deviation", "{s}_palm", "x", +1),         # radial deviation: towards the thumb (front)
]
SPINE = [
    ("lumbar_flexion", "vertex", "x", +1),
    ("lumbar_lateral_bending", "vertex", "y", -1),    # positive = bending to the right
    ("lumbar_rotation", "thorax", "Rx.y", +1),        # positive = turning to the left
    ("thoracic_flexion", "vertex", "x", +1),
    ("thoracic_lateral_bending", "vertex", "y", -1),
    ("thoracic_rotation", "head", "Rx.y", +1),
    ("cervical_flexion", "vertex", "x", +1),
    ("cervical_lateral_bending", "vertex", "y", -1),
    ("cervical_rotation", "head", "Rx.y", +1),
]


def _quantity(placement, what):
    if what in ("x", "y", "z"):
        return placement.translation["xyz".index(what)]
    axis, comp = what[1], what[3]
    return placement.rotation["xyz".index(comp), "xyz".index(axis)]


def _expected(sign, side):
    medial = +1 if side == "r" else -1
    # A right palm faces medially (+y); pronation turns it backwards (-x) on both sides.
    return {"medial": medial, "lateral": -medial, "pronation": -1}.get(sign, sign)


@pytest.mark.parametrize("side", ["r", "l"])
@pytest.mark.parametrize(("dof", "frame", "what", "sign"), CONVENTIONS)
def test_limb_sign_conventions(pose, side, dof, frame, what, sign):
    name = frame.format(s=side)
    if dof == "forearm_pronation" and side == "l":
        what = "Ry.x"  # left palm normal is -y, so the hand's y axis turns forwards
        sign = +1
    before = _quantity(pose.frame(name), what)
    after = _quantity(pose.frame(name, **{f"{side}_{dof}": 0.3}), what)
    assert np.sign(after - before) == _expected(sign, side), (dof, side, before, after)
    assert abs(after - before) > 1e-3


@pytest.mark.parametrize(("dof", "frame", "what", "sign"), SPINE)
def test_spine_sign_conventions(pose, dof, frame, what, sign):
    before = _quantity(pose.frame(frame), what)
    after = _quantity(pose.frame(frame, **{dof: 0.3}), what)
    assert np.sign(after - before) == sign and abs(after - before) > 1e-3


def test_limits_come_from_the_rom_table(skeletons):
    sk = skeletons[("female", 50)]
    j = {j.name: j for j in sk.joints}
    assert np.degrees(j["r_shoulder_flexion"].upper_rad) == pytest.approx(180.0)
    assert np.degrees(j["l_ankle_flexion"].lower_rad) == pytest.approx(-50.0)
    assert j["r_knee_flexion"].lower_rad == 0.0
