import json
import shutil
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from uvms_mission import __version__, api
from uvms_mission.cli import app
from uvms_mission.viz import read_run_data, report_html, run_figures, write_replay
from uvms_mission.viz.report import FIGURES_NEED_PLOT, mission_description, replay_link

ASSETS = Path(__file__).parent / "assets"
OVERRIDES = ["simulation.duration=6", "tasks.position.gain=0.5"]
runner = CliRunner()


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    mission = tmp_path_factory.mktemp("mission") / "described.yaml"
    mission.write_text(
        (ASSETS / "small.yaml").read_text().replace("name: small\n", "name: small\ndescription: go, hold\n")
    )
    out = tmp_path_factory.mktemp("report") / "run"
    api.run(mission, overrides=OVERRIDES, output=out)
    return out


def test_report_carries_what_ran(run_dir):
    page = report_html(read_run_data(run_dir))
    assert "<p class='description'>go, hold</p>" in page
    assert " ".join(OVERRIDES) in page
    provenance = json.loads((run_dir / "summary.json").read_text())["provenance"]
    for key in ("mission_hash", "started_at", "numba", "host"):
        assert str(provenance[key]) in page
    assert f"Written by uvms-mission {__version__}" in page
    assert page.count("data:image/png;base64,") == len(run_figures(read_run_data(run_dir)))


def test_description_falls_back_to_the_mission_files_comment(tmp_path):
    out = tmp_path / "run"
    api.run(ASSETS / "small.yaml", overrides=["simulation.duration=1"], output=out)
    assert mission_description(read_run_data(out)) == (
        "A small two-phase mission used by the tests: go to a waypoint, then hold for two seconds."
    )


def test_report_links_the_replay_or_says_how_to_make_it(run_dir, tmp_path):
    run = read_run_data(run_dir)
    assert replay_link(run, run_dir / "report.html") is None
    assert f"<code>uvms replay {run_dir}</code> writes it" in report_html(run)
    write_replay(run, run_dir / "replay.html")
    try:
        assert replay_link(run, run_dir / "report.html") == "replay.html"
        assert replay_link(run, tmp_path / "share" / "report.html") == f"../../{run_dir.parent.name}/run/replay.html"
        shutil.copy(run_dir / "replay.html", tmp_path / "replay.html")
        assert replay_link(run, tmp_path / "report.html") == "replay.html"  # the one next to the report first
        result = runner.invoke(app, ["report", str(run_dir)])
        assert result.exit_code == 0
        assert "<a href='replay.html'>3D replay of the run</a>" in (run_dir / "report.html").read_text()
    finally:
        (run_dir / "replay.html").unlink()


def test_report_without_matplotlib_writes_the_tables_and_says_so(run_dir, tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    out = tmp_path / "share.html"
    result = runner.invoke(app, ["report", str(run_dir), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert f"wrote {out}" in result.stdout
    assert "pip install 'uvms-mission[plot]'" in result.stderr
    page = out.read_text()
    assert "<h2>Summary</h2>" in page and "<h2>Final task values</h2>" in page and "go, hold" in page
    assert "data:image/png" not in page
    assert FIGURES_NEED_PLOT.replace("'", "&#x27;") in page


def test_report_of_a_run_before_provenance_says_it_was_not_recorded(run_dir, tmp_path):
    old = tmp_path / "old"
    shutil.copytree(run_dir, old)
    summary = json.loads((old / "summary.json").read_text())
    del summary["provenance"]
    (old / "summary.json").write_text(json.dumps(summary))
    page = report_html(read_run_data(old))
    assert "not recorded (a run written before provenance)" in page and "<h2>Summary</h2>" in page
