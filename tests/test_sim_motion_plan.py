"""Motion plans through via postures (issue 14): the body's references pass through them.

A free hand movement over an obstacle carries the posture solved at its via-point; the
references follow the minimum-jerk path through it in the tangent space at the start posture
(``MotionPlan.via``), with the hand path's passage time. Checked against the postures
themselves, finite differences, and the single-profile plan it generalises.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from dhm.control.comfort import ARM_DOFS
from dhm.errors import InputError
from dhm.sim.runner import MotionPlan, PoseTargets
from tests.control_fixtures import body, controller, standing, table_target

D_S, VIA_S, START_S = 1.6, 0.7, 2.0


@pytest.fixture(scope="module")
def postures():
    """Rest, a posture with the hand at a via-point and one with it at the table."""
    from dhm.control.posture import reach_posture

    skeleton, urdf = body("female", 5)
    rest = standing("female", 5)
    target = table_target("female", 5)
    via = reach_posture(urdf, skeleton, 0.5 * (rest.frame_positions_m["r_palm"] + target)
                        + [0.0, 0.0, 0.12], start=rest)
    end = reach_posture(urdf, skeleton, target, start=via)
    ctrl = controller("female", 5)
    return ctrl, [PoseTargets.of(ctrl, p.q) for p in (rest, via, end)]


def _plan(postures, via: bool) -> MotionPlan:
    _, (a, v, b) = postures
    return MotionPlan(a, b, None, START_S, D_S, via=(v,) if via else (),
                      via_s=(VIA_S,) if via else ())


def test_the_references_pass_through_the_via_posture_at_its_passage_time(postures):
    ctrl, (a, v, b) = postures
    plan = _plan(postures, via=True)
    model = ctrl.model
    for t, p in ((START_S, a), (START_S + VIA_S, v), (START_S + D_S, b)):
        ref = plan.body_reference(model, t)
        assert np.linalg.norm(pin.difference(model, ref.q, p.q)) < 1e-9
        assert np.linalg.norm(ref.com_m - p.com_m) < 1e-9
        assert np.linalg.norm(pin.log3(ref.torso[0].T @ p.torso_rotation)) < 1e-9
    # At rest at both ends, moving through the via posture.
    assert np.abs(plan.body_reference(model, START_S).v).max() < 1e-12
    assert np.abs(plan.body_reference(model, START_S + D_S).v).max() < 1e-12
    assert np.abs(plan.body_reference(model, START_S + VIA_S).v).max() > 0.05


def test_the_via_references_velocity_is_the_posture_derivative(postures):
    # Finite differences of the joint reference (root excluded: its tangent-space rate is
    # only close to the free flyer's velocity) against the reference velocity and acceleration.
    ctrl, _ = postures
    plan, model, h = _plan(postures, via=True), ctrl.model, 1e-5
    for t in (START_S + 0.3, START_S + VIA_S, START_S + 1.2):
        r0, r1, r2 = (plan.body_reference(model, t + k * h) for k in (-1, 0, 1))
        dq = pin.difference(model, r0.q, r2.q) / (2 * h)
        np.testing.assert_allclose(dq[6:], r1.v[6:], atol=1e-6)
        np.testing.assert_allclose((r2.v[6:] - r0.v[6:]) / (2 * h), r1.a[6:], atol=1e-4)
        np.testing.assert_allclose((r2.com_m - r0.com_m) / (2 * h), r1.com_velocity, atol=1e-6)


def test_without_via_postures_the_plan_follows_the_single_minimum_jerk_profile(postures):
    ctrl, (a, _, b) = postures
    plan, model = _plan(postures, via=False), ctrl.model
    ref = plan.body_reference(model, START_S + 0.5 * D_S)
    # s(1/2) = 1/2: halfway between the end postures in the tangent space.
    expected = pin.integrate(model, a.q, 0.5 * pin.difference(model, a.q, b.q))
    assert np.linalg.norm(pin.difference(model, ref.q, expected)) < 1e-12
    # The peak of ds/dt is 1.875 / D at mid-movement.
    np.testing.assert_allclose(ref.v, 1.875 / D_S * pin.difference(model, a.q, b.q),
                               atol=1e-12)


@pytest.mark.parametrize("via_s", [(0.0,), (D_S,), (0.5, 0.9)])
def test_a_via_posture_needs_one_passage_time_inside_the_movement(postures, via_s):
    _, (a, v, b) = postures
    with pytest.raises(InputError, match="passage time"):
        MotionPlan(a, b, None, START_S, D_S, via=(v,), via_s=via_s)


def test_a_hand_path_leaves_its_arm_to_the_hand_task_while_the_posture_holds_the_rest(postures):
    # A reach's arm follows its hand path: its posture rows weigh arm_posture_factor times
    # less (sqrt on the rows), every other joint as before; a plan without a hand path (a
    # hold) and the controller's hold() clear it.
    from dhm.planning.trajectory import plan_hand_trajectory

    ctrl, (a, _, b) = postures
    state = ctrl.state(a.q, np.zeros(ctrl.model.nv))
    palm = [ctrl.state(p.q, np.zeros(ctrl.model.nv)).frames["r_palm"] for p in (a, b)]
    path = plan_hand_trajectory([f.position_m for f in palm], [f.rotation for f in palm], D_S)
    arm = ctrl.hand_arm_joints[0]
    names = list(ctrl.model.names)[2:]
    assert {names[i] for i in np.flatnonzero(arm)} == {f"r_{dof}" for dof in ARM_DOFS}
    before = np.diag(ctrl.posture_task.compute_jacobian(state)[:, 6:]).copy()
    MotionPlan(a, b, path, START_S, D_S, arm_posture_factor=0.01).apply(ctrl, START_S + 0.5)
    during = np.diag(ctrl.posture_task.compute_jacobian(state)[:, 6:])
    np.testing.assert_allclose(during[arm], 0.1 * before[arm])
    np.testing.assert_allclose(during[~arm], before[~arm])
    MotionPlan(a, a, None, START_S, D_S, arm_posture_factor=0.01).apply(ctrl, START_S + 0.5)
    np.testing.assert_allclose(np.diag(ctrl.posture_task.compute_jacobian(state)[:, 6:]),
                               before)
    MotionPlan(a, b, path, START_S, D_S, arm_posture_factor=0.01).apply(ctrl, START_S + 0.5)
    ctrl.hold(a.q)
    assert ctrl.posture_task.relief is None
