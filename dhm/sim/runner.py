"""Run the controller in the world: a motion plan drives the task references, a trace records.

A :class:`MotionPlan` moves every task reference together between a start and an end posture
(both from the posture solver): the hand follows its minimum-jerk SE(3) path from the planner,
and the posture, CoM, torso and head references follow the same minimum-jerk time profile
``s(t) = 10 tau^3 - 15 tau^4 + 6 tau^5`` (seed 001 §6), so the whole body agrees with the hand.
With two working hands, a plan moves one of them; the other's reference is its pose in the
reference posture (solved to hold it), so it stays where it was. A movement through via-points
can carry a posture at each (``MotionPlan.via``): the body's references then follow the
minimum-jerk path through them in the tangent space at the start posture, with the hand path's
passage times (seed 001 §6), so the arm, and the hand orientation read from it, agree with the
hand path where it bends.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from dhm.control.controller import ControlStep, WholeBodyController
from dhm.errors import BodyFellError, InputError, SimulationError
from dhm.planning import HandTrajectory, PiecewiseQuintic, minimum_jerk_via_points
from dhm.sim.world import World

FloatArray = npt.NDArray[np.float64]
SOLE_LINKS = frozenset({"r_foot", "l_foot", "r_toes", "l_toes"})
#: Contacts carrying less than this fraction of body weight are left out of the friction check:
#: a toe tip skimming the ground at about 1 N shows saturated friction (ratio = mu) while the
#: soles do not move; slip is judged by the sole displacement (``Trace.soles_m``) as well.
LOADED_CONTACT_FRACTION = 0.01
#: A CoM height drop that means the body has fallen [m].
FALL_DROP_M = 0.25


def minimum_jerk_profile(tau: float) -> tuple[float, float, float]:
    """``s, ds/dtau, d2s/dtau2`` of the normalised quintic (Flash & Hogan 1985), clamped."""
    t = min(max(tau, 0.0), 1.0)
    s = t**3 * (10.0 - 15.0 * t + 6.0 * t * t)
    ds = 30.0 * t * t * (1.0 - t) ** 2
    dds = 60.0 * t * (1.0 - t) * (1.0 - 2.0 * t)
    return s, ds, dds


@dataclass(frozen=True, eq=False)
class PoseTargets:
    """CoM, torso and head targets of one posture (from the Pinocchio state at rest).

    Attributes:
        q: Configuration.
        com_m: CoM [m].
        torso_rotation: Torso frame orientation.
        head_rotation: Head frame orientation.
    """

    q: FloatArray
    com_m: FloatArray
    torso_rotation: FloatArray
    head_rotation: FloatArray

    @classmethod
    def of(cls, controller: WholeBodyController, q: FloatArray) -> PoseTargets:
        """The targets of configuration ``q``."""
        state = controller.state(q, np.zeros(controller.model.nv))
        cfg = controller.config
        return cls(np.asarray(q, dtype=float), state.com_m,
                   state.frames[cfg.torso_frame].rotation, state.frames[cfg.head_frame].rotation)


class BodyReference(NamedTuple):
    """The whole-body references of a motion plan at one time.

    Attributes:
        q: Posture reference (Pinocchio configuration).
        v: Its velocity (nv) [rad/s, m/s].
        a: Its acceleration (nv).
        com_m: CoM reference [m]; ``com_velocity`` [m/s], ``com_acceleration`` [m/s^2].
        torso: Torso orientation, angular velocity [rad/s] and acceleration, world axes.
        head: Head orientation, angular velocity and acceleration, world axes.
    """

    q: FloatArray
    v: FloatArray
    a: FloatArray
    com_m: FloatArray
    com_velocity: FloatArray
    com_acceleration: FloatArray
    torso: tuple[FloatArray, FloatArray, FloatArray]
    head: tuple[FloatArray, FloatArray, FloatArray]


@dataclass(frozen=True, eq=False)
class MotionPlan:
    """References for a movement from ``start`` to ``end`` over ``[start_s, start_s + D]``.

    Attributes:
        start: Start posture targets.
        end: End posture targets.
        hand: The hand's SE(3) reference (planner), or None to hold the hand with the posture.
        start_s: Movement start time [s].
        duration_s: Movement duration D [s].
        orientation_from_posture: Take the hand's orientation reference from the reference
            posture (the orientation of the hand at the interpolated joint angles) instead of
            the planner's SO(3) path; always reachable within the joint limits, where a
            geodesic between two hand orientations may not be.
        hand_index: Which of the controller's hand tasks ``hand`` drives (0: the first); the
            other hands follow the reference posture.
        via: Postures the body passes through between ``start`` and ``end`` (solved at the
            hand path's via-points); empty: the single minimum-jerk profile.
        via_s: Their passage times from the movement's start [s] (the hand path's knots).
        arm_posture_factor: Factor on the posture task's weights of the driven hand's arm
            while this plan is active (1: unchanged). Where the hand's path leaves the
            interpolated posture (a detour over a table's edge), the arm's posture reference
            is 20-40 cm off the hand's; with its full weight the QP turned the trunk to
            share the difference (the pelvis tipped back 15 deg onto the hip limits and a
            79 kg woman fell, measured). A small factor leaves that arm to its hand task,
            the posture only settling its redundancy.
    """

    start: PoseTargets
    end: PoseTargets
    hand: HandTrajectory | None
    start_s: float
    duration_s: float
    orientation_from_posture: bool = False
    hand_index: int = 0
    via: tuple[PoseTargets, ...] = ()
    via_s: tuple[float, ...] = ()
    arm_posture_factor: float = 1.0
    #: Constants of the movement, computed at its first period (posture difference, the
    #: torso's and head's rotation vectors): the same every period.
    _constants: dict[str, FloatArray] = field(default_factory=dict, init=False, repr=False)
    _through: list[PiecewiseQuintic] = field(default_factory=list, init=False, repr=False)

    def __post_init__(self) -> None:
        if len(self.via) != len(self.via_s) or any(
                not 0.0 < t < self.duration_s for t in self.via_s):
            raise InputError("a motion plan needs one passage time inside (0, duration_s) per "
                             f"via posture, got {len(self.via)} postures at {self.via_s}")

    def _constant(self, model: pin.Model) -> dict[str, FloatArray]:
        c = self._constants
        if not c:
            a, b = self.start, self.end
            c["dq"] = pin.difference(model, a.q, b.q)
            c["dc"] = b.com_m - a.com_m
            for name, r0, r1 in (("torso", a.torso_rotation, b.torso_rotation),
                                 ("head", a.head_rotation, b.head_rotation)):
                c[name] = pin.log3(r0.T @ r1)  # rotation vector in r0's axes
            if self.via:
                self._through.append(self._via_spline(model))
        return c

    def _via_spline(self, model: pin.Model) -> PiecewiseQuintic:
        """Minimum jerk through the via postures (seed 001 §6).

        Stacked: the posture difference, CoM offset and the torso's and head's rotation vectors
        from the start posture.
        """
        a = self.start

        def offsets(p: PoseTargets) -> FloatArray:
            return np.concatenate([pin.difference(model, a.q, p.q), p.com_m - a.com_m,
                                   pin.log3(a.torso_rotation.T @ p.torso_rotation),
                                   pin.log3(a.head_rotation.T @ p.head_rotation)])

        points = [np.zeros(model.nv + 9), *(offsets(p) for p in (*self.via, self.end))]
        return minimum_jerk_via_points(np.array(points), self.duration_s,
                                       passage_times_s=[0.0, *self.via_s, self.duration_s])

    def body_reference(self, model: pin.Model, t_s: float) -> BodyReference:
        """The posture, CoM, torso and head references at time ``t_s``."""
        a = self.start
        const = self._constant(model)
        if self._through:
            tau = min(max(t_s - self.start_s, 0.0), self.duration_s)
            x, xd, xdd = self._through[0].evaluate(tau)
            nv = model.nv
            rotations = []
            for k, r0 in ((nv + 3, a.torso_rotation), (nv + 6, a.head_rotation)):
                # The rotation vector's rate stands for the angular velocity (the torso and
                # head turn little and about nearly one axis).
                rotations.append((r0 @ pin.exp3(x[k:k + 3]), r0 @ xd[k:k + 3],
                                  r0 @ xdd[k:k + 3]))
            return BodyReference(pin.integrate(model, a.q, x[:nv]), xd[:nv], xdd[:nv],
                                 a.com_m + x[nv:nv + 3], xd[nv:nv + 3], xdd[nv:nv + 3],
                                 rotations[0], rotations[1])
        d = self.duration_s
        s, ds, dds = minimum_jerk_profile((t_s - self.start_s) / d)
        ds, dds = ds / d, dds / (d * d)
        # The whole body moves from posture a to b, the root too (along the SE(3) screw,
        # whose body-frame velocity is constant): the hand orientation read from the reference
        # posture then ends exactly where the next movement's begins. With the root held at
        # a's pose it jumped by the root's rotation at every boundary (11 deg when the body
        # leant into a push; the wrist whipped to 1.5 rad/s, measured).
        dq, dc = const["dq"], const["dc"]
        turns = []
        for r0, log in ((a.torso_rotation, const["torso"]), (a.head_rotation, const["head"])):
            w = r0 @ log  # rotation axis*angle in world axes
            turns.append((r0 @ pin.exp3(s * log), ds * w, dds * w))
        return BodyReference(pin.integrate(model, a.q, s * dq),  # = pin.interpolate(a, b, s)
                             ds * dq, dds * dq, a.com_m + s * dc, ds * dc, dds * dc,
                             turns[0], turns[1])

    def apply(self, controller: WholeBodyController, t_s: float) -> None:
        """Set every task reference of ``controller`` for time ``t_s``."""
        d = self.duration_s
        ref = self.body_reference(controller.model, t_s)
        q_ref, v_ref = ref.q, ref.v
        controller.posture_task.set_reference(q_ref, v_ref)
        controller.posture_task.relieve(
            None if self.hand is None else controller.hand_arm_joints[self.hand_index],
            self.arm_posture_factor)
        controller.com_task.set_reference(ref.com_m, ref.com_velocity, ref.com_acceleration)
        zero = np.zeros(3)
        for task, (rotation, w, dw) in ((controller.torso_task, ref.torso),
                                        (controller.head_task, ref.head)):
            task.set_reference(zero, rotation, np.concatenate([zero, w]),
                               np.concatenate([zero, dw]))
        if self.hand is not None:
            tau = min(max(t_s - self.start_s, 0.0), d)
            h = self.hand.sample(tau)
            rotation = pin.Quaternion(h.orientation_xyzw).toRotationMatrix()
            twist = h.twist()
            acceleration = h.twist_derivative() if 0.0 < tau < d else np.zeros(6)
            task = controller.hand_tasks[self.hand_index]
            if self.orientation_from_posture:
                _, rotation, moving, accelerating = _posture_frame_reference(
                    controller, task.frame, q_ref, v_ref, ref.a)
                twist = np.concatenate([twist[0:3], moving[3:6]])
                acceleration = np.concatenate([acceleration[0:3], accelerating[3:6]])
            task.set_reference(h.position_m, rotation, twist, acceleration)
        for i, task in enumerate(controller.hand_tasks):
            if i != self.hand_index:
                task.set_reference(*_posture_frame_reference(controller, task.frame, q_ref,
                                                             v_ref, ref.a))


def _posture_frame_reference(controller: WholeBodyController, frame: str, q: FloatArray,
                             v: FloatArray, acc: FloatArray
                             ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """A frame's position, orientation, twist and (drift-free) acceleration at posture (q, v).

    ``v`` and ``acc`` are full generalised velocity and acceleration (nv, root included).
    """
    model = controller.model
    data = controller.fd_data
    fid = model.getFrameId(frame)
    jac = pin.computeFrameJacobian(model, data, q, fid, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    placement = data.oMf[fid]
    return placement.translation.copy(), placement.rotation.copy(), jac @ v, jac @ acc


@dataclass
class Trace:
    """Time series of one run, one row per control period.

    Attributes:
        time_s: Time at the start of each period [s].
        com_m: CoM (Pinocchio, from PyBullet's state) [m].
        com_ref_m: CoM reference [m].
        q: Configuration (Pinocchio layout) per period.
        hands_m: Every working hand's position (hand task order), shape (n, hands, 3) [m];
            ``hand_m`` is the first hand's.
        hands_ref_m: Their reference positions [m]; ``hand_ref_m`` is the first hand's.
        parts_m: Centre of every part of the world (``World.parts`` order) [m], shape
            (n, parts, 3); empty without parts.
        tau_nm: Joint torques sent [N m].
        normal_force_n: Sum of PyBullet contact normal forces after the period [N].
        max_friction_ratio: Largest tangential/normal force ratio over the loaded sole
            contacts (normal force above LOADED_CONTACT_FRACTION of body weight).
        other_contacts: Links other than the feet touching anything, per period.
        soles_m: Positions of ``r_sole`` and ``l_sole`` (PyBullet) [m], shape (n, 2, 3).
        timings_ms: Per period wall time of "dynamics", "feedforward_qp", "feedback_qp",
            "physics", "total_per_step" [ms].
        wall_s: Wall time of the whole loop [s].
    """

    time_s: list[float] = field(default_factory=list)
    com_m: list[FloatArray] = field(default_factory=list)
    com_ref_m: list[FloatArray] = field(default_factory=list)
    q: list[FloatArray] = field(default_factory=list)
    hands_m: list[FloatArray] = field(default_factory=list)
    hands_ref_m: list[FloatArray] = field(default_factory=list)
    parts_m: list[FloatArray] = field(default_factory=list)
    tau_nm: list[FloatArray] = field(default_factory=list)
    normal_force_n: list[float] = field(default_factory=list)
    max_friction_ratio: list[float] = field(default_factory=list)
    other_contacts: list[tuple[str, ...]] = field(default_factory=list)
    soles_m: list[FloatArray] = field(default_factory=list)
    timings_ms: dict[str, list[float]] = field(default_factory=dict)
    wall_s: float = 0.0

    def array(self, name: str) -> FloatArray:
        """A recorded series as an array."""
        return np.asarray(getattr(self, name))

    @property
    def com_drift_m(self) -> FloatArray:
        """Horizontal distance of the CoM from its reference per period [m]."""
        return np.linalg.norm((self.array("com_m") - self.array("com_ref_m"))[:, :2], axis=1)

    @property
    def hand_m(self) -> list[FloatArray]:
        """The first working hand's position per period [m]."""
        return [h[0] for h in self.hands_m]

    @property
    def hand_ref_m(self) -> list[FloatArray]:
        """The first working hand's reference position per period [m]."""
        return [h[0] for h in self.hands_ref_m]

    @property
    def hand_error_m(self) -> FloatArray:
        """Hand position error norm per period [m]."""
        return np.linalg.norm(self.array("hand_m") - self.array("hand_ref_m"), axis=1)


def check_control_period(world: World, controller: WholeBodyController) -> None:
    """Refuse a controller whose control period is not its world's.

    The world owns the period (``WorldConfig.control_dt_s``); the controller bounds its learned
    impedances by the period its torques are held for (``ControllerConfig.control_dt_s``), so
    the two must be one (``dhm.sim.setup.controller_for`` gives the controller the world's).

    Raises:
        InputError: The periods differ.
    """
    world_dt, controller_dt = world.config.control_dt_s, controller.config.control_dt_s
    if world_dt != controller_dt:
        raise InputError(f"the controller's control period {controller_dt} s is not the "
                         f"world's {world_dt} s; build its config with "
                         "dhm.sim.setup.controller_for")


#: Links whose contacts with parts and fixtures are the task's (grasps, pushes).
HAND_LINKS = frozenset({"r_hand", "l_hand"})
#: How far back a failure's message looks for such contacts [s].
RECENT_CONTACT_S = 0.5


def _touching(trace: Trace) -> str:
    """What the body touched besides its feet and hands just before a failure.

    Returns:
        ``"; the head touched something at t = 3.11-3.18 s"`` for each such link in contact
        (with a fixture, a part or the ground) within the last :data:`RECENT_CONTACT_S` of
        the trace, its contact's first and last times; ``""`` if none.
    """
    times, seen = trace.time_s, trace.other_contacts
    if not seen:
        return ""
    recent = [k for k in range(len(seen)) if times[k] >= times[-1] - RECENT_CONTACT_S]
    notes = []
    for link in sorted({x for k in recent for x in seen[k]} - HAND_LINKS):
        last = max(k for k in recent if link in seen[k])
        first = last
        while first > 0 and link in seen[first - 1]:
            first -= 1
        name = link.replace("_", " ")
        notes.append(f"the {name} touched something at t = {times[first]:.2f}-{times[last]:.2f} s")
    return "; " + ", ".join(notes) if notes else ""


def run(world: World, controller: WholeBodyController, duration_s: float,
        plans: tuple[MotionPlan, ...] = (), record_contacts: bool = True,
        before_step: Callable[[int, float], None] | None = None,
        after_step: Callable[[int, ControlStep], None] | None = None) -> Trace:
    """Simulate ``duration_s`` of control; the last plan whose start has passed drives.

    Args:
        world: The world with the body in it.
        controller: The controller.
        duration_s: Simulated time [s].
        plans: Motion plans; the last one started drives the references.
        record_contacts: Record contact and sole data (costs a little time).
        before_step: Called with (period index, time) after the references are set, before
            the controller computes (learning sets its learned terms here).
        after_step: Called with (period index, control step) after the physics step.

    Raises:
        InputError: The controller's control period is not the world's.
        SimulationError: A QP failed or the body fell (CoM dropped by FALL_DROP_M).
    """
    assert world.human is not None
    check_control_period(world, controller)
    bridge, dt = world.human, world.config.control_dt_s
    trace = Trace(timings_ms={k: [] for k in ("dynamics", "feedforward_qp", "feedback_qp",
                                              "physics", "total_per_step")})
    n = int(round(duration_s / dt))
    com0: FloatArray | None = None
    t_loop = time.perf_counter()
    for k in range(n):
        t_step = time.perf_counter()
        t = k * dt
        active = [p for p in plans if p.start_s <= t]
        if active:
            active[-1].apply(controller, t)
        if before_step is not None:
            before_step(k, t)
        q, v = bridge.read_state()
        try:
            step: ControlStep = controller.compute(q, v)
        except SimulationError as exc:
            # The same cause with its time and what the body touched (a head under a panel).
            raise type(exc)(f"at t = {t:.2f} s: {exc}{_touching(trace)}",
                            exc.problem) from exc
        t_phys = time.perf_counter()
        world.step(step.tau)
        t_end = time.perf_counter()
        st = step.state
        com0 = st.com_m if com0 is None else com0
        if com0[2] - st.com_m[2] > FALL_DROP_M:
            raise BodyFellError(f"the body fell at t = {t:.2f} s (CoM dropped "
                                f"{com0[2] - st.com_m[2]:.2f} m)")
        trace.time_s.append(t)
        trace.com_m.append(st.com_m)
        trace.com_ref_m.append(controller.com_task.position_m.copy())
        trace.q.append(st.q)
        trace.hands_m.append(np.array([st.frames[h.frame].position_m
                                       for h in controller.hand_tasks]))
        trace.hands_ref_m.append(np.array([h.position_m for h in controller.hand_tasks]))
        if world.parts:
            trace.parts_m.append(np.array([world.part_position_m(p) for p in world.parts]))
        trace.tau_nm.append(step.tau)
        if record_contacts:
            contacts = world.contacts()
            trace.normal_force_n.append(sum(c.normal_force_n for c in contacts))
            loaded = LOADED_CONTACT_FRACTION * st.mass_kg * world.config.gravity_m_s2
            feet = [c for c in contacts if c.link in SOLE_LINKS and c.normal_force_n > loaded]
            trace.max_friction_ratio.append(max((c.tangential_force_n / c.normal_force_n
                                                 for c in feet), default=0.0))
            trace.other_contacts.append(tuple(sorted({c.link for c in contacts
                                                      if c.link not in SOLE_LINKS})))
            trace.soles_m.append(np.array([world.frame_position_m("r_sole"),
                                           world.frame_position_m("l_sole")]))
        if after_step is not None:
            after_step(k, step)
        for key, value in step.timings_s.items():
            trace.timings_ms[key].append(1e3 * value)
        trace.timings_ms["physics"].append(1e3 * (t_end - t_phys))
        trace.timings_ms["total_per_step"].append(1e3 * (t_end - t_step))
    trace.wall_s = time.perf_counter() - t_loop
    return trace
