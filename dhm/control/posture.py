"""Static whole-body postures: quiet standing and reaching a hand target with the feet fixed.

Both are solved as inverse kinematics with PlaCo's ``KinematicsSolver`` (a QP per Gauss-Newton
step, hard tasks as equalities, soft tasks as weighted least squares, joint limits as
inequalities), iterated to convergence. PlaCo's robot is loaded from the same URDF as Pinocchio's
model; configurations are mapped between the two by joint name, and every returned number (frame
positions, CoM, residual) is recomputed with Pinocchio on the returned ``q``, independently of
PlaCo.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pinocchio as pin
import placo

from dhm.body.skeleton import Skeleton
from dhm.control.clearance import ClearanceBox, trunk_points
from dhm.control.posture_bounds import ReachBounds
from dhm.control.posture_inputs import HAND_FRAMES, ReachGoal, reach_inputs
from dhm.control.posture_solver import LM_DAMPING_START as _LM_DAMPING_START
from dhm.control.posture_solver import (
    REPORTED_FRAMES,
    UPRIGHT_BOUNDED_JOINTS,
    PostureSolution,
)
from dhm.control.posture_solver import PostureBody as _Body
from dhm.control.posture_solver import add_support as _add_support
from dhm.control.posture_solver import iterate as _iterate
from dhm.control.posture_solver import iterate_damped as _iterate_damped
from dhm.control.posture_solver import joint_group as _joint_group
from dhm.control.posture_solver import posture_body as _body
from dhm.control.support import (
    FOOT_FRAMES,
    edges_signed_distance,
    loaded_com_polygon,
    polygon_edges,
    polygon_signed_distance,
    support_polygon,
    support_regions,
)
from dhm.control.upright import TRUNK_FRAME, TRUNK_MAX_INCLINATION_RAD
from dhm.errors import InputError, ReachError

__all__ = ["FOOT_FRAMES", "HAND_FRAMES", "RELAXED_ELBOW_FLEXION_RAD", "REPORTED_FRAMES",
           "UPRIGHT_BOUNDED_JOINTS", "PostureSolution", "loaded_com_polygon",
           "polygon_signed_distance", "reach_posture", "standing_posture", "support_polygon"]

FloatArray = npt.NDArray[np.float64]

_STANDING_MAX_ITER = 100
_REACH_MAX_ITER = 400

# Standing weights (soft tasks; the feet, knees and CoM are hard). The pelvis orientation weight
# keeps the pelvis level; the posture weight pulls every other joint to zero (arms hanging, trunk
# and head upright) and picks one solution in the knee-in/knee-out self-motion of each leg.
_STAND_PELVIS_WEIGHT = 1.0
_STAND_POSTURE_WEIGHT = 1e-2

# Reach weights [1/m^2 for the hand, 1/rad^2 for joints]. The hand task is soft (an unreachable
# target must give a best effort, not an infeasible QP); the posture weights, relative to it,
# decide which joints move: arms cheapest, then trunk flexion and hip flexion (leaning), then
# twisting and side-bending, the neck and feet, and the knees dearest (no crouching).
_REACH_HAND_WEIGHT = 1.0
_REACH_ORIENTATION_WEIGHT = 0.1
_REACH_GROUP_WEIGHTS: dict[str, float] = {
    "arm": 1e-5,
    "spine_flexion": 1e-4,
    "hip_flexion": 1e-4,
    "spine_twist": 3e-4,
    "neck": 1e-3,
    "hip_other": 1e-3,
    "foot": 1e-3,
    "knee": 1e-2,
}
# Weight of the hard constraints' (feet, CoM polygon) squared nonlinear drift in the step merit.
# The drift left at the end (order 1e-6) is removed by a restoration solve.
_LM_CONSTRAINT_WEIGHT = 1e2

def _neutral_q(body: _Body, skeleton: Skeleton) -> FloatArray:
    q = pin.neutral(body.model)
    q[0:3] = skeleton.neutral_base_position_m
    return q


#: Elbow flexion of a relaxed standing posture [rad] (about 11 deg; an assumption, close to a
#: relaxed hanging arm). With the default straight elbow (on its limit) the hanging arm is
#: singular for motion along its axis: the controller cannot lift the hand straight up from
#: there (measured); work cycles that start with such a lift should stand with this value.
RELAXED_ELBOW_FLEXION_RAD = 0.2


def _standing_start(body: _Body, q0: FloatArray, knee_flexion_rad: float,
                    elbow_flexion_rad: float) -> FloatArray:
    """Near the standing answer: knees bent, hips and ankles each taking half, elbows set.

    So the first steps are small.
    """
    q_init = q0.copy()
    for side in ("r", "l"):
        q_init[body.idx_q(f"{side}_knee_flexion")] = knee_flexion_rad
        q_init[body.idx_q(f"{side}_hip_flexion")] = 0.5 * knee_flexion_rad
        q_init[body.idx_q(f"{side}_ankle_flexion")] = 0.5 * knee_flexion_rad
        q_init[body.idx_q(f"{side}_elbow_flexion")] = elbow_flexion_rad
    return q_init


def _standing_solver(body: _Body, feet: dict[str, pin.SE3], target: FloatArray,
                     knees: tuple[str, str], knee_flexion_rad: float) -> placo.KinematicsSolver:
    """The tasks of quiet standing (see :func:`standing_posture`) on the body's PlaCo robot."""
    solver = placo.KinematicsSolver(body.robot)
    solver.enable_joint_limits(True)
    _add_support(solver, feet)
    com = solver.add_com_task(np.array([target[0], target[1], 0.0]))
    com.mask.set_axises("xy")
    com.configure("com", "hard", 1.0)
    knee_task = solver.add_joints_task()
    knee_task.set_joints({k: knee_flexion_rad for k in knees})
    knee_task.configure("knees", "hard", 1.0)
    pelvis = solver.add_orientation_task("pelvis", np.eye(3))
    pelvis.configure("pelvis", "soft", _STAND_PELVIS_WEIGHT)
    # Spine, neck and arms stay exactly where the start put them (masked): trunk and head
    # upright, arms hanging.
    for j in body.joint_names:
        if _joint_group(j) in ("arm", "spine_flexion", "spine_twist", "neck"):
            solver.mask_dof(j)
    # Hip and ankle flexion are left free to take up the knee flexion; the other leg joints are
    # pulled to zero, which also picks one solution in each leg's knee-in/knee-out self-motion.
    posture = solver.add_joints_task()
    posture.set_joints({j: 0.0 for j in body.joint_names
                        if _joint_group(j) in ("hip_other", "foot")
                        and not j.endswith("ankle_flexion")})
    posture.configure("legs", "soft", _STAND_POSTURE_WEIGHT)
    return solver


def standing_posture(urdf_path: Path, skeleton: Skeleton, *, knee_flexion_rad: float = 0.10,
                     com_offset_m: tuple[float, float] = (0.0, 0.0),
                     elbow_flexion_rad: float = 0.0) -> PostureSolution:
    """Quiet standing: feet flat at their neutral placement, CoM over the support centre.

    Solved: both sole frames at their q = 0 pose (hard), both knees at ``knee_flexion_rad``
    (hard), CoM x, y at the midpoint of the sole frames plus ``com_offset_m`` (hard), spine,
    neck and arms held (trunk and head upright, arms hanging with the elbows slightly flexed
    at ``elbow_flexion_rad``), pelvis level (soft,
    weight 1), the remaining leg joints except hip and ankle flexion toward zero (soft, weight
    1e-2), joint limits. Hip and ankle flexion take up the knee flexion so the feet stay flat.

    Args:
        urdf_path: The body's URDF (``write_body_model(...).urdf``).
        skeleton: The skeleton the URDF was written from.
        knee_flexion_rad: Knee flexion of both knees [rad]; a straight knee sits on its limit,
            so keep a few degrees.
        com_offset_m: CoM offset from the support-polygon centre, world x (forward) and y
            (left) [m].
        elbow_flexion_rad: Elbow flexion of both hanging arms [rad].

    Returns:
        The posture, ``residual_m`` 0.0.

    Raises:
        InputError: Knee flexion outside its joint limits.
        ReachError: The CoM target lies outside the support polygon, or the solve misses it.
        BodyModelError: The URDF cannot be loaded.
    """
    t0 = time.perf_counter()
    body = _body(urdf_path)
    body.reset_limits()
    knees = ("r_knee_flexion", "l_knee_flexion")
    lo, hi = body.lower[body.idx_q(knees[0])], body.upper[body.idx_q(knees[0])]
    if not lo < knee_flexion_rad < hi:
        raise InputError(f"knee_flexion_rad {knee_flexion_rad} outside the knee range "
                         f"({lo:.3f}, {hi:.3f}) rad")
    q0 = _neutral_q(body, skeleton)
    body.placements(q0)
    feet = {f: body.frame(f).copy() for f in FOOT_FRAMES}
    centre = 0.5 * (feet["r_sole"].translation + feet["l_sole"].translation)
    target = centre[:2] + np.asarray(com_offset_m, dtype=float)
    polygon = support_polygon(skeleton, q0, body.model)
    if not np.all(np.isfinite(target)) or polygon_signed_distance(polygon, target) <= 0.0:
        raise ReachError(
            f"standing CoM target ({target[0]:.3f}, {target[1]:.3f}) m lies outside the support "
            f"polygon by {-polygon_signed_distance(polygon, target):.3f} m; "
            "use a smaller com_offset_m")

    robot = body.robot
    robot.state.q = body.to_placo(_standing_start(body, q0, knee_flexion_rad, elbow_flexion_rad))
    solver = _standing_solver(body, feet, target, knees, knee_flexion_rad)
    iterations = _iterate(solver, robot, _STANDING_MAX_ITER)

    q = body.from_placo(np.asarray(robot.state.q))
    sol = body.solution(q, 0.0, iterations, t0)
    body.placements(q)
    foot_err = max(_pose_error(body.frame(f), feet[f]) for f in FOOT_FRAMES)
    com_err = float(np.linalg.norm(sol.com_m[:2] - target))
    if foot_err > 1e-6 or com_err > 1e-4:
        raise ReachError(
            f"standing posture not reached: CoM target ({target[0]:.3f}, {target[1]:.3f}) m "
            f"missed by {com_err:.2e} m, feet by {foot_err:.2e}; "
            "use a smaller com_offset_m or knee_flexion_rad")
    return sol


def _pose_error(a: pin.SE3, b: pin.SE3) -> float:
    """Largest of the position error [m] and rotation angle [rad] between two placements."""
    return float(max(np.linalg.norm(a.translation - b.translation),
                     np.linalg.norm(pin.log3(a.rotation.T @ b.rotation))))


def _reach_merit(body: _Body, hand: str, target: FloatArray, target_rotation: FloatArray | None,
                 q_start: FloatArray, feet: dict[str, pin.SE3],
                 regions: Sequence[tuple[FloatArray, float]],
                 held: Mapping[str, pin.SE3],
                 bounds: ReachBounds | None = None,
                 joint_targets: Mapping[str, tuple[float, float]] | None = None
                 ) -> Callable[[], float]:
    """The reach QP's soft objective at PlaCo's current state, plus the hard constraints' drift.

    Evaluated on PlaCo's state (kinematics already updated) so that the step test costs no
    extra forward kinematics.
    """
    groups = [(w, np.array([body.placo_idx_q(j) for j in body.joint_names
                            if _joint_group(j) == g])) for g, w in _REACH_GROUP_WEIGHTS.items()]
    q_ref, robot = body.to_placo(q_start), body.robot
    extra = [(body.placo_idx_q(j), angle, w) for j, (angle, w) in (joint_targets or {}).items()]
    region_edges = [(polygon_edges(polygon), margin) for polygon, margin in regions]

    def merit() -> float:
        q_now = np.asarray(robot.state.q)
        t_hand = robot.get_T_world_frame(hand)
        cost = _REACH_HAND_WEIGHT * float(np.sum((t_hand[:3, 3] - target) ** 2))
        if target_rotation is not None:
            err = pin.log3(t_hand[:3, :3].T @ target_rotation)
            cost += _REACH_ORIENTATION_WEIGHT * float(err @ err)
        for frame, pose in held.items():
            t_held = robot.get_T_world_frame(frame)
            err = pin.log3(t_held[:3, :3].T @ pose.rotation)
            cost += (_REACH_HAND_WEIGHT * float(np.sum((t_held[:3, 3] - pose.translation) ** 2))
                     + _REACH_ORIENTATION_WEIGHT * float(err @ err))
        for w, idx in groups:
            d = q_now[idx] - q_ref[idx]
            cost += w * float(d @ d)
        for i, angle, w in extra:
            cost += w * float(q_now[i] - angle) ** 2
        drift = sum(_pose_error(pin.SE3(robot.get_T_world_frame(f)), feet[f]) ** 2
                    for f in FOOT_FRAMES)
        com = robot.com_world()[:2]
        drift += sum(max(0.0, margin - edges_signed_distance(edges, com)) ** 2
                     for edges, margin in region_edges)
        if bounds is not None:
            drift += bounds.violation()
        return cost + _LM_CONSTRAINT_WEIGHT * drift

    return merit


def _add_joint_targets(solver: placo.KinematicsSolver, body: _Body,
                       joint_targets: Mapping[str, tuple[float, float]]) -> None:
    """One soft joints task per (angle [rad], weight [1/rad^2]) target."""
    for j, (angle, weight) in joint_targets.items():
        if j not in body.joint_names or not (np.isfinite(angle) and weight >= 0.0):
            raise InputError(f"joint_targets: bad target {j!r}: ({angle}, {weight})")
        task = solver.add_joints_task()
        task.set_joints({j: float(angle)})
        task.configure(f"target_{j}", "soft", float(weight))


def reach_posture(urdf_path: Path, skeleton: Skeleton, target_position_m: Sequence[float], *,
                  hand: str = "r_palm", start: PostureSolution | None = None,
                  target_rotation: FloatArray | None = None, tolerance_m: float = 0.01,
                  com_margin_m: float = 0.02,
                  hand_force_n: Sequence[float] | None = None,
                  hold_hands: Sequence[str] = (),
                  joint_targets: Mapping[str, tuple[float, float]] | None = None,
                  joint_limits: Mapping[str, tuple[float, float]] | None = None,
                  obstacles: Sequence[ClearanceBox] = ()) -> PostureSolution:
    """A standing posture with one palm at a target, the feet where ``start`` has them.

    Solved: both sole frames at their ``start`` pose (hard); CoM x, y inside the support
    polygon shrunk by ``com_margin_m`` (hard) and, with ``hand_force_n``, also the centre of
    pressure under that force (:func:`loaded_com_polygon`, hard: a push leans into it); palm
    at the target (soft, weight 1) and, if given, palm orientation (soft, weight 0.1); the
    ``hold_hands`` palms at their ``start`` pose (soft, the same weights: a hand holding a part
    stays where it is while the other reaches); every
    joint pulled toward ``start`` (soft, per rad^2: arms 1e-5, trunk and hip flexion 1e-4,
    trunk side-bending and rotation 3e-4, neck, other hip dofs and feet 1e-3, knees 1e-2, so
    the arm moves first, then the trunk leans, and the body does not crouch); joint limits,
    with trunk and hip flexion bounded below at upright (:data:`UPRIGHT_BOUNDED_JOINTS`: a
    reach leans forward, never back), and the thorax itself inclined at least 1.5 deg forward
    (hard, :class:`dhm.control.upright.TrunkUpright`: the pelvis cannot tilt it back); a
    posture that leans the thorax past 18 deg is solved again with that ceiling (hard), and
    kept if the target is not reached so;
    the trunk's solids clear of ``obstacles`` (hard, :class:`dhm.control.clearance.BodyClearance`:
    the hips do not push into a table's edge; solved again without it if nothing else helps).
    Solved with damped (Levenberg-Marquardt) steps, then a restoration solve that puts the
    feet, CoM and thorax bound exactly back on their constraints.

    Args:
        urdf_path: The body's URDF.
        skeleton: The skeleton the URDF was written from.
        target_position_m: (3,) palm centre target in the world [m].
        hand: ``"r_palm"`` or ``"l_palm"``.
        start: Posture to start from and regularise toward; :func:`standing_posture` if None.
        target_rotation: Optional (3, 3) world orientation of the palm frame.
        tolerance_m: Largest accepted distance from the palm to the target [m].
        com_margin_m: Smallest distance from the CoM projection (and, with a hand force, from
            the centre of pressure under it) to the support polygon's edges [m].
        hand_force_n: (3,) force on the body at the palm target [N] in the world frame, e.g.
            the reaction of a clip being pushed; None: no external force.
        hold_hands: Other palm frames to keep at their pose in ``start``.
        joint_targets: Extra soft joint tasks, name -> (angle [rad], weight [1/rad^2]), e.g.
            the working arm toward neutral (:mod:`dhm.control.comfort`).
        joint_limits: Narrower limits in this solve, name -> (lower, upper) [rad] within the
            model's range, e.g. an arm kept off the ends of its range.
        obstacles: Workstation boxes the trunk keeps clear of.

    Returns:
        The posture; ``residual_m`` is the palm-to-target distance (Pinocchio).

    Raises:
        InputError: Bad hand name, target shape, rotation, tolerance or force.
        ReachError: After convergence the palm is farther than ``tolerance_m`` from the target,
            or a held palm has moved farther than that.
        SimulationError: A QP step failed.
    """
    t0 = time.perf_counter()
    target, target_rotation = reach_inputs(hand, hold_hands, target_position_m, tolerance_m,
                                           com_margin_m, target_rotation)
    if start is None:
        start = standing_posture(urdf_path, skeleton)
    goal = ReachGoal(hand, target, target_rotation, tolerance_m, com_margin_m, hand_force_n,
                     tuple(hold_hands), joint_targets or {}, joint_limits or {}, tuple(obstacles))
    return _solve_in_order(urdf_path, skeleton, start, goal, t0)


def _solve_in_order(urdf_path: Path, skeleton: Skeleton, start: PostureSolution,
                    goal: ReachGoal, t0: float) -> PostureSolution:
    """Free first (with the clearance), then within the trunk ceiling if it leant past it."""
    try:
        free = _solve_reach(urdf_path, skeleton, start, goal, None, t0)
    except ReachError:
        if not goal.obstacles:
            raise
        # The trunk's solids are simplified; a reach that needs them to touch a box is solved
        # as before the boxes were known.
        goal = goal.without_obstacles()
        free = _solve_reach(urdf_path, skeleton, start, goal, None, t0)
    body = _body(urdf_path)
    body.placements(free.q)
    if body.frame(TRUNK_FRAME).rotation[0, 2] <= np.sin(TRUNK_MAX_INCLINATION_RAD) + 1e-9:
        return free
    try:
        # Leant past the ceiling: solved again within it, the arm taking the rest. (Bounded
        # from the start, some reaches kept a lean they did not need; measured.)
        return _solve_reach(urdf_path, skeleton, start, goal, TRUNK_MAX_INCLINATION_RAD, t0)
    except ReachError:
        return free  # a part low and far (a bin below the hanging hand) needs the deeper lean


def _solve_reach(urdf_path: Path, skeleton: Skeleton, start: PostureSolution, goal: ReachGoal,
                 ceiling_rad: float | None, t0: float) -> PostureSolution:
    """:func:`reach_posture`'s solve with the thorax's forward lean at most ``ceiling_rad``."""
    body = _body(urdf_path)
    q_start = _start_q(body, start)
    body.placements(q_start)
    feet = {f: body.frame(f).copy() for f in FOOT_FRAMES}
    held = {f: body.frame(f).copy() for f in goal.hold_hands}
    regions = support_regions(skeleton, body.model, q_start, goal.hand, goal.target,
                              goal.com_margin_m, goal.hand_force_n)
    robot = body.robot
    points = trunk_points(skeleton) if goal.obstacles else {}
    solver, bounds, damping = _reach_solver(body, q_start, feet, regions, goal, held,
                                            ceiling_rad, points)
    merit = _reach_merit(body, goal.hand, goal.target, goal.rotation, q_start, feet, regions,
                         held, bounds, goal.joint_targets or None)
    iterations = _iterate_damped(solver, robot, damping, merit, _REACH_MAX_ITER,
                                 bounds.update)
    iterations += _restore(body, feet, regions, ceiling_rad, goal.obstacles, points)

    q = body.from_placo(np.asarray(robot.state.q))
    body.placements(q)
    residual = float(np.linalg.norm(body.frame(goal.hand).translation - goal.target))
    sol = body.solution(q, residual, iterations, t0)
    _check_reached(body, sol, goal.hand, goal.target, goal.tolerance_m, held, regions,
                   goal.com_margin_m)
    return sol


def _start_q(body: _Body, start: PostureSolution) -> FloatArray:
    """``start``'s configuration, checked against the body's model."""
    q_start = np.asarray(start.q, dtype=float)
    if q_start.shape != (body.model.nq,):
        raise InputError(f"start.q must have shape ({body.model.nq},), got {q_start.shape}")
    return q_start


def _restore(body: _Body, feet: dict[str, pin.SE3],
             regions: Sequence[tuple[FloatArray, float]], ceiling_rad: float | None,
             obstacles: Sequence[ClearanceBox], points: Mapping[str, FloatArray]) -> int:
    """The smallest correction that puts the feet, CoM and thorax back on their constraints.

    It removes the drift the damped steps may leave (order 1e-6); returns its step count.
    """
    restore = placo.KinematicsSolver(body.robot)
    restore.enable_joint_limits(True)
    _add_support(restore, feet, regions)
    bounds = ReachBounds(restore, body.robot, FOOT_FRAMES[0], ceiling_rad, obstacles, points)
    restore.add_regularization_task(1.0)
    return _iterate(restore, body.robot, _STANDING_MAX_ITER, bounds.update)


def _reach_solver(body: _Body, q_start: FloatArray, feet: dict[str, pin.SE3],
                  regions: Sequence[tuple[FloatArray, float]], goal: ReachGoal,
                  held: dict[str, pin.SE3], ceiling_rad: float | None,
                  points: Mapping[str, FloatArray]
                  ) -> tuple[placo.KinematicsSolver, ReachBounds, placo.RegularizationTask]:
    """The reach's tasks (see :func:`reach_posture`) on the body's robot, set at ``q_start``.

    Returns:
        The solver, its linearised bounds and its step damping task.
    """
    hand, target, target_rotation = goal.hand, goal.target, goal.rotation
    robot = body.robot
    robot.state.q = body.to_placo(q_start)
    body.set_reach_limits(goal.joint_limits, q_start)
    solver = placo.KinematicsSolver(robot)
    solver.enable_joint_limits(True)
    _add_support(solver, feet, regions)
    solver.add_position_task(hand, target).configure("hand", "soft", _REACH_HAND_WEIGHT)
    if target_rotation is not None:
        solver.add_orientation_task(hand, target_rotation).configure(
            "hand_orientation", "soft", _REACH_ORIENTATION_WEIGHT)
    for frame, pose in held.items():
        solver.add_position_task(frame, pose.translation).configure(
            f"held_{frame}", "soft", _REACH_HAND_WEIGHT)
        solver.add_orientation_task(frame, pose.rotation).configure(
            f"held_{frame}_orientation", "soft", _REACH_ORIENTATION_WEIGHT)
    for group, weight in _REACH_GROUP_WEIGHTS.items():
        task = solver.add_joints_task()
        task.set_joints({j: float(q_start[body.idx_q(j)]) for j in body.joint_names
                         if _joint_group(j) == group})
        task.configure(f"posture_{group}", "soft", weight)
    _add_joint_targets(solver, body, goal.joint_targets)
    bounds = ReachBounds(solver, robot, FOOT_FRAMES[0], ceiling_rad, goal.obstacles, points)
    damping = solver.add_regularization_task(_LM_DAMPING_START)
    return solver, bounds, damping


def _check_reached(body: _Body, sol: PostureSolution, hand: str, target: FloatArray,
                   tolerance_m: float, held: dict[str, pin.SE3],
                   regions: Sequence[tuple[FloatArray, float]], com_margin_m: float) -> None:
    """Raise :class:`ReachError` unless the solved posture meets every goal of the reach."""
    residual = sol.residual_m
    if residual > tolerance_m:
        raise ReachError(
            f"{hand} target ({target[0]:.3f}, {target[1]:.3f}, {target[2]:.3f}) m not "
            f"reachable: the palm stays {residual:.3f} m away; move the operator or the target "
            "closer")
    for frame, pose in held.items():
        moved = float(np.linalg.norm(body.frame(frame).translation - pose.translation))
        if moved > tolerance_m:
            raise ReachError(
                f"{hand} target ({target[0]:.3f}, {target[1]:.3f}, {target[2]:.3f}) m not "
                f"reachable while {frame} holds its place: it would move {moved:.3f} m; bring "
                "the two hands' work closer together")
    for i, (region, need) in enumerate(regions):
        margin = polygon_signed_distance(region, sol.com_m[:2])
        if margin < need - 1e-6:
            what = "the CoM" if i == 0 else "the centre of pressure under the hand force"
            scale = need / com_margin_m if com_margin_m > 0.0 else 1.0
            raise ReachError(
                f"{hand} target ({target[0]:.3f}, {target[1]:.3f}, {target[2]:.3f}) m reached "
                f"with {what} only {margin / scale:.3f} m inside the feet (need "
                f"{com_margin_m:.3f} m); move the operator closer or lower the force")
