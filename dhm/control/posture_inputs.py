"""The checked inputs of :func:`dhm.control.posture.reach_posture`: hand names, target, rotation."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from dhm.control.clearance import ClearanceBox
from dhm.errors import InputError

FloatArray = npt.NDArray[np.float64]
#: Hand frames a reach target may be given for.
HAND_FRAMES: tuple[str, str] = ("r_palm", "l_palm")


def reach_inputs(hand: str, hold_hands: Sequence[str], target_position_m: Sequence[float],
                 tolerance_m: float, com_margin_m: float, target_rotation: FloatArray | None
                 ) -> tuple[FloatArray, FloatArray | None]:
    """The checked target position and rotation of :func:`reach_posture`."""
    if hand not in HAND_FRAMES:
        raise InputError(f"hand must be one of {HAND_FRAMES}, not {hand!r}")
    for other in hold_hands:
        if other not in HAND_FRAMES or other == hand:
            raise InputError(f"hold_hands must be palms other than {hand!r}, got {other!r}")
    target = np.asarray(target_position_m, dtype=float)
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        raise InputError(f"target_position_m must be 3 finite numbers, got {target_position_m!r}")
    if not tolerance_m > 0.0 or not com_margin_m >= 0.0:
        raise InputError(f"need tolerance_m > 0 and com_margin_m >= 0, got {tolerance_m}, "
                         f"{com_margin_m}")
    if target_rotation is not None:
        target_rotation = np.asarray(target_rotation, dtype=float)
        if (target_rotation.shape != (3, 3)
                or not np.allclose(target_rotation.T @ target_rotation, np.eye(3), atol=1e-9)
                or np.linalg.det(target_rotation) < 0.0):
            raise InputError("target_rotation must be a 3x3 rotation matrix")
    return target, target_rotation


@dataclass(frozen=True)
class ReachGoal:
    """The checked inputs of one :func:`dhm.control.posture.reach_posture`."""

    hand: str
    target: FloatArray
    rotation: FloatArray | None
    tolerance_m: float
    com_margin_m: float
    hand_force_n: Sequence[float] | None
    hold_hands: tuple[str, ...]
    joint_targets: Mapping[str, tuple[float, float]]
    joint_limits: Mapping[str, tuple[float, float]]
    obstacles: tuple[ClearanceBox, ...] = ()

    def without_obstacles(self) -> ReachGoal:
        """The same goal with no box to keep clear of."""
        return replace(self, obstacles=())
