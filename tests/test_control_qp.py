"""Contacts, tasks and the two QPs at fixed states: numbers checked against Pinocchio."""

import numpy as np
import pinocchio as pin
import pytest

from dhm.control.contacts import FootContact, FrictionModel, friction_pyramid
from dhm.control.feedback import (
    FeedbackWeights,
    build_feedback_qp,
    dynamic_pseudo_inverse,
    feedback_torques,
    hand_deviation_metric,
    hand_jacobian,
    hand_operational_space,
    initial_hand_damping,
    solve_feedback,
)
from dhm.control.feedforward import (
    build_feedforward_qp,
    build_reduced_feedforward_qp,
    contact_jacobian,
    solve_feedforward,
    solve_reduced_feedforward,
)
from dhm.control.tasks import ComTask, FrameTask, Gains, task_objective
from dhm.errors import (
    ProblemInfeasibleError,
    SimulationError,
    SolverFailedError,
    SolverNotFoundError,
)

from .control_fixtures import controller, moving_state, standing


@pytest.fixture(scope="module")
def ctrl():
    return controller("female", 5)


def test_friction_pyramid_keeps_forces_inside_the_cone_with_margin():
    fm = FrictionModel(mu=0.8, margin_n=0.5, min_normal_force_n=1.0)
    e, h = friction_pyramid(fm)
    inside = np.array([0.2, 0.1, 10.0])
    assert np.all(e @ inside <= h)
    # Any force satisfying the pyramid is inside the Coulomb cone (inner approximation).
    rng = np.random.default_rng(0)
    for f in rng.normal(size=(2000, 3)) * [5, 5, 1] + [0, 0, 5]:
        if np.all(e @ f <= h):
            assert np.hypot(f[0], f[1]) <= fm.mu * f[2]
    on_edge = np.array([fm.pyramid_mu * 10.0, 0.0, 10.0])  # on a facet: violates the margin
    assert np.any(e @ on_edge > h)


def test_corner_jacobian_matches_finite_differences(ctrl):
    state = moving_state(ctrl)
    foot = ctrl.contacts[0]
    j = foot.force_jacobian(state)
    eps = 1e-7
    model = ctrl.model
    p0 = foot.corner_positions_m(state).ravel()
    for k in (0, 4, 8, 20):  # base translation, base rotation, legs
        dv = np.zeros(45)
        dv[k] = eps
        q1 = pin.integrate(model, state.q, dv)
        p1 = foot.corner_positions_m(ctrl.state(q1, np.zeros(45))).ravel()
        np.testing.assert_allclose((p1 - p0) / eps, j[:, k], atol=1e-5)
    # The corner forces' generalised force equals the sole wrench through the sole Jacobian.
    f = np.random.default_rng(1).normal(size=12)
    w = foot.wrench_at_frame(state, f)
    np.testing.assert_allclose(j.T @ f, state.frames[foot.frame].jacobian.T @ w, atol=1e-10)


def test_frame_task_target_is_pd_minus_drift(ctrl):
    state = moving_state(ctrl)
    task = FrameTask("r_palm", 1.0, Gains(100.0, 20.0))
    f = state.frames["r_palm"]
    task.set_reference(f.position_m + [0.01, 0.0, 0.0], f.rotation)
    expected = np.zeros(6)
    expected[0] = 100.0 * 0.01
    expected += 20.0 * (0.0 - f.velocity)
    np.testing.assert_allclose(task.compute_target(state), expected - f.drift, atol=1e-12)
    obj = task_objective(task, state)
    a, b = task.compute_jacobian(state), task.compute_target(state)
    x = np.random.default_rng(2).normal(size=45)
    cost = 0.5 * x @ obj.H @ x + obj.c @ x
    assert cost == pytest.approx(np.sum((a @ x - b) ** 2) - b @ b, rel=1e-9)


def test_com_drift_is_the_com_acceleration_at_zero_qdd(ctrl):
    state = moving_state(ctrl)
    model, data = ctrl.model, ctrl.model.createData()
    qdd = np.random.default_rng(4).normal(size=45)
    pin.centerOfMass(model, data, state.q, state.v, qdd)
    np.testing.assert_allclose(data.acom[0], state.com_jacobian @ qdd + state.com_drift,
                               atol=1e-9)


def test_feedforward_torques_are_inverse_dynamics_with_the_contact_forces(ctrl):
    q = standing("female", 5).q
    state = ctrl.state(q, np.zeros(45))
    qp = build_feedforward_qp(state, ctrl.tasks, ctrl.contacts, ctrl.config.friction,
                              ctrl.torque_limits_nm)
    sol = solve_feedforward(qp, "daqp")
    j_c = contact_jacobian(state, ctrl.contacts)
    rnea = pin.rnea(ctrl.model, ctrl.model.createData(), q, np.zeros(45), sol.qdd)
    generalised = rnea - j_c.T @ sol.forces_n
    np.testing.assert_allclose(generalised[6:], sol.tau, atol=1e-6)
    np.testing.assert_allclose(generalised[:6], 0.0, atol=1e-6)  # the root is unactuated
    # Newton for the whole body: the ground forces carry the weight and accelerate the CoM.
    a_com = state.com_jacobian @ sol.qdd + state.com_drift
    total = sol.forces_n.reshape(-1, 3).sum(axis=0)
    np.testing.assert_allclose(total, state.mass_kg * (a_com + [0.0, 0.0, 9.81]), atol=1e-6)
    assert np.abs(a_com).max() < 1e-3  # and quasi-static it is
    for foot in ctrl.contacts:
        f = state.frames[foot.frame]
        np.testing.assert_allclose(f.jacobian @ sol.qdd + f.drift, 0.0, atol=1e-8)
    # Friction constraints hold in the QP's own solution.
    x = np.concatenate([sol.qdd, sol.tau, sol.forces_n])
    assert np.all(qp.problem.G @ x <= qp.problem.h + 1e-8)
    e, h = friction_pyramid(ctrl.config.friction)
    for f in sol.forces_n.reshape(-1, 3):
        assert np.all(e @ f <= h + 1e-8) and f[2] >= ctrl.config.friction.min_normal_force_n - 1e-8


def test_feedforward_solution_holds_while_moving(ctrl):
    state = moving_state(ctrl)
    sol = solve_feedforward(build_feedforward_qp(state, ctrl.tasks, ctrl.contacts,
                                                 ctrl.config.friction, ctrl.torque_limits_nm),
                            "daqp")
    rnea = pin.rnea(ctrl.model, ctrl.model.createData(), state.q, state.v, sol.qdd)
    j_c = contact_jacobian(state, ctrl.contacts)
    np.testing.assert_allclose((rnea - j_c.T @ sol.forces_n)[6:], sol.tau, atol=1e-6)


def test_an_infeasible_feedforward_qp_raises_and_keeps_the_problem(ctrl):
    state = ctrl.state(standing("female", 5).q, np.zeros(45))
    # 8 corners x 50 mg would need an upward CoM acceleration of 400 g: beyond every torque bound.
    heavy = FrictionModel(min_normal_force_n=50.0 * state.mass_kg * 9.81)
    with pytest.raises(SimulationError, match="feedforward QP is infeasible") as info:
        solve_feedforward(build_feedforward_qp(state, ctrl.tasks, ctrl.contacts, heavy,
                                               ctrl.torque_limits_nm), "daqp")
    assert info.value.problem is not None and info.value.problem.P.shape == (108, 108)
    assert isinstance(info.value, ProblemInfeasibleError)


def test_backend_errors_are_wrapped_by_cause_and_keep_the_backend_exception(monkeypatch):
    import qpsolvers

    from dhm.control import qp

    problem = qpsolvers.Problem(np.eye(2), np.zeros(2))
    with pytest.raises(SolverNotFoundError, match="not installed; available: ") as missing:
        qp.check_solver("no_such_solver")
    assert missing.value.exit_code == 2

    def broken(*args, **kwargs):
        raise ValueError("backend exploded")

    monkeypatch.setattr(qpsolvers, "solve_problem", broken)
    with pytest.raises(SolverFailedError, match="backend exploded") as failed:
        qp.solve(problem, "daqp", "test")
    assert isinstance(failed.value.__cause__, ValueError)
    assert failed.value.problem is problem and failed.value.exit_code == 8


@pytest.mark.parametrize("moving", [False, True])
def test_feedback_qp_balances_the_root_and_tracks_feasible_wrenches(ctrl, moving):
    state = (moving_state(ctrl) if moving
             else ctrl.state(standing("female", 5).q, np.zeros(45)))
    ff = solve_feedforward(build_feedforward_qp(state, ctrl.tasks, ctrl.contacts,
                                                ctrl.config.friction, ctrl.torque_limits_nm),
                           "daqp")
    f_com_d = np.array([5.0, -3.0, 2.0])
    w_end_d = np.array([1.0, 2.0, -1.0, 0.1, 0.0, -0.2])
    # Small wrenches are feasible: with a vanishing delta_f weight the QP returns them exactly
    # (eq. 30 at its optimum); with the seed's weights (1e4, 5e3 vs 1) F_com within 0.5 %
    # and W_end within 0.05 N or N m, the price of keeping delta_f small.
    exact = build_feedback_qp(state, "r_palm", ctrl.contacts, ctrl.config.friction,
                              ff.forces_n, f_com_d, w_end_d, FeedbackWeights(contact_force=1e-9))
    fb = solve_feedback(exact, state, "r_palm", ctrl.contacts, "daqp")
    if not moving:  # while moving, the feedforward forces may sit on a friction bound already
        np.testing.assert_allclose(fb.com_force_n, f_com_d, atol=1e-6)
        np.testing.assert_allclose(fb.hand_wrench, w_end_d, atol=1e-6)
    problem = build_feedback_qp(state, "r_palm", ctrl.contacts, ctrl.config.friction,
                                ff.forces_n, f_com_d, w_end_d)
    fb = solve_feedback(problem, state, "r_palm", ctrl.contacts, "daqp")
    if not moving:
        np.testing.assert_allclose(fb.com_force_n, f_com_d, rtol=5e-3)
        np.testing.assert_allclose(fb.hand_wrench, w_end_d, atol=0.05)
    # Static equilibrium (eq. 28): the root rows are balanced by the extra ground forces.
    j_c = contact_jacobian(state, ctrl.contacts)
    root = (state.com_jacobian.T @ fb.com_force_n + state.frames["r_palm"].jacobian.T
            @ fb.hand_wrench - j_c.T @ fb.delta_forces_n)[:6]
    np.testing.assert_allclose(root, 0.0, atol=1e-6)
    np.testing.assert_allclose(fb.tau, feedback_torques(state, "r_palm", ctrl.contacts,
                                                        fb.com_force_n, fb.hand_wrench,
                                                        fb.delta_forces_n))
    # Friction on f_c + delta f_c (eq. 29).
    e, h = friction_pyramid(ctrl.config.friction)
    for f in (ff.forces_n + fb.delta_forces_n).reshape(-1, 3):
        assert np.all(e @ f <= h + 1e-8)


def _bent_arm_state(ctrl):
    q = standing("female", 5).q.copy()
    for joint, angle in (("r_shoulder_flexion", 0.6), ("r_elbow_flexion", 1.2),
                         ("r_wrist_flexion", 0.3)):  # a well-conditioned arm
        q[ctrl.model.joints[ctrl.model.getJointId(joint)].idx_q] = angle
    return ctrl.state(q, np.zeros(45))


def _hand_mobility(ctrl, state, frames=("r_palm",)):
    j = hand_jacobian(state, frames)[:, ctrl.rho_v]
    m = state.mass_matrix[np.ix_(ctrl.rho_v, ctrl.rho_v)]
    return j @ np.linalg.solve(m, j.T) + ctrl.config.pinv_damping**2 * np.eye(len(j))


def test_hand_deviation_metric_keeps_the_force_rows_weight_and_prices_moments(ctrl):
    state = _bent_arm_state(ctrl)
    mobility = _hand_mobility(ctrl, state)
    metric = hand_deviation_metric(mobility)
    assert np.trace(metric[:3, :3]) == pytest.approx(3.0)
    np.testing.assert_allclose(metric, metric.T)
    assert np.all(np.linalg.eigvalsh(metric) > 0.0)
    # A moment moves the light hand far more than a force does (kg m^2 against kg).
    assert np.diag(metric)[3:].min() > 100.0 * np.diag(metric)[:3].max()
    # Scale-free: the QP does not change when the mobility is scaled.
    ff = solve_feedforward(build_feedforward_qp(state, ctrl.tasks, ctrl.contacts,
                                                ctrl.config.friction, ctrl.torque_limits_nm),
                           "daqp")
    args = (state, "r_palm", ctrl.contacts, ctrl.config.friction, ff.forces_n,
            np.array([-100.0, 0.0, 0.0]), np.zeros(6))
    a = solve_feedback(build_feedback_qp(*args, hand_mobility=mobility), state, "r_palm",
                       ctrl.contacts, "daqp")
    b = solve_feedback(build_feedback_qp(*args, hand_mobility=7.0 * mobility), state,
                       "r_palm", ctrl.contacts, "daqp")
    np.testing.assert_allclose(a.hand_wrench, b.hand_wrench, atol=1e-6)


@pytest.mark.parametrize("com_force_x_n", [-100.0, -300.0])
def test_mobility_weighting_keeps_an_unbalanced_demand_off_the_wrist(ctrl, com_force_x_n):
    # A CoM force the feet cannot give with the hand wrench at W^d: the QP must give way
    # somewhere. With the seed's plain weight it puts a moment of tens of N m on the hand (the
    # cheapest base moment there is), which the light hand turns into an angular acceleration
    # of 1e4-1e5 rad/s^2; weighted by mobility it gives way in force, and the hand's angular
    # acceleration stays a few hundred rad/s^2 at most.
    state = _bent_arm_state(ctrl)
    mobility = _hand_mobility(ctrl, state)
    ff = solve_feedforward(build_feedforward_qp(state, ctrl.tasks, ctrl.contacts,
                                                ctrl.config.friction, ctrl.torque_limits_nm),
                           "daqp")
    j_c = contact_jacobian(state, ctrl.contacts)
    angular = {}
    for weighted in (False, True):
        problem = build_feedback_qp(state, "r_palm", ctrl.contacts, ctrl.config.friction,
                                    ff.forces_n, np.array([com_force_x_n, 0.0, 0.0]),
                                    np.zeros(6), hand_mobility=mobility if weighted else None)
        fb = solve_feedback(problem, state, "r_palm", ctrl.contacts, "daqp")
        root = (state.com_jacobian.T @ fb.com_force_n + state.frames["r_palm"].jacobian.T
                @ fb.hand_wrench - j_c.T @ fb.delta_forces_n)[:6]
        np.testing.assert_allclose(root, 0.0, atol=1e-6)  # eq. 28 holds either way
        angular[weighted] = float(np.linalg.norm((mobility @ fb.hand_wrench)[3:6]))
    assert angular[False] > 1e4
    assert angular[True] < 0.01 * angular[False]


def test_initial_hand_damping_is_beta_times_the_arm_operational_inertia(ctrl):
    q = standing("female", 5).q.copy()
    for joint, angle in (("r_shoulder_flexion", 0.6), ("r_elbow_flexion", 1.2),
                         ("r_wrist_flexion", 0.3)):  # a well-conditioned arm
        q[ctrl.model.joints[ctrl.model.getJointId(joint)].idx_q] = angle
    state = ctrl.state(q, np.zeros(45))
    j = state.frames["r_palm"].jacobian[:, ctrl.rho_v]
    m = state.mass_matrix[np.ix_(ctrl.rho_v, ctrl.rho_v)]
    b = initial_hand_damping(dynamic_pseudo_inverse(j, m, damping=0.0), 10.0 * m)
    lam = np.linalg.inv(j @ np.linalg.solve(m, j.T))
    np.testing.assert_allclose(b, 10.0 * lam, rtol=1e-8, atol=1e-8)
    # The damped pseudo-inverse is a right inverse of J up to O(lambda^2).
    j_pinv = dynamic_pseudo_inverse(j, m, 1e-4)
    np.testing.assert_allclose(j @ j_pinv, np.eye(6), atol=1e-4)
    # The controller's one computation per period: J^+, the mobility and its inverse together.
    space = hand_operational_space(j, m, 0.15)
    np.testing.assert_allclose(space.mobility, j @ np.linalg.solve(m, j.T) + 0.15**2 * np.eye(6))
    np.testing.assert_allclose(space.inertia @ space.mobility, np.eye(6), atol=1e-9)
    np.testing.assert_allclose(space.j_pinv, dynamic_pseudo_inverse(j, m, 0.15))


def test_com_task_pulls_toward_its_reference(ctrl):
    state = ctrl.state(standing("female", 5).q, np.zeros(45))
    task = ComTask(1.0, Gains(25.0))
    task.set_reference(state.com_m + [0.02, 0.0, 0.0])
    assert task.compute_target(state)[0] == pytest.approx(25.0 * 0.02 - state.com_drift[0])


def test_foot_contact_geometry_matches_the_skeleton(ctrl):
    state = ctrl.state(standing("female", 5).q, np.zeros(45))
    for foot in ctrl.contacts:
        assert isinstance(foot, FootContact) and foot.n_forces == 12
        corners = foot.corner_positions_m(state)
        np.testing.assert_allclose(corners[:, 2], 0.0, atol=1e-6)  # flat on the ground


def test_joint_limit_accelerations_stop_joints_before_their_limits():
    from dhm.control.feedforward import MAX_LIMIT_BRAKING, joint_limit_accelerations

    lower, upper = np.array([-1.0, 0.0, -1.0]), np.array([1.0, 2.0, 1.0])
    q = np.array([0.0, 0.001, 0.99])
    v = np.array([0.0, -0.5, 2.0])
    lo, hi = joint_limit_accelerations(q, v, lower, upper, horizon_s=0.05)
    t = 0.05
    # Accelerating at the bound for the horizon lands exactly on the limit.
    np.testing.assert_allclose(q[0] + v[0] * t + 0.5 * hi[0] * t**2, upper[0])
    np.testing.assert_allclose(q[0] + v[0] * t + 0.5 * lo[0] * t**2, lower[0])
    # A joint heading into its limit must brake, but never by more than MAX_LIMIT_BRAKING.
    assert lo[1] == pytest.approx(min(2 * (lower[1] - q[1] - v[1] * t) / t**2,
                                      MAX_LIMIT_BRAKING))
    assert hi[2] == -MAX_LIMIT_BRAKING and lo[2] <= hi[2]
    # Per-joint caps: the same joints with 200 rad/s^2 allowed on the third.
    lo2, hi2 = joint_limit_accelerations(q, v, lower, upper, horizon_s=0.05,
                                         max_braking=np.array([20.0, 20.0, 200.0]))
    assert hi2[2] == pytest.approx(2 * (upper[2] - q[2] - v[2] * t) / t**2) and hi2[2] < -20.0
    np.testing.assert_array_equal(lo2[:2], lo[:2])
    # A joint past its limit gets a consistent (non-crossed) interval.
    lo, hi = joint_limit_accelerations(np.array([1.2]), np.array([1.0]), np.array([-1.0]),
                                       np.array([1.0]))
    assert lo[0] <= hi[0] <= 0.0


def test_expected_hand_wrench_enters_the_feedforward_dynamics(ctrl):
    """With an anticipated load, tau_ff = RNEA - J_c^T f - J_hand^T W (seed 001 eq. 1)."""
    q = standing("female", 5).q
    state = ctrl.state(q, np.zeros(45))
    wrench = np.array([0.0, 0.0, -20.0, 0.0, 0.0, 0.0])  # a 2 kg part in the hand
    j_hand = state.frames["r_palm"].jacobian
    qp = build_feedforward_qp(state, ctrl.tasks, ctrl.contacts, ctrl.config.friction,
                              ctrl.torque_limits_nm, expected_generalised_force=j_hand.T @ wrench)
    sol = solve_feedforward(qp, "daqp")
    rnea = pin.rnea(ctrl.model, ctrl.model.createData(), q, np.zeros(45), sol.qdd)
    j_c = contact_jacobian(state, ctrl.contacts)
    np.testing.assert_allclose((rnea - j_c.T @ sol.forces_n - j_hand.T @ wrench)[6:], sol.tau,
                               atol=1e-6)
    # The feet now carry the part as well.
    a_com = state.com_jacobian @ sol.qdd + state.com_drift
    total = sol.forces_n.reshape(-1, 3).sum(axis=0)
    assert total[2] == pytest.approx(state.mass_kg * (9.81 + a_com[2]) + 20.0, rel=1e-6)


def test_the_arms_may_brake_harder_than_the_contact_carried_joints(ctrl):
    from dhm.control.feedforward import MAX_ARM_LIMIT_BRAKING, MAX_LIMIT_BRAKING

    names = list(ctrl.model.names)[2:]
    cap = dict(zip(names, ctrl.limit_braking, strict=True))
    assert cap["r_wrist_deviation"] == cap["l_shoulder_flexion"] == MAX_ARM_LIMIT_BRAKING
    assert cap["r_ankle_inversion"] == cap["l_knee_flexion"] == cap["lumbar_flexion"] \
        == MAX_LIMIT_BRAKING


@pytest.mark.parametrize("solver", ["daqp", "proxqp"])
def test_feedforward_with_tau_eliminated_has_the_same_optimum(ctrl, solver):
    """69 variables (qdd, f) instead of 108 (qdd, tau, f): the same solution, torque bounds
    included (a torque bound cut to 60 % of the free optimum's largest torque binds)."""
    state = moving_state(ctrl)
    args = (state, ctrl.tasks, ctrl.contacts, ctrl.config.friction)
    rest = (ctrl.config.regularisation, None, None, ctrl.joint_limits, ctrl.limit_braking)
    free = solve_feedforward(build_feedforward_qp(*args, ctrl.torque_limits_nm, *rest), "daqp")
    limits = ctrl.torque_limits_nm.copy()
    worst = int(np.argmax(np.abs(free.tau) / limits))
    limits[worst] = 0.6 * abs(free.tau[worst])
    for bounds in (ctrl.torque_limits_nm, limits):
        full = solve_feedforward(build_feedforward_qp(*args, bounds, *rest), "daqp")
        reduced_qp = build_reduced_feedforward_qp(*args, bounds, *rest)
        assert reduced_qp.qp.H.shape == (69, 69)
        reduced = solve_reduced_feedforward(reduced_qp, solver)
        tol = 1e-6 if solver == "daqp" else 1e-4
        for a, b in ((full.qdd, reduced.qdd), (full.tau, reduced.tau),
                     (full.forces_n, reduced.forces_n)):
            np.testing.assert_allclose(b, a, atol=tol * max(1.0, np.abs(a).max()))
        assert np.all(np.abs(reduced.tau) <= bounds + 1e-6)
    assert abs(reduced.tau[worst]) == pytest.approx(limits[worst], rel=1e-6)
    # tau is still the inverse dynamics with the contact forces (the root unactuated).
    rnea = pin.rnea(ctrl.model, ctrl.model.createData(), state.q, state.v, reduced.qdd)
    generalised = rnea - contact_jacobian(state, ctrl.contacts).T @ reduced.forces_n
    np.testing.assert_allclose(generalised[6:], reduced.tau, atol=1e-5)
    np.testing.assert_allclose(generalised[:6], 0.0, atol=1e-5)


def test_dense_feedback_qp_is_the_qpsolvers_one(ctrl):
    """The feedback QP handed to DAQP directly solves to what qpsolvers gives."""
    state = moving_state(ctrl)
    ff = solve_feedforward(build_feedforward_qp(state, ctrl.tasks, ctrl.contacts,
                                                ctrl.config.friction, ctrl.torque_limits_nm),
                           "daqp")
    args = (state, "r_palm", ctrl.contacts, ctrl.config.friction, ff.forces_n,
            np.array([3.0, -2.0, 1.0]), np.array([4.0, 1.0, -2.0, 0.1, 0.0, 0.2]))
    a = solve_feedback(build_feedback_qp(*args), state, "r_palm", ctrl.contacts, "daqp")
    for solver in ("daqp", "proxqp"):
        b = solve_feedback(build_feedback_qp(*args, dense=True), state, "r_palm",
                           ctrl.contacts, solver)
        np.testing.assert_allclose(b.tau, a.tau, atol=1e-4 * np.abs(a.tau).max())
        np.testing.assert_allclose(b.hand_wrench, a.hand_wrench, atol=1e-4)


def test_state_mass_matrix_is_the_full_symmetric_crba(ctrl):
    """compute_state takes M from computeAllTerms as is: both triangles must be filled."""
    state = moving_state(ctrl)
    m = pin.crba(ctrl.model, ctrl.model.createData(), state.q)
    m = np.triu(m) + np.triu(m, 1).T
    np.testing.assert_allclose(state.mass_matrix, m, atol=1e-12)
    g = pin.computeGeneralizedGravity(ctrl.model, ctrl.model.createData(), state.q)
    np.testing.assert_allclose(state.gravity, g, atol=1e-10)


def test_warm_started_daqp_finds_the_cold_optimum(ctrl):
    """Started from another state's active set, DAQP still finds this QP's own optimum."""
    from dhm.control.qp import ACTIVE, WarmStart, solve

    args = (ctrl.tasks, ctrl.contacts, ctrl.config.friction, ctrl.torque_limits_nm,
            ctrl.config.regularisation, None, None, ctrl.joint_limits, ctrl.limit_braking)
    first = build_reduced_feedforward_qp(moving_state(ctrl, seed=3), *args).qp
    second = build_reduced_feedforward_qp(moving_state(ctrl, seed=8), *args).qp
    warm = WarmStart()
    solve(first, "daqp", "test", warm)
    assert warm.flags is not None and np.count_nonzero(warm.flags & ACTIVE) > 0
    cold = solve(second, "daqp", "test")
    np.testing.assert_allclose(solve(second, "daqp", "test", warm), cold,
                               atol=1e-7 * np.abs(cold).max())
