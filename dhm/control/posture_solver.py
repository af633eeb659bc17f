"""The posture solver's plumbing: one URDF in Pinocchio and PlaCo, and the iterations.

:class:`PostureSolution` is what every posture solve returns. A body's models are loaded once
while its URDF is unchanged; the Gauss-Newton and Levenberg-Marquardt iterations run PlaCo's
``KinematicsSolver`` (a QP per step) to convergence (``dhm.control.posture``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import cache, lru_cache
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pinocchio as pin
import placo

from dhm.body.engines import load_pinocchio
from dhm.errors import BodyModelError, InputError, SimulationError

FloatArray = npt.NDArray[np.float64]

#: Frames whose world positions every :class:`PostureSolution` reports.
REPORTED_FRAMES: tuple[str, ...] = ("r_palm", "l_palm", "r_sole", "l_sole", "vertex")

# Convergence: stop when the largest Gauss-Newton step component is below this [m or rad].
_STEP_TOL = 1e-10
# ... or, for the damped reach iteration, when an accepted step lowers the merit by less than
# this fraction of it.
_COST_RTOL = 1e-8
# Levenberg-Marquardt step damping (weight of PlaCo's regularisation task, per rad^2 of step).
LM_DAMPING_START = 1e-4
_LM_DAMPING_MIN = 1e-7
_LM_DAMPING_MAX = 1e2
_LM_DAMPING_DOWN = 0.3
_LM_DAMPING_UP = 10.0


#: Joints a reach may not extend beyond upright (0 rad) or beyond where they start, whichever is
#: further back. Unbounded, the cheapest reach of a hand hanging below the lumbar joint is to
#: lean the trunk back (extension swings the hand forward): 12-22 deg of thorax extension and
#: the CoM pushed onto the heel margin for table-height targets (measured), where a person
#: flexes the elbow and leans slightly forward.
UPRIGHT_BOUNDED_JOINTS: tuple[str, ...] = (
    "lumbar_flexion", "thoracic_flexion", "r_hip_flexion", "l_hip_flexion")


@cache
def joint_group(name: str) -> str:
    """The posture-weight group of a joint (a key of ``dhm.control.posture``'s reach weights).

    Cached: a work cycle's plan asks it some 100,000 times for the body's 39 names.
    """
    dof = name[2:] if name[:2] in ("r_", "l_") else name
    if dof.startswith(("shoulder", "elbow", "forearm", "wrist")):
        return "arm"
    if dof in ("lumbar_flexion", "thoracic_flexion"):
        return "spine_flexion"
    if dof.startswith(("lumbar", "thoracic")):
        return "spine_twist"
    if dof.startswith("cervical"):
        return "neck"
    if dof == "hip_flexion":
        return "hip_flexion"
    if dof.startswith("hip"):
        return "hip_other"
    if dof.startswith("knee"):
        return "knee"
    return "foot"


@dataclass(frozen=True)
class PostureSolution:
    """A static whole-body posture, checked with Pinocchio.

    Attributes:
        q: (46,) Pinocchio configuration of :func:`dhm.body.engines.load_pinocchio` (free-flyer
            xyz [m] + quaternion x, y, z, w, then the 39 joint angles [rad]).
        com_m: (3,) whole-body centre of mass in the world [m].
        frame_positions_m: World position [m] of each frame in :data:`REPORTED_FRAMES`.
        residual_m: Remaining distance from the hand to its target [m] (0.0 for standing).
        iterations: Solver steps taken (QP solves, rejected damped steps and the final
            constraint restoration included).
        solve_time_s: Wall-clock time of the solve, model loading included [s].
    """

    q: FloatArray
    com_m: FloatArray
    frame_positions_m: dict[str, FloatArray]
    residual_m: float
    iterations: int
    solve_time_s: float = 0.0


class PostureBody:
    """One URDF in Pinocchio and in PlaCo, with the q index map between the two."""

    def __init__(self, urdf_path: Path) -> None:
        self.model = load_pinocchio(urdf_path)
        self.data = self.model.createData()
        try:
            # PlaCo always adds a free-flyer root; collisions are not needed for IK and would
            # only print PlaCo's neutral-pose self-collision report.
            self.robot = placo.RobotWrapper(str(urdf_path), placo.Flags.ignore_collisions)
        except RuntimeError as exc:
            raise BodyModelError(f"{urdf_path}: PlaCo cannot load the URDF ({exc})") from None
        pm = self.robot.model
        if pm.nq != self.model.nq or pm.nv != self.model.nv:
            raise BodyModelError(
                f"{urdf_path}: PlaCo (nq {pm.nq}) and Pinocchio (nq {self.model.nq}) differ")
        # Both add the free flyer first, so q[0:7] matches; joints are matched by name anyway.
        pin_idx, placo_idx = list(range(7)), list(range(7))
        for name in self.model.names[2:]:
            if not pm.existJointName(name):
                raise BodyModelError(f"{urdf_path}: PlaCo has no joint {name!r}")
            pin_idx.append(self.model.joints[self.model.getJointId(name)].idx_q)
            placo_idx.append(pm.joints[pm.getJointId(name)].idx_q)
        self._pin_idx = np.asarray(pin_idx)
        self._placo_idx = np.asarray(placo_idx)
        self.joint_names: tuple[str, ...] = tuple(self.model.names[2:])
        self.lower = self.model.lowerPositionLimit.copy()
        self.upper = self.model.upperPositionLimit.copy()
        self.arm_joints = tuple(j for j in self.joint_names if joint_group(j) == "arm")
        self._narrowed: set[str] = set()

    def reset_limits(self) -> None:
        """Give PlaCo back the model's limits of every joint a solve may have narrowed.

        Those are :data:`UPRIGHT_BOUNDED_JOINTS`, the arms and whatever :meth:`narrow` was
        given since the last reset. (Resetting only the current solve's narrowed joints left a
        trunk held by an earlier solve held in the next ones: the same reach then gave another
        posture after a different history, measured.)
        """
        for j in (*UPRIGHT_BOUNDED_JOINTS, *self.arm_joints, *sorted(self._narrowed)):
            i = self.idx_q(j)
            self.robot.set_joint_limits(j, float(self.lower[i]), float(self.upper[i]))
        self._narrowed.clear()

    def narrow(self, joint: str, lower_rad: float, upper_rad: float) -> None:
        """Set PlaCo's limits of ``joint`` until the next :meth:`reset_limits` [rad]."""
        self._narrowed.add(joint)
        self.robot.set_joint_limits(joint, float(lower_rad), float(upper_rad))

    def set_reach_limits(self, joint_limits: Mapping[str, tuple[float, float]],
                         q_start: FloatArray) -> None:
        """A reach's limits: the model's, narrowed to ``joint_limits`` [rad].

        The :data:`UPRIGHT_BOUNDED_JOINTS` are bounded below at upright (at ``q_start`` where
        it leans back), within those.

        Raises:
            InputError: An unknown joint or an empty range in ``joint_limits``.
        """
        self.reset_limits()
        ranges: dict[str, tuple[float, float]] = {}
        for j, (lo, hi) in joint_limits.items():
            if j not in self.joint_names:
                raise InputError(f"joint_limits: unknown joint {j!r}")
            i = self.idx_q(j)
            lo, hi = max(float(lo), float(self.lower[i])), min(float(hi), float(self.upper[i]))
            if not lo <= hi:
                raise InputError(f"joint_limits: empty range for {j!r}")
            ranges[j] = (lo, hi)
        for j in UPRIGHT_BOUNDED_JOINTS:
            i = self.idx_q(j)
            lo, hi = ranges.get(j, (float(self.lower[i]), float(self.upper[i])))
            ranges[j] = (min(max(lo, min(0.0, float(q_start[i]))), hi), hi)
        for j, (lo, hi) in ranges.items():
            self.narrow(j, lo, hi)

    def to_placo(self, q: FloatArray) -> FloatArray:
        """A Pinocchio configuration in PlaCo's joint order."""
        out = np.empty(self.model.nq)
        out[self._placo_idx] = q[self._pin_idx]
        return out

    def from_placo(self, q_placo: FloatArray) -> FloatArray:
        """A PlaCo configuration in Pinocchio's joint order."""
        out = np.empty(self.model.nq)
        out[self._pin_idx] = q_placo[self._placo_idx]
        return out

    def placo_idx_q(self, joint: str) -> int:
        """Index of ``joint`` in PlaCo's configuration."""
        pm = self.robot.model
        return int(pm.joints[pm.getJointId(joint)].idx_q)

    def idx_q(self, joint: str) -> int:
        """Index of ``joint`` in Pinocchio's configuration."""
        return int(self.model.joints[self.model.getJointId(joint)].idx_q)

    def placements(self, q: FloatArray) -> pin.Data:
        """Frame placements at ``q`` (Pinocchio's data, updated)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data

    def frame(self, name: str) -> pin.SE3:
        """Placement of frame ``name`` from the last :meth:`placements`."""
        return self.data.oMf[self.model.getFrameId(name)]

    def solution(self, q: FloatArray, residual_m: float, iterations: int,
                 t0: float) -> PostureSolution:
        """The :class:`PostureSolution` of ``q``, every number recomputed with Pinocchio."""
        self.placements(q)
        frames = {f: self.frame(f).translation.copy() for f in REPORTED_FRAMES}
        com = pin.centerOfMass(self.model, self.data, q).copy()
        q = q.copy()
        q.setflags(write=False)
        return PostureSolution(q=q, com_m=com, frame_positions_m=frames, residual_m=residual_m,
                               iterations=iterations, solve_time_s=time.perf_counter() - t0)


@lru_cache(maxsize=4)
def cached_body(urdf_path: Path, mtime_ns: int, size: int) -> PostureBody:
    """The loaded body of a URDF file of this modification time and size."""
    return PostureBody(urdf_path)


def posture_body(urdf_path: Path) -> PostureBody:
    """The loaded body of ``urdf_path``, kept while the file is unchanged.

    Loading the URDF into Pinocchio and PlaCo took 96 ms of a 102 ms reach solve (female p50),
    and a work cycle solves a dozen postures of one body. Callers set every state they use
    (the configuration, the joint limits they narrow) before solving.
    """
    path = Path(urdf_path).resolve()
    try:
        st = path.stat()
    except OSError as exc:
        raise BodyModelError(f"{urdf_path}: cannot read the URDF ({exc.strerror})") from None
    return cached_body(path, st.st_mtime_ns, st.st_size)


def iterate(solver: placo.KinematicsSolver, robot: placo.RobotWrapper, max_iter: int,
             before_step: Callable[[], None] | None = None) -> int:
    """Plain Gauss-Newton steps until the step is below :data:`_STEP_TOL`; return the count.

    ``before_step`` runs after each kinematics update, before the QP (to relinearise a
    constraint).
    """
    for k in range(1, max_iter + 1):
        robot.update_kinematics()
        if before_step is not None:
            before_step()
        dq = _solve_step(solver, k)
        if float(np.max(np.abs(dq))) < _STEP_TOL:
            return k
    return max_iter


def _solve_step(solver: placo.KinematicsSolver, k: int) -> FloatArray:
    try:
        return np.asarray(solver.solve(True))
    except RuntimeError as exc:
        raise SimulationError(f"posture QP failed at iteration {k} ({exc})") from None


def iterate_damped(solver: placo.KinematicsSolver, robot: placo.RobotWrapper,
                    damping: placo.RegularizationTask, merit: Callable[[], float],
                    max_iter: int, before_step: Callable[[], None] | None = None) -> int:
    """Levenberg-Marquardt steps: accept a step only if it lowers ``merit``, else retry damped.

    Plain Gauss-Newton steps can cycle (a light hand on a long lever asks for big wrist steps
    that overshoot); adapting the step damping makes every accepted step a descent step. Stops
    at an accepted step that is small or hardly lowers the merit, when no descent is left at
    the largest damping, or at ``max_iter``.

    Returns:
        The number of steps tried (accepted or not).
    """
    lam = LM_DAMPING_START
    robot.update_kinematics()
    cost = merit()
    for k in range(1, max_iter + 1):
        damping.set_weight(lam)  # (configure() would scale it, not set it)
        q_prev = np.array(robot.state.q)
        robot.update_kinematics()
        if before_step is not None:
            before_step()
        dq = _solve_step(solver, k)
        robot.update_kinematics()
        new_cost = merit()
        if new_cost <= cost:
            decrease, cost = cost - new_cost, new_cost
            lam = max(lam * _LM_DAMPING_DOWN, _LM_DAMPING_MIN)
            if float(np.max(np.abs(dq))) < _STEP_TOL or decrease < _COST_RTOL * cost:
                return k
        else:
            robot.state.q = q_prev
            lam *= _LM_DAMPING_UP
            if lam > _LM_DAMPING_MAX:
                return k
    return max_iter


def add_support(solver: placo.KinematicsSolver, feet: dict[str, pin.SE3],
                 regions: Sequence[tuple[FloatArray, float]] = ()) -> None:
    """Hard tasks: each sole frame at its placement; the CoM inside each (polygon, margin)."""
    for f, placement in feet.items():
        solver.add_frame_task(f, placement.homogeneous).configure(f, "hard", 1.0)
    for i, (polygon_ccw, margin_m) in enumerate(regions):
        # PlaCo wants the polygon clockwise; its margin shifts every edge inward.
        solver.add_com_polygon_constraint(list(polygon_ccw[::-1]), margin_m).configure(
            f"com_polygon_{i}", "hard", 1.0)
