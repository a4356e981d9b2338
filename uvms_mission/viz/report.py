"""One HTML page for sharing a run: what ran (mission, overrides, versions), its tables and figures.

The tables need nothing beyond the package; the figures need matplotlib (the ``plot`` extra).
Without it the page is written all the same and says what to install.
"""

from __future__ import annotations

import base64
import html
import io
import os
from pathlib import Path
from typing import Any

import yaml

from uvms_mission.base.files import write_text_atomic
from uvms_mission.errors import UvmsMissionError
from uvms_mission.formats.examples import header_description
from uvms_mission.runs.folders import record_output
from uvms_mission.runs.provenance import PROVENANCE_KEY
from uvms_mission.runs.reading import RunData
from uvms_mission.runs.results import MISSION_FILE
from uvms_mission.version import __version__
from uvms_mission.viz.matplotlib_backend import pyplot
from uvms_mission.viz.run_figures import run_figures

REPLAY_FILE = "replay.html"
FIGURES_NEED_PLOT = "The figures need matplotlib: pip install 'uvms-mission[plot]', then write the report again."


def figures_available() -> bool:
    """Whether matplotlib is there to draw the report's figures."""
    try:
        pyplot()
    except UvmsMissionError:
        return False
    return True


def _value(value: object) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.4g}"
    if isinstance(value, list):
        return html.escape(" ".join(str(item) for item in value)) if value else "none"
    return html.escape(str(value))


def _table(rows: list[tuple[str, Any]]) -> str:
    return "<table>" + "".join(f"<tr><th>{name}</th><td>{_value(value)}</td></tr>" for name, value in rows) + "</table>"


def mission_description(run: RunData) -> str:
    """The run's mission description: its ``description``, else the first sentence of its file's comments."""
    try:
        effective = yaml.safe_load((run.path / MISSION_FILE).read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError):
        effective = {}
    description = str(effective.get("description") or "") if isinstance(effective, dict) else ""
    if description:
        return description
    source = run.summary.get(PROVENANCE_KEY, {}).get("mission_file")
    try:
        return header_description(Path(source).read_text(encoding="utf-8")) if source else ""
    except OSError:
        return ""


def _figures_html(run: RunData) -> str:
    try:
        plt = pyplot()
    except UvmsMissionError:
        return f"<p class='note'>{html.escape(FIGURES_NEED_PLOT)}</p>"
    images = []
    for name, figure in run_figures(run).items():
        buffer = io.BytesIO()
        figure.savefig(buffer, format="png", dpi=100)
        plt.close(figure)
        encoded = base64.b64encode(buffer.getvalue()).decode("ascii")
        images.append(f"<img alt='{html.escape(name)}' src='data:image/png;base64,{encoded}'>")
    return "\n".join(images)


def report_html(run: RunData, replay_link: str | None = None) -> str:
    """The report page of a run.

    Args:
        run: the run.
        replay_link: the replay page's address relative to the report; None shows the command
            that writes it.

    Returns:
        The page: mission, description and provenance (overrides, versions), summary, phases,
        final task values and the figures as inline PNG (or a note when matplotlib is missing).
    """
    summary = run.summary
    description = mission_description(run)
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>uvms report: {html.escape(run.mission)}</title>",
        f"<style>{_STYLE}</style>",
        "</head><body>",
        f"<h1>Mission {html.escape(run.mission)}</h1>",
        f"<p class='description'>{html.escape(description)}</p>" if description else "",
        f"<p>Run directory <code>{html.escape(str(run.path))}</code>; {_replay_html(run, replay_link)}.</p>",
        "<h2>What ran</h2>",
        _table(_provenance_rows(summary.get(PROVENANCE_KEY, {}))),
        "<h2>Summary</h2>",
        _table(_summary_rows(run)),
        "<h2>Phases</h2><table><tr><th>phase</th><th>action</th><th>entered at [s]</th></tr>",
        *(
            f"<tr><td>{html.escape(p['name'])}</td><td>{html.escape(p['action'])}</td>"
            f"<td>{_value(p['entered_at'])}</td></tr>"
            for p in summary.get("phases", [])
        ),
        "</table><h2>Final task values</h2><table><tr><th>task</th><th>control variable</th></tr>",
        *(
            f"<tr><td>{html.escape(task)}</td><td>{_value(value)}</td></tr>"
            for task, value in summary.get("final", {}).items()
        ),
        "</table><h2>Figures</h2>",
        _figures_html(run),
        f"<footer><p>Written by uvms-mission {html.escape(__version__)}.</p></footer>",
        "</body></html>\n",
    ]
    return "\n".join(part for part in parts if part)


_STYLE = (
    "body{font:14px system-ui,sans-serif;max-width:1000px;margin:24px auto;color:#1b2733}"
    "table{border-collapse:collapse;margin:8px 0 20px}td,th{border:1px solid #c8d2dc;padding:4px 10px;"
    "text-align:left}th{background:#eef3f8}img{max-width:100%;margin:10px 0;border:1px solid #e3e8ee}"
    ".note{background:#fff6dc;border:1px solid #e8d28a;padding:8px 12px}"
)


def _summary_rows(run: RunData) -> list[tuple[str, Any]]:
    """The report's summary table: how the run ended and what it measured."""
    summary = run.summary
    result = ("completed" if summary.get("completed") else "timed out") + f" ({summary.get('end_reason')})"
    return [
        ("mission", run.mission),
        ("result", result),
        ("end time [s]", summary.get("end_time")),
        ("steps", summary.get("steps")),
        ("minimum altitude [m]", summary.get("min_altitude")),
        ("joint-limit margin [rad]", summary.get("joint_limit_margin")),
        ("steps without altitude", summary.get("altitude_lost_steps")),
        ("velocity-limited steps", summary.get("velocity_limited_steps")),
        ("wall time [s]", summary.get("wall_time_s")),
    ]


def _provenance_rows(provenance: dict[str, Any]) -> list[tuple[str, Any]]:
    """The report's "what ran" table: overrides, the mission file, when, and the versions and machine."""
    recorded = "not recorded (a run written before provenance)"
    return [
        ("overrides", provenance.get("overrides", recorded)),
        ("mission file", provenance.get("mission_file", recorded)),
        ("started (UTC)", provenance.get("started_at", recorded)),
        ("uvms-mission", provenance.get("uvms_mission", recorded)),
        ("mission hash", provenance.get("mission_hash", recorded)),
        (
            "python, numpy, numba",
            ", ".join(str(provenance.get(k)) for k in ("python", "numpy", "numba")) if provenance else recorded,
        ),
        ("platform, host", f"{provenance.get('platform')}, {provenance.get('host')}" if provenance else recorded),
    ]


def _replay_html(run: RunData, replay_link: str | None) -> str:
    """A link to the replay page, or the command that writes it."""
    if replay_link is not None:
        return f"<a href='{html.escape(replay_link, quote=True)}'>3D replay of the run</a>"
    return f"no replay yet: <code>uvms replay {html.escape(str(run.path))}</code> writes it"


def replay_link(run: RunData, output: Path) -> str | None:
    """The address of the run's replay page relative to the report ``output``; None when there is none."""
    for candidate in (output.parent / REPLAY_FILE, run.path / REPLAY_FILE):
        if candidate.is_file():
            return Path(os.path.relpath(candidate.resolve(), output.parent.resolve())).as_posix()
    return None


def write_report(run: RunData, output: Path) -> Path:
    """Write the report page atomically (recorded in the run folder it is written into); returns its path."""
    path = write_text_atomic(output, report_html(run, replay_link(run, output)))
    record_output(path)
    return path
