"""The two-link human arm of seed 000: Table I parameters, dynamics eq. 1, kinematics eq. 21-22.

Frame: the shoulder is the origin, x points to the subject's right and y forward; the joint
angles are q0 (shoulder, from the x axis) and q1 (elbow, relative to the upper arm), both
counter-clockwise, so the hand is at eq. 21. The default plane is horizontal (no gravity, as in
the peer models of this arm, ``shared/research/amc.md`` §1); with ``gravity_m_s2 > 0`` the same
plane is read as vertical with y up and gravity along -y.

Dynamics (seed 000 eq. 1) with the classical closed form of a planar two-link chain whose link i
has mass m_i, length L_i, centre of mass at r_i from its proximal joint and inertia I_i about its
centre of mass::

    M(q) = [[alpha + 2 beta cos q1, delta + beta cos q1],
            [delta + beta cos q1,   delta            ]]
    alpha = I0 + I1 + m0 r0^2 + m1 (L0^2 + r1^2),  beta = m1 L0 r1,  delta = I1 + m1 r1^2
    C(q, qd) qd = beta sin q1 [-qd1 (2 qd0 + qd1), qd0^2]
    G(q) = g [(m0 r0 + m1 L0) cos q0 + m1 r1 cos(q0 + q1), m1 r1 cos(q0 + q1)]

Two implementations share these formulas: scalar ones on Python floats (the integrator and the
iLQR rollouts call them thousands of times per second, and ``math`` is ~20x faster than numpy on
scalars) and vectorised ones on arrays (the iLQR linearises a whole horizon at once). The tests
check that they agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from dhm.arm.closed_loop import rk4_hold
from dhm.errors import InputError

__all__ = ["ArmParameters", "TwoLinkArm", "SEED_TABLE_I"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class ArmParameters:
    """Geometry and inertia of the arm (seed 000 Table I) and the gravity setting.

    Attributes:
        mass_kg: Upper-arm and forearm masses m0, m1 [kg].
        length_m: Upper-arm and forearm lengths L0, L1 [m].
        com_m: Distance of each centre of mass from its proximal joint r0, r1 [m].
        inertia_kg_m2: Moment of inertia of each link about its centre of mass I0, I1 [kg m^2].
        gravity_m_s2: Gravity along -y [m/s^2]; 0 is the horizontal plane (the default).
    """

    mass_kg: tuple[float, float] = (1.93, 1.52)
    length_m: tuple[float, float] = (0.31, 0.34)
    com_m: tuple[float, float] = (0.165, 0.19)
    inertia_kg_m2: tuple[float, float] = (0.0141, 0.0188)
    gravity_m_s2: float = 0.0

    def __post_init__(self) -> None:
        for name in ("mass_kg", "length_m", "com_m", "inertia_kg_m2"):
            pair = getattr(self, name)
            if len(pair) != 2 or not all(math.isfinite(v) and v > 0.0 for v in pair):
                raise InputError(f"{name}: must be two positive numbers, got {pair!r}")
            object.__setattr__(self, name, (float(pair[0]), float(pair[1])))
        for i in (0, 1):
            if self.com_m[i] > self.length_m[i]:
                raise InputError(f"com_m: the centre of mass of link {i} ({self.com_m[i]} m) "
                                 f"lies beyond its length ({self.length_m[i]} m)")
        if not (math.isfinite(self.gravity_m_s2) and self.gravity_m_s2 >= 0.0):
            raise InputError(f"gravity_m_s2: must be >= 0, got {self.gravity_m_s2!r}")


#: Seed 000 Table I, horizontal plane.
SEED_TABLE_I = ArmParameters()


@dataclass(frozen=True)
class _Constants:
    """Lumped inertial constants of the closed form (module docstring)."""

    alpha: float
    beta: float
    delta: float
    g0: float  # g (m0 r0 + m1 L0) [N m]
    g1: float  # g m1 r1 [N m]


@dataclass(frozen=True)
class TwoLinkArm:
    """Dynamics and kinematics of the planar two-link arm (seed 000 eq. 1, 21, 22).

    Attributes:
        params: Geometry, inertia and gravity.
    """

    params: ArmParameters = SEED_TABLE_I
    _c: _Constants = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        p = self.params
        (m0, m1), (l0, _), (r0, r1), (i0, i1) = p.mass_kg, p.length_m, p.com_m, p.inertia_kg_m2
        g = p.gravity_m_s2
        object.__setattr__(self, "_c", _Constants(
            alpha=i0 + i1 + m0 * r0**2 + m1 * (l0**2 + r1**2),
            beta=m1 * l0 * r1,
            delta=i1 + m1 * r1**2,
            g0=g * (m0 * r0 + m1 * l0),
            g1=g * m1 * r1,
        ))

    # ----------------------------------------------------------------------------------------
    # Kinematics (eq. 21-22)
    # ----------------------------------------------------------------------------------------

    @property
    def plant_constants(self) -> tuple[float, float, float, float, float]:
        """The lumped constants (alpha, beta, delta, g0, g1) of the closed form [kg m^2, N m]."""
        c = self._c
        return c.alpha, c.beta, c.delta, c.g0, c.g1

    @property
    def reach_m(self) -> tuple[float, float]:
        """Inner and outer radius of the reachable annulus |L0 - L1|, L0 + L1 [m]."""
        l0, l1 = self.params.length_m
        return abs(l0 - l1), l0 + l1

    def hand_position(self, q: npt.ArrayLike) -> FloatArray:
        """Hand position (x, y) [m], eq. 21; q of shape (2,) or (n, 2)."""
        q = np.asarray(q, dtype=float)
        l0, l1 = self.params.length_m
        q0, q01 = q[..., 0], q[..., 0] + q[..., 1]
        return np.stack([l0 * np.cos(q0) + l1 * np.cos(q01),
                         l0 * np.sin(q0) + l1 * np.sin(q01)], axis=-1)

    def elbow_position(self, q: npt.ArrayLike) -> FloatArray:
        """Elbow position (x, y) [m]; q of shape (2,) or (n, 2)."""
        q = np.asarray(q, dtype=float)
        l0 = self.params.length_m[0]
        return np.stack([l0 * np.cos(q[..., 0]), l0 * np.sin(q[..., 0])], axis=-1)

    def jacobian(self, q: npt.ArrayLike) -> FloatArray:
        """Hand Jacobian d(x, y)/dq [m/rad], eq. 22; shape (2, 2) or (n, 2, 2)."""
        q = np.asarray(q, dtype=float)
        l0, l1 = self.params.length_m
        s0, c0 = np.sin(q[..., 0]), np.cos(q[..., 0])
        s01, c01 = np.sin(q[..., 0] + q[..., 1]), np.cos(q[..., 0] + q[..., 1])
        row0 = np.stack([-l0 * s0 - l1 * s01, -l1 * s01], axis=-1)
        row1 = np.stack([l0 * c0 + l1 * c01, l1 * c01], axis=-1)
        return np.stack([row0, row1], axis=-2)

    def jacobian_derivative(self, q: npt.ArrayLike, qd: npt.ArrayLike) -> FloatArray:
        """Time derivative of the Jacobian dJ/dt [m/(rad s)]; shape like :meth:`jacobian`."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        l0, l1 = self.params.length_m
        w0, w01 = qd[..., 0], qd[..., 0] + qd[..., 1]
        s0, c0 = np.sin(q[..., 0]), np.cos(q[..., 0])
        s01, c01 = np.sin(q[..., 0] + q[..., 1]), np.cos(q[..., 0] + q[..., 1])
        row0 = np.stack([-l0 * c0 * w0 - l1 * c01 * w01, -l1 * c01 * w01], axis=-1)
        row1 = np.stack([-l0 * s0 * w0 - l1 * s01 * w01, -l1 * s01 * w01], axis=-1)
        return np.stack([row0, row1], axis=-2)

    def com_jacobians(self, q: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Planar Jacobians (x, y, angle) of each link's centre of mass, shape (3, 2) each.

        These are J_0, J_1 of seed 000 eq. 17 restricted to the plane: rows are the COM velocity
        (x, y) and the link's angular velocity about z.
        """
        q = np.asarray(q, dtype=float).reshape(2)
        (l0, _), (r0, r1) = self.params.length_m, self.params.com_m
        s0, c0 = math.sin(q[0]), math.cos(q[0])
        s01, c01 = math.sin(q[0] + q[1]), math.cos(q[0] + q[1])
        j0 = np.array([[-r0 * s0, 0.0], [r0 * c0, 0.0], [1.0, 0.0]])
        j1 = np.array([[-l0 * s0 - r1 * s01, -r1 * s01], [l0 * c0 + r1 * c01, r1 * c01],
                       [1.0, 1.0]])
        return j0, j1

    def inverse_kinematics(self, x: npt.ArrayLike, elbow_sign: float = 1.0) -> FloatArray:
        """Joint angles that put the hand at ``x`` [m]; shape (2,) or (n, 2) -> same.

        The elbow branch is q1 = +acos(...) for ``elbow_sign`` > 0 (the right arm's elbow out to
        the right of the shoulder-hand line), -acos(...) otherwise. q0 is in (-pi, pi]; unwrap
        series with :func:`numpy.unwrap` when they cross the -x axis.

        Raises:
            InputError: A point lies outside the reachable annulus.
        """
        x = np.asarray(x, dtype=float)
        l0, l1 = self.params.length_m
        radius = np.hypot(x[..., 0], x[..., 1])
        inner, outer = self.reach_m
        if np.any(radius < inner - 1e-12) or np.any(radius > outer + 1e-12):
            worst = float(np.max(np.maximum(inner - radius, radius - outer)))
            raise InputError(f"hand target outside the reachable annulus [{inner:.3f}, "
                             f"{outer:.3f}] m from the shoulder (by {worst:.4f} m)")
        cos_q1 = np.clip((radius**2 - l0**2 - l1**2) / (2.0 * l0 * l1), -1.0, 1.0)
        q1 = math.copysign(1.0, elbow_sign) * np.arccos(cos_q1)
        q0 = np.arctan2(x[..., 1], x[..., 0]) - np.arctan2(l1 * np.sin(q1),
                                                            l0 + l1 * np.cos(q1))
        q0 = np.mod(q0 + np.pi, 2.0 * np.pi) - np.pi
        return np.stack([q0, q1], axis=-1)

    # ----------------------------------------------------------------------------------------
    # Dynamics (eq. 1), vectorised
    # ----------------------------------------------------------------------------------------

    def mass_matrix(self, q: npt.ArrayLike) -> FloatArray:
        """Inertia matrix M(q) [kg m^2], shape (2, 2) or (n, 2, 2)."""
        q = np.asarray(q, dtype=float)
        c = self._c
        cos1 = np.cos(q[..., 1])
        m01 = c.delta + c.beta * cos1
        row0 = np.stack([c.alpha + 2.0 * c.beta * cos1, m01], axis=-1)
        row1 = np.stack([m01, np.full_like(cos1, c.delta)], axis=-1)
        return np.stack([row0, row1], axis=-2)

    def mass_matrix_eq17(self, q: npt.ArrayLike) -> FloatArray:
        """M(q) built as seed 000 eq. 17 writes it: sum_i J_i^T M_x_i J_i, shape (2, 2).

        M_x_i = diag(m_i, m_i, I_i) in the plane. Used to cross-check :meth:`mass_matrix`.
        """
        (m0, m1), (i0, i1) = self.params.mass_kg, self.params.inertia_kg_m2
        j0, j1 = self.com_jacobians(q)
        return j0.T @ np.diag([m0, m0, i0]) @ j0 + j1.T @ np.diag([m1, m1, i1]) @ j1

    def coriolis_matrix(self, q: npt.ArrayLike, qd: npt.ArrayLike) -> FloatArray:
        """A C(q, qd) with C qd the Coriolis/centripetal torque and dM/dt - 2C skew, (2, 2)."""
        q, qd = np.asarray(q, dtype=float).reshape(2), np.asarray(qd, dtype=float).reshape(2)
        h = self._c.beta * math.sin(q[1])
        return np.array([[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]])

    def coriolis_torque(self, q: npt.ArrayLike, qd: npt.ArrayLike) -> FloatArray:
        """C(q, qd) qd [N m], shape (2,) or (n, 2)."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        h = self._c.beta * np.sin(q[..., 1])
        return np.stack([-h * qd[..., 1] * (2.0 * qd[..., 0] + qd[..., 1]),
                         h * qd[..., 0] ** 2], axis=-1)

    def gravity_torque(self, q: npt.ArrayLike) -> FloatArray:
        """G(q) [N m], shape (2,) or (n, 2); zero in the horizontal plane."""
        q = np.asarray(q, dtype=float)
        c = self._c
        c01 = np.cos(q[..., 0] + q[..., 1])
        return np.stack([c.g0 * np.cos(q[..., 0]) + c.g1 * c01, c.g1 * c01], axis=-1)

    def joint_acceleration(self, q: npt.ArrayLike, qd: npt.ArrayLike,
                           tau: npt.ArrayLike) -> FloatArray:
        """Forward dynamics qdd = M^-1 (tau - C qd - G) [rad/s^2], eq. 1; batched over rows."""
        q, qd, tau = (np.asarray(a, dtype=float) for a in (q, qd, tau))
        rhs = tau - self.coriolis_torque(q, qd) - self.gravity_torque(q)
        return np.asarray(np.linalg.solve(self.mass_matrix(q), rhs[..., None])[..., 0],
                          dtype=np.float64)

    def inverse_dynamics(self, q: npt.ArrayLike, qd: npt.ArrayLike,
                         qdd: npt.ArrayLike) -> FloatArray:
        """Torque M qdd + C qd + G [N m] that produces ``qdd``; batched over rows."""
        q, qd, qdd = (np.asarray(a, dtype=float) for a in (q, qd, qdd))
        inertial = (self.mass_matrix(q) @ qdd[..., None])[..., 0]
        return inertial + self.coriolis_torque(q, qd) + self.gravity_torque(q)

    def energy_j(self, q: npt.ArrayLike, qd: npt.ArrayLike) -> FloatArray:
        """Kinetic plus potential energy [J]; shape () or (n,)."""
        q, qd = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        kinetic = 0.5 * np.einsum("...i,...ij,...j->...", qd, self.mass_matrix(q), qd)
        c = self._c
        potential = c.g0 * np.sin(q[..., 0]) + c.g1 * np.sin(q[..., 0] + q[..., 1])
        return kinetic + potential

    def state_derivative(self, x: npt.ArrayLike, u: npt.ArrayLike) -> FloatArray:
        """dz/dt for z = (q0, q1, qd0, qd1) (seed 000 eq. 10-11); x (..., 4), u (..., 2)."""
        x = np.asarray(x, dtype=float)
        qdd = self.joint_acceleration(x[..., :2], x[..., 2:], u)
        return np.concatenate([x[..., 2:], qdd], axis=-1)

    def state_jacobians(self, x: npt.ArrayLike, u: npt.ArrayLike
                        ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """dz/dt and its Jacobians A_c = d(dz/dt)/dz, B_c = d(dz/dt)/du, batched over rows.

        The linearisation of seed 000 eq. 10 around (z, u): A_c of shape (..., 4, 4) and B_c
        of shape (..., 4, 2). Analytic: dqdd/dq = M^-1 (-dM/dq qdd - d(C qd)/dq - dG/dq),
        dqdd/dqd = -M^-1 d(C qd)/dqd, dqdd/du = M^-1.

        Returns:
            (dz/dt, A_c, B_c).
        """
        x, u = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
        c = self._c
        q0, q1, v0, v1 = x[..., 0], x[..., 1], x[..., 2], x[..., 3]
        s1, c1 = np.sin(q1), np.cos(q1)
        shape = x.shape[:-1]
        # M^-1 in closed form (M is 2x2 symmetric), written straight into B_c = [0; M^-1].
        m00 = c.alpha + 2.0 * c.beta * c1
        m01 = c.delta + c.beta * c1
        inv_det = 1.0 / (m00 * c.delta - m01 * m01)
        b_c = np.zeros((*shape, 4, 2))
        m_inv = b_c[..., 2:, :]
        m_inv[..., 0, 0] = c.delta * inv_det
        m_inv[..., 0, 1] = m_inv[..., 1, 0] = -m01 * inv_det
        m_inv[..., 1, 1] = m00 * inv_det
        h = c.beta * s1
        rhs0 = u[..., 0] + h * v1 * (2.0 * v0 + v1)
        rhs1 = u[..., 1] - h * v0**2
        if c.g0:
            s0, s01, c0, c01 = np.sin(q0), np.sin(q0 + q1), np.cos(q0), np.cos(q0 + q1)
            rhs0 = rhs0 - c.g0 * c0 - c.g1 * c01
            rhs1 = rhs1 - c.g1 * c01
        qdd0 = m_inv[..., 0, 0] * rhs0 + m_inv[..., 0, 1] * rhs1
        qdd1 = m_inv[..., 1, 0] * rhs0 + m_inv[..., 1, 1] * rhs1
        # Partial derivatives of the torques that enter M qdd = u - C qd - G, columns
        # (q0, q1, qd0, qd1): P = -dM/dq1 qdd - d(C qd)/dz - dG/dz, so dqdd/dz = M^-1 P.
        partial = np.zeros((*shape, 2, 4))
        bc = c.beta * c1
        partial[..., 0, 1] = 2.0 * c.beta * s1 * qdd0 + c.beta * s1 * qdd1 \
            + bc * v1 * (2.0 * v0 + v1)
        partial[..., 1, 1] = c.beta * s1 * qdd0 - bc * v0**2
        partial[..., 0, 2] = 2.0 * h * v1
        partial[..., 1, 2] = -2.0 * h * v0
        partial[..., 0, 3] = 2.0 * h * (v0 + v1)
        if c.g0:
            partial[..., 0, 0] = c.g0 * s0 + c.g1 * s01
            partial[..., 1, 0] = c.g1 * s01
            partial[..., 0, 1] += c.g1 * s01
            partial[..., 1, 1] += c.g1 * s01
        a_c = np.zeros((*shape, 4, 4))
        a_c[..., 0, 2] = 1.0
        a_c[..., 1, 3] = 1.0
        np.matmul(m_inv, partial, out=a_c[..., 2:, :])
        deriv = np.empty((*shape, 4))
        deriv[..., :2] = x[..., 2:]
        deriv[..., 2] = qdd0
        deriv[..., 3] = qdd1
        return deriv, a_c, b_c

    # ----------------------------------------------------------------------------------------
    # Dynamics on scalars: the hot path of the integrator and the iLQR rollouts
    # ----------------------------------------------------------------------------------------

    def acceleration_scalar(self, q0: float, q1: float, v0: float, v1: float,
                            t0: float, t1: float) -> tuple[float, float]:
        """Forward dynamics (eq. 1) on floats: (qdd0, qdd1) [rad/s^2] for torque (t0, t1)."""
        c = self._c
        cos1, sin1 = math.cos(q1), math.sin(q1)
        m00 = c.alpha + 2.0 * c.beta * cos1
        m01 = c.delta + c.beta * cos1
        h = c.beta * sin1
        g01 = c.g1 * math.cos(q0 + q1) if c.g1 else 0.0
        g0 = c.g0 * math.cos(q0) + g01 if c.g0 else 0.0
        r0 = t0 + h * v1 * (2.0 * v0 + v1) - g0
        r1 = t1 - h * v0 * v0 - g01
        det = m00 * c.delta - m01 * m01
        return (c.delta * r0 - m01 * r1) / det, (m00 * r1 - m01 * r0) / det

    def rk4_scalar(self, state: tuple[float, float, float, float], t0: float, t1: float,
                   dt_s: float, substeps: int) -> tuple[float, float, float, float]:
        """Integrate eq. 1 over ``dt_s`` with the torque held, by ``substeps`` RK4 steps.

        This is :func:`dhm.arm.closed_loop.rk4_hold` on this arm's constants: the plant of
        every closed-loop run (also the AMC's compiled loop) and of the iLQR's rollouts. Its
        four stages evaluate :meth:`acceleration_scalar` inline, operation for operation (the
        results are bit-identical to calling it; tests/test_arm_model.py checks).
        """
        c = self._c
        q0, q1, v0, v1 = state
        return rk4_hold(q0, q1, v0, v1, t0, t1, c.alpha, c.beta, c.delta, c.g0, c.g1, dt_s,
                        substeps)

    def _rk4_scalar_calls(self, state: tuple[float, float, float, float], t0: float,
                          t1: float, dt_s: float, substeps: int
                          ) -> tuple[float, float, float, float]:
        """:meth:`rk4_scalar` written with calls to :meth:`acceleration_scalar` (its check)."""
        acc = self.acceleration_scalar
        q0, q1, v0, v1 = state
        h = dt_s / substeps
        half = 0.5 * h
        for _ in range(substeps):
            a0, a1 = acc(q0, q1, v0, v1, t0, t1)
            b0, b1 = acc(q0 + half * v0, q1 + half * v1, v0 + half * a0, v1 + half * a1, t0, t1)
            w0, w1 = v0 + half * a0, v1 + half * a1
            c0, c1 = acc(q0 + half * w0, q1 + half * w1, v0 + half * b0, v1 + half * b1, t0, t1)
            x0, x1 = v0 + half * b0, v1 + half * b1
            d0, d1 = acc(q0 + h * x0, q1 + h * x1, v0 + h * c0, v1 + h * c1, t0, t1)
            y0, y1 = v0 + h * c0, v1 + h * c1
            q0 += h / 6.0 * (v0 + 2.0 * w0 + 2.0 * x0 + y0)
            q1 += h / 6.0 * (v1 + 2.0 * w1 + 2.0 * x1 + y1)
            v0 += h / 6.0 * (a0 + 2.0 * b0 + 2.0 * c0 + d0)
            v1 += h / 6.0 * (a1 + 2.0 * b1 + 2.0 * c1 + d1)
        return q0, q1, v0, v1

    def rk4_batch(self, x: npt.ArrayLike, u: npt.ArrayLike, dt_s: float, substeps: int
                  ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """RK4 step of many states at once, with the exact Jacobians of the discrete map.

        For each row: z+ = Phi(z, u) after ``substeps`` RK4 steps of dt_s / substeps, and
        A = dPhi/dz (..., 4, 4), B = dPhi/du (..., 4, 2) by the chain rule through the four
        stages (so the iLQR's linearisation, seed 000 eq. 12, is exact for its own model).

        Returns:
            (z+, A, B).
        """
        z = np.array(x, dtype=float)
        u = np.asarray(u, dtype=float)
        shape = z.shape[:-1]
        a_total = np.broadcast_to(np.eye(4), (*shape, 4, 4)).copy()
        b_total = np.zeros((*shape, 4, 2))
        h = dt_s / substeps
        eye = np.eye(4)
        for _ in range(substeps):
            k1, a1, b1 = self.state_jacobians(z, u)
            k2, a2, b2 = self.state_jacobians(z + 0.5 * h * k1, u)
            dk2_dz = a2 @ (eye + 0.5 * h * a1)
            dk2_du = a2 @ (0.5 * h * b1) + b2
            k3, a3, b3 = self.state_jacobians(z + 0.5 * h * k2, u)
            dk3_dz = a3 @ (eye + 0.5 * h * dk2_dz)
            dk3_du = a3 @ (0.5 * h * dk2_du) + b3
            k4, a4, b4 = self.state_jacobians(z + h * k3, u)
            dk4_dz = a4 @ (eye + h * dk3_dz)
            dk4_du = a4 @ (h * dk3_du) + b4
            step_a = eye + h / 6.0 * (a1 + 2.0 * dk2_dz + 2.0 * dk3_dz + dk4_dz)
            step_b = h / 6.0 * (b1 + 2.0 * dk2_du + 2.0 * dk3_du + dk4_du)
            z = z + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            # Chain over sub-steps: dz_n/dz_0 = A_n ... A_1, dz_n/du = A_n dz_{n-1}/du + B_n.
            b_total = step_a @ b_total + step_b
            a_total = step_a @ a_total
        return z, a_total, b_total
