"""The OCRA index: arithmetic, each multiplier table, monotonic trends, bands, input checks."""

import math

import numpy as np
import pytest

from dhm.body import subject_from_percentile
from dhm.body.strength import JointStrength, joint_strengths
from dhm.ergonomics import (
    MULTIPLIERS,
    TORQUE_DIRECTIONS,
    UPPER_LIMB_DOFS,
    AdditionalFactors,
    LimbMotion,
    MultiplierRecord,
    Shift,
    TaskFactors,
    additional_multiplier,
    assess_limb,
    duration_multiplier,
    force_multiplier,
    ocra_band,
    ocra_totals,
    posture_fractions,
    posture_multiplier,
    repetitiveness_multiplier,
)
from dhm.errors import InputError

DT = 0.01
#: Every dof 100 N m in both directions, so a torque in N m reads directly as %MVC.
STRENGTH = tuple(JointStrength(d, direction, 100.0, "test", True)
                 for d in UPPER_LIMB_DOFS for direction in TORQUE_DIRECTIONS[d])
EIGHT_HOURS = Shift(duration_min=510, repetitive_min=440, breaks=((120, 10), (390, 10)),
                    lunch=(240, 30))
FOUR_ACTIONS = ("take", "place", "insert", "push")


def motion(n=300, angles_deg=None, torques=None, actions=FOUR_ACTIONS, grip="power",
           side="right"):
    """A limb over ``n`` samples of 10 ms; unspecified dofs stay at 0."""
    angles = {d: np.zeros(n) for d in UPPER_LIMB_DOFS}
    for dof, deg in (angles_deg or {}).items():
        angles[dof] = np.radians(np.broadcast_to(np.asarray(deg, dtype=float), (n,)))
    tau = {d: np.zeros(n) for d in UPPER_LIMB_DOFS}
    for dof, nm in (torques or {}).items():
        tau[dof] = np.broadcast_to(np.asarray(nm, dtype=float), (n,)).copy()
    return LimbMotion(side=side, time_s=np.arange(n) * DT, angles_rad=angles, torques_nm=tau,
                      technical_actions=tuple(actions), grip=grip, simulated_s=n * DT)


def held(n, k, deg):
    """``deg`` for the first ``k`` of ``n`` samples, 0 after."""
    out = np.zeros(n)
    out[:k] = deg
    return out


# --- The ocra.md §3 arithmetic check, first as bare arithmetic, then end to end -------------

def _record(name, value):
    return MultiplierRecord(name, value, "test")


def test_ocra_md_synthetic_case_arithmetic():
    # ocra.md §3: f = 40/min, t = 440 min -> ATA 17 600; FoM 0.65, PoM 0.7, ReM 1, AdM 0.95,
    # RcM 0.6, DuM 1 -> RTA = 30 * 0.65 * 0.7 * 1 * 0.95 * 440 * 0.6 * 1 = 3 423.42; OCRA 5.14.
    task = TaskFactors(actions_per_cycle=4, cycle_time_s=6, repetitive_min=440,
                       force=_record("force", 0.65), posture=_record("posture", 0.7),
                       repetitiveness=_record("repetitiveness", 1.0),
                       additional=_record("additional", 0.95))
    totals = ocra_totals([task], _record("recovery", 0.6), _record("duration", 1.0))
    assert task.actions_per_min == 40.0
    assert totals.ata == 17600.0
    assert totals.rta == pytest.approx(3423.42)
    assert totals.index == pytest.approx(5.14, abs=0.005)
    assert ocra_band(totals.index) == "red" and ocra_band(totals.index, "five") == "red"


def test_ocra_md_synthetic_case_from_a_simulated_cycle():
    # The same numbers produced by each table from a cycle of 3 s simulated + 3 s idle:
    # - 4 counted actions per 6 s cycle -> f = 40/min;
    # - 40 N m of 100 N m shoulder flexion while active, none while idle -> 20 %MVC -> FoM 0.65;
    # - shoulder flexed 90 deg (> 80) for 200 of 300 samples: 2/3 * 1/2 = 1/3 of the cycle
    #   -> PoM 0.7 (posture row 1/3);
    # - stereotypy declared absent -> ReM 1; gloves for 1/3 of the cycle -> AdM 0.95;
    # - the 8 h shift with two 10 min breaks and lunch -> 4 h unrecovered -> RcM 0.6;
    # - 440 min of repetitive work -> DuM 1.
    m = motion(angles_deg={"shoulder_flexion": held(300, 200, 90.0)},
               torques={"shoulder_flexion": 40.0})
    r = assess_limb(m, 6.0, EIGHT_HOURS, AdditionalFactors(gloves=True, fraction_of_cycle=1 / 3),
                    STRENGTH, stereotypy=False)
    values = {k: rec.value for k, rec in r.multipliers.items()}
    assert list(values) == list(MULTIPLIERS)
    assert values == pytest.approx({"force": 0.65, "posture": 0.7, "repetitiveness": 1.0,
                                    "additional": 0.95, "recovery": 0.6, "duration": 1.0})
    assert r.actions_per_min == 40.0 and r.technical_actions_per_cycle == 4.0
    assert r.frequency_constant == 30.0
    assert r.ata == pytest.approx(17600.0)
    assert r.rta == pytest.approx(3423.42)
    assert r.index == pytest.approx(17600 / 3423.42)
    assert (r.band, r.band5) == ("red", "red")
    assert r.peak_mvc_percent["shoulder_flexion"] == pytest.approx(40.0)
    assert r.multipliers["posture"].governing == "shoulder"
    assert r.multipliers["posture"].inputs["shoulder: flexion > 80 deg"] == pytest.approx(1 / 3)
    assert r.multipliers["force"].governing == "shoulder_flexion"
    assert r.multipliers["force"].inputs["borg_cr10"] == pytest.approx(2.0)
    assert not r.verified  # the multiplier tables are recalled values (ocra.md [U])


def test_multitask_sums_actions_and_partial_references():
    # Two tasks: 30/min for 200 min with multipliers 0.5 and 40/min for 240 min with 0.8, then
    # RcM 0.6 and DuM 1 of the 440 min total:
    # ATA = 30*200 + 40*240 = 15 600; RTA = (30*0.5*200 + 30*0.8*240) * 0.6 = 5 256.
    one = TaskFactors(3, 6, 200, _record("force", 0.5), _record("posture", 1.0),
                      _record("repetitiveness", 1.0), _record("additional", 1.0))
    two = TaskFactors(4, 6, 240, _record("force", 1.0), _record("posture", 0.8),
                      _record("repetitiveness", 1.0), _record("additional", 1.0))
    totals = ocra_totals([one, two], _record("recovery", 0.6), duration_multiplier(440))
    assert totals.ata == pytest.approx(15600.0)
    assert totals.rta == pytest.approx(5256.0)
    assert totals.index == pytest.approx(15600 / 5256)


def test_zero_reference_actions_give_an_infinite_index():
    task = TaskFactors(3, 6, 480, _record("force", 1.0), _record("posture", 1.0),
                       _record("repetitiveness", 1.0), _record("additional", 1.0))
    totals = ocra_totals([task], _record("recovery", 0.0), _record("duration", 1.0))
    assert math.isinf(totals.index)
    assert (ocra_band(totals.index), ocra_band(totals.index, "five")) == ("red", "violet")
    idle = TaskFactors(0, 6, 480, *(_record(n, 1.0) for n in MULTIPLIERS[:4]))
    assert ocra_totals([idle], _record("recovery", 0.0), _record("duration", 1.0)).index == 0.0


# --- Force ------------------------------------------------------------------------------------

def test_force_interpolates_between_rows_and_counts_idle_as_no_effort():
    # 25 %MVC while active for half the cycle -> 12.5 %MVC: midway between 10 % (FoM 0.85,
    # Borg 1) and 15 % (0.75, 1.5) -> FoM 0.80, Borg 1.25.
    rec = force_multiplier({"elbow_flexion": np.full(100, 25.0)}, 0.5)
    assert rec.value == pytest.approx(0.80)
    assert rec.inputs["mean_mvc_percent"] == pytest.approx(12.5)
    assert rec.inputs["borg_cr10"] == pytest.approx(1.25)
    assert len(rec.rows) == 2
    assert force_multiplier({"elbow_flexion": np.full(10, 3.0)}, 1.0).value == 1.0
    assert force_multiplier({"elbow_flexion": np.full(10, 70.0)}, 1.0).value == 0.01


def test_limb_effort_is_the_most_loaded_joint_at_each_instant():
    # Shoulder at 30 % for the first half, wrist at 30 % for the second: the limb works at
    # 30 % throughout (FoM 0.45), although each joint averages 15 %.
    a = np.r_[np.full(50, 30.0), np.zeros(50)]
    rec = force_multiplier({"shoulder_flexion": a, "wrist_flexion": a[::-1]}, 1.0)
    assert rec.inputs["mean_mvc_percent"] == pytest.approx(30.0)
    assert rec.value == pytest.approx(0.45)
    assert rec.inputs["wrist_flexion mean_mvc_percent"] == pytest.approx(15.0)


def test_peaks_of_50_percent_for_a_tenth_of_the_cycle_force_fom_to_001():
    # 55 %MVC for 10 of 100 samples = 10 % of the cycle -> FoM 0.01 (epmresearch rule) even
    # though the average (5.5 %) alone would give FoM 1; 9 samples do not trigger it.
    ten = np.r_[np.full(10, 55.0), np.zeros(90)]
    assert force_multiplier({"elbow_flexion": ten}, 1.0).value == 0.01
    nine = np.r_[np.full(9, 55.0), np.zeros(91)]
    assert force_multiplier({"elbow_flexion": nine}, 1.0).value == pytest.approx(1.0)
    # Active for half the cycle, 20 % of the active samples are 10 % of the cycle.
    twenty = np.r_[np.full(20, 50.0), np.zeros(80)]
    assert force_multiplier({"elbow_flexion": twenty}, 0.5).value == 0.01


# --- Posture ----------------------------------------------------------------------------------

@pytest.mark.parametrize(
    ("dof", "inside", "outside", "key"),
    [
        ("shoulder_flexion", 80.001, 80.0, "shoulder: flexion > 80 deg"),
        ("shoulder_abduction", 80.001, 80.0, "shoulder: abduction > 80 deg"),
        ("shoulder_flexion", -20.001, -20.0, "shoulder: extension > 20 deg"),
        ("forearm_pronation", 60.01, 59.99, "elbow: pronation > 60 deg"),
        ("forearm_pronation", -60.01, -59.99, "elbow: supination > 60 deg"),
        ("wrist_flexion", 45.001, 45.0, "wrist: flexion > 45 deg"),
        ("wrist_flexion", -45.001, -45.0, "wrist: extension > 45 deg"),
        ("wrist_deviation", 15.01, 14.99, "wrist: radial deviation > 15 deg"),
        ("wrist_deviation", -20.001, -20.0, "wrist: ulnar deviation > 20 deg"),
    ],
)
def test_posture_thresholds_are_strict_and_signed(dof, inside, outside, key):
    zeros = {d: np.zeros(4) for d in UPPER_LIMB_DOFS}
    beyond = posture_fractions(zeros | {dof: np.radians([inside] * 4)}, "none", 1.0)
    at = posture_fractions(zeros | {dof: np.radians([outside] * 4)}, "none", 1.0)
    assert beyond[key] == 1.0 and at[key] == 0.0
    joint = key.split(":")[0]
    assert beyond[joint] == 1.0 and at[joint] == 0.0


def test_elbow_counts_wide_flexion_extension_movements_not_static_flexion():
    zeros = {d: np.zeros(200) for d in UPPER_LIMB_DOFS}
    key = "elbow: flexion-extension excursion >= 60 deg"
    # Held at 100 deg: not a movement.
    static = posture_fractions(zeros | {"elbow_flexion": np.radians(np.full(200, 100.0))},
                               "none", 1.0)
    assert static[key] == 0.0
    # 30 -> 100 deg (70 deg) then held: the movement samples count, the hold does not.
    ramp = np.r_[np.linspace(30, 100, 100), np.full(100, 100.0)]
    assert posture_fractions(zeros | {"elbow_flexion": np.radians(ramp)}, "none",
                             1.0)[key] == pytest.approx(0.5)
    # A 50 deg movement is too small; 1 deg jitter does not split a 70 deg movement.
    small = np.linspace(30, 80, 200)
    assert posture_fractions(zeros | {"elbow_flexion": np.radians(small)}, "none",
                             1.0)[key] == 0.0
    jitter = np.linspace(30, 100, 200) + np.where(np.arange(200) % 2, 0.5, -0.5)
    assert posture_fractions(zeros | {"elbow_flexion": np.radians(jitter)}, "none",
                             1.0)[key] == 1.0


def test_pom_rows_and_the_lowest_joint():
    zeros = {d: np.zeros(300) for d in UPPER_LIMB_DOFS}

    def pom(k, grip="none", active=1.0):
        angles = zeros | {"wrist_flexion": np.radians(held(300, k, 50.0))}
        return posture_multiplier(angles, grip, active)

    assert pom(99).value == 1.0  # 33 % < 1/3 -> PoM 1
    assert pom(100).value == pytest.approx(0.7)  # 1/3 -> 0.7
    assert pom(150).value == pytest.approx(0.65)  # 1/2, between 1/3 (0.7) and 2/3 (0.6)
    assert pom(200).value == pytest.approx(0.6)
    assert pom(300).value == pytest.approx(0.5)
    assert pom(150).governing == "wrist"
    # A pinch grip held over the whole cycle (PoM 0.5) is lower than the wrist's 0.65.
    rec = pom(150, grip="pinch")
    assert rec.value == pytest.approx(0.5) and rec.governing == "grip"
    assert rec.inputs["grip: pinch"] == 1.0 and rec.inputs["wrist PoM"] == pytest.approx(0.65)
    # A power grip is not awkward; the grip is held only in the simulated part of the cycle.
    assert pom(0, grip="power").value == 1.0
    assert pom(0, grip="hook", active=0.5).value == pytest.approx(0.65)


# --- Repetitiveness, additional factors, duration ---------------------------------------------

def test_rem_stereotypy_rules():
    assert repetitiveness_multiplier(14.9, ("take", "place")).value == pytest.approx(0.7)
    assert repetitiveness_multiplier(15.0, ("take", "place")).value == 1.0  # share 1/2, not > 1/2
    assert repetitiveness_multiplier(20.0, ("clip", "clip", "take")).value == pytest.approx(0.7)
    # Uncounted actions do not dilute the share: reach and release add nothing.
    assert repetitiveness_multiplier(20.0, ("reach", "clip", "release")).value == pytest.approx(0.7)
    assert repetitiveness_multiplier(30.0, ("take",), stereotypy=True).value == pytest.approx(0.7)
    assert repetitiveness_multiplier(5.0, ("take",), stereotypy=False).value == 1.0


def test_adm_rows():
    assert additional_multiplier(AdditionalFactors()).value == 1.0
    assert additional_multiplier(AdditionalFactors(vibration=True,
                                                   fraction_of_cycle=0.3)).value == 1.0
    assert additional_multiplier(AdditionalFactors(cold=True,
                                                   fraction_of_cycle=2 / 3)).value == 0.90
    rec = additional_multiplier(AdditionalFactors(gloves=True, precision=True))
    assert rec.value == pytest.approx(0.80) and rec.governing == "gloves, precision"
    # 1/2 of the cycle: midway between 0.95 (1/3) and 0.90 (2/3).
    assert additional_multiplier(AdditionalFactors(gloves=True,
                                                   fraction_of_cycle=0.5)).value == pytest.approx(
        0.925)
    hammer = additional_multiplier(AdditionalFactors(impact=True, fraction_of_cycle=2 / 3))
    assert hammer.value == 0.90 and hammer.governing == "impact"
    with pytest.raises(InputError, match=r"fraction_of_cycle should be in \[0, 1\], got 1.5"):
        AdditionalFactors(gloves=True, fraction_of_cycle=1.5)


@pytest.mark.parametrize(
    ("minutes", "dum"),
    [(30, 2.0), (119.9, 2.0), (120, 1.5), (239.9, 1.5), (240, 1.0), (480, 1.0), (480.1, 0.5)],
)
def test_dum_rows(minutes, dum):
    assert duration_multiplier(minutes).value == dum


# --- Bands ------------------------------------------------------------------------------------

@pytest.mark.parametrize(
    ("index", "three", "five"),
    [
        (0.0, "green", "green"), (2.2, "green", "green"), (2.24, "green", "green"),
        (2.25, "yellow", "yellow"), (2.3, "yellow", "yellow"), (3.5, "yellow", "yellow"),
        (3.54, "yellow", "yellow"), (3.55, "red", "light red"), (3.6, "red", "light red"),
        (4.5, "red", "light red"), (4.55, "red", "red"), (4.6, "red", "red"),
        (9.0, "red", "red"), (9.04, "red", "red"), (9.05, "red", "violet"),
    ],
)
def test_band_boundaries(index, three, five):
    assert ocra_band(index) == three
    assert ocra_band(index, "five") == five


def test_bad_band_inputs():
    with pytest.raises(InputError, match=r"OCRA index should be >= 0, got -0.1"):
        ocra_band(-0.1)
    with pytest.raises(InputError, match=r"band scheme should be 'three' or 'five'"):
        ocra_band(1.0, "four")


# --- Monotonic trends through assess_limb -----------------------------------------------------

NO_FACTORS = AdditionalFactors()


def _index(m, cycle_s=6.0, shift=EIGHT_HOURS, factors=NO_FACTORS):
    return assess_limb(m, cycle_s, shift, factors, STRENGTH)


def test_more_time_beyond_the_shoulder_threshold_lowers_pom_and_raises_the_index():
    # No idle time (cycle = simulated 3 s): the fractions are 0, 0.4, 2/3, 5/6 and 1.
    results = [_index(motion(angles_deg={"shoulder_abduction": held(300, k, 95.0)}), cycle_s=3.0)
               for k in (0, 120, 200, 250, 300)]
    pom = [r.multipliers["posture"].value for r in results]
    index = [r.index for r in results]
    assert pom[0] == 1.0 and all(a > b for a, b in zip(pom, pom[1:], strict=False))
    assert all(a < b for a, b in zip(index, index[1:], strict=False))


def test_higher_effort_raises_the_index():
    index = [_index(motion(torques={"elbow_flexion": -nm})).index for nm in (5, 20, 40, 49, 55)]
    assert all(a < b for a, b in zip(index, index[1:], strict=False))


def test_adding_breaks_lowers_the_index():
    shifts = [
        Shift(duration_min=510, repetitive_min=440, lunch=(240, 30)),
        Shift(duration_min=510, repetitive_min=440, breaks=((120, 10),), lunch=(240, 30)),
        EIGHT_HOURS,
        Shift(duration_min=510, repetitive_min=400,
              breaks=((50, 10), (110, 10), (170, 10), (320, 10), (380, 10), (440, 10)),
              lunch=(240, 30)),
    ]
    m = motion(torques={"shoulder_flexion": 20.0})
    index = [_index(m, shift=s).index for s in shifts]
    assert all(a > b for a, b in zip(index, index[1:], strict=False))


def test_longer_repetitive_work_raises_the_index():
    # t cancels between ATA and RTA; the duration multiplier does not (2, 1.5, 1, 0.5).
    m = motion(torques={"shoulder_flexion": 20.0})
    hourly = tuple((60.0 * k - 10, 10) for k in range(1, 10))  # 10 h shift, 0 h unrecovered
    index = [_index(m, shift=Shift(duration_min=600, repetitive_min=t, breaks=hourly)).index
             for t in (100, 200, 300, 500)]
    assert all(a < b for a, b in zip(index, index[1:], strict=False))
    assert index[3] / index[2] == pytest.approx(2.0)  # DuM 1 -> 0.5


# --- Results and input checks -----------------------------------------------------------------

def test_subject_strengths_and_uncovered_dofs():
    strengths = joint_strengths(subject_from_percentile("female", 5))
    m = motion(torques={"elbow_flexion": 10.0, "shoulder_flexion": -5.0}, side="left")
    r = assess_limb(m, 6.0, EIGHT_HOURS, AdditionalFactors(), strengths)
    peak_elbow = next(s.torque_nm for s in strengths
                      if (s.dof, s.direction) == ("elbow_flexion", "flexion"))
    assert r.side == "left"
    assert r.peak_mvc_percent["elbow_flexion"] == pytest.approx(1000.0 / peak_elbow)
    assert r.dofs_without_strength == ()
    no_wrist = tuple(s for s in STRENGTH if not s.dof.startswith("wrist"))
    r = assess_limb(m, 6.0, EIGHT_HOURS, AdditionalFactors(), no_wrist)
    assert r.dofs_without_strength == ("wrist_flexion", "wrist_deviation")
    assert "wrist_flexion" not in r.peak_mvc_percent


def test_left_limb_of_annex_example_5_has_index_zero():
    r = _index(motion(actions=()))
    assert r.index == 0.0 and r.band == "green" and r.ata == 0.0


def _limb(**changes):
    n = 300
    kw = dict(side="right", time_s=np.arange(n) * DT,
              angles_rad={d: np.zeros(n) for d in UPPER_LIMB_DOFS},
              torques_nm={d: np.zeros(n) for d in UPPER_LIMB_DOFS},
              technical_actions=("take",), grip="power", simulated_s=3.0)
    kw.update(changes)
    return LimbMotion(**kw)


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"side": "both"}, r"side should be 'right' or 'left', got 'both'"),
        ({"grip": "fist"}, r"grip should be one of power, pinch, palmar, hook, none"),
        ({"time_s": np.r_[np.arange(299) * DT, 10.0]}, r"time_s should be strictly increasing"),
        ({"simulated_s": 5.0}, r"simulated_s 5 s does not match time_s \(300 samples of 0.01 s\)"),
        ({"angles_rad": {"elbow_flexion": np.zeros(300)}},
         r"angles_rad should have exactly the dofs .*missing: shoulder_flexion"),
        ({"torques_nm": {d: np.zeros(299) for d in UPPER_LIMB_DOFS}},
         r"torques_nm\['shoulder_flexion'\] should have shape \(300,\), got \(299,\)"),
        ({"technical_actions": ("grab",)}, r"unknown technical action 'grab'"),
    ],
)
def test_bad_limb_motion_raises_input_error(changes, message):
    with pytest.raises(InputError, match=message):
        _limb(**changes)


def test_cycle_shorter_than_the_simulated_part_raises():
    with pytest.raises(InputError, match=r"simulated part 3 s is longer than the cycle 2 s"):
        assess_limb(_limb(), 2.0, EIGHT_HOURS, AdditionalFactors(), STRENGTH)
    with pytest.raises(InputError, match=r"no %MVC series"):
        assess_limb(_limb(), 6.0, EIGHT_HOURS, AdditionalFactors(), ())


def test_multiplier_functions_check_their_inputs():
    with pytest.raises(InputError, match=r"%MVC series should all have the same shape"):
        force_multiplier({"elbow_flexion": np.zeros(3), "wrist_flexion": np.zeros(4)}, 1.0)
    with pytest.raises(InputError, match=r"active_fraction should be in \[0, 1\], got 1.5"):
        posture_fractions({d: np.zeros(3) for d in UPPER_LIMB_DOFS}, "none", 1.5)
    with pytest.raises(InputError, match=r"repetitive_min should be > 0, got 0"):
        duration_multiplier(0)
