"""Arm-only study sub-mode: a two-link human arm with AMC, iLQR and OSC (seed 000).

The core (model, tasks, controllers, metrics, simulation) is re-exported here; the study entry
points that read scenario files and write outputs are in :mod:`dhm.arm.study`
(``run_arm_file``, ``is_arm_file``), kept out of this import so that ``import dhm.arm`` does not
load matplotlib or reportlab.
"""

from dhm.arm.controllers import (
    AmcController,
    AmcGains,
    AmcTerms,
    ArmController,
    FusedRun,
    OscController,
    OscGains,
    amc_terms,
    osc_torque,
)
from dhm.arm.ilqr import (
    IlqrController,
    IlqrOptions,
    IlqrPlan,
    IlqrResult,
    IlqrSettings,
    LinearDynamics,
    QuadraticCost,
    solve_ilqr,
    solve_ilqr_fast,
)
from dhm.arm.metrics import error_rate_zeta, hand_errors_m, travelled_distance_m
from dhm.arm.model import SEED_TABLE_I, ArmParameters, TwoLinkArm
from dhm.arm.simulate import ArmRun, simulate
from dhm.arm.tasks import (
    CONTROL_PERIOD_S,
    STAR_VERTICES,
    TASK_NAMES,
    ArmTask,
    circle_task,
    reach8_task,
    star_task,
    static_task,
)

__all__ = [
    "CONTROL_PERIOD_S",
    "SEED_TABLE_I",
    "STAR_VERTICES",
    "TASK_NAMES",
    "AmcController",
    "AmcGains",
    "AmcTerms",
    "ArmController",
    "FusedRun",
    "ArmParameters",
    "ArmRun",
    "ArmTask",
    "IlqrController",
    "IlqrOptions",
    "IlqrPlan",
    "IlqrResult",
    "IlqrSettings",
    "LinearDynamics",
    "OscController",
    "OscGains",
    "QuadraticCost",
    "TwoLinkArm",
    "amc_terms",
    "circle_task",
    "error_rate_zeta",
    "hand_errors_m",
    "osc_torque",
    "reach8_task",
    "simulate",
    "solve_ilqr",
    "solve_ilqr_fast",
    "star_task",
    "static_task",
    "travelled_distance_m",
]
