"""Postures of the shipped workstation scenarios (issue 14): one simulated trial per scenario.

Each scenario runs once (module-scoped fixture, one learning trial) and every test reads that
run: working-arm joints off their limits, wrist and forearm within OCRA's criteria from the
grasp to the release, hand paths along the straight segment or the via-point polyline, the
trunk upright or leaning forward. docs/validation/postures.md gives the numbers.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from dhm.assess import assess_scenario
from dhm.body.engines import load_pinocchio
from dhm.body.segments import PALM_CENTRE_FRACTION
from dhm.body.skeleton import build_skeleton
from dhm.control.comfort import ARM_DOFS
from dhm.scenario.cycle_adapter import cycle_spec_from_scenario
from dhm.scenario.loader import load_scenario
from dhm.sim.cycle_paths import reach_vias
from dhm.sim.cycle_planner import APPROACH_M

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ("instrument_panel_clip", "overhead_panel_clip", "low_bin_clip", "two_hand_clip")
RAISED = "instrument_panel_clip+0.3"
ARM = ARM_DOFS
ON_LIMIT_DEG = 1.0


class Run:
    """One simulated trial of a scenario, with what the tests read from it."""

    def __init__(self, name: str, tmp: Path) -> None:
        stem, _, offset = name.partition("+")
        path = ROOT / "scenarios" / f"{stem}.yaml"
        overrides = {"panel_height_offset_m": float(offset)} if offset else None
        self.a = assess_scenario(path, tmp / name, iterations=1, overrides=overrides)
        self.spec = cycle_spec_from_scenario(load_scenario(path))
        self.model = load_pinocchio(self.a.urdf)
        self.data = self.model.createData()
        self.q = np.hstack([self.a.base_q, self.a.q_rad])  # Pinocchio order: root, then joints
        self.col = {n: i for i, n in enumerate(self.a.joint_names)}
        self.t = self.a.time_s
        self.hands = tuple(dict.fromkeys(x.hand for x in self.a.actions))

    def deg(self, side: str, dof: str) -> np.ndarray:
        return np.degrees(self.a.q_rad[:, self.col[f"{side[0]}_{dof}"]])

    def limits_deg(self, side: str, dof: str) -> tuple[float, float]:
        i = self.model.joints[self.model.getJointId(f"{side[0]}_{dof}")].idx_q
        return (float(np.degrees(self.model.lowerPositionLimit[i])),
                float(np.degrees(self.model.upperPositionLimit[i])))

    def held(self, side: str) -> np.ndarray:
        """Samples from each grasp's start to its release's end, of one hand."""
        mask = np.zeros(self.t.shape, dtype=bool)
        grasp = None
        for x in self.a.actions:
            if x.hand != side:
                continue
            if x.action == "grasp":
                grasp = x.start_s
            elif x.action == "release" and grasp is not None:
                mask |= (self.t >= grasp) & (self.t <= x.start_s + x.duration_s)
                grasp = None
        return mask

    def climb(self, side: str) -> np.ndarray:
        """Samples of one hand's reaches before its palm first passes over a table's edge.

        The near edge of the boxes the reach passes over (tops below the palm's highest
        point in the reach).
        """
        palm, mask = self.palm(side), np.zeros(self.t.shape, dtype=bool)
        for x in self.a.actions:
            if x.hand != side or x.action != "reach":
                continue
            during = np.flatnonzero((self.t >= x.start_s)
                                    & (self.t <= x.start_s + x.duration_s))
            top = float(np.max(palm[during, 2]))
            below = [b for b in self.spec.boxes if b.center_m[2] + b.size_m[2] / 2 < top]
            if not below:
                continue
            edge = min(b.center_m[0] - b.size_m[0] / 2 for b in below)
            over = np.flatnonzero(palm[during, 0] >= edge)
            mask[during[:over[0]] if len(over) else during] = True
        return mask

    def palm(self, side: str) -> np.ndarray:
        return self.a.hand_m if side == self.a.working_hand else self.a.other_hand_m

    def fingers(self, side: str, k: int) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, self.q[k])
        return -self.data.oMf[self.model.getFrameId(f"{side[0]}_palm")].rotation[:, 2]

    def pelvis_deg(self) -> np.ndarray:
        """The pelvis's forward tilt [deg] (its up axis in the sagittal plane; back < 0)."""
        out = np.empty(len(self.t))
        for k, qk in enumerate(self.q):
            up = pin.Quaternion(qk[3:7]).toRotationMatrix()[:, 2]
            out[k] = np.degrees(np.arctan2(up[0], up[2]))
        return out

    def trunk_deg(self) -> np.ndarray:
        out = np.empty(len(self.t))
        frame = self.model.getFrameId("thorax")
        for k, qk in enumerate(self.q):
            pin.framesForwardKinematics(self.model, self.data, qk)
            up = self.data.oMf[frame].rotation[:, 2]
            out[k] = np.degrees(np.arctan2(up[0], up[2]))
        return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Run]:
    tmp = tmp_path_factory.mktemp("shipped")
    return {name: Run(name, tmp) for name in (*SHIPPED, RAISED)}


@pytest.mark.parametrize("name", (*SHIPPED, RAISED))
def test_no_working_arm_joint_stays_on_its_limit_beyond_the_forced_climb(runs, name):
    # Issue 14's 2 % of the cycle, over the whole cycle but the climb of a reach from the
    # hanging hand over the table's edge, where the geometry forces the wrist's ulnar limit
    # (test_the_hand_rising_over_the_table_edge_is_where_the_wrist_reaches_its_limit).
    r = runs[name]
    dt = r.t[1] - r.t[0]
    for side in r.hands:
        climb = r.climb(side)
        for dof in ARM:
            lo, hi = r.limits_deg(side, dof)
            x = r.deg(side, dof)
            on = (x <= lo + ON_LIMIT_DEG) | (x >= hi - ON_LIMIT_DEG)
            share = float(np.sum(on & ~climb)) * dt / r.a.cycle_time_s
            assert share <= 0.02, (side, dof, share)
            held = float(np.sum(on & r.held(side))) * dt / r.a.cycle_time_s
            assert held <= 0.02, (side, dof, held)


@pytest.mark.parametrize("name", SHIPPED)
def test_wrist_and_forearm_stay_within_ocra_criteria_from_grasp_to_release(runs, name):
    # OCRA (ocra_posture.csv): radial deviation > 15, ulnar > 20, pronation or supination > 60.
    r = runs[name]
    for side in r.hands:
        held = r.held(side)
        dev, pro = r.deg(side, "wrist_deviation")[held], r.deg(side, "forearm_pronation")[held]
        assert float(np.mean((dev > 15.0) | (dev < -20.0))) < 0.10, side
        assert float(np.mean(np.abs(pro) > 60.0)) < 0.10, side


@pytest.mark.parametrize("name", ("instrument_panel_clip", "two_hand_clip"))
def test_the_hand_rising_over_the_table_edge_is_where_the_wrist_reaches_its_limit(runs, name):
    # Where the geometry forces an awkward wrist: the table's near edge is 0.20 m ahead and
    # 0.12 m above the resting palm, so the first reach climbs close to the body with the
    # fingers hanging before it goes forward (no comfortable via posture clears the edge:
    # test_sim_cycle_detours), and the folded arm then needs the ulnar limit. It happens
    # outside the held part of the cycle, while the palm is still behind the table's edge; in
    # the two-handed cycle for both hands' reaches (0.49 and 0.33 s), nowhere else.
    r = runs[name]
    for side in r.hands:
        lo, _ = r.limits_deg(side, "wrist_deviation")
        on = r.deg(side, "wrist_deviation") <= lo + ON_LIMIT_DEG
        assert on.any(), side
        assert not np.any(on & r.held(side)), side
        assert np.all(r.climb(side)[on]), side


def test_the_overhead_return_follows_its_path_through_its_posed_via_point(runs):
    # Interpolated between its end postures alone, the reference arm was far from the path down
    # from the roof panel: the hand lagged up to 90 mm and the wrist sat on its extension and
    # radial limits for 1.1 s of the return. Posed at its via-point: 3 mm, 0.2 s.
    r = runs["overhead_panel_clip"]
    back = _during(r, ("return",))
    err = np.linalg.norm(r.a.hand_m - r.a.hand_ref_m, axis=1)[back]
    assert float(err.max()) < 0.01, float(err.max())
    on = np.zeros(len(r.t), dtype=bool)
    for dof in ARM:
        lo, hi = r.limits_deg("right", dof)
        x = r.deg("right", dof)
        on |= (x <= lo + ON_LIMIT_DEG) | (x >= hi - ON_LIMIT_DEG)
    assert float(np.sum(on & back)) * (r.t[1] - r.t[0]) < 0.4


def _polyline_distance(points: np.ndarray, polyline: list[np.ndarray]) -> np.ndarray:
    best = np.full(len(points), np.inf)
    for a, b in zip(polyline, polyline[1:], strict=False):
        d = b - a
        u = np.clip((points - a) @ d / max(float(d @ d), 1e-12), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(points - (a + u[:, None] * d), axis=1))
    return best


@pytest.mark.parametrize("name", SHIPPED)
def test_each_reach_follows_its_straight_segment_or_via_point_polyline(runs, name):
    r = runs[name]
    skeleton = build_skeleton(r.spec.subject)
    dims = skeleton.dimensions
    fingertip_m = dims.hand_full_m - PALM_CENTRE_FRACTION * dims.hand_m
    dt = r.t[1] - r.t[0]
    for x in r.a.actions:
        if x.action != "reach":
            continue
        k0 = int(round(x.start_s / dt))
        k1 = min(int(round((x.start_s + x.duration_s) / dt)), len(r.t) - 1)
        path = r.palm(x.hand)[k0:k1 + 1]
        pick = path[-1]
        above = pick + [0.0, 0.0, APPROACH_M]
        vias = reach_vias(path[0], above, r.spec.boxes,
                          (r.fingers(x.hand, k0), r.fingers(x.hand, k1)), fingertip_m)
        off = _polyline_distance(path, [path[0], *vias, above, pick])
        assert float(off.max()) < 0.05, (x.hand, x.insert, float(off.max()))


def _during(r: Run, actions: tuple[str, ...], after_s: float = 0.0) -> np.ndarray:
    """Samples in the given actions (and ``after_s`` past each one's end)."""
    mask = np.zeros(len(r.t), dtype=bool)
    for x in r.a.actions:
        if x.action in actions:
            mask |= (r.t >= x.start_s) & (r.t <= x.start_s + x.duration_s + after_s)
    return mask


@pytest.mark.parametrize("name", (*SHIPPED, RAISED))
def test_the_trunk_stays_upright_or_leans_forward(runs, name):
    # Issue 14's [-1, 20] deg throughout. Forward: the posture solver's 18 deg ceiling (the low
    # bin's pick 30.6 -> 18.8 deg, the two-handed right return 21.7 -> 18.6). Backward: the
    # feedforward QP's trunk floor (the overhead return, where the controller extended the
    # spine to help the hand back over the table's edge, -3.8 -> -0.2 deg).
    trunk = runs[name].trunk_deg()
    assert float(trunk.min()) >= -1.0, float(trunk.min())
    assert float(trunk.max()) <= 20.0, float(trunk.max())


def test_the_low_bin_pick_leans_to_the_ceiling_and_no_further(runs):
    # Unbounded, the posture solver leant 30.6 deg to the bin's second part (below the
    # hanging hand, 0.39 m ahead); within the 18 deg ceiling the arm takes the rest.
    r = runs["low_bin_clip"]
    pick = _during(r, ("reach", "grasp"))
    lean = float(r.trunk_deg()[pick].max())
    assert 15.0 < lean <= 20.0, lean


def test_iso11226_findings_state_their_zone_tolerance(runs):
    for f in runs["instrument_panel_clip"].a.iso11226:
        assert f.tolerance_deg == 2.0 and f.rule.endswith("(zone edges +-2 deg)")


@pytest.mark.parametrize("name", SHIPPED)
def test_the_pelvis_does_not_tip_back_while_a_hand_follows_its_path(runs, name):
    # With the path arm at full posture weight the QP tipped the pelvis back to share the arm's
    # posture error with the trunk: -14.4 deg in the two-handed cycle (female p50, one trial),
    # 15-18 deg onto the hip limits for a 1.56 m, 79 kg woman, who fell. Relieved: -11.2.
    tilt = runs[name].pelvis_deg()
    assert float(tilt.min()) >= -12.0, float(tilt.min())
    assert float(tilt.max()) <= 15.0, float(tilt.max())
