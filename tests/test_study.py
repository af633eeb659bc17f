"""Parameter studies: manikin family geometry, batch runs, failures, reruns, executors."""

from __future__ import annotations

import json
import math
import shutil
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from dhm.body.tables import ansur_percentiles
from dhm.errors import InputError
from dhm.study import Body, dask_executor, family, parse_population, percentile_body, run_study
from dhm.study.population import ellipse_radius, mahalanobis

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "instrument_panel_clip.yaml"


@pytest.mark.parametrize("sex", ["male", "female"])
@pytest.mark.parametrize(("n_points", "probability"), [(8, 0.9), (5, 0.95), (1, 0.5)])
def test_family_points_lie_on_the_ellipse(sex: str, n_points: int, probability: float) -> None:
    bodies = family(sex, n_points, probability)
    assert len(bodies) == n_points + 1
    assert len({b.label for b in bodies}) == len(bodies)
    mean = bodies[0]
    assert mahalanobis(sex, mean.stature_m, mean.mass_kg) == 0.0
    c = math.sqrt(-2.0 * math.log(1.0 - probability))
    assert ellipse_radius(probability) == pytest.approx(c, abs=1e-12)
    for b in bodies[1:]:
        assert b.sex == sex
        assert abs(mahalanobis(sex, b.stature_m, b.mass_kg) - c) < 1e-9


def test_family_includes_the_ansur_mean_and_follows_the_correlation() -> None:
    bodies = family("male")
    assert (bodies[0].stature_m, bodies[0].mass_kg) == (1.756, 85.5)
    short_light, tall_heavy = bodies[1], bodies[5]
    assert short_light.stature_m < 1.756 and short_light.mass_kg < 85.5
    assert tall_heavy.stature_m > 1.756 and tall_heavy.mass_kg > 85.5
    assert bodies[1].stature_m + bodies[5].stature_m == pytest.approx(2 * 1.756, abs=1e-12)


@pytest.mark.parametrize("sex", ["male", "female"])
def test_fifth_percentile_stature_is_not_paired_with_fifth_percentile_mass(sex: str) -> None:
    table = ansur_percentiles(sex)  # type: ignore[arg-type]
    p5_stature = table["stature"].values[5] / 1000.0
    p5_mass = table["mass"].values[5]
    bodies = family(sex, n_points=36)
    shortest = min(bodies, key=lambda b: b.stature_m)
    assert shortest.stature_m < p5_stature
    assert shortest.mass_kg > p5_mass + 3.0
    # On the ellipse the shortest person has about the mean mass of people of that stature
    # (mu_m + r sd_m z), not the 5th-percentile mass.
    import dhm.study.population as pop

    s_mu, s_sd, m_mu, m_sd, r = pop.ANSUR_II_MOMENTS[sex]
    conditional = m_mu + r * m_sd * (shortest.stature_m - s_mu) / s_sd
    assert shortest.mass_kg == pytest.approx(conditional, abs=1.0)


def test_bad_family_and_body_inputs_are_rejected() -> None:
    with pytest.raises(InputError, match="probability"):
        family("male", probability=1.0)
    with pytest.raises(InputError, match="n_points"):
        family("male", n_points=0)
    with pytest.raises(InputError, match="sex"):
        family("robot")
    with pytest.raises(InputError, match="label"):
        Body("../escape", "male", 1.75, 80.0)
    with pytest.raises(InputError, match="percentile"):
        percentile_body("male", 42)


def test_parse_population() -> None:
    bodies = parse_population("family:female:4:0.95, male:p95, male:1.95:70")
    assert [b.label for b in bodies] == [
        "female_mean", "female_p95_00", "female_p95_01", "female_p95_02", "female_p95_03",
        "male_p95", "male_1.950m_70.0kg"]
    assert bodies[-1] == Body("male_1.950m_70.0kg", "male", 1.95, 70.0)
    assert parse_population("family:male") == family("male")
    for bad in ("family", "male:p42", "male:tall", "robot:1.7:70", "male:p95,male:p95"):
        with pytest.raises(InputError):
            parse_population(bad)


def test_dask_executor_without_distributed_says_what_to_install() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        with pytest.raises(InputError, match="pip install distributed"), \
                dask_executor("tcp://127.0.0.1:1"):
            pass
    else:
        pytest.skip("distributed is installed")


def test_run_study_rejects_duplicate_labels(tmp_path: Path) -> None:
    body = percentile_body("male", 50)
    with pytest.raises(InputError, match="unique"):
        run_study(SCENARIO, [body, body], tmp_path / "s")


BODIES = (percentile_body("female", 50), percentile_body("male", 95),
          Body("giant", "male", 5.0, 85.0))


def _rows(path: Path) -> list[str]:
    return path.read_text(encoding="utf-8").splitlines()


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("study") / "w1"
    result = run_study(SCENARIO, BODIES, out, workers=1, iterations=1)
    assert result.jobs_run == 3
    return out


def test_impossible_body_fails_alone_and_the_others_succeed(one_worker: Path) -> None:
    doc = json.loads((one_worker / "study.json").read_text(encoding="utf-8"))
    records = {r["label"]: r for r in doc["records"]}
    assert [r["label"] for r in doc["records"]] == [b.label for b in BODIES]
    assert doc["failed"] == ["giant"]
    giant = records["giant"]
    assert giant["status"] == "failed"
    assert giant["error"].startswith("InputError: stature_m must be between")
    assert "got 5.0" in giant["error"]
    assert not (one_worker / "bodies" / "giant").exists()
    for label in ("female_p50", "male_p95"):
        r = records[label]
        assert r["status"] == "ok" and r["error"] is None
        assert r["ocra_right"] > 0 and r["band_right"] in {"green", "yellow", "red"}
        assert r["peak_mvc_percent"] > 0 and r["max_shoulder_elevation_deg"] > 0
        assert 0.0 <= r["shoulder_beyond_80_fraction"] <= 1.0
        # The pinch grip of the clipping hand holds for most of the cycle; the posture inputs
        # of the report are what the columns carry.
        assert 0.3 < r["grip_fraction"] <= 1.0
        assert 0.0 < r["elbow_beyond_fraction"] <= 1.0 and 0.0 < r["wrist_beyond_fraction"] <= 1.0
        summary_now = json.loads((one_worker / "bodies" / label / "summary.json").read_text())
        inputs = summary_now["ocra"]["right"]["multipliers"]["posture"]["inputs"]
        assert r["grip_fraction"] == inputs["grip"]
        folder = one_worker / "bodies" / label
        for name in ("summary.json", "timeseries.csv", "report.pdf", "recording.rrd"):
            assert (folder / name).stat().st_size > 0
        summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
        assert summary["operator"]["stature_m"] == r["stature_m"]
    rows = _rows(one_worker / "study.csv")
    assert rows[0].startswith("label,sex,stature_m,mass_kg,status,ocra_right")
    assert "wall_time_s" not in rows[0]
    assert (one_worker / "study.pdf").read_bytes().startswith(b"%PDF")
    assert len(rows) == 4 and rows[3].startswith("giant,male,5.0,85.0,failed,")


def test_two_workers_give_the_same_study_csv(one_worker: Path, tmp_path: Path) -> None:
    out = tmp_path / "w2"
    result = run_study(SCENARIO, BODIES, out, workers=2, iterations=1)
    assert result.jobs_run == 3
    assert (out / "study.csv").read_bytes() == (one_worker / "study.csv").read_bytes()


def test_rerun_does_no_work(one_worker: Path) -> None:
    before = (one_worker / "study.csv").read_bytes()
    outputs = sorted((one_worker / "bodies").rglob("*"))
    stamps = [(p, p.stat().st_mtime_ns) for p in outputs]
    result = run_study(SCENARIO, BODIES[:2], one_worker, workers=2, iterations=1)
    assert result.jobs_run == 0 and result.skipped == ("female_p50", "male_p95")
    # Nothing of the bodies' outputs is rewritten (a rerun that redid the work would replace them).
    assert sorted((one_worker / "bodies").rglob("*")) == outputs
    assert [(p, p.stat().st_mtime_ns) for p in outputs] == stamps
    # With the failed body too: only it runs again (failures are retried), in a thread here.
    with ThreadPoolExecutor(max_workers=1) as pool:
        result = run_study(SCENARIO, BODIES, one_worker, executor=pool, iterations=1)
    assert result.jobs_run == 1 and result.skipped == ("female_p50", "male_p95")
    assert (one_worker / "study.csv").read_bytes() == before


class _DeletingExecutor:
    """Submits to another executor, deleting the scenario's folder before the first job."""

    def __init__(self, executor, folder: Path) -> None:
        self.executor, self.folder = executor, folder

    def submit(self, *args, **kwargs):
        if self.folder.exists():
            shutil.rmtree(self.folder)
        return self.executor.submit(*args, **kwargs)


def test_dask_jobs_need_no_shared_disk(one_worker: Path, tmp_path: Path, monkeypatch) -> None:
    distributed = pytest.importorskip(
        "distributed", reason="Dask is optional: pip install distributed to run this test")
    inbox = tmp_path / "inbox"
    shutil.copytree(SCENARIO.parent, inbox, ignore=shutil.ignore_patterns("arm_*", "*_hand*"))
    elsewhere = tmp_path / "workers_cwd"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the workers start in a folder without the scenario
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        executor = _DeletingExecutor(client.get_executor(), inbox)
        result = run_study(inbox / SCENARIO.name, BODIES, tmp_path / "dask",
                           executor=executor, iterations=1)
    assert not inbox.exists() and list(elsewhere.iterdir()) == []
    assert result.jobs_run == 3
    assert ((tmp_path / "dask" / "study.csv").read_bytes()
            == (one_worker / "study.csv").read_bytes())
    here, there = tmp_path / "dask" / "bodies" / "female_p50", one_worker / "bodies" / "female_p50"
    for name in ("timeseries.csv", "report.pdf"):
        assert (here / name).read_bytes() == (there / name).read_bytes()
    a, b = (json.loads((d / "summary.json").read_text()) for d in (here, there))
    a.pop("timing"), b.pop("timing")  # the wall time, the one entry that may differ
    assert a == b


def test_worst_case_posture_is_stored_and_drawn(one_worker: Path) -> None:
    from dhm.study.report import study_pdf_bytes
    from dhm.study.run import worst_record

    doc = json.loads((one_worker / "study.json").read_text(encoding="utf-8"))
    worst = worst_record(doc["records"])
    ok = [r for r in doc["records"] if r["status"] == "ok"]
    assert worst is not None and worst["ocra_right"] == max(r["ocra_right"] for r in ok)
    assert worst_record([r for r in doc["records"] if r["status"] != "ok"]) is None
    for r in ok:
        posture = json.loads((one_worker / "bodies" / r["label"] / "posture.json").read_text())
        segments = np.asarray(posture["segments_m"])
        assert segments.shape[1:] == (2, 3) and len(segments) >= 39
        # Standing on the floor: the soles near z = 0 and the vertex about stature high.
        assert abs(segments[..., 2].min()) < 0.02
        assert 0.85 * r["stature_m"] < segments[..., 2].max() < 1.02 * r["stature_m"]
        # The working hand's palm is one of the segment ends.
        ends = segments.reshape(-1, 3)
        assert np.min(np.linalg.norm(ends - np.asarray(posture["hand_m"]), axis=1)) < 0.05
    with_posture = study_pdf_bytes(doc["records"], "s.yaml", "0" * 64, posture | {"label": "x"})
    assert len(with_posture) > len(study_pdf_bytes(doc["records"], "s.yaml", "0" * 64)) + 5000


def test_a_job_of_a_scenario_without_meshes_unpacks_into_a_fresh_folder(tmp_path: Path) -> None:
    # The low bin and overhead scenarios have boxes only: every study job of theirs failed
    # with FileNotFoundError when the input folder was created only as a mesh's parent.
    from dhm.study.job import JobInputs

    scenario = Path(__file__).resolve().parents[1] / "scenarios" / "low_bin_clip.yaml"
    inputs = JobInputs.read(scenario, "0" * 64, ())
    path = inputs.unpack(tmp_path / "job" / "input")
    assert path.read_bytes() == scenario.read_bytes()
