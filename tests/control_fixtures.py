"""Bodies, postures and controllers shared by the control tests (built once per session)."""

from __future__ import annotations

from functools import cache
from pathlib import Path
from tempfile import mkdtemp

import numpy as np

from dhm.body import Skeleton, build_skeleton, subject_from_percentile, write_body_model
from dhm.body.engines import load_pinocchio
from dhm.control.controller import WholeBodyController
from dhm.control.posture import PostureSolution, standing_posture

CONTROL_BODIES = [("female", 5), ("male", 95)]


@cache
def body(sex: str, percentile: int) -> tuple[Skeleton, Path]:
    skeleton = build_skeleton(subject_from_percentile(sex, percentile))
    files = write_body_model(skeleton, Path(mkdtemp(prefix=f"dhm-{sex}{percentile}-")))
    return skeleton, files.urdf


@cache
def standing(sex: str, percentile: int) -> PostureSolution:
    skeleton, urdf = body(sex, percentile)
    return standing_posture(urdf, skeleton)


def controller(sex: str, percentile: int, **config) -> WholeBodyController:
    from dhm.control.controller import ControllerConfig

    skeleton, urdf = body(sex, percentile)
    ctrl = WholeBodyController(load_pinocchio(urdf), skeleton, ControllerConfig(**config))
    ctrl.hold(standing(sex, percentile).q)
    return ctrl


def table_target(sex: str, percentile: int) -> np.ndarray:
    """0.4 m in front of the body at table height (0.53 x stature), in line with the hand."""
    skeleton, _ = body(sex, percentile)
    hand = standing(sex, percentile).frame_positions_m["r_palm"]
    return np.array([0.4, hand[1], 0.53 * skeleton.subject.stature_m])


def moving_state(ctrl: WholeBodyController, sex: str = "female", percentile: int = 5, *,
                 seed: int = 3, speed: float = 0.3, noise: float = 0.05,
                 lean_rad: float = 0.0):
    """A state near standing: joints perturbed by ``noise`` [rad], random velocities of scale
    ``speed``, and the whole body pitched ``lean_rad`` forward about the world y axis."""
    import pinocchio as pin

    rng = np.random.default_rng(seed)
    q = standing(sex, percentile).q.copy()
    nj = q.shape[0] - 7
    q[7:] += rng.normal(scale=noise, size=nj)
    q[7:] = np.clip(q[7:], ctrl.model.lowerPositionLimit[7:], ctrl.model.upperPositionLimit[7:])
    if lean_rad:
        root = pin.Quaternion(q[3:7]).toRotationMatrix()
        q[3:7] = pin.Quaternion(pin.exp3(np.array([0.0, lean_rad, 0.0])) @ root).coeffs()
    v = rng.normal(scale=speed, size=ctrl.model.nv)
    return ctrl.state(q, v)
