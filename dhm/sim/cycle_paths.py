"""Geometry of a cycle's hand paths: clearing the workstation, palm orientations, Fitts angles.

The hand paths are minimum-jerk through via-points (seed 001 §6); this module chooses the
via-points that keep the hand above the boxes it passes over and the palm orientations of a
pick and a push.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from dhm.geometry import box_corners
from dhm.sim.cycle_spec import BoxSpec

FloatArray = npt.NDArray[np.float64]

#: The clearance the hand keeps from a box it passes over (the finger tips reach 13-14 cm
#: below the palm centre of a hanging hand, plus a margin) [m].
HAND_CLEARANCE_M = 0.18
#: Earliest point of the climb to the clearance height, as a fraction of the straight path
#: [-]. At 1/3 the hand of the instrument-panel reach was still rising as its fingers, swung
#: forward by the flexing elbow, passed the table's front face; they struck it once learning
#: shifted the path (trial 3, measured). At 0.1 five trials run without contact. (A climb
#: straight up from the straight hanging arm is singular; the standing posture's relaxed elbow
#: avoids that.)
FIRST_VIA_MIN_FRACTION = 0.1


def fitts_angle_deg(delta: FloatArray) -> float:
    """The movement direction against the forward axis in the horizontal plane [deg], 0-90.

    The angle term of the 3D Fitts law (seed 001 eq. 21); a vertical movement counts as 90.
    """
    horizontal = math.hypot(delta[0], delta[1])
    if horizontal < 1e-9:
        return 90.0
    angle = math.degrees(math.atan2(abs(delta[1]), abs(delta[0])))
    return min(angle, 90.0)


def horizontal_direction(v: FloatArray) -> FloatArray:
    """The unit horizontal part of ``v`` (forward, +x, when ``v`` is vertical)."""
    h = np.array([v[0], v[1], 0.0])
    return h / np.linalg.norm(h) if np.linalg.norm(h) > 1e-9 else np.array([1.0, 0.0, 0.0])


def hand_rotation(side: str, fingers: FloatArray) -> FloatArray:
    """Palm-frame orientation with the fingers along ``fingers`` and the palm facing down.

    The palm frame's fingers are its -z axis and the palm faces +y (right hand, ``side`` "r")
    or -y (left) at q = 0 (docs/body.md); the palm normal is the downward direction made
    orthogonal to the fingers (forward when the fingers point straight down).
    """
    f = np.asarray(fingers, dtype=float) / np.linalg.norm(fingers)
    down = np.array([0.0, 0.0, -1.0])
    n = down - np.dot(down, f) * f
    if np.linalg.norm(n) < 1e-6:
        n = np.array([1.0, 0.0, 0.0]) - f[0] * f
    n /= np.linalg.norm(n)
    z = -f
    y = n if side == "r" else -n
    return np.column_stack([np.cross(y, z), y, z])


def footprint_interval(a: FloatArray, b: FloatArray, lo: FloatArray, hi: FloatArray
                       ) -> tuple[float, float] | None:
    """The part [t0, t1] of segment a-b whose floor projection lies in the rectangle lo-hi."""
    t0, t1 = 0.0, 1.0
    d = b[:2] - a[:2]
    for k in range(2):
        if abs(d[k]) < 1e-12:
            if not lo[k] <= a[k] <= hi[k]:
                return None
            continue
        u0, u1 = sorted(((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]))
        t0, t1 = max(t0, u0), min(t1, u1)
        if t0 > t1:
            return None
    return t0, t1


def clearing_path(start: FloatArray, end: FloatArray, boxes: tuple[BoxSpec, ...]
                  ) -> list[FloatArray]:
    """Via-points that keep the hand above the workstation boxes it passes over.

    Boxes whose top is below the higher end of the movement (tables, bins) count. Each one's
    footprint is grown by the hand clearance; where the floor projection of the movement
    crosses some, the hand travels at least HAND_CLEARANCE_M above the highest of those
    box tops from where it enters the grown footprints to where it leaves them, so that it
    climbs before it is over a box and descends only once it is clear of it (a descent started
    over the edge put the finger tips into a table, measured). The climb reaches the clearance
    height no earlier than FIRST_VIA_MIN_FRACTION of the path, so it is never straight up.
    """
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    top, t_in, t_out = -np.inf, 1.0, 0.0
    for box in boxes:
        corners = box_corners(box.center_m, box.size_m, box.rpy_deg)
        if corners[:, 2].max() >= max(start[2], end[2]):
            # Not a table or bin below the movement: a wall, a panel the hand works at, or
            # something overhead; the hand is not lifted over those.
            continue
        lo = corners[:, :2].min(axis=0) - HAND_CLEARANCE_M
        hi = corners[:, :2].max(axis=0) + HAND_CLEARANCE_M
        span = footprint_interval(start, end, lo, hi)
        if span is not None:
            top = max(top, float(corners[:, 2].max()))
            t_in, t_out = min(t_in, span[0]), max(t_out, span[1])
    safe = top + HAND_CLEARANCE_M
    if not np.isfinite(top) or min(start[2], end[2]) >= safe:
        return []
    # Reach the safe height on entering, leave it on exiting; keep both inside the movement.
    fractions = (min(max(t_in, FIRST_VIA_MIN_FRACTION), 0.5), max(min(t_out, 0.9), 0.5))
    vias = []
    for fraction in fractions:
        via = start + fraction * (end - start)
        via[2] = max(via[2], safe)
        vias.append(via)
    return vias


#: Clearance the hand keeps from a box it passes over in a reach [m] (an assumption: about a
#: finger's thickness), the via-point search step [m] and its climb fractions [-].
REACH_MARGIN_M = 0.03
_VIA_STEP_M = 0.01
_VIA_FRACTIONS = tuple(float(x) for x in np.arange(0.1, 0.91, 0.05))
#: Where along the path the check looks (61 samples) and where along the fingers [-].
_SAMPLES = np.linspace(0.0, 1.0, 61)
_ALONG = np.array([0.0, 0.5, 1.0])


def _grown_boxes(start: FloatArray, end: FloatArray, boxes: tuple[BoxSpec, ...]
                 ) -> list[tuple[FloatArray, FloatArray]]:
    """The boxes under a movement (top below its higher end), grown by REACH_MARGIN_M."""
    grown = []
    for box in boxes:
        corners = box_corners(box.center_m, box.size_m, box.rpy_deg)
        if corners[:, 2].max() < max(start[2], end[2]):
            grown.append((corners.min(axis=0) - REACH_MARGIN_M,
                          corners.max(axis=0) + REACH_MARGIN_M))
    return grown


def _hand_clears(points: list[FloatArray], fingers: list[FloatArray], fingertip_m: float,
                 boxes: list[tuple[FloatArray, FloatArray]]) -> bool:
    """The collision check of :func:`via_candidates` along a polyline (60 samples).

    ``fingers``: the finger direction at each point; in between it turns linearly with the
    distance along each segment.
    """
    pts = np.asarray(points, dtype=float)
    fin = np.asarray(fingers, dtype=float)
    lengths = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    d = _SAMPLES * lengths[-1]
    k = np.minimum(np.searchsorted(lengths, d, side="right") - 1, len(pts) - 2)
    w = ((d - lengths[k]) / np.maximum(lengths[k + 1] - lengths[k], 1e-12))[:, None]
    palm = pts[k] + w * (pts[k + 1] - pts[k])
    f = (1.0 - w) * fin[k] + w * fin[k + 1]
    f /= np.maximum(np.linalg.norm(f, axis=1), 1e-12)[:, None]
    # Palm centre, mid-finger and finger tip of every sample, against every box at once.
    probes = (palm[None] + _ALONG[:, None, None] * fingertip_m * f[None]).reshape(-1, 3)
    for lo, hi in boxes:
        if np.any(np.all((probes > lo) & (probes < hi), axis=1)):
            return False
    return True


def path_clears(points: list[FloatArray], fingers: list[FloatArray], fingertip_m: float,
                boxes: tuple[BoxSpec, ...]) -> bool:
    """Whether the hand passes the boxes under it along ``points``.

    The check of :func:`via_candidates` with the finger direction given at each point (a
    via-point's from the posture solved there).
    """
    pts = [np.asarray(p, dtype=float) for p in points]
    grown = _grown_boxes(pts[0], pts[-1], boxes)
    return not grown or _hand_clears(pts, [np.asarray(f, dtype=float) for f in fingers],
                                     fingertip_m, grown)


def via_candidates(start: FloatArray, end: FloatArray, boxes: tuple[BoxSpec, ...],
                   fingers: tuple[FloatArray, FloatArray], fingertip_m: float
                   ) -> list[FloatArray] | None:
    """The lowest single via-points that let the hand pass over the boxes under a reach.

    The collision check: the palm moves along the polyline with its finger direction turning
    linearly from ``fingers[0]`` to ``fingers[1]`` with the distance covered; the palm centre,
    the mid-finger and the finger tip must stay out of every box under the movement (top below
    its higher end, as in :func:`clearing_path`) grown by :data:`REACH_MARGIN_M`. At each 5 %
    of the way from 10 to 90 %, the via-point is lifted from the straight segment in 1 cm
    steps until the check passes (up to 0.4 m).

    Returns:
        An empty list when the straight reach passes; else the lowest passing via-point of
        each fraction that has one, in order along the way; None when none passes.
    """
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    grown = _grown_boxes(start, end, boxes)
    f = (np.asarray(fingers[0], dtype=float), np.asarray(fingers[1], dtype=float))
    if not grown or _hand_clears([start, end], list(f), fingertip_m, grown):
        return []
    out: list[FloatArray] = []
    for fraction in _VIA_FRACTIONS:
        for lift in np.arange(_VIA_STEP_M, 0.4 + 1e-9, _VIA_STEP_M):
            via = start + fraction * (end - start) + [0.0, 0.0, lift]
            first, second = np.linalg.norm(via - start), np.linalg.norm(end - via)
            # Unnormalised, as the turn over the whole path gives it at the via-point.
            at_via = (second * f[0] + first * f[1]) / (first + second)
            if _hand_clears([start, via, end], [f[0], at_via, f[1]], fingertip_m, grown):
                out.append(via)
                break  # the lowest lift at this fraction
    return out or None


def reach_vias(start: FloatArray, end: FloatArray, boxes: tuple[BoxSpec, ...],
               fingers: tuple[FloatArray, FloatArray], fingertip_m: float) -> list[FloatArray]:
    """The shortest of :func:`via_candidates` (the lowest detour over the obstacle's corner).

    No via-point when the straight reach passes; :func:`clearing_path`'s via-points when no
    single via-point does.
    """
    candidates = via_candidates(start, end, boxes, fingers, fingertip_m)
    if candidates is None:
        return clearing_path(start, end, boxes)
    if not candidates:
        return []
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    detours = [float(np.linalg.norm(v - start) + np.linalg.norm(end - v)) for v in candidates]
    return [candidates[int(np.argmin(detours))]]
