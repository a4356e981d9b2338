import json
import logging
import os
import random
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms_mission import __version__, api
from uvms_mission.cli import app
from uvms_mission.errors import OutputError, OutputExistsError
from uvms_mission.runs import folders as run_folders
from uvms_mission.runs import results
from uvms_mission.runs.folders import (
    EARLIER_RUN_ENTRIES,
    MANIFEST,
    RUN_MARKER,
    SWEEP_ENTRIES,
    NewRunFolder,
    default_folder,
    is_our_run_folder,
    open_sweep_folder,
    read_manifest,
    record_output,
    stage_run,
)
from uvms_mission.runs.results import read_run, write_run
from uvms_mission.simulation import simulate as simulate_module
from uvms_mission.simulation.run_result import RunResult
from uvms_mission.study import runner as study_runner
from uvms_mission.sweep import InProcessExecutor, load_sweep, point_run, run_sweep
from uvms_mission.sweep import runner as sweep_runner

from .processes import unprivileged, uvms

ASSETS = Path(__file__).parent / "assets"
REPO = Path(__file__).parent.parent
SMALL = ASSETS / "small.yaml"
cli = CliRunner()


def fake_result(generation: int, rows: int = 3000) -> RunResult:
    """A run whose every file says which generation wrote it (for mixture checks)."""
    data = np.column_stack([np.arange(rows) * 0.1, np.zeros(rows), np.full(rows, float(generation))])
    return RunResult(["t", "phase", "x"], data, ["go"], {"mission": "fake", "generation": generation})


def write_generation(target: Path, generation: int, force: bool = True) -> Path:
    return write_run(target, fake_result(generation), f"generation: {generation}\n", force=force)


def generation_of(folder: Path) -> int:
    """The generation of a complete, consistent run folder (fails on a partial or mixed one)."""
    assert is_our_run_folder(folder), sorted(os.listdir(folder))
    columns, phases, summary = read_run(folder)
    generation = summary["generation"]
    assert set(columns["x"]) == {float(generation)} and len(phases) == 3000
    assert (folder / "mission.yaml").read_text() == f"generation: {generation}\n"
    assert json.loads((folder / RUN_MARKER).read_text())["kind"] == "run"
    return generation


def debris(parent: Path) -> list[str]:
    return sorted(name for name in os.listdir(parent) if ".uvms-" in name and name != RUN_MARKER)


def test_a_run_folders_manifest_lists_exactly_what_its_writer_wrote(tmp_path):
    folder = tmp_path / "run"
    api.run(SMALL, ["simulation.duration=1"], output=folder)
    written = {results.RESULTS_FILE, results.SUMMARY_FILE, results.MISSION_FILE, results.SCENE_FILE}
    assert read_manifest(folder) == written
    assert set(os.listdir(folder)) == written | {RUN_MARKER, MANIFEST}
    json.loads((folder / MANIFEST).read_text())  # JSON, like the marker


def test_a_new_kind_of_file_in_a_run_is_replaced_by_force(tmp_path):
    # A writer's new output needs no list elsewhere: the manifest says it is the run's.
    out = write_run(tmp_path / "out", fake_result(1), extra={"attitude.npz": b"\x93NUMPY"})
    assert "attitude.npz" in read_manifest(out) and is_our_run_folder(out)
    assert generation_of(write_generation(out, 2)) == 2
    assert not (out / "attitude.npz").exists()


def test_files_written_into_a_finished_run_are_recorded_and_replaced_by_force(tmp_path):
    out = write_generation(tmp_path / "out", 1, force=False)
    (out / "replay.html").write_text("<html>")
    record_output(out / "replay.html")
    (out / "notes.txt").write_text("mine")  # not recorded: not ours
    assert read_manifest(out) == {"results.csv", "summary.json", "mission.yaml", "replay.html"}
    with pytest.raises(OutputExistsError, match=r"did not write \(notes.txt\)"):
        write_generation(out, 2)
    (out / "notes.txt").unlink()
    assert generation_of(write_generation(out, 3)) == 3 and not (out / "replay.html").exists()
    record_output(tmp_path / "elsewhere.html")  # not in a run folder: nothing recorded, nothing made
    assert sorted(os.listdir(tmp_path)) == ["out"]


def test_a_run_folder_of_an_earlier_version_is_recognised_by_its_marker_and_files(tmp_path):
    # Version 0.1.x wrote a marker and no manifest; it may hold what those versions wrote.
    out = write_generation(tmp_path / "out", 1, force=False)
    (out / MANIFEST).unlink()
    (out / "figures").mkdir()
    assert is_our_run_folder(out) and "figures" in EARLIER_RUN_ENTRIES
    record_output(out / "report.html")  # written into it now: it gets a manifest of what it holds
    assert read_manifest(out) == {"results.csv", "summary.json", "mission.yaml", "figures", "report.html"}
    (out / MANIFEST).unlink()
    (out / "attitude.npz").write_bytes(b"")  # not a file those versions wrote
    with pytest.raises(OutputExistsError, match=r"attitude.npz"):
        write_generation(out, 2)
    (out / "attitude.npz").unlink()
    assert generation_of(write_generation(out, 3)) == 3


def test_a_run_folder_whose_manifest_is_unreadable_is_not_known_to_be_ours(tmp_path):
    out = write_generation(tmp_path / "out", 1, force=False)
    (out / MANIFEST).write_text("{not json")
    assert not is_our_run_folder(out)
    with pytest.raises(OutputExistsError, match="did not write"):
        write_generation(out, 2)


def test_every_file_a_sweep_writes_is_known_to_the_replacement_rules():
    sweep_files = {sweep_runner.TABLE_FILE, sweep_runner.SWEEP_COPY, sweep_runner.SUMMARY_FILE, sweep_runner.RUNS_DIR}
    study = study_runner
    study_files = {study.STORAGE_FILE, study.STUDY_COPY, study.SUMMARY_FILE, study.TRIALS_FILE}
    assert {*sweep_files, *study_files, "figures"} <= SWEEP_ENTRIES


def test_a_run_folder_carries_a_marker_and_replaces_only_runs(tmp_path):
    out = write_generation(tmp_path / "out", 1, force=False)
    marker = json.loads((out / RUN_MARKER).read_text())
    assert marker == {"kind": "run", "format": 1, "version": __version__}
    (out / "figures").mkdir()
    (out / "figures" / "altitude.png").write_bytes(b"png")
    record_output(out / "figures")  # as uvms plot does
    with pytest.raises(OutputExistsError, match="--force"):
        write_generation(out, 2, force=False)
    assert generation_of(write_generation(out, 3)) == 3  # a run with its figures is replaced
    assert not (out / "figures").exists()
    empty = tmp_path / "empty"
    empty.mkdir()
    assert generation_of(write_generation(empty, 4, force=False)) == 4
    assert sorted(os.listdir(tmp_path)) == ["empty", "out"]


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        ({"thesis.tex": "chapter 1"}, r"holds files this program did not write \(thesis.tex\)"),
        ({"results.csv": "t\n", "summary.json": "{}"}, "has no .uvms-run marker"),
        ({RUN_MARKER: '{"kind": "run"}', "results.csv": "t\n", "notes.txt": "mine"}, r"\(notes.txt\)"),
    ],
)
def test_force_refuses_a_folder_this_program_did_not_write_and_touches_nothing(tmp_path, content, expected):
    folder = tmp_path / "work"
    folder.mkdir()
    for name, text in content.items():
        (folder / name).write_text(text)
    before = {name: (folder / name).read_text() for name in content}
    with pytest.raises(OutputExistsError, match=expected) as caught:
        write_generation(folder, 1)
    assert str(folder) in str(caught.value) and "nothing was changed" in str(caught.value)
    assert {name: (folder / name).read_text() for name in os.listdir(folder)} == before
    assert sorted(os.listdir(tmp_path)) == ["work"]
    result = cli.invoke(app, ["run", str(SMALL), "-o", str(folder), "--force", "-q"])
    assert result.exit_code == 1 and f"error: {folder} " in result.output and "Traceback" not in result.output
    assert {name: (folder / name).read_text() for name in os.listdir(folder)} == before


@pytest.mark.parametrize("place", [".", "..", "~", "/", "./"])
def test_the_current_folder_its_parents_home_and_root_are_refused(tmp_path, monkeypatch, place):
    home, work = tmp_path / "home", tmp_path / "home" / "work"
    work.mkdir(parents=True)
    (work / "thesis.tex").write_text("mine")
    monkeypatch.chdir(work)
    monkeypatch.setenv("HOME", str(home))
    result = cli.invoke(app, ["run", str(SMALL), "-o", os.path.expanduser(place), "--force", "-q"])
    assert result.exit_code == 1, result.output
    assert "refusing to write a run or sweep into" in result.output
    assert sorted(os.listdir(work)) == ["thesis.tex"] and sorted(os.listdir(home)) == ["work"]
    sweep = cli.invoke(app, ["sweep", str(ASSETS / "sweep_small.yaml"), "-o", os.path.expanduser(place), "-w", "1"])
    assert sweep.exit_code == 1 and "refusing" in sweep.output
    assert sorted(os.listdir(work)) == ["thesis.tex"]


@pytest.mark.parametrize("name", ["../escape", "/etc", "a/b", "..", ".", ""])
def test_default_folders_stay_under_their_base(name):
    with pytest.raises(OutputError, match="cannot be a folder under runs"):
        default_folder(name)


def test_default_folder_of_a_plain_name():
    assert default_folder("ex3") == Path("runs/ex3")
    assert default_folder("ex3.v2", Path("/data/runs")) == Path("/data/runs/ex3.v2")


def test_runs_without_output_get_new_timestamped_folders_and_latest(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    first = cli.invoke(app, ["run", str(SMALL), "--set", "simulation.duration=0.5"])
    second = cli.invoke(app, ["run", str(SMALL), "--set", "simulation.duration=0.5"])
    assert first.exit_code == 0 and second.exit_code == 0, first.output + second.output
    folders = sorted(name for name in os.listdir("runs/small") if name != "latest")
    assert len(folders) == 2 and all(re.fullmatch(r"\d{8}-\d{6}(-\d+)?", name) for name in folders)
    said = [re.search(r"results in\s+(\S+)", text).group(1) for text in (first.output, second.output)]
    assert sorted(Path(path).name for path in said) == folders
    assert os.readlink("runs/small/latest") == Path(said[1]).name  # relative, to the newest
    assert is_our_run_folder(Path("runs/small/latest"))
    assert sorted(os.listdir(tmp_path)) == ["runs"] and sorted(os.listdir("runs")) == ["small"]


def test_runs_started_in_the_same_second_get_suffixes(tmp_path, monkeypatch):
    real = run_folders.datetime

    class Frozen:
        @staticmethod
        def now(zone):
            return real(2026, 12, 14, 20, 30, 15, tzinfo=zone)

    monkeypatch.setattr(run_folders, "datetime", Frozen)
    written = [write_run(NewRunFolder(tmp_path / "ex3"), fake_result(n)) for n in range(3)]
    assert [path.name for path in written] == ["20261214-203015", "20261214-203015-2", "20261214-203015-3"]
    assert os.readlink(tmp_path / "ex3" / "latest") == "20261214-203015-3"
    (tmp_path / "ex3" / "latest").unlink()
    (tmp_path / "ex3" / "latest").mkdir()  # a real folder named latest is never touched
    write_run(NewRunFolder(tmp_path / "ex3"), fake_result(4))
    assert (tmp_path / "ex3" / "latest").is_dir() and not (tmp_path / "ex3" / "latest").is_symlink()


def dead_pid() -> int:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def side_folder(parent: Path, name: str, role: str, pid: int, token: str = "abcd1234") -> Path:
    folder = parent / f".{name}.uvms-{role}-{run_folders._HOST}-{pid}-{token}"
    folder.mkdir()
    return folder


def test_staging_folders_of_dead_runs_are_cleaned_and_others_reported(tmp_path, caplog):
    write_generation(tmp_path / "out", 1, force=False)
    pid = dead_pid()
    stale = side_folder(tmp_path, "out", "new", pid)
    (stale / RUN_MARKER).write_text('{"kind": "run"}')
    (stale / MANIFEST).write_text('{"kind": "run-manifest", "format": 1, "entries": ["results.csv", "new.bin"]}')
    (stale / "results.csv").write_text("t\n")  # killed while writing
    (stale / "new.bin").write_text("")  # a file no list names: its manifest does
    empty = side_folder(tmp_path, "out", "old", pid)  # killed before the old run was moved in
    alive = side_folder(tmp_path, "out", "new", os.getppid())  # a run in progress
    foreign = side_folder(tmp_path, "out", "new", pid, token="zzzz9999")
    (foreign / "thesis.tex").write_text("mine")
    earlier = tmp_path / ".out.partial-k2j3h4g5"
    earlier.mkdir()
    (earlier / "results.csv").write_text("t\n")
    with caplog.at_level(logging.WARNING, logger="uvms_mission"):
        write_generation(tmp_path / "out", 2)
    assert not stale.exists() and not empty.exists()
    assert alive.exists() and (foreign / "thesis.tex").exists() and earlier.exists()
    messages = caplog.text
    assert f"{foreign} is named like a staging folder but holds other files; left alone" in messages
    assert f"{earlier} was left by an interrupted run of an earlier version" in messages
    assert generation_of(tmp_path / "out") == 2


def test_a_run_set_aside_by_a_killed_replacement_is_restored(tmp_path):
    write_generation(tmp_path / "out", 1, force=False)
    pid = dead_pid()
    aside = side_folder(tmp_path, "out", "old", pid)
    (tmp_path / "out").rename(aside)  # killed between the two renames: no "out" at all
    half = side_folder(tmp_path, "out", "new", pid)
    (half / RUN_MARKER).write_text('{"kind": "run"}')
    stage_run(tmp_path / "out", force=True).discard()  # what the next run to that place does first
    assert generation_of(tmp_path / "out") == 1
    assert debris(tmp_path) == []


def _replace_until_killed(target: Path, first: int, fallback: bool) -> None:
    if fallback:
        run_folders._exchange = lambda first, second: False
    generation = first
    while True:
        generation += 1
        write_generation(target, generation)


@pytest.mark.parametrize("fallback", [False, True], ids=["exchange", "two-renames"])
def test_kill_9_at_any_instant_of_a_replacement_leaves_the_old_or_the_new_run(tmp_path, fallback):
    """20 kills at random instants; the folder is always one whole run, never a mixture, never none.

    With the atomic exchange the folder is whole at every instant; with the two-rename fallback it
    may be absent between the renames, and the next run to that place restores the old run.
    """
    target = tmp_path / "out"
    write_generation(target, 0, force=False)
    previous = 0
    chance = random.Random(16)
    for attempt in range(1, 21):
        first = 1000 * attempt
        pid = os.fork()
        if pid == 0:  # pragma: no cover - the child is killed
            try:
                _replace_until_killed(target, first, fallback)
            finally:
                os._exit(1)
        time.sleep(chance.uniform(0.02, 0.3))
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        if fallback:
            stage_run(target, force=True).discard()
        generation = generation_of(target)
        assert generation == previous or generation > first
        previous = generation
    stage_run(target, force=True).discard()
    assert debris(tmp_path) == []
    assert os.listdir(tmp_path) == ["out"]


CONCURRENT = """
import sys
from pathlib import Path
from tests.test_run_folders import write_generation
for index in range(8):
    write_generation(Path(sys.argv[1]), 100 * int(sys.argv[2]) + index)
"""


def test_concurrent_forced_runs_to_one_folder_replace_each_other_in_turn(tmp_path):
    target = tmp_path / "out"
    writers = [
        subprocess.Popen([sys.executable, "-c", CONCURRENT, str(target), str(n)], cwd=REPO, stderr=subprocess.PIPE)
        for n in range(1, 5)
    ]
    outcomes = [(writer.wait(timeout=120), writer.stderr.read().decode()) for writer in writers]
    assert all(code == 0 for code, _ in outcomes), outcomes
    assert generation_of(target) % 100 == 7
    assert os.listdir(tmp_path) == ["out"]


def test_of_two_runs_racing_to_a_new_folder_without_force_one_refuses_cleanly(tmp_path):
    target = tmp_path / "out"
    first, second = stage_run(target), stage_run(target)
    for staged in (first, second):
        results.write_run_files(staged, fake_result(7), "generation: 7\n")
    first.commit()
    with second, pytest.raises(OutputExistsError, match="already exists"):
        second.commit()
    assert generation_of(target) == 7 and os.listdir(tmp_path) == ["out"]


def test_output_under_a_file_fails_before_simulating(tmp_path, monkeypatch):
    (tmp_path / "file").write_text("not a folder")
    monkeypatch.setattr(simulate_module, "simulate", lambda *args, **kwargs: pytest.fail("simulated before checking"))
    with pytest.raises(OutputError, match="cannot create"):
        api.run(SMALL, output=tmp_path / "file" / "out")
    result = cli.invoke(app, ["run", str(SMALL), "-o", str(tmp_path / "file" / "out"), "-q"])
    assert result.exit_code == 1 and "Traceback" not in result.output
    assert result.output == f"error: cannot create {tmp_path / 'file'}: {tmp_path / 'file'} is not a folder\n"


def test_read_only_output_is_one_line_and_exit_1_before_simulating(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    # 5 million steps: the command would not end in the time limit if it simulated first.
    command = uvms(
        "run",
        str(SMALL),
        "-o",
        str(locked / "out"),
        "--set",
        "simulation.duration=50000",
        "--set",
        "simulation.log_every=100",
    )
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=60, preexec_fn=unprivileged())
    finally:
        locked.chmod(0o755)
    assert done.returncode == 1, done.stderr
    assert done.stderr == f"error: cannot write in {locked}: Permission denied\n"
    assert os.listdir(locked) == []


def test_the_scene_is_checked_before_simulating(tmp_path, monkeypatch):
    monkeypatch.setattr(results, "scene_description", lambda plan, result: {"robot": object()})
    monkeypatch.setattr(simulate_module, "simulate", lambda *args, **kwargs: pytest.fail("simulated before checking"))
    with pytest.raises(OutputError, match=r"scene\.json cannot be written"):
        api.run(SMALL, output=tmp_path / "out")
    assert os.listdir(tmp_path) == []


def test_non_finite_summary_values_are_written_as_null(tmp_path):
    result = fake_result(1)
    result.summary.update({"joint_limit_margin": float("inf"), "end_time": float("nan"), "steps": np.int64(3)})
    write_run(tmp_path / "out", result)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["joint_limit_margin"] is None and summary["end_time"] is None and summary["steps"] == 3


def test_interrupting_a_run_leaves_no_folder(tmp_path, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(simulate_module, "simulate", interrupted)
    result = cli.invoke(app, ["run", str(SMALL), "-o", str(tmp_path / "out")])
    assert result.exit_code == 130 and "interrupted: no run folder was written" in result.output
    assert os.listdir(tmp_path) == []


@pytest.fixture
def small_sweep(tmp_path):
    output = tmp_path / "sweep"
    with InProcessExecutor() as executor:
        run_sweep(load_sweep(ASSETS / "sweep_small.yaml"), output, executor)
    return output


def test_sweep_force_replaces_only_the_sweeps_own_runs(small_sweep):
    runs = small_sweep / "runs"
    assert point_run.POINT_FILE in read_manifest(runs / "0000")  # a point's own file, recorded by its writer
    (runs / "notes.txt").write_text("mine")
    (runs / "0007").mkdir()
    (runs / "0007" / "data.csv").write_text("mine")
    stamps = {path: path.stat().st_mtime_ns for path in runs.glob("000[0-3]/results.csv")}
    with InProcessExecutor() as executor:
        report = run_sweep(load_sweep(ASSETS / "sweep_small.yaml"), small_sweep, executor, force=True)
    assert report.failed == 0 and report.reused == 0
    assert (runs / "notes.txt").read_text() == "mine" and (runs / "0007" / "data.csv").read_text() == "mine"
    assert all(path.stat().st_mtime_ns != stamp for path, stamp in stamps.items())
    assert json.loads((small_sweep / ".uvms-sweep").read_text())["complete"] is True


def test_a_sweep_refuses_folders_of_others_where_its_runs_go(small_sweep):
    table = (small_sweep / "sweep.csv").read_text()
    for name in os.listdir(small_sweep / "runs" / "0002"):
        (small_sweep / "runs" / "0002" / name).unlink()
    (small_sweep / "runs" / "0002" / "thesis.tex").write_text("mine")
    for flag in ("force", "resume"):
        with InProcessExecutor() as executor, pytest.raises(OutputExistsError, match="0002") as caught:
            run_sweep(load_sweep(ASSETS / "sweep_small.yaml"), small_sweep, executor, **{flag: True})
        assert "nothing was changed" in str(caught.value)
        assert (small_sweep / "sweep.csv").read_text() == table
    assert is_our_run_folder(small_sweep / "runs" / "0001")


def test_a_folder_that_is_not_a_sweep_is_never_resumed_or_forced(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "sweep.csv").write_text("my own table")
    for flag in ("force", "resume"):
        result = cli.invoke(app, ["sweep", str(ASSETS / "sweep_small.yaml"), "-o", str(tmp_path / "mine"), f"--{flag}"])
        assert result.exit_code == 1 and "is not a sweep folder this program wrote" in result.output
    assert os.listdir(tmp_path / "mine") == ["sweep.csv"]


def test_a_second_sweep_into_the_same_folder_refuses_while_the_first_runs(small_sweep):
    with (
        open_sweep_folder(small_sweep, [], resume=True, force=False),
        InProcessExecutor() as executor,
        pytest.raises(OutputError, match="another sweep is writing"),
    ):
        run_sweep(load_sweep(ASSETS / "sweep_small.yaml"), small_sweep, executor, resume=True)
