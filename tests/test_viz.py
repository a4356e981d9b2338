import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms_mission import api
from uvms_mission.cli import app
from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.viz import read_run_data, replay_html, report_html, run_figures, save_figures, sweep_figures
from uvms_mission.viz.replay import MAX_FRAMES, replay_data

REPO = Path(__file__).parent.parent
MISSIONS = REPO / "missions"


@pytest.fixture(scope="module")
def ex3_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("ex3") / "run"
    api.run(MISSIONS / "ex3.yaml", output=run_dir)
    return run_dir


@pytest.fixture(scope="module")
def ex6_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("ex6") / "run"
    api.run(MISSIONS / "ex6.yaml", overrides=["simulation.duration=25"], output=run_dir)
    return run_dir


def lines_labelled(axis):
    return [line.get_label() for line in axis.get_lines() if not line.get_label().startswith("_")]


def test_ex3_figures_have_labelled_axes_phases_and_thresholds(ex3_run):
    figures = run_figures(read_run_data(ex3_run))
    assert set(figures) == {"activations", "vehicle_position", "vehicle_orientation", "altitude", "joints"}
    for name, figure in figures.items():
        for axis in figure.axes:
            assert axis.get_ylabel(), name
            assert "[" in axis.get_ylabel(), name  # a unit
            assert axis.get_lines(), name
        assert figure.axes[-1].get_xlabel() == "time [s]"
    activation_lines = lines_labelled(figures["activations"].axes[0])
    assert activation_lines == ["min_altitude", "horizontal", "alignment", "landing", "position", "orientation"]
    altitude_axis = figures["altitude"].axes[0]
    assert "minimum (min_altitude)" in lines_labelled(altitude_axis)
    assert "target (landing)" in lines_labelled(altitude_axis)
    minimum = next(line for line in altitude_axis.get_lines() if line.get_label() == "minimum (min_altitude)")
    assert minimum.get_ydata()[0] == pytest.approx(1.0)
    x_axis = figures["vehicle_position"].axes[0]
    assert lines_labelled(x_axis) == ["x", "target (position)"]
    # Joints: 7 positions with 14 limit lines, and 7 velocities.
    joints = figures["joints"]
    assert lines_labelled(joints.axes[0]) == [f"q{i}" for i in range(1, 8)] + ["limits (same colour)"]
    assert sum(line.get_linestyle() == "--" for line in joints.axes[0].get_lines()) == 14 + 1
    assert lines_labelled(joints.axes[1]) == [f"qdot{i}" for i in range(1, 8)]
    # The phase change is marked on every axis: two phase names above the first axis.
    texts = [text.get_text().strip() for text in figures["activations"].axes[0].texts]
    assert texts == ["navigate", "land"]


def test_ex6_figures_include_the_tool_and_the_current(ex6_run, tmp_path):
    figures = run_figures(read_run_data(ex6_run))
    assert {"tool", "disturbance", "activations", "joints"} <= set(figures)
    assert "altitude" not in figures  # DexROV has no altitude sensor
    tool = figures["tool"]
    assert lines_labelled(tool.axes[0]) == ["tool_position"]
    assert {"goal x", "goal y", "goal z"} <= set(lines_labelled(tool.axes[2]))
    current = figures["disturbance"]
    names = ("vx", "vy", "vz", "wx", "wy", "wz")
    assert lines_labelled(current.axes[0]) == [f"current {n}" for n in names]
    assert lines_labelled(current.axes[1]) == [f"measured {n}" for n in names]
    current_x = next(line for line in current.axes[0].get_lines() if line.get_label() == "current vx").get_ydata()
    assert np.max(np.abs(current_x)) > 0.1
    assert "tpik2.measured_velocity" in lines_labelled(figures["activations"].axes[0])
    paths = save_figures(figures, tmp_path / "svg", "svg")
    assert sorted(p.name for p in paths) == sorted(f"{name}.svg" for name in figures)
    assert all(p.stat().st_size > 5000 for p in paths)


def test_cli_run_plot_replay_report(tmp_path):
    runner = CliRunner()
    out = tmp_path / "out"
    assert runner.invoke(app, ["run", str(MISSIONS / "ex2_1.yaml"), "-o", str(out), "-q"]).exit_code == 0
    result = runner.invoke(app, ["plot", str(out), "--format", "pdf"])
    assert result.exit_code == 0, result.output
    assert (out / "figures" / "altitude.pdf").read_bytes().startswith(b"%PDF")
    assert runner.invoke(app, ["replay", str(out)]).exit_code == 0
    assert (out / "replay.html").stat().st_size > 10_000
    assert runner.invoke(app, ["report", str(out), "-o", str(tmp_path / "share.html")]).exit_code == 0
    page = (tmp_path / "share.html").read_text()
    assert page.count("data:image/png;base64,") == len(run_figures(read_run_data(out)))
    assert "ex2_1" in page and "land" in page
    bad = runner.invoke(app, ["plot", str(out), "--format", "gif"])
    assert bad.exit_code == 2 and "valid choices: png, svg, pdf" in bad.output
    missing = runner.invoke(app, ["replay", str(tmp_path / "nowhere")])
    assert missing.exit_code == 2 and "no such run directory" in missing.output


def test_sweep_figures_plot_each_metric_against_the_parameters(tmp_path):
    from uvms_mission.sweep import InProcessExecutor, load_sweep, run_sweep

    with InProcessExecutor() as executor:
        run_sweep(load_sweep(REPO / "tests" / "assets" / "sweep_small.yaml"), tmp_path, executor)
    figures = sweep_figures(tmp_path)
    assert {"completed", "end_time", "final.position", "mean.x.position", "min.z", "wall_time"} <= set(figures)
    heat = figures["end_time"]
    assert heat.axes[0].get_xlabel() == "tasks.position.gain"
    assert heat.axes[0].get_ylabel() == "tasks.position.target"
    assert len(heat.axes[0].images) == 1
    assert len(heat.axes[0].texts) == 4  # one value per grid cell
    assert heat.axes[1].get_ylabel() == "end_time [s]"  # the colour bar carries the metric and its unit
    assert figures["final.position"].axes[1].get_ylabel() == "final.position [m]"
    assert figures["min.z"].axes[1].get_ylabel() == "min.z [m]"


def test_replay_data_follows_the_run(ex3_run):
    run = read_run_data(ex3_run)
    data = replay_data(run)
    frames = len(data["t"])
    assert frames <= MAX_FRAMES and data["t"][0] == 0.0 and data["t"][-1] == pytest.approx(run.t[-1])
    assert len(data["arm"]) == frames and len(data["arm"][0]) == 9  # base, 7 joints, tool
    # The last arm point is the logged tool position.
    np.testing.assert_allclose(
        data["arm"][-1][-1], [run.columns[n][-1] for n in ("tool_x", "tool_y", "tool_z")], atol=1e-3
    )
    assert data["phases"] == ["navigate", "land"] and data["phase"][-1] == 1
    assert [o["name"] for o in data["objects"]] == ["rock"]
    page = replay_html(run)
    assert "<script src=" not in page and "http" not in page.split("<script")[1]  # nothing fetched at view time
    assert json.loads(page.split('type="application/json">')[1].split("</script>")[0])["title"] == "ex3"


def test_replay_of_a_run_without_scene_is_refused(ex3_run, tmp_path):
    copy = tmp_path / "old"
    shutil.copytree(ex3_run, copy)
    (copy / "scene.json").unlink()
    with pytest.raises(InputError, match=r"scene\.json"):
        replay_data(read_run_data(copy))


def test_missing_matplotlib_says_what_to_install(monkeypatch, ex3_run):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(UvmsMissionError, match=r"pip install 'uvms-mission\[plot\]'"):
        report_html(read_run_data(ex3_run))


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


@pytest.mark.skipif(chromium() is None and not os.environ.get("CI"), reason="no Chromium here (CI installs it)")
@pytest.mark.parametrize("fixture", ["ex3_run", "ex6_run"])
def test_replay_opens_in_headless_chromium_and_draws(fixture, request, tmp_path):
    browser = chromium()
    assert browser is not None, "CI must install Debian's chromium package"
    run_dir = request.getfixturevalue(fixture)
    page = tmp_path / "replay.html"
    page.write_text(replay_html(read_run_data(run_dir)))
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--window-size=1000,700", f"--user-data-dir={tmp_path}/p"]
    dom = subprocess.run(
        [browser, *flags, "--virtual-time-budget=3000", "--dump-dom", f"{page.as_uri()}#end"],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    ).stdout
    status = dom.split('data-status="')[1].split('"')[0]
    assert status.startswith("drawn"), status  # no uncaught error, no console.error, a non-empty canvas
    assert int(status.split()[1]) > 2000
    shot = tmp_path / "shot.png"
    subprocess.run(
        [browser, *flags, f"--screenshot={shot}", f"{page.as_uri()}#end"], capture_output=True, timeout=120, check=True
    )
    from matplotlib.image import imread

    pixels = imread(shot)
    assert pixels.shape[:2] == (700, 1000)
    # Not a blank page: many distinct colours and the canvas area differs from the background.
    assert len(np.unique((pixels[:600, :, :3] * 255).astype(int).reshape(-1, 3), axis=0)) > 200
    end = read_run_data(run_dir).summary["end_time"]
    assert f"t = {end:.2f} / {end:.2f} s" in dom  # opened at "#end", the clock shows the last frame


def test_units_of_columns_and_metrics():
    from uvms_mission.viz.units import column_unit, metric_unit

    types = {"landing": "altitude", "align": "alignment", "mu": "manipulability"}
    assert [column_unit(c, types) for c in ("q3", "qdot3", "x.landing", "A.align", "measured_wx", "nope")] == [
        "rad",
        "rad/s",
        "m",
        "-",
        "rad/s",
        "",
    ]
    assert metric_unit("final.align", types) == "rad"
    assert metric_unit("entered.land", types) == "s"
    assert metric_unit("mean.x.mu@manipulate+10", types) == "-"
    assert metric_unit("max.altitude", types) == "m"
