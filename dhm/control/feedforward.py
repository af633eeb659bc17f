"""Feedforward QP: inverse dynamics with foot contacts (seed 001 §8.1, eq. 25-26).

Decision variables ``x = [qdd (nv), tau_ff (nv - 6), f_c (12 per foot)]``.

Objective (eq. 25): the weighted task-acceleration terms (:mod:`dhm.control.tasks`) plus the
regularisation of tau, f_c and qdd toward zero. Torques are normalised by each joint's effort
bound and forces by body weight, so that the seed's weights (COM 1e4, right hand 5e3, posture
1e1, head 1e2, torso 1e2, contact 1e0, "gravity compensation" 1e2, which dhm reads as the
torque regularisation) compare terms of like size.

Constraints (eq. 26): the floating-base dynamics ``M qdd + h = S^T tau + J_c^T f_c``; zero
acceleration of each sole frame (6 rows per foot, eq. 23); each corner force in its friction
pyramid with margin d_c (eq. 24); torque bounds; and joint accelerations that keep every joint
inside its range of motion (:func:`joint_limit_accelerations`; the seed does not list them, but
without them the controller drives joints into PyBullet's limit constraints, e.g. the elbow,
which rests on its 0 limit when the arm hangs).

:func:`build_reduced_feedforward_qp` is the same QP with tau eliminated (as TSID's and PlaCo's
inverse dynamics do, research notes wbc.md §1, §5): the actuated rows of the dynamics give
``tau = (M qdd + h - e - J_c^T f_c)[6:]``, an affine function of ``y = [qdd, f_c]``, so its
regularisation becomes a quadratic term in y, its bounds two-sided rows in y, and only the 6 root
rows of the dynamics stay as equalities: 69 variables and 18 equalities instead of 108 and 57,
the same optimum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import qpsolvers

from dhm.control.contacts import FootContact, FrictionModel, stacked_friction
from dhm.control.qp import UNBOUNDED, DenseQP, WarmStart, sense_flags, solve
from dhm.control.state import RobotState
from dhm.control.tasks import Task, task_objective
from dhm.control.trunk_floor import TrunkFloorRow

FloatArray = npt.NDArray[np.float64]
GRAVITY_M_S2 = 9.81
N_ROOT = 6


@dataclass(frozen=True)
class RegularisationWeights:
    """Weights of the regularisation terms of eq. 25.

    Attributes:
        torque: On ``|tau / tau_max|^2`` (the seed's "gravity compensation" 1e2).
        contact_force: On ``|f_c / (m g)|^2`` (the seed's contact 1e0).
        acceleration: On ``|qdd|^2`` [s^4/rad^2]; small, for conditioning.
    """

    torque: float = 1e2
    contact_force: float = 1e0
    acceleration: float = 1e-4


@dataclass(frozen=True, eq=False)
class FeedforwardQP:
    """The assembled feedforward QP and where each variable block sits.

    Attributes:
        problem: The QP (qpsolvers), inspectable by tests.
        n_v: Number of velocity dof (qdd block size).
        n_tau: Number of actuated joints.
        n_f: Number of contact force unknowns.
    """

    problem: qpsolvers.Problem
    n_v: int
    n_tau: int
    n_f: int

    def split(self, x: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``x`` as ``(qdd, tau, f_c)``."""
        a, b = self.n_v, self.n_v + self.n_tau
        return x[:a], x[a:b], x[b:]


@dataclass(frozen=True, eq=False)
class FeedforwardSolution:
    """Solution of the feedforward QP.

    Attributes:
        qdd: Generalised accelerations (nv).
        tau: Feedforward joint torques tau_ff (nv - 6) [N m].
        forces_n: Corner contact forces (12 per foot), world axes [N].
    """

    qdd: FloatArray
    tau: FloatArray
    forces_n: FloatArray


#: Horizon over which a joint must be able to stop before its limit [s], and the largest
#: braking acceleration the limit bounds may demand [rad/s^2] by default (joints the foot
#: contacts carry) and for the arms (a free chain: nothing else moves them).
LIMIT_HORIZON_S = 0.05
MAX_LIMIT_BRAKING = 20.0
MAX_ARM_LIMIT_BRAKING = 200.0


def joint_limit_accelerations(q: FloatArray, v: FloatArray, lower: FloatArray,
                              upper: FloatArray, horizon_s: float = LIMIT_HORIZON_S,
                              max_braking: FloatArray | float = MAX_LIMIT_BRAKING
                              ) -> tuple[FloatArray, FloatArray]:
    """Bounds on joint accelerations that keep ``q + v T + qdd T^2 / 2`` inside the limits.

    Args:
        q: Joint angles (nv - 6) [rad].
        v: Joint velocities [rad/s].
        lower: Lower limits [rad].
        upper: Upper limits [rad].
        horizon_s: T [s].
        max_braking: Largest braking (or return) acceleration the bounds may demand, per joint
            or for all [rad/s^2].

    Returns:
        (qdd_min, qdd_max) [rad/s^2]; they never ask for more than ``max_braking`` of
        braking or return.
    """
    t = horizon_s
    # The bounds may ask a joint to brake (or come back) by at most max_braking: a joint that
    # other constraints carry past its limit (an ankle under a fixed foot while the pelvis
    # turns) must not make the QP infeasible by demanding thousands of rad/s^2. The arms are
    # allowed far more: a wrist at 3 rad/s needs 60 rad/s^2 to stop within the horizon, and at
    # 20 it reached PyBullet's limit at speed and diverged (learning over a cycle, measured).
    cap = np.asarray(max_braking, dtype=float)
    qdd_max = np.maximum(2.0 * (upper - q - v * t) / t**2, -cap)
    qdd_min = np.minimum(2.0 * (lower - q - v * t) / t**2, cap)
    crossed = qdd_min > qdd_max
    mid = 0.5 * (qdd_min + qdd_max)
    return np.where(crossed, mid, qdd_min), np.where(crossed, mid, qdd_max)


def contact_jacobian(state: RobotState, contacts: tuple[FootContact, ...]) -> FloatArray:
    """Stacked corner-force Jacobians of all feet (3 per corner x nv)."""
    return np.vstack([c.force_jacobian(state) for c in contacts])


def build_feedforward_qp(state: RobotState, tasks: tuple[Task, ...],
                         contacts: tuple[FootContact, ...], friction: FrictionModel,
                         torque_limits_nm: FloatArray,
                         weights: RegularisationWeights = RegularisationWeights(),
                         j_c: FloatArray | None = None,
                         expected_generalised_force: FloatArray | None = None,
                         joint_limits: tuple[FloatArray, FloatArray] | None = None,
                         limit_braking: FloatArray | float = MAX_LIMIT_BRAKING,
                         trunk_floor: TrunkFloorRow | None = None
                         ) -> FeedforwardQP:
    """Assemble eq. 25-26 at ``state``.

    Args:
        state: Robot state at this instant.
        tasks: Acceleration tasks with their weights.
        contacts: The feet in contact.
        friction: Friction model of the contacts.
        torque_limits_nm: Effort bound of each joint (nv - 6) [N m].
        weights: Regularisation weights.
        j_c: The contacts' stacked corner Jacobian, if already computed.
        expected_generalised_force: Generalised force of loads the body expects (an insert's
            weight, a clip's reaction: ``J^T W``, seed 001 eq. 1's ``J_end^T W_end``), nv.
        joint_limits: Lower and upper joint angles (nv - 6) [rad], to bound qdd.
        limit_braking: Largest braking those bounds may demand, per joint or for all [rad/s^2]
            (:func:`joint_limit_accelerations`).
        trunk_floor: ``row @ qdd >= lower``, the thorax kept from inclining back
            (:func:`dhm.control.trunk_floor.trunk_floor_row`); None: no such bound.
    """
    nv = state.nv
    na = nv - N_ROOT
    j_c = contact_jacobian(state, contacts) if j_c is None else j_c
    nf = j_c.shape[0]
    n = nv + na + nf
    p = np.zeros((n, n))
    c = np.zeros(n)
    for task in tasks:
        obj = task_objective(task, state)
        p[:nv, :nv] += obj.H
        c[:nv] += obj.c
    p[:nv, :nv] += 2.0 * weights.acceleration * np.eye(nv)
    p[nv:nv + na, nv:nv + na] += np.diag(2.0 * weights.torque / torque_limits_nm**2)
    weight_n = state.mass_kg * GRAVITY_M_S2
    p[nv + na:, nv + na:] += 2.0 * weights.contact_force / weight_n**2 * np.eye(nf)

    # Dynamics: M qdd - S^T tau - J_c^T f = -h ; feet: J_foot qdd = -J_dot_foot v.
    a_dyn = np.zeros((nv, n))
    a_dyn[:, :nv] = state.mass_matrix
    a_dyn[N_ROOT:, nv:nv + na] = -np.eye(na)
    a_dyn[:, nv + na:] = -j_c.T
    feet = [state.frames[ct.frame] for ct in contacts]
    a_feet = np.zeros((6 * len(feet), n))
    a_feet[:, :nv] = np.vstack([f.jacobian for f in feet])
    b_feet = -np.concatenate([f.drift for f in feet])
    a_eq = np.vstack([a_dyn, a_feet])
    b_dyn = -state.nonlinear
    if expected_generalised_force is not None:
        b_dyn = b_dyn + expected_generalised_force
    b_eq = np.concatenate([b_dyn, b_feet])

    g_f, h_f = stacked_friction(contacts, friction)
    g = np.zeros((g_f.shape[0], n))
    g[:, nv + na:] = g_f
    if trunk_floor is not None:
        g = np.vstack([g, np.concatenate([-trunk_floor.row, np.zeros(na + nf)])])
        h_f = np.append(h_f, -trunk_floor.lower)
    big = 1e6
    qdd_lo, qdd_hi = np.full(nv, -big), np.full(nv, big)
    if joint_limits is not None:
        lo, hi = joint_limit_accelerations(state.q[7:], state.v[N_ROOT:], *joint_limits,
                                           max_braking=limit_braking)
        qdd_lo[N_ROOT:], qdd_hi[N_ROOT:] = np.maximum(lo, -big), np.minimum(hi, big)
    lb = np.concatenate([qdd_lo, -torque_limits_nm, np.full(nf, -big)])
    ub = np.concatenate([qdd_hi, torque_limits_nm, np.full(nf, big)])
    problem = qpsolvers.Problem(P=p, q=c, G=g, h=h_f, A=a_eq, b=b_eq, lb=lb, ub=ub)
    return FeedforwardQP(problem, nv, na, nf)


def solve_feedforward(qp: FeedforwardQP, solver: str) -> FeedforwardSolution:
    """Solve the feedforward QP; raises SimulationError (keeping the QP) if it fails."""
    qdd, tau, forces = qp.split(solve(qp.problem, solver, "feedforward"))
    return FeedforwardSolution(qdd, tau, forces)


@dataclass(frozen=True, eq=False)
class ReducedFeedforwardQP:
    """The feedforward QP in ``y = [qdd, f_c]`` with ``tau = T y + t0`` eliminated.

    Attributes:
        qp: The QP (DAQP layout: qdd bounds, friction rows, torque rows, then equalities).
        torque_map: T ((nv - 6) x (nv + n_f)), the actuated rows of ``[M, -J_c^T]``.
        torque_offset: t0 (nv - 6), the actuated rows of ``h - e`` [N m].
        n_v: Number of velocity dof.
    """

    qp: DenseQP
    torque_map: FloatArray
    torque_offset: FloatArray
    n_v: int


def stacked_task_rows(state: RobotState, tasks: tuple[Task, ...]
                      ) -> tuple[FloatArray, FloatArray]:
    """All tasks' rows ``sqrt(2 w) (A, b)`` stacked: their objective is ``|A_s qdd - b_s|^2``.

    The sum of :func:`dhm.control.tasks.task_objective` over the tasks is
    ``(A_s^T A_s, -A_s^T b_s)``: one product instead of one per task.
    """
    a_rows, b_rows = [], []
    for task in tasks:
        scale = np.sqrt(2.0 * task.weight)
        a_rows.append(scale * task.compute_jacobian(state))
        b_rows.append(scale * task.compute_target(state))
    return np.vstack(a_rows), np.concatenate(b_rows)


def build_reduced_feedforward_qp(state: RobotState, tasks: tuple[Task, ...],
                                 contacts: tuple[FootContact, ...], friction: FrictionModel,
                                 torque_limits_nm: FloatArray,
                                 weights: RegularisationWeights = RegularisationWeights(),
                                 j_c: FloatArray | None = None,
                                 expected_generalised_force: FloatArray | None = None,
                                 joint_limits: tuple[FloatArray, FloatArray] | None = None,
                                 limit_braking: FloatArray | float = MAX_LIMIT_BRAKING,
                                 trunk_floor: TrunkFloorRow | None = None
                                 ) -> ReducedFeedforwardQP:
    """Eq. 25-26 at ``state`` with tau eliminated; arguments as :func:`build_feedforward_qp`."""
    nv = state.nv
    j_c = contact_jacobian(state, contacts) if j_c is None else j_c
    nf = j_c.shape[0]
    n = nv + nf
    offset = state.nonlinear.copy()
    if expected_generalised_force is not None:
        offset -= expected_generalised_force
    # tau = T y + t0 (the actuated rows of M qdd + h - e - J_c^T f = S^T tau).
    t_map = np.hstack([state.mass_matrix[N_ROOT:], -j_c[:, N_ROOT:].T])
    t0 = offset[N_ROOT:]
    a_task, b_task = stacked_task_rows(state, tasks)
    # |tau / tau_max|^2 weighted: rows sqrt(2 w) D (T y + t0).
    scale = np.sqrt(2.0 * weights.torque) / torque_limits_nm
    a_tau = scale[:, None] * t_map
    p = a_tau.T @ a_tau
    c = a_tau.T @ (scale * t0)
    p[:nv, :nv] += a_task.T @ a_task
    c[:nv] -= a_task.T @ b_task
    diag = np.einsum("ii->i", p)
    diag[:nv] += 2.0 * weights.acceleration
    weight_n = state.mass_kg * GRAVITY_M_S2
    diag[nv:] += 2.0 * weights.contact_force / weight_n**2

    g_f, h_f = stacked_friction(contacts, friction)
    feet = [state.frames[ct.frame] for ct in contacts]
    n_feet = 6 * len(feet)
    n_trunk = 0 if trunk_floor is None else 1
    rows = np.zeros((g_f.shape[0] + t_map.shape[0] + n_trunk + N_ROOT + n_feet, n))
    rows[:g_f.shape[0], nv:] = g_f
    r = g_f.shape[0]
    rows[r:r + t_map.shape[0]] = t_map
    r += t_map.shape[0]
    if trunk_floor is not None:
        rows[r, :nv] = trunk_floor.row
        r += 1
    rows[r:r + N_ROOT, :nv] = state.mass_matrix[:N_ROOT]
    rows[r:r + N_ROOT, nv:] = -j_c[:, :N_ROOT].T
    rows[r + N_ROOT:, :nv] = np.vstack([f.jacobian for f in feet])
    b_eq = np.concatenate([-offset[:N_ROOT], -np.concatenate([f.drift for f in feet])])

    big = 1e6
    qdd_lo, qdd_hi = np.full(nv, -big), np.full(nv, big)
    if joint_limits is not None:
        lo, hi = joint_limit_accelerations(state.q[7:], state.v[N_ROOT:], *joint_limits,
                                           max_braking=limit_braking)
        qdd_lo[N_ROOT:], qdd_hi[N_ROOT:] = np.maximum(lo, -big), np.minimum(hi, big)
    trunk_hi = np.full(n_trunk, UNBOUNDED)
    trunk_lo = np.array([trunk_floor.lower]) if trunk_floor is not None else np.zeros(0)
    upper = np.concatenate([qdd_hi, h_f, torque_limits_nm - t0, trunk_hi, b_eq])
    lower = np.concatenate([qdd_lo, np.full(len(h_f), -UNBOUNDED), -torque_limits_nm - t0,
                            trunk_lo, b_eq])
    qp = DenseQP(p, c, rows, upper, lower, sense_flags(len(upper) - len(b_eq), len(b_eq)), nv)
    return ReducedFeedforwardQP(qp, t_map, t0, nv)


def solve_reduced_feedforward(qp: ReducedFeedforwardQP, solver: str,
                              warm: WarmStart | None = None) -> FeedforwardSolution:
    """Solve the reduced QP and recover tau; raises SimulationError (keeping the QP).

    ``warm`` starts DAQP from the last period's active set (:class:`dhm.control.qp.WarmStart`).
    """
    y = solve(qp.qp, solver, "feedforward", warm)
    return FeedforwardSolution(y[:qp.n_v], qp.torque_map @ y + qp.torque_offset, y[qp.n_v:])
