"""Result files of a run: ``results.csv`` and ``summary.json``, written as one run folder, and read back.

A run folder is written aside and swapped into place when complete (see :mod:`uvms_mission.runs.folders`),
so a folder named like a run is always a whole run; an existing run is replaced only when asked
(``force``) and only if this program wrote it.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Callable, Mapping
from datetime import datetime, timedelta
from pathlib import Path
from typing import Any, Protocol, runtime_checkable

import numpy as np
import yaml

from uvms_mission.errors import InputError, OutputError, Problem, shorten
from uvms_mission.runs.folders import (
    LATEST,
    NewRunFolder,
    StagedRun,
    name_listing,
    newest_timed_run,
    read_manifest,
    read_marker,
    stage_run,
)
from uvms_mission.runs.provenance import PROVENANCE_KEY, provenance, utc_now
from uvms_mission.runs.scene import scene_description
from uvms_mission.simulation.mission_record import GivesRecord, MissionRecord, record_of
from uvms_mission.simulation.plan import Plan
from uvms_mission.simulation.run_result import RunResult, result_columns

RESULTS_FILE = "results.csv"
SUMMARY_FILE = "summary.json"
MISSION_FILE = "mission.yaml"
SCENE_FILE = "scene.json"
MCAP_FILE = "run.mcap"  # uvms run --mcap, uvms export: the run for Foxglove

# More files of a run folder, made from the finished run (provenance recorded), its effective
# mission's text and its scene: name -> bytes. ``uvms run --mcap`` and ``uvms sweep --mcap`` add the MCAP file.
MoreFiles = Callable[[RunResult, str, dict[str, Any]], Mapping[str, bytes]]


@runtime_checkable
class FolderFiles(Protocol):
    """:data:`MoreFiles` that name their files and can also add them to a written run folder.

    A sweep resumed with more files (``uvms sweep --resume --mcap``) reuses a point's run folder
    only if it holds them all: the missing ones are added from the folder. A plain
    :data:`MoreFiles` function makes its files only from a finished run, so its points are run
    again. Workers receive it: an instance of a module-level class.

    Attributes:
        names: the files made.
    """

    names: tuple[str, ...]

    def __call__(self, result: RunResult, mission_text: str, scene: dict[str, Any]) -> Mapping[str, bytes]:
        """The files made from a finished run (as a :data:`MoreFiles` function)."""
        ...

    def into_folder(self, run_dir: Path) -> None:
        """Write the files into a written run folder, each recorded in its manifest.

        Raises:
            UvmsMissionError: the folder lacks what they are made from, or cannot be written.
        """
        ...


# libyaml's emitter when PyYAML has it: the same text (the representers are Python's in both), 4x faster.
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def _csv_line(cells: list[str]) -> str:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(cells)
    return buffer.getvalue()


def results_csv_text(result: RunResult) -> str:
    """The ``results.csv`` text of a run (empty cells for missing values, e.g. no altitude).

    Numbers never need CSV quoting, so rows are joined directly (a sweep writes thousands of
    runs); the phase names are quoted as the csv module would, once each.
    """
    phase_column = result.columns.index("phase")
    phases = [_csv_line([name]).rstrip("\n") for name in result.phase_names]
    lines = [_csv_line(list(result.columns))]
    for row in result.data.tolist():
        # 10 significant digits: exact enough for plots and metrics, stable byte for byte; NaN: empty.
        cells = ["" if value != value else f"{value:.10g}" for value in row]
        cells[phase_column] = phases[int(row[phase_column])]
        lines.append(",".join(cells) + "\n")
    return "".join(lines)


def _json_ready(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(key): _json_ready(item) for key, item in value.items()}
    if isinstance(value, list | tuple | np.ndarray):
        return [_json_ready(item) for item in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_text(data: Any, indent: int | None = 2) -> str:
    """``data`` as JSON, every non-finite number written as ``null`` (JSON has no NaN or infinity).

    Raises:
        TypeError: a value JSON cannot hold (neither a number, string, list nor mapping).
    """
    return json.dumps(_json_ready(data), indent=indent, allow_nan=False) + "\n"


def write_run_files(
    staged: StagedRun,
    result: RunResult,
    mission_text: str | None = None,
    extra: Mapping[str, str | bytes] | None = None,
) -> None:
    """Write the files of a run into its staging folder: results, summary, mission, and ``extra`` (text or bytes).

    Raises:
        OutputError: a file cannot be written.
    """
    files: dict[str, str | bytes] = {RESULTS_FILE: results_csv_text(result), SUMMARY_FILE: json_text(result.summary)}
    if mission_text is not None:
        files[MISSION_FILE] = mission_text
    staged.write_files({**files, **(extra or {})})


def write_run(
    run_dir: Path | NewRunFolder,
    result: RunResult,
    mission_text: str | None = None,
    force: bool = False,
    extra: Mapping[str, str | bytes] | None = None,
) -> Path:
    """Write a run folder: aside, then swapped into place when complete.

    Args:
        run_dir: where the run goes, or a :class:`~uvms_mission.runs.folders.NewRunFolder`.
        result: the run.
        mission_text: the effective mission (copied as ``mission.yaml``), if given.
        force: replace an existing run folder (one this program wrote).
        extra: more files to write, name -> text or bytes.

    Returns:
        The run folder.

    Raises:
        OutputExistsError: ``run_dir`` holds something and ``force`` is false, or holds what
            ``force`` may not replace.
        OutputError: the place is refused or cannot be written.
    """
    with stage_run(run_dir, force) as staged:
        write_run_files(staged, result, mission_text, extra)
        return staged.commit()


def effective_mission_text(mission: MissionRecord | GivesRecord) -> str:
    """The mission as validated (defaults filled in, overrides applied), as YAML (a loaded mission or its record)."""
    mission = record_of(mission)
    data = mission.document
    header = (
        f"# effective mission of {mission.path}"
        + (f" with overrides {list(mission.overrides)}" if mission.overrides else "")
        + "\n"
    )
    return header + yaml.dump(data, Dumper=_DUMPER, sort_keys=False)


def scene_text(plan: Plan, result: RunResult, scene: dict[str, Any] | None = None) -> str:
    """The ``scene.json`` text of a run (of ``scene`` when it is already made).

    Raises:
        OutputError: the scene cannot be written as JSON.
    """
    try:
        return json_text(scene if scene is not None else scene_description(plan, result), indent=None)
    except (TypeError, ValueError, RecursionError) as error:
        raise OutputError(f"the run's {SCENE_FILE} cannot be written: {error}") from None


def run_folder_files(
    plan: Plan, result: RunResult, mission_text: str, more_files: MoreFiles | None = None
) -> dict[str, str | bytes]:
    """The files of a run folder besides the results and the summary: ``scene.json`` and ``more_files``'.

    Raises:
        OutputError: the scene cannot be written as JSON.
    """
    scene = scene_description(plan, result)
    files: dict[str, str | bytes] = {SCENE_FILE: scene_text(plan, result, scene)}
    if more_files is not None:
        files.update(more_files(result, mission_text, scene))
    return files


def _initial_state(plan: Plan) -> RunResult:
    """A one-row run at the initial state: what the scene can be drawn from before simulating."""
    columns = result_columns(plan)
    row = np.full(len(columns), np.nan)
    row[columns.index("t")] = 0.0
    row[columns.index("phase")] = 0.0
    for name, value in zip(("x", "y", "z", "roll", "pitch", "yaw"), plan.initial_pose, strict=True):
        row[columns.index(name)] = value
    for index, value in enumerate(plan.initial_joints):
        row[columns.index(f"q{index + 1}")] = value
    return RunResult(columns, row[np.newaxis, :], [phase.name for phase in plan.phases], {})


def initial_scene(plan: Plan) -> dict[str, Any]:
    """The scene of a run before it runs (the seafloor sampled around the initial pose and the site's points)."""
    return scene_description(plan, _initial_state(plan))


def checked_mission_text(plan: Plan, mission: MissionRecord) -> str:
    """The effective mission's text, once it and the scene are known to be writable (before simulating).

    Raises:
        OutputError: ``mission.yaml`` or ``scene.json`` could not be written after the run.
    """
    try:
        text = effective_mission_text(mission)
        text.encode("utf-8")
    except (RecursionError, yaml.YAMLError, UnicodeError) as error:
        raise OutputError(f"the run's {MISSION_FILE} cannot be written: {error}") from None
    scene_text(plan, _initial_state(plan))
    return text


def add_provenance(result: RunResult, mission: MissionRecord, started_at: datetime | None = None) -> None:
    """Record where the run came from in its summary (once; see :mod:`uvms_mission.runs.provenance`).

    ``started_at`` defaults to now less the run's wall time, for runs that come back from a worker.
    """
    if PROVENANCE_KEY not in result.summary:
        started_at = started_at or utc_now() - timedelta(seconds=round(result.summary.get("wall_time_s", 0.0)))
        result.summary[PROVENANCE_KEY] = provenance(mission, started_at)


def write_run_directory(
    run_dir: str | Path | NewRunFolder,
    plan: Plan,
    mission: MissionRecord | GivesRecord,
    result: RunResult,
    force: bool = False,
    extra: Mapping[str, str | bytes] | None = None,
    more_files: MoreFiles | None = None,
) -> Path:
    """Write a run folder: results, summary (with provenance), effective mission and scene, swapped in when complete.

    ``extra`` files are written as given; ``more_files`` makes more from the run (after its provenance).

    Raises:
        OutputExistsError: ``run_dir`` holds something and ``force`` is false, or holds what
            ``force`` may not replace.
        OutputError: the place is refused or cannot be written.
    """
    mission = record_of(mission)
    add_provenance(result, mission)
    mission_text = effective_mission_text(mission)
    files = {**run_folder_files(plan, result, mission_text, more_files), **(extra or {})}
    destination = run_dir if isinstance(run_dir, NewRunFolder) else Path(run_dir)
    return write_run(destination, result, mission_text, force=force, extra=files)


def holds_run(folder: Path) -> bool:
    """Whether ``folder`` holds a run: ``results.csv`` and ``summary.json``, listed in its manifest if it has one."""
    listed = read_manifest(folder)
    if listed is not None and not {SUMMARY_FILE, RESULTS_FILE} <= listed:
        return False
    return (folder / RESULTS_FILE).is_file() and (folder / SUMMARY_FILE).is_file()


EXPECTED_RUN = (
    f"expected a run folder ({RESULTS_FILE}, {SUMMARY_FILE}) or a mission's folder of runs "
    f"(runs/<mission>: its {LATEST} run is taken)"
)


def _not_a_run(folder: Path) -> str:
    """What ``folder``, which holds no run and no runs of a mission, is instead."""
    if not folder.exists():
        return "no such run directory"
    if not folder.is_dir():
        return "a file, not a folder"
    if read_marker(folder, "sweep") is not None:
        return f"a sweep or study folder, not a run (its runs are in {folder / 'runs'})"
    try:
        names = sorted(os.listdir(folder))
    except OSError as error:
        return f"cannot read it: {error.strerror}"
    runs = [name for name in names if holds_run(folder / name)]
    if runs:
        return f"a folder of {len(runs)} run folders ({name_listing(runs)}), none named by a start time; name one"
    shown = [name for name in names if not name.startswith(".")]
    if not shown:
        return "an empty folder"
    return f"a folder without {RESULTS_FILE} and {SUMMARY_FILE} and without runs (it holds {name_listing(shown)})"


def run_folder_of(path: str | Path) -> Path:
    """The run folder ``path`` names: itself, or the latest run of a mission's folder of runs.

    ``uvms run`` without ``-o`` writes ``runs/<mission>/<UTC start time>`` and points
    ``runs/<mission>/latest`` at the newest (see :class:`~uvms_mission.runs.folders.NewRunFolder`):
    given ``runs/<mission>``, the run its ``latest`` names is taken (the link's target, so that
    messages and the files written into it name the run), or, where links cannot be made, the
    newest run folder named by its start time.

    Raises:
        InputError: ``path`` is neither; one line saying what it is and what was expected.
    """
    path = Path(path)
    if holds_run(path):
        return path
    latest = path / LATEST
    if os.path.islink(latest) or latest.is_dir():
        if holds_run(latest):
            return Path(os.path.normpath(path / os.readlink(latest))) if latest.is_symlink() else latest
        target = f" ({os.readlink(latest)})" if latest.is_symlink() else ""
        message = f"its {LATEST}{target} is not a run folder (removed?); {EXPECTED_RUN}"
        raise InputError([Problem(str(path), 0, 0, "", message)])
    newest = newest_timed_run(path, holds_run) if path.is_dir() else None
    if newest is not None:
        return newest
    raise InputError([Problem(str(path), 0, 0, "", f"{_not_a_run(path)}; {EXPECTED_RUN}")])


def read_run(run_dir: str | Path) -> tuple[dict[str, np.ndarray], list[str], dict[str, Any]]:
    """Read a run directory back.

    Args:
        run_dir: a directory written by :func:`write_run`.

    Returns:
        ``(columns, phases, summary)``: every numeric column as an array (empty cells are NaN),
        the phase name of every row, and the summary.

    Raises:
        InputError: the directory holds no complete run, or one of its files is damaged (the
            problem names the file, the row or line, and the column).
    """
    run_dir = Path(run_dir)
    csv_path, summary_path = run_dir / RESULTS_FILE, run_dir / SUMMARY_FILE
    if not csv_path.is_file() or not summary_path.is_file():
        raise InputError(
            [Problem(str(run_dir), 0, 0, "", f"not a run directory (needs {RESULTS_FILE} and {SUMMARY_FILE})")]
        )
    header, rows = _csv_table(csv_path)
    phase_index = header.index("phase")
    phases = [row[phase_index] for row in rows]
    columns = {}
    for index, name in enumerate(header):
        if index != phase_index:
            try:
                columns[name] = np.array([float(row[index]) if row[index] != "" else math.nan for row in rows])
            except ValueError:
                line, cell = next((n, row[index]) for n, row in enumerate(rows, start=2) if not _is_number(row[index]))
                raise _damaged(csv_path, line, name, f"{shorten(cell)!r} is not a number") from None
    return columns, phases, read_json_object(summary_path)


def _damaged(path: Path, line: int, field: str, message: str) -> InputError:
    return InputError([Problem(str(path), line, 0, field, f"{message} (a damaged run file; run the mission again)")])


def _is_number(cell: str) -> bool:
    try:
        float(cell or "nan")
    except ValueError:
        return False
    return True


def _csv_table(path: Path) -> tuple[list[str], list[list[str]]]:
    """``results.csv``'s header and rows, each row as long as the header, at least one row.

    Raises:
        InputError: the file cannot be read, is empty, lacks ``t`` or ``phase``, or has a short row.
    """
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            reader = csv.reader(handle)
            header = next(reader, None)
            rows = list(reader)
    except (OSError, UnicodeError, csv.Error) as error:
        raise _damaged(path, 0, "", f"cannot be read ({error})") from None
    if not header:
        raise _damaged(path, 1, "", "is empty: no header")
    missing = [name for name in ("t", "phase") if name not in header]
    if missing:
        raise _damaged(path, 1, "", f"the header has no {' or '.join(repr(name) for name in missing)} column")
    if not rows:
        raise _damaged(path, 2, "", "holds no rows (a run logs its first step at least)")
    for line, row in enumerate(rows, start=2):
        if len(row) != len(header):
            raise _damaged(path, line, "", f"the row has {len(row)} cells, the header {len(header)}")
    return header, rows


def read_json_object(path: Path) -> dict[str, Any]:
    """A run's JSON file (``summary.json``, ``scene.json``) as a mapping.

    Raises:
        InputError: the file cannot be read, is not JSON or does not hold an object (line and column named).
    """
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as error:
        raise InputError(
            [Problem(str(path), error.lineno, error.colno, "", f"not valid JSON ({error.msg}); a damaged run file")]
        ) from None
    except (OSError, UnicodeError) as error:
        raise _damaged(path, 0, "", f"cannot be read ({error})") from None
    if not isinstance(data, dict):
        raise _damaged(path, 1, "", f"holds a JSON {type(data).__name__}, not an object")
    return data
