"""The 45-dof joint layout: 6 root dof (free flyer at the pelvis) and 39 named revolute joints.

Layout (seed 001 §4.1: 8 dof per leg, 7 per arm; here 9 for the spine, neck and head):

- each leg: hip flexion, abduction, rotation; knee flexion; ankle flexion, inversion, rotation;
  toe flexion;
- each arm: shoulder flexion, abduction, rotation; elbow flexion; forearm pronation; wrist
  flexion, deviation;
- spine: lumbar (at the de Leva OMPH boundary, pelvis-abdomen), thoracic (XYPH boundary,
  abdomen-thorax) and cervical (SUPR level, thorax-head) joints, each flexion, lateral bending,
  axial rotation.

Sign conventions (anatomical, the ones OCRA and ISO 11226 thresholds read): flexion, abduction,
internal rotation, dorsiflexion (ankle), inversion, pronation and radial deviation are positive;
for the spine and neck, flexion, lateral bending to the right and axial rotation to the left are
positive. Zero is the neutral standing posture: upright, arms hanging with the palms facing the
thighs (forearm mid-prone), feet flat, straight ahead, under the hips. Each multi-dof joint is a
chain of revolutes in the order listed, joined by light chain links.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, NamedTuple, get_args

import numpy as np
import numpy.typing as npt

from dhm.body.segments import (
    PALM_CENTRE_FRACTION,
    BodyDimensions,
    Mat3,
    Segment,
    Vec3,
    body_dimensions,
    compute_segments,
    point_mass_inertia,
)
from dhm.body.strength import JointStrength, effort_limit_nm, joint_strengths
from dhm.body.subject import Subject
from dhm.body.tables import RangeOfMotion, ranges_of_motion
from dhm.errors import BodyModelError

#: Mass and inertia of each chain link between the revolutes of one anatomical joint. PyBullet's
#: articulated-body solver needs non-zero inertia there; the mass is taken from the distal
#: segment so the body mass and each segment's CoM and inertia stay exact.
CHAIN_LINK_MASS_KG = 0.02
CHAIN_LINK_RADIUS_M = 0.02
#: Joint speed bound written to the URDF [rad/s] (assumption: above voluntary human joint speeds
#: in work tasks; the controller, not the URDF, is meant to keep motions human-like).
JOINT_VELOCITY_LIMIT_RAD_S = 20.0

_X, _Y, _Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)


def _neg(v: Vec3) -> Vec3:
    return (-v[0], -v[1], -v[2])


# Joint axis of each dof for the right side, and whether the left side mirrors it. Derived from
# the convention above with the neutral posture: e.g. the right thigh hangs along -z, and
# abduction must move it to -y, which a rotation about -x does; the left side needs +x.
_RIGHT_AXIS: dict[str, tuple[Vec3, bool]] = {
    "hip_flexion": (_neg(_Y), False),
    "hip_abduction": (_neg(_X), True),
    "hip_rotation": (_Z, True),
    "knee_flexion": (_Y, False),
    "ankle_flexion": (_neg(_Y), False),
    "ankle_inversion": (_X, True),
    "ankle_rotation": (_Z, True),
    "toe_flexion": (_Y, False),
    "shoulder_flexion": (_neg(_Y), False),
    "shoulder_abduction": (_neg(_X), True),
    "shoulder_rotation": (_Z, True),
    "elbow_flexion": (_neg(_Y), False),
    "forearm_pronation": (_Z, True),
    "wrist_flexion": (_X, True),
    "wrist_deviation": (_neg(_Y), False),
}
_SPINE_AXIS: dict[str, Vec3] = {"flexion": _Y, "lateral_bending": _X, "rotation": _Z}

# (dofs in chain order, parent segment, child segment); "{s}" is the side prefix.
_LEG = (
    (("hip_flexion", "hip_abduction", "hip_rotation"), "pelvis", "{s}_thigh"),
    (("knee_flexion",), "{s}_thigh", "{s}_shank"),
    (("ankle_flexion", "ankle_inversion", "ankle_rotation"), "{s}_shank", "{s}_foot"),
    (("toe_flexion",), "{s}_foot", "{s}_toes"),
)
_ARM = (
    (("shoulder_flexion", "shoulder_abduction", "shoulder_rotation"), "thorax", "{s}_upper_arm"),
    (("elbow_flexion", "forearm_pronation"), "{s}_upper_arm", "{s}_forearm"),
    (("wrist_flexion", "wrist_deviation"), "{s}_forearm", "{s}_hand"),
)
_SPINE = (
    ("lumbar", "pelvis", "abdomen"),
    ("thoracic", "abdomen", "thorax"),
    ("cervical", "thorax", "head"),
)
SIDES: tuple[tuple[str, str], ...] = (("r", "right"), ("l", "left"))
#: The joint groups of :attr:`JointSpec.group` (the free-flyer root is no JointSpec).
JointGroup = Literal["trunk", "neck", "right_arm", "left_arm", "right_leg", "left_leg"]
JOINT_GROUPS: tuple[JointGroup, ...] = get_args(JointGroup)
_SPINE_GROUP: dict[str, JointGroup] = {"lumbar": "trunk", "thoracic": "trunk",
                                       "cervical": "neck"}
_LIMB_GROUPS: dict[str, tuple[JointGroup, JointGroup]] = {"r": ("right_leg", "right_arm"),
                                                         "l": ("left_leg", "left_arm")}


@dataclass(frozen=True)
class JointSpec:
    """One revolute joint.

    Attributes:
        name: Joint name, e.g. ``r_hip_flexion`` (side prefix ``r_``/``l_``; none for the spine).
        dof: Side-free dof name, the key of the range-of-motion and strength tables.
        parent: Parent link name.
        child: Child link name.
        origin_m: Child frame origin in the parent frame [m] (the frames are parallel at q = 0).
        axis: Unit rotation axis in the child frame; a positive angle is ``positive_motion``.
        positive_motion: The anatomical motion a positive angle means.
        lower_rad: Lower joint limit [rad].
        upper_rad: Upper joint limit [rad].
        rom_source: Source of the limits.
        rom_verified: False when the limits are assumed or weakly sourced.
        effort_nm: Effort bound written to the URDF [N m].
        effort_from: The dof whose strength rows gave ``effort_nm``.
        group: The body part the joint moves (:data:`JOINT_GROUPS`): ``trunk`` (lumbar and
            thoracic joints), ``neck`` (cervical), ``right_arm``/``left_arm`` (shoulder to
            wrist), ``right_leg``/``left_leg`` (hip to toes).
    """

    name: str
    dof: str
    parent: str
    child: str
    origin_m: Vec3
    axis: Vec3
    positive_motion: str
    lower_rad: float
    upper_rad: float
    rom_source: str
    rom_verified: bool
    effort_nm: float
    effort_from: str
    group: JointGroup


@dataclass(frozen=True)
class LinkSpec:
    """One rigid link of the multibody.

    Attributes:
        name: Link name (a segment name, or ``<joint>_link`` for a chain link).
        segment: The anatomical segment the link belongs to (a chain link belongs to the
            segment distal to it, whose mass budget it shares).
        mass_kg: Link mass [kg].
        com_m: CoM in the link frame [m].
        inertia_kgm2: Inertia about the CoM in the link frame [kg m^2].
    """

    name: str
    segment: str
    mass_kg: float
    com_m: Vec3
    inertia_kgm2: Mat3


@dataclass(frozen=True)
class FrameSpec:
    """A massless frame fixed to a link (hand palm centre, sole centre, vertex).

    Attributes:
        name: Frame name.
        parent: Link it is fixed to.
        origin_m: Origin in the parent link frame [m]; axes parallel to the link frame.
    """

    name: str
    parent: str
    origin_m: Vec3


@dataclass(frozen=True)
class Skeleton:
    """The complete multibody: links, joints and frames in tree order.

    Attributes:
        subject: Who it was built for.
        dimensions: The scaled lengths it was assembled from.
        segments: The 18 anatomical segments with their de Leva inertial parameters.
        links: All links, root (``pelvis``) first.
        joints: The 39 revolute joints, parents before children.
        frames: Palm, sole and vertex frames.
        sole_corners_m: Per sole frame, its four corner points in that frame [m], counter-
            clockwise seen from above starting front-left.
        neutral_base_position_m: Pelvis frame position that puts the soles on z = 0 [m].
    """

    subject: Subject
    dimensions: BodyDimensions
    segments: tuple[Segment, ...]
    links: tuple[LinkSpec, ...]
    joints: tuple[JointSpec, ...]
    frames: tuple[FrameSpec, ...]
    sole_corners_m: dict[str, tuple[Vec3, Vec3, Vec3, Vec3]]
    neutral_base_position_m: Vec3

    @property
    def joint_names(self) -> tuple[str, ...]:
        """The 39 joint names in tree order."""
        return tuple(j.name for j in self.joints)

    def arm_joint_names(self, side: str) -> frozenset[str]:
        """The joints of the ``"r"`` or ``"l"`` arm (shoulder to wrist), from their group."""
        group = "right_arm" if side == "r" else "left_arm"
        return frozenset(j.name for j in self.joints if j.group == group)

    @property
    def mass_kg(self) -> float:
        """Sum of the link masses [kg]."""
        return sum(link.mass_kg for link in self.links)


def _chain_link_inertia(mass_kg: float = CHAIN_LINK_MASS_KG) -> npt.NDArray[np.float64]:
    return np.eye(3) * 0.4 * mass_kg * CHAIN_LINK_RADIUS_M**2


def is_physical_inertia(inertia_kgm2: npt.ArrayLike, rtol: float = 1e-9) -> bool:
    """Positive principal moments that satisfy the triangle inequality (a rigid body's).

    PyBullet replaces a tensor that fails this with zero inertia ("Bad inertia tensor
    properties"), so Pinocchio and PyBullet would then simulate different bodies.
    """
    moments = np.linalg.eigvalsh(np.asarray(inertia_kgm2, dtype=float))
    return bool(moments[0] > 0.0
                and moments[0] + moments[1] >= moments[2] * (1.0 + rtol))


def _link_from_segment(seg: Segment, n_chain_links: int,
                       chain_mass_kg: float = CHAIN_LINK_MASS_KG) -> LinkSpec:
    """The segment's own link once ``n_chain_links`` chain links (at its origin) took mass."""
    m = seg.mass_kg - n_chain_links * chain_mass_kg
    if m <= 0.5 * seg.mass_kg:
        raise BodyModelError(f"segment {seg.name} too light for {n_chain_links} chain links")
    c = np.asarray(seg.com_m)
    c_link = seg.mass_kg * c / m  # chain links sit at the origin
    inertia = (
        np.asarray(seg.inertia_kgm2)
        - n_chain_links * (_chain_link_inertia(chain_mass_kg)
                           + point_mass_inertia(chain_mass_kg, c))
        - point_mass_inertia(m, c_link - c)
    )
    if not is_physical_inertia(inertia):
        raise BodyModelError(f"segment {seg.name}: chain links leave no rigid-body inertia")
    return LinkSpec(seg.name, seg.name, m, tuple(c_link.tolist()),  # type: ignore[arg-type]
                    tuple(tuple(r) for r in inertia.tolist()))  # type: ignore[arg-type]


def _chain_mass_kg(seg: Segment, n_chain_links: int) -> float:
    """Mass of each chain link before ``seg``, so that what is left of ``seg`` is rigid.

    The default, halved until ``seg``'s remaining inertia is a rigid body's. Taking the
    default 20 g links out of a small, light foot (a 1.51 m, 47 kg woman) broke the triangle
    inequality of what was left by 0.4 %, and PyBullet zeroed the foot's inertia.
    """
    mass = CHAIN_LINK_MASS_KG
    for _ in range(6):
        try:
            _link_from_segment(seg, n_chain_links, mass)
            return mass
        except BodyModelError:
            mass *= 0.5
    raise BodyModelError(f"segment {seg.name}: no chain link mass leaves a rigid-body inertia")


class _NamedDof(NamedTuple):
    """One revolute of a joint chain.

    Attributes:
        name: Joint name (side prefix included).
        dof: Side-free dof name.
        axis: Unit rotation axis in the child frame (mirrored for the left side where needed).
    """

    name: str
    dof: str
    axis: Vec3


class _JointChain(NamedTuple):
    """The revolutes of one anatomical joint, from ``parent`` to ``child`` segment.

    Attributes:
        dofs: The revolutes in chain order.
        parent: Parent segment name.
        child: Child segment name.
        group: The body part the joints move.
    """

    dofs: tuple[_NamedDof, ...]
    parent: str
    child: str
    group: JointGroup


class _ChainParts(NamedTuple):
    """Joints and chain links of every joint chain, with each child segment's mass budget.

    Attributes:
        joints: The revolute joints, parents before children.
        chain_links: The light links between the revolutes of one joint.
        n_chain: Per child segment, how many chain links precede it.
        chain_mass_kg: Per child segment, the mass of each of its chain links [kg].
    """

    joints: list[JointSpec]
    chain_links: list[LinkSpec]
    n_chain: dict[str, int]
    chain_mass_kg: dict[str, float]


def _joint_chains() -> list[_JointChain]:
    """Spine chains, then per side the leg and arm chains, with side-resolved names and axes."""
    chains: list[_JointChain] = []
    for prefix, parent, child in _SPINE:
        chains.append(_JointChain(tuple(_NamedDof(f"{prefix}_{k}", f"{prefix}_{k}", v)
                                        for k, v in _SPINE_AXIS.items()), parent, child,
                                  _SPINE_GROUP[prefix]))
    for side, _ in SIDES:
        leg, arm = _LIMB_GROUPS[side]
        for (dofs, parent, child), group in [(c, leg) for c in _LEG] + [(c, arm) for c in _ARM]:
            named = []
            for dof in dofs:
                axis, mirrored = _RIGHT_AXIS[dof]
                if side == "l" and mirrored:
                    axis = _neg(axis)
                named.append(_NamedDof(f"{side}_{dof}", dof, axis))
            chains.append(_JointChain(tuple(named), parent.format(s=side),
                                      child.format(s=side), group))
    return chains


def _joint_spec(named: _NamedDof, parent: str, child: str, origin: Vec3, group: JointGroup,
                rom: dict[str, RangeOfMotion],
                strengths: tuple[JointStrength, ...]) -> JointSpec:
    """One joint with its range of motion (joint_rom.csv) and effort bound (strength tables).

    Raises:
        BodyModelError: A table lacks the dof's range of motion or strength.
    """
    if named.dof not in rom:
        raise BodyModelError(f"joint_rom.csv has no range of motion for dof {named.dof!r}")
    try:
        effort, effort_from = effort_limit_nm(strengths, named.dof)
    except KeyError:
        raise BodyModelError(
            f"max_joint_torque.csv has no strength for dof {named.dof!r} or its proxy"
        ) from None
    r = rom[named.dof]
    return JointSpec(
        name=named.name, dof=named.dof, parent=parent, child=child, origin_m=origin,
        axis=named.axis, positive_motion=r.positive_motion,
        lower_rad=r.lower_rad, upper_rad=r.upper_rad, rom_source=r.source,
        rom_verified=r.verified, effort_nm=effort, effort_from=effort_from, group=group,
    )


def _chain_parts(segments: dict[str, Segment], subject: Subject) -> _ChainParts:
    """Every joint chain's revolutes and, between them, chain links taking the child's mass.

    The first revolute of a chain sits at the child segment's origin; the others coincide
    with it.

    Raises:
        BodyModelError: A table lacks a dof, or a segment is too light for its chain links.
    """
    rom = ranges_of_motion()
    strengths = joint_strengths(subject)
    joints: list[JointSpec] = []
    chain_links: list[LinkSpec] = []
    n_chain: dict[str, int] = {}
    chain_mass: dict[str, float] = {}
    for named, parent, child, group in _joint_chains():
        origin = tuple(np.subtract(segments[child].origin_m, segments[parent].origin_m).tolist())
        n_chain[child] = len(named) - 1
        chain_mass[child] = _chain_mass_kg(segments[child], n_chain[child])
        link_parent = parent
        for i, dof in enumerate(named):
            last = i == len(named) - 1
            link_child = child if last else f"{dof.name}_link"
            joints.append(_joint_spec(
                dof, link_parent, link_child,
                origin if i == 0 else (0.0, 0.0, 0.0),  # type: ignore[arg-type]
                group, rom, strengths))
            if not last:
                inertia = _chain_link_inertia(chain_mass[child])
                chain_links.append(LinkSpec(link_child, child, chain_mass[child],
                                            (0.0, 0.0, 0.0),
                                            tuple(tuple(r) for r in inertia.tolist())))  # type: ignore[arg-type]
            link_parent = link_child
    return _ChainParts(joints, chain_links, n_chain, chain_mass)


def _links_in_tree_order(segments: dict[str, Segment], parts: _ChainParts) -> list[LinkSpec]:
    """All links, each segment's chain links right before the segment's own link."""
    links: list[LinkSpec] = []
    for seg in segments.values():
        links.extend(cl for cl in parts.chain_links if cl.segment == seg.name)
        links.append(_link_from_segment(seg, parts.n_chain.get(seg.name, 0),
                                        parts.chain_mass_kg.get(seg.name, CHAIN_LINK_MASS_KG)))
    return links


class _Frames(NamedTuple):
    """The massless frames and the sole rectangles.

    Attributes:
        frames: Vertex, then per side palm and sole frames.
        sole_corners_m: Per sole frame, its four corners in that frame [m].
    """

    frames: list[FrameSpec]
    sole_corners_m: dict[str, tuple[Vec3, Vec3, Vec3, Vec3]]


def _frames(dims: BodyDimensions) -> _Frames:
    """Vertex, palm-centre and sole-centre frames; soles span heel to MTP, foot-wide."""
    half_len = 0.5 * (dims.mtp_x_m - dims.heel_x_m)
    half_w = 0.5 * dims.foot_width_m
    frames = [FrameSpec("vertex", "head", (0.0, 0.0, dims.head_neck_m))]
    corners: dict[str, tuple[Vec3, Vec3, Vec3, Vec3]] = {}
    for side, _ in SIDES:
        frames.append(FrameSpec(f"{side}_palm", f"{side}_hand",
                                (0.0, 0.0, -PALM_CENTRE_FRACTION * dims.hand_m)))
        frames.append(FrameSpec(f"{side}_sole", f"{side}_foot",
                                (0.5 * (dims.mtp_x_m + dims.heel_x_m), 0.0,
                                 -dims.ankle_height_m)))
        corners[f"{side}_sole"] = (
            (half_len, half_w, 0.0), (-half_len, half_w, 0.0),
            (-half_len, -half_w, 0.0), (half_len, -half_w, 0.0),
        )
    return _Frames(frames, corners)


def build_skeleton(subject: Subject) -> Skeleton:
    """Assemble the 45-dof multibody of ``subject`` from its segments and the tables.

    Raises:
        BodyModelError: A table lacks a joint's range of motion or strength.
    """
    dims = body_dimensions(subject)
    segments = {s.name: s for s in compute_segments(subject)}
    parts = _chain_parts(segments, subject)
    links = _links_in_tree_order(segments, parts)
    frames = _frames(dims)
    return Skeleton(
        subject=subject, dimensions=dims, segments=tuple(segments.values()),
        links=tuple(links), joints=tuple(parts.joints), frames=tuple(frames.frames),
        sole_corners_m=frames.sole_corners_m,
        neutral_base_position_m=segments["pelvis"].origin_m,
    )
