"""Returns over the table's edge through a posed via-point (issue 14): the overhead cycle.

The planned cycle of the shipped overhead panel: the last return from the roof panel passes
the table's edge through a posture solved at its via-point (the wrist straight there, no arm
joint near a limit), and the posture search rejects the arm-over-the-head solution a start at
the panel leads to for a short woman.
"""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from dhm.body import build_skeleton
from dhm.body.subject import subject_from_measures
from dhm.control.comfort import arm_comfort
from dhm.scenario.cycle_adapter import cycle_spec_from_scenario
from dhm.scenario.loader import load_scenario
from dhm.sim.cycle import RELAXED_ELBOW_FLEXION_RAD, cycle_controller_config
from dhm.sim.cycle_detours import MAX_VIA_COST
from dhm.sim.cycle_planner import CyclePlanner
from dhm.sim.setup import set_up_simulation

ROOT = Path(__file__).resolve().parents[1]


def _plan(spec):
    skeleton = build_skeleton(spec.subject)
    with (tempfile.TemporaryDirectory() as tmp,
          set_up_simulation(skeleton, Path(tmp), cycle_controller_config(spec),
                            elbow_flexion_rad=RELAXED_ELBOW_FLEXION_RAD) as sim):
        plan = CyclePlanner(spec, skeleton, sim.urdf, sim.controller, sim.stand, 0.3).plan()
        return plan, sim.controller.model


@pytest.fixture(scope="module")
def overhead():
    return cycle_spec_from_scenario(load_scenario(ROOT / "scenarios" /
                                                  "overhead_panel_clip.yaml"))


def _returns(plan):
    moves = plan.motions[1:]  # the first plan holds the standing posture
    return [(m, s) for m, s in zip(moves, plan.segments, strict=True)
            if s.action.action == "return"]


def _deg(model: pin.Model, q: np.ndarray, joint: str) -> float:
    return float(np.degrees(q[model.joints[model.getJointId(joint)].idx_q]))


def test_the_overhead_return_passes_the_table_edge_through_a_comfortable_posture(overhead):
    plan, model = _plan(overhead)
    (ret, segment), = _returns(plan)
    assert len(ret.via) == len(segment.via_m) == 1
    via = ret.via[0]
    for joint in ("r_wrist_flexion", "r_wrist_deviation", "r_forearm_pronation"):
        assert abs(_deg(model, via.q, joint)) < 5.0, joint
    assert arm_comfort(model, via.q, "r").total < MAX_VIA_COST
    # The hand path passes the via-point when the body passes its posture.
    t = ret.via_s[0]
    assert np.linalg.norm(ret.hand.sample(t).position_m - np.asarray(segment.via_m[0])) < 1e-9


def test_a_via_posture_with_the_arm_over_the_head_is_not_posed(overhead):
    # The 1.51 m, 47 kg woman: solved from her posture at the roof panel, the via-point in
    # front of her chest put her shoulder at 180 deg flexion and 117 deg abduction, the hand
    # brought down from above (QP infeasible in that return at 14.03 s); from her standing arm
    # no passing posture is found, so the return is not posed.
    short = replace(overhead, subject=subject_from_measures("female", 1.508874963194251,
                                                             47.15350929901191))
    plan, model = _plan(short)
    for ret, _ in _returns(plan):
        for via in ret.via:
            assert _deg(model, via.q, "r_shoulder_flexion") < 150.0
            assert arm_comfort(model, via.q, "r").total < MAX_VIA_COST
