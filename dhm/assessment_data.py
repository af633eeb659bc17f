"""What an assessment of a workstation scenario produced: the data the reports are written from.

The pipeline (simulated cycle -> ergonomics) fills an :class:`Assessment`; ``dhm.report``
writers turn it into ``summary.json``, ``timeseries.csv``, ``report.pdf`` and
``recording.rrd``. Arrays are sampled every control period (10 ms) of the assessed (last)
learning trial.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from dhm.body.subject import Subject
from dhm.ergonomics.force import LimbEffort
from dhm.ergonomics.iso11226 import PostureFinding
from dhm.ergonomics.ocra import OcraResult

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Box:
    """A workstation box in the operator's frame (x forward, y left, z up).

    Attributes:
        name: Box name.
        center_m: Centre [m].
        size_m: Full sizes [m].
        rpy_deg: Roll, pitch, yaw [deg].
    """

    name: str
    center_m: tuple[float, float, float]
    size_m: tuple[float, float, float]
    rpy_deg: tuple[float, float, float]


@dataclass(frozen=True)
class ActionTiming:
    """One action of the cycle in time.

    Attributes:
        hand: ``right`` or ``left``.
        action: ``reach``, ``grasp``, ``move``, ``position``, ``clip``, ``release``, ``return``.
        insert: The insert it acts on, if any.
        start_s: Start [s].
        duration_s: Duration [s].
        how: How the duration was found.
        via_m: The planned hand path's via-points [m], between its start and its end.
    """

    hand: str
    action: str
    insert: str | None
    start_s: float
    duration_s: float
    how: str
    via_m: tuple[tuple[float, float, float], ...] = ()


@dataclass(frozen=True, eq=False)
class HandChannel:
    """What one hand exerts and how it holds, per sample of the assessed trial.

    Attributes:
        force_n: Force the hand exerts on what it holds or pushes (n, 3) [N], world axes.
        magnitude_n: Its magnitude (n,) [N].
        grip: Grip in use per sample (``none`` when nothing is held).
        percent: The force over the strength of the grip in use (n,) [%MVC].
        strength_n: Grip kind to the subject's maximal force in it [N].
        simulated_n: The simulated load on the palm alone (n,) [N] (``magnitude_n`` is the
            larger of it and the push the clips demand).
    """

    force_n: FloatArray
    magnitude_n: FloatArray
    grip: tuple[str, ...]
    percent: FloatArray
    strength_n: dict[str, float]
    simulated_n: FloatArray | None = None


@dataclass(frozen=True)
class LearningPoint:
    """One learning trial's summary.

    Attributes:
        iteration: Trial number, from 1.
        pos_error_m: Mean hand position error [m].
        rot_error_rad: Mean hand orientation error [rad].
        stiffness_norm: Mean learned stiffness norm [N m/rad].
        torque_norm: Mean learned torque norm [N m].
    """

    iteration: int
    pos_error_m: float
    rot_error_rad: float
    stiffness_norm: float
    torque_norm: float


@dataclass(frozen=True)
class ReportMeta:
    """Who assessed which station when (the scenario's ``meta`` block).

    Attributes:
        station: The workstation's name or number.
        analyst: Who made the assessment.
        date: Its date, ``YYYY-MM-DD``, or None when the scenario gives none.
        notes: Free text.
    """

    station: str = ""
    analyst: str = ""
    date: str | None = None
    notes: str = ""


@dataclass(frozen=True)
class Recommendation:
    """A change to the work and its effect on the OCRA index, computed.

    Attributes:
        text: The change in plain words.
        factor: What it changes (``recovery``, ``cycle_time``, ``grip``, ``gloves``, ...).
        side: The limb whose index it is computed for.
        index_before: The limb's OCRA index as assessed.
        index_after: Its index with the change, or None when the change moves the body and
            needs a new simulation.
        how: ``rescoring`` (the same simulated motion scored with the changed scenario) or
            ``needs a new simulation``.
        changes: Dotted scenario field path to its new value, e.g.
            ``{"cycle.cycle_time_s": 24.0}`` (empty when it needs a new simulation).
    """

    text: str
    factor: str
    side: str
    index_before: float
    index_after: float | None
    how: str
    changes: dict[str, object] = field(default_factory=dict)


@dataclass(frozen=True, eq=False)
class Assessment:
    """A whole assessment.

    Attributes:
        scenario_name: The scenario's name.
        scenario_file: The scenario file name.
        scenario_sha256: Its sha256.
        dhm_version: dhm version.
        subject: The operator.
        working_hand: ``right`` or ``left`` (with two hands, the one with more actions).
        cycle_time_s: Cycle time [s].
        time_s: Sample times of the assessed trial (n,) [s].
        joint_names: The 39 joint names, in the column order of ``q_rad`` and ``tau_nm``.
        q_rad: Joint angles (n, 39) [rad], anatomical signs (docs/body.md).
        base_q: Root configuration (n, 7): position [m] and quaternion (x, y, z, w).
        tau_nm: Joint torques (n, 39) [N m].
        mvc_percent: Joint name to %MVC time series (n,), where strength data exist.
        hand_m: Working hand (palm) position (n, 3) [m].
        hand_ref_m: Its reference (n, 3) [m].
        hand_force_n: Magnitude of the load on the working hand (n,) [N].
        com_m: Whole-body CoM (n, 3) [m].
        ocra: Side to OCRA result; a side with no technical action is absent.
        peak_mvc_percent: Joint name to peak %MVC over the trial.
        iso11226: ISO 11226 findings.
        actions: The cycle's actions in time.
        learning: Per-trial learning summaries.
        urdf: The body's URDF (for the recording and pictures).
        boxes: Workstation boxes.
        meshes: Workstation meshes: (name, path, position_m, rpy_deg, scale).
        sim_time_s: Simulated time of all trials [s].
        wall_time_s: Wall time of the whole assessment [s].
        sweep_point: The sweep parameter values applied to the scenario (names with units,
            ``dhm.study.sweep``), empty for the scenario as written.
        other_hand: The second working hand of a two-handed cycle, else None.
        other_hand_m: Its palm position (n, 3) [m], or None.
        other_hand_ref_m: Its reference (n, 3) [m], or None.
        other_hand_force_n: Magnitude of the load on it (n,) [N], or None.
        inserts_m: Insert name to its centre over the trial (n, 3) [m]: waiting at the pick,
            carried in the hand, seated at the clip.
        hand_channels: Side to the hand's force and grip per sample.
        efforts: Side to the limb's effort per sample (largest %MVC over the arm joints and
            the hand) and its governing channel.
        pace: Declared pace as a multiple of the Fitts-law pace.
        idle_is_recovery: The cycle's idle time is a declared pause (OCRA in-cycle recovery).
        meta: Station, analyst, date and notes (the scenario's ``meta`` block).
        description: The scenario's description.
        recommendations: Changes to the work with their computed effect on the index.
        panel: Name of the workstation's panel (box or mesh), for the pictures.
        insert_size_m: Insert name to its edge length [m].
    """

    scenario_name: str
    scenario_file: str
    scenario_sha256: str
    dhm_version: str
    subject: Subject
    working_hand: str
    cycle_time_s: float
    time_s: FloatArray
    joint_names: tuple[str, ...]
    q_rad: FloatArray
    base_q: FloatArray
    tau_nm: FloatArray
    mvc_percent: dict[str, FloatArray]
    hand_m: FloatArray
    hand_ref_m: FloatArray
    hand_force_n: FloatArray
    com_m: FloatArray
    ocra: dict[str, OcraResult]
    peak_mvc_percent: dict[str, float]
    iso11226: tuple[PostureFinding, ...]
    actions: tuple[ActionTiming, ...]
    learning: tuple[LearningPoint, ...]
    urdf: Path
    boxes: tuple[Box, ...] = ()
    meshes: tuple[tuple[str, Path, tuple[float, float, float], tuple[float, float, float],
                        float], ...] = field(default_factory=tuple)
    sim_time_s: float = 0.0
    wall_time_s: float = 0.0
    sweep_point: dict[str, float] = field(default_factory=dict)
    other_hand: str | None = None
    other_hand_m: FloatArray | None = None
    other_hand_ref_m: FloatArray | None = None
    other_hand_force_n: FloatArray | None = None
    inserts_m: dict[str, FloatArray] = field(default_factory=dict)
    hand_channels: dict[str, HandChannel] = field(default_factory=dict)
    efforts: dict[str, LimbEffort] = field(default_factory=dict)
    pace: float = 1.0
    idle_is_recovery: bool = False
    meta: ReportMeta = field(default_factory=ReportMeta)
    description: str = ""
    recommendations: tuple[Recommendation, ...] = ()
    panel: str = ""
    insert_size_m: dict[str, float] = field(default_factory=dict)

    @property
    def hands(self) -> tuple[str, ...]:
        """The working hands, ``working_hand`` first."""
        return (self.working_hand,) if self.other_hand is None else (self.working_hand,
                                                                     self.other_hand)
