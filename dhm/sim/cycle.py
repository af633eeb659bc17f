"""A simulated work cycle: plan its actions, then run its learning trials.

``dhm-assess FILE`` runs it (``dhm.assess``); docs/assessment.md gives the shipped cycles'
learning errors and the known limits.

From a cycle description (``dhm.sim.cycle_spec``: operator, workstation, inserts, the hands'
actions) the planner (``dhm.sim.cycle_planner``) builds the whole movement of one cycle, and
this module runs it with the learning controller for the configured number of trials; the last
trial is the converged behaviour that ergonomics reads.

Two-handed cycles run their actions one after the other in the listed order: while one hand
acts, the other holds its place (and whatever it carries), as when one hand brings a part
and the other clips it. Every posture is then solved with the other palm held at its pose,
and the controller tracks both palms (its second hand task and the stacked learning chain,
``dhm.control.controller``).

- Timing: a Hick-Hyman reaction time (seed 001 eq. 17; n = the number of inserts to choose
  from) before the first action; the actions' own timing is the planner's.
- Inserts: each is a rigid box in PyBullet (its size and mass), waiting fixed at its pick
  position; from the grasp to the release it is attached to the hand (seed 001 §10), and then
  it stays seated where the hand left it. The part does not collide with the panel: the clip's
  spring stands for that contact (``dhm.sim.cycle_loads``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dhm.body import Skeleton, build_skeleton
from dhm.control.controller import (
    ControllerConfig,
    WholeBodyController,
    hand_chain,
    two_hand_chain,
)
from dhm.control.posture import RELAXED_ELBOW_FLEXION_RAD
from dhm.control.trunk_floor import TRUNK_FLOOR_RAD
from dhm.errors import InputError
from dhm.planning import reaction_time
from dhm.sim.controller_overrides import configure_controller
from dhm.sim.cycle_loads import CycleLoads
from dhm.sim.cycle_paths import FIRST_VIA_MIN_FRACTION, HAND_CLEARANCE_M, clearing_path
from dhm.sim.cycle_planner import CyclePlan, CyclePlanner, Segment
from dhm.sim.cycle_spec import (
    ACTIONS,
    ActionSpec,
    BoxSpec,
    CycleSpec,
    InsertSpec,
    MeshSpec,
    palm_frame,
)
from dhm.sim.setup import set_up_simulation
from dhm.sim.trials import LearningHistory, Phase, run_trials
from dhm.sim.world import World

__all__ = [
    "ACTIONS", "FIRST_VIA_MIN_FRACTION", "HAND_CLEARANCE_M", "ActionSpec", "BoxSpec", "CycleRun",
    "CycleSpec", "InsertSpec", "MeshSpec", "Segment", "clearing_path", "configure_controller",
    "palm_frame", "simulate_cycle",
]

#: Posture weight multiplier of the idle arm's joints.
IDLE_ARM_WEIGHT = 30.0
#: Smallest simulated insert mass [kg]: a scenario may give 0 (nothing to carry), but PyBullet
#: makes a massless body static, which held would anchor the hand.
MIN_PART_MASS_KG = 1e-3


@dataclass
class CycleRun:
    """A simulated cycle.

    Attributes:
        spec: What was simulated.
        skeleton: The operator's body.
        urdf: The body's URDF (in the work folder).
        segments: The actions in time.
        history: The learning trials; ``history.last_trace`` is the assessed one.
        controller: The controller (its model gives joint names and frames).
        reaction_s: Reaction time before the first action [s].
    """

    spec: CycleSpec
    skeleton: Skeleton
    urdf: Path
    segments: list[Segment]
    history: LearningHistory
    controller: WholeBodyController
    reaction_s: float

    @property
    def simulated_s(self) -> float:
        """Simulated duration of one cycle's actions [s]."""
        return self.history.duration_s


def cycle_controller_config(spec: CycleSpec) -> ControllerConfig:
    """The controller settings of a cycle: its palms, its learned chain, its overrides."""
    frames = spec.palm_frames
    rho = hand_chain(frames[0][0]) if len(frames) == 1 else two_hand_chain()
    second = frames[1] if len(frames) > 1 else None
    # The trunk is kept from inclining back in the simulation too (not only in the
    # references): a returning hand once extended the spine to -3.8 deg (measured).
    return configure_controller(ControllerConfig(hand_frame=frames[0],
                                                 second_hand_frame=second, rho_joints=rho,
                                                 trunk_floor_rad=TRUNK_FLOOR_RAD),
                                spec.controller)


def _hold_idle_arm(controller: WholeBodyController, frames: tuple[str, ...]) -> None:
    # The idle arm is held firmly: with the posture task's light default weight it swings
    # forward as the trunk leans and strikes the table (measured). A second working hand is
    # held by its own hand task instead.
    if len(frames) > 1:
        return
    idle = controller.skeleton.arm_joint_names("l" if frames[0][0] == "r" else "r")
    names = list(controller.model.names)[2:]
    controller.posture_task.joint_weights = np.array(
        [IDLE_ARM_WEIGHT if n in idle else 1.0 for n in names])


def _add_workstation(spec: CycleSpec, ids: dict[str, int]) -> Callable[[World], None]:
    def add(world: World) -> None:
        for box in spec.boxes:
            ids[box.name] = world.add_box(box.center_m, tuple(0.5 * s for s in box.size_m),
                                          rpy_deg=box.rpy_deg)
        for mesh in spec.meshes:
            ids[mesh.name] = world.add_mesh(mesh.path, mesh.position_m, rpy_deg=mesh.rpy_deg,
                                            scale=mesh.scale)
    return add


def simulate_cycle(spec: CycleSpec, work_dir: Path,
                   progress: Callable[[int, int], None] | None = None) -> CycleRun:
    """Plan and simulate the cycle's learning trials.

    Args:
        spec: The cycle.
        work_dir: Folder for the body model files.
        progress: Called with (trial, trials) after each learning trial.

    Raises:
        InputError: The actions are inconsistent (an unknown insert, no action).
        ReachError: A hand target is out of the operator's reach.
        SimulationError: The simulation failed.
    """
    if not spec.actions:
        raise InputError("the cycle has no action for the working hand")
    frames = spec.palm_frames
    skeleton = build_skeleton(spec.subject)
    ids: dict[str, int] = {}
    # Relaxed arms (elbows slightly flexed): lifting the hand from a straight hanging arm is
    # singular for the controller.
    with set_up_simulation(skeleton, work_dir, cycle_controller_config(spec),
                           elbow_flexion_rad=RELAXED_ELBOW_FLEXION_RAD,
                           fixtures=_add_workstation(spec, ids),
                           configure=lambda c: _hold_idle_arm(c, frames)) as sim:
        reaction_s = reaction_time(max(1, len(spec.inserts)))
        plan: CyclePlan = CyclePlanner(spec, skeleton, sim.urdf, sim.controller, sim.stand,
                                       reaction_s).plan()
        panel = (ids[spec.panel],) if spec.panel in ids else ()
        for insert in spec.inserts.values():
            sim.world.add_part(insert.name, (0.5 * insert.size_m,) * 3,
                               max(insert.mass_kg, MIN_PART_MASS_KG), insert.pick_position_m,
                               ignore=panel)
        sim.settle(sim.stand.q)
        history = run_trials(sim.world, sim.controller, plan.motions, sim.stand.q,
                             (Phase("cycle", spec.learning_iterations),), spec.gains,
                             duration_s=plan.duration_s,
                             schedule=CycleLoads(frames, spec.inserts, plan.held, plan.clips),
                             progress=progress)
    return CycleRun(spec, skeleton, sim.urdf, list(plan.segments), history, sim.controller,
                    reaction_s)
