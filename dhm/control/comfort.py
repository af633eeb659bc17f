"""Joint discomfort of a working arm, and the hand orientation a person would choose with it.

Where a task fixes only part of the hand's orientation (a clip fixes the push direction, not the
roll of the hand about it; a part on a table can be pinched from any direction within a cone
above it), people turn the hand so that the wrist and forearm stay near their neutral angles.
This module scores that with a joint-discomfort function and picks, among sampled orientations
the task admits, the posture (solved by :func:`dhm.control.posture.reach_posture`) that scores
lowest.

Discomfort (the joint-discomfort function of Marler, Yang, Arora and Abdel-Malek 2005, Santos
DHM, as given in Abdel-Malek and Arora, *Human Motion Simulation: Predictive Dynamics*, 2013,
eq. 3.13-3.16, read at what-when-how.com "Human Motion Simulation: Predictive Dynamics" p. 54;
its parameters are studied by Gragg et al. 2012, Int. J. Human Factors Modelling and Simulation
3:253), per arm dof ``i`` with range ``[l_i, u_i]`` and neutral angle ``n_i``::

    d_i = ((q_i - n_i) / (u_i - l_i))**2 + G (P(r_u) + P(r_l)),
    r_u = (u_i - q_i) / (u_i - l_i),  r_l = (q_i - l_i) / (u_i - l_i),
    P(r) = ((1 + cos(5 r)) / 2)**100   for 0 <= r <= 1 (1 at the limit),

summed over the arm's seven dofs with equal weights (the source weights its arm joints
equally too). The quadratic term is the distance from neutral normalised by the joint's range;
the penalty ``P`` is negligible until the angle is within about 10 % of the range from a limit
(``P(0.1) = 1.8e-3``) and then rises steeply to 1 at the limit; ``G = 1e6`` as in the source.
The neutral posture is relaxed standing (arms hanging, forearm mid-prone, wrist straight),
the source's neutral, with the relaxed standing elbow flexion of dhm's standing posture.

Sampled search rather than a comfort term inside the posture QP: the discomfort is not convex
(the penalty is flat, then a wall), and a 15 deg grid over the free roll (and cone) costs a few
posture solves of 10-40 ms each. The search is deterministic: candidates are solved in the
given order and ties keep the earlier one.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from dhm.body.skeleton import Skeleton
from dhm.control.clearance import ClearanceBox
from dhm.control.posture import (
    RELAXED_ELBOW_FLEXION_RAD,
    PostureSolution,
    reach_posture,
)
from dhm.errors import InputError, ReachError

FloatArray = npt.NDArray[np.float64]

#: The arm dofs the discomfort sums over (side-free names, docs/body.md).
ARM_DOFS: tuple[str, ...] = ("shoulder_flexion", "shoulder_abduction", "shoulder_rotation",
                             "elbow_flexion", "forearm_pronation", "wrist_flexion",
                             "wrist_deviation")
#: Neutral angle of each arm dof [rad]: relaxed standing (module docstring).
NEUTRAL_RAD: dict[str, float] = dict.fromkeys(ARM_DOFS, 0.0) | {
    "elbow_flexion": RELAXED_ELBOW_FLEXION_RAD}
#: Weight of the joint-limit penalty (Marler et al. 2005: G = 1e6).
LIMIT_PENALTY_WEIGHT = 1e6
#: Exponent and frequency of the penalty P(r) = ((1 + cos(5 r)) / 2)**100 (Marler et al. 2005).
_PENALTY_POWER = 100
_PENALTY_FREQUENCY = 5.0
#: Scale of the comfort task inside each posture solve [-]: the working forearm and wrist are
#: pulled toward neutral with, per dof, this times the Hessian of the quadratic discomfort
#: term (2 / range^2, per rad^2). 1e-4 puts it between the arm's pull toward the start
#: posture (1e-5) and the trunk's (1e-4 for flexion) for the wrist's flexion (150 deg range:
#: 2.9e-5), a little above for its deviation (50 deg: 2.6e-4), so it settles the arm's
#: redundancy (the elbow's swivel about the shoulder-wrist line) without buying a neutral
#: wrist with a trunk lean (at 1e-3 the low-bin pick leaned the trunk 46 deg instead of 24,
#: measured). The shoulder and elbow are left out of this pull (they still count in the
#: choice): pulled toward the hanging arm, the elbow straightened and the trunk leaned to make
#: up for it (measured: elbow 21-36 deg at elbow-height clips).
COMFORT_TASK_WEIGHT = 3e-4
#: The dofs the comfort task pulls toward neutral.
COMFORT_TASK_DOFS: tuple[str, ...] = ("forearm_pronation", "wrist_flexion", "wrist_deviation")
#: Part of each working-arm dof's range, at either end, kept out of the candidates' solves
#: [-]: where the Marler penalty starts to rise (P(0.1) = 1.8e-3). Without it the swivel that
#: keeps the wrist neutral put the shoulder on its adduction or rotation limit (measured).
#: Where no candidate is reached so, the search is repeated with the full ranges.
COMFORT_RANGE_MARGIN = 0.1
#: The dofs so narrowed: those the orientation choice swings (the shoulder's abduction and
#: rotation, the forearm, the wrist). The shoulder's flexion and the elbow keep their full
#: range, which a far reach (a low bin) needs: without it the trunk leans further instead.
COMFORT_LIMITED_DOFS: tuple[str, ...] = ("shoulder_abduction", "shoulder_rotation",
                                         "forearm_pronation", "wrist_flexion", "wrist_deviation")
#: Trunk term of the choice: ``TRUNK_WEIGHT * (inclination / TRUNK_RANGE_RAD)**2`` with the
#: thorax's inclination from the vertical, forward or sideways (the angle of its up axis from
#: the vertical: a side-bend costs as a forward lean; counting the forward lean only, the
#: clip search chose a trunk side-bent onto its limit, measured). The source's discomfort
#: weighs the spine joints above the arm's; weight 10 over a 90 deg range is dhm's
#: assumption, so that an arm choice that costs a 20 deg lean (0.5) must save more than
#: half a range-normalised arm joint's worth.
TRUNK_WEIGHT = 10.0
TRUNK_RANGE_RAD = float(np.radians(90.0))
#: Largest angle [rad] between a candidate's target orientation and the solved palm for the
#: candidate to count as reached (the posture's orientation task is soft): 10 deg.
ORIENTATION_TOLERANCE_RAD = float(np.radians(10.0))


def limit_penalty(r: npt.ArrayLike) -> FloatArray:
    """P(r) of Marler et al. 2005: 1 at a joint limit (r = 0), negligible beyond r = 0.1.

    Args:
        r: Distance from the limit as a fraction of the joint's range [-]; clipped to [0, 1].
    """
    x = np.clip(np.asarray(r, dtype=float), 0.0, 1.0)
    return ((1.0 + np.cos(_PENALTY_FREQUENCY * x)) / 2.0) ** _PENALTY_POWER


def joint_discomfort(q_rad: npt.ArrayLike, lower_rad: npt.ArrayLike, upper_rad: npt.ArrayLike,
                     neutral_rad: npt.ArrayLike) -> FloatArray:
    """Per-joint discomfort ``d_i`` (module docstring) [-].

    Args:
        q_rad: Joint angles [rad].
        lower_rad: Lower limits [rad].
        upper_rad: Upper limits [rad] (each above its lower limit).
        neutral_rad: Neutral angles [rad].

    Raises:
        InputError: A range that is empty or not finite.
    """
    q, lo, hi, n = (np.asarray(a, dtype=float) for a in (q_rad, lower_rad, upper_rad,
                                                         neutral_rad))
    span = hi - lo
    if not np.all(np.isfinite(span)) or np.any(span <= 0.0):
        raise InputError("joint ranges must be finite with upper > lower")
    quad = ((q - n) / span) ** 2
    return quad + LIMIT_PENALTY_WEIGHT * (limit_penalty((hi - q) / span)
                                          + limit_penalty((q - lo) / span))


@dataclass(frozen=True)
class ArmComfort:
    """Discomfort of one arm in one posture.

    Attributes:
        total: Sum over :data:`ARM_DOFS` [-].
        per_dof: Each dof's discomfort [-].
        angles_rad: Each dof's angle [rad].
    """

    total: float
    per_dof: dict[str, float]
    angles_rad: dict[str, float]


def arm_comfort(model: pin.Model, q: FloatArray, side: str) -> ArmComfort:
    """Discomfort of the ``"r"`` or ``"l"`` arm at configuration ``q`` (46,) of ``model``.

    Ranges are the model's joint limits (``joint_rom.csv``, docs/body.md).

    Raises:
        InputError: An unknown side.
    """
    if side not in ("r", "l"):
        raise InputError(f"side must be 'r' or 'l', got {side!r}")
    idx = [model.joints[model.getJointId(f"{side}_{d}")].idx_q for d in ARM_DOFS]
    qa = np.asarray(q, dtype=float)[idx]
    per = joint_discomfort(qa, model.lowerPositionLimit[idx], model.upperPositionLimit[idx],
                           [NEUTRAL_RAD[d] for d in ARM_DOFS])
    return ArmComfort(float(per.sum()), dict(zip(ARM_DOFS, map(float, per), strict=True)),
                      dict(zip(ARM_DOFS, map(float, qa), strict=True)))


def neutral_targets(model: pin.Model, side: str,
                    weight: float = COMFORT_TASK_WEIGHT) -> dict[str, tuple[float, float]]:
    """Soft joint targets toward the neutral forearm and wrist, for ``reach_posture``.

    Each of :data:`COMFORT_TASK_DOFS` of the ``"r"`` or ``"l"`` arm: (neutral angle [rad],
    ``weight`` times the quadratic discomfort term's Hessian 2 / range^2 [1/rad^2]).
    """
    if side not in ("r", "l"):
        raise InputError(f"side must be 'r' or 'l', got {side!r}")
    out = {}
    for d in COMFORT_TASK_DOFS:
        i = model.joints[model.getJointId(f"{side}_{d}")].idx_q
        span = float(model.upperPositionLimit[i] - model.lowerPositionLimit[i])
        out[f"{side}_{d}"] = (NEUTRAL_RAD[d], weight * 2.0 / span ** 2)
    return out


def comfort_limits(model: pin.Model, side: str,
                   margin: float = COMFORT_RANGE_MARGIN) -> dict[str, tuple[float, float]]:
    """The ranges of :data:`COMFORT_LIMITED_DOFS` without ``margin`` at either end [rad]."""
    if side not in ("r", "l"):
        raise InputError(f"side must be 'r' or 'l', got {side!r}")
    out = {}
    for d in COMFORT_LIMITED_DOFS:
        i = model.joints[model.getJointId(f"{side}_{d}")].idx_q
        lo, hi = float(model.lowerPositionLimit[i]), float(model.upperPositionLimit[i])
        out[f"{side}_{d}"] = (lo + margin * (hi - lo), hi - margin * (hi - lo))
    return out


def rotated_about(rotation: FloatArray, axis: FloatArray, angle_rad: float) -> FloatArray:
    """``rotation`` turned by ``angle_rad`` about the world ``axis`` (right-hand rule)."""
    a = np.asarray(axis, dtype=float)
    return pin.exp3(angle_rad * a / np.linalg.norm(a)) @ np.asarray(rotation, dtype=float)


def sample_angles_rad(half_range_deg: float, step_deg: float) -> tuple[float, ...]:
    """0 first, then +-step, +-2 step, ... up to +-half_range [rad] (the search order)."""
    if step_deg <= 0.0 or half_range_deg < 0.0:
        raise InputError(f"need step_deg > 0 and half_range_deg >= 0, got {step_deg}, "
                         f"{half_range_deg}")
    n = int(np.floor(half_range_deg / step_deg + 1e-9))
    out = [0.0]
    for k in range(1, n + 1):
        out += [float(np.radians(k * step_deg)), float(np.radians(-k * step_deg))]
    return tuple(out)


@dataclass(frozen=True)
class HandPose:
    """A candidate palm target: position [m] and orientation (3, 3) in the world.

    ``rotation`` None leaves the palm's orientation free (the comfort task then sets it).
    """

    position_m: FloatArray
    rotation: FloatArray | None


@dataclass(frozen=True)
class ComfortChoice:
    """The chosen candidate of :func:`comfortable_reach`.

    Attributes:
        solution: Its posture.
        pose: Its palm target.
        index: Its index among the candidates.
        comfort: The working arm's discomfort there.
        costs: Every candidate's cost, the arm's discomfort plus the trunk term (inf where
            not reached).
    """

    solution: PostureSolution
    pose: HandPose
    index: int
    comfort: ArmComfort
    costs: tuple[float, ...]


def _candidate_cost(model: pin.Model, data: pin.Data, sol: PostureSolution, pose: HandPose,
                    hand: str, hold_hands: Sequence[str]) -> tuple[float, ArmComfort | None]:
    """A solved candidate's cost (inf, None when the palm misses the orientation)."""
    pin.framesForwardKinematics(model, data, sol.q)
    if pose.rotation is not None:
        turn = pin.log3(data.oMf[model.getFrameId(hand)].rotation.T @ pose.rotation)
        if float(np.linalg.norm(turn)) > ORIENTATION_TOLERANCE_RAD:
            return float("inf"), None
    comfort = arm_comfort(model, sol.q, hand[0])
    up = data.oMf[model.getFrameId("thorax")].rotation[:, 2]
    lean = float(np.arccos(np.clip(up[2], -1.0, 1.0)))
    return (comfort.total + sum(arm_comfort(model, sol.q, h[0]).total for h in hold_hands)
            + TRUNK_WEIGHT * (lean / TRUNK_RANGE_RAD) ** 2), comfort


def _comfort_tasks(model: pin.Model, sides: Sequence[str], comfort_weight: float
                   ) -> tuple[dict[str, tuple[float, float]], dict[str, tuple[float, float]]]:
    """The comfort joint targets and narrowed ranges of the arms on ``sides``.

    The arms of the held hands too: a palm held in place while the other hand works keeps
    its pose, not its joint angles, and its wrist drifted onto its limits as the trunk moved
    (two-handed cycle, measured).
    """
    targets: dict[str, tuple[float, float]] = {}
    narrowed: dict[str, tuple[float, float]] = {}
    for side in sides:
        if comfort_weight > 0.0:
            targets |= neutral_targets(model, side, comfort_weight)
        narrowed |= comfort_limits(model, side)
    return targets, narrowed


def comfortable_reach(urdf_path: Path, skeleton: Skeleton, model: pin.Model,
                      candidates: Sequence[HandPose], *, hand: str,
                      start: PostureSolution, hand_force_n: Sequence[float] | None = None,
                      hold_hands: Sequence[str] = (), tolerance_m: float = 0.01,
                      comfort_weight: float = COMFORT_TASK_WEIGHT,
                      obstacles: Sequence[ClearanceBox] = (),
                      joint_limits: Mapping[str, tuple[float, float]] | None = None
                      ) -> ComfortChoice:
    """The candidate palm pose whose posture gives the least discomfort.

    The cost of a candidate: the discomfort (:func:`arm_comfort`) of the working arm and of
    the held hands' arms, plus the trunk term (:data:`TRUNK_WEIGHT`). The held arms get the
    same comfort task and narrowed ranges as the working arm.

    Each candidate is solved with :func:`reach_posture` (its position and orientation as the
    targets, the other arguments passed on); a candidate counts when the palm ends within
    ``tolerance_m`` of its position and :data:`ORIENTATION_TOLERANCE_RAD` of its orientation.

    Args:
        urdf_path: The body's URDF.
        skeleton: The skeleton the URDF was written from.
        model: Pinocchio model of the URDF (for the arm's joint limits and the palm).
        candidates: Palm poses the task admits, the nominal one first.
        hand: ``"r_palm"`` or ``"l_palm"``.
        start: Posture to start each solve from.
        hand_force_n: Force on the body at the palm [N], see :func:`reach_posture`.
        hold_hands: Other palms to hold, see :func:`reach_posture`.
        tolerance_m: Largest accepted palm position error [m].
        comfort_weight: Scale of the comfort task in each solve (0: none).
        obstacles: Boxes the trunk keeps clear of, see :func:`reach_posture`.
        joint_limits: Narrower limits of other joints in every solve, name -> (lower, upper)
            [rad], e.g. a trunk held at its angles (see :func:`reach_posture`).

    Returns:
        The least-discomfort candidate (the earliest on a tie).

    Raises:
        InputError: No candidates.
        ReachError: No candidate is reached (the nominal candidate's error).
    """
    if not candidates:
        raise InputError("comfortable_reach needs at least one candidate pose")
    data = model.createData()
    targets, narrowed = _comfort_tasks(model, (hand[0], *(h[0] for h in hold_hands)),
                                       comfort_weight)
    first_error: ReachError | None = None
    extra = dict(joint_limits or {})
    for limits in (narrowed | extra, extra or None):
        best: tuple[float, int, PostureSolution, ArmComfort] | None = None
        costs: list[float] = []
        for i, pose in enumerate(candidates):
            try:
                sol = reach_posture(urdf_path, skeleton, pose.position_m, hand=hand,
                                    start=start, target_rotation=pose.rotation,
                                    tolerance_m=tolerance_m, hand_force_n=hand_force_n,
                                    hold_hands=hold_hands, joint_targets=targets or None,
                                    joint_limits=limits, obstacles=obstacles)
            except ReachError as exc:
                first_error = first_error or exc
                costs.append(float("inf"))
                continue
            cost, comfort = _candidate_cost(model, data, sol, pose, hand, hold_hands)
            costs.append(cost)
            if comfort is not None and (best is None or cost < best[0]):
                best = (cost, i, sol, comfort)
        if best is not None:
            break
    if best is None:
        if first_error is not None:
            raise first_error
        raise ReachError(f"{hand}: no candidate orientation within "
                         f"{np.degrees(ORIENTATION_TOLERANCE_RAD):.0f} deg is reachable")
    _, i, sol, comfort = best
    return ComfortChoice(sol, candidates[i], i, comfort, tuple(costs))


__all__ = ["ARM_DOFS", "NEUTRAL_RAD", "ArmComfort", "ComfortChoice", "HandPose",
           "arm_comfort", "comfort_limits", "comfortable_reach", "joint_discomfort",
           "limit_penalty", "neutral_targets", "rotated_about", "sample_angles_rad"]
