"""The simulated trunk kept from inclining backward: a bound in the feedforward QP.

The posture solver never inclines the reference thorax back (:mod:`dhm.control.upright`), but
the controller trades task errors against each other: while a hand came back over the table's
edge close to the chest, the QP extended the lumbar spine and hips to help it, and the thorax
inclined back to -3.8 deg (overhead cycle, measured), which ISO 11226 rates "not
recommended". :func:`trunk_floor_row` is the same kind of bound as the joint limits'
(:func:`dhm.control.feedforward.joint_limit_accelerations`), on the thorax's up axis: its
forward component ``u_x`` (the sine of the forward inclination) must not reach below a floor
within a short horizon, at a braking acceleration that is capped so the bound can always be met.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from dhm.body.base_frame import cross
from dhm.control.state import RobotState

FloatArray = npt.NDArray[np.float64]

#: Smallest forward inclination of the simulated thorax [rad]: upright (ISO 11226's
#: acceptable zone starts there; the references keep 1.5 deg).
TRUNK_FLOOR_RAD = 0.0
#: Horizon of the bound [s] (as the joint limits').
TRUNK_FLOOR_HORIZON_S = 0.05
#: Largest recovery acceleration of ``u_x`` the bound may demand [1/s^2]: as a joint limit's
#: 20 rad/s^2 for an angle, since u_x is about the inclination in rad near upright.
TRUNK_FLOOR_MAX_BRAKING = 20.0


class TrunkFloorRow(NamedTuple):
    """One linear inequality on the joint accelerations: ``row @ qdd >= lower``.

    Attributes:
        row: (nv,) coefficients [-].
        lower: Its lower bound [1/s^2].
    """

    row: FloatArray
    lower: float


class UpAxisMotion(NamedTuple):
    """The forward component ``u_x`` of a frame's up axis and its derivatives.

    Attributes:
        value: ``u_x`` [-] (the sine of the forward inclination).
        rate: ``du_x`` [1/s].
        row: (nv,) coefficients of ``ddu_x = row @ qdd + bias`` [-].
        bias: Its part at ``qdd = 0`` [1/s^2].
    """

    value: float
    rate: float
    row: FloatArray
    bias: float


def up_axis_motion(state: RobotState, frame: str) -> UpAxisMotion:
    """``u_x``, ``du_x`` and ``ddu_x = row @ qdd + bias`` of a frame's up axis ``u``.

    With ``w`` the frame's angular velocity and ``a = J_w qdd + drift_w`` its angular
    acceleration: ``du = w x u`` and ``ddu = a x u + w x du``, so ``ddu_x = (u_z J_wy - u_y
    J_wz) qdd + (u_z drift_wy - u_y drift_wz) + (w x du)_x``.
    """
    fs = state.frames[frame]
    u = fs.rotation[:, 2]
    w = fs.velocity[3:]
    jw, dw = fs.jacobian[3:], fs.drift[3:]
    du = cross(w, u)  # the same products as np.cross, without its per-call overhead
    row = u[2] * jw[1] - u[1] * jw[2]
    bias = u[2] * dw[1] - u[1] * dw[2] + float(w[1] * du[2] - w[2] * du[1])
    return UpAxisMotion(float(u[0]), float(du[0]), np.asarray(row, dtype=float), float(bias))


def trunk_floor_row(state: RobotState, frame: str, floor_rad: float = TRUNK_FLOOR_RAD,
                    horizon_s: float = TRUNK_FLOOR_HORIZON_S,
                    max_braking: float = TRUNK_FLOOR_MAX_BRAKING) -> TrunkFloorRow:
    """``u_x + du_x T + ddu_x T^2 / 2 >= sin(floor)``, linear in qdd.

    ``ddu_x`` from :func:`up_axis_motion`. The demanded ``ddu_x`` is at most ``max_braking``: a
    state already past the floor (pushed there by contacts or tracking) is brought back at that
    rate, never made infeasible.

    Args:
        state: Robot state (``frame`` among its frames).
        frame: The trunk frame (the thorax).
        floor_rad: Smallest forward inclination [rad].
        horizon_s: T [s].
        max_braking: Largest demanded recovery acceleration of ``u_x`` [1/s^2].
    """
    m = up_axis_motion(state, frame)
    t = horizon_s
    need = 2.0 * (np.sin(floor_rad) - m.value - m.rate * t) / t**2
    return TrunkFloorRow(m.row, float(min(need, max_braking) - m.bias))


__all__ = ["TRUNK_FLOOR_HORIZON_S", "TRUNK_FLOOR_MAX_BRAKING", "TRUNK_FLOOR_RAD",
           "TrunkFloorRow", "UpAxisMotion", "trunk_floor_row", "up_axis_motion"]
