"""The side-by-side benchmark: today's formulation against the reference in one process."""

import pytest

from dhm.body import build_skeleton, subject_from_percentile
from dhm.control.controller import ControllerConfig
from dhm.errors import InputError
from dhm.sim.bench import run_benchmark, run_once
from dhm.sim.world import WorldConfig


@pytest.fixture(scope="module")
def result():
    """1.5 s of the task (quiet stance, the first half of the reach), each formulation once."""
    return run_benchmark(duration_s=1.5, repeats=1)


def test_both_formulations_run_and_the_ratio_is_theirs(result):
    figures = result.as_dict()
    assert {"realtime_factor", "nv", "steps", "timings_ms", "hand_rms_error_m", "com_drift_m",
            "sole_slip_m", "sole_creep_m", "reference", "speedup_vs_reference"} <= set(figures)
    reference = figures["reference"]
    assert (figures["nv"], figures["steps"], reference["steps"]) == (45, 150, 150)
    assert set(reference["timings_ms"]) == set(figures["timings_ms"])
    assert figures["speedup_vs_reference"] == pytest.approx(
        figures["realtime_factor"] / reference["realtime_factor"])


def test_the_reduced_formulation_moves_the_body_as_the_reference_does(result):
    """The same optimum each period: on the reference physics, errors and drift agree to far
    below a millimetre."""
    reference = result.reference
    assert reference is not None
    skeleton = build_skeleton(subject_from_percentile("male", 50))
    current = run_once(skeleton, ControllerConfig(), WorldConfig.reference(), 1.5)
    assert current.hand_rms_error_m == pytest.approx(reference.hand_rms_error_m, abs=1e-6)
    assert current.com_drift_m == pytest.approx(reference.com_drift_m, abs=1e-6)
    assert current.sole_slip_m == pytest.approx(reference.sole_slip_m, abs=1e-6)
    assert current.sole_slip_m < 1e-3 and current.hand_rms_error_m < 0.01


def test_todays_physics_is_no_worse_than_the_reference(result):
    """Issue 15's condition on the physics settings (WorldConfig): hand error, CoM drift and
    sole creep no worse than the reference's (docs/control.md "Physics"). The soles' move
    while the contacts engage (about 0.4 mm) is the plane's in both, within 0.02 mm."""
    current, reference = result.current, result.reference
    assert reference is not None
    # 1 nm: with the same physics the two formulations agree to 1e-15 m either way.
    assert current.hand_rms_error_m <= reference.hand_rms_error_m + 1e-9
    assert current.com_drift_m <= reference.com_drift_m + 1e-9
    assert current.sole_creep_m <= reference.sole_creep_m + 1e-9
    assert current.sole_slip_m == pytest.approx(reference.sole_slip_m, abs=2e-5)
    assert 0.0 < current.sole_creep_m < current.sole_slip_m


def test_reference_presets_are_the_settings_before_issue_15():
    assert ControllerConfig.reference().formulation == "reference"
    assert ControllerConfig().formulation == "reduced"
    world = WorldConfig.reference()
    assert (world.physics_substeps, world.solver_iterations) == (4, 50)
    assert (world.constraint_solver, world.ground_links, world.ground_shape) == (
        "si", "all", "plane")
    assert not world.internal_substeps
    for field in ("constraint_solver", "ground_links", "ground_shape"):
        with pytest.raises(InputError, match=field):
            WorldConfig(**{field: "fast"})
    with pytest.raises(InputError, match="formulation"):
        ControllerConfig(formulation="fast")  # type: ignore[arg-type]
