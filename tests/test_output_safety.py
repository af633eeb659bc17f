"""Output folders never destroy input, and interrupted runs leave nothing half-written.

The refusals are checked through the real console script (exit 6, before any simulation); the
signal tests send SIGINT and SIGTERM to a real assessment and to a real 2-worker study.
"""

import hashlib
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

from dhm.errors import OutputError, OutputRefusedError
from dhm.output import OUTPUT_MARKER, check_output_folder, output_folder

REPO = Path(__file__).resolve().parents[1]
SCENARIO = REPO / "scenarios" / "instrument_panel_clip.yaml"
CLI = [sys.executable, "-m", "dhm.cli"]


def _as_from_a_terminal() -> None:
    # A run started from a terminal has Ctrl-C's default disposition; a test session started
    # as a background job of a non-interactive shell ignores SIGINT, and its children would
    # inherit that (POSIX), so the child restores the default before it starts.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _tree_digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture()
def workdir(tmp_path: Path) -> Path:
    """A user's folder: the scenario, its mesh folder and an unrelated file."""
    shutil.copy(SCENARIO, tmp_path / SCENARIO.name)
    shutil.copytree(REPO / "scenarios" / "meshes", tmp_path / "meshes")
    (tmp_path / "notes.txt").write_text("not dhm's\n")
    return tmp_path


@pytest.mark.parametrize("force", [False, True])
@pytest.mark.parametrize("target", [".", "..", "meshes", SCENARIO.name, "notes.txt/out", "/"])
def test_refused_output_folders_leave_every_input_byte_identical(workdir, target, force):
    before = _tree_digest(workdir)
    t0 = time.perf_counter()
    proc = subprocess.run([*CLI, SCENARIO.name, "-o", target, "--iterations", "1",
                           *(["--force"] if force else [])],
                          cwd=workdir, capture_output=True, text=True, timeout=60)
    elapsed = time.perf_counter() - t0
    assert proc.returncode == 6, proc.stderr
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("dhm-assess: error: ")
    assert elapsed < 2.0 + 1.5  # 2 s budget, plus the interpreter's start under test load
    assert _tree_digest(workdir) == before
    assert sorted(p.name for p in workdir.iterdir()) == [SCENARIO.name, "meshes", "notes.txt"]


def test_the_input_folder_is_refused_even_from_elsewhere(workdir, tmp_path_factory):
    elsewhere = tmp_path_factory.mktemp("cwd")
    with pytest.raises(OutputError, match="holds the input"):
        check_output_folder(workdir, force=True, inputs=(workdir / SCENARIO.name,))
    with pytest.raises(OutputError, match="holds the input"):
        check_output_folder(workdir.parent, force=True, inputs=(workdir / SCENARIO.name,))
    assert elsewhere.exists()


def test_force_replaces_only_a_folder_dhm_wrote(tmp_path):
    out = tmp_path / "out"
    with output_folder(out) as tmp:
        (tmp / "a.txt").write_text("first\n")
    assert (out / OUTPUT_MARKER).is_file() and (out / "a.txt").read_text() == "first\n"
    with pytest.raises(OutputError, match="already exists"):
        check_output_folder(out)
    with output_folder(out, force=True) as tmp:
        (tmp / "b.txt").write_text("second\n")
    assert sorted(p.name for p in out.iterdir()) == [OUTPUT_MARKER, "b.txt"]
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("years of work\n")
    with pytest.raises(OutputRefusedError, match="not written by dhm"):
        check_output_folder(foreign, force=True)
    (tmp_path / "empty").mkdir()
    assert check_output_folder(tmp_path / "empty", force=True) == tmp_path / "empty"


@pytest.mark.parametrize("exc", [KeyboardInterrupt, RuntimeError])
def test_an_interrupted_write_keeps_the_previous_outputs(tmp_path, exc):
    out = tmp_path / "out"
    with output_folder(out) as tmp:
        (tmp / "result.txt").write_text("previous\n")
    before = _tree_digest(out)
    with pytest.raises(exc), output_folder(out, force=True) as tmp:
        (tmp / "result.txt").write_text("half")
        raise exc()
    assert _tree_digest(out) == before
    assert [p.name for p in tmp_path.iterdir()] == ["out"]


def _wait_for(predicate, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return False


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_ends_a_run_with_one_line_and_no_partial_output(workdir, sig, code):
    out = workdir / "out"
    with output_folder(out) as tmp:
        (tmp / "summary.json").write_text("{}\n")
    before = _tree_digest(out)
    proc = subprocess.Popen([*CLI, SCENARIO.name, "-o", "out", "--force", "--iterations", "1"],
                            cwd=workdir, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=_as_from_a_terminal)
    # The run is under way once its temporary sibling folder exists and the body is built.
    assert _wait_for(lambda: any((p / "body").exists() for p in workdir.glob(".out-tmp-*")), 60)
    time.sleep(0.5)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == code
    assert err == "dhm-assess: interrupted\n"
    assert not list(workdir.glob(".out-*"))
    assert _tree_digest(out) == before


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_stops_a_two_worker_study_and_its_workers(workdir, sig):
    proc = subprocess.Popen([*CLI, "study", SCENARIO.name, "-o", "st", "--workers", "2",
                             "--iterations", "1", "--population", "female:p50,male:p50"],
                            cwd=workdir, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, preexec_fn=_as_from_a_terminal)
    parent = psutil.Process(proc.pid)

    def two_jobs_running() -> bool:
        # Jobs work in their own temporary folders; two workers busy simulating are two
        # children past their start-up.
        busy = [c for c in parent.children(recursive=True) if _cpu_s(c) > 3.0]
        return len(busy) >= 2

    assert _wait_for(two_jobs_running, 120)
    children = parent.children(recursive=True)
    if sig == signal.SIGINT:  # a terminal's Ctrl-C reaches the whole process group
        for p in (parent, *children):
            p.send_signal(signal.SIGINT)
    else:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig
    assert err == "dhm-assess: interrupted\n"
    _, alive = psutil.wait_procs(children, timeout=10)
    assert alive == []
    bodies = workdir / "st" / "bodies"
    assert not bodies.exists() or not list(bodies.iterdir())
    assert not (workdir / "st" / "study.csv").exists()
    time.sleep(1.0)  # nothing appears later either
    assert not bodies.exists() or not list(bodies.iterdir())


def _cpu_s(process: psutil.Process) -> float:
    try:
        times = process.cpu_times()
    except psutil.NoSuchProcess:
        return 0.0
    return times.user + times.system
