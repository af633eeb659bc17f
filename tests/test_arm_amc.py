"""The adaptive motor controller, seed 000 eq. 2-9, against a hand computation."""

from __future__ import annotations

import numpy as np
import pytest

from dhm.arm import AmcController, AmcGains, TwoLinkArm, amc_terms, reach8_task, simulate
from dhm.errors import InputError, SimulationError


def test_terms_match_a_hand_computation():
    # e = (0.1, -0.2) rad, edot = (0.5, 0.3) rad/s, a = 0.2, b = 5, beta = 0.05 s:
    # eps = e + 0.05 edot = (0.125, -0.185); ||eps||^2 = 0.015625 + 0.034225 = 0.04985
    # gamma = 0.2 / (1 + 5 * 0.04985) = 0.2 / 1.24925; 1 / gamma = 6.24625
    # F = eps / gamma = (0.78078125, -1.15555625)
    # K = F e^T, D = F edot^T; K e = F (e.e) = 0.05 F, D edot = F (edot.edot) = 0.34 F
    # tau = -F - K e - D edot = -1.39 F = (-1.0852859375, 1.6062231875)
    t = amc_terms([0.1, -0.2], [0.5, 0.3], AmcGains(a=0.2, b=5.0, beta=0.05))
    np.testing.assert_allclose(t.eps, [0.125, -0.185], rtol=1e-14)
    assert t.gamma == pytest.approx(0.2 / 1.24925, rel=1e-14)
    np.testing.assert_allclose(t.force, [0.78078125, -1.15555625], rtol=1e-13)
    np.testing.assert_allclose(t.stiffness, [[0.078078125, -0.15615625],
                                             [-0.115555625, 0.23111125]], rtol=1e-13)
    np.testing.assert_allclose(t.damping, [[0.390390625, 0.234234375],
                                           [-0.577778125, -0.346666875]], rtol=1e-13)
    np.testing.assert_allclose(t.tau, [-1.0852859375, 1.6062231875], rtol=1e-13)


def test_default_gains_are_the_seed_values_and_beta_0_05():
    gains = AmcGains()
    assert (gains.a, gains.b, gains.beta) == (0.2, 5.0, 0.05)


def test_zero_error_gives_zero_torque_and_small_errors_a_pd_law():
    t = amc_terms([0.0, 0.0], [0.0, 0.0])
    np.testing.assert_array_equal(t.tau, [0.0, 0.0])
    assert t.gamma == 0.2
    # To first order tau = -(e + beta edot) / a: a PD law with stiffness 1/a = 5 N m/rad.
    e, edot = np.array([1e-4, -2e-4]), np.array([3e-4, 1e-4])
    np.testing.assert_allclose(amc_terms(e, edot).tau, -(e + 0.05 * edot) / 0.2, rtol=1e-6)


@pytest.mark.parametrize("kwargs", [{"a": 0.0}, {"a": -1.0}, {"b": -0.1}, {"beta": -0.05},
                                    {"a": float("inf")}])
def test_bad_gains_raise_input_error(kwargs):
    with pytest.raises(InputError):
        AmcGains(**kwargs)


def test_controller_traces_k0_d0_f0_and_tracks_a_reach():
    arm = TwoLinkArm()
    task = reach8_task(arm).truncated(1.0)
    run = simulate(arm, task, AmcController())
    assert set(run.traces) == {"k0", "d0", "f0", "gamma"}
    assert run.traces["k0"].shape == (task.n_steps + 1,)
    # k0 = F0 e0 = eps0 e0 / gamma: check one sample against the recorded state.
    k = 37
    e = run.q_rad[k] - task.q_rad[k]
    edot = run.qd_rad_s[k] - task.qd_rad_s[k]
    terms = amc_terms(e, edot)
    assert run.traces["k0"][k] == pytest.approx(terms.stiffness[0, 0], rel=1e-12)
    np.testing.assert_allclose(run.tau_nm[k], terms.tau, rtol=1e-12)
    # Bounded, and returning towards the centre at the end of the first out-and-back reach
    # (the AMC lags: a = 0.2 is a stiffness of only 5 N m/rad for small errors).
    assert np.max(run.errors_m) < 0.15
    assert run.errors_m[-1] < 0.05


def test_torque_before_start_is_an_input_error():
    with pytest.raises(InputError, match="before start"):
        AmcController().torque(0, np.zeros(2), np.zeros(2))


def test_without_beta_the_amc_has_no_damping_and_the_run_diverges():
    # beta = 0: eps = e, and D edot = F |edot|^2 acts along e, not against the velocity, so
    # nothing dissipates energy; the simulation reports it instead of returning garbage.
    arm = TwoLinkArm()
    with pytest.raises(SimulationError, match=r"^amc: the arm diverged at t = "):
        simulate(arm, reach8_task(arm), AmcController(AmcGains(beta=0.0)))


# --------------------------------------------------------------------------------------------
# The fused closed loop (dhm/arm/closed_loop.py): compiled, interpreted and per-step agree
# --------------------------------------------------------------------------------------------


def _runs_three_ways(monkeypatch, arm, task, start_state=None):
    """The same AMC run compiled (numba), interpreted (fused) and per step (generic loop)."""
    from dhm.arm.closed_loop import compiled_amc_loop

    assert compiled_amc_loop() is not None  # numba is a dependency (pyproject.toml)
    gains = AmcGains()
    compiled = simulate(arm, task, AmcController(gains), start_state=start_state)
    with monkeypatch.context() as patch:
        patch.setenv("DHM_NO_NUMBA", "1")
        assert compiled_amc_loop() is None
        interpreted = simulate(arm, task, AmcController(gains), start_state=start_state)
    stepwise = simulate(arm, task, AmcController(gains, fused=False), start_state=start_state)
    return compiled, interpreted, stepwise


def _fields(run):
    return (run.q_rad, run.qd_rad_s, run.tau_nm, run.hand_m,
            *(run.traces[name] for name in ("k0", "d0", "f0", "gamma")))


@pytest.mark.parametrize("gravity", [0.0, 9.81])
def test_fused_loop_compiled_interpreted_and_stepwise_agree(monkeypatch, gravity):
    from dhm.arm import ArmParameters

    arm = TwoLinkArm(ArmParameters(gravity_m_s2=gravity))
    task = reach8_task(arm)
    # Off the path at the start, so the first steps have large errors and torques.
    start = (task.q_rad[0] + [0.2, -0.3], [1.0, -2.0])
    compiled, interpreted, stepwise = _runs_three_ways(monkeypatch, arm, task,
                                                      start_state=start)
    for a, b, c in zip(_fields(compiled), _fields(interpreted), _fields(stepwise), strict=True):
        assert a.shape == b.shape == c.shape == (task.n_steps + 1, *a.shape[1:])
        # Interpreted fused loop and generic per-step loop: the same float operations.
        np.testing.assert_array_equal(b, c)
        # Compiled: the same operations in machine code (libm sin/cos, no fastmath); equal
        # on this machine, tested to 1e-12 so another libm cannot fail it spuriously.
        np.testing.assert_allclose(a, b, rtol=0.0, atol=1e-12)
    assert compiled.zeta == pytest.approx(stepwise.zeta, rel=1e-12)
    assert compiled.zeta > 0.0 and np.max(np.abs(compiled.tau_nm)) > 0.1


def test_fused_loops_report_the_same_divergence_as_the_stepwise_loop(monkeypatch):
    arm = TwoLinkArm()
    task = reach8_task(arm)
    messages = []
    for fused, no_numba in ((True, "0"), (True, "1"), (False, "0")):
        with monkeypatch.context() as patch, pytest.raises(SimulationError) as info:
            patch.setenv("DHM_NO_NUMBA", no_numba)
            simulate(arm, task, AmcController(AmcGains(beta=0.0), fused=fused))
        messages.append(str(info.value))
    assert messages[0] == messages[1] == messages[2]
    assert "joint speed" in messages[0]


def test_amc_terms_equal_the_matrix_form_of_eq_2_and_8():
    # The scalar law against eq. 8 and 2 written with matrices: K = F e^T, D = F edot^T,
    # tau = -F - K e - D edot (numpy's BLAS may fuse multiply-adds: agreement to 1e-14).
    rng = np.random.default_rng(15)
    gains = AmcGains()
    for _ in range(200):
        e, edot = rng.normal(scale=0.3, size=2), rng.normal(scale=2.0, size=2)
        t = amc_terms(e, edot, gains)
        eps = e + gains.beta * edot
        gamma = gains.a / (1.0 + gains.b * float(eps @ eps))
        force = eps / gamma
        k, d = np.outer(force, e), np.outer(force, edot)
        tau = -force - k @ e - d @ edot
        assert t.gamma == pytest.approx(gamma, rel=1e-15)
        np.testing.assert_allclose(t.stiffness, k, rtol=1e-14)
        np.testing.assert_allclose(t.damping, d, rtol=1e-14)
        np.testing.assert_allclose(t.tau, tau, rtol=1e-13, atol=1e-14)


def test_compiled_loop_is_cached_and_falls_back_without_numba(monkeypatch):
    import sys

    from dhm.arm import closed_loop

    loop = closed_loop.compiled_amc_loop()
    assert type(loop._cache).__name__ == "FunctionCache"  # cache=True: compiled once per machine
    monkeypatch.setattr(closed_loop, "_COMPILED", {})
    monkeypatch.setitem(sys.modules, "numba", None)  # import numba raises ImportError
    assert closed_loop.compiled_amc_loop() is None
    arm = TwoLinkArm()
    run = simulate(arm, reach8_task(arm).truncated(0.5), AmcController())
    assert run.traces["k0"].shape == (51,) and np.all(np.isfinite(run.tau_nm))


@pytest.mark.parametrize("speed", [1e3, 1e100, 1e300])
def test_overflowing_starts_are_a_divergence_on_every_path(monkeypatch, speed):
    # 1e100 rad/s: tau overflows and CPython's RK4 meets math.cos(inf) (compiled code: nan);
    # 1e300: ||eps||^2 overflows and gamma would be 0. Every path reports the same divergence.
    arm = TwoLinkArm()
    task = reach8_task(arm).truncated(0.5)
    messages = set()
    for fused, no_numba in ((True, "0"), (True, "1"), (False, "0")):
        with monkeypatch.context() as patch, pytest.raises(SimulationError) as info:
            patch.setenv("DHM_NO_NUMBA", no_numba)
            simulate(arm, task, AmcController(fused=fused),
                     start_state=(task.q_rad[0], [speed, 0.0]))
        messages.add(str(info.value))
    assert len(messages) == 1
    assert "t = 0.01 s" in messages.pop()


def test_without_a_writable_cache_the_loop_is_compiled_in_memory(monkeypatch):
    # numba raises RuntimeError at decoration when no cache directory is writable; the loop
    # is then built without the cache. A stand-in njit records the calls (no real compile).
    import numba

    from dhm.arm import closed_loop

    calls = []

    def fake_njit(**options):
        calls.append(options["cache"])
        if options["cache"]:
            raise RuntimeError("cannot cache function 'amc_loop': no locator available")
        return lambda function: function

    monkeypatch.setattr(closed_loop, "_COMPILED", {})
    monkeypatch.setattr(numba, "njit", fake_njit)
    assert closed_loop.compiled_amc_loop() is closed_loop.amc_loop
    assert calls == [True, False]
