"""An upright trunk for the posture solver: forward within ISO 11226's zone, never backward.

ISO 11226 rates any backward trunk inclination "not recommended" (``ocra_iso11226.csv``);
a person reaching or pushing at a workstation leans forward when the reach needs it and
otherwise stands upright. :class:`TrunkUpright` is the hard inequality that keeps a PlaCo
posture there (used by :func:`dhm.control.posture.reach_posture`): upright or leaning forward,
at most 18 deg unless the reach needs more.
"""

from __future__ import annotations

import numpy as np
import placo

#: Frame whose inclination is the trunk's (ISO 11226: dhm reads the trunk line from it) and the
#: smallest forward inclination a reach may give it [rad]: upright, never backward. Bounding
#: the spine joints alone left the pelvis free to tilt back with the legs, and the thorax with
#: it (-2.7 and -4.9 deg in the overhead and two-hand references, measured); the bound is on
#: the thorax's own up axis, so a forward lean stays free. 1.5 deg above upright (still
#: upright for ISO 11226, whose acceptable zone is 0-20 deg) leaves the controller's tracking
#: error on the upright side of the zone edge: with 0.5 deg the simulated trunk dipped to
#: -1.0 deg as the arm rose to the raised panel (measured).
TRUNK_FRAME = "thorax"
TRUNK_MIN_INCLINATION_RAD = float(np.radians(1.5))
#: The largest forward inclination of the thorax a reach is solved within when its free
#: posture leans further [rad]: 18 deg, 2 deg inside ISO 11226's acceptable zone (0-20 deg) for
#: the controller's tracking, as the floor keeps 1.5 deg. Unbounded, the low bin's pick leant
#: the trunk 30.6 deg where 18 deg and the arm reach the same part (measured);
#: :func:`dhm.control.posture.reach_posture` keeps the free posture for a target that needs
#: the deeper lean.
TRUNK_MAX_INCLINATION_RAD = float(np.radians(18.0))


class TrunkUpright:
    """Hard inequality: the thorax up axis's forward (world x) part in [sin(floor), sin(ceiling)].

    PlaCo has no world-frame half-space on a frame axis, so this is PlaCo's joint-space
    half-space constraint ``A q <= b``, linearised again before every QP step: with ``u`` the
    thorax up axis in the world and ``w = J dq`` its angular velocity, ``du_x = w_y u_z - w_z
    u_y``. ``J`` is the thorax's angular Jacobian relative to ``fixed_frame`` (world axes), a
    frame the solver holds fixed (a sole): then it is the thorax's world rate, and its
    free-flyer columns cancel, which is what PlaCo's constraint (joint columns only) needs.

    Args:
        solver: The PlaCo solver to add the constraint to.
        robot: Its robot.
        fixed_frame: A frame held fixed by a hard task of the same solver.
        bound_rad: Smallest forward inclination of the thorax [rad].
        ceiling_rad: Largest forward inclination [rad]; None: unbounded.
    """

    def __init__(self, solver: placo.KinematicsSolver, robot: placo.RobotWrapper,
                 fixed_frame: str, bound_rad: float = TRUNK_MIN_INCLINATION_RAD,
                 ceiling_rad: float | None = None) -> None:
        self.robot = robot
        self.fixed_frame = fixed_frame
        self.floor = float(np.sin(bound_rad))
        self.ceiling = None if ceiling_rad is None else float(np.sin(ceiling_rad))
        rows, nq = 1 if self.ceiling is None else 2, robot.model.nq
        self.constraint = solver.add_joint_space_half_spaces_constraint(np.zeros((rows, nq)),
                                                                        np.zeros(rows))
        self.constraint.configure("trunk_upright", "hard", 1.0)

    def lean(self) -> float:
        """Forward component of the thorax up axis (sin of its forward inclination) [-]."""
        return float(self.robot.get_T_world_frame(TRUNK_FRAME)[0, 2])

    def violation(self) -> float:
        """How far the lean is below its floor or above its ceiling [-] (0 when satisfied)."""
        lean = self.lean()
        above = 0.0 if self.ceiling is None else max(0.0, lean - self.ceiling)
        return max(0.0, self.floor - lean) + above

    def update(self) -> None:
        """Linearise the bound at PlaCo's current state (kinematics updated)."""
        robot = self.robot
        u = robot.get_T_world_frame(TRUNK_FRAME)[:3, 2]
        jac = (robot.frame_jacobian(TRUNK_FRAME, "local_world_aligned")[3:]
               - robot.frame_jacobian(self.fixed_frame, "local_world_aligned")[3:])
        grad = u[2] * jac[1] - u[1] * jac[2]  # d(u_x)/d(dq), (nv,)
        q = np.asarray(robot.state.q)
        gq = float(grad[6:] @ q[7:])
        # u_x + grad dq >= floor  <=>  -grad (q + dq) <= u_x - floor - grad q; the ceiling:
        # grad (q + dq) <= ceiling - u_x + grad q.
        rows = [(-grad[6:], u[0] - self.floor - gq)]
        if self.ceiling is not None:
            rows.append((grad[6:], self.ceiling - u[0] + gq))
        a = np.zeros((len(rows), robot.model.nq))
        for i, (row, _) in enumerate(rows):
            a[i, 7:] = row
        self.constraint.A = a
        self.constraint.b = np.array([b for _, b in rows])


__all__ = ["TRUNK_FRAME", "TRUNK_MAX_INCLINATION_RAD", "TRUNK_MIN_INCLINATION_RAD", "TrunkUpright"]
