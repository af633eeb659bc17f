"""Closed-loop runs of one controller on one task, timed the same way for every controller.

Each control period dt the controller reads the joint state, returns a torque, and the torque is
held while the arm (seed 000 eq. 1) is integrated over dt by ``substeps`` RK4 steps. The run
time RT is the wall time of the whole loop (controller and integration) measured with
:func:`time.perf_counter`, so the three controllers share the same overhead.

A controller may run the whole loop itself (:meth:`ArmController.fused_run`): the AMC does,
with the same plant function (:func:`dhm.arm.closed_loop.rk4_hold`) compiled by numba, so its RT
is that loop's wall time; loading the compiled code happens when the controller is built and is
not part of RT (as Python's own start-up is not).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import NoReturn

import numpy as np
import numpy.typing as npt

from dhm.arm.controllers import ArmController
from dhm.arm.metrics import error_rate_zeta, hand_errors_m
from dhm.arm.model import TwoLinkArm
from dhm.arm.tasks import ArmTask
from dhm.errors import InputError, SimulationError

__all__ = ["DEFAULT_SUBSTEPS", "MAX_JOINT_SPEED_RAD_S", "ArmRun", "simulate"]

FloatArray = npt.NDArray[np.float64]

#: RK4 steps per control period: h = 1 ms, whose energy drift is ~1e-10 over 1 s.
DEFAULT_SUBSTEPS = 10
#: Joint speed beyond which a run is declared divergent [rad/s] (a human arm stays < 30).
MAX_JOINT_SPEED_RAD_S = 1000.0


@dataclass(frozen=True, eq=False)
class ArmRun:
    """The sampled result of one closed-loop run.

    Attributes:
        controller: Controller name.
        task: The task that was tracked.
        q_rad: Joint angles at t_0 .. t_N [rad], shape (N + 1, 2).
        qd_rad_s: Joint velocities [rad/s], shape (N + 1, 2).
        tau_nm: Torque applied from each sample to the next [N m], shape (N + 1, 2); the last
            row is what the controller asked for at t_N (not applied).
        hand_m: Hand positions (eq. 21) [m], shape (N + 1, 2).
        traces: Controller signals per sample (e.g. the AMC's k0, d0, f0), shape (N + 1,) each.
        rt_s: Wall time of the loop [s].
    """

    controller: str
    task: ArmTask
    q_rad: FloatArray
    qd_rad_s: FloatArray
    tau_nm: FloatArray
    hand_m: FloatArray
    traces: dict[str, FloatArray]
    rt_s: float

    @property
    def errors_m(self) -> FloatArray:
        """Hand error at each sample [m]."""
        return hand_errors_m(self.hand_m, self.task.hand_m)

    @property
    def zeta(self) -> float:
        """Error rate of seed 000 eq. 20."""
        return error_rate_zeta(self.hand_m, self.task.hand_m)


def simulate(arm: TwoLinkArm, task: ArmTask, controller: ArmController, *,
             substeps: int = DEFAULT_SUBSTEPS,
             start_state: tuple[npt.ArrayLike, npt.ArrayLike] | None = None) -> ArmRun:
    """Run ``controller`` on ``task``, by default from the task's start state.

    Args:
        arm: The simulated arm (also the model given to the controller).
        task: Desired path and joint references.
        controller: The controller; it is (re)started here.
        substeps: RK4 steps per control period, >= 1.
        start_state: Initial (q [rad], qd [rad/s]), each of shape (2,); None starts on the
            desired path (q_d(0), qd_d(0)), which is at rest for the shipped tasks.

    Returns:
        The run.

    Raises:
        InputError: ``substeps`` < 1 or a bad ``start_state``.
        SimulationError: The state becomes non-finite or a joint exceeds
            :data:`MAX_JOINT_SPEED_RAD_S` (the controller destabilised the arm).
    """
    if substeps < 1:
        raise InputError(f"substeps: must be >= 1, got {substeps}")
    n = task.n_steps
    if start_state is None:
        q0, qd0 = task.q_rad[0], task.qd_rad_s[0]
    else:
        q0 = np.asarray(start_state[0], dtype=float).reshape(-1)
        qd0 = np.asarray(start_state[1], dtype=float).reshape(-1)
        if q0.shape != (2,) or qd0.shape != (2,) or not np.all(np.isfinite([*q0, *qd0])):
            raise InputError("start_state: must be (q, qd), two finite 2-vectors")
    state = (float(q0[0]), float(q0[1]), float(qd0[0]), float(qd0[1]))
    # Samples are kept as float tuples and become arrays once, after the loop.
    states: list[tuple[float, float, float, float]] = []
    torques: list[tuple[float, float]] = []
    start = time.perf_counter()
    controller.start(arm, task)
    fused = controller.fused_run(arm, state, substeps, MAX_JOINT_SPEED_RAD_S)
    if fused is not None:
        rt_s = time.perf_counter() - start
        if fused.diverged_at >= 0:
            bad = fused.states[fused.diverged_at + 1]
            _diverged(controller, task, fused.diverged_at, max(abs(bad[2]), abs(bad[3])))
        q, qd = fused.states[:, :2].copy(), fused.states[:, 2:].copy()
        return _run(arm, task, controller, q, qd, fused.torques, rt_s)
    rk4, dt_s, isfinite = arm.rk4_scalar, task.dt_s, math.isfinite
    for k in range(n + 1):
        states.append(state)
        u = controller.torque(k, np.array(state[:2]), np.array(state[2:]))
        u0, u1 = float(u[0]), float(u[1])
        torques.append((u0, u1))
        if k == n:
            break
        try:
            state = rk4(state, u0, u1, dt_s, substeps)
        except (ValueError, OverflowError):  # math.cos(inf) within a sub-step
            state = (math.nan,) * 4
        speed = max(abs(state[2]), abs(state[3]))
        if not (isfinite(state[0]) and isfinite(state[1]) and isfinite(state[2])
                and isfinite(state[3]) and isfinite(u0) and isfinite(u1)) \
                or speed > MAX_JOINT_SPEED_RAD_S:
            _diverged(controller, task, k, speed)
    rt_s = time.perf_counter() - start
    sampled = np.array(states)
    q, qd = sampled[:, :2].copy(), sampled[:, 2:].copy()
    return _run(arm, task, controller, q, qd, np.array(torques), rt_s)


def _diverged(controller: ArmController, task: ArmTask, k: int, speed: float) -> NoReturn:
    """Raise the divergence error of step k (the state after it is bad)."""
    raise SimulationError(
        f"{controller.name}: the arm diverged at t = {(k + 1) * task.dt_s:.2f} s of task"
        f" {task.name!r} (joint speed {speed:.3g} rad/s); change the controller gains")


def _run(arm: TwoLinkArm, task: ArmTask, controller: ArmController, q: FloatArray,
         qd: FloatArray, tau: FloatArray, rt_s: float) -> ArmRun:
    """Assemble the run from the sampled arrays and the controller's traces."""
    n = task.n_steps
    traces = {}
    for name, values in controller.traces().items():
        # Pad to one value per sample so every trace lines up with the times.
        padded = np.full(n + 1, np.nan)
        padded[: min(values.size, n + 1)] = values[: n + 1]
        traces[name] = padded
    return ArmRun(controller.name, task, q, qd, tau, arm.hand_position(q), traces, rt_s)
