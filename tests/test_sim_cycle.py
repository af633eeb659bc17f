"""Work-cycle set-up without simulation: scenario settings reaching the controller."""

import shutil
from pathlib import Path

import pytest

from dhm.control.controller import ControllerConfig
from dhm.errors import InputError
from dhm.scenario.loader import load_scenario
from dhm.sim.cycle import configure_controller, cycle_spec_from_scenario

ROOT = Path(__file__).resolve().parents[1]


def test_controller_overrides_replace_only_what_they_name():
    base = ControllerConfig()
    out = configure_controller(base, {"solver": "osqp", "hand_kp_per_s2": 150.0,
                                      "posture_weight": 3.0, "torso_weight": 50.0})
    assert out.solver == "osqp"
    assert out.hand_gains.kp == 150.0 and out.hand_gains.damping == pytest.approx(2 * 150**0.5)
    assert out.weights.posture == 3.0 and out.weights.torso == 50.0
    assert out.weights.com == base.weights.com and out.weights.hand == base.weights.hand
    assert out.com_gains == base.com_gains and out.posture_gains == base.posture_gains
    assert configure_controller(base, {}) == base
    with pytest.raises(InputError, match="unknown controller override 'hand_ki'"):
        configure_controller(base, {"hand_ki": 1.0})


def test_a_scenario_s_controller_block_reaches_the_cycle(tmp_path):
    text = (ROOT / "scenarios" / "instrument_panel_clip.yaml").read_text()
    assert "simulation:\n" in text
    text = text.replace("simulation:\n", "simulation:\n  controller: {com_kp_per_s2: 16.0, "
                        "hand_weight: 2000.0}\n", 1)
    shutil.copytree(ROOT / "scenarios" / "meshes", tmp_path / "meshes")
    path = tmp_path / "s.yaml"
    path.write_text(text)
    spec = cycle_spec_from_scenario(load_scenario(path))
    assert dict(spec.controller) == {"com_kp_per_s2": 16.0, "hand_weight": 2000.0}
    config = configure_controller(ControllerConfig(), spec.controller)
    assert config.com_gains.kp == 16.0 and config.weights.hand == 2000.0


def test_simulate_cycle_builds_its_controller_with_the_overrides(tmp_path, monkeypatch):
    import dhm.sim.cycle as cycle

    seen = {}

    class Stop(Exception):
        pass

    def capture(model, skeleton, config):
        seen["config"] = config
        raise Stop

    spec = cycle_spec_from_scenario(load_scenario(ROOT / "scenarios" / "low_bin_clip.yaml"))
    spec = cycle.replace(spec, controller={"orientation_kp_per_s2": 9.0, "solver": "proxqp"})
    monkeypatch.setattr(cycle, "WholeBodyController", capture)
    with pytest.raises(Stop):
        cycle.simulate_cycle(spec, tmp_path)
    config = seen["config"]
    assert config.orientation_gains.kp == 9.0 and config.solver == "proxqp"
    assert config.hand_frame == "r_palm"
