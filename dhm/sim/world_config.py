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
    """File descriptor 1 sent to /dev/null meanwhile (C ``printf`` included, flushed first).

    Without a file descriptor 1 to save (a closed stdout), nothing is redirected.
    """
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:
        yield
        return
    libc = ctypes.CDLL(None)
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

    The defaults are issue 15's, chosen on the ``dhm-assess bench`` task (M50, 5 s: quiet
    stance and a reach) against the reference settings (:meth:`reference`), docs/control.md
    "Physics". ``World.step`` alone, replaying the bench's torques (best of 6, same process):
    2.47 ms per period with the reference settings, 1.10 ms with these; closed loop, hand RMS
    error 0.2153 -> 0.2152 mm, CoM drift 0.443 -> 0.441 mm, sole creep once the contacts have
    engaged 0.064 -> 0.038 mm (M95: 0.080 -> 0.032 mm). Most of the contact cost is setting up
    each contact point's solver rows over the 44-link chain, so the levers are the number of
    contact points and of sub-steps more than the iterations.

    Attributes:
        ground_friction: Coulomb friction coefficient of the ground [-].
        control_dt_s: Control period [s] (seed 001: 10 ms).
        physics_substeps: PyBullet steps per control period. 4 steps of 2.5 ms. With 2 the
            soles slide 3.3 mm on the bench (most of it as the contacts engage) in the
            reference world and the feedforward QP fails at 0.04 s in today's; with 1 it
            fails within a second. On the box ground 2 steps hold the soles (0.1 mm) but the
            hand tracks worse (RMS 0.245 mm against 0.213 with 4; 3 steps: 0.221), so 4 stay.
        solver_iterations: PyBullet constraint solver iterations per step. PyBullet's default
            50: with 30 the soles move 0.03 mm more in 5 s, with 20 the feet creep (2.3 mm
            in 10 s of quiet stance, M95, SI solver) because static friction is not
            converged. With the PGS solver the iterations cost little (0.87 ms per period
            with 30, 0.91 with 50).
        gravity_m_s2: Gravity magnitude, along -z [m/s^2].
        internal_substeps: Let one ``stepSimulation`` call make the sub-steps (PyBullet's
            ``numSubSteps``) while no load acts on the body: the torques then last all the
            sub-steps, the same trajectory bit for bit as sending them before each (measured)
            for one Python round trip instead of four. With loads the sub-steps stay explicit,
            as a virtual spring's force follows the hand between them.
        constraint_solver: PyBullet's constraint solver: ``"si"`` (sequential impulse, its
            default), ``"pgs"`` (MLCP, projected Gauss-Seidel) or ``"dantzig"`` (MLCP,
            Dantzig). SI stays: PGS is faster (0.91 against 1.10 ms per period, the same
            bench figures) but with 50 iterations it left the overhead-panel scenario's
            feedforward QP infeasible at t = 14.14 s (with 100 it passes: not converged), and
            it bounds each friction direction separately (a pyramid around the cone, so a
            saturated contact reads up to mu sqrt(2)). Dantzig is no faster than SI.
        ground_links: Which body links may touch the ground: ``"all"``, or ``"soles"``: the
            two rear-foot boxes only, whose bottom faces are the sole rectangles (heel to
            MTP) of the controller's contact model (``dhm.control.contacts``, four corners per
            sole). The toes then carry no load, as the controller assumes, and sink no deeper
            than with their own contacts (0.8 mm while the contacts engage, 0.02 mm after). 8
            contact points instead of 14 once engaged: 2.36 -> 1.10 ms per period (SI; PGS
            2.21 -> 0.91). Arms and hands still touch the workstation. Not the default: with
            it the shipped overhead-panel cycle's fifth learning trial failed (feedforward QP
            infeasible at t = 14.62 s, in its last return; it runs five trials with "all").
        ground_shape: ``"plane"`` (infinite) or ``"box"`` (a 40 m x 40 m slab,
            ``GROUND_BOX_HALF_EXTENTS_M``, top face at z = 0). Measured with PGS: the box
            costs the same, gives the 8 sole corners from the first step and no 0.4 mm move
            when the body is placed, but its persistent corner contacts wind up internal
            friction forces under the reaching foot until a lightly loaded corner saturates
            (the free-hand learning experiment's balance check fails), so the plane stays.
    """

    ground_friction: float = 0.8
    control_dt_s: float = 0.01
    physics_substeps: int = 4
    solver_iterations: int = 50
    gravity_m_s2: float = 9.81
    internal_substeps: bool = True
    constraint_solver: Literal["si", "pgs", "dantzig"] = "si"
    ground_links: Literal["all", "soles"] = "all"
    ground_shape: Literal["plane", "box"] = "plane"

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
        for name, allowed in (("constraint_solver", tuple(_SOLVER_TYPES)),
                              ("ground_links", ("all", "soles")),
                              ("ground_shape", ("plane", "box"))):
            if getattr(self, name) not in allowed:
                raise InputError(f"{name} must be one of {', '.join(allowed)}, got "
                                 f"{getattr(self, name)!r}")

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
