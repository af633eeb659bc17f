"""The controller standing and reaching under PyBullet physics (F05 and M95 bodies)."""

import ctypes
from functools import cache

import numpy as np
import pybullet as pb
import pytest

from dhm.control.posture import reach_posture
from dhm.errors import InputError, ReachError, SimulationError, UnknownNameError
from dhm.planning import movement_time, plan_hand_trajectory
from dhm.sim.runner import MotionPlan, PoseTargets, run
from dhm.sim.world import HandWrench, VirtualSpring, World, WorldConfig

from .control_fixtures import CONTROL_BODIES, body, controller, standing, table_target

MU = 0.8
START_S, HOLD_S = 0.5, 1.0
#: The insert the hand reaches for: a 6 cm cube (docs/planning.md: 1.3 s at 45 cm).
INSERT_M = 0.06


def _setup(key, config=None):
    skeleton, urdf = body(*key)
    world = World(config or WorldConfig())
    world.add_human(urdf, standing(*key).q)
    return world, controller(*key)


@cache
def _reach_plan(key):
    skeleton, urdf = body(*key)
    start = standing(*key)
    target = table_target(*key)
    goal = reach_posture(urdf, skeleton, target, start=start)
    ctrl = controller(*key)
    s0 = ctrl.state(start.q, np.zeros(45)).frames["r_palm"]
    s1 = ctrl.state(goal.q, np.zeros(45)).frames["r_palm"]
    duration = movement_time(float(np.linalg.norm(target - s0.position_m)), INSERT_M, INSERT_M,
                             INSERT_M, 0.0)
    hand = plan_hand_trajectory([s0.position_m, s1.position_m], [s0.rotation, s1.rotation],
                                duration)
    return target, goal, hand, duration


#: World settings other than the defaults: the physics before issue 15 (every link against the
#: plane, sequential impulse solver) and the box ground.
REFERENCE_GROUND = (("ground_links", "all"), ("constraint_solver", "si"))
BOX_GROUND = (("ground_shape", "box"),)


@cache
def _reach(key, force_n=0.0, substeps=4, world=()):
    world, ctrl = _setup(key, WorldConfig(physics_substeps=substeps, **dict(world)))
    target, goal, hand, duration = _reach_plan(key)
    plan = MotionPlan(PoseTargets.of(ctrl, standing(*key).q), PoseTargets.of(ctrl, goal.q), hand,
                      START_S, duration)
    if force_n:
        world.add_load(HandWrench("r_palm", (force_n, force_n, force_n)))
    try:
        return run(world, ctrl, START_S + duration + HOLD_S, (plan,)), target, duration
    finally:
        world.close()


#: Contacts engage from zero load during the first control periods after the body is placed
#: (lateral forces up to 0.8 x normal on a few points for 3 periods); the friction check starts
#: after this settling time, the sole displacement check covers the whole run.
SETTLE_S = 0.1


def _balanced(trace, max_sole_motion_m=1e-3):
    soles = trace.array("soles_m")
    assert np.abs(soles - soles[0]).max() < max_sole_motion_m, "a foot moved"
    settled = trace.array("time_s") >= SETTLE_S
    ratio = trace.array("max_friction_ratio")[settled]
    assert ratio.max() < MU, "a loaded foot contact reached the friction cone"
    assert not any(trace.other_contacts), set(sum(trace.other_contacts, ()))


@pytest.mark.parametrize("key", CONTROL_BODIES)
def test_quiet_stance_for_10_s(key):
    world, ctrl = _setup(key)
    try:
        trace = run(world, ctrl, 10.0)
    finally:
        world.close()
    com = trace.array("com_m")
    assert np.linalg.norm(com[:, :2] - com[0, :2], axis=1).max() < 0.01
    _balanced(trace)
    weight = ctrl.state(standing(*key).q, np.zeros(45)).mass_kg * 9.81
    assert np.mean(trace.normal_force_n[100:]) == pytest.approx(weight, rel=0.01)


@pytest.mark.parametrize("key", CONTROL_BODIES)
def test_reach_to_a_table_point_along_a_minimum_jerk_path(key):
    trace, target, duration = _reach(key)
    assert 0.9 < duration < 1.6  # Fitts: a 6 cm insert about 0.4 m away
    t = trace.array("time_s")
    moving = (t >= START_S) & (t <= START_S + duration)
    error = trace.hand_error_m
    assert np.linalg.norm(trace.hand_m[-1] - target) < 0.01
    assert np.sqrt(np.mean(error[moving] ** 2)) < 0.02
    _balanced(trace)
    # The hand really travelled: from rest to more than 30 cm away.
    assert np.linalg.norm(trace.hand_m[-1] - trace.hand_m[0]) > 0.3


@pytest.mark.parametrize("key", CONTROL_BODIES)
def test_reach_with_a_3_n_force_on_each_axis_at_the_hand(key):
    trace, target, _ = _reach(key, force_n=3.0)
    assert np.linalg.norm(trace.hand_m[-1] - target) < 0.03
    _balanced(trace)
    free, _, _ = _reach(key)
    # The load is felt: the loaded hand tracks less well than the free one.
    assert trace.hand_error_m.max() > free.hand_error_m.max()


@pytest.mark.parametrize("key", CONTROL_BODIES)
def test_out_of_reach_target_is_reported_before_simulation(key):
    skeleton, urdf = body(*key)
    far = table_target(*key) + [1.6, 0.0, 0.0]  # 2 m in front of the body
    with pytest.raises(ReachError, match="2.0"):
        reach_posture(urdf, skeleton, far, start=standing(*key))


def _sole_motion_m(trace):
    soles = trace.array("soles_m")
    return float(np.abs(soles - soles[0]).max())


def _hand_rms_m(trace):
    return float(np.sqrt(np.mean(trace.hand_error_m**2)))


def _slides_or_fails(key, substeps, world=()):
    """Whether the soles slide more than 2 mm during the reach (or the QP fails)."""
    try:
        trace, _, _ = _reach(key, substeps=substeps, world=world)
    except SimulationError:
        return True  # failing outright is a worse outcome still
    return _sole_motion_m(trace) > 2e-3


def test_four_physics_substeps_are_needed_for_quiet_feet():
    """The sub-step choice (docs/control.md): on the plane, 2 steps of 5 ms let the soles slide
    or fail the feedforward QP, today and in the reference world; 4 steps of 2.5 ms hold them."""
    key = ("male", 95)
    assert _sole_motion_m(_reach(key)[0]) < 1e-3
    assert _sole_motion_m(_reach(key, world=REFERENCE_GROUND)[0]) < 1e-3
    assert _slides_or_fails(key, 2)
    assert _slides_or_fails(key, 2, REFERENCE_GROUND)


def test_on_the_box_ground_two_substeps_hold_the_feet_but_track_the_hand_worse():
    """The box ground holds the soles with 2 sub-steps, yet the hand follows its path less well
    than with 4, so 4 stay (docs/control.md)."""
    key = ("male", 95)
    four, _, _ = _reach(key, world=BOX_GROUND)
    two, _, _ = _reach(key, substeps=2, world=BOX_GROUND)
    assert _sole_motion_m(four) < 0.2e-3 and _sole_motion_m(two) < 1e-3
    assert _hand_rms_m(four) < 0.95 * _hand_rms_m(two)


def test_only_the_sole_boxes_touch_the_ground_at_the_controllers_corners():
    """The soles-only world: 8 contact points, one under each sole corner the controller
    assumes (dhm.control.contacts); the toes carry nothing and stay at the ground."""
    key = ("female", 5)
    world, ctrl = _setup(key, WorldConfig(ground_links="soles"))
    try:
        trace = run(world, ctrl, 0.5)
        contacts = world.contacts()
        toes = [pb.getAABB(world.human.body, world.link_index(n),
                           physicsClientId=world.client_id)[0][2] for n in ("r_toes", "l_toes")]
        q, v = world.human.read_state()
    finally:
        world.close()
    assert len(contacts) == 8 and {c.link for c in contacts} == {"r_foot", "l_foot"}
    state = ctrl.state(q, v)
    corners = np.vstack([c.corner_positions_m(state) for c in ctrl.contacts])
    points = np.array([c.position_m for c in contacts])
    distance = np.linalg.norm(points[:, None, :2] - corners[None, :, :2], axis=2)
    assert sorted(distance.argmin(axis=1)) == list(range(8))  # one point per corner
    assert distance.min(axis=1).max() < 2e-3
    assert min(toes) > -1e-3
    weight = state.mass_kg * 9.81
    assert np.mean(trace.normal_force_n[-20:]) == pytest.approx(weight, rel=0.01)


def test_with_every_link_against_the_ground_the_toes_add_contact_points():
    """The reference (and default) world: the toes touch too, up to 14 points; the 8 sole
    points of the soles-only world are the lever (docs/control.md)."""
    key = ("female", 5)
    world, ctrl = _setup(key, WorldConfig(**dict(REFERENCE_GROUND)))
    counts, links = [], set()
    try:
        def count(_k, _step):
            contacts = world.contacts()
            counts.append(len(contacts))
            links.update(c.link for c in contacts)
        run(world, ctrl, 0.5, record_contacts=False, after_step=count)
    finally:
        world.close()
    assert max(counts) > 8
    assert {"r_toes", "l_toes"} <= links


def test_choosing_a_constraint_solver_prints_nothing(capfd):
    """PyBullet announces a solver switch on stdout; the world silences it (JSON output)."""
    World(WorldConfig(constraint_solver="dantzig")).close()
    World(WorldConfig(constraint_solver="pgs")).close()
    ctypes.CDLL(None).fflush(None)
    assert capfd.readouterr().out == ""


@pytest.mark.parametrize("load", [
    HandWrench("r_palm", (30.0, -20.0, 50.0)),
    "spring",
])
def test_hand_loads_change_the_body_momentum_as_newton_says(load):
    """In zero gravity and without contacts, d(m v_com)/dt equals the applied force."""
    key = ("female", 5)
    skeleton, urdf = body(*key)
    # A 2 ms step: short enough that the palm, and so the spring force, hardly move in it.
    world = World(WorldConfig(gravity_m_s2=0.0, control_dt_s=0.002, physics_substeps=2))
    try:
        q = standing(*key).q.copy()
        q[2] += 1.0  # float above the ground
        bridge = world.add_human(urdf, q)
        ctrl = controller(*key)
        palm = world.frame_position_m("r_palm")
        if load == "spring":  # a virtual object 2-3 cm from the palm: forces of tens of N
            load = VirtualSpring("r_palm", tuple(palm + [0.02, -0.03, 0.01]), (0.1, 0.1, 0.1),
                                 (1000.0, 500.0, 2000.0))
        world.add_load(load)
        force = (np.asarray(load.force_n) if isinstance(load, HandWrench)
                 else load.force_n(palm))
        world.step(np.zeros(39))
        q1, v1 = bridge.read_state()
        state = ctrl.state(q1, v1)
        momentum = state.mass_kg * state.com_velocity_m_s
        np.testing.assert_allclose(momentum, force * world.config.control_dt_s, rtol=0.02)
    finally:
        world.close()


def test_virtual_spring_acts_only_inside_its_region():
    spring = VirtualSpring("r_palm", (1.0, 0.0, 1.0), (0.05, 0.05, 0.05))
    np.testing.assert_allclose(spring.force_n(np.array([1.02, 0.0, 1.0])), [-20.0, 0.0, 0.0])
    np.testing.assert_allclose(spring.force_n(np.array([1.2, 0.0, 1.0])), 0.0)


def test_static_boxes_collide_with_the_body():
    """The hand, commanded 1 cm into a block beside it, presses on the block and stays out."""
    key = ("female", 5)
    world, ctrl = _setup(key)
    try:
        with pytest.raises(UnknownNameError, match="no link 'r_hnad'") as unknown:
            world.link_index("r_hnad")
        assert isinstance(unknown.value.__cause__, KeyError)
        hand = world.link_index("r_hand")
        lowest = pb.getAABB(world.human.body, hand, physicsClientId=world.client_id)[0]
        palm = world.frame_position_m("r_palm")
        # A block just outside the hanging hand (the thigh is on its inner side).
        surface_y = lowest[1] - 0.002
        world.add_box((palm[0], surface_y - 0.015, palm[2]), (0.02, 0.015, 0.02))
        f = ctrl.state(standing(*key).q, np.zeros(45)).frames["r_palm"]
        ctrl.hand_task.set_reference(f.position_m + [0.0, -0.012, 0.0], f.rotation)
        trace = run(world, ctrl, 0.5)
        assert all("r_hand" in links for links in trace.other_contacts[-20:])
        pressing = sum(c.normal_force_n for c in world.contacts() if c.link == "r_hand")
        assert pressing > 1.0
        # The block is rigid: the hand stops at its surface (contact distance < 0 = depth).
        depth = -min(cp[8] for cp in pb.getContactPoints(bodyA=world.human.body, linkIndexA=hand,
                                                         physicsClientId=world.client_id))
        assert depth < 0.003
    finally:
        world.close()


def test_consecutive_plans_hand_orientation_references_meet_when_the_root_moves():
    # Two movements whose postures differ in the root's pose: the hand orientation read from
    # the reference posture must end the first movement where it starts the second (with the
    # root held at the first posture's pose it jumped by the root's rotation).
    import pinocchio as pin

    key = CONTROL_BODIES[0]
    skeleton, urdf = body(*key)
    ctrl = controller(*key)
    start = standing(*key).q
    mid = start.copy()
    tilt = pin.Quaternion(pin.exp3(np.array([0.0, 0.15, 0.05])))  # the pelvis leans 9 deg
    mid[3:7] = tilt.coeffs()
    mid[0] += 0.03
    mid[7 + 24] += 0.4  # r_shoulder_flexion
    end = mid.copy()
    end[7 + 27] += 0.3  # r_elbow_flexion
    hand = plan_hand_trajectory([np.zeros(3), np.zeros(3)], [np.eye(3), np.eye(3)], 1.0)
    first = MotionPlan(PoseTargets.of(ctrl, start), PoseTargets.of(ctrl, mid), hand, 0.0, 1.0,
                       orientation_from_posture=True)
    second = MotionPlan(PoseTargets.of(ctrl, mid), PoseTargets.of(ctrl, end), hand, 1.0, 1.0,
                        orientation_from_posture=True)
    first.apply(ctrl, 1.0)
    r_end = ctrl.hand_task.rotation.copy()
    second.apply(ctrl, 1.0)
    r_start = ctrl.hand_task.rotation.copy()
    assert np.linalg.norm(pin.log3(r_end.T @ r_start)) < 1e-9
    # ... and it is the hand's orientation at the posture itself, root included.
    np.testing.assert_allclose(r_start, ctrl.state(mid, np.zeros(45)).frames["r_palm"].rotation,
                               atol=1e-9)
    # Halfway, the angular velocity reference is the derivative of that orientation.
    eps = 1e-6
    rots = []
    for t in (0.5 - eps, 0.5 + eps):
        first.apply(ctrl, t)
        rots.append(ctrl.hand_task.rotation.copy())
    first.apply(ctrl, 0.5)
    omega_fd = rots[0] @ pin.log3(rots[0].T @ rots[1]) / (2 * eps)
    np.testing.assert_allclose(ctrl.hand_task.twist[3:], omega_fd, atol=1e-5)


def test_two_hands_one_reaching_while_the_other_holds_its_place():
    # The two-hand controller (a second hand task, the learning chain over the trunk and both
    # arms): the left hand reaches to the table while the right one, already on the table,
    # keeps its place; both tracked, feet still.
    from dhm.control.controller import two_hand_chain

    key = ("female", 5)
    skeleton, urdf = body(*key)
    right = reach_posture(urdf, skeleton, table_target(*key), start=standing(*key))
    target = table_target(*key) * [1.0, -1.0, 1.0]
    goal = reach_posture(urdf, skeleton, target, hand="l_palm", start=right,
                         hold_hands=("r_palm",))
    ctrl = controller(*key, second_hand_frame="l_palm", rho_joints=two_hand_chain())
    assert len(ctrl.hand_tasks) == 2 and len(ctrl.rho_v) == 20
    ctrl.hold(right.q)
    s0 = ctrl.state(right.q, np.zeros(45)).frames["l_palm"]
    s1 = ctrl.state(goal.q, np.zeros(45)).frames["l_palm"]
    duration = movement_time(float(np.linalg.norm(target - s0.position_m)), INSERT_M,
                             INSERT_M, INSERT_M, 0.0)
    path = plan_hand_trajectory([s0.position_m, s1.position_m], [s0.rotation, s1.rotation],
                                duration)
    plan = MotionPlan(PoseTargets.of(ctrl, right.q), PoseTargets.of(ctrl, goal.q), path,
                      START_S, duration, hand_index=1)
    world = World(WorldConfig())
    try:
        world.add_human(urdf, right.q)
        trace = run(world, ctrl, START_S + duration + HOLD_S, (plan,))
    finally:
        world.close()
    hands, refs = trace.array("hands_m"), trace.array("hands_ref_m")
    assert hands.shape == (len(trace.time_s), 2, 3)
    error = np.linalg.norm(hands - refs, axis=2)
    assert error.max() < 0.01
    right_palm = hands[:, 0]
    assert np.linalg.norm(right_palm - right_palm[0], axis=1).max() < 0.005
    assert np.linalg.norm(hands[-1, 1] - target) < 0.01
    assert np.linalg.norm(hands[-1, 1] - hands[0, 1]) > 0.3
    _balanced(trace)


def test_a_held_part_weighs_on_the_body_and_moves_with_the_hand():
    # An insert as a rigid part: waiting, it is fixed in the world; held, its weight reaches the
    # ground through the hand and the body (Newton: the feet carry body + part); seated, it
    # stays where the hand left it; a new trial puts it back.
    key = ("female", 5)
    skeleton, urdf = body(*key)
    ctrl = controller(*key)
    world = World(WorldConfig())
    try:
        world.add_human(urdf, standing(*key).q)
        palm = world.frame_position_m("r_palm")
        start = palm + [0.0, 0.0, -0.14]  # at the finger tips of the hanging hand
        world.add_part("insert", (0.02, 0.02, 0.02), 0.5, start)
        weight = ctrl.state(standing(*key).q, np.zeros(45)).mass_kg * 9.81
        free = run(world, ctrl, 1.0)
        assert np.mean(free.normal_force_n[50:]) == pytest.approx(weight, rel=0.01)
        assert not np.any(world.interaction_wrench("r_palm"))
        world.hold_parts({"insert": "r_palm"})
        wrench = world.interaction_wrench("r_palm")
        arm = world.part_position_m("insert") - world.frame_position_m("r_palm")
        np.testing.assert_allclose(wrench[:3], [0.0, 0.0, -0.5 * 9.81])
        np.testing.assert_allclose(wrench[3:], np.cross(arm, wrench[:3]), atol=1e-12)
        ctrl.expected_hand_wrench = wrench  # the body knows what it holds
        held = run(world, ctrl, 1.0)
        assert np.mean(held.normal_force_n[50:]) == pytest.approx(weight + 0.5 * 9.81, rel=0.01)
        parts, hands = held.array("parts_m")[:, 0], held.array("hand_m")
        offset = np.linalg.norm(parts - hands, axis=1)
        assert offset.max() - offset.min() < 1e-3 and offset[0] == pytest.approx(0.14, abs=0.01)
        world.hold_parts({})  # seated where it is
        ctrl.expected_hand_wrench = np.zeros(6)
        seated_at = world.part_position_m("insert")
        seated = run(world, ctrl, 0.5)
        assert np.abs(seated.array("parts_m")[:, 0] - seated_at).max() < 1e-4
        assert np.mean(seated.normal_force_n[25:]) == pytest.approx(weight, rel=0.01)
        world.reset_human(standing(*key).q)
        np.testing.assert_allclose(world.part_position_m("insert"), start, atol=1e-9)
        with pytest.raises(InputError, match="no part named 'bolt'"):
            world.hold_parts({"bolt": "r_palm"})
        with pytest.raises(InputError, match="exists already"):
            world.add_part("insert", (0.02, 0.02, 0.02), 0.5, start)
        with pytest.raises(InputError, match="positive mass"):  # static: it would anchor a hand
            world.add_part("massless", (0.02, 0.02, 0.02), 0.0, start)
    finally:
        world.close()


def test_pybullet_internal_substeps_follow_the_explicit_ones():
    """One stepSimulation making the 4 sub-steps gives the trajectory of 4 calls (no loads)."""
    key = ("female", 5)
    traces = []
    for internal in (True, False):
        world, ctrl = _setup(key, WorldConfig(internal_substeps=internal))
        try:
            ctrl.hold(standing(*key).q)
            traces.append(run(world, ctrl, 0.3))
        finally:
            world.close()
    np.testing.assert_allclose(traces[0].array("q"), traces[1].array("q"), atol=1e-9)
    # Contact forces are reported per sub-step either way (PyBullet divides by its time step).
    np.testing.assert_allclose(traces[0].normal_force_n, traces[1].normal_force_n, rtol=1e-6)
    # The body did move (contacts engaging, balance): the comparison is not of a still body.
    assert np.abs(traces[0].array("q")[-1] - traces[0].array("q")[0]).max() > 1e-5


def test_a_failed_qp_says_what_the_body_touched_besides_its_feet_and_hands():
    # A 1.88 m man lifting a clip under a 1.74 m roof panel touched it with his head at
    # 3.11-3.18 s and the feedforward QP failed at 3.48 s; the error now says so (hands touch
    # parts by design, and contacts older than RECENT_CONTACT_S are left out).
    from dhm.sim.runner import RECENT_CONTACT_S, Trace, _touching

    trace = Trace(timings_ms={})
    for k, links in enumerate([("l_knee",), (), ("r_hand",), ("head", "r_hand"), ("head",),
                               (), ("r_forearm", "r_hand"), ("r_hand",)]):
        trace.time_s.append(0.1 * k)
        trace.other_contacts.append(links)
    assert RECENT_CONTACT_S == 0.5
    assert _touching(trace) == ("; the head touched something at t = 0.30-0.40 s, "
                                "the r forearm touched something at t = 0.60-0.60 s")
    trace.other_contacts[3:7] = [(), (), (), ("r_hand",)]
    assert _touching(trace) == ""
    assert _touching(Trace(timings_ms={})) == ""
