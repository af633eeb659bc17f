"""Full runs of the arm study (seed 000): ``.venv/bin/python benchmarks/bench_arm.py [--docs]``.

Runs the three shipped scenarios in full through :func:`dhm.arm.study.run_arm_file` (outputs in
``reports/arm_<task>/``), then the variants that ``docs/validation/arm.md`` reports: OSC with
kp = 81 (the other reading of seed 000 eq. 18), the vertical plane with gravity, the AMC's beta,
and the iLQR's horizon, iteration budget and tolerance against zeta and run time. Prints
Markdown tables. With ``--docs`` the figures are also copied to ``docs/img/arm_*.png``. Run
times depend on the machine; nothing here is a test.

First, in the same process (so the ratio does not depend on the machine): the iLQR's fast mode
(the default) against the reference mode (``IlqrSettings(reference=True)``, the algorithm and
implementation before issue 15) on the full tasks, with both zetas and the speed-up, and the
AMC's closed-loop real-time factor (simulated s / wall s, plant included, best of 5), compiled
by numba and, for comparison, interpreted (``DHM_NO_NUMBA=1``, best of 3).
``--quick`` prints only that.
"""

from __future__ import annotations

import argparse
import os
import platform
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np

from dhm.arm import (
    AmcController,
    AmcGains,
    ArmParameters,
    IlqrController,
    IlqrOptions,
    IlqrSettings,
    OscController,
    OscGains,
    TwoLinkArm,
    reach8_task,
    simulate,
)
from dhm.arm.closed_loop import compiled_amc_loop
from dhm.arm.report import adaptation_comparison_png
from dhm.arm.study import ArmScenario, load_arm_file, run_arm_scenario, write_study_outputs
from dhm.errors import SimulationError

ROOT = Path(__file__).resolve().parents[1]
TASKS = ("reach8", "circle", "star")


def energy_drift() -> float:
    """Relative energy drift over 1 s with zero torque (the integrator check)."""
    arm = TwoLinkArm()
    state = (0.4, 1.1, 3.0, -4.0)
    e0 = float(arm.energy_j(state[:2], state[2:]))
    for _ in range(100):
        state = arm.rk4_scalar(state, 0.0, 0.0, 0.01, 10)
    return abs(float(arm.energy_j(state[:2], state[2:])) - e0) / e0


def compare_ilqr_and_amc() -> None:
    """Compare the iLQR modes (wall time, zeta, ratio); the AMC's real-time factor."""
    print("## iLQR: fast mode (default) vs reference mode, full tasks, same process")
    print("| task | RT reference [s] | RT fast [s] | speed-up | zeta reference | zeta fast | "
          "zeta change | passes/step ref | passes/step fast |")
    print("|---|---|---|---|---|---|---|---|---|")
    speedups = []
    for task_name in TASKS:
        scenario = load_arm_file(ROOT / "scenarios" / f"arm_{task_name}.yaml")
        ref = simulate(scenario.arm, scenario.task,
                       IlqrController(replace(scenario.ilqr, reference=True)),
                       substeps=scenario.substeps)
        fast = simulate(scenario.arm, scenario.task, IlqrController(scenario.ilqr),
                        substeps=scenario.substeps)
        speedups.append(ref.rt_s / fast.rt_s)
        print(f"| {task_name} | {ref.rt_s:.2f} | {fast.rt_s:.2f} | {speedups[-1]:.1f} | "
              f"{ref.zeta:.6g} | {fast.zeta:.6g} | {100.0 * (fast.zeta / ref.zeta - 1.0):+.2f} % |"
              f" {np.mean(ref.traces['iterations']):.2f} | "
              f"{np.mean(fast.traces['iterations']):.2f} |")
    print(f"\nminimum iLQR speed-up: {min(speedups):.1f}\n")
    print("## AMC closed loop (plant included): real-time factor, best of 5")
    print(f"compiled loop: {amc_backend()}")
    print("| task | sim time [s] | wall compiled [s] | per step [us] | real-time factor | "
          "interpreted fallback [s] | its real-time factor |")
    print("|---|---|---|---|---|---|---|")
    factors = []
    for task_name in TASKS:
        scenario = load_arm_file(ROOT / "scenarios" / f"arm_{task_name}.yaml")
        wall = amc_wall_s(scenario, 5)
        os.environ["DHM_NO_NUMBA"] = "1"
        try:
            fallback = amc_wall_s(scenario, 3)
        finally:
            del os.environ["DHM_NO_NUMBA"]
        duration = scenario.task.duration_s
        factors.append(duration / wall)
        print(f"| {task_name} | {duration:g} | {wall:.5f} | "
              f"{1e6 * wall / scenario.task.n_steps:.2f} | {factors[-1]:.0f} | "
              f"{fallback:.4f} | {duration / fallback:.0f} |")
    print(f"\nminimum AMC real-time factor: {min(factors):.0f}\n")


def amc_backend() -> str:
    """Which AMC loop runs: numba's compiled one (with its version) or the interpreted one."""
    if compiled_amc_loop() is None:
        return "no (numba missing or DHM_NO_NUMBA set): interpreted"
    import numba

    return f"yes, numba {numba.__version__}"


def amc_wall_s(scenario: ArmScenario, repeats: int) -> float:
    """Best wall time of ``repeats`` AMC closed-loop runs of ``scenario`` [s]."""
    controller = AmcController(scenario.amc)
    return min(simulate(scenario.arm, scenario.task, controller,
                        substeps=scenario.substeps).rt_s for _ in range(repeats))


def replan_sweep() -> None:
    """Print the fast mode's zeta against its re-plan interval, on the three full tasks."""
    print("\n## iLQR fast mode: re-plan interval (zeta change against the reference mode)")
    print("| task | " + " | ".join(f"N = {n}" for n in (1, 2, 3, 5, 10)) + " |")
    print("|---|---|---|---|---|---|")
    for task_name in TASKS:
        scenario = load_arm_file(ROOT / "scenarios" / f"arm_{task_name}.yaml")
        ref = simulate(scenario.arm, scenario.task,
                       IlqrController(replace(scenario.ilqr, reference=True)),
                       substeps=scenario.substeps)
        row = []
        for n in (1, 2, 3, 5, 10):
            run = simulate(scenario.arm, scenario.task,
                           IlqrController(replace(scenario.ilqr, replan_steps=n)),
                           substeps=scenario.substeps)
            row.append(f"{100.0 * (run.zeta / ref.zeta - 1.0):+.2f} % ({run.rt_s:.2f} s)")
        print(f"| {task_name} | " + " | ".join(row) + " |")


def main() -> None:
    """Run everything and print the tables."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--docs", action="store_true", help="copy figures to docs/img")
    parser.add_argument("--no-sweep", action="store_true", help="skip the iLQR sweeps")
    parser.add_argument("--quick", action="store_true",
                        help="only the iLQR fast-vs-reference table and the AMC real-time factor")
    args = parser.parse_args()
    print(f"# {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    print(f"energy drift over 1 s, zero torque: {energy_drift():.2e}\n")
    compare_ilqr_and_amc()
    if args.quick:
        return

    results = {}
    print("| task | controller | zeta | RT [s] | mean error [mm] | max error [mm] | "
          "max abs tau [N m] | RMS dtau0/dt [N m/s] |")
    print("|---|---|---|---|---|---|---|---|")
    for task in TASKS:
        scenario = load_arm_file(ROOT / "scenarios" / f"arm_{task}.yaml")
        result = run_arm_scenario(scenario)
        write_study_outputs(result, ROOT / "reports" / f"arm_{task}")
        results[task] = result
        for name, c in result.summary["controllers"].items():
            print(f"| {task} | {name} | {c['zeta']:.3g} | {c['rt_s']:.3f} | "
                  f"{1e3 * c['mean_error_m']:.2f} | {1e3 * c['max_error_m']:.2f} | "
                  f"{c['max_abs_tau_nm']:.2f} | {c['rms_shoulder_torque_rate_nm_s']:.2f} |")
        # The other reading of eq. 18: kv = 9, so kp = 81.
        run = simulate(scenario.arm, scenario.task, OscController(OscGains(kp=81.0)))
        print(f"| {task} | osc kp=81 | {run.zeta:.3g} | {run.rt_s:.3f} | "
              f"{1e3 * np.mean(run.errors_m):.2f} | {1e3 * np.max(run.errors_m):.2f} |")
    if args.docs:
        for task in TASKS:
            shutil.copyfile(ROOT / "reports" / f"arm_{task}" / f"arm_{task}.png",
                            ROOT / "docs" / "img" / f"arm_{task}.png")
        amc_circle, amc_star = results["circle"].runs[0], results["star"].runs[0]
        png = adaptation_comparison_png(amc_circle, amc_star,
                                        "AMC adaptation: star (red) vs circle (magenta dashed),"
                                        " like seed 000 Fig. 4 C-E")
        (ROOT / "docs" / "img" / "arm_star_vs_circle.png").write_bytes(png)

    print("\n## vertical plane (gravity 9.81 m/s^2), reach8")
    arm_g = TwoLinkArm(ArmParameters(gravity_m_s2=9.81))
    task_g = reach8_task(arm_g)
    for controller in (AmcController(), IlqrController(), OscController(),
                       OscController(OscGains(kp=81.0))):
        run = simulate(arm_g, task_g, controller)
        print(f"| {controller.name} | {run.zeta:.5f} | {run.rt_s:.3f} | "
              f"{1e3 * np.max(run.errors_m):.2f} |")

    print("\n## AMC beta")
    for task in TASKS:
        scenario = results[task].scenario
        row = []
        for beta in (0.0, 0.01, 0.05, 0.1, 0.2):
            try:
                run = simulate(scenario.arm, scenario.task, AmcController(AmcGains(beta=beta)))
            except SimulationError as exc:
                row.append(f"diverged ({str(exc).split('t = ')[1].split(' s')[0]} s)")
                continue
            row.append(f"{run.zeta:.5f}")
        print(f"| {task} | " + " | ".join(row) + " |")

    if args.no_sweep:
        return
    replan_sweep()
    reference_sweep(results["reach8"].scenario)


def reference_sweep(scenario: ArmScenario) -> None:
    """The reference mode's horizon, iteration budget and tolerance on reach8."""
    print("\n## iLQR sweep on reach8 (8 s), reference mode")
    print("| horizon | max it | tolerance | zeta | RT [s] | mean it |")
    print("|---|---|---|---|---|---|")
    base = IlqrSettings(reference=True)
    variants = [
        base,
        replace(base, horizon_steps=10),
        replace(base, horizon_steps=25),
        replace(base, horizon_steps=100),
        replace(base, options=IlqrOptions(max_iterations=1)),
        replace(base, options=IlqrOptions(max_iterations=3)),
        replace(base, options=IlqrOptions(tolerance=1e-2)),
        replace(base, options=IlqrOptions(tolerance=1e-6)),
    ]
    for settings in variants:
        run = simulate(scenario.arm, scenario.task, IlqrController(settings))
        print(f"| {settings.horizon_steps} | {settings.options.max_iterations} | "
              f"{settings.options.tolerance:g} | {run.zeta:.5f} | {run.rt_s:.2f} | "
              f"{np.nanmean(run.traces['iterations']):.2f} |")


if __name__ == "__main__":
    main()
