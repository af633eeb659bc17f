"""The whole-body controller: feedforward QP, feedback QP and learned terms (seed 001 eq. 10).

    tau = tau_ff + tau_fb - S_rho^T tau_rho^l,   clipped to each joint's effort bound.

Every control period :meth:`WholeBodyController.compute` reads the state, solves the
feedforward QP (task accelerations, contacts) and then the feedback QP (virtual wrenches around
the feedforward contact forces). The learned stiffness, damping and feedforward torque of the
rho joints (the hand's arm, seed 001 eq. 13-16) live in :class:`LearnedTerms`; they are zero
until the learning law (:mod:`dhm.control.learning`) fills them per trial.

With a second working hand (``ControllerConfig.second_hand_frame``) the end-effector of the
seed's equations is both palms: each has its own SE(3) task in the feedforward QP, and the
feedback wrench, pose and twist errors and the hand Jacobian stack both (12 rows), so the
learned rho-space terms (trunk and both arms) couple the hands through the trunk they share.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from dhm.body.skeleton import Skeleton
from dhm.control.contacts import FootContact, FrictionModel
from dhm.control.feedback import (
    FeedbackSolution,
    FeedbackWeights,
    bounded_impedance,
    build_feedback_qp,
    cartesian_impedance,
    desired_hand_wrench,
    hand_jacobian,
    hand_operational_space,
    initial_hand_damping,
    jacobian_transpose_derivative,
    solve_feedback,
)
from dhm.control.feedforward import (
    MAX_ARM_LIMIT_BRAKING,
    MAX_LIMIT_BRAKING,
    N_ROOT,
    FeedforwardSolution,
    RegularisationWeights,
    build_feedforward_qp,
    build_reduced_feedforward_qp,
    contact_jacobian,
    solve_feedforward,
    solve_reduced_feedforward,
)
from dhm.control.qp import DEFAULT_SOLVER, WarmStart, check_solver
from dhm.control.state import RobotState, compute_state
from dhm.control.tasks import ComTask, FrameTask, Gains, PostureTask
from dhm.control.trunk_floor import trunk_floor_row
from dhm.errors import InputError

FloatArray = npt.NDArray[np.float64]

#: The rho joints of seed 001 (appendix A: rho = S q, actuated joints whose equations of motion
#: do not contain the foot contact forces): the hand's chain from the pelvis, lumbar and
#: thoracic spine plus the right arm. With the root at the pelvis, the foot contact Jacobians
#: have no column on these joints, so eq. 35 holds for them; the neck and the left arm are left
#: out because they do not move the right hand.
RIGHT_HAND_CHAIN = ("lumbar_flexion", "lumbar_lateral_bending", "lumbar_rotation",
                    "thoracic_flexion", "thoracic_lateral_bending", "thoracic_rotation",
                    "r_shoulder_flexion", "r_shoulder_abduction", "r_shoulder_rotation",
                    "r_elbow_flexion", "r_forearm_pronation", "r_wrist_flexion",
                    "r_wrist_deviation")


def hand_chain(side: str) -> tuple[str, ...]:
    """The rho joints of one hand (``"r"`` or ``"l"``): the trunk and that arm."""
    return tuple(j if not j.startswith("r_") else f"{side}_{j[2:]}" for j in RIGHT_HAND_CHAIN)


def two_hand_chain() -> tuple[str, ...]:
    """The rho joints of both hands working: the trunk, the right arm, the left arm."""
    right = hand_chain("r")
    return right + tuple(j for j in hand_chain("l") if j not in right)


@dataclass(frozen=True)
class TaskWeights:
    """Feedforward task weights (seed 001 §9).

    Attributes:
        com: CoM task.
        hand: Hand SE(3) task.
        posture: Posture task.
        head: Head orientation task.
        torso: Torso (thorax) orientation task.
    """

    com: float = 1e4
    hand: float = 5e3
    posture: float = 1e1
    head: float = 1e2
    torso: float = 1e2


@dataclass(frozen=True)
class ControllerConfig:
    """Controller settings; defaults follow seed 001 where it gives values.

    Attributes:
        solver: qpsolvers backend for both QPs.
        hand_frame: End-effector frame (the working hand's palm).
        second_hand_frame: The other palm when both hands work, else None.
        torso_frame: Frame whose orientation the torso task holds.
        head_frame: Frame whose orientation the head task holds.
        weights: Feedforward task weights.
        regularisation: Feedforward regularisation weights.
        feedback_weights: Feedback QP weights.
        hand_gains: Hand task PD [1/s^2, 1/s]. kp = 300 (critically damped): with the
            feedback term this gives the unlearned hand an endpoint stiffness of a few hundred
            N/m, in the range measured for human arms, so a 3 N load per axis moves the end of
            a reach by 2 cm (F05) or 1 cm (M95); kp dt^2 = 0.03 keeps the held 10 ms loop
            stable.
        com_gains: CoM task PD.
        posture_gains: Posture task PD.
        orientation_gains: Torso and head task PD.
        friction: Contact friction model.
        com_stiffness_per_kg: K_com / m of eq. 27 [N/(m kg)].
        com_damping_per_kg: B_com / m of eq. 27 [N s/(m kg)].
        epsilon_b: b of eq. 7 and 11 (seed: 10).
        b_rho_ini_per_s: beta of ``B_rho^ini = beta M_rho`` (eq. 12) [1/s]: passive damping
            proportional to the arm's own inertia, so ``B_end^ini = beta Lambda_rho`` (the
            arm's operational-space inertia) and the held 10 ms feedback stays stable for
            ``beta dt < 2`` on every link, the light hand included. An assumption: eq. 12 asks
            only for a symmetric positive definite B_rho^ini.
        rho_joints: The joints whose impedance is learned (seed 001 rho-space).
        pinv_damping: Damping lambda of the dynamic pseudo-inverse [kg^-1/2]: caps the arm's
            operational-space inertia at 1/lambda^2 near its singularities (the hanging arm).
        control_dt_s: Control period the torques are held for [s] (bounds the learned
            impedances; keep equal to the world's).
        formulation: ``"reduced"``: the feedforward QP with tau eliminated
            (:func:`dhm.control.feedforward.build_reduced_feedforward_qp`, 69 variables) and
            both QPs handed to DAQP directly; ``"reference"``: the formulation before issue 15
            (tau a variable, 108 variables, both QPs through qpsolvers), kept for the
            side-by-side benchmark (``dhm.sim.bench``). The same optimum either way.
        trunk_floor_rad: Smallest forward inclination of the thorax the feedforward QP
            allows (:func:`dhm.control.trunk_floor.trunk_floor_row`) [rad]; None: no bound
            (the seed experiments and the benchmark; the work cycles set upright, 0).
    """

    solver: str = DEFAULT_SOLVER
    hand_frame: str = "r_palm"
    second_hand_frame: str | None = None
    torso_frame: str = "thorax"
    head_frame: str = "head"
    weights: TaskWeights = TaskWeights()
    regularisation: RegularisationWeights = RegularisationWeights()
    feedback_weights: FeedbackWeights = FeedbackWeights()
    hand_gains: Gains = Gains(300.0)
    com_gains: Gains = Gains(25.0)
    posture_gains: Gains = Gains(25.0)
    orientation_gains: Gains = Gains(25.0)
    friction: FrictionModel = FrictionModel()
    com_stiffness_per_kg: float = 10.0
    com_damping_per_kg: float = 6.3
    epsilon_b: float = 10.0
    b_rho_ini_per_s: float = 20.0
    rho_joints: tuple[str, ...] = RIGHT_HAND_CHAIN
    pinv_damping: float = 0.15
    control_dt_s: float = 0.01
    formulation: Literal["reduced", "reference"] = "reduced"
    trunk_floor_rad: float | None = None

    def __post_init__(self) -> None:
        if self.formulation not in ("reduced", "reference"):
            raise InputError(f"controller formulation must be 'reduced' or 'reference', got "
                             f"{self.formulation!r}")

    @classmethod
    def reference(cls, solver: str = DEFAULT_SOLVER) -> ControllerConfig:
        """The controller as it was before issue 15 (the benchmark's reference)."""
        return cls(solver=solver, formulation="reference")

    @property
    def hand_frames(self) -> tuple[str, ...]:
        """The working hands' frames, the hand task order (``hand_frame`` first)."""
        second = () if self.second_hand_frame is None else (self.second_hand_frame,)
        return (self.hand_frame, *second)


@dataclass
class LearnedTerms:
    """Learned rho-space stiffness, damping and feedforward torque (seed 001 eq. 13-16).

    Attributes:
        stiffness: K_rho^l (n_rho x n_rho) [N m/rad].
        damping: B_rho^l (n_rho x n_rho) [N m s/rad].
        torque: tau_rho^l (n_rho) [N m].
    """

    stiffness: FloatArray
    damping: FloatArray
    torque: FloatArray

    @classmethod
    def zero(cls, n_rho: int) -> LearnedTerms:
        """No learning yet (k = 0 in eq. 13-16)."""
        return cls(np.zeros((n_rho, n_rho)), np.zeros((n_rho, n_rho)), np.zeros(n_rho))


@dataclass(frozen=True, eq=False)
class ControlStep:
    """What the controller computed for one period.

    Attributes:
        tau: Joint torques sent (nv - 6) [N m], after clipping.
        tau_unclipped: eq. 10 before clipping [N m].
        feedforward: Feedforward QP solution.
        feedback: Feedback QP solution.
        hand_error: Hand pose error delta(H^d, H^r) [m; rad], world axes (6 per hand).
        hand_twist_error: Hand twist error delta(V^d, V^r) [m/s; rad/s] (6 per hand).
        j_pinv: Dynamic pseudo-inverse of the hand Jacobian in rho-space (n_rho x 6 per hand).
        state: The robot state it was computed at.
        timings_s: Wall time of "dynamics", "feedforward_qp", "feedback_qp" [s].
    """

    tau: FloatArray
    tau_unclipped: FloatArray
    feedforward: FeedforwardSolution
    feedback: FeedbackSolution
    hand_error: FloatArray
    hand_twist_error: FloatArray
    j_pinv: FloatArray
    state: RobotState
    timings_s: dict[str, float]


@dataclass
class WholeBodyController:
    """Feedforward + feedback whole-body controller for a standing body.

    Set references through the task objects (``hand_task.set_reference``, ``hand_tasks[i]``
    with two hands, ``com_task.set_reference``, ``posture_task.set_reference``), then call
    :meth:`compute`. ``learned`` holds the learned terms for the current instant and
    ``interaction_wrench`` the wrench the environment applies to the hands ([force; moment],
    world axes, 6 per hand, eq. 3 and 38);
    ``expected_hand_wrench`` is the part of it the body anticipates (a carried insert's weight,
    a clip's reaction), which the feedforward dynamics include.
    """

    model: pin.Model
    skeleton: Skeleton
    config: ControllerConfig = field(default_factory=ControllerConfig)

    def __post_init__(self) -> None:
        cfg = self.config
        check_solver(cfg.solver)
        self.data = self.model.createData()
        w = cfg.weights
        self.hand_tasks = tuple(FrameTask(f, w.hand, cfg.hand_gains) for f in cfg.hand_frames)
        self.hand_task = self.hand_tasks[0]
        self.com_task = ComTask(w.com, cfg.com_gains)
        self.posture_task = PostureTask(w.posture, cfg.posture_gains)
        self.torso_task = FrameTask(cfg.torso_frame, w.torso, cfg.orientation_gains,
                                    "orientation")
        self.head_task = FrameTask(cfg.head_frame, w.head, cfg.orientation_gains, "orientation")
        self.contacts = tuple(FootContact(name, corners)
                              for name, corners in self.skeleton.sole_corners_m.items())
        self.frames = tuple({*cfg.hand_frames, cfg.torso_frame, cfg.head_frame,
                             *(c.frame for c in self.contacts)})
        names = list(self.model.names)
        self.rho_v = np.array([self.model.joints[names.index(j)].idx_v for j in cfg.rho_joints])
        self.rho_q = np.array([self.model.joints[names.index(j)].idx_q for j in cfg.rho_joints])
        self._rho_block = np.ix_(self.rho_v, self.rho_v)
        self.interaction_wrench = np.zeros(6 * len(cfg.hand_frames))
        self.expected_hand_wrench = np.zeros(6 * len(cfg.hand_frames))
        self._fd_data = self.model.createData()
        #: Scratch Pinocchio data for callers' own kinematics (keeps ``data`` for the QPs).
        self.fd_data = self.model.createData()
        self.learned = LearnedTerms.zero(len(cfg.rho_joints))
        #: The QPs' last active sets, DAQP's start in the next period (reduced formulation).
        self._warm = (WarmStart(), WarmStart())
        efforts = {j.name: j.effort_nm for j in self.skeleton.joints}
        self.torque_limits_nm = np.array([efforts[n] for n in names[2:]])
        self.joint_limits = (np.asarray(self.model.lowerPositionLimit[7:]),
                             np.asarray(self.model.upperPositionLimit[7:]))
        #: Per hand task, the joints of its arm (a mask over the 39 joints).
        arms = [self.skeleton.arm_joint_names(f[0]) for f in cfg.hand_frames]
        self.hand_arm_joints = tuple(np.array([n in arm for n in names[2:]]) for arm in arms)
        arm = ("shoulder", "elbow", "forearm", "wrist")
        #: Largest braking the joint-limit bounds may demand, per joint [rad/s^2].
        self.limit_braking = np.array([MAX_ARM_LIMIT_BRAKING if n[2:].startswith(arm)
                                       else MAX_LIMIT_BRAKING for n in names[2:]])

    @property
    def tasks(self) -> tuple[FrameTask | ComTask | PostureTask, ...]:
        """The feedforward tasks."""
        return (self.com_task, *self.hand_tasks, self.posture_task, self.torso_task,
                self.head_task)

    def state(self, q: FloatArray, v: FloatArray) -> RobotState:
        """Pinocchio state at ``(q, v)`` with the frames the controller needs."""
        return compute_state(self.model, self.data, q, v, self.frames)

    def hold(self, q: FloatArray) -> None:
        """References that hold the body still at configuration ``q``."""
        state = self.state(q, np.zeros(self.model.nv))
        self.com_task.set_reference(state.com_m)
        for task in self.hand_tasks:
            task.hold_current(state)
        self.torso_task.hold_current(state)
        self.head_task.hold_current(state)
        self.posture_task.set_reference(q)
        self.posture_task.relieve(None)

    def compute(self, q: FloatArray, v: FloatArray) -> ControlStep:
        """Torques for this control period (eq. 10).

        Raises:
            SimulationError: A QP failed; the error keeps the problem.
        """
        cfg = self.config
        t0 = time.perf_counter()
        state = self.state(q, v)
        j_c = contact_jacobian(state, self.contacts)
        t1 = time.perf_counter()
        hands = cfg.hand_frames
        j_end = hand_jacobian(state, hands)
        expected = None
        if self.expected_hand_wrench.any():
            expected = j_end.T @ self.expected_hand_wrench
        reduced = cfg.formulation == "reduced"
        ff_args = (state, self.tasks, self.contacts, cfg.friction, self.torque_limits_nm,
                   cfg.regularisation, j_c, expected, self.joint_limits, self.limit_braking,
                   None if cfg.trunk_floor_rad is None
                   else trunk_floor_row(state, cfg.torso_frame, cfg.trunk_floor_rad))
        ff = (solve_reduced_feedforward(build_reduced_feedforward_qp(*ff_args), cfg.solver,
                                        self._warm[0])
              if reduced else solve_feedforward(build_feedforward_qp(*ff_args), cfg.solver))
        t2 = time.perf_counter()

        m = state.mass_kg
        com = self.com_task
        f_com_d = (cfg.com_stiffness_per_kg * m * (com.position_m - state.com_m)
                   + cfg.com_damping_per_kg * m * (com.velocity_m_s - state.com_velocity_m_s))
        pose_error = np.concatenate([t.error(state) for t in self.hand_tasks])
        twist_error = np.concatenate([t.twist - state.frames[t.frame].velocity
                                      for t in self.hand_tasks])
        j_rho = j_end[:, self.rho_v]
        m_rho = state.mass_matrix[self._rho_block]
        space = hand_operational_space(j_rho, m_rho, cfg.pinv_damping)
        j_pinv, lam = space.j_pinv, space.inertia
        b_ini = initial_hand_damping(j_pinv, cfg.b_rho_ini_per_s * m_rho)
        # eq. 3 / 38, with the geometric stiffness of the interaction wrench (per hand: the
        # derivative of the stacked J^T W is the sum of the hands' terms).
        geometric = None
        if self.interaction_wrench.any():
            geometric = sum(jacobian_transpose_derivative(self.model, self._fd_data, q, frame,
                                                          self.rho_q, self.rho_v,
                                                          self.interaction_wrench[6 * i:6 * i + 6])
                            for i, frame in enumerate(hands)
                            if np.any(self.interaction_wrench[6 * i:6 * i + 6]))
        # Rendered with a torque held for one period: kept symmetric, positive and below
        # 1/(4 dt^2) and 1/(2 dt) per unit of the arm's operational inertia.
        dt = cfg.control_dt_s
        k_l = bounded_impedance(cartesian_impedance(j_pinv, self.learned.stiffness, geometric),
                                lam, 0.25 / dt**2)
        b_l = bounded_impedance(cartesian_impedance(j_pinv, self.learned.damping), lam, 0.5 / dt)
        w_end_d = desired_hand_wrench(pose_error, twist_error, b_ini, cfg.epsilon_b, k_l, b_l)
        fb_qp = build_feedback_qp(state, hands, self.contacts, cfg.friction,
                                  ff.forces_n, f_com_d, w_end_d, cfg.feedback_weights, j_c,
                                  space.mobility, dense=reduced)
        fb = solve_feedback(fb_qp, state, hands, self.contacts, cfg.solver, j_c,
                            self._warm[1] if reduced else None)
        t3 = time.perf_counter()

        tau = ff.tau + fb.tau
        tau[self.rho_v - N_ROOT] -= self.learned.torque
        clipped = np.clip(tau, -self.torque_limits_nm, self.torque_limits_nm)
        return ControlStep(clipped, tau, ff, fb, pose_error, twist_error, j_pinv, state,
                           {"dynamics": t1 - t0, "feedforward_qp": t2 - t1,
                            "feedback_qp": t3 - t2})
