"""The main job: a workstation scenario in, an assessment out (``dhm-assess FILE``).

load and validate the scenario -> plan and simulate the work cycle with learning
(``dhm.sim.cycle``) -> take the last trial's joint angles, torques and hand loads -> %MVC,
OCRA per upper limb, ISO 11226 checks (``dhm.ergonomics``) -> an :class:`Assessment` the
reports are written from.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin
from pydantic import ValidationError

from dhm import __version__
from dhm.assessment_data import (
    ActionTiming,
    Assessment,
    Box,
    HandChannel,
    LearningPoint,
    Recommendation,
    ReportMeta,
)
from dhm.body.hand_strength import hand_strength
from dhm.body.strength import joint_strengths
from dhm.body.subject import Subject
from dhm.ergonomics import (
    UPPER_LIMB_DOFS,
    AdditionalFactors,
    ForceExemption,
    LimbEffort,
    LimbMotion,
    OcraResult,
    PostureSeries,
    Shift,
    TimedAction,
    assess_limb,
    force_exemption,
    grip_kind,
    iso11226_checks,
    limb_effort,
    mvc_percent,
    upper_arm_elevation_deg,
)
from dhm.errors import ScenarioError
from dhm.scenario.checks import presimulation_checks
from dhm.scenario.cycle_adapter import cycle_spec_from_scenario
from dhm.scenario.loader import LoadedScenario, load_scenario
from dhm.scenario.model import Scenario
from dhm.scenario.variations import apply_point
from dhm.sim.cycle import CycleRun, simulate_cycle
from dhm.sim.cycle_spec import CLIP_S, CycleSpec
from dhm.sim.runner import minimum_jerk_profile

#: Grips without a norm of their own, rated against another's (dhm assumption).
HAND_STRENGTH_GRIP = {"hook": "power_grip"}
#: Actions whose hand force is a forceful exertion (the EN 1005-3 exemption check).
EXERTIONS = ("clip",)
#: Wrist angles are binned to this resolution [deg] to look up the grip strength they leave.
WRIST_BIN_DEG = 1.0


def assess_scenario(path: Path, work_dir: Path, *, iterations: int | None = None,
                    progress: Callable[[int, int], None] | None = None,
                    subject: Subject | None = None,
                    overrides: Mapping[str, float] | None = None) -> Assessment:
    """Assess one workstation scenario.

    Args:
        path: The scenario file.
        work_dir: Folder for the body model files (kept with the outputs).
        iterations: Learning trials, overriding the scenario's (tests use fewer).
        progress: Called with (trial, trials) after each trial.
        subject: Another operator than the scenario's (parameter studies); its reach is checked
            by the posture solver (ReachError), not by the scenario loader's pre-check.
        overrides: Sweep parameter values applied to the scenario before anything else,
            e.g. ``{"clip_force_n": 40.0}`` (``dhm.scenario.variations``); the scenario's rules, the
            reach pre-check included, are checked again. Recorded in the assessment.

    Raises:
        ScenarioError: Invalid scenario, also once the overrides are applied. ReachError: a
        target out of reach. SimulationError: the simulation failed.
    """
    t0 = time.perf_counter()
    loaded = load_scenario(path)
    if overrides:
        loaded = replace(loaded, scenario=apply_point(loaded.scenario, overrides))
    presimulation_checks(loaded, reach=subject is None)  # exit 3 before any simulation
    spec = cycle_spec_from_scenario(loaded)
    if iterations is not None:
        spec = replace(spec, learning_iterations=iterations)
    if subject is not None:
        spec = replace(spec, subject=subject)
    run = simulate_cycle(spec, work_dir, progress=progress)
    return score_run(loaded, spec, run, overrides=overrides, started_s=t0)


def score_run(loaded: LoadedScenario, spec: CycleSpec, run: CycleRun, *,
              overrides: Mapping[str, float] | None = None,
              started_s: float | None = None, recommend: bool = True) -> Assessment:
    """Score a simulated cycle: %MVC, hand channel, OCRA index and checklist, ISO 11226.

    Only the scenario's ergonomic inputs that do not change the motion (cycle time, shift,
    factors, grips, ``idle_is_recovery``) may differ from those simulated: a rescoring of the
    same trace. With ``recommend``, the working limb is rescored once per candidate change
    (:func:`recommendations`).
    """
    t0 = time.perf_counter() if started_s is None else started_s
    sc = loaded.scenario
    trace = run.history.last_trace
    assert trace is not None
    model = run.controller.model
    names = tuple(model.names[2:])
    q = trace.array("q")
    q_rad, base_q = q[:, 7:], q[:, :7]
    tau = trace.array("tau_nm")
    t = trace.array("time_s")
    col = {n: i for i, n in enumerate(names)}
    hand_force = np.asarray(run.history.force_profiles_n[-1], dtype=float)
    mvc: dict[str, np.ndarray] = {}
    ocra, channels, efforts = {}, {}, {}
    for side in ("right", "left"):
        limb = _score_limb(sc, run, side, q_rad, tau, t, col, hand_force)
        ocra[side], channels[side], efforts[side] = limb.ocra, limb.channel, limb.effort
        mvc |= {f"{side[0]}_{dof}": v for dof, v in limb.joint_mvc.items()}
    series = _posture_series(model, q, t, col)
    hands_m, hands_ref_m = trace.array("hands_m"), trace.array("hands_ref_m")
    parts = trace.array("parts_m")
    inserts_m = {name: parts[:, i] for i, name in enumerate(spec.inserts)}
    other = {"other_hand": spec.hands[1], "other_hand_m": hands_m[:, 1],
             "other_hand_ref_m": hands_ref_m[:, 1],
             "other_hand_force_n": hand_force[:, 1]} if len(spec.hands) > 1 else {}
    return Assessment(
        scenario_name=sc.name, scenario_file=loaded.path.name, scenario_sha256=loaded.sha256,
        dhm_version=__version__, subject=spec.subject, working_hand=spec.hand,
        cycle_time_s=sc.cycle.cycle_time_s, time_s=t, joint_names=names, q_rad=q_rad,
        base_q=base_q, tau_nm=tau, mvc_percent=mvc, hand_m=hands_m[:, 0],
        hand_ref_m=hands_ref_m[:, 0], hand_force_n=hand_force[:, 0],
        com_m=trace.array("com_m"), ocra=ocra,
        peak_mvc_percent={k: _sustained_peak(v) for k, v in mvc.items()},
        iso11226=iso11226_checks(series),
        actions=tuple(ActionTiming(spec.hand_of(s.action), s.action.action, s.action.insert,
                                   s.start_s, s.duration_s, s.how, s.via_m)
                     for s in run.segments),
        learning=tuple(LearningPoint(it.iteration, it.pos_error_m, it.rot_error_rad,
                                     it.stiffness_norm, it.torque_norm)
                       for it in run.history.iterations),
        urdf=run.urdf,
        boxes=tuple(Box(b.name, b.center_m, b.size_m, b.rpy_deg) for b in spec.boxes),
        meshes=tuple((m.name, m.path, m.position_m, m.rpy_deg, m.scale) for m in spec.meshes),
        sim_time_s=run.simulated_s * len(run.history.iterations),
        wall_time_s=time.perf_counter() - t0,
        sweep_point={k: float(v) for k, v in (overrides or {}).items()},
        inserts_m=inserts_m,
        hand_channels=channels,
        efforts=efforts,
        pace=sc.cycle.pace,
        idle_is_recovery=sc.cycle.idle_is_recovery,
        meta=(ReportMeta() if sc.meta is None else
              ReportMeta(sc.meta.station, sc.meta.analyst, sc.meta.date, sc.meta.notes)),
        description=sc.description,
        panel=sc.workstation.panel,
        insert_size_m={i.name: i.size_m for i in sc.inserts},
        recommendations=(recommendations(sc, run, spec.hand, ocra[spec.hand], q_rad, tau, t,
                                         col, hand_force) if recommend else ()),
        **other,
    )


class _Limb(NamedTuple):
    ocra: OcraResult
    channel: HandChannel
    effort: LimbEffort
    joint_mvc: dict[str, np.ndarray]


def _score_limb(sc: Scenario, run: CycleRun, side: str, q_rad: np.ndarray, tau: np.ndarray,
                t: np.ndarray, col: dict[str, int], hand_force: np.ndarray) -> _Limb:
    """One limb's hand channel, effort and OCRA result (index and checklist)."""
    subject = run.spec.subject
    strengths = joint_strengths(subject)
    shift = Shift(duration_min=sc.shift.duration_min, repetitive_min=sc.shift.repetitive_min,
                  breaks=tuple((b.start_min, b.duration_min) for b in sc.shift.breaks),
                  lunch=(None if sc.shift.lunch is None
                         else (sc.shift.lunch.start_min, sc.shift.lunch.duration_min)))
    f = sc.factors
    factors = AdditionalFactors(gloves=f.gloves, vibration=f.vibration, precision=f.precision,
                                cold=f.cold, fraction_of_cycle=f.fraction_of_cycle,
                                impact=f.impact, fractions=f.fractions.given())
    s = side[0]
    angles = {dof: q_rad[:, col[f"{s}_{dof}"]] for dof in UPPER_LIMB_DOFS}
    torques = {dof: tau[:, col[f"{s}_{dof}"]] for dof in UPPER_LIMB_DOFS}
    joint = mvc_percent(torques, strengths, angles_rad=angles)  # strength at each angle
    actions = tuple(a.action for a in sc.cycle.actions if a.hand == side)
    timeline = _timeline(sc, run, side)
    wrist_deg = np.degrees(np.maximum(np.abs(angles["wrist_flexion"]),
                                      np.abs(angles["wrist_deviation"])))
    channel = _hand_channel(sc, run, side, timeline, t, hand_force, subject, wrist_deg)
    effort = limb_effort(joint, channel.percent, channel.grip)
    # A limb without technical actions is still scored, as a checklist scores both: ATA 0
    # gives index 0, and its multipliers show the idle arm's postures and efforts.
    motion = LimbMotion(side=side, time_s=t, angles_rad=angles, torques_nm=torques,
                        technical_actions=actions, grip=grip_kind(sc.cycle.grip),
                        simulated_s=run.simulated_s, grips=channel.grip,
                        hand_force_n=channel.magnitude_n, hand_percent=channel.percent,
                        timeline=timeline, effort_percent=effort.percent,
                        effort_channel=effort.channel)
    result = assess_limb(motion, sc.cycle.cycle_time_s, shift, factors, strengths,
                         idle_is_recovery=sc.cycle.idle_is_recovery,
                         exemption=_exemption(channel, timeline, sc, shift))
    return _Limb(result, channel, effort, joint)


def _hand_strengths_n(subject: Subject, grips: np.ndarray, wrist_deg: np.ndarray,
                      gloves: bool) -> np.ndarray:
    """The subject's maximal force in the grip in use at each sample [N] (NaN where none).

    Norms by sex and stature percentile, gloves and the wrist's deviation from the norms'
    test posture (the larger of flexion and deviation, binned to :data:`WRIST_BIN_DEG`) as
    :func:`dhm.body.hand_strength.hand_strength` gives them.
    """
    out = np.full(len(grips), np.nan)
    bins = np.round(np.asarray(wrist_deg, dtype=float) / WRIST_BIN_DEG) * WRIST_BIN_DEG
    cache: dict[tuple[str, float], float] = {}
    for k, (grip, dev) in enumerate(zip(grips, bins, strict=True)):
        if grip == "none":
            continue
        key = (str(grip), float(dev))
        if key not in cache:
            cache[key] = hand_strength(subject, HAND_STRENGTH_GRIP.get(key[0], key[0]),
                                       gloves=gloves, wrist_deviation_deg=key[1]).force_n
        out[k] = cache[key]
    return out


def _timeline(sc: Scenario, run: CycleRun, side: str) -> tuple[TimedAction, ...]:
    """The actions of one hand in time, each with its grip (none while reaching or returning).

    The grip of an action is its own, else its insert's, else the cycle's.
    """
    inserts = {i.name: i for i in sc.inserts}
    out: list[TimedAction] = []
    for action, seg in zip(sc.cycle.actions, run.segments, strict=True):
        if action.hand != side:
            continue
        insert = inserts.get(action.insert) if action.insert else None
        grip = action.grip or (insert.grip if insert is not None else None) or sc.cycle.grip
        held = action.action not in ("reach", "return")
        out.append(TimedAction(action.action, seg.start_s, seg.duration_s,
                               grip_kind(grip) if held else "none", action.insert))
    return tuple(out)


def _required_push_n(timeline: tuple[TimedAction, ...], forces: dict[str, float],
                     t: np.ndarray) -> np.ndarray:
    """The push each clip demands of the hand, per sample [N].

    It rises to the insert's ``clip_force_n`` over the push (minimum jerk, ``CLIP_S``), is
    held to the end of the clip action (its ``clip_hold_s``) and relaxes over the release, as
    the simulation schedules the clip's load (``dhm.sim.cycle``).
    """
    out = np.zeros(len(t))
    for i, a in enumerate(timeline):
        if a.action != "clip" or a.insert is None:
            continue
        f = forces[a.insert]
        inside = (t >= a.start_s) & (t < a.end_s)
        out[inside] = [f * minimum_jerk_profile((tk - a.start_s) / CLIP_S)[0] for tk in t[inside]]
        nxt = timeline[i + 1] if i + 1 < len(timeline) else None
        if nxt is not None and nxt.action == "release" and nxt.duration_s > 0.0:
            rel = (t >= nxt.start_s) & (t < nxt.end_s)
            out[rel] = [f * (1.0 - minimum_jerk_profile((tk - nxt.start_s) / nxt.duration_s)[0])
                        for tk in t[rel]]
    return out


def _hand_channel(sc: Scenario, run: CycleRun, side: str, timeline: tuple[TimedAction, ...],
                  t: np.ndarray, hand_force: np.ndarray, subject: Subject,
                  wrist_deg: np.ndarray) -> HandChannel:
    """The force the hand exerts and the grip in use, per sample.

    The magnitude is the larger of the simulated load on the palm (``force_profiles_n``: the
    held part's weight and the clip's reaction, which falls short of the clip force when the
    palm lags its push) and the push the clip demands (:func:`_required_push_n`): a clip does
    not seat below its clip force, and an ergonomist rates the push at that force. It points
    against the clip direction during a clip and its release, down while a part is carried.
    """
    hands = run.spec.hands
    simulated = (hand_force[:, hands.index(side)] if side in hands else np.zeros(len(t)))
    inserts = {i.name: i for i in sc.inserts}
    required = _required_push_n(timeline, {n: i.clip_force_n for n, i in inserts.items()}, t)
    magnitude = np.maximum(simulated, required)
    grips = np.full(len(t), "none", dtype=object)
    direction = np.zeros((len(t), 3))
    for a in timeline:
        inside = (t >= a.start_s) & (t < a.end_s)
        grips[inside] = a.grip
        if a.grip != "none":
            direction[inside] = (0.0, 0.0, -1.0)
    for a in timeline:
        if a.action in ("clip", "release") and a.insert is not None:
            inside = (t >= a.start_s) & (t < a.end_s)
            direction[inside] = -np.asarray(inserts[a.insert].clip_direction, dtype=float)
    strength_at = _hand_strengths_n(subject, grips, wrist_deg, sc.factors.gloves)
    held = grips != "none"
    percent = np.zeros(len(t))
    percent[held] = 100.0 * magnitude[held] / strength_at[held]
    # The report's strength per grip: at the wrist's test posture (its largest value).
    strength = {str(g): hand_strength(subject, HAND_STRENGTH_GRIP.get(str(g), str(g)),
                                      gloves=sc.factors.gloves).force_n
                for g in sorted(set(grips.tolist()) - {"none"})}
    return HandChannel(force_n=magnitude[:, None] * direction, magnitude_n=magnitude,
                       grip=tuple(grips.tolist()), percent=percent, strength_n=strength,
                       simulated_n=simulated)


def _exemption(channel: HandChannel, timeline: tuple[TimedAction, ...], sc: Scenario,
               shift: Shift) -> ForceExemption:
    """The EN 1005-3 exemption check of the hand's forceful exertions (the clips)."""
    pushes = [a for a in timeline if a.action in EXERTIONS]
    k = int(np.argmax(channel.magnitude_n))
    grip = channel.grip[k] if channel.grip[k] != "none" else grip_kind(sc.cycle.grip)
    return force_exemption(float(channel.magnitude_n[k]), grip, float(len(pushes)),
                           max((a.duration_s for a in pushes), default=0.0),
                           sc.cycle.cycle_time_s, shift.repetitive_min)


#: Peak exertions are read over this window [samples of 10 ms]: a single control period's torque
#: spike (a contact transient) is not an exertion an ergonomist would report.
PEAK_WINDOW_SAMPLES = 5


def _sustained_peak(series: np.ndarray) -> float:
    """Largest 50 ms moving mean of a %MVC series."""
    if len(series) < PEAK_WINDOW_SAMPLES:
        return float(np.max(series))
    kernel = np.ones(PEAK_WINDOW_SAMPLES) / PEAK_WINDOW_SAMPLES
    return float(np.max(np.convolve(series, kernel, mode="valid")))


def _inclination_deg(rotation: np.ndarray) -> float:
    # Angle of the frame's up axis from the vertical, forward positive (ISO 11226).
    up = rotation[:, 2]
    return float(np.degrees(np.arctan2(up[0], up[2])))


def _posture_series(model: pin.Model, q: np.ndarray, t: np.ndarray,
                    col: dict[str, int]) -> PostureSeries:
    data = model.createData()
    thorax, head = model.getFrameId("thorax"), model.getFrameId("head")
    trunk, head_deg = np.empty(len(t)), np.empty(len(t))
    for k, qk in enumerate(q):
        pin.framesForwardKinematics(model, data, qk)
        trunk[k] = _inclination_deg(data.oMf[thorax].rotation)
        head_deg[k] = _inclination_deg(data.oMf[head].rotation)
    arms = {side: upper_arm_elevation_deg(q[:, 7 + col[f"{side[0]}_shoulder_flexion"]],
                                          q[:, 7 + col[f"{side[0]}_shoulder_abduction"]])
            for side in ("right", "left")}
    return PostureSeries(time_s=t, trunk_inclination_deg=trunk, head_inclination_deg=head_deg,
                         upper_arm_elevation_deg=arms)


# --- Recommendations: the same motion rescored with one ergonomic input changed ------------

#: A break added by a recommendation [min] and the cycle time's lengthening [-].
BREAK_MIN = 10.0
CYCLE_TIME_FACTOR = 1.2


def apply_changes(sc: Scenario, changes: Mapping[str, object]) -> Scenario:
    """``sc`` with each dotted field path set, validated again.

    Paths as ``"cycle.cycle_time_s"`` or ``"inserts.0.grip"`` (list items by index).

    Raises:
        ScenarioError: The changed scenario breaks a rule.
    """
    data = sc.model_dump()
    for path, value in changes.items():
        *parents, last = path.split(".")
        node = data
        for part in parents:
            node = node[int(part)] if isinstance(node, list | tuple) else node[part]
        node[int(last) if isinstance(node, list | tuple) else last] = value
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(f"{sc.name}: the change {dict(changes)} makes the scenario "
                            f"invalid: {exc.errors()[0]['msg']}") from None


def _longest_stretch_min(sc: Scenario) -> tuple[float, float]:
    """(start, end) [min] of the longest stretch of the shift without a break or lunch."""
    pauses = sorted([(b.start_min, b.duration_min) for b in sc.shift.breaks]
                    + ([] if sc.shift.lunch is None
                       else [(sc.shift.lunch.start_min, sc.shift.lunch.duration_min)]))
    edges = [0.0] + [x for s, d in pauses for x in (s, s + d)] + [sc.shift.duration_min]
    gaps = [(edges[i], edges[i + 1]) for i in range(0, len(edges), 2)]
    return max(gaps, key=lambda g: (g[1] - g[0], -g[0]))


def _clock(minutes: float) -> str:
    return f"{int(minutes // 60)} h {int(round(minutes % 60)):02d}"


def _candidates(sc: Scenario, grips: set[str]) -> list[tuple[str, str, dict[str, object]]]:
    """(factor, text, changes) of each change that keeps the motion as simulated."""
    out: list[tuple[str, str, dict[str, object]]] = []
    start, end = _longest_stretch_min(sc)
    if end - start > 2 * BREAK_MIN:
        at = float(round((start + end - BREAK_MIN) / 2.0))
        breaks = sorted([b.model_dump() for b in sc.shift.breaks]
                        + [{"start_min": at, "duration_min": BREAK_MIN}],
                        key=lambda b: b["start_min"])
        pauses = sum(b["duration_min"] for b in breaks) + (
            0.0 if sc.shift.lunch is None else sc.shift.lunch.duration_min)
        change: dict[str, object] = {"shift.breaks": breaks}
        if sc.shift.repetitive_min > sc.shift.duration_min - pauses:
            change["shift.repetitive_min"] = sc.shift.duration_min - pauses
        out.append(("recovery", f"a {BREAK_MIN:.0f} min break at {_clock(at)} (the longest "
                    f"stretch without a pause, {_clock(start)} to {_clock(end)})", change))
    ct = sc.cycle.cycle_time_s
    out.append(("cycle_time", f"cycle time {ct:.1f} s -> {CYCLE_TIME_FACTOR * ct:.1f} s "
                "(fewer parts per operator)", {"cycle.cycle_time_s": CYCLE_TIME_FACTOR * ct}))
    if any(g.endswith("pinch") for g in grips):
        change = {"cycle.grip": "power_grip"}
        change |= {f"inserts.{i}.grip": "power_grip" for i, x in enumerate(sc.inserts)
                   if x.grip is not None}
        change |= {f"cycle.actions.{i}.grip": "power_grip"
                   for i, x in enumerate(sc.cycle.actions) if x.grip is not None}
        out.append(("grip", "a power grip instead of the pinch (a handle or a larger clip "
                    "head to hold)", change))
    if sc.factors.gloves:
        out.append(("gloves", "no gloves, or gloves that do not hamper the grip",
                    {"factors.gloves": False}))
    if not sc.cycle.idle_is_recovery:
        out.append(("idle", "the cycle's idle time made a real pause (no other work in it)",
                    {"cycle.idle_is_recovery": True}))
    half = float(round(sc.shift.repetitive_min / 2.0))
    out.append(("rotation", f"job rotation: {half:.0f} min of this task per shift instead of "
                f"{sc.shift.repetitive_min:.0f} min", {"shift.repetitive_min": half}))
    return out


def recommendations(sc: Scenario, run: CycleRun, side: str, base: OcraResult,
                    q_rad: np.ndarray, tau: np.ndarray, t: np.ndarray, col: dict[str, int],
                    hand_force: np.ndarray) -> tuple[Recommendation, ...]:
    """Changes that lower the working limb's OCRA index, each with the index it gives.

    Each candidate of :func:`_candidates` is applied to the scenario and the same simulated
    cycle is scored again (:func:`_score_limb`); those that lower the index are kept, the
    largest effect first. A posture driver (shoulder, elbow, wrist) adds a change of the
    workstation, which moves the body: it needs a new simulation, and its effect is not given.
    """
    grips = {a.grip for a in _timeline(sc, run, side)} - {"none"}
    out: list[Recommendation] = []
    for factor, text, change in _candidates(sc, grips):
        try:
            changed = apply_changes(sc, change)
        except ScenarioError:
            continue  # a change the scenario's rules refuse is not offered
        after = _score_limb(changed, run, side, q_rad, tau, t, col, hand_force).ocra.index
        if after < base.index - 1e-9:
            out.append(Recommendation(text, factor, side, base.index, after, "rescoring",
                                      change))
    out.sort(key=lambda r: (r.index_after, r.factor))
    posture = base.multipliers.get("posture")
    if posture is not None and posture.value < 1.0 and posture.governing != "grip":
        where = {"shoulder": "lower the panel and the clip positions (try it: dhm-assess study "
                             "FILE --sweep panel_height_offset_m=-0.1,-0.2)",
                 "elbow": "turn the clips or the panel so the forearm stays near neutral",
                 "wrist": "turn the clips or the panel so the wrist stays straight"}
        out.append(Recommendation(
            where.get(posture.governing, f"change the {posture.governing} posture"),
            "posture", side, base.index, None, "needs a new simulation"))
    return tuple(out)
