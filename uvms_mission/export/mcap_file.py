"""A run as one MCAP file for Foxglove (``uvms export RUN_DIR --format mcap``, ``uvms run --mcap``).

The file holds the channels of :mod:`~uvms_mission.export.channels` (Foxglove's well-known schemas,
protobuf-encoded, and JSON objects of numbers for the Plot panels), log times in simulated
nanoseconds, and metadata records: ``mission`` (name, file, effective YAML), ``overrides`` (in
order), ``provenance`` and ``summary`` (each value as JSON text). It is written under a temporary
name and renamed: a file named ``*.mcap`` is always complete.
"""

from __future__ import annotations

import io
from collections.abc import Mapping
from pathlib import Path
from typing import Any, BinaryIO

from uvms_mission.base.files import written_whole
from uvms_mission.errors import InputError, OutputError, Problem
from uvms_mission.export.recorded_run import open_channels, publish_run, run_data_from_result
from uvms_mission.export.sdk import foxglove_sdk
from uvms_mission.runs.folders import record_output
from uvms_mission.runs.provenance import PROVENANCE_KEY
from uvms_mission.runs.reading import RunData, read_run_data
from uvms_mission.runs.results import MCAP_FILE, MISSION_FILE, json_text
from uvms_mission.simulation.run_result import RunResult

SUMMARY_KEYS = ("mission", "completed", "end_reason", "end_time", "steps", "min_altitude", "altitude_source", "final")


def _text(value: Any) -> str:
    return value if isinstance(value, str) else json_text(value, indent=None).rstrip("\n")


def metadata_records(run: RunData, mission_text: str | None) -> dict[str, dict[str, str]]:
    """The MCAP metadata of a run: name -> string pairs (``mission``, ``overrides``, ``provenance``, ``summary``)."""
    summary = run.summary
    provenance = dict(summary.get(PROVENANCE_KEY, {}))
    mission = {"name": run.mission}
    if "mission_file" in provenance:
        mission["file"] = str(provenance["mission_file"])
    if mission_text is not None:
        mission["effective_yaml"] = mission_text
    records = {"mission": mission}
    overrides = provenance.pop("overrides", [])
    records["overrides"] = {str(index): str(text) for index, text in enumerate(overrides)}
    records["provenance"] = {key: _text(value) for key, value in provenance.items()}
    records["summary"] = {key: _text(summary[key]) for key in SUMMARY_KEYS if key in summary}
    return {name: record for name, record in records.items() if record}


def write_mcap(run: RunData, target: Path | BinaryIO, mission_text: str | None = None) -> None:
    """Write a run's MCAP file to a path (which must not exist) or a binary stream.

    Raises:
        InputError: the run lacks what the channels need (scene, pose or joint columns).
        FoxgloveMissingError: the ``foxglove`` extra is missing.
    """
    fox = foxglove_sdk()
    context = fox.Context()
    # LZ4 chunks: about 10 % less time than zstd for the whole file, 40 % more bytes (every MCAP reader has both).
    options = fox.mcap.MCAPWriteOptions(compression=fox.mcap.MCAPCompression.Lz4)
    writer = fox.open_mcap(
        target if not isinstance(target, Path) else str(target), context=context, writer_options=options
    )
    channels = None
    try:
        channels = open_channels(context, run)
        for name, record in metadata_records(run, mission_text).items():
            writer.write_metadata(name, record)
        publish_run(channels, run)
    finally:
        if channels is not None:
            channels.close()
        writer.close()


def mcap_bytes(run: RunData, mission_text: str | None = None) -> bytes:
    """A run's MCAP file, in memory."""
    buffer = io.BytesIO()
    write_mcap(run, buffer, mission_text)
    return buffer.getvalue()


def export_run(run_dir: str | Path, output: str | Path | None = None) -> Path:
    """``uvms export RUN_DIR --format mcap``: write a run folder's MCAP file.

    Args:
        run_dir: a run folder (``results.csv``, ``summary.json``, ``scene.json``).
        output: the file (default ``RUN_DIR/run.mcap``); an existing file is replaced whole.

    Returns:
        The file written.

    Raises:
        InputError: not a run folder, or one without a scene.
        OutputError: the file cannot be written.
        FoxgloveMissingError: the ``foxglove`` extra is missing.
    """
    foxglove_sdk()  # before reading anything: say what to install first
    run = read_run_data(run_dir)
    mission_path = run.path / MISSION_FILE
    mission_text = mission_path.read_text(encoding="utf-8") if mission_path.is_file() else None
    path = Path(output) if output is not None else run.path / MCAP_FILE
    if path.is_dir():
        raise InputError([Problem("--output", 0, 0, "", f"{path} is a folder; give a file name (FILE.mcap)")])
    try:
        with written_whole(path) as staging:
            write_mcap(run, staging, mission_text)
        record_output(path)
    except OSError as error:
        raise OutputError(f"cannot write {path}: {error.strerror or error}") from None
    return path


class RunMcapFiles:
    """The MCAP file of a run, for its run folder (``uvms run --mcap``, sweeps).

    Called as ``run_mcap_files(result, mission_text, scene)``, it makes the file from a run that just
    finished; a sweep resumed with ``--mcap`` writes it into a reused run folder that lacks it
    (:class:`~uvms_mission.runs.results.FolderFiles`).
    """

    names = (MCAP_FILE,)

    def __call__(self, result: RunResult, mission_text: str, scene: dict[str, Any]) -> Mapping[str, bytes]:
        """The MCAP file of a finished run.

        Args:
            result: the finished run, its provenance recorded: the simulation's own values (no CSV rounding).
            mission_text: the effective mission (``mission.yaml``).
            scene: the run's scene (``scene.json``).
        """
        run = run_data_from_result(result, scene, Path(str(result.summary.get("mission", "run"))))
        return {MCAP_FILE: mcap_bytes(run, mission_text)}

    def into_folder(self, run_dir: Path) -> None:
        """Write ``RUN_DIR/run.mcap`` from the folder's files (:func:`export_run`), recorded in its manifest."""
        export_run(run_dir)


run_mcap_files = RunMcapFiles()
