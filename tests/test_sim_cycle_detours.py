"""Via-points over the table's edge and the body's posture at them (issue 14).

The planned cycle of the shipped instrument panel: the return from the panel passes over the
table's edge through posed via-points (the wrist straight there, the posed hand clear of the
table), and the candidates' search keeps its geometric rules.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from dhm.body import build_skeleton
from dhm.scenario.cycle_adapter import cycle_spec_from_scenario
from dhm.scenario.loader import load_scenario
from dhm.sim.cycle import RELAXED_ELBOW_FLEXION_RAD, cycle_controller_config
from dhm.sim.cycle_paths import HAND_CLEARANCE_M, path_clears, reach_vias, via_candidates
from dhm.sim.cycle_planner import CyclePlanner
from dhm.sim.cycle_spec import BoxSpec
from dhm.sim.setup import set_up_simulation

ROOT = Path(__file__).resolve().parents[1]
TABLE = BoxSpec("table", (0.40, 0.0, 0.84), (0.40, 0.80, 0.04), (0.0, 0.0, 0.0))
DOWN, FORWARD = np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0])
PINCH = np.array([1.0, 0.0, -1.0]) / np.sqrt(2.0)  # fingers pitched 45 deg down, as at a pick


@pytest.fixture(scope="module")
def planned():
    spec = cycle_spec_from_scenario(load_scenario(ROOT / "scenarios" /
                                                  "instrument_panel_clip.yaml"))
    skeleton = build_skeleton(spec.subject)
    with (tempfile.TemporaryDirectory() as tmp,
          set_up_simulation(skeleton, Path(tmp), cycle_controller_config(spec),
                            elbow_flexion_rad=RELAXED_ELBOW_FLEXION_RAD) as sim):
        plan = CyclePlanner(spec, skeleton, sim.urdf, sim.controller, sim.stand, 0.3).plan()
        model = sim.controller.model
        yield spec, plan, model, skeleton


def _angle_deg(model: pin.Model, q: np.ndarray, joint: str) -> float:
    return float(np.degrees(q[model.joints[model.getJointId(joint)].idx_q]))


def test_the_return_passes_the_table_edge_through_postures_with_a_straight_wrist(planned):
    spec, plan, model, skeleton = planned
    ret = next(m for m, s in zip(plan.motions[1:], plan.segments, strict=True)
               if s.action.action == "return")
    segment = next(s for s in plan.segments if s.action.action == "return")
    assert len(ret.via) == len(segment.via_m) >= 1
    for via in ret.via:
        for joint in ("r_wrist_flexion", "r_wrist_deviation", "r_forearm_pronation"):
            assert abs(_angle_deg(model, via.q, joint)) < 5.0, joint
    # No single via-point passes (the hand leaves the panel with its fingers forward, over the
    # table): clearing_path's two, HAND_CLEARANCE_M above the table top where they enter and
    # leave its grown footprint.
    top = TABLE.center_m[2] + 0.5 * TABLE.size_m[2]
    assert len(segment.via_m) == 2
    assert all(v[2] >= top + HAND_CLEARANCE_M - 1e-9 for v in segment.via_m)
    # The hand path passes each via-point at the time its posture is passed.
    for v, t in zip(segment.via_m, ret.via_s, strict=True):
        assert np.linalg.norm(ret.hand.sample(t).position_m - np.asarray(v)) < 1e-9


def test_via_candidates_are_lowest_lifts_in_order_and_reach_vias_the_shortest():
    rest, above = np.array([0.08, -0.18, 0.74]), np.array([0.25, -0.26, 1.03])
    candidates = via_candidates(rest, above, (TABLE,), (DOWN, PINCH), 0.14)
    assert candidates and len(candidates) >= 2
    # Each one is the lowest passing lift of its fraction: 1 cm lower fails.
    for v in candidates:
        lower = v - [0.0, 0.0, 0.01]
        assert path_clears([rest, v, above], [DOWN, _turned(rest, v, above), PINCH], 0.14,
                           (TABLE,))
        assert not path_clears([rest, lower, above], [DOWN, _turned(rest, lower, above),
                                                      PINCH], 0.14, (TABLE,))
    assert [float(v[0]) for v in candidates] == sorted(float(v[0]) for v in candidates)
    shortest = min(candidates, key=lambda v: np.linalg.norm(v - rest)
                   + np.linalg.norm(above - v))
    np.testing.assert_array_equal(reach_vias(rest, above, (TABLE,), (DOWN, PINCH), 0.14)[0],
                                  shortest)


def _turned(a: np.ndarray, via: np.ndarray, b: np.ndarray) -> np.ndarray:
    first, second = np.linalg.norm(via - a), np.linalg.norm(b - via)
    return (second * DOWN + first * PINCH) / (first + second)


def test_a_clear_straight_reach_needs_no_via_point():
    over = (np.array([0.30, -0.2, 1.0]), np.array([0.50, -0.2, 1.0]))
    assert via_candidates(*over, (TABLE,), (FORWARD, FORWARD), 0.14) == []
