import io
import json
import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from uvms_mission import api
from uvms_mission.cli import app
from uvms_mission.errors import InputError, UvmsMissionError
from uvms_mission.viz import RunData, read_run_data, replay_html, run_figures, save_figures, sweep_figures
from uvms_mission.viz.replay import MAX_FRAMES, replay_data
from uvms_mission.viz.run_figures import joints as joints_figure
from uvms_mission.viz.run_figures import tool as tool_figure
from uvms_mission.viz.sweep_figures import CONSTANT_FIGURE

from .devtools import DevTools, chromium

REPO = Path(__file__).parent.parent
MISSIONS = REPO / "missions"


@pytest.fixture(autouse=True)
def close_figures():
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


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
    """Legend labels of an axis' lines, wrapping undone."""
    return [" ".join(line.get_label().split()) for line in axis.get_lines() if not line.get_label().startswith("_")]


def assert_legends_outside_the_data(figure):
    figure.canvas.draw()
    for axis in figure.axes:
        legend = axis.get_legend()
        if legend is not None:
            assert legend.get_window_extent().x0 >= axis.get_window_extent().x1, axis.get_ylabel()


def test_ex3_figures_have_labelled_axes_phases_and_thresholds(ex3_run):
    figures = run_figures(read_run_data(ex3_run))
    assert set(figures) == {"activations", "vehicle_position", "vehicle_orientation", "altitude", "joints"}
    for name, figure in figures.items():
        assert_legends_outside_the_data(figure)
        if name == "joints":
            continue  # a motionless arm: no time axis (below)
        for axis in figure.axes:
            assert axis.get_ylabel(), name
            assert "[" in axis.get_ylabel(), name  # a unit
            assert axis.get_lines(), name
        assert figure.axes[-1].get_xlabel() == "time [s]"
    # Identical activations are one curve named together; the others are told apart by width.
    activations = figures["activations"].axes[0]
    assert lines_labelled(activations) == [
        "min_altitude",
        "horizontal",
        "alignment = landing",
        "position = orientation",
    ]
    widths = [line.get_linewidth() for line in activations.get_lines() if not line.get_label().startswith("_")]
    assert len(set(widths)) == len(widths) and widths == sorted(widths, reverse=True)
    altitude_axis = figures["altitude"].axes[0]
    assert "minimum (min_altitude)" in lines_labelled(altitude_axis)
    assert "target (landing)" in lines_labelled(altitude_axis)
    minimum = next(line for line in altitude_axis.get_lines() if line.get_label() == "minimum (min_altitude)")
    assert minimum.get_ydata()[0] == pytest.approx(1.0)
    x_axis = figures["vehicle_position"].axes[0]
    assert lines_labelled(x_axis) == ["x", "target (position)"]
    # The arm never moves: one panel, each joint's constant position against its range, no 14 flat lines.
    joints = figures["joints"]
    assert len(joints.axes) == 1 and "q1-q7 constant" in joints.texts[0].get_text()
    (positions,) = joints.axes[0].get_lines()
    assert len(positions.get_xdata()) == 7 and lines_labelled(joints.axes[0]) == ["q1-q7 (constant over the run)"]
    assert joints.axes[0].get_xlabel() == "joint position [rad]"
    # The phase change is marked on every axis: two phase names above the first axis.
    texts = [text.get_text().strip() for text in figures["activations"].axes[0].texts]
    assert texts == ["navigate", "land"]


def test_ex6_figures_include_the_tool_and_the_current(ex6_run, tmp_path):
    run = read_run_data(ex6_run)
    figures = run_figures(run)
    assert {"tool", "disturbance", "activations", "joints"} <= set(figures)
    assert "altitude" not in figures  # DexROV has no altitude sensor
    for figure in figures.values():
        assert_legends_outside_the_data(figure)
    # The errors on a log scale reaching below a centimetre; each coordinate on its own axis.
    tool = figures["tool"]
    position_error, orientation_error, *coordinates = tool.axes
    assert position_error.get_yscale() == "log"
    assert orientation_error.get_ylabel().startswith("orientation error [rad]")
    final_error = run.summary["final"]["tool_position"]
    smallest = np.nanmin(run.columns["x.tool_position"])
    assert smallest < 0.01
    low, high = position_error.get_ylim()
    assert low < smallest and high > 5.0  # the metres of the approach and the last millimetres
    assert lines_labelled(position_error) == [f"tool_position final {final_error:.3g} m"]
    assert [lines_labelled(axis) for axis in coordinates] == [
        [f"tool {name}", f"goal {name} (tool_position)"] for name in ("x", "y", "z")
    ]
    low, high = coordinates[0].get_ylim()
    assert high - low < 1.0  # x swings by tenths of a metre: not flattened on the range of z
    current = figures["disturbance"]
    # The current has no angular part: those three identical zero curves are one entry.
    assert lines_labelled(current.axes[0]) == ["current vx", "current vy", "current vz", "current wx = wy = wz"]
    assert len(lines_labelled(current.axes[1])) == 6
    current_x = next(line for line in current.axes[0].get_lines() if line.get_label() == "current vx").get_ydata()
    assert np.max(np.abs(current_x)) > 0.1
    activations = lines_labelled(figures["activations"].axes[0])
    assert "tpik2.measured_velocity" in activations and "position = orientation" in activations
    assert "tool_position = tool_orientation = preferred_shape = hold" in activations
    assert lines_labelled(figures["joints"].axes[0]) == [f"q{i}" for i in range(1, 8)] + ["limits (same colour)"]
    paths = save_figures(figures, tmp_path / "svg", "svg")
    assert sorted(p.name for p in paths) == sorted(f"{name}.svg" for name in figures)
    assert all(p.stat().st_size > 5000 for p in paths)


def test_joints_that_never_move_are_one_entry(ex6_run):
    run = read_run_data(ex6_run)
    still = {name: np.full_like(run.columns[name], run.columns[name][0]) for name in ("q2", "q4")}
    figure = joints_figure(RunData(run.path, {**run.columns, **still}, run.phases, run.summary, run.scene))
    positions, velocities = figure.axes
    assert lines_labelled(positions) == ["q1", "q3", "q5", "q6", "q7", "q2, q4 constant", "limits (same colour)"]
    assert lines_labelled(velocities) == ["qdot1", "qdot3", "qdot5", "qdot6", "qdot7", "qdot of q2, q4: 0"]
    assert len(positions.collections) == 1  # the two constant joints drawn as one collection


def test_tool_errors_within_two_decades_stay_linear(ex6_run):
    run = read_run_data(ex6_run)
    errors = {"x.tool_position": np.linspace(0.5, 0.1, run.t.size), "x.tool_orientation": np.full(run.t.size, 0.3)}
    figure = tool_figure(RunData(run.path, {**run.columns, **errors}, run.phases, run.summary, run.scene))
    assert [axis.get_yscale() for axis in figure.axes[:2]] == ["linear", "linear"]
    assert figure.axes[0].get_ylim()[0] == 0.0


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


def test_plot_replay_report_of_a_missions_folder_of_runs_take_its_latest(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    for duration in ("1", "2"):
        result = runner.invoke(
            app, ["run", str(MISSIONS / "ex2_1.yaml"), "--set", f"simulation.duration={duration}", "-q"]
        )
        assert result.exit_code == 0, result.output
    base = Path("runs/ex2_1")
    latest = base / os.readlink(base / "latest")
    for command, written in (("plot", "figures"), ("replay", "replay.html"), ("report", "report.html")):
        result = runner.invoke(app, [command, str(base)])
        assert result.exit_code == 0, result.output
        assert (latest / written).exists() and str(latest) in result.output  # the run it took is named
    assert not any((base / name).exists() for name in ("figures", "replay.html", "report.html"))
    assert read_run_data(base).summary["end_time"] == pytest.approx(2.0, abs=0.02)
    # What --force may replace includes what they wrote (recorded in the run's manifest).
    again = runner.invoke(app, ["run", str(MISSIONS / "ex2_1.yaml"), "-o", str(latest), "--force", "-q"])
    assert again.exit_code == 0, again.output


@pytest.mark.parametrize("command", ["plot", "replay", "report"])
def test_a_folder_that_is_neither_a_run_nor_a_missions_runs_is_one_line_and_exit_2(tmp_path, command):
    (tmp_path / "notes.txt").write_text("mine")
    result = CliRunner().invoke(app, [command, str(tmp_path)])
    assert result.exit_code == 2 and "Traceback" not in result.output
    assert result.output.splitlines() == [
        f"{tmp_path}: a folder without results.csv and summary.json and without runs (it holds notes.txt); "
        "expected a run folder (results.csv, summary.json) or a mission's folder of runs "
        "(runs/<mission>: its latest run is taken)"
    ]


def test_sweep_figures_plot_each_metric_against_the_parameters(tmp_path):
    from uvms_mission.sweep import InProcessExecutor, load_sweep, run_sweep

    with InProcessExecutor() as executor:
        run_sweep(load_sweep(REPO / "tests" / "assets" / "sweep_small.yaml"), tmp_path, executor)
    figures = sweep_figures(tmp_path)
    assert {"end_time", "final.position", "mean.x.position", "min.z", "wall_time"} <= set(figures)
    # Every run completed: a table row, not a heat map of one value.
    assert "completed" not in figures
    assert "completed" in [cell.get_text().get_text() for cell in table_cells(figures[CONSTANT_FIGURE])]
    heat = figures["end_time"]
    assert heat.axes[0].get_xlabel() == "tasks.position.gain"
    assert heat.axes[0].get_ylabel() == "tasks.position.target"
    assert len(heat.axes[0].images) == 1
    assert len(heat.axes[0].texts) == 4  # one value per grid cell
    assert heat.axes[1].get_ylabel() == "end_time [s]"  # the colour bar carries the metric and its unit
    assert figures["final.position"].axes[1].get_ylabel() == "final.position [m]"
    assert figures["min.z"].axes[1].get_ylabel() == "min.z [m]"


def table_cells(figure):
    (axis,) = figure.axes
    assert not axis.get_lines() and not axis.images  # a table only
    (table,) = axis.tables
    return table.get_celld().values()


def test_sweep_metrics_equal_everywhere_are_a_table_and_decades_a_log_axis(tmp_path):
    (tmp_path / "sweep.yaml").write_text("parameters: {tasks.alignment.gain: [0.05, 0.5, 1.0]}\n")
    (tmp_path / "sweep.csv").write_text(
        "index,status,tasks.alignment.gain,completed,end_time,final.alignment,end_reason,error,run_dir,reused\n"
        "0,ok,0.05,true,16.71,0.3925,condition,,,false\n"
        "1,ok,0.5,true,16.71,0.01049,condition,,,false\n"
        # A rounding difference in the tenth digit is the same value.
        "2,ok,1,true,16.710000000001,0.0002475,condition,,,false\n"
    )
    figures = sweep_figures(tmp_path)
    assert set(figures) == {"final.alignment", CONSTANT_FIGURE}
    texts = [cell.get_text().get_text() for cell in table_cells(figures[CONSTANT_FIGURE])]
    assert {"completed", "true", "end_time", "16.71 (spread 1e-12)", "end_reason", "condition"} <= set(texts)
    (axis,) = figures["final.alignment"].axes
    assert axis.get_yscale() == "log"  # 0.39 to 0.0002 rad: the small values are not flattened at 0
    assert axis.get_legend() is None  # the axis label names the metric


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
    assert [t["label"] for t in data["targets"]] == ["vehicle target (position)"] and data["goals"] == []
    # The strip's series: every task's value and activation at each frame, with the value's unit.
    assert [task["id"] for task in data["tasks"]] == run.task_ids()
    alignment = next(task for task in data["tasks"] if task["id"] == "alignment")
    assert alignment["unit"] == "rad" and len(alignment["x"]) == len(alignment["A"]) == frames
    assert alignment["x"][-1] == pytest.approx(run.summary["final"]["alignment"], rel=1e-3)
    assert alignment["A"][0] == 0 and alignment["A"][-1] == 1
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
        run_figures(read_run_data(ex3_run))


@pytest.mark.skipif(chromium() is None and not os.environ.get("CI"), reason="no Chromium here (CI installs it)")
@pytest.mark.parametrize("fixture", ["ex3_run", "ex6_run"])
def test_replay_opens_in_headless_chromium_and_draws(fixture, request, tmp_path):
    browser = chromium()
    assert browser is not None, "CI must install Debian's chromium package"
    run = read_run_data(request.getfixturevalue(fixture))
    page = tmp_path / "replay.html"
    page.write_text(replay_html(run))
    end = run.summary["end_time"]
    with DevTools(browser, str(tmp_path / "profile")) as chrome:
        chrome.open(f"{page.as_uri()}#end")
        status = chrome.wait_for("document.body.dataset.status !== 'loading' && document.body.dataset.status")
        assert status.startswith("drawn"), status  # no uncaught error, no console.error, a non-empty canvas
        assert int(status.split()[1]) > 2000
        assert f"t = {end:.2f} / {end:.2f} s" in chrome.evaluate("document.getElementById('clock').textContent")
        # Framed on load: every point of the trajectory, arm, targets and objects in view, spanning at least
        # half of its width or height (a quarter when the camera framed the whole seafloor).
        inside, span = map(float, chrome.evaluate("document.body.dataset.framing").split())
        assert inside == 1.0 and span > 0.45
        # Labels clear of each other and of the vehicle; the legend lists what the scene has.
        placed = chrome.evaluate("document.body.dataset.labels")
        assert placed.endswith(", 0 overlapping") and int(placed.split()[0]) >= 2, placed
        legend = chrome.evaluate("document.getElementById('legend').textContent")
        assert ("tool goal" in legend) == bool(run.tasks_of_type("tool_position"))
        assert "vehicle target" in legend
        # The strip draws every task; clicking it seeks, and the slider and the clock follow.
        assert int(chrome.evaluate("document.body.dataset.strip").split()[1]) > 1000
        rows = chrome.evaluate("[...document.querySelectorAll('#readout tr td:first-child')].map(c => c.textContent)")
        assert rows == run.task_ids()
        strip = chrome.box("strip-canvas")
        times = []
        for share in (0.25, 0.75):
            chrome.click(strip["x"] + share * strip["width"], strip["y"] + 0.5 * strip["height"])
            frame = int(chrome.evaluate("document.getElementById('slider').value"))
            assert int(chrome.evaluate("document.body.dataset.frame")) == frame
            times.append(float(chrome.evaluate("document.getElementById('clock').textContent").split()[2]))
        assert 0.1 * end < times[0] < 0.4 * end and 0.6 * end < times[1] < 0.9 * end, times
        # Following: the vehicle and its arm stay in view.
        follow = chrome.box("follow")
        chrome.click(follow["x"] + follow["width"] / 2, follow["y"] + follow["height"] / 2)
        assert chrome.evaluate("document.getElementById('follow').checked")
        assert chrome.evaluate("document.body.dataset.framing").split()[0] == "1.000"
        assert chrome.evaluate("document.body.dataset.status").startswith("drawn")  # still no error
        shot = chrome.screenshot()
    from matplotlib.image import imread

    pixels = imread(io.BytesIO(shot), format="png")
    assert pixels.shape[1] == 1000
    # Not a blank page: many distinct colours.
    assert len(np.unique((pixels[:, :, :3] * 255).astype(int).reshape(-1, 3), axis=0)) > 200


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
