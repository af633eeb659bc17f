"""The AMC closed loop on floats: the plant step and the AMC law, fused, optionally compiled.

One source, two ways to run it. The functions here use only float arithmetic, :mod:`math` and
indexing of preallocated arrays, so CPython runs them as they are (the fallback) and numba
compiles them unchanged (``njit(cache=True)``, when numba is installed). The closed loop of
:class:`dhm.arm.controllers.AmcController` is 800 control steps of 10 RK4 sub-steps for an
8 s task: interpreted, the plant alone costs ~33 us per step (~300x real time at best);
compiled, the whole loop takes ~1.5 us per step (5000-8000x real time here).

* :func:`rk4_hold` integrates seed 000 eq. 1 with the torque held (the closed form of the
  model docstring); :meth:`dhm.arm.model.TwoLinkArm.rk4_scalar` calls it, so the plant of every
  controller is this function.
* :func:`amc_loop` runs the AMC law of seed 000 eq. 2-9 on scalars
  (eps = e + beta edot, eq. 3; gamma = a / (1 + b ||eps||^2), eq. 9; F = eps / gamma,
  K = F e^T, D = F edot^T, eq. 8; tau = -F - K e - D edot, eq. 2), operation for operation as
  :func:`dhm.arm.controllers.amc_terms` does on arrays, against the plant.

Compiled and interpreted runs agree to the last bit on this machine (both call the C
library's sin and cos, and numba without ``fastmath`` keeps IEEE order); the tests check the
agreement to 1e-12 so a different libm cannot fail them spuriously. Set ``DHM_NO_NUMBA=1`` to
force the interpreted path.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

__all__ = ["AmcLoopRun", "amc_law", "amc_loop", "compiled_amc_loop", "rk4_hold", "run_amc_loop"]

FloatArray = npt.NDArray[np.float64]
#: A table indexed x[k][j]: a 2-D float array or a list of float lists.
Rows = Any


def rk4_hold(q0: float, q1: float, v0: float, v1: float, t0: float, t1: float,
             alpha: float, beta: float, delta: float, g0c: float, g1c: float,
             dt_s: float, substeps: int) -> tuple[float, float, float, float]:
    """Integrate seed 000 eq. 1 over ``dt_s`` with the torque (t0, t1) held, by RK4.

    The four stages evaluate the closed-form forward dynamics qdd = M^-1 (tau - C qd - G)
    inline (the lumped constants alpha, beta, delta, g0c = g (m0 r0 + m1 L0), g1c = g m1 r1 of
    :mod:`dhm.arm.model`): in CPython inlining halves the cost of this hot path.

    Returns:
        (q0, q1, qd0, qd1) after ``substeps`` steps of dt_s / substeps [rad, rad/s].
    """
    two_beta = 2.0 * beta
    grav = g0c != 0.0
    cos, sin = math.cos, math.sin
    h = dt_s / substeps
    half = 0.5 * h
    h6 = h / 6.0
    ga = gb = 0.0
    for _ in range(substeps):
        # Stage 1 at (q, v).
        cs, hh = cos(q1), beta * sin(q1)
        m00, m01 = alpha + two_beta * cs, delta + beta * cs
        if grav:
            gb = g1c * cos(q0 + q1)
            ga = g0c * cos(q0) + gb
        r0, r1 = t0 + hh * v1 * (2.0 * v0 + v1) - ga, t1 - hh * v0 * v0 - gb
        det = m00 * delta - m01 * m01
        a0, a1 = (delta * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det
        # Stage 2 at (q + h/2 v, w = v + h/2 a).
        p0, p1, w0, w1 = q0 + half * v0, q1 + half * v1, v0 + half * a0, v1 + half * a1
        cs, hh = cos(p1), beta * sin(p1)
        m00, m01 = alpha + two_beta * cs, delta + beta * cs
        if grav:
            gb = g1c * cos(p0 + p1)
            ga = g0c * cos(p0) + gb
        r0, r1 = t0 + hh * w1 * (2.0 * w0 + w1) - ga, t1 - hh * w0 * w0 - gb
        det = m00 * delta - m01 * m01
        b0, b1 = (delta * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det
        # Stage 3 at (q + h/2 w, x = v + h/2 b).
        p0, p1, x0, x1 = q0 + half * w0, q1 + half * w1, v0 + half * b0, v1 + half * b1
        cs, hh = cos(p1), beta * sin(p1)
        m00, m01 = alpha + two_beta * cs, delta + beta * cs
        if grav:
            gb = g1c * cos(p0 + p1)
            ga = g0c * cos(p0) + gb
        r0, r1 = t0 + hh * x1 * (2.0 * x0 + x1) - ga, t1 - hh * x0 * x0 - gb
        det = m00 * delta - m01 * m01
        e0, e1 = (delta * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det
        # Stage 4 at (q + h x, y = v + h e).
        p0, p1, y0, y1 = q0 + h * x0, q1 + h * x1, v0 + h * e0, v1 + h * e1
        cs, hh = cos(p1), beta * sin(p1)
        m00, m01 = alpha + two_beta * cs, delta + beta * cs
        if grav:
            gb = g1c * cos(p0 + p1)
            ga = g0c * cos(p0) + gb
        r0, r1 = t0 + hh * y1 * (2.0 * y0 + y1) - ga, t1 - hh * y0 * y0 - gb
        det = m00 * delta - m01 * m01
        d0, d1 = (delta * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det
        q0 += h6 * (v0 + 2.0 * w0 + 2.0 * x0 + y0)
        q1 += h6 * (v1 + 2.0 * w1 + 2.0 * x1 + y1)
        v0 += h6 * (a0 + 2.0 * b0 + 2.0 * e0 + d0)
        v1 += h6 * (a1 + 2.0 * b1 + 2.0 * e1 + d1)
    return q0, q1, v0, v1


def amc_law(e0: float, e1: float, ed0: float, ed1: float, a: float, b: float, beta: float
            ) -> tuple[float, float, float, float, float, float, float, float, float, float,
                       float, float, float]:
    """The AMC law of seed 000 eq. 2-9 on scalars, for e = q - q_d and edot = qd - qd_d.

    Each product and sum is written out, so the result does not depend on which BLAS kernel
    (with or without fused multiply-add) a 2x2 matrix product would pick on a given CPU.

    Returns:
        (F0, F1, K00, K01, K10, K11, D00, D01, D10, D11, gamma, tau0, tau1): the force F
        [N m], stiffness K [N m/rad], damping D [N m s/rad] (row-major), gamma and the torque
        tau [N m].
    """
    eps0, eps1 = e0 + beta * ed0, e1 + beta * ed1  # eq. 3: eps = e + beta edot
    gamma = a / (1.0 + b * (eps0 * eps0 + eps1 * eps1))  # eq. 9
    if gamma == 0.0:  # ||eps||^2 overflowed: F is not finite, and the run reports divergence
        gamma = math.nan
    f0, f1 = eps0 / gamma, eps1 / gamma  # eq. 8: F = eps / gamma
    k00, k01, k10, k11 = f0 * e0, f0 * e1, f1 * e0, f1 * e1  # eq. 8: K = F e^T
    d00, d01, d10, d11 = f0 * ed0, f0 * ed1, f1 * ed0, f1 * ed1  # eq. 8: D = F edot^T
    tau0 = -f0 - (k00 * e0 + k01 * e1) - (d00 * ed0 + d01 * ed1)  # eq. 2
    tau1 = -f1 - (k10 * e0 + k11 * e1) - (d10 * ed0 + d11 * ed1)
    return f0, f1, k00, k01, k10, k11, d00, d01, d10, d11, gamma, tau0, tau1


def amc_loop(q_ref: Rows, qd_ref: Rows, plant: tuple[float, ...], gains: tuple[float, ...],
             dt_s: float, substeps: int, max_speed: float, states: Rows, torques: Rows,
             traces: Rows) -> int:
    """Run the AMC (seed 000 eq. 2-9) against the plant over the task's N + 1 samples.

    Each step k: e = q - q_d(k), edot = qd - qd_d(k); the torque of :func:`amc_law` is held
    while :func:`rk4_hold` integrates one control period; the run stops at the first state
    that is not finite or whose joint speed exceeds ``max_speed``. Outputs are written in
    place. Rows are indexed ``x[k][j]``: arrays for the compiled loop, lists of float lists for
    CPython (whose float arithmetic on numpy scalars would be several times slower).

    Args:
        q_ref: Joint references q_d [rad], N + 1 rows of 2.
        qd_ref: Joint velocity references qd_d [rad/s], N + 1 rows of 2.
        plant: The start state (q0, q1, qd0, qd1), then alpha, beta, delta, g0c, g1c.
        gains: The AMC's a, b and beta [s].
        dt_s: Control period [s].
        substeps: RK4 steps per period.
        max_speed: Joint speed that counts as divergence [rad/s].
        states: Out: the state at each sample, N + 1 rows of 4; on divergence row k + 1 holds
            the offending state.
        torques: Out: the torque asked for at each sample [N m], N + 1 rows of 2.
        traces: Out: K[0, 0], D[0, 0], F[0] and gamma at each sample, N + 1 rows of 4.

    Returns:
        -1 when the run completed, else the step k whose integration diverged.

    Raises:
        ValueError: In CPython only, when a sub-step reaches an infinite angle (math.cos(inf));
            compiled code gets nan instead. :func:`run_amc_loop` turns both into a divergence.
    """
    n = len(q_ref) - 1
    a, b, beta = gains
    q0, q1, v0, v1, alpha, mbeta, delta, g0c, g1c = plant
    for k in range(n + 1):
        row, ref, ref_d = states[k], q_ref[k], qd_ref[k]
        row[0], row[1], row[2], row[3] = q0, q1, v0, v1
        e0, e1 = q0 - ref[0], q1 - ref[1]
        ed0, ed1 = v0 - ref_d[0], v1 - ref_d[1]
        f0, _, k00, _, _, _, d00, _, _, _, gamma, u0, u1 = amc_law(e0, e1, ed0, ed1, a, b, beta)
        row = torques[k]
        row[0], row[1] = u0, u1
        row = traces[k]
        row[0], row[1], row[2], row[3] = k00, d00, f0, gamma
        if k == n:
            break
        q0, q1, v0, v1 = rk4_hold(q0, q1, v0, v1, u0, u1, alpha, mbeta, delta, g0c, g1c,
                                  dt_s, substeps)
        if not (math.isfinite(q0) and math.isfinite(q1) and math.isfinite(v0)
                and math.isfinite(v1) and math.isfinite(u0) and math.isfinite(u1)) \
                or max(abs(v0), abs(v1)) > max_speed:
            row = states[k + 1]
            row[0], row[1], row[2], row[3] = q0, q1, v0, v1
            return k
    return -1


class AmcLoopRun(NamedTuple):
    """The outputs of :func:`amc_loop` as arrays.

    Attributes:
        states: (q0, q1, qd0, qd1) per sample, shape (N + 1, 4).
        torques: Torque per sample [N m], shape (N + 1, 2).
        traces: K[0, 0], D[0, 0], F[0], gamma per sample, shape (N + 1, 4).
        diverged_at: -1, or the step whose integration diverged (``states[k + 1]`` is bad).
    """

    states: FloatArray
    torques: FloatArray
    traces: FloatArray
    diverged_at: int


def run_amc_loop(q_ref: FloatArray, qd_ref: FloatArray, plant: tuple[float, ...],
                 gains: tuple[float, ...], dt_s: float, substeps: int,
                 max_speed: float) -> AmcLoopRun:
    """:func:`amc_loop` compiled when numba is there (:func:`compiled_amc_loop`), else in CPython.

    Arguments as for :func:`amc_loop`; ``q_ref`` and ``qd_ref`` are arrays of shape (N + 1, 2).
    """
    n = q_ref.shape[0] - 1
    compiled = compiled_amc_loop()
    if compiled is not None:
        states, torques, traces = np.empty((n + 1, 4)), np.empty((n + 1, 2)), \
            np.empty((n + 1, 4))
        k = compiled(np.ascontiguousarray(q_ref, dtype=np.float64),
                     np.ascontiguousarray(qd_ref, dtype=np.float64), plant, gains,
                     float(dt_s), int(substeps), float(max_speed), states, torques, traces)
        return AmcLoopRun(states, torques, traces, int(k))
    # CPython: lists of floats (arithmetic on numpy scalars would be several times slower).
    rows_s = [[math.nan] * 4 for _ in range(n + 1)]
    rows_t = [[0.0] * 2 for _ in range(n + 1)]
    rows_x = [[0.0] * 4 for _ in range(n + 1)]
    try:
        k = amc_loop(q_ref.tolist(), qd_ref.tolist(), plant, gains, float(dt_s), int(substeps),
                     float(max_speed), rows_s, rows_t, rows_x)
    except ValueError:  # math.cos(inf) in step k: rows up to k are written, k + 1 stays nan
        k = sum(1 for row in rows_s if not math.isnan(row[0])) - 1
    return AmcLoopRun(np.array(rows_s), np.array(rows_t), np.array(rows_x), k)


AmcLoop = Callable[..., int]
_COMPILED: dict[str, Any] = {}


def compiled_amc_loop() -> AmcLoop | None:
    """:func:`amc_loop` compiled by numba (cached on disk), or None without numba.

    None as well when the environment sets ``DHM_NO_NUMBA=1``. The first call in a process
    loads numba and the cached machine code (a compilation only when the cache is cold). Where
    numba finds no writable cache directory it compiles in memory, once per process.
    """
    if os.environ.get("DHM_NO_NUMBA", "") not in ("", "0"):
        return None
    if "amc_loop" not in _COMPILED:
        try:
            import numba
            from numba.extending import register_jitable
        except ImportError:
            _COMPILED["amc_loop"] = None
        else:
            # rk4_hold and amc_law stay plain Python functions (model.py and controllers.py
            # call them); numba compiles them too where compiled code calls them.
            register_jitable(rk4_hold)
            register_jitable(amc_law)
            try:
                compiled = numba.njit(cache=True, nogil=True)(amc_loop)
            except RuntimeError:  # "cannot cache function ...: no locator available"
                compiled = numba.njit(cache=False, nogil=True)(amc_loop)
            _warm_up(compiled)
            _COMPILED["amc_loop"] = compiled
    return _COMPILED["amc_loop"]


def _warm_up(loop: AmcLoop) -> None:
    """Call ``loop`` once on a one-sample task with the argument types of a real run.

    This loads (or compiles) the machine code for exactly those types, so no run pays for it.
    """
    ref = np.zeros((1, 2))
    loop(ref, ref, (0.0,) * 9, (1.0, 0.0, 0.0), 0.01, 1, 1.0, np.empty((1, 4)),
         np.empty((1, 2)), np.empty((1, 4)))
