"""The via-point of a return over an obstacle, and the body's posture there.

A return from the panel to rest passes over the table's edge. Its hand path goes through a
via-point (minimum jerk, seed 001 §6); the body is posed at that via-point too, so that the
whole-body references pass through a posture that holds the hand there (``MotionPlan.via``).
Interpolated between the end postures alone, the reference arm was far from the hand path at
the detour: in the overhead cycle's last return the hand lagged 9 cm and the wrist sat on its
range limits (docs/validation/postures.md).

Which via-point: of the lowest passing via-point at each fraction of the way
(:func:`dhm.sim.cycle_paths.via_candidates`), the one whose posture is the least
uncomfortable (:func:`dhm.control.comfort.comfortable_reach`: the arm's joint discomfort and
the trunk's lean), solved from the posture the movement starts in and from the same posture
with the arm as it hangs at rest (``alternative_start``). The palm's orientation at the
via-point is left free, so the comfort task sets it (a person lifting a hand over an edge keeps
the wrist straight); a posture with an arm joint near its limit (discomfort over
:data:`MAX_VIA_COST`) is not posed, and the posture's finger direction is checked against the
obstacle, a via-point the posed hand would strike being dropped.

While another hand holds its part, only the working arm (and the legs, for balance) moves in
the via solve (``hold_body``): the references interpolate the joints between the postures, so
a trunk or holding arm posed differently at the via-point would carry the held hand away from
its place. In the two-handed cycle the right return then follows its path with the wrist off
its limits (it was on the ulnar limit 0.51 s unposed).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from dhm.body import Skeleton
from dhm.control.clearance import ClearanceBox
from dhm.control.comfort import HandPose, comfortable_reach
from dhm.control.posture import PostureSolution
from dhm.control.posture_solver import joint_group
from dhm.errors import ReachError
from dhm.sim.cycle_paths import clearing_path, path_clears, reach_vias, via_candidates
from dhm.sim.cycle_spec import BoxSpec

FloatArray = npt.NDArray[np.float64]


#: Largest discomfort of a posed via-point [-]. A joint on its limit costs 1e6 (the penalty's
#: G), one 5 % of its range from it 2e5, 10 % 1.8e3: solved from its posture at the roof panel,
#: the 1.51 m woman's via-point put her shoulder at 180 deg flexion (the hand brought down to
#: her chest from above) and her QP failed in that return; the p50 woman's posed via-point
#: costs 1.8e3.
MAX_VIA_COST = 1e4
#: Half-width of the range a held joint keeps about its start angle in a via solve [rad].
HELD_JOINT_HALF_WIDTH_RAD = 1e-4


@dataclass(frozen=True)
class Detour:
    """A movement's via-points over an obstacle and the body's postures at them.

    Attributes:
        vias_m: The via-points [m], in order (empty: the straight path passes).
        postures: The body's posture at each via-point; empty when they are not posed (none
            was reached: the movement then interpolates between its end postures alone).
    """

    vias_m: tuple[FloatArray, ...]
    postures: tuple[PostureSolution, ...]


@dataclass(frozen=True)
class DetourContext:
    """What posing a via-point needs: the body, the hand and where the movement starts.

    Attributes:
        urdf: The body's URDF.
        skeleton: Its skeleton.
        model: Its Pinocchio model.
        hand: ``"r_palm"`` or ``"l_palm"``.
        start: The posture the movement starts from.
        hold_hands: The other working palms, held in place.
        boxes: The workstation boxes.
        fingertip_m: Palm centre to finger tip [m].
        obstacles: The boxes the trunk keeps clear of (``reach_posture``).
        alternative_start: A second posture to solve each via posture from (the return's
            start with the arm hanging); the less uncomfortable answer counts.
        hold_body: Only the working arm and the legs move in the via solve (another hand
            holds its part): the trunk, the head and the other arms keep their start angles.
    """

    urdf: Path
    skeleton: Skeleton
    model: pin.Model
    hand: str
    start: PostureSolution
    hold_hands: tuple[str, ...]
    boxes: tuple[BoxSpec, ...]
    fingertip_m: float
    obstacles: tuple[ClearanceBox, ...] = ()
    alternative_start: PostureSolution | None = None
    hold_body: bool = False

    def fingers(self, posture: PostureSolution) -> FloatArray:
        """The finger direction (the palm frame's -z) in ``posture``."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, posture.q)
        return -data.oMf[self.model.getFrameId(self.hand)].rotation[:, 2]

    def comfortable(self, via: FloatArray, start: PostureSolution | None = None
                    ) -> tuple[float, PostureSolution]:
        """The posture with the palm at ``via`` (orientation free) and its discomfort.

        Raises:
            ReachError: It is not reached.
        """
        begin = start or self.start
        choice = comfortable_reach(self.urdf, self.skeleton, self.model,
                                   [HandPose(np.asarray(via, dtype=float), None)],
                                   hand=self.hand, start=begin,
                                   hold_hands=self.hold_hands, obstacles=self.obstacles,
                                   joint_limits=self.held_joints(begin) or None)
        return choice.costs[0], choice.solution

    def held_joints(self, start: PostureSolution) -> dict[str, tuple[float, float]]:
        """With ``hold_body``, the joints kept at their ``start`` angles [rad]; else none."""
        if not self.hold_body:
            return {}
        other_arms = set().union(*(self.skeleton.arm_joint_names(h[0]) for h in self.hold_hands))
        held = {}
        for name in self.model.names[2:]:
            if name in other_arms or joint_group(name) in ("spine_flexion", "spine_twist", "neck"):
                angle = float(start.q[self.model.joints[self.model.getJointId(name)].idx_q])
                held[name] = (angle - HELD_JOINT_HALF_WIDTH_RAD,
                              angle + HELD_JOINT_HALF_WIDTH_RAD)
        return held


def plan_detour(ctx: DetourContext, start_m: FloatArray, end_m: FloatArray,
                fingers: tuple[FloatArray, FloatArray]) -> Detour:
    """The via-point (or points) that take the hand from ``start_m`` to ``end_m`` over the boxes.

    Args:
        ctx: The body, hand and start posture.
        start_m: Where the palm starts [m].
        end_m: Where the detour leads [m] (a reach's point above the part, the resting hand).
        fingers: The finger directions at the start and the end.
    """
    start, end = np.asarray(start_m, dtype=float), np.asarray(end_m, dtype=float)
    candidates = via_candidates(start, end, ctx.boxes, fingers, ctx.fingertip_m)
    if candidates is None:
        return _posed_in_turn(ctx, clearing_path(start, end, ctx.boxes))
    if not candidates:
        return Detour((), ())
    solved: list[tuple[float, int, PostureSolution]] = []
    for i, via in enumerate(candidates):
        for begin in (ctx.start, ctx.alternative_start):
            if begin is None:
                continue
            try:
                cost, posture = ctx.comfortable(via, begin)
            except ReachError:
                continue
            if cost < MAX_VIA_COST:
                solved.append((cost, i, posture))
    for _, i, posture in sorted(solved, key=lambda x: (x[0], x[1])):
        if path_clears([start, candidates[i], end],
                       [fingers[0], ctx.fingers(posture), fingers[1]], ctx.fingertip_m,
                       ctx.boxes):
            return Detour((candidates[i],), (posture,))
    # No posed via-point clears the boxes: the shortest detour, not posed.
    return Detour(tuple(reach_vias(start, end, ctx.boxes, fingers, ctx.fingertip_m)), ())


def _posed_in_turn(ctx: DetourContext, vias: list[FloatArray]) -> Detour:
    """:func:`clearing_path`'s via-points, each posed from the one before (all or none)."""
    postures: list[PostureSolution] = []
    for via in vias:
        try:
            cost, posture = ctx.comfortable(via, postures[-1] if postures else None)
        except ReachError:
            return Detour(tuple(vias), ())
        if cost >= MAX_VIA_COST:
            return Detour(tuple(vias), ())
        postures.append(posture)
    return Detour(tuple(vias), tuple(postures))
