"""The plan of one work cycle: every action's duration, posture and hand path, in order.

A :class:`CyclePlanner` walks the cycle's actions, one method per action kind, and returns a
:class:`CyclePlan`: the actions placed in time, the motion plans the controller tracks, the
parts in hand and the clips' pushes.

- Timing: each hand movement is timed by the 3D Fitts law (seed 001 eq. 21) over its path
  with the target's size; grasp, clip and release take fixed times (``dhm.sim.cycle_spec``).
- Hand paths: minimum-jerk (seed 001 §6) through via-points; the move from the pick to the clip
  approach point goes through a via-point lifted above the pick, so that the insert clears the
  table; the approach to the clip comes along the clip direction.
- Postures: each hand target's whole-body posture from the PlaCo posture solver, starting from
  the previous one, balanced for the coming push at the clip; the other working hand keeps its
  place (and its part) while this one acts. Unreachable targets and pushes no stance can
  balance raise ReachError before any simulation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from dhm.body import Skeleton
from dhm.body.segments import PALM_CENTRE_FRACTION
from dhm.control.clearance import ClearanceBox
from dhm.control.comfort import HandPose, comfortable_reach, rotated_about, sample_angles_rad
from dhm.control.controller import WholeBodyController
from dhm.control.posture import PostureSolution, reach_posture
from dhm.control.state import FrameState
from dhm.errors import InputError
from dhm.planning import movement_time, plan_hand_trajectory
from dhm.sim.cycle_detours import Detour, DetourContext, plan_detour
from dhm.sim.cycle_loads import Clip, ClipPush, HeldPart
from dhm.sim.cycle_paths import (
    clearing_path,
    fitts_angle_deg,
    hand_rotation,
    horizontal_direction,
    reach_vias,
)
from dhm.sim.cycle_spec import (
    ACTIONS,
    CLIP_S,
    GRASP_S,
    RELEASE_S,
    ActionSpec,
    CycleSpec,
    InsertSpec,
    palm_frame,
)
from dhm.sim.runner import MotionPlan, PoseTargets

FloatArray = npt.NDArray[np.float64]

#: Pitch of the fingers below the horizontal when they pick a part [deg] (an assumption: a
#: pinch from above with the finger tips on the part). The part is held at the finger tips, as
#: it is then pushed: a part held further back in the rigid model hand would put the finger
#: tips into the panel before the part reaches its clip.
PICK_FINGER_PITCH_DEG = 45.0
#: Orientations the task leaves free, searched for the most comfortable working arm
#: (dhm.control.comfort) [deg]: the roll of the hand about the clip's push direction (+-90 in
#: 15 deg steps), and for a pick from above, the roll about the fingers (+-60) and the heading
#: of the fingers (+-20 about the direction from the resting hand), the approach cone above the
#: part's top face.
CLIP_ROLL_DEG = (90.0, 15.0)
#: Turn of the fingers about the vertical away from a horizontal push, searched with the roll
#: (+-30 in 15 deg steps) [deg]: the part at the finger tips is pushed along the clip direction
#: whatever the fingers' heading. With the fingers held along the push, a right hand at a clip
#: on the body's midline (the instrument panel's clip_b) could keep its wrist neutral only by
#: side-bending the trunk onto its limit (lumbar -25 deg) and shifting the CoM to the edge of
#: the left foot (12.5 cm left, the 2 cm margin); under a 60 N push held 2 s the body then
#: tipped over that edge on the return (feedforward QP infeasible at 15.34 s, measured). Turned
#: 30 deg, the same wrist needs lumbar -14 deg and the CoM 3 cm left. A vertical push has no
#: such turn (about the vertical it is the roll).
CLIP_YAW_DEG = (30.0, 15.0)
PICK_ROLL_DEG = (60.0, 15.0)
PICK_HEADING_DEG = (20.0, 20.0)
#: Lift off the pick position and approach distance before the clip [m].
LIFT_M = 0.06
APPROACH_M = 0.05
#: Fitts target sizes [m] for positioning at the clip and for the return to the resting hand
#: zone (assumptions: the clip's capture tolerance, a relaxed hand zone).
POSITION_TARGET_M = 0.01
REST_TARGET_M = 0.03
#: Posture weight factor of the arm whose hand follows a planned path (move, position,
#: return; :attr:`dhm.sim.runner.MotionPlan.arm_posture_factor`): 1/10 leaves the arm mostly to
#: its hand task. Measured with one trial per body of family:female:4,male:4: the two-handed
#: cycle runs for 10 of 10 bodies (was 9: a 1.56 m, 79 kg woman fell at 9.5 s in a return) and
#: the p50 woman's pelvis pitch spans -11.2..9.9 deg (was -14.4..10); 1/100 tipped a 1.51 m
#: woman's overhead return (13.75 s). A reach keeps the full weight: relieved, the first reach
#: over the table's edge folded the arm further (shoulder extension 41 -> 54 deg) and kept the
#: wrist longer on its limit (1.9 -> 3.0 % of the instrument panel's cycle).
PATH_ARM_POSTURE_FACTOR = 0.1
#: The planner method of each action kind (``return`` is a Python keyword: ``go_back``).
METHODS: dict[str, str] = {"reach": "reach", "grasp": "grasp", "move": "move",
                           "position": "position", "clip": "clip", "release": "release",
                           "return": "go_back"}


@dataclass(frozen=True)
class Segment:
    """One action placed in time.

    Attributes:
        action: The action.
        start_s: Start time in the trial [s].
        duration_s: Duration [s].
        target_m: Hand position at its end [m].
        how: How the duration was found (for the report).
        via_m: The hand path's via-points [m] (between its start and ``target_m``).
    """

    action: ActionSpec
    start_s: float
    duration_s: float
    target_m: tuple[float, float, float]
    how: str
    via_m: tuple[tuple[float, float, float], ...] = ()


@dataclass(frozen=True)
class CyclePlan:
    """The planned cycle.

    Attributes:
        segments: The actions in time.
        motions: The motion plans from t = 0 (the first holds the stance over the reaction
            time), each started where the previous ended.
        held: The parts in hand.
        clips: The clips' pushes.
    """

    segments: tuple[Segment, ...]
    motions: tuple[MotionPlan, ...]
    held: tuple[HeldPart, ...]
    clips: tuple[ClipPush, ...]

    @property
    def duration_s(self) -> float:
        """Duration of the planned actions, the reaction time included [s]."""
        return self.motions[-1].start_s + self.motions[-1].duration_s


def with_arm_of(posture: PostureSolution, other: PostureSolution, side: str,
                model: pin.Model, arm_joints: frozenset[str]) -> PostureSolution:
    """``posture`` with the joints of one arm (``"r"`` or ``"l"``) taken from ``other``.

    Args:
        posture: The posture to change.
        other: The posture the arm's angles come from.
        side: ``"r"`` or ``"l"``.
        model: Pinocchio model of both postures.
        arm_joints: The names of that arm's joints (``JointSpec.group``).
    """
    q = np.array(posture.q, dtype=float)
    for name in list(model.names)[2:]:
        if name in arm_joints and name.startswith(f"{side}_"):
            i = model.joints[model.getJointId(name)].idx_q
            q[i] = other.q[i]
    return replace(posture, q=q)


class CyclePlanner:
    """Plans a cycle's actions in order, one method per action kind (:data:`ACTIONS`).

    Each method appends its segment and motion plans and moves the planner's state on: the
    current posture, the time, where each palm is, which palms rest and what they carry.

    Args:
        spec: The cycle.
        skeleton: The operator's body.
        urdf: Its URDF.
        controller: The controller (its model gives the frames; its config the hand order).
        stand: The standing posture the cycle starts and ends in.
        reaction_s: Reaction time before the first action [s].
    """

    def __init__(self, spec: CycleSpec, skeleton: Skeleton, urdf: Path,
                 controller: WholeBodyController, stand: PostureSolution,
                 reaction_s: float) -> None:
        self.spec, self.skeleton, self.urdf = spec, skeleton, urdf
        self.obstacles = tuple(ClearanceBox.from_rpy(b.center_m, b.size_m, b.rpy_deg)
                               for b in spec.boxes)
        self.controller, self.stand = controller, stand
        self._zero = np.zeros(controller.model.nv)
        self.frames = controller.config.hand_frames
        self._index = {frame: i for i, frame in enumerate(self.frames)}
        self.rest = {frame: np.asarray(stand.frame_positions_m[frame]) for frame in self.frames}
        self.posture = stand
        self.at = dict(self.rest)  # where each palm is
        self.resting = dict.fromkeys(self.frames, True)
        self.t = reaction_s
        self.segments: list[Segment] = []
        self.motions = [MotionPlan(PoseTargets.of(controller, stand.q),
                                   PoseTargets.of(controller, stand.q), None, 0.0,
                                   max(reaction_s, controller.config.control_dt_s))]
        self.held: list[HeldPart] = []
        self.clips: list[ClipPush] = []
        self.carried: dict[str, tuple[str, float]] = {}  # palm -> (insert, grasp time)
        self.grips: dict[str, FloatArray] = {}  # palm -> the held part's centre in palm frame
        self.rolls: dict[str, float] = {}  # palm -> its roll about the push of the coming clip
        self.yaws: dict[str, float] = {}  # palm -> the turn of its fingers about the vertical
        dims = skeleton.dimensions
        self.fingertip_m = dims.hand_full_m - PALM_CENTRE_FRACTION * dims.hand_m

    def plan(self) -> CyclePlan:
        """Plan every action of the cycle, in order (once: the planner keeps its state).

        Raises:
            InputError: An unknown action, or an action without a known insert.
            ReachError: A posture was not found.
        """
        for action in self.spec.actions:
            frame = palm_frame(self.spec.hand_of(action))
            insert = self.spec.inserts.get(action.insert) if action.insert else None
            if action.action not in ACTIONS:
                raise InputError(f"unknown action {action.action!r}; expected one of "
                                 f"{', '.join(ACTIONS)}")
            if action.action != "return" and insert is None:
                raise InputError(f"action {action.action} needs one of the inserts "
                                 f"{', '.join(sorted(self.spec.inserts))}, got "
                                 f"{action.insert!r}")
            self.resting[frame] = action.action == "return"
            if action.action == "return":
                self.go_back(frame, action)
            else:
                assert insert is not None
                getattr(self, METHODS[action.action])(frame, action, insert)
        held = [*self.held, *(HeldPart(grasped_s, self.t, name, frame)
                              for frame, (name, grasped_s) in self.carried.items())]
        return CyclePlan(tuple(self.segments), tuple(self.motions), tuple(held),
                         tuple(self.clips))

    # --- the action kinds -------------------------------------------------------------------

    def reach(self, frame: str, action: ActionSpec, insert: InsertSpec) -> None:
        """To the part, the last few centimetres straight down onto it."""
        hand = self.at[frame]
        chosen = self._pick_choice(frame, np.asarray(insert.pick_position_m))
        pick, rot = chosen.position_m, chosen.rotation
        # As a person places the hand: a diagonal descent ends with the heel of the hand low
        # over the table edge.
        above = pick + [0.0, 0.0, APPROACH_M]
        fingers = (-self._palm(self.posture, frame).rotation[:, 2], -rot[:, 2])
        vias = reach_vias(hand, above, self.spec.boxes, fingers, self.fingertip_m)
        self._go(frame, [hand, *vias, above, pick], insert.size_m, action,
                 f"3D Fitts law over the path, target {insert.size_m * 100:.1f} cm", rot)

    def grasp(self, frame: str, action: ActionSpec, insert: InsertSpec) -> None:
        """Take the part where the hand is: it is carried from here, at this grip."""
        self._hold(frame, GRASP_S, action, "fixed grasp time (assumption)")
        self.carried[frame] = (insert.name, self.t)
        palm = self.controller.state(self.posture.q, self._zero).frames[frame]
        self.grips[frame] = palm.rotation.T @ (np.asarray(insert.pick_position_m)
                                               - palm.position_m)

    def move(self, frame: str, action: ActionSpec, insert: InsertSpec) -> None:
        """Lift off the pick and carry the part to the approach point before its clip."""
        hand = self.at[frame]
        direction = _unit(insert.clip_direction)
        lift = hand + [0.0, 0.0, LIFT_M]
        self._choose_roll(frame, insert, direction)
        approach, rot = self._clip_palm(frame, np.asarray(insert.clip_position_m)
                                        - APPROACH_M * direction, direction)
        self._go(frame, [hand, lift, *clearing_path(lift, approach, self.spec.boxes), approach],
                 insert.size_m, action,
                 f"3D Fitts law over the path, lifted {LIFT_M * 100:.0f} cm off the pick", rot)

    def position(self, frame: str, action: ActionSpec, insert: InsertSpec) -> None:
        """Bring the part to its clip, balanced already for the coming push."""
        hand = self.at[frame]
        direction = _unit(insert.clip_direction)
        seat, rot = self._clip_palm(frame, np.asarray(insert.clip_position_m), direction)
        # An anticipatory postural adjustment: shifting the CoM within the short push itself
        # tips the body onto its heels (a QP failed mid-push in the low-bin cycle, measured).
        self._go(frame, [hand, seat], POSITION_TARGET_M, action,
                 f"3D Fitts law, target {POSITION_TARGET_M * 100:.0f} cm (clip tolerance)",
                 rot, force=-insert.clip_force_n * direction)

    def clip(self, frame: str, action: ActionSpec, insert: InsertSpec) -> None:
        """Push the part home against the clip, then hold it ``clip_hold_s``."""
        hand_before = self.at[frame].copy()
        direction = _unit(insert.clip_direction)
        depth = insert.clip_force_n / insert.clip_stiffness_n_per_m
        start = self.t
        target = hand_before + depth * direction
        # Posed for the full push: the centre of pressure under the clip's reaction stays
        # inside the feet, so the body leans into the push (a 40 N clip at 1.15 m moves it
        # 7 cm toward the heels, past them from an upright stance: infeasible QP, measured).
        new = self._solve(frame, target, self._clip_palm(frame, target, direction)[1],
                          -insert.clip_force_n * direction)
        f0, f1 = self._palm(self.posture, frame), self._palm(new, frame)
        traj = plan_hand_trajectory([f0.position_m, f1.position_m],
                                    [f0.rotation, f1.rotation], CLIP_S)
        self.motions.append(MotionPlan(PoseTargets.of(self.controller, self.posture.q),
                                       PoseTargets.of(self.controller, new.q), traj, self.t,
                                       CLIP_S, orientation_from_posture=True,
                                       hand_index=self._index[frame]))
        how = f"fixed push time (assumption), {insert.clip_force_n:g} N"
        if insert.clip_hold_s > 0.0:
            how += f", then held {insert.clip_hold_s:g} s"
        self.segments.append(Segment(action, self.t, CLIP_S + insert.clip_hold_s,
                                     tuple(target), how))
        self.posture, self.at[frame] = new, np.asarray(f1.position_m)
        self.t += CLIP_S
        if insert.clip_hold_s > 0.0:
            targets = PoseTargets.of(self.controller, self.posture.q)
            self.motions.append(MotionPlan(targets, targets, None, self.t, insert.clip_hold_s))
        # The clip pushes back once the palm passes where the positioning left it (the insert
        # is then at its clip).
        self.clips.append(ClipPush(start, self.t, self.t + insert.clip_hold_s,
                                   Clip(frame, hand_before, direction,
                                        insert.clip_stiffness_n_per_m, insert.clip_force_n)))
        self.t += insert.clip_hold_s

    def release(self, frame: str, action: ActionSpec, insert: InsertSpec) -> None:
        """Let go of the part: it stays seated where the hand left it."""
        if frame in self.carried:
            name, grasped_s = self.carried.pop(frame)
            self.held.append(HeldPart(grasped_s, self.t, name, frame))
        self._hold(frame, RELEASE_S, action, "fixed release time (assumption)")

    def go_back(self, frame: str, action: ActionSpec) -> None:
        """Back to the resting hand zone (the ``return`` action).

        Back to the standing posture itself when no other hand is at work: a posture solved
        from the last one would keep that arm's rotation and end near the straight, singular
        arm (measured). While the other hand works, the arm alone goes back: solved from the
        current posture with this arm as it stands (with the arm as it was, male p95 failed in
        trial 2 with that elbow straight and its wrist on its flexion limit).
        """
        hand, rest = self.at[frame], self.rest[frame]
        hanging = with_arm_of(self.posture, self.stand, frame[0], self.controller.model,
                              self.skeleton.arm_joint_names(frame[0]))
        end = self.stand if all(self.resting.values()) else reach_posture(
            self.urdf, self.skeleton, rest, hand=frame, start=hanging,
            target_rotation=self._palm(self.stand, frame).rotation,
            hold_hands=self._others(frame), obstacles=self.obstacles)
        fingers = (-self._palm(self.posture, frame).rotation[:, 2],
                   -self._palm(end, frame).rotation[:, 2])
        # The via posture is solved from the return's start and from it with the arm hanging.
        detour = self._detour(frame, hand, rest, fingers, start_posture=hanging)
        self._go(frame, [hand, *detour.vias_m, rest], REST_TARGET_M, action,
                 f"3D Fitts law over the path, rest zone {REST_TARGET_M * 100:.0f} cm", end=end,
                 via_postures=detour.postures)

    # --- shared steps -----------------------------------------------------------------------

    def _palm(self, posture: PostureSolution, frame: str) -> FrameState:
        """``frame``'s pose in ``posture`` (at rest)."""
        return self.controller.state(posture.q, self._zero).frames[frame]

    def _detour(self, frame: str, start: FloatArray, end: FloatArray,
                fingers: tuple[FloatArray, FloatArray],
                start_posture: PostureSolution | None = None) -> Detour:
        """A return's via-points, posed (``dhm.sim.cycle_detours``).

        While another hand holds its part only this arm moves in the via solve: posed with
        the whole body, the two-handed cycle's right return drove the holding arm onto its
        limits and the p50 woman's QP failed (9.79 s, measured).
        """
        holding = not all(self.resting[f] for f in self._others(frame))
        return plan_detour(DetourContext(self.urdf, self.skeleton, self.controller.model,
                                         frame, self.posture, self._others(frame),
                                         self.spec.boxes, self.fingertip_m, self.obstacles,
                                         start_posture, hold_body=holding), start, end, fingers)

    def _others(self, frame: str) -> tuple[str, ...]:
        """The other working palms (they keep their place while ``frame`` acts)."""
        return tuple(f for f in self.frames if f != frame)

    def _pick_palm(self, frame: str, part: FloatArray, heading: float = 0.0,
                   roll: float = 0.0) -> HandPose:
        # Fingers forward (from the resting hand toward the part, turned by ``heading`` about
        # the vertical) and pitched down, palm down and rolled by ``roll`` about the fingers,
        # the finger tips on the part.
        pitch = math.radians(PICK_FINGER_PITCH_DEG)
        ahead = rotated_about(np.eye(3), np.array([0.0, 0.0, 1.0]), heading) @ (
            horizontal_direction(part - self.rest[frame]))
        f = math.cos(pitch) * ahead + [0.0, 0.0, -math.sin(pitch)]
        return HandPose(part - self.fingertip_m * f,
                        rotated_about(hand_rotation(frame[0], f), f, roll))

    def _pick_choice(self, frame: str, part: FloatArray) -> HandPose:
        # The most comfortable pinch from the approach cone (its posture is solved again by
        # _go, from the same start, so it is the same posture).
        poses = [self._pick_palm(frame, part, h, r) for h in sample_angles_rad(*PICK_HEADING_DEG)
                 for r in sample_angles_rad(*PICK_ROLL_DEG)]
        return comfortable_reach(self.urdf, self.skeleton, self.controller.model, poses,
                                 hand=frame, start=self.posture,
                                 hold_hands=self._others(frame), obstacles=self.obstacles).pose

    def _clip_palm(self, frame: str, point: FloatArray, direction: FloatArray
                   ) -> tuple[FloatArray, FloatArray]:
        # Fingers along the push, rolled about it and turned about the vertical as chosen for
        # comfort, the palm placed so that the part it holds (where the grasp put it in the
        # hand) is at the point; without a grasp, the finger tips.
        rotation = rotated_about(
            rotated_about(hand_rotation(frame[0], direction), direction,
                          self.rolls.get(frame, 0.0)),
            np.array([0.0, 0.0, 1.0]), self.yaws.get(frame, 0.0))
        if frame not in self.grips:
            return point - self.fingertip_m * direction, rotation
        return point - rotation @ self.grips[frame], rotation

    def _choose_roll(self, frame: str, insert: InsertSpec, direction: FloatArray) -> None:
        """The most comfortable roll and turn of the hand at the seat under the clip force.

        The roll about the push (:data:`CLIP_ROLL_DEG`) and, for a push that is not vertical,
        the turn of the fingers about the vertical (:data:`CLIP_YAW_DEG`).
        """
        yaws = sample_angles_rad(*CLIP_YAW_DEG) if abs(direction[2]) < 0.9 else (0.0,)
        angles = [(y, r) for y in yaws for r in sample_angles_rad(*CLIP_ROLL_DEG)]
        poses = []
        for yaw, roll in angles:
            self.yaws[frame], self.rolls[frame] = yaw, roll
            poses.append(HandPose(*self._clip_palm(frame, np.asarray(insert.clip_position_m),
                                                   direction)))
        choice = comfortable_reach(self.urdf, self.skeleton, self.controller.model, poses,
                                   hand=frame, start=self.posture,
                                   hold_hands=self._others(frame),
                                   hand_force_n=-insert.clip_force_n * direction,
                                   obstacles=self.obstacles)
        self.yaws[frame], self.rolls[frame] = angles[choice.index]

    def _solve(self, frame: str, target: FloatArray, rotation: FloatArray | None = None,
               force: FloatArray | None = None) -> PostureSolution:
        # The other working hand keeps its place (and its part) while this one acts; an
        # oriented hand is posed with the comfort task of the orientation search.
        if rotation is None:
            return reach_posture(self.urdf, self.skeleton, target, hand=frame,
                                 start=self.posture, hand_force_n=force,
                                 hold_hands=self._others(frame), obstacles=self.obstacles)
        return comfortable_reach(self.urdf, self.skeleton, self.controller.model,
                                 [HandPose(target, rotation)], hand=frame, start=self.posture,
                                 hand_force_n=force, hold_hands=self._others(frame),
                                 obstacles=self.obstacles).solution

    def _go(self, frame: str, points: list[FloatArray], target_size: float,
            action: ActionSpec, how: str, rotation: FloatArray | None = None,
            end: PostureSolution | None = None, force: FloatArray | None = None,
            via_postures: tuple[PostureSolution, ...] = ()) -> None:
        """A Fitts-timed movement through ``points`` to a solved (or given) end posture.

        ``via_postures``: the body's postures at the first via-points (``dhm.sim.
        cycle_detours``); the movement's references pass through them.
        """
        target = points[-1]
        new = end if end is not None else self._solve(frame, target, rotation, force)
        path = float(sum(np.linalg.norm(b - a) for a, b in zip(points, points[1:],
                                                                strict=False)))
        duration = movement_time(max(path, 1e-3), target_size, target_size, target_size,
                                 fitts_angle_deg(target - points[0])) / self.spec.pace
        f0, f1 = self._palm(self.posture, frame), self._palm(new, frame)
        # Key poses: the end orientation is the posture solver's; via-points turn the hand in
        # proportion to the distance covered, so the rotation spreads over the whole movement.
        keys = [f0.position_m, *points[1:-1], f1.position_m]
        lengths = np.cumsum([0.0] + [float(np.linalg.norm(b - a))
                                     for a, b in zip(keys, keys[1:], strict=False)])
        turn = pin.log3(f0.rotation.T @ f1.rotation)
        rotations = [f0.rotation @ pin.exp3(turn * (d / lengths[-1])) for d in lengths]
        for k, posture in enumerate(via_postures):
            rotations[1 + k] = self._palm(posture, frame).rotation
        traj = plan_hand_trajectory(keys, rotations, duration)
        n = len(via_postures)
        self.motions.append(MotionPlan(PoseTargets.of(self.controller, self.posture.q),
                                       PoseTargets.of(self.controller, new.q), traj, self.t,
                                       duration, orientation_from_posture=True,
                                       hand_index=self._index[frame],
                                       arm_posture_factor=1.0 if action.action == "reach"
                                       else PATH_ARM_POSTURE_FACTOR,
                                       via=tuple(PoseTargets.of(self.controller, p.q)
                                                 for p in via_postures),
                                       via_s=tuple(float(t)
                                                   for t in traj.position.knots_s[1:1 + n])))
        self.segments.append(Segment(action, self.t, duration, tuple(target), how,
                                     tuple(tuple(float(x) for x in v) for v in points[1:-1])))
        self.posture, self.at[frame] = new, np.asarray(f1.position_m)
        self.t += duration

    def _hold(self, frame: str, duration: float, action: ActionSpec, how: str) -> None:
        """Stay still ``duration`` [s]."""
        targets = PoseTargets.of(self.controller, self.posture.q)
        self.motions.append(MotionPlan(targets, targets, None, self.t, duration))
        self.segments.append(Segment(action, self.t, duration, tuple(self.at[frame]), how))
        self.t += duration


def _unit(v: tuple[float, float, float]) -> FloatArray:
    return np.asarray(v) / np.linalg.norm(v)
