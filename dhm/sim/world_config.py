"""The physics settings of a world and the PyBullet calls that apply them (issue 15).

:class:`WorldConfig` holds the sub-steps, the constraint solver and which body links meet which
ground; :func:`configure_engine` and :func:`make_ground` apply them to a PyBullet client. The
choice of each default is measured on ``dhm-assess bench`` (docs/control.md "Physics").
"""

from __future__ import annotations

import ctypes
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Literal

from dhm.body.pybullet_quiet import pb
from dhm.errors import InputError

_SOLVER_TYPES = {"si": pb.CONSTRAINT_SOLVER_LCP_SI, "pgs": pb.CONSTRAINT_SOLVER_LCP_PGS,
                 "dantzig": pb.CONSTRAINT_SOLVER_LCP_DANTZIG}
#: Links allowed to touch the ground with ``WorldConfig.ground_links = "soles"``: the rear
#: foot boxes, whose bottom faces are the sole rectangles of the controller's contact model.
SOLE_BOX_LINKS = frozenset({"r_foot", "l_foot"})
#: Half sizes of the ground box [m]: a 40 m x 40 m floor, 1 m thick, its top face at z = 0.
GROUND_BOX_HALF_EXTENTS_M = (20.0, 20.0, 0.5)


@contextmanager
def _stdout_silenced() -> Iterator[None]:
    """File descriptor 1 sent to /dev/null meanwhile (C ``printf`` included, flushed first)."""
    sys.stdout.flush()
    libc = ctypes.CDLL(None)
    saved = os.dup(1)
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, 1)
            yield
        finally:
            libc.fflush(None)
            os.dup2(saved, 1)
            os.close(devnull)
    finally:
        os.close(saved)


def make_ground(shape: str, client: int) -> int:
    """The static ground, top face at z = 0: an infinite plane or a large box."""
    if shape == "plane":
        plane = pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=client)
        return pb.createMultiBody(0.0, plane, physicsClientId=client)
    half = GROUND_BOX_HALF_EXTENTS_M
    box = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(half), physicsClientId=client)
    return pb.createMultiBody(0.0, box, basePosition=[0.0, 0.0, -half[2]],
                              physicsClientId=client)


@dataclass(frozen=True)
class WorldConfig:
    """Simulation settings.

    The defaults are issue 15's, chosen on ``dhm-assess bench`` (M50, 5 s: quiet stance and a
    reach, controller running; M95 alike) against the reference settings (:meth:`reference`),
    docs/control.md "Physics". Per control period, physics 2.28 ms -> 1.00 ms (thread CPU
    time, best of 3, same process), with hand RMS error 0.215 -> 0.213 mm, CoM drift 0.443 ->
    0.436 mm and sole displacement 0.428 -> 0.034 mm. Nearly all of the contact cost is in
    setting up each contact point's three solver rows over the 44-link chain, so the levers
    are the number of contact points and of sub-steps, not the iterations.

    Attributes:
        ground_friction: Coulomb friction coefficient of the ground [-].
        control_dt_s: Control period [s] (seed 001: 10 ms).
        physics_substeps: PyBullet steps per control period. 4 steps of 2.5 ms. Measured with
            the other defaults: 3 steps give hand RMS 0.221 mm, 2 steps 0.245 mm (0.62 ms of
            physics), 1 step 0.344 mm, against the reference's 0.215 mm, so 4 stay. Against
            the ground plane 2 steps let the soles slide 3.3 mm and 1 step failed the
            feedforward QP within a second (the plane's contact manifold, below).
        solver_iterations: PyBullet constraint solver iterations per step. PyBullet's default
            50: with 30 the soles creep 0.09 mm more in 5 s, with 20 the feet creep (2.3 mm
            in 10 s of quiet stance, M95, SI solver) because static friction is not
            converged. With the PGS solver the iterations cost little (1 instead of 50: 0.79
            against 0.87 ms per period), so 50 stay.
        gravity_m_s2: Gravity magnitude, along -z [m/s^2].
        internal_substeps: Let one ``stepSimulation`` call make the sub-steps (PyBullet's
            ``numSubSteps``) while no load acts on the body: the torques then last all the
            sub-steps, the same trajectory bit for bit as sending them before each (measured)
            for one Python round trip instead of four. With loads the sub-steps stay explicit,
            as a virtual spring's force follows the hand between them.
        constraint_solver: PyBullet's constraint solver: ``"si"`` (sequential impulse, its
            default), ``"pgs"`` (MLCP, projected Gauss-Seidel) or ``"dantzig"`` (MLCP,
            Dantzig). PGS: physics 1.41 -> 1.00 ms per period against SI, the same figures;
            Dantzig 1.42 ms.
        ground_links: Which body links may touch the ground: ``"all"``, or ``"soles"``: the
            two rear-foot boxes only, whose bottom faces are the sole rectangles (heel to
            MTP) of the controller's contact model (``dhm.control.contacts``, four corners per
            sole). The toes then carry no load, as the controller assumes; with the default
            posture hold they stay within 0.2 mm of the ground. Halves the contact points
            (16 -> 8); arms and hands still touch the workstation.
        ground_shape: ``"plane"`` (an infinite plane) or ``"box"`` (a 40 m x 40 m slab,
            ``GROUND_BOX_HALF_EXTENTS_M``, top face at z = 0). Against the plane, Bullet
            builds each box's contact manifold one point per step by perturbation: 4 to 14
            points in all, at times two per sole, and the soles jump 0.43 mm when the body is
            placed. Box on box gives the four corners of each sole every step (8 points) and
            0.03 mm.
    """

    ground_friction: float = 0.8
    control_dt_s: float = 0.01
    physics_substeps: int = 4
    solver_iterations: int = 50
    gravity_m_s2: float = 9.81
    internal_substeps: bool = True
    constraint_solver: Literal["si", "pgs", "dantzig"] = "pgs"
    ground_links: Literal["all", "soles"] = "soles"
    ground_shape: Literal["plane", "box"] = "box"

    @classmethod
    def reference(cls) -> WorldConfig:
        """The physics settings before issue 15 (the benchmark's reference)."""
        return cls(physics_substeps=4, solver_iterations=50, internal_substeps=False,
                   constraint_solver="si", ground_links="all", ground_shape="plane")

    def __post_init__(self) -> None:
        if not self.ground_friction > 0.0:
            raise InputError(f"ground_friction must be positive, got {self.ground_friction}")
        if not self.control_dt_s > 0.0 or self.physics_substeps < 1:
            raise InputError("control_dt_s must be positive and physics_substeps at least 1, got "
                             f"{self.control_dt_s} and {self.physics_substeps}")

    @property
    def physics_dt_s(self) -> float:
        """PyBullet time step [s]."""
        return self.control_dt_s / self.physics_substeps


def configure_engine(config: WorldConfig, client: int) -> None:
    """Set the time step, solver iterations and solver type of a PyBullet client."""
    with _stdout_silenced():  # PyBullet prints the solver it switches to on stdout
        pb.setPhysicsEngineParameter(
            fixedTimeStep=config.physics_dt_s, numSolverIterations=config.solver_iterations,
            constraintSolverType=_SOLVER_TYPES[config.constraint_solver], numSubSteps=0,
            physicsClientId=client)
