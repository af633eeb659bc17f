"""The trunk kept clear of the workstation in the posture solver.

A reach that leans the trunk little (:mod:`dhm.control.upright`) brings the hand forward by
pushing the hips forward; a short operator's abdomen then goes into the table's near edge,
which no person does and which the simulation would turn into a contact (a 1.52 m woman
reaching 42 cm beyond a table's edge at her abdomen's height: 0.8 cm from it unbounded;
tests/test_control_clearance.py). :class:`BodyClearance` is the hard inequality that keeps
the trunk's solids a stated distance from the workstation's boxes, so such a reach is solved
with a deeper lean instead.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import placo

from dhm.body.shapes import trunk_vertices
from dhm.body.skeleton import Skeleton
from dhm.geometry import box_distance, box_signed_distance, rpy_matrix

FloatArray = npt.NDArray[np.float64]

#: Links whose solids keep clear of the workstation: the trunk, the part of the body that a
#: reach moves toward a table edge (the arms must touch the work; the legs stay behind the
#: feet's line).
CLEARANCE_LINKS: tuple[str, ...] = ("pelvis", "abdomen", "thorax")
#: Smallest distance from a trunk solid to a workstation box [m] (an assumption: clothing and
#: the controller's tracking error, a few cm).
BODY_CLEARANCE_M = 0.03
#: Points farther than this from a box get no row in a step [m]: a damped step moves the trunk
#: a few cm at most, so only the near side of a solid can reach the box.
_ACTIVE_M = 0.08
#: Rows per (link, box) pair: that many of the solid's nearest points are bounded each step.
_ROWS_PER_PAIR = 4


@dataclass(frozen=True)
class ClearanceBox:
    """A workstation box the trunk keeps clear of, in the world.

    Attributes:
        center_m: (3,) centre [m].
        rotation: (3, 3) box axes in the world (columns).
        half_size_m: (3,) half edge lengths [m].
    """

    center_m: FloatArray
    rotation: FloatArray
    half_size_m: FloatArray

    @classmethod
    def from_rpy(cls, center_m: Sequence[float], size_m: Sequence[float],
                 rpy_deg: Sequence[float] = (0.0, 0.0, 0.0)) -> ClearanceBox:
        """A box from its centre, full sizes and URDF roll-pitch-yaw [deg]."""
        return cls(np.asarray(center_m, dtype=float),
                   rpy_matrix(np.radians(np.asarray(rpy_deg, dtype=float))),
                   0.5 * np.asarray(size_m, dtype=float))


def trunk_points(skeleton: Skeleton) -> dict[str, FloatArray]:
    """The vertices of each :data:`CLEARANCE_LINKS` solid in its link frame [m], by link."""
    vertices = trunk_vertices(skeleton)
    return {link: vertices[link] for link in CLEARANCE_LINKS}


def _skew(v: FloatArray) -> FloatArray:
    """(n, 3, 3) cross-product matrices of (n, 3) vectors."""
    s = np.zeros((v.shape[0], 3, 3))
    s[:, 0, 1], s[:, 0, 2], s[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    return s - s.transpose(0, 2, 1)


class BodyClearance:
    """Hard inequalities: every trunk point at least ``clearance_m`` from every box.

    Linearised again before every QP step, as :class:`dhm.control.upright.TrunkUpright` is:
    for a point ``p`` of a link with signed distance ``d`` to a box and unit gradient ``n``,
    ``d + n^T J_p dq >= clearance``, with ``J_p`` the point's Jacobian relative to
    ``fixed_frame`` (a sole the solver holds fixed, so the free-flyer columns cancel). A point
    already nearer than the clearance (a start posture that was) may not come nearer. Each
    step bounds the :data:`_ROWS_PER_PAIR` nearest points of each (link, box) pair within
    :data:`_ACTIVE_M`.

    Args:
        solver: The PlaCo solver to add the constraint to.
        robot: Its robot.
        fixed_frame: A frame held fixed by a hard task of the same solver.
        points_m: Points of each link in its frame [m], by PlaCo frame name
            (:func:`trunk_points`).
        boxes: The boxes to keep clear of.
        clearance_m: Smallest distance [m].
    """

    def __init__(self, solver: placo.KinematicsSolver, robot: placo.RobotWrapper,
                 fixed_frame: str, points_m: Mapping[str, FloatArray],
                 boxes: Sequence[ClearanceBox], clearance_m: float = BODY_CLEARANCE_M) -> None:
        self.robot = robot
        self.fixed_frame = fixed_frame
        self.points_m = dict(points_m)
        self.boxes = tuple(boxes)
        self.clearance_m = float(clearance_m)
        self.rows = max(1, len(self.points_m) * len(self.boxes) * _ROWS_PER_PAIR)
        # Each solid's bounding sphere in its link frame: a link whose sphere is far from every
        # box is skipped without looking at its points (most steps of most reaches).
        self._centres = [p.mean(axis=0) for p in self.points_m.values()]
        self._radii = np.array([float(np.linalg.norm(p - c, axis=1).max())
                                for p, c in zip(self.points_m.values(), self._centres,
                                                strict=True)])
        self._cache: tuple[FloatArray, list[FloatArray], FloatArray] | None = None
        nq = robot.model.nq
        self.constraint = solver.add_joint_space_half_spaces_constraint(
            np.zeros((self.rows, nq)), np.ones(self.rows))
        self.constraint.configure("body_clearance", "hard", 1.0)

    def _near_links(self, within_m: float) -> list[tuple[str, FloatArray]]:
        """Links whose bounding sphere comes within ``within_m`` of a box, with world points."""
        q = np.asarray(self.robot.state.q)
        if self._cache is None or not np.array_equal(self._cache[0], q):
            # Once per state: the step's update and the merit after it read the same one.
            poses = [self.robot.get_T_world_frame(link) for link in self.points_m]
            centres = np.array([t[:3, :3] @ self._centres[i] + t[:3, 3]
                                for i, t in enumerate(poses)])
            gap = np.full(len(poses), np.inf)
            for box in self.boxes:
                # The largest per-axis excess is a lower bound of the distance to a box.
                excess = np.max(np.abs((centres - box.center_m) @ box.rotation)
                                - box.half_size_m, axis=1)
                gap = np.minimum(gap, excess - self._radii)
            self._cache = (q.copy(), poses, gap)
        _, poses, gap = self._cache
        return [(link, self.points_m[link] @ t[:3, :3].T + t[:3, 3])
                for link, t, g in zip(self.points_m, poses, gap, strict=True) if g < within_m]

    def violation(self) -> float:
        """Sum of the points' shortfalls below the clearance [m] (0 when satisfied)."""
        out = 0.0
        for _, world in self._near_links(self.clearance_m):
            for box in self.boxes:
                d = box_distance(world, box.center_m, box.rotation, box.half_size_m)
                out += float(np.sum(np.maximum(0.0, self.clearance_m - d)))
        return out

    def update(self) -> None:
        """Linearise the bounds at PlaCo's current state (kinematics updated)."""
        robot = self.robot
        a, b = np.zeros((self.rows, robot.model.nq)), np.ones(self.rows)
        near_pairs = []
        index = {link: i for i, link in enumerate(self.points_m)}
        for link, world in self._near_links(_ACTIVE_M):
            i = index[link]
            for k, box in enumerate(self.boxes):
                d, n = box_signed_distance(world, box.center_m, box.rotation, box.half_size_m)
                near = [j for j in np.argsort(d)[:_ROWS_PER_PAIR] if d[j] < _ACTIVE_M]
                if near:
                    row = (i * len(self.boxes) + k) * _ROWS_PER_PAIR
                    near_pairs.append((row, link, world[near], d[near], n[near]))
        if near_pairs:
            # The Jacobians only where a point is near a box (most steps have none).
            q_joints = np.asarray(robot.state.q)[7:]
            t_fixed = robot.get_T_world_frame(self.fixed_frame)
            j_fixed = robot.frame_jacobian(self.fixed_frame, "local_world_aligned")
            for row, link, p, d, n in near_pairs:
                t_link = robot.get_T_world_frame(link)
                j_link = robot.frame_jacobian(link, "local_world_aligned")
                # Point Jacobians J_lin - [r]x J_ang, relative to the fixed frame's motion.
                jp = (j_link[None, :3] - _skew(p - t_link[:3, 3]) @ j_link[3:]
                      - j_fixed[None, :3] + _skew(p - t_fixed[:3, 3]) @ j_fixed[3:])
                grad = np.einsum("ni,nij->nj", n, jp)[:, 6:]
                floor = np.minimum(self.clearance_m, d)
                # d + grad dq >= floor  <=>  -grad (q + dq) <= d - floor - grad q.
                a[row:row + len(d), 7:] = -grad
                b[row:row + len(d)] = d - floor - grad @ q_joints
        self.constraint.A = a
        self.constraint.b = b


__all__ = ["BODY_CLEARANCE_M", "CLEARANCE_LINKS", "BodyClearance", "ClearanceBox",
           "trunk_points"]
