"""The standard benchmark: 5 s on the M50 body, quiet stance then a reach (``dhm-assess bench``).

Measures the real-time factor of the whole control loop (simulated seconds per wall second)
and where the time goes. The seed ran at 0.67 (1.5 x slower than real time, 2010 Xeon).

Side by side (issue 15): the same task runs with today's settings and with the reference ones
(the formulation and physics before issue 15: ``ControllerConfig.reference()``,
``WorldConfig.reference()``), alternately and in the same process, so that the speed-up does
not depend on the machine or on what else it runs. Each is run ``repeats`` times and its
fastest run is kept (the figures other than timings are deterministic); the process CPU time
gives a second real-time factor, less sensitive to other processes on a shared machine.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from dhm.body import Skeleton, build_skeleton, subject_from_percentile
from dhm.control.controller import ControllerConfig
from dhm.control.posture import reach_posture
from dhm.planning import movement_time, plan_hand_trajectory
from dhm.sim.runner import MotionPlan, PoseTargets, run
from dhm.sim.setup import set_up_simulation
from dhm.sim.world import WorldConfig

DURATION_S = 5.0
QUIET_S = 1.0
#: Reach target: 0.4 m in front of the body, at table height (0.53 x stature), in line with
#: the resting hand; the insert is a 6 cm cube (Fitts 3D, docs/planning.md).
REACH_FORWARD_M = 0.4
TABLE_HEIGHT_PER_STATURE = 0.53
INSERT_SIZE_M = 0.06
#: Runs of each formulation; the fastest is kept.
REPEATS = 2
SOLES = ("r_sole", "l_sole")
#: The contacts engage during the first periods after the body is placed (the soles move by
#: about 0.4 mm against the plane then); creep is measured from the end of this time [s].
ENGAGE_S = 0.1


@dataclass(frozen=True)
class BenchRun:
    """Figures of one formulation's run.

    Attributes:
        nv: Velocity dof of the body.
        reach_duration_s: Fitts duration of the reach [s].
        realtime_factor: Simulated seconds per wall second of the whole loop.
        cpu_realtime_factor: Simulated seconds per second of process CPU time.
        steps: Control periods simulated.
        timings_ms: Mean wall time per control period [ms] of "dynamics", "feedforward_qp",
            "feedback_qp", "physics" and "total_per_step".
        hand_rms_error_m: RMS hand position error over the run [m].
        com_drift_m: Largest horizontal CoM distance from its reference [m].
        sole_slip_m: Largest displacement of a sole (PyBullet) from its start [m].
        sole_creep_m: Largest displacement of a sole from where it was after ``ENGAGE_S``,
            once the contacts have engaged [m].
        final_hand_error_m: Hand distance to the target at the end [m].
    """

    nv: int
    reach_duration_s: float
    realtime_factor: float
    cpu_realtime_factor: float
    steps: int
    timings_ms: dict[str, float]
    hand_rms_error_m: float
    com_drift_m: float
    sole_slip_m: float
    final_hand_error_m: float
    sole_creep_m: float = 0.0

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready figures."""
        return {
            "nv": self.nv, "reach_duration_s": self.reach_duration_s,
            "realtime_factor": self.realtime_factor,
            "cpu_realtime_factor": self.cpu_realtime_factor, "steps": self.steps,
            "timings_ms": self.timings_ms, "hand_rms_error_m": self.hand_rms_error_m,
            "com_drift_m": self.com_drift_m, "sole_slip_m": self.sole_slip_m,
            "sole_creep_m": self.sole_creep_m,
            "final_hand_error_m": self.final_hand_error_m,
        }


@dataclass(frozen=True)
class BenchResult:
    """Benchmark figures: today's run, and the reference's when it ran.

    Attributes:
        current: Today's settings.
        reference: The reference settings (None when not run).
    """

    current: BenchRun
    reference: BenchRun | None = None

    @property
    def nv(self) -> int:
        """Velocity dof of the body."""
        return self.current.nv

    @property
    def reach_duration_s(self) -> float:
        """Fitts duration of the reach [s]."""
        return self.current.reach_duration_s

    @property
    def realtime_factor(self) -> float:
        """Today's real-time factor."""
        return self.current.realtime_factor

    @property
    def steps(self) -> int:
        """Control periods simulated."""
        return self.current.steps

    @property
    def timings_ms(self) -> dict[str, float]:
        """Today's mean wall time per control period by part [ms]."""
        return self.current.timings_ms

    @property
    def hand_rms_error_m(self) -> float:
        """Today's RMS hand error [m]."""
        return self.current.hand_rms_error_m

    @property
    def com_drift_m(self) -> float:
        """Today's largest CoM drift [m]."""
        return self.current.com_drift_m

    @property
    def final_hand_error_m(self) -> float:
        """Today's final hand error [m]."""
        return self.current.final_hand_error_m

    @property
    def speedup_vs_reference(self) -> float | None:
        """Ratio of the real-time factors, today's over the reference's (same process)."""
        if self.reference is None:
            return None
        return self.current.realtime_factor / self.reference.realtime_factor

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready figures: today's at the top level, the reference's under "reference"."""
        out = self.current.as_dict()
        if self.reference is not None:
            out["reference"] = self.reference.as_dict()
            out["speedup_vs_reference"] = self.speedup_vs_reference
            out["cpu_speedup_vs_reference"] = (self.current.cpu_realtime_factor
                                               / self.reference.cpu_realtime_factor)
        return out


def run_once(skeleton: Skeleton, controller_config: ControllerConfig,
             world_config: WorldConfig, duration_s: float = DURATION_S
             ) -> BenchRun:
    """The standard task once with these settings, measured."""
    with (tempfile.TemporaryDirectory(prefix="dhm-bench-") as tmp,
          set_up_simulation(skeleton, Path(tmp), controller_config,
                            world_config=world_config) as sim):
        stand, controller = sim.stand, sim.controller
        start = stand.frame_positions_m["r_palm"]
        target = np.array([REACH_FORWARD_M, start[1],
                           TABLE_HEIGHT_PER_STATURE * skeleton.subject.stature_m])
        goal = reach_posture(sim.urdf, skeleton, target, start=stand)
        a, b = PoseTargets.of(controller, stand.q), PoseTargets.of(controller, goal.q)
        s0 = controller.state(stand.q, np.zeros(controller.model.nv)).frames["r_palm"]
        s1 = controller.state(goal.q, np.zeros(controller.model.nv)).frames["r_palm"]
        reach_s = movement_time(float(np.linalg.norm(target - start)), INSERT_SIZE_M,
                                INSERT_SIZE_M, INSERT_SIZE_M, 0.0)
        hand = plan_hand_trajectory([s0.position_m, s1.position_m],
                                    [s0.rotation, s1.rotation], reach_s)
        # The soles are read after every period (inside the timed loop, for both settings).
        soles = [np.array([sim.world.frame_position_m(s) for s in SOLES])]

        def sole_slip(_k: int, _step: object) -> None:
            soles.append(np.array([sim.world.frame_position_m(s) for s in SOLES]))

        cpu0 = time.process_time()
        trace = run(sim.world, controller, duration_s,
                    (MotionPlan(a, b, hand, QUIET_S, reach_s),), record_contacts=False,
                    after_step=sole_slip)
        cpu_s = time.process_time() - cpu0
    return BenchRun(
        nv=controller.model.nv,
        reach_duration_s=reach_s,
        realtime_factor=duration_s / trace.wall_s,
        cpu_realtime_factor=duration_s / cpu_s,
        steps=len(trace.time_s),
        timings_ms={k: float(np.mean(v)) for k, v in trace.timings_ms.items()},
        hand_rms_error_m=float(np.sqrt(np.mean(trace.hand_error_m**2))),
        com_drift_m=float(trace.com_drift_m.max()),
        sole_slip_m=float(np.abs(np.array(soles[1:]) - soles[0]).max()),
        final_hand_error_m=float(np.linalg.norm(trace.hand_m[-1] - target)),
        sole_creep_m=_creep_m(np.array(soles[1:]), round(ENGAGE_S / world_config.control_dt_s)),
    )


def _creep_m(soles_m: np.ndarray, engaged: int) -> float:
    """Largest sole displacement after period ``engaged`` from where it was then [m]."""
    later = soles_m[max(engaged - 1, 0):]
    return float(np.abs(later - later[0]).max()) if len(later) else 0.0


def run_benchmark(solver: str = ControllerConfig.solver, duration_s: float = DURATION_S,
                  repeats: int = REPEATS, with_reference: bool = True) -> BenchResult:
    """Run the standard task with today's settings and the reference's, alternately.

    Args:
        solver: qpsolvers backend of both QPs (both formulations).
        duration_s: Simulated time per run [s].
        repeats: Runs of each formulation; the one with the highest real-time factor is kept.
        with_reference: Run the reference too.
    """
    skeleton = build_skeleton(subject_from_percentile("male", 50))
    settings = [("current", ControllerConfig(solver=solver), WorldConfig())]
    if with_reference:
        settings.append(("reference", ControllerConfig.reference(solver),
                         WorldConfig.reference()))
    best: dict[str, BenchRun] = {}
    for _ in range(max(1, repeats)):
        for name, controller_config, world_config in settings:
            figures = run_once(skeleton, controller_config, world_config, duration_s)
            if name not in best or figures.realtime_factor > best[name].realtime_factor:
                best[name] = figures
    return BenchResult(best["current"], best.get("reference"))
