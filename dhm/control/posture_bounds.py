"""The reach solver's linearised hard bounds, as one object: the trunk's lean and clearance."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import numpy.typing as npt
import placo

from dhm.control.clearance import BodyClearance, ClearanceBox
from dhm.control.upright import TrunkUpright

FloatArray = npt.NDArray[np.float64]


class ReachBounds:
    """The thorax's lean (:class:`TrunkUpright`) and, with boxes, the trunk's clearance.

    Both are linearised again before every QP step (:meth:`update`); :meth:`violation` is
    their drift for the step merit.

    Args:
        solver: The PlaCo solver to add the constraints to.
        robot: Its robot.
        fixed_frame: A frame held fixed by a hard task of the same solver (a sole).
        ceiling_rad: Largest forward lean of the thorax [rad]; None: unbounded.
        obstacles: Boxes the trunk keeps clear of (none: no clearance constraint).
        points_m: The trunk's points by link (:func:`dhm.control.clearance.trunk_points`).
    """

    def __init__(self, solver: placo.KinematicsSolver, robot: placo.RobotWrapper,
                 fixed_frame: str, ceiling_rad: float | None,
                 obstacles: Sequence[ClearanceBox] = (),
                 points_m: Mapping[str, FloatArray] | None = None) -> None:
        self.trunk = TrunkUpright(solver, robot, fixed_frame, ceiling_rad=ceiling_rad)
        self.clearance = (BodyClearance(solver, robot, fixed_frame, points_m or {}, obstacles)
                          if obstacles else None)

    def update(self) -> None:
        """Linearise every bound at PlaCo's current state (kinematics updated)."""
        self.trunk.update()
        if self.clearance is not None:
            self.clearance.update()

    def violation(self) -> float:
        """The bounds' violations, squared and summed [-]."""
        out = self.trunk.violation() ** 2
        if self.clearance is not None:
            out += self.clearance.violation() ** 2
        return out


__all__ = ["ReachBounds"]
