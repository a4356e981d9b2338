"""One HTML page for sharing a run: the summary tables and every figure, embedded."""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

from uvms_mission.results import write_text_atomic
from uvms_mission.viz.matplotlib_backend import pyplot
from uvms_mission.viz.run_data import RunData
from uvms_mission.viz.run_figures import run_figures


def _value(value: object) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, float):
        return f"{value:.4g}"
    return html.escape(str(value))


def report_html(run: RunData) -> str:
    """The report page of a run: summary, phases, final task values, figures as inline PNG."""
    summary = run.summary
    rows = [
        ("mission", run.mission),
        ("result", ("completed" if summary.get("completed") else "timed out") + f" ({summary.get('end_reason')})"),
        ("end time [s]", summary.get("end_time")),
        ("steps", summary.get("steps")),
        ("minimum altitude [m]", summary.get("min_altitude")),
        ("joint-limit margin [rad]", summary.get("joint_limit_margin")),
        ("steps without altitude", summary.get("altitude_lost_steps")),
        ("velocity-limited steps", summary.get("velocity_limited_steps")),
        ("wall time [s]", summary.get("wall_time_s")),
    ]
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>uvms report: {html.escape(run.mission)}</title>",
        "<style>body{font:14px system-ui,sans-serif;max-width:1000px;margin:24px auto;color:#1b2733}"
        "table{border-collapse:collapse;margin:8px 0 20px}td,th{border:1px solid #c8d2dc;padding:4px 10px;"
        "text-align:left}th{background:#eef3f8}img{max-width:100%;margin:10px 0;border:1px solid #e3e8ee}</style>",
        "</head><body>",
        f"<h1>Mission {html.escape(run.mission)}</h1>",
        f"<p>Run directory <code>{html.escape(str(run.path))}</code></p>",
        "<h2>Summary</h2><table>",
        *(f"<tr><th>{name}</th><td>{_value(value)}</td></tr>" for name, value in rows),
        "</table><h2>Phases</h2><table><tr><th>phase</th><th>action</th><th>entered at [s]</th></tr>",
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
    ]
    plt = pyplot()
    for name, figure in run_figures(run).items():
        buffer = io.BytesIO()
        figure.savefig(buffer, format="png", dpi=100)
        plt.close(figure)
        encoded = base64.b64encode(buffer.getvalue()).decode("ascii")
        parts.append(f"<img alt='{html.escape(name)}' src='data:image/png;base64,{encoded}'>")
    parts.append("</body></html>\n")
    return "\n".join(parts)


def write_report(run: RunData, output: Path) -> Path:
    """Write the report page atomically; returns its path."""
    return write_text_atomic(output, report_html(run))
