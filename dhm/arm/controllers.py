"""The AMC (seed 000 eq. 2-9) and OSC (eq. 16-19) behind the simulation loop's interface.

A controller is started on an arm and a task, then asked for the torque at every control step
k from the measured joint state; it may keep per-step traces (the AMC's stiffness, damping and
force) that the study writes out. The iLQR controller lives in :mod:`dhm.arm.ilqr`.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from dhm.arm.closed_loop import amc_law, compiled_amc_loop, run_amc_loop
from dhm.arm.model import TwoLinkArm
from dhm.arm.tasks import ArmTask
from dhm.errors import InputError

__all__ = [
    "AmcController",
    "AmcGains",
    "AmcTerms",
    "ArmController",
    "FusedRun",
    "OscController",
    "OscGains",
    "amc_terms",
    "osc_torque",
]

FloatArray = npt.NDArray[np.float64]


class ArmController(abc.ABC):
    """A torque controller for the two-link arm, run once per control period.

    Attributes:
        name: Short name used in outputs (``amc``, ``ilqr``, ``osc``).
    """

    name: str = "controller"

    @abc.abstractmethod
    def start(self, arm: TwoLinkArm, task: ArmTask) -> None:
        """Prepare a run of ``task`` on ``arm`` (clears any traces of a previous run)."""

    @abc.abstractmethod
    def torque(self, k: int, q: FloatArray, qd: FloatArray) -> FloatArray:
        """Joint torque [N m], shape (2,), at step k from the measured q [rad], qd [rad/s]."""

    def traces(self) -> dict[str, FloatArray]:
        """Per-step internal signals of the last run, each of shape (steps,); none by default."""
        return {}

    def fused_run(self, arm: TwoLinkArm, state: tuple[float, float, float, float],
                  substeps: int, max_speed: float) -> FusedRun | None:
        """Run the started task's whole loop, plant included, in one call; None by default.

        :func:`dhm.arm.simulate.simulate` calls this after :meth:`start`; on None it calls
        :meth:`torque` every step and integrates the plant itself (the generic path).

        Args:
            arm: The simulated arm.
            state: Start state (q0, q1, qd0, qd1) [rad, rad/s].
            substeps: RK4 steps per control period.
            max_speed: Joint speed that counts as divergence [rad/s].
        """
        del arm, state, substeps, max_speed
        return None


class FusedRun(NamedTuple):
    """A closed-loop run that a controller did in one call (:meth:`ArmController.fused_run`).

    Attributes:
        states: (q0, q1, qd0, qd1) at each sample [rad, rad/s], shape (N + 1, 4).
        torques: Torque asked for at each sample [N m], shape (N + 1, 2).
        diverged_at: -1, or the step k whose integration diverged; then ``states[k + 1]`` is
            the offending state and later rows are undefined.
    """

    states: FloatArray
    torques: FloatArray
    diverged_at: int


def _positive(name: str, value: float, *, allow_zero: bool = False) -> float:
    value = float(value)
    ok = math.isfinite(value) and (value >= 0.0 if allow_zero else value > 0.0)
    if not ok:
        raise InputError(f"{name}: must be {'>=' if allow_zero else '>'} 0, got {value!r}")
    return value


# --------------------------------------------------------------------------------------------
# AMC
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class AmcGains:
    """Constants of the AMC adaptation law.

    Attributes:
        a: Numerator of gamma, seed 000 eq. 9 and 35 (0.2).
        b: Error sensitivity of gamma, eq. 9 and 35 (5).
        beta: Velocity weight of the tracking error eps = e + beta edot [s], eq. 3. The seed
            gives no value; 0.05 s is the one in the authors' later code (``amc.md`` §1).
    """

    a: float = 0.2
    b: float = 5.0
    beta: float = 0.05

    def __post_init__(self) -> None:
        object.__setattr__(self, "a", _positive("a", self.a))
        object.__setattr__(self, "b", _positive("b", self.b, allow_zero=True))
        object.__setattr__(self, "beta", _positive("beta", self.beta, allow_zero=True))


class AmcTerms(NamedTuple):
    """Every quantity of one AMC evaluation (seed 000 eq. 2-9).

    Attributes:
        eps: Tracking error eps = e + beta edot, eq. 3 [rad], shape (2,).
        gamma: Adaptation scalar a / (1 + b ||eps||^2), eq. 9.
        force: Feed-forward force F = eps / gamma, eq. 8 [N m], shape (2,).
        stiffness: K = F e^T, eq. 8 [N m/rad], shape (2, 2).
        damping: D = F edot^T, eq. 8 [N m s/rad], shape (2, 2).
        tau: Torque -F - K e - D edot, eq. 2 [N m], shape (2,).
    """

    eps: FloatArray
    gamma: float
    force: FloatArray
    stiffness: FloatArray
    damping: FloatArray
    tau: FloatArray


def amc_terms(e: npt.ArrayLike, edot: npt.ArrayLike, gains: AmcGains = AmcGains()) -> AmcTerms:
    """Evaluate the AMC law for joint errors e = q - q_d and edot = qd - qd_d (eq. 2-9).

    The arithmetic is :func:`dhm.arm.closed_loop.amc_law` on floats (also the AMC's fused
    closed loop), so a run and a re-evaluation of its samples agree to the last bit.

    Note that eq. 8 is memoryless: F, K and D follow the current errors (the appendix's
    eq. 25 shows the periodic update whose fixed point eq. 8 is), so the "adaptation" is a
    gain schedule on ||eps||, e and edot.

    Args:
        e: Position error [rad], shape (2,).
        edot: Velocity error [rad/s], shape (2,).
        gains: a, b and beta.

    Returns:
        The terms of eq. 2-9.
    """
    e0, e1 = (float(v) for v in np.asarray(e, dtype=float).reshape(2))
    ed0, ed1 = (float(v) for v in np.asarray(edot, dtype=float).reshape(2))
    f0, f1, k00, k01, k10, k11, d00, d01, d10, d11, gamma, tau0, tau1 = amc_law(
        e0, e1, ed0, ed1, gains.a, gains.b, gains.beta)
    beta = gains.beta
    return AmcTerms(np.array([e0 + beta * ed0, e1 + beta * ed1]), gamma, np.array([f0, f1]),
                    np.array([[k00, k01], [k10, k11]]), np.array([[d00, d01], [d10, d11]]),
                    np.array([tau0, tau1]))


class AmcController(ArmController):
    """The adaptive motor controller of seed 000, eq. 2-9, in joint space on IK references.

    Traces: ``k0`` = K[0, 0] [N m/rad], ``d0`` = D[0, 0] [N m s/rad], ``f0`` = F[0] [N m]
    (seed 000 Fig. 3 C-E, H-J), ``gamma``.
    """

    name = "amc"

    def __init__(self, gains: AmcGains = AmcGains(), *, fused: bool = True) -> None:
        """Args: gains: a, b, beta. fused: run the loop in :meth:`fused_run` (False: per step).

        With ``fused`` and numba installed, the compiled loop is loaded (or compiled, once per
        machine, into numba's cache) here, so its start-up never counts in a run's time.
        """
        self.gains = gains
        self.fused = fused
        self._task: ArmTask | None = None
        self._log: dict[str, list[float]] = {}
        self._fused_traces: dict[str, FloatArray] | None = None
        if fused:
            compiled_amc_loop()

    def start(self, arm: TwoLinkArm, task: ArmTask) -> None:
        """Keep the joint references of ``task``; the AMC needs no arm model."""
        del arm  # model-free: the point of the AMC
        self._task = task
        self._log = {"k0": [], "d0": [], "f0": [], "gamma": []}
        self._fused_traces = None

    def torque(self, k: int, q: FloatArray, qd: FloatArray) -> FloatArray:
        """Eq. 2 with e = q - q_d(k), edot = qd - qd_d(k)."""
        task = self._task
        if task is None:
            raise InputError("AmcController.torque called before start()")
        terms = amc_terms(q - task.q_rad[k], qd - task.qd_rad_s[k], self.gains)
        self._log["k0"].append(float(terms.stiffness[0, 0]))
        self._log["d0"].append(float(terms.damping[0, 0]))
        self._log["f0"].append(float(terms.force[0]))
        self._log["gamma"].append(terms.gamma)
        return terms.tau

    def fused_run(self, arm: TwoLinkArm, state: tuple[float, float, float, float],
                  substeps: int, max_speed: float) -> FusedRun | None:
        """The whole loop in :func:`dhm.arm.closed_loop.amc_loop`, compiled when possible.

        The AMC itself uses no model; ``arm`` gives the simulated plant's constants. Returns
        None when the controller was built with ``fused=False``.
        """
        task = self._task
        if task is None:
            raise InputError("AmcController.fused_run called before start()")
        if not self.fused:
            return None
        plant = (*(float(v) for v in state), *arm.plant_constants)
        gains = (self.gains.a, self.gains.b, self.gains.beta)
        states, torques, traces, diverged_at = run_amc_loop(
            task.q_rad, task.qd_rad_s, plant, gains, task.dt_s, substeps, max_speed)
        n = task.n_steps
        done = n + 1 if diverged_at < 0 else diverged_at + 1
        self._fused_traces = {name: traces[:done, i].copy()
                              for i, name in enumerate(("k0", "d0", "f0", "gamma"))}
        return FusedRun(states, torques, int(diverged_at))

    def traces(self) -> dict[str, FloatArray]:
        """k0, d0, f0 and gamma per step of the last run."""
        if self._fused_traces is not None:
            return dict(self._fused_traces)
        return {name: np.array(values) for name, values in self._log.items()}


# --------------------------------------------------------------------------------------------
# OSC
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class OscGains:
    """Cartesian PD gains of the OSC (seed 000 eq. 18-19).

    Eq. 18 prints "k_v = 9, k_v = sqrt(k_p)". The default reads the first k_v as a typo for
    k_p: kp = 9 1/s^2, kv = sqrt(kp) = 3 1/s. The other reading (kv = 9, so kp = 81) is
    ``OscGains(kp=81.0)``; ``docs/validation/arm.md`` compares both.

    Attributes:
        kp: Stiffness gain [1/s^2] (desired hand acceleration per metre of error).
        kv: Damping gain [1/s]; None is sqrt(kp) as in eq. 18-19.
    """

    kp: float = 9.0
    kv: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", _positive("kp", self.kp))
        if self.kv is not None:
            object.__setattr__(self, "kv", _positive("kv", self.kv, allow_zero=True))

    @property
    def damping(self) -> float:
        """The kv in use [1/s]."""
        return math.sqrt(self.kp) if self.kv is None else float(self.kv)


def osc_torque(arm: TwoLinkArm, q: npt.ArrayLike, qd: npt.ArrayLike, x_d: npt.ArrayLike,
               xd_d: npt.ArrayLike, gains: OscGains = OscGains()) -> FloatArray:
    """OSC torque J^T M_ee [kp (x_d - x) + kv (xd_d - xd)] + G(q), seed 000 eq. 16-19.

    M_ee = (J M^-1 J^T)^-1 is the hand's operational-space inertia (eq. 17) on the true arm
    model; as in eq. 16 the Coriolis term is not compensated and there is no desired-
    acceleration feed-forward.

    Args:
        arm: The arm model.
        q: Joint angles [rad], shape (2,).
        qd: Joint velocities [rad/s], shape (2,).
        x_d: Desired hand position [m], shape (2,).
        xd_d: Desired hand velocity [m/s], shape (2,).
        gains: kp and kv.

    Returns:
        Torque [N m], shape (2,).
    """
    q = np.asarray(q, dtype=float).reshape(2)
    qd = np.asarray(qd, dtype=float).reshape(2)
    jac = arm.jacobian(q)
    m_inv = np.linalg.inv(arm.mass_matrix(q))
    m_ee = np.linalg.inv(jac @ m_inv @ jac.T)
    x, xd = arm.hand_position(q), jac @ qd
    accel = gains.kp * (np.asarray(x_d, dtype=float) - x) \
        + gains.damping * (np.asarray(xd_d, dtype=float) - xd)
    return jac.T @ (m_ee @ accel) + arm.gravity_torque(q)


class OscController(ArmController):
    """Operational space control (seed 000 eq. 16-19) on the Cartesian reference."""

    name = "osc"

    def __init__(self, gains: OscGains = OscGains()) -> None:
        self.gains = gains
        self._arm: TwoLinkArm | None = None
        self._task: ArmTask | None = None

    def start(self, arm: TwoLinkArm, task: ArmTask) -> None:
        """Keep the model (OSC uses the true M, J and G) and the hand reference."""
        self._arm, self._task = arm, task

    def torque(self, k: int, q: FloatArray, qd: FloatArray) -> FloatArray:
        """Eq. 19 at step k."""
        if self._arm is None or self._task is None:
            raise InputError("OscController.torque called before start()")
        task = self._task
        return osc_torque(self._arm, q, qd, task.hand_m[k], task.hand_velocity_m_s[k],
                          self.gains)
