"""The feedforward QP's bound on the thorax's backward inclination (issue 14, item 3)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from dhm.control.feedforward import (
    build_feedforward_qp,
    build_reduced_feedforward_qp,
    solve_feedforward,
    solve_reduced_feedforward,
)
from dhm.control.trunk_floor import (
    TRUNK_FLOOR_HORIZON_S,
    TRUNK_FLOOR_MAX_BRAKING,
    trunk_floor_row,
    up_axis_motion,
)

from .control_fixtures import controller, moving_state, standing


@pytest.fixture(scope="module")
def ctrl():
    return controller("female", 5)


def _up_x(ctrl, q) -> float:
    data = ctrl.model.createData()
    pin.framesForwardKinematics(ctrl.model, data, q)
    return float(data.oMf[ctrl.model.getFrameId("thorax")].rotation[0, 2])


def test_the_up_axis_acceleration_matches_finite_differences(ctrl):
    state = moving_state(ctrl)
    qdd = np.random.default_rng(5).normal(size=45)
    m = up_axis_motion(state, "thorax")
    row, bias = m.row, m.bias
    h = 1e-4
    at = [_up_x(ctrl, pin.integrate(ctrl.model, state.q, state.v * t + 0.5 * qdd * t * t))
          for t in (-h, 0.0, h)]
    fd = (at[0] - 2.0 * at[1] + at[2]) / h**2
    assert m.value == pytest.approx(at[1], abs=1e-12)
    assert m.rate == pytest.approx((at[2] - at[0]) / (2.0 * h), rel=1e-4, abs=1e-6)
    assert row @ qdd + bias == pytest.approx(fd, rel=1e-4, abs=1e-4)
    assert abs(bias) > 1e-3  # the velocity terms are there, and checked


def test_the_bound_lands_on_the_floor_is_loose_far_above_it_and_capped_below_it(ctrl):
    t = TRUNK_FLOOR_HORIZON_S
    for lean in (0.02, 0.3, -0.1):
        state = moving_state(ctrl, lean_rad=lean, speed=0.05, noise=0.0)
        fs = state.frames["thorax"]
        u_x = fs.rotation[0, 2]
        du_x = float(np.cross(fs.velocity[3:], fs.rotation[:, 2])[0])
        row, bias = up_axis_motion(state, "thorax")[2:]
        bound = trunk_floor_row(state, "thorax", 0.0)
        need = bound.lower + bias  # the smallest ddu_x allowed
        if lean == -0.1:  # past the floor: brought back at the capped rate
            assert need == pytest.approx(TRUNK_FLOOR_MAX_BRAKING)
        else:  # accelerating at the bound for the horizon ends on the floor
            assert u_x + du_x * t + 0.5 * need * t * t == pytest.approx(0.0, abs=1e-12)
        if lean == 0.3:
            assert need < -100.0
        np.testing.assert_array_equal(bound.row, row)


def test_the_feedforward_qp_keeps_a_backward_pulled_thorax_at_the_floor(ctrl):
    # The torso task asks the thorax to tip back 10 deg; the posture task holds the rest.
    state = moving_state(ctrl, seed=4, speed=0.0)
    torso = ctrl.torso_task
    fs = state.frames["thorax"]
    torso.set_reference(fs.position_m, pin.exp3(np.array([0.0, -0.17, 0.0])) @ fs.rotation)
    try:
        args = (state, ctrl.tasks, ctrl.contacts, ctrl.config.friction, ctrl.torque_limits_nm,
                ctrl.config.regularisation, None, None, ctrl.joint_limits, ctrl.limit_braking)
        row, bias = up_axis_motion(state, "thorax")[2:]
        free = solve_reduced_feedforward(build_reduced_feedforward_qp(*args), "daqp")
        floor = trunk_floor_row(state, "thorax", 0.0)
        assert row @ free.qdd < floor.lower - 1.0  # unbounded, it tips back
        bounded = solve_reduced_feedforward(build_reduced_feedforward_qp(*args, floor), "daqp")
        assert row @ bounded.qdd >= floor.lower - 1e-6
        # Both formulations give the same bounded optimum.
        full = solve_feedforward(build_feedforward_qp(*args, floor), "daqp")
        np.testing.assert_allclose(bounded.qdd, full.qdd, atol=1e-6 * np.abs(full.qdd).max())
    finally:
        ctrl.hold(standing("female", 5).q)
