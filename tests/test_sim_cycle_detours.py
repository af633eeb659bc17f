"""Movements over the table's edge through a posed via-point (issue 14).

The planned cycles of the shipped scenarios: the overhead cycle's last return from the roof
panel passes the table's edge through a posture solved at its via-point (the wrist straight
there, no arm joint near a limit), and the posture search rejects the arm-over-the-head
solution a start at the panel leads to for a short woman; the two-handed cycle's right return,
made while the left hand holds its part, is posed with only the right arm moving; the first
reach from the hanging hand has no comfortable via posture that clears the table.
"""

from __future__ import annotations

import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from dhm.body import build_skeleton
from dhm.body.segments import PALM_CENTRE_FRACTION
from dhm.body.subject import subject_from_measures
from dhm.control.comfort import arm_comfort
from dhm.control.posture_solver import joint_group
from dhm.scenario.cycle_adapter import cycle_spec_from_scenario
from dhm.scenario.loader import load_scenario
from dhm.sim.cycle import RELAXED_ELBOW_FLEXION_RAD, cycle_controller_config
from dhm.sim.cycle_detours import MAX_VIA_COST, DetourContext
from dhm.sim.cycle_paths import path_clears, via_candidates
from dhm.sim.cycle_planner import APPROACH_M, CyclePlanner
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


def _spec(name: str):
    return cycle_spec_from_scenario(load_scenario(ROOT / "scenarios" / f"{name}.yaml"))


def _palm_m(model: pin.Model, q: np.ndarray, frame: str) -> np.ndarray:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(frame)].translation.copy()


def _fingers(model: pin.Model, q: np.ndarray) -> np.ndarray:
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    return -data.oMf[model.getFrameId("r_palm")].rotation[:, 2]


def test_a_return_while_the_other_hand_holds_is_posed_with_only_its_arm_moving():
    # Unposed, the right return of the two-handed cycle climbed over the table's edge close
    # to the chest with the wrist on its ulnar limit (0.51 s). Posed with the whole body, the
    # trunk side-bent and the left arm, holding its part, went to 77 deg abduction in the via
    # posture; the joint-interpolated references then carried the held hand off its place
    # and the QP failed (9.79 s). Now the trunk, head and left arm keep their start angles.
    plan, model = _plan(_spec("two_hand_clip"))
    (right, segment), _ = _returns(plan)
    assert segment.action.hand == "right"
    assert len(right.via) == len(segment.via_m) >= 1
    start = right.start.q
    for via in right.via:
        for joint in model.names[2:]:
            group = joint_group(joint)
            if group in ("spine_flexion", "spine_twist", "neck") or (
                    group == "arm" and joint.startswith("l_")):
                assert abs(_deg(model, via.q, joint) - _deg(model, start, joint)) < 0.02, joint
        held = np.linalg.norm(_palm_m(model, via.q, "l_palm") - _palm_m(model, start, "l_palm"))
        assert held < 0.01, held
        for joint in ("r_wrist_flexion", "r_wrist_deviation", "r_forearm_pronation"):
            assert abs(_deg(model, via.q, joint)) < 5.0, joint
        assert arm_comfort(model, via.q, "r").total < MAX_VIA_COST


def test_no_comfortable_posture_lifts_the_hanging_hand_over_the_table_edge():
    # Where the geometry forces the awkward wrist of the first reach: the resting palm is
    # 12 cm behind and 12 cm below the table's near edge, with the fingers hanging 13 cm
    # below it. At every via-point the collision check accepts (straight above the resting
    # hand, in front of the chest), the comfortable posture (wrist straight) points the
    # fingers forward, and on the way up they strike the table's edge; so the reach keeps its
    # fingers hanging over the edge and the folded arm needs the wrist's ulnar limit
    # (test_control_posture_shipped).
    spec = _spec("instrument_panel_clip")
    skeleton = build_skeleton(spec.subject)
    dims = skeleton.dimensions
    fingertip_m = dims.hand_full_m - PALM_CENTRE_FRACTION * dims.hand_m
    with (tempfile.TemporaryDirectory() as tmp,
          set_up_simulation(skeleton, Path(tmp), cycle_controller_config(spec),
                            elbow_flexion_rad=RELAXED_ELBOW_FLEXION_RAD) as sim):
        planner = CyclePlanner(spec, skeleton, sim.urdf, sim.controller, sim.stand, 0.3)
        plan = planner.plan()
        model = sim.controller.model
        reach, segment = plan.motions[1], plan.segments[0]
        assert segment.action.action == "reach" and not reach.via
        others = tuple(f for f in sim.controller.config.hand_frames if f != "r_palm")
        ctx = DetourContext(sim.urdf, skeleton, model, "r_palm", sim.stand, others,
                            spec.boxes, fingertip_m, planner.obstacles)
        start = _palm_m(model, sim.stand.q, "r_palm")
        end = np.asarray(segment.via_m[-1])  # the path's point above the part
        np.testing.assert_allclose(end, np.asarray(segment.target_m) + [0.0, 0.0, APPROACH_M])
        fingers = (_fingers(model, sim.stand.q), _fingers(model, reach.end.q))
        candidates = via_candidates(start, end, spec.boxes, fingers, fingertip_m)
        assert candidates and len(segment.via_m) == 2
        assert start[0] < min(b.center_m[0] - b.size_m[0] / 2 for b in spec.boxes) - 0.1
        comfortable = 0
        for via in candidates:
            cost, posture = ctx.comfortable(via)
            comfortable += cost < MAX_VIA_COST
            assert abs(_deg(model, posture.q, "r_wrist_deviation")) < 5.0
            assert not path_clears([start, via, end], [fingers[0], ctx.fingers(posture),
                                                       fingers[1]], fingertip_m, spec.boxes)
        assert comfortable >= 1
