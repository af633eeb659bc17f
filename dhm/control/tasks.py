"""Acceleration tasks of the feedforward QP (seed 001 §8.1, eq. 22).

Each task is a small class with two methods: ``compute_jacobian(state)`` gives A (m x nv) and
``compute_target(state)`` gives b, the desired task acceleration minus the drift ``J_dot v``,
so that the task asks ``A qdd = b``. The desired acceleration is the reference's plus a PD
correction, ``a* = a_ref + kp e + kd e_dot``. :func:`task_objective` turns a task into the
weighted least-squares term ``w |A qdd - b|^2``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from dhm.control.state import RobotState
from dhm.errors import InputError

FloatArray = npt.NDArray[np.float64]


class Objective(NamedTuple):
    """Quadratic term ``1/2 x^T H x + c^T x`` over qdd."""

    H: FloatArray
    c: FloatArray


@dataclass(frozen=True)
class Gains:
    """Acceleration-level PD gains.

    Attributes:
        kp: Stiffness [1/s^2].
        kd: Damping [1/s]; ``None`` for critical damping ``2 sqrt(kp)``.
    """

    kp: float
    kd: float | None = None

    def __post_init__(self) -> None:
        if self.kp < 0.0 or (self.kd is not None and self.kd < 0.0):
            raise InputError(f"task gains must be non-negative, got kp={self.kp}, kd={self.kd}")

    @property
    def damping(self) -> float:
        """kd, or 2 sqrt(kp)."""
        return 2.0 * float(np.sqrt(self.kp)) if self.kd is None else self.kd


class Task(ABC):
    """An acceleration task ``A qdd = b`` with a weight.

    Attributes:
        name: Task name, for traces.
        weight: Weight in the QP objective.
    """

    def __init__(self, name: str, weight: float) -> None:
        if weight < 0.0:
            raise InputError(f"task {name}: weight must be non-negative, got {weight}")
        self.name = name
        self.weight = weight

    @abstractmethod
    def compute_jacobian(self, state: RobotState) -> FloatArray:
        """A, the task Jacobian (m x nv)."""

    @abstractmethod
    def compute_target(self, state: RobotState) -> FloatArray:
        """b, the desired task acceleration minus the drift (m)."""


def task_objective(task: Task, state: RobotState) -> Objective:
    """``w |A qdd - b|^2`` as ``(H, c) = (2 w A^T A, -2 w A^T b)``."""
    a = task.compute_jacobian(state)
    b = task.compute_target(state)
    return Objective(2.0 * task.weight * a.T @ a, -2.0 * task.weight * a.T @ b)


class FrameTask(Task):
    """Pose of a body frame in SE(3), or only its position or orientation.

    The reference is set with :meth:`set_reference` (from the minimum-jerk planner for the
    hand); errors are in world axes, the rotation error is ``log3(R_ref R^T)``.
    """

    def __init__(self, frame: str, weight: float, gains: Gains,
                 part: Literal["pose", "position", "orientation"] = "pose") -> None:
        super().__init__(f"{frame}_{part}", weight)
        self.frame, self.gains, self.part = frame, gains, part
        self._rows = {"pose": slice(0, 6), "position": slice(0, 3),
                      "orientation": slice(3, 6)}[part]
        self.position_m = np.zeros(3)
        self.rotation = np.eye(3)
        self.twist = np.zeros(6)
        self.acceleration = np.zeros(6)

    def set_reference(self, position_m: FloatArray, rotation: FloatArray,
                      twist: FloatArray | None = None,
                      acceleration: FloatArray | None = None) -> None:
        """Reference pose, twist [m/s; rad/s] and its derivative, world axes."""
        self.position_m = np.asarray(position_m, dtype=float)
        self.rotation = np.asarray(rotation, dtype=float)
        self.twist = np.zeros(6) if twist is None else np.asarray(twist, dtype=float)
        self.acceleration = (np.zeros(6) if acceleration is None
                             else np.asarray(acceleration, dtype=float))

    def hold_current(self, state: RobotState) -> None:
        """Reference = the frame's current pose, at rest."""
        f = state.frames[self.frame]
        self.set_reference(f.position_m, f.rotation)

    def error(self, state: RobotState) -> FloatArray:
        """Pose error [m; rad] (reference minus current), world axes."""
        f = state.frames[self.frame]
        return np.concatenate([self.position_m - f.position_m,
                               pin.log3(self.rotation @ f.rotation.T)])

    def compute_jacobian(self, state: RobotState) -> FloatArray:
        """Rows of the frame Jacobian (LOCAL_WORLD_ALIGNED)."""
        return state.frames[self.frame].jacobian[self._rows]

    def compute_target(self, state: RobotState) -> FloatArray:
        """``a_ref + kp e + kd (twist_ref - twist) - J_dot v`` on the task rows."""
        f = state.frames[self.frame]
        g = self.gains
        a = self.acceleration + g.kp * self.error(state) + g.damping * (self.twist - f.velocity)
        return (a - f.drift)[self._rows]


class ComTask(Task):
    """Whole-body centre of mass position."""

    def __init__(self, weight: float, gains: Gains) -> None:
        super().__init__("com", weight)
        self.gains = gains
        self.position_m = np.zeros(3)
        self.velocity_m_s = np.zeros(3)
        self.acceleration_m_s2 = np.zeros(3)

    def set_reference(self, position_m: FloatArray, velocity_m_s: FloatArray | None = None,
                      acceleration_m_s2: FloatArray | None = None) -> None:
        """Reference CoM position, velocity and acceleration, world."""
        self.position_m = np.asarray(position_m, dtype=float)
        self.velocity_m_s = np.zeros(3) if velocity_m_s is None else np.asarray(velocity_m_s)
        self.acceleration_m_s2 = (np.zeros(3) if acceleration_m_s2 is None
                                  else np.asarray(acceleration_m_s2))

    def compute_jacobian(self, state: RobotState) -> FloatArray:
        """The CoM Jacobian (3 x nv)."""
        return state.com_jacobian

    def compute_target(self, state: RobotState) -> FloatArray:
        """``a_ref + kp (c_ref - c) + kd (v_ref - v) - J_dot v``."""
        g = self.gains
        return (self.acceleration_m_s2 + g.kp * (self.position_m - state.com_m)
                + g.damping * (self.velocity_m_s - state.com_velocity_m_s) - state.com_drift)


class PostureTask(Task):
    """Joint angles toward a reference posture (all 39 joints; the root is free)."""

    def __init__(self, weight: float, gains: Gains, n_root_v: int = 6,
                 n_root_q: int = 7) -> None:
        super().__init__("posture", weight)
        self.gains = gains
        self._nv0, self._nq0 = n_root_v, n_root_q
        self.q_ref: FloatArray | None = None
        self.v_ref: FloatArray | None = None
        #: Relative weight of each joint (1 by default): e.g. an idle arm held harder.
        self.joint_weights: FloatArray | None = None
        #: A further factor on each joint's weight for the current movement only (None: 1),
        #: e.g. the arm whose hand follows a path (:meth:`relieve`).
        self.relief: FloatArray | None = None

    def relieve(self, joints: npt.NDArray[np.bool_] | None, factor: float = 1.0) -> None:
        """Multiply the weights of ``joints`` (a mask over the 39 joints) by ``factor``."""
        if joints is None or factor == 1.0:
            self.relief = None
            return
        self.relief = np.where(joints, factor, 1.0)

    def set_reference(self, q_ref: FloatArray, v_ref: FloatArray | None = None) -> None:
        """Reference configuration (full nq; the root part is ignored) and joint velocities."""
        self.q_ref = np.asarray(q_ref, dtype=float)
        self.v_ref = None if v_ref is None else np.asarray(v_ref, dtype=float)

    def _row_scale(self, n: int) -> FloatArray:
        w = np.ones(n) if self.joint_weights is None else self.joint_weights
        if self.relief is not None:
            w = w * self.relief
        return np.sqrt(w)

    def compute_jacobian(self, state: RobotState) -> FloatArray:
        """[0 I] over the joint velocities, rows scaled by the square roots of the weights."""
        n = state.nv - self._nv0
        a = np.zeros((n, state.nv))
        a[:, self._nv0:] = np.diag(self._row_scale(n))
        return a

    def compute_target(self, state: RobotState) -> FloatArray:
        """``kp (q_ref - q) + kd (v_ref - v)`` on the joints (revolute joints: q and v align)."""
        if self.q_ref is None:
            raise InputError("posture task has no reference; call set_reference first")
        g = self.gains
        v_ref = np.zeros(state.nv - self._nv0) if self.v_ref is None else self.v_ref[self._nv0:]
        return self._row_scale(state.nv - self._nv0) * (
            g.kp * (self.q_ref[self._nq0:] - state.q[self._nq0:])
            + g.damping * (v_ref - state.v[self._nv0:]))
