"""One study job: a body (at a sweep point) assessed from data, returning data.

A job is a top-level function of plain data (:func:`assess_body_job`), so it pickles for a
spawned local process pool and for a Dask cluster's executor alike. It needs no disk it shares
with the client: it receives the scenario's text and its meshes' bytes (:class:`JobInputs`),
builds its own body, Pinocchio model and PyBullet client in a private temporary folder, and
returns its record with the bytes of every output file (:class:`JobResult`).
"""

from __future__ import annotations

import json
import time
import traceback
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dhm.errors import InputError
from dhm.study.sweep import SweepPoint

#: Columns of ``study.csv``, in order. Wall time is not among them (it differs from run to
#: run); it is in ``study.json``.
CSV_COLUMNS: tuple[str, ...] = (
    "label", "sex", "stature_m", "mass_kg", "status", "ocra_right", "band_right", "ocra_left",
    "band_left", "peak_mvc_percent", "peak_mvc_joint", "max_shoulder_elevation_deg",
    "shoulder_beyond_80_fraction", "elbow_beyond_fraction", "wrist_beyond_fraction",
    "grip_fraction", "error",
)

#: Per joint group, the OCRA posture input (share of the cycle beyond any of its criteria) a
#: ``<group>_beyond_fraction`` column reports.
_BEYOND_COLUMNS = {"elbow_beyond_fraction": "elbow", "wrist_beyond_fraction": "wrist",
                   "grip_fraction": "grip"}

RECORD_FILE = "record.json"
#: The OCRA criteria of the ``shoulder_beyond_80_fraction`` column (``ocra_posture.csv``).
SHOULDER_80_CRITERIA = ("flexion > 80 deg", "abduction > 80 deg")


def csv_columns(parameters: Sequence[str] = ()) -> tuple[str, ...]:
    """Columns of ``study.csv``: :data:`CSV_COLUMNS`, plus the sweep's after ``mass_kg``.

    With a sweep: one column per swept parameter (names with units), then ``point`` (the point
    label).
    """
    if not parameters:
        return CSV_COLUMNS
    at = CSV_COLUMNS.index("mass_kg") + 1
    return (*CSV_COLUMNS[:at], *parameters, "point", *CSV_COLUMNS[at:])

#: Per body: the stick figure at peak load (as in its report.pdf), for the study's worst case.
POSTURE_FILE = "posture.json"


def job_name(record: Mapping[str, Any]) -> str:
    """How a job is named in messages: the body label, with a sweep ``<label>/<point>``."""
    point = record.get("point")
    return record["label"] if point is None else f"{record['label']}/{point}"


def base_record(label: str, sex: str, stature_m: float, mass_kg: float,
                 point: SweepPoint | None = None) -> dict[str, Any]:
    """A job's record before it runs: the body (and point), every result column empty."""
    swept: dict[str, Any] = {} if point is None else point.as_dict() | {"point": point.label}
    return {"label": label, "sex": sex, "stature_m": float(stature_m),
            "mass_kg": float(mass_kg), **swept, "status": "ok", "ocra_right": None,
            "band_right": None, "ocra_left": None, "band_left": None, "peak_mvc_percent": None,
            "peak_mvc_joint": None, "max_shoulder_elevation_deg": None,
            "shoulder_beyond_80_fraction": None, **dict.fromkeys(_BEYOND_COLUMNS),
            "error": None, "wall_time_s": None}


def error_record(base: dict[str, Any], exc: BaseException) -> dict[str, Any]:
    """``base`` marked failed, with the error's type and message on one line."""
    message = " ".join(str(exc).split()) or traceback.format_exception_only(exc)[-1].strip()
    return base | {"status": "failed", "error": f"{type(exc).__name__}: {message}"}


@dataclass(frozen=True)
class JobInputs:
    """Everything a job reads, as data: a worker needs no disk shared with the client.

    Attributes:
        scenario_name: The scenario's file name.
        scenario_bytes: The scenario file's contents.
        files: The files it refers to (its meshes), as (path relative to the scenario's
            folder, contents) pairs.
        scenario_sha256: The scenario hash the client saw, stored for reruns.
    """

    scenario_name: str
    scenario_bytes: bytes
    files: tuple[tuple[str, bytes], ...]
    scenario_sha256: str

    @classmethod
    def read(cls, scenario: Path, sha256: str, mesh_paths: Iterable[Path]) -> JobInputs:
        """The inputs of a scenario file whose meshes lie inside its folder (as validated)."""
        folder = scenario.parent.resolve()
        files = tuple(sorted((p.resolve().relative_to(folder).as_posix(), p.read_bytes())
                             for p in mesh_paths))
        return cls(scenario.name, scenario.read_bytes(), files, sha256)

    def unpack(self, folder: Path) -> Path:
        """Write the scenario and its files under ``folder``; return the scenario's path."""
        # Created here: a scenario without meshes has no file whose parent would create it.
        folder.mkdir(parents=True, exist_ok=True)
        for rel, data in self.files:
            path = folder / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
        path = folder / self.scenario_name
        path.write_bytes(self.scenario_bytes)
        return path


@dataclass(frozen=True)
class JobResult:
    """What a job returns: its record and, when it succeeded, its output files' bytes.

    Attributes:
        record: The study record (see :func:`assess_body_job`).
        files: The body folder's files as (relative path, contents) pairs; empty on failure.
    """

    record: dict[str, Any]
    files: tuple[tuple[str, bytes], ...] = ()


def assess_body_job(inputs: JobInputs, label: str, sex: str, stature_m: float, mass_kg: float,
                    iterations: int | None,
                    point: Mapping[str, float] | None = None) -> JobResult:
    """Assess one body (at one sweep point) from data; never raises if it fails.

    The job works in a private temporary folder of its own machine, which it removes, also when
    it is stopped by SIGTERM.

    Args:
        inputs: The scenario and its meshes, as data.
        label: The body's label.
        sex: ``male`` or ``female``.
        stature_m: Stature [m].
        mass_kg: Mass [kg].
        iterations: Learning trials (None: the scenario's).
        point: Sweep parameter values applied to the scenario (names with units,
            ``dhm.study.sweep``), or None for the scenario as written.

    Returns:
        The record: label, sex, stature, mass, with a point its parameter values and
        ``point`` (its label), ``status`` (``ok`` or ``failed``), OCRA index
        and band per limb (None for a limb without actions), the largest peak %MVC and its
        joint, the largest upper-arm elevation [deg] of either arm, the largest fraction of the
        cycle with a shoulder beyond 80 deg (flexion or abduction, OCRA posture inputs),
        ``error`` (``Type: message`` or None) and the job's wall time [s]; with the output
        files of the body folder when it succeeded.
    """
    import tempfile

    t0 = time.perf_counter()
    try:
        swept = None if point is None else SweepPoint.of(point)
    except InputError as exc:
        return JobResult(error_record(base_record(label, sex, stature_m, mass_kg), exc))
    base = base_record(label, sex, stature_m, mass_kg, swept)
    files: tuple[tuple[str, bytes], ...] = ()
    try:
        with tempfile.TemporaryDirectory(prefix="dhm-job-") as work:
            scenario = inputs.unpack(Path(work) / "input")
            out = Path(work) / "output"
            out.mkdir()
            record = _assess(scenario, base, out, iterations, inputs.scenario_sha256, t0,
                             swept)
            files = tuple((p.relative_to(out).as_posix(), p.read_bytes())
                          for p in sorted(out.rglob("*")) if p.is_file())
    except Exception as exc:  # noqa: BLE001 - one failing body must not lose the others
        record = error_record(base, exc)
    record["wall_time_s"] = time.perf_counter() - t0
    return JobResult(record, files)


def write_job(body_dir: Path, result: JobResult) -> None:
    """Write a job's returned files as its body folder, whole or not at all."""
    from dhm.output import output_folder

    with output_folder(body_dir, force=True) as tmp:
        for rel, data in result.files:
            path = tmp / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)


def _assess(scenario: Path, base: dict[str, Any], body_dir: Path, iterations: int | None,
            scenario_sha256: str, t0: float, point: SweepPoint | None) -> dict[str, Any]:
    import numpy as np

    from dhm.assess import assess_scenario
    from dhm.body.subject import subject_from_measures
    from dhm.ergonomics import upper_arm_elevation_deg
    from dhm.report.outputs import write_assessment_outputs
    from dhm.report.pdf import peak_load_sample, stick_segments

    subject = subject_from_measures(base["sex"], base["stature_m"], base["mass_kg"])
    subject = type(subject)(subject.sex, subject.stature_m, subject.mass_kg,
                            f"study body {base['label']} ({subject.description})")
    record = dict(base)
    a = assess_scenario(scenario, body_dir / "body", iterations=iterations, subject=subject,
                        overrides=None if point is None else point.as_dict())
    for side, result in sorted(a.ocra.items()):
        record[f"ocra_{side}"] = float(result.index)
        record[f"band_{side}"] = result.band
    if a.peak_mvc_percent:
        joint = max(sorted(a.peak_mvc_percent), key=lambda j: a.peak_mvc_percent[j])
        record["peak_mvc_percent"] = float(a.peak_mvc_percent[joint])
        record["peak_mvc_joint"] = joint
    col = {n: i for i, n in enumerate(a.joint_names)}
    elevation = [float(np.max(upper_arm_elevation_deg(
        a.q_rad[:, col[f"{s}_shoulder_flexion"]], a.q_rad[:, col[f"{s}_shoulder_abduction"]])))
        for s in ("r", "l") if f"{s}_shoulder_flexion" in col]
    record["max_shoulder_elevation_deg"] = max(elevation) if elevation else None
    beyond = [share for r in a.ocra.values() for c in SHOULDER_80_CRITERIA
              if (share := r.posture_share("shoulder", c)) is not None]
    record["shoulder_beyond_80_fraction"] = max(beyond) if beyond else None
    for column, group in _BEYOND_COLUMNS.items():
        shares = [share for r in a.ocra.values()
                  if (share := r.posture_share(group)) is not None]
        record[column] = max(shares) if shares else None
    stored = {"scenario_sha256": scenario_sha256, "iterations": iterations,
              **({} if point is None else {"point": point.as_dict()}),
              "record": record | {"wall_time_s": time.perf_counter() - t0}}
    k = peak_load_sample(a)
    posture = {"t_s": float(a.time_s[k]), "working_hand": a.working_hand,
               "hand_m": [float(v) for v in a.hand_m[k]],
               "segments_m": stick_segments(a, k).tolist()}
    write_assessment_outputs(a, body_dir, {RECORD_FILE: json.dumps(stored, indent=2) + "\n",
                                      POSTURE_FILE: json.dumps(posture) + "\n"})
    return record
