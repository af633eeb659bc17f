"""The OCRA index of one upper limb (ISO 11228-3:2007 Annex C, EN 1005-5:2007).

``OCRA = ATA / RTA`` with, for the tasks ``j`` of the limb in the shift,

- ``ATA = sum_j f_j t_j``, ``f_j = n_TC,j 60 / ct_j`` technical actions per minute;
- ``RTA = sum_j (k_f FoM_j PoM_j ReM_j AdM_j t_j) RcM DuM``, ``k_f`` = 30 actions/min,

where ``t_j`` is the net repetitive time of task ``j`` [min], ``RcM`` comes from the shift's
hours without adequate recovery and ``DuM`` from the total net repetitive time. One task gives
the monotask formula of ISO Table 2. Every table is a CSV file in ``anthropometry/``
(``ocra_*.csv``) read through :mod:`dhm.ergonomics.tables`; each multiplier comes back as a
:class:`MultiplierRecord` saying how it was derived and whether every row it used is verified.
The method, the tables and what is unverified are in ``docs/ergonomics.md``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from decimal import ROUND_HALF_UP, Decimal
from typing import Literal

import numpy as np
import numpy.typing as npt

from dhm.body.strength import JointStrength
from dhm.ergonomics.actions import parse_actions
from dhm.ergonomics.mvc import mvc_percent, strength_coverage
from dhm.ergonomics.series import as_series, sample_step_s
from dhm.ergonomics.shift import Shift, hours_without_recovery, in_cycle_recovery
from dhm.ergonomics.tables import (
    DURATION_FILE,
    FORCE_FILE,
    PARAMETER_FILE,
    POSTURE_JOINTS,
    RECOVERY_FILE,
    TIME_MULTIPLIER_FILE,
    FractionRow,
    PostureCriterion,
    band_table,
    duration_table,
    force_table,
    parameter,
    posture_criteria,
    recovery_table,
    time_fraction_table,
)
from dhm.errors import InputError

Side = Literal["right", "left"]
Grip = Literal["power", "pinch", "palmar", "hook", "none"]
GRIPS: tuple[Grip, ...] = ("power", "pinch", "palmar", "hook", "none")

#: Side-free dofs of one upper limb, as ``LimbMotion`` carries them (docs/body.md).
UPPER_LIMB_DOFS: tuple[str, ...] = ("shoulder_flexion", "shoulder_abduction", "shoulder_rotation",
                                    "elbow_flexion", "forearm_pronation", "wrist_flexion",
                                    "wrist_deviation")

MULTIPLIERS: tuple[str, ...] = ("force", "posture", "repetitiveness", "additional", "recovery",
                                "duration")

def _dof_series(what: str, raw: Mapping[str, npt.ArrayLike], n: int) -> dict[str, np.ndarray]:
    unknown = sorted(set(raw) - set(UPPER_LIMB_DOFS))
    missing = [d for d in UPPER_LIMB_DOFS if d not in raw]
    if unknown or missing:
        raise InputError(f"{what} should have exactly the dofs {', '.join(UPPER_LIMB_DOFS)}; "
                         f"unknown: {', '.join(unknown) or 'none'}; "
                         f"missing: {', '.join(missing) or 'none'}")
    return {d: as_series(f"{what}[{d!r}]", raw[d], n) for d in UPPER_LIMB_DOFS}


@dataclass(frozen=True, eq=False)
class LimbMotion:
    """One upper limb over one work cycle, as the simulation produced it.

    Attributes:
        side: ``right`` or ``left``.
        time_s: Uniform sample times over the simulated part of the cycle [s], shape (n,).
        angles_rad: Side-free dof (:data:`UPPER_LIMB_DOFS`) to joint angle samples [rad], in
            the anatomical conventions of docs/body.md.
        torques_nm: The same dofs to joint torque samples [N m].
        technical_actions: The limb's actions in the cycle (``ocra_actions.csv`` names).
        grip: Grip type held during the simulated part of the cycle.
        simulated_s: Simulated duration of the actions [s]; the rest of the cycle is idle.
    """

    side: Side
    time_s: np.ndarray
    angles_rad: Mapping[str, np.ndarray]
    torques_nm: Mapping[str, np.ndarray]
    technical_actions: tuple[str, ...]
    grip: Grip
    simulated_s: float

    def __post_init__(self) -> None:
        if self.side not in ("right", "left"):
            raise InputError(f"side should be 'right' or 'left', got {self.side!r}")
        if self.grip not in GRIPS:
            raise InputError(f"grip should be one of {', '.join(GRIPS)}, got {self.grip!r}")
        time_s = as_series("time_s", self.time_s, None)
        dt = sample_step_s(time_s)
        n = time_s.shape[0]
        sim = float(self.simulated_s)
        if not math.isfinite(sim) or sim <= 0.0:
            raise InputError(f"simulated_s should be > 0, got {self.simulated_s!r}")
        if abs(n * dt - sim) > 2.0 * dt + 1e-9:
            raise InputError(f"simulated_s {sim:g} s does not match time_s ({n} samples of "
                             f"{dt:g} s)")
        actions = tuple(self.technical_actions)
        parse_actions(actions)
        object.__setattr__(self, "time_s", time_s)
        object.__setattr__(self, "angles_rad", _dof_series("angles_rad", self.angles_rad, n))
        object.__setattr__(self, "torques_nm", _dof_series("torques_nm", self.torques_nm, n))
        object.__setattr__(self, "technical_actions", actions)
        object.__setattr__(self, "simulated_s", sim)


@dataclass(frozen=True, kw_only=True)
class AdditionalFactors:
    """Additional risk factors of the task (OCRA AdM).

    Attributes:
        gloves: Gloves inadequate for the task are worn.
        vibration: Vibrating tools are used.
        precision: High-precision work (placing within about 1-2 mm).
        cold: Work with cold objects or in a cold environment.
        impact: The hand is used as a hammer, or the skin is compressed locally (ISO 11228-3
            lists "compression or impact" among the additional factors).
        fraction_of_cycle: Fraction of the cycle time the factors are present (1 = throughout).
    """

    gloves: bool = False
    vibration: bool = False
    precision: bool = False
    cold: bool = False
    fraction_of_cycle: float = 1.0
    impact: bool = False

    def __post_init__(self) -> None:
        f = float(self.fraction_of_cycle)
        if not 0.0 <= f <= 1.0:
            raise InputError("fraction_of_cycle should be in [0, 1], "
                             f"got {self.fraction_of_cycle!r}")
        object.__setattr__(self, "fraction_of_cycle", f)

    @property
    def present(self) -> tuple[str, ...]:
        """Names of the factors present."""
        flags = {"gloves": self.gloves, "vibration": self.vibration,
                 "precision": self.precision, "cold": self.cold, "impact": self.impact}
        return tuple(name for name, on in flags.items() if on)


@dataclass(frozen=True)
class MultiplierRecord:
    """One OCRA multiplier with how it was derived.

    Attributes:
        name: ``force``, ``posture``, ``repetitiveness``, ``additional``, ``recovery`` or
            ``duration``.
        value: The multiplier [-].
        basis: One line saying how the value was derived.
        inputs: The numbers it was derived from (fractions of cycle time, %MVC, hours, ...).
        governing: What set the value (the dof, joint or rule), or empty.
        table: The table file the value was read from.
        rows: Lines of that table that were used.
        verified: True only if every table row used is verified in a source.
    """

    name: str
    value: float
    basis: str
    inputs: Mapping[str, float] = field(default_factory=dict)
    governing: str = ""
    table: str = ""
    rows: tuple[int, ...] = ()
    verified: bool = False


def _check_samples(what: str, series: Mapping[str, np.ndarray], active_fraction: float) -> None:
    if not 0.0 <= active_fraction <= 1.0:
        raise InputError(f"active_fraction should be in [0, 1], got {active_fraction!r}")
    lengths = {np.shape(v) for v in series.values()}
    if len(lengths) > 1:
        raise InputError(f"{what} series should all have the same shape, got {sorted(lengths)}")


def _interp(x: float, xs: Sequence[float], ys: Sequence[float]) -> float:
    return float(np.interp(x, xs, ys))


def _bracket(x: float, xs: Sequence[float], lines: Sequence[int]) -> tuple[int, ...]:
    """Lines of the table rows used for ``x`` (one at or beyond the ends, else the two around)."""
    if x <= xs[0]:
        return (lines[0],)
    if x >= xs[-1]:
        return (lines[-1],)
    i = int(np.searchsorted(xs, x, side="right"))
    return (lines[i - 1],) if xs[i - 1] == x else (lines[i - 1], lines[i])


def force_multiplier(mvc: Mapping[str, np.ndarray], active_fraction: float) -> MultiplierRecord:
    """FoM from the limb's average effort over the cycle.

    The effort of the limb at an instant is its most loaded joint (the largest %MVC over the
    dofs); its average over the cycle counts the idle part (``1 - active_fraction``) as no
    effort. FoM and the Borg CR-10 level are interpolated in ``ocra_force.csv``. FoM is 0.01
    when the limb is at or above ``peak_force_mvc_percent`` (50 %) for at least
    ``peak_force_fraction`` (10 %) of the cycle.

    Args:
        mvc: Dof to %MVC samples over the simulated part of the cycle (:func:`mvc_percent`).
        active_fraction: Simulated part of the cycle / cycle time [-].
    """
    if not mvc:
        raise InputError("no %MVC series: the strength table covers none of the limb's dofs")
    _check_samples("%MVC", mvc, active_fraction)
    limb = np.max(np.vstack(list(mvc.values())), axis=0)
    mean = float(np.mean(limb)) * active_fraction
    peak_level = parameter("peak_force_mvc_percent")
    peak_share = parameter("peak_force_fraction")
    peak_fraction = float(np.mean(limb >= peak_level.value)) * active_fraction
    rows = force_table()
    xs = [r.mvc_percent for r in rows]
    lines = [r.line for r in rows]
    borg = _interp(mean, xs, [r.borg_cr10 for r in rows])
    joint_means = {d: float(np.mean(v)) * active_fraction for d, v in mvc.items()}
    governing = max(joint_means, key=lambda d: joint_means[d])
    inputs = {"mean_mvc_percent": mean, "borg_cr10": borg, "peak_fraction": peak_fraction}
    inputs |= {f"{d} mean_mvc_percent": m for d, m in joint_means.items()}
    if peak_fraction >= peak_share.value:
        return MultiplierRecord(
            "force", rows[-1].fom,
            f"peaks >= {peak_level.value:g} %MVC for {peak_fraction:.1%} of the cycle "
            f"(>= {peak_share.value:.0%}): FoM = {rows[-1].fom:g}",
            inputs, governing, FORCE_FILE, (lines[-1],),
            rows[-1].verified and peak_level.verified and peak_share.verified)
    used = _bracket(mean, xs, lines)
    fom = _interp(mean, xs, [r.fom for r in rows])
    return MultiplierRecord(
        "force", fom,
        f"average effort {mean:.1f} %MVC (Borg CR-10 {borg:.2f}; most loaded on average: "
        f"{governing}) -> FoM {fom:.3f}",
        inputs, governing, FORCE_FILE, used,
        all(r.verified for r in rows if r.line in used))


def _excursion_mask(angle_deg: np.ndarray, amplitude_deg: float,
                    hysteresis_deg: float) -> np.ndarray:
    """Samples inside monotonic movements that span at least ``amplitude_deg``.

    Turning points are found with a hysteresis band, so reversals smaller than
    ``hysteresis_deg`` (noise, controller tremor) do not split a movement. A movement runs from
    the last sample of the extreme it leaves to the first sample of the extreme it reaches, so
    holds at either end are not part of it.
    """
    x = angle_deg
    mask = np.zeros(x.shape[0], dtype=bool)

    def mark(start: int, end: int) -> None:
        if abs(x[end] - x[start]) >= amplitude_deg:
            mask[start:end + 1] = True

    trend, lo, hi, start, ext = 0, 0, 0, 0, 0
    for i in range(1, x.shape[0]):
        a = x[i]
        if trend == 0:
            lo = i if a <= x[lo] else lo
            hi = i if a >= x[hi] else hi
            if a - x[lo] >= hysteresis_deg:
                trend, start, ext = 1, lo, i
            elif x[hi] - a >= hysteresis_deg:
                trend, start, ext = -1, hi, i
        elif (a - x[ext]) * trend > 0.0:
            ext = i
        elif (x[ext] - a) * trend >= hysteresis_deg:
            mark(start, ext)
            held = x[ext:i] * trend
            start = ext + held.shape[0] - 1 - int(np.argmax(held[::-1]))
            trend, ext = -trend, i
    if trend != 0:
        mark(start, ext)
    return mask


def _criterion_mask(c: PostureCriterion, angles_deg: Mapping[str, np.ndarray]) -> np.ndarray:
    a = angles_deg[c.dof]
    if c.test == "above":
        return a > c.threshold_deg
    if c.test == "below":
        return a < c.threshold_deg
    return _excursion_mask(a, c.threshold_deg,
                           parameter("elbow_excursion_hysteresis_deg").value)


def _fraction_multiplier(rows: Sequence[FractionRow],
                         fraction: float) -> tuple[float, tuple[int, ...]]:
    """Multiplier at a fraction of cycle time: 1 below the first row, interpolated above it."""
    if fraction < rows[0].fraction:
        return 1.0, ()
    xs = [r.fraction for r in rows]
    return (_interp(fraction, xs, [r.value for r in rows]),
            _bracket(fraction, xs, [r.line for r in rows]))


def posture_fractions(angles_rad: Mapping[str, npt.ArrayLike], grip: Grip,
                      active_fraction: float) -> dict[str, float]:
    """Fraction of the cycle time beyond each posture criterion and each joint.

    Returns:
        ``"<joint>: <criterion>"`` and ``"<joint>"`` (any of its criteria) to the fraction of
        cycle time [-]; the idle part of the cycle counts as neutral.
    """
    if grip not in GRIPS:
        raise InputError(f"grip should be one of {', '.join(GRIPS)}, got {grip!r}")
    deg = {d: np.degrees(np.asarray(v, dtype=float)) for d, v in angles_rad.items()}
    _check_samples("angle", deg, active_fraction)
    out: dict[str, float] = {}
    for joint in POSTURE_JOINTS:
        crits = [c for c in posture_criteria() if c.joint == joint]
        if joint == "grip":
            awkward = grip in {c.criterion for c in crits}
            out[f"grip: {grip}"] = active_fraction if awkward else 0.0
            out["grip"] = out[f"grip: {grip}"]
            continue
        union: np.ndarray | None = None
        for c in crits:
            if c.dof not in deg:
                raise InputError(f"posture needs the angle of {c.dof}")
            mask = _criterion_mask(c, deg)
            out[f"{joint}: {c.criterion}"] = float(np.mean(mask)) * active_fraction
            union = mask if union is None else union | mask
        out[joint] = 0.0 if union is None else float(np.mean(union)) * active_fraction
    return out


def posture_multiplier(angles_rad: Mapping[str, npt.ArrayLike], grip: Grip,
                       active_fraction: float) -> MultiplierRecord:
    """PoM: the lowest multiplier over shoulder, elbow, wrist and grip.

    Each joint's multiplier comes from the fraction of cycle time it is beyond any of its
    criteria (``ocra_posture.csv``), through ``ocra_time_multipliers.csv`` (posture rows).
    """
    fractions = posture_fractions(angles_rad, grip, active_fraction)
    table = time_fraction_table("posture")
    per_joint: dict[str, tuple[float, tuple[int, ...]]] = {
        j: _fraction_multiplier(table, fractions[j]) for j in POSTURE_JOINTS}
    governing = min(POSTURE_JOINTS, key=lambda j: (per_joint[j][0], -fractions[j]))
    value, used = per_joint[governing]
    inputs = dict(fractions) | {f"{j} PoM": per_joint[j][0] for j in POSTURE_JOINTS}
    verified = (all(r.verified for r in table if r.line in used)
                and all(c.verified for c in posture_criteria()))
    basis = (f"lowest PoM {value:.3f} at the {governing} (beyond its criteria for "
             f"{fractions[governing]:.1%} of the cycle)" if used else
             "every joint beyond its criteria for less than "
             f"{table[0].fraction:.0%} of the cycle: PoM = 1")
    return MultiplierRecord("posture", value, basis, inputs, governing if used else "",
                            TIME_MULTIPLIER_FILE, used, verified)


def repetitiveness_multiplier(cycle_time_s: float, technical_actions: Iterable[str],
                              stereotypy: bool | None = None) -> MultiplierRecord:
    """ReM: ``rem_stereotypy`` (0.7) when the work is stereotyped, else 1.

    Args:
        cycle_time_s: Cycle time [s].
        technical_actions: The limb's actions in the cycle.
        stereotypy: True or False when known; None derives it: stereotyped when the cycle is
            shorter than ``stereotypy_cycle_s`` (15 s) or one counted action makes more than
            ``stereotypy_action_share`` (half) of the counted actions (a stand-in for "the same
            actions fill more than half of the cycle time", since dhm has no per-action times).
    """
    rem = parameter("rem_stereotypy")
    cycle_limit = parameter("stereotypy_cycle_s")
    share_limit = parameter("stereotypy_action_share")
    counted: dict[str, float] = {}
    for a in parse_actions(technical_actions):
        if a.count > 0.0:
            counted[a.action] = counted.get(a.action, 0.0) + a.count
    total = sum(counted.values())
    top = max(counted, key=lambda k: counted[k]) if counted else ""
    share = counted[top] / total if total > 0.0 else 0.0
    inputs = {"cycle_time_s": float(cycle_time_s), "largest_action_share": share}
    verified = rem.verified
    if stereotypy is not None:
        reason = "stereotypy given by the caller" if stereotypy else "no stereotypy (caller)"
        stereo = bool(stereotypy)
    elif cycle_time_s < cycle_limit.value:
        stereo = True
        reason = f"cycle {cycle_time_s:g} s < {cycle_limit.value:g} s"
        verified = verified and cycle_limit.verified
    elif share > share_limit.value:
        stereo = True
        reason = f"{top!r} is {share:.0%} of the counted actions (> {share_limit.value:.0%})"
        verified = verified and share_limit.verified
    else:
        stereo = False
        reason = (f"cycle >= {cycle_limit.value:g} s and no action above "
                  f"{share_limit.value:.0%} of the counted actions")
        verified = cycle_limit.verified and share_limit.verified
    value = rem.value if stereo else 1.0
    return MultiplierRecord("repetitiveness", value, f"{reason}: ReM = {value:g}", inputs,
                            "stereotypy" if stereo else "", PARAMETER_FILE,
                            (rem.line,) if stereo else (), verified)


def additional_multiplier(factors: AdditionalFactors) -> MultiplierRecord:
    """AdM from the fraction of cycle time additional factors are present."""
    present = factors.present
    table = time_fraction_table("additional")
    if not present:
        return MultiplierRecord("additional", 1.0, "no additional factors: AdM = 1",
                                {"fraction_of_cycle": 0.0}, "", TIME_MULTIPLIER_FILE, (), True)
    value, used = _fraction_multiplier(table, factors.fraction_of_cycle)
    return MultiplierRecord(
        "additional", value,
        f"{', '.join(present)} for {factors.fraction_of_cycle:.0%} of the cycle: AdM = {value:.3f}",
        {"fraction_of_cycle": factors.fraction_of_cycle}, ", ".join(present),
        TIME_MULTIPLIER_FILE, used, all(r.verified for r in table if r.line in used))


def recovery_multiplier(shift: Shift, *, cycle_time_s: float | None = None,
                        simulated_s: float | None = None) -> MultiplierRecord:
    """RcM from the shift's hours without adequate recovery (:mod:`dhm.ergonomics.shift`).

    When the cycle is known and its idle part is an adequate recovery
    (:func:`~dhm.ergonomics.shift.in_cycle_recovery`), every hour counts as recovered.
    Fractional hours are interpolated in ``ocra_recovery.csv``; beyond 8 h the 8 h row applies.
    """
    rows = recovery_table()
    xs = [r.hours for r in rows]
    lines = [r.line for r in rows]
    inside = (cycle_time_s is not None and simulated_s is not None
              and in_cycle_recovery(cycle_time_s, simulated_s))
    if inside:
        hours = 0.0
        rule = (f"idle {cycle_time_s - simulated_s:g} s of each {cycle_time_s:g} s cycle "  # type: ignore[operator]
                "is an adequate recovery")
        extra = (parameter("in_cycle_recovery_min_s").verified
                 and parameter("recovery_work_ratio").verified)
    else:
        hours = hours_without_recovery(shift)
        rule = f"{hours:.2f} h of the shift without adequate recovery"
        extra = parameter("recovery_work_ratio").verified
    used = _bracket(hours, xs, lines)
    value = _interp(hours, xs, [r.rcm for r in rows])
    return MultiplierRecord("recovery", value, f"{rule}: RcM = {value:.3f}",
                            {"hours_without_recovery": hours}, "in-cycle" if inside else "",
                            RECOVERY_FILE, used,
                            extra and all(r.verified for r in rows if r.line in used))


def duration_multiplier(repetitive_min: float) -> MultiplierRecord:
    """DuM from the net duration of repetitive work in the shift [min]."""
    t = float(repetitive_min)
    if not math.isfinite(t) or t <= 0.0:
        raise InputError(f"repetitive_min should be > 0, got {repetitive_min!r}")
    row = next(r for r in duration_table() if r.admits(t))
    return MultiplierRecord("duration", row.value,
                            f"{t:g} min of net repetitive work: DuM = {row.value:g}",
                            {"repetitive_min": t}, "", DURATION_FILE, (row.line,), row.verified)


@dataclass(frozen=True)
class TaskFactors:
    """One repetitive task of one limb reduced to its OCRA terms.

    Attributes:
        actions_per_cycle: Technical actions per cycle, ``n_TC``.
        cycle_time_s: Cycle time, ``ct`` [s].
        repetitive_min: Net repetitive time of this task in the shift, ``t_j`` [min].
        force: FoM record.
        posture: PoM record.
        repetitiveness: ReM record.
        additional: AdM record.
        actions_verified: True only if every counting rule used is verified.
    """

    actions_per_cycle: float
    cycle_time_s: float
    repetitive_min: float
    force: MultiplierRecord
    posture: MultiplierRecord
    repetitiveness: MultiplierRecord
    additional: MultiplierRecord
    actions_verified: bool = False

    @property
    def actions_per_min(self) -> float:
        """Frequency ``f = n_TC 60 / ct`` [actions/min]."""
        return self.actions_per_cycle * 60.0 / self.cycle_time_s

    @property
    def ata(self) -> float:
        """Actual technical actions of this task in the shift, ``f t`` [-]."""
        return self.actions_per_min * self.repetitive_min

    def partial_rta(self, frequency_constant: float) -> float:
        """``k_f FoM PoM ReM AdM t`` of this task, before RcM and DuM [-]."""
        return (frequency_constant * self.force.value * self.posture.value
                * self.repetitiveness.value * self.additional.value * self.repetitive_min)


def _check_cycle(cycle_time_s: float, simulated_s: float) -> float:
    ct = float(cycle_time_s)
    if not math.isfinite(ct) or ct <= 0.0:
        raise InputError(f"cycle_time_s should be > 0, got {cycle_time_s!r}")
    if simulated_s > ct + 1e-9:
        raise InputError(f"simulated part {simulated_s:g} s is longer than the cycle {ct:g} s")
    return ct


def task_factors(motion: LimbMotion, cycle_time_s: float, repetitive_min: float,
                 factors: AdditionalFactors, strengths: Iterable[JointStrength], *,
                 stereotypy: bool | None = None) -> TaskFactors:
    """The OCRA terms of one task of one limb from its simulated cycle.

    Args:
        motion: The limb over one cycle.
        cycle_time_s: Cycle time, simulated part plus idle [s].
        repetitive_min: Net repetitive time of the task in the shift [min].
        factors: Additional factors.
        strengths: The subject's peak torques (:func:`dhm.body.strength.joint_strengths`).
        stereotypy: See :func:`repetitiveness_multiplier`.

    Raises:
        InputError: Out-of-domain inputs (cycle shorter than the simulated part, no strength
            data for any dof, ...).
    """
    ct = _check_cycle(cycle_time_s, motion.simulated_s)
    t = float(repetitive_min)
    if not math.isfinite(t) or t <= 0.0:
        raise InputError(f"repetitive_min should be > 0, got {repetitive_min!r}")
    active = motion.simulated_s / ct
    counted = parse_actions(motion.technical_actions)
    mvc = mvc_percent(motion.torques_nm, strengths)
    return TaskFactors(
        actions_per_cycle=sum((a.count for a in counted), 0.0),
        cycle_time_s=ct,
        repetitive_min=t,
        force=force_multiplier(mvc, active),
        posture=posture_multiplier(motion.angles_rad, motion.grip, active),
        repetitiveness=repetitiveness_multiplier(ct, motion.technical_actions, stereotypy),
        additional=additional_multiplier(factors),
        actions_verified=all(a.verified for a in counted),
    )


@dataclass(frozen=True)
class OcraTotals:
    """ATA, RTA and the index of one limb over the shift.

    Attributes:
        ata: Actual technical actions in the shift [-].
        rta: Reference technical actions in the shift [-].
        index: ``ata / rta`` (``inf`` when RTA is 0, e.g. RcM = 0).
    """

    ata: float
    rta: float
    index: float


def ocra_totals(tasks: Sequence[TaskFactors], recovery: MultiplierRecord,
                duration: MultiplierRecord) -> OcraTotals:
    """``ATA = sum f_j t_j``; ``RTA = sum (k_f FoM PoM ReM AdM t_j) RcM DuM``; their ratio.

    For several tasks, pass the DuM of their total repetitive time (the multitask formulation
    of ISO 11228-3 Table 3, recalled; not checked against the standard).
    """
    if not tasks:
        raise InputError("ocra_totals needs at least one task")
    k = parameter("frequency_constant").value
    ata = sum(task.ata for task in tasks)
    rta = sum(task.partial_rta(k) for task in tasks) * recovery.value * duration.value
    if rta > 0.0:
        index = ata / rta
    else:
        index = math.inf if ata > 0.0 else 0.0
    return OcraTotals(ata, rta, index)


def ocra_band(index: float, scheme: Literal["three", "five"] = "three") -> str:
    """Risk band of an OCRA index.

    The bands are stated on one decimal, so the index is first rounded half-up to one decimal:
    2.24 is green, 2.25 yellow (three-band: <= 2.2 green, 2.3-3.5 yellow, > 3.5 red; five-band:
    adds light red up to 4.5, red up to 9.0, violet above).

    Raises:
        InputError: A negative or NaN index, or an unknown scheme.
    """
    if scheme not in ("three", "five"):
        raise InputError(f"band scheme should be 'three' or 'five', got {scheme!r}")
    if math.isnan(index) or index < 0.0:
        raise InputError(f"OCRA index should be >= 0, got {index!r}")
    rounded = (math.inf if math.isinf(index) else
               float(Decimal(repr(float(index))).quantize(Decimal("0.1"), ROUND_HALF_UP)))
    return next(b.band for b in band_table(scheme) if rounded <= b.upper_index)


@dataclass(frozen=True)
class OcraResult:
    """The OCRA assessment of one upper limb over the shift.

    Attributes:
        side: ``right`` or ``left``.
        index: OCRA index ``ata / rta``.
        band: Three-band zone (``green``, ``yellow``, ``red``; EN 1005-5 Table D.3).
        band5: Five-band zone (``green``, ``yellow``, ``light red``, ``red``, ``violet``).
        actions_per_min: Actual technical actions per minute, ``f``.
        ata: Actual technical actions in the shift, ``f t``.
        rta: Reference technical actions in the shift.
        frequency_constant: ``k_f`` [actions/min] (30).
        technical_actions_per_cycle: ``n_TC``.
        cycle_time_s: Cycle time [s].
        repetitive_min: Net repetitive time ``t`` [min].
        multipliers: ``force``, ``posture``, ``repetitiveness``, ``additional``, ``recovery``,
            ``duration`` to their records.
        peak_mvc_percent: Dof to its peak %MVC over the cycle.
        dofs_without_strength: Dofs with no strength data (left out of the force multiplier).
        verified: True only if every table row and counting rule used is verified.
    """

    side: Side
    index: float
    band: str
    band5: str
    actions_per_min: float
    ata: float
    rta: float
    frequency_constant: float
    technical_actions_per_cycle: float
    cycle_time_s: float
    repetitive_min: float
    multipliers: Mapping[str, MultiplierRecord]
    peak_mvc_percent: Mapping[str, float]
    dofs_without_strength: tuple[str, ...]
    verified: bool


def assess_limb(motion: LimbMotion, cycle_time_s: float, shift: Shift,
                factors: AdditionalFactors, strengths: Iterable[JointStrength], *,
                stereotypy: bool | None = None) -> OcraResult:
    """OCRA index of one upper limb doing one repetitive task for ``shift.repetitive_min``.

    Args:
        motion: The limb over one simulated cycle.
        cycle_time_s: Cycle time, simulated part plus idle [s].
        shift: The shift (net repetitive time, breaks, lunch).
        factors: Additional factors of the task.
        strengths: The subject's peak torques (:func:`dhm.body.strength.joint_strengths`).
        stereotypy: See :func:`repetitiveness_multiplier`.

    Raises:
        InputError: Out-of-domain inputs.
    """
    table = tuple(strengths)
    task = task_factors(motion, cycle_time_s, shift.repetitive_min, factors, table,
                        stereotypy=stereotypy)
    recovery = recovery_multiplier(shift, cycle_time_s=task.cycle_time_s,
                                   simulated_s=motion.simulated_s)
    duration = duration_multiplier(shift.repetitive_min)
    totals = ocra_totals([task], recovery, duration)
    records = {"force": task.force, "posture": task.posture,
               "repetitiveness": task.repetitiveness, "additional": task.additional,
               "recovery": recovery, "duration": duration}
    mvc = mvc_percent(motion.torques_nm, table)
    coverage = strength_coverage(UPPER_LIMB_DOFS, table)
    k = parameter("frequency_constant")
    verified = (k.verified and task.actions_verified and all(r.verified for r in records.values())
                and all(b.verified for b in band_table("three")))
    return OcraResult(
        side=motion.side,
        index=totals.index,
        band=ocra_band(totals.index, "three"),
        band5=ocra_band(totals.index, "five"),
        actions_per_min=task.actions_per_min,
        ata=totals.ata,
        rta=totals.rta,
        frequency_constant=k.value,
        technical_actions_per_cycle=task.actions_per_cycle,
        cycle_time_s=task.cycle_time_s,
        repetitive_min=task.repetitive_min,
        multipliers=records,
        peak_mvc_percent={d: float(np.max(v)) for d, v in mvc.items()},
        dofs_without_strength=tuple(d for d, c in coverage.items() if c == "no strength data"),
        verified=verified,
    )


__all__ = [
    "GRIPS", "MULTIPLIERS", "UPPER_LIMB_DOFS", "AdditionalFactors",
    "Grip", "LimbMotion", "MultiplierRecord", "OcraResult", "OcraTotals", "Side", "TaskFactors",
    "additional_multiplier", "assess_limb", "duration_multiplier", "force_multiplier",
    "ocra_band", "ocra_totals", "posture_fractions", "posture_multiplier", "recovery_multiplier",
    "repetitiveness_multiplier", "task_factors",
]
