"""The PyBullet world the digital human stands in.

DIRECT mode, gravity -9.81 m/s^2, a ground plane with configurable friction, static workstation
boxes and meshes, parts (the inserts: rigid boxes a hand can hold, seed 001 §10 "the object is
attached to the hand") and loads on the hand: a prescribed external wrench (seed 001 §9.1) or a
virtual object acting as a spring on the hand inside its region (seed 001 §9.2). The controller
runs every ``control_dt_s`` (10 ms, as in the seed); PyBullet integrates ``physics_substeps``
steps in between and, because a PyBullet torque command lasts one step only, the torques and the
external loads are re-sent before every sub-step.

Which body links touch the ground, the ground's shape and PyBullet's constraint solver are
``WorldConfig`` settings (``dhm.sim.world_config``, chosen on measurements for issue 15).

Friction: Bullet combines the friction coefficients of the two bodies in contact by
multiplication, so the body's links get friction 1 and the ground carries the coefficient.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from dhm.body.base_frame import cross
from dhm.body.engines import EngineBridge
from dhm.body.pybullet_quiet import pb
from dhm.errors import InputError, UnknownNameError
from dhm.sim.world_config import SOLE_BOX_LINKS, WorldConfig, configure_engine, make_ground

__all__ = ["ContactPoint", "HandWrench", "VirtualSpring", "World", "WorldConfig"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class HandWrench:
    """A constant wrench applied at a frame of the body, in world axes (seed 001 §9.1).

    Attributes:
        frame: Body frame it acts at (e.g. ``r_palm``).
        force_n: Force [N], world axes.
        torque_nm: Torque [N m], world axes.
    """

    frame: str
    force_n: tuple[float, float, float]
    torque_nm: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class VirtualSpring:
    """A virtual object: a spring on a body frame inside the object's region.

    It pulls the frame to the object's centre while the frame is inside the object's box region
    (seed 001 §9.2, Fig. 8: 1000 N/m).

    Attributes:
        frame: Body frame it acts on.
        center_m: Object centre, world [m].
        half_extents_m: Half sizes of the box region, world axes [m].
        stiffness_n_m: Spring stiffness per axis [N/m].
    """

    frame: str
    center_m: tuple[float, float, float]
    half_extents_m: tuple[float, float, float]
    stiffness_n_m: tuple[float, float, float] = (1000.0, 1000.0, 1000.0)

    def force_n(self, position_m: FloatArray) -> FloatArray:
        """Spring force on the frame at ``position_m`` [N]; zero outside the region."""
        offset = np.asarray(position_m) - np.asarray(self.center_m)
        if np.any(np.abs(offset) > np.asarray(self.half_extents_m)):
            return np.zeros(3)
        return -np.asarray(self.stiffness_n_m) * offset


@dataclass
class _Part:
    """A rigid part and who holds it."""

    body: int
    mass_kg: float
    start_position_m: tuple[float, float, float]
    constraint: int | None = None  # fixing it to a hand link or to the world
    frame: str | None = None  # the body frame holding it; None: fixed where it waits or sits


@dataclass(frozen=True)
class ContactPoint:
    """One PyBullet contact point on the body (last step's values).

    Attributes:
        link: Body link in contact.
        other_body: PyBullet id of the other body.
        position_m: Contact position on the other body, world [m].
        normal_force_n: Normal force [N].
        tangential_force_n: Magnitude of the friction force [N].
    """

    link: str
    other_body: int
    position_m: tuple[float, float, float]
    normal_force_n: float
    tangential_force_n: float


@dataclass
class World:
    """A PyBullet world holding one digital human.

    Attributes:
        config: Simulation settings.
        client_id: PyBullet client (DIRECT).
        ground: Ground body id.
        human: The body in both engines, once added.
        loads: External wrenches and virtual objects acting on the body.
        time_s: Simulated time [s].
        parts: The parts by name (:meth:`add_part`).
    """

    config: WorldConfig = field(default_factory=WorldConfig)
    client_id: int = -1
    ground: int = -1
    human: EngineBridge | None = None
    loads: list[HandWrench | VirtualSpring] = field(default_factory=list)
    time_s: float = 0.0
    _link_index: dict[str, int] = field(default_factory=dict)
    _frame_link: dict[str, tuple[int, FloatArray]] = field(default_factory=dict)
    _torque_indices: list[int] = field(default_factory=list)
    parts: dict[str, _Part] = field(default_factory=dict)
    _internal_stepping: bool = False

    def __post_init__(self) -> None:
        c = self.client_id = pb.connect(pb.DIRECT)
        pb.setGravity(0.0, 0.0, -self.config.gravity_m_s2, physicsClientId=c)
        configure_engine(self.config, c)
        self.ground = make_ground(self.config.ground_shape, c)
        pb.changeDynamics(self.ground, -1, lateralFriction=self.config.ground_friction,
                          physicsClientId=c)

    def close(self) -> None:
        """Disconnect from PyBullet."""
        if self.client_id >= 0:
            pb.disconnect(self.client_id)
            self.client_id = -1

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def add_human(self, urdf_path: Path, q: FloatArray) -> EngineBridge:
        """Load the body and set it at configuration ``q`` (Pinocchio layout), at rest.

        The caller chooses ``q`` with the soles on z = 0 (see ``dhm.control.posture``), so the
        feet touch the ground without penetrating it.
        """
        c = self.client_id
        bridge = EngineBridge(urdf_path, c)
        bridge.write_state(np.asarray(q, dtype=float), np.zeros(bridge.model.nv))
        n = pb.getNumJoints(bridge.body, physicsClientId=c)
        self._link_index = {pb.getJointInfo(bridge.body, i, physicsClientId=c)[12].decode(): i
                            for i in range(n)}
        for i in range(-1, n):
            pb.changeDynamics(bridge.body, i, lateralFriction=1.0, physicsClientId=c)
        if self.config.ground_links == "soles":
            for name, i in [("pelvis", -1), *self._link_index.items()]:
                if name not in SOLE_BOX_LINKS:
                    pb.setCollisionFilterPair(self.ground, bridge.body, -1, i, 0,
                                              physicsClientId=c)
        # Frames are massless fixed links; loads go to the massive parent link at the frame's
        # position, which is the same physics.
        model = bridge.model
        for frame in model.frames:
            if frame.name in self._link_index and frame.parentJoint > 0:
                parent_link = model.frames[frame.parentFrame].name
                if parent_link in self._link_index:
                    self._frame_link[frame.name] = (self._link_index[parent_link],
                                                    np.asarray(frame.placement.translation))
        self._torque_indices = list(bridge.joints.pybullet_index)
        self.human = bridge
        return bridge

    def link_index(self, link: str) -> int:
        """PyBullet link index of a body link."""
        try:
            return self._link_index[link]
        except KeyError as exc:
            raise UnknownNameError(f"the body has no link {link!r}") from exc

    def add_box(self, center_m: Sequence[float], half_extents_m: Sequence[float],
                friction: float = 0.5, rpy_deg: Sequence[float] = (0.0, 0.0, 0.0)) -> int:
        """A static box (table, panel), rotated by roll-pitch-yaw [deg]; returns its body id."""
        c = self.client_id
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(half_extents_m),
                                        physicsClientId=c)
        orientation = pb.getQuaternionFromEuler([math.radians(a) for a in rpy_deg])
        body = pb.createMultiBody(0.0, shape, basePosition=list(center_m),
                                  baseOrientation=orientation, physicsClientId=c)
        pb.changeDynamics(body, -1, lateralFriction=friction, physicsClientId=c)
        return body

    def add_mesh(self, mesh_path: Path, position_m: Sequence[float],
                 rpy_deg: Sequence[float] = (0.0, 0.0, 0.0), scale: float = 1.0) -> int:
        """A static triangle mesh (OBJ/STL), used as is (concave allowed); returns its body id."""
        c = self.client_id
        quaternion_xyzw = pb.getQuaternionFromEuler([math.radians(a) for a in rpy_deg])
        shape = pb.createCollisionShape(pb.GEOM_MESH, fileName=str(mesh_path),
                                        meshScale=[scale] * 3,
                                        flags=pb.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=c)
        if shape < 0:
            raise InputError(f"{mesh_path}: PyBullet cannot load this mesh")
        return pb.createMultiBody(0.0, shape, basePosition=list(position_m),
                                  baseOrientation=list(quaternion_xyzw), physicsClientId=c)

    def add_part(self, name: str, half_extents_m: Sequence[float], mass_kg: float,
                 position_m: Sequence[float], ignore: Sequence[int] = (),
                 friction: float = 0.5) -> int:
        """A rigid box (an insert) waiting at ``position_m``; returns its body id.

        Until a hand takes it (:meth:`hold_parts`) it is fixed where it waits (a part in its
        feeder or on the table, not a loose body that could slide away before the grasp). It
        never collides with the body: the hand model has no fingers to close on it, and a held
        part sits where the fingers would be. Nor with the bodies in ``ignore`` (the panel it is
        clipped into: the clip's spring stands for that contact). Add the body first.

        Raises:
            InputError: A duplicate name, or a non-positive size or mass (PyBullet makes a
                massless body static: held, it would anchor the hand).
        """
        assert self.human is not None, "add the body before its parts"
        if name in self.parts:
            raise InputError(f"a part named {name!r} exists already")
        if not mass_kg > 0.0 or min(half_extents_m) <= 0.0:
            raise InputError(f"part {name!r} needs a positive mass and size, got {mass_kg} kg, "
                             f"{tuple(half_extents_m)} m")
        c = self.client_id
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(half_extents_m),
                                        physicsClientId=c)
        body = pb.createMultiBody(float(mass_kg), shape, basePosition=list(position_m),
                                  physicsClientId=c)
        pb.changeDynamics(body, -1, lateralFriction=friction, physicsClientId=c)
        for link in range(-1, pb.getNumJoints(self.human.body, physicsClientId=c)):
            pb.setCollisionFilterPair(body, self.human.body, -1, link, 0, physicsClientId=c)
        for other in ignore:
            pb.setCollisionFilterPair(body, other, -1, -1, 0, physicsClientId=c)
        part = _Part(body, float(mass_kg),
                     (float(position_m[0]), float(position_m[1]), float(position_m[2])))
        self._fix_part(part, None)
        self.parts[name] = part
        return body

    def hold_parts(self, held: Mapping[str, str]) -> None:
        """Parts held now, by the body frame holding each (e.g. ``{"clip_a": "r_palm"}``).

        A part newly listed is fixed rigidly to that frame's link where it is now, so the hand
        carries it and its weight (and inertia) load the hand through the fixture. A held part
        no longer listed is seated: fixed to the world where it is (clipped into the panel or
        put down).

        Raises:
            InputError: An unknown part or frame.
        """
        for name in held:
            if name not in self.parts:
                raise UnknownNameError(f"no part named {name!r}")
        for name, part in self.parts.items():
            if held.get(name) != part.frame:
                self._fix_part(part, held.get(name))

    def _fix_part(self, part: _Part, frame: str | None) -> None:
        """Fix ``part`` at its current pose to ``frame``'s link, or to the world (None)."""
        assert self.human is not None
        c = self.client_id
        if part.constraint is not None:
            pb.removeConstraint(part.constraint, physicsClientId=c)
        position, orientation = pb.getBasePositionAndOrientation(part.body, physicsClientId=c)
        if frame is None:
            part.constraint = pb.createConstraint(part.body, -1, -1, -1, pb.JOINT_FIXED,
                                                  [0, 0, 0], [0, 0, 0], position,
                                                  childFrameOrientation=orientation,
                                                  physicsClientId=c)
        else:
            link = self._link_of(frame, "to hold a part")[0]
            state = pb.getLinkState(self.human.body, link, computeForwardKinematics=True,
                                    physicsClientId=c)
            # Constraint frames are relative to the link's centre-of-mass frame.
            inv_position, inv_orientation = pb.invertTransform(state[0], state[1])
            rel_position, rel_orientation = pb.multiplyTransforms(
                inv_position, inv_orientation, position, orientation)
            part.constraint = pb.createConstraint(self.human.body, link, part.body, -1,
                                                  pb.JOINT_FIXED, [0, 0, 0], rel_position,
                                                  [0, 0, 0], rel_orientation,
                                                  physicsClientId=c)
        pb.changeConstraint(part.constraint, maxForce=1e4, physicsClientId=c)
        part.frame = frame

    def part_position_m(self, name: str) -> FloatArray:
        """A part's centre, world [m]."""
        position, _ = pb.getBasePositionAndOrientation(self.parts[name].body,
                                                       physicsClientId=self.client_id)
        return np.asarray(position)

    def _reset_parts(self) -> None:
        c = self.client_id
        for part in self.parts.values():
            if part.constraint is not None:
                pb.removeConstraint(part.constraint, physicsClientId=c)
            part.constraint = None
            pb.resetBasePositionAndOrientation(part.body, part.start_position_m, (0, 0, 0, 1),
                                               physicsClientId=c)
            pb.resetBaseVelocity(part.body, (0, 0, 0), (0, 0, 0), physicsClientId=c)
            self._fix_part(part, None)

    def add_load(self, load: HandWrench | VirtualSpring) -> None:
        """Apply a wrench or a virtual object to a body frame from now on."""
        self._link_of(load.frame, "for a hand load")
        self.loads.append(load)

    def _link_of(self, frame: str, what: str) -> tuple[int, FloatArray]:
        """The massive link carrying a body frame and the frame's offset in it [m].

        Frames are massless fixed links; loads and held parts go to their massive parent.

        Raises:
            InputError: The body has no such frame (``what`` says what it was wanted for).
        """
        if frame in self._frame_link:
            return self._frame_link[frame]
        if frame in self._link_index:
            return self._link_index[frame], np.zeros(3)
        raise UnknownNameError(f"the body has no frame {frame!r} {what}")

    def frame_position_m(self, frame: str) -> FloatArray:
        """World position of a body frame, as PyBullet has it now [m]."""
        assert self.human is not None
        link, offset = self._link_of(frame, "to locate")
        state = pb.getLinkState(self.human.body, link, computeForwardKinematics=True,
                                physicsClientId=self.client_id)
        rot = np.asarray(pb.getMatrixFromQuaternion(state[5])).reshape(3, 3)
        return np.asarray(state[4]) + rot @ offset

    def interaction_wrench(self, frame: str) -> FloatArray:
        """Wrench the loads apply at ``frame`` now: [force N; moment N m about it], world axes.

        A part held at ``frame`` counts by its weight, at its centre.
        """
        out = np.zeros(6)
        for name, part in self.parts.items():
            if part.frame == frame:
                weight = np.array([0.0, 0.0, -part.mass_kg * self.config.gravity_m_s2])
                arm = self.part_position_m(name) - self.frame_position_m(frame)
                out += np.concatenate([weight, cross(arm, weight)])
        for load in self.loads:
            if load.frame != frame:
                continue
            if isinstance(load, HandWrench):
                out += np.concatenate([load.force_n, load.torque_nm])
            else:
                out[0:3] += load.force_n(self.frame_position_m(frame))
        return out

    def reset_human(self, q: FloatArray) -> None:
        """Put the body back at ``q`` at rest, every part back where it waits (a new trial)."""
        assert self.human is not None
        self.human.write_state(np.asarray(q, dtype=float), np.zeros(self.human.model.nv))
        self._reset_parts()
        self.time_s = 0.0

    def _apply_loads(self) -> None:
        assert self.human is not None
        c, body = self.client_id, self.human.body
        for load in self.loads:
            link = self._link_of(load.frame, "for a hand load")[0]
            position = self.frame_position_m(load.frame)
            if isinstance(load, HandWrench):
                force, torque = np.asarray(load.force_n), np.asarray(load.torque_nm)
            else:
                force, torque = load.force_n(position), np.zeros(3)
            if np.any(force):
                pb.applyExternalForce(body, link, force.tolist(), position.tolist(),
                                      pb.WORLD_FRAME, physicsClientId=c)
            if np.any(torque):
                pb.applyExternalTorque(body, link, torque.tolist(), pb.WORLD_FRAME,
                                       physicsClientId=c)

    def _set_stepping(self, internal: bool) -> None:
        """Sub-steps made by PyBullet in one call (``internal``) or one call per sub-step."""
        if internal != self._internal_stepping:
            cfg = self.config
            pb.setPhysicsEngineParameter(
                fixedTimeStep=cfg.control_dt_s if internal else cfg.physics_dt_s,
                numSubSteps=cfg.physics_substeps if internal else 0,
                physicsClientId=self.client_id)
            self._internal_stepping = internal

    def step(self, joint_torques_nm: FloatArray) -> None:
        """Advance one control period with constant joint torques (39, Pinocchio joint order).

        Torques and loads are sent again before every physics sub-step (with no load and
        ``WorldConfig.internal_substeps``, PyBullet makes the sub-steps in one call).
        """
        assert self.human is not None
        c, body = self.client_id, self.human.body
        forces = np.asarray(joint_torques_nm, dtype=float).tolist()
        internal = self.config.internal_substeps and not self.loads
        self._set_stepping(internal)
        for _ in range(1 if internal else self.config.physics_substeps):
            pb.setJointMotorControlArray(body, self._torque_indices, pb.TORQUE_CONTROL,
                                         forces=forces, physicsClientId=c)
            if self.loads:
                self._apply_loads()
            pb.stepSimulation(physicsClientId=c)
        self.time_s += self.config.control_dt_s

    def contacts(self) -> tuple[ContactPoint, ...]:
        """Every contact point on the body after the last physics step.

        PyBullet reports a contact force as the last sub-step's impulse over its
        ``fixedTimeStep``; with internal sub-steps that is the control period, so the forces
        are scaled back by the sub-step count (tested: the normal forces carry the weight).
        """
        assert self.human is not None
        names = {i: n for n, i in self._link_index.items()}
        scale = float(self.config.physics_substeps) if self._internal_stepping else 1.0
        out = []
        for cp in pb.getContactPoints(bodyA=self.human.body, physicsClientId=self.client_id):
            friction = scale * float(np.hypot(cp[10], cp[12]))
            out.append(ContactPoint(names.get(cp[3], "pelvis"), cp[2], tuple(cp[6]),
                                    scale * cp[9], friction))
        return tuple(out)
