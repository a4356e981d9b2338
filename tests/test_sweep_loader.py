import csv
import shutil
import time
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from uvms_mission.cli import app
from uvms_mission.errors import InputError
from uvms_mission.sweep import InProcessExecutor, is_sweep_file, load_sweep, multirun, run_sweep, validate_sweep
from uvms_mission.sweep.schema import MAX_POINTS

ASSETS = Path(__file__).parent / "assets"
REPO = Path(__file__).parent.parent
runner = CliRunner()


def _sweep(tmp_path: Path, body: str) -> Path:
    shutil.copy(ASSETS / "small.yaml", tmp_path / "small.yaml")
    path = tmp_path / "sweep.yaml"
    path.write_text("name: s\nmission: small.yaml\n" + body)
    return path


def _problems(call) -> list[str]:
    with pytest.raises(InputError) as caught:
        call()
    return [str(problem) for problem in caught.value.problems]


@pytest.mark.parametrize(
    ("body", "expected"),
    [
        ("parameters: {tasks.position.gain: {linspace: [0, 1, 1.0e+9]}}\n", "less than or equal to 100000"),
        ("parameters: {tasks.position.gain: {linspace: [0, 1, 1e9]}}\n", "valid integer"),
        (
            "parameters:\n" + "".join(f"  tasks.t{i}.gain: {list(range(100))}\n" for i in range(6)),
            f"the sweep has 1000000000000 points (100 x 100 x 100 x 100 x 100 x 100); the limit is {MAX_POINTS}",
        ),
        ("mode: random\nn: 1000000000\nparameters: {tasks.position.gain: {uniform: [0, 1]}}\n", "n: Input should be"),
        ("mode: random\nn: 3\nseed: -1\nparameters: {tasks.position.gain: {uniform: [0, 1]}}\n", "seed: Input"),
        ("parameters: {tasks.position.gain: {logspace: [0, 400, 3]}}\n", "beyond the largest float"),
        ("parameters: {tasks.position.gain: {linspace: [-1.0e+308, 1.0e+308, 3]}}\n", "too wide for a float"),
        ("parameters: {tasks.position.gain: [.inf]}\n", "values must be finite"),
        ("parameters: {tasks.position.gain: []}\n", "at least 1 item"),
        ("parameters: {tasks..gain: [1]}\n", "is not a dotted path into the mission"),
        ("parameters: {tasks.position.gain: {linspace: [0, 1, 3], x: 1}}\n", "parameters.tasks.position.gain.x"),
    ],
)
def test_sweep_sizes_and_values_are_checked_before_expansion(tmp_path, body, expected):
    path = _sweep(tmp_path, body)
    started = time.perf_counter()
    problems = _problems(lambda: load_sweep(path))
    assert time.perf_counter() - started < 30  # expanding any of them would not end
    assert any(expected in p for p in problems), problems
    assert all(p.startswith(f"{path}:") for p in problems)


def test_dry_run_and_validate_check_every_point_at_its_value(tmp_path):
    path = _sweep(
        tmp_path,
        "parameters:\n  tasks.position.gain: [0.5, -1, abc]\n  tasks.orientation.target: [[0, 0, 0.3], [0, 0]]\n",
    )
    sweep = load_sweep(path)  # the file itself is fine; its points are not
    assert len(sweep.points) == 6
    problems = _problems(lambda: validate_sweep(sweep))
    assert problems == [
        f"{path}:4:30: parameters.tasks.position.gain[1]: points 2, 3: tasks.position.gain = -1: "
        "Input should be greater than or equal to 0",
        f'{path}:4:34: parameters.tasks.position.gain[2]: points 4, 5: tasks.position.gain = "abc": '
        "'abc': only numbers, pi, + - * / ** and parentheses are allowed",
        f"{path}:5:43: parameters.tasks.orientation.target[1]: points 1, 3, 5: tasks.orientation.target = [0, 0]: "
        "List should have at least 3 items after validation, not 2",
    ]
    for command in (["sweep", str(path), "--dry-run"], ["validate", str(path)]):
        result = runner.invoke(app, command)
        assert result.exit_code == 2
        assert result.output.count("parameters.tasks.") == 3, result.output


def test_validate_recognises_sweep_files_by_content():
    sweeps = sorted((REPO / "missions" / "sweeps").glob("*.yaml"))
    assert all(is_sweep_file(path) for path in sweeps)
    assert not is_sweep_file(REPO / "missions" / "ex3.yaml")
    result = runner.invoke(app, ["validate", *map(str, sweeps), str(REPO / "missions" / "ex3.yaml")])
    assert result.exit_code == 0, result.output
    assert "ex6_current_amplitude.yaml: sweep of 6 runs" in result.output
    assert result.output.count("ok ") == len(sweeps) + 1


def test_multirun_builds_the_sweep_a_file_would_describe():
    sweep = multirun(
        REPO / "missions" / "ex3.yaml",
        ["tasks.alignment.gain=0.05,0.5,1", "simulation.dt=0.005,0.01"],
        overrides=["simulation.log_every=20"],
    )
    assert sweep.spec.name == "ex3_multirun"
    assert sweep.spec.overrides == {"simulation.log_every": 20}
    assert [tuple(p.values()) for p in sweep.points] == [(g, dt) for g in (0.05, 0.5, 1) for dt in (0.005, 0.01)]
    copy = yaml.safe_load(sweep.text)
    assert copy["parameters"] == {"tasks.alignment.gain": [0.05, 0.5, 1], "simulation.dt": [0.005, 0.01]}
    assert Path(copy["mission"]) == (REPO / "missions" / "ex3.yaml").resolve()
    vectors = multirun(
        REPO / "missions" / "ex3.yaml",
        ["initial_state.pose=[8.5, 38.5, -36, 0, 0, 0.5],[8.5, 38.5, -36, 0, 0, pi/4]", "coordination=single,parallel"],
        mode="zip",
        name="poses",
    )
    assert vectors.spec.name == "poses" and len(vectors.points) == 2
    assert vectors.points[1] == {"initial_state.pose": [8.5, 38.5, -36, 0, 0, "pi/4"], "coordination": "parallel"}
    generated = multirun(REPO / "missions" / "ex3.yaml", ["tasks.alignment.gain={linspace: [0, 1, 5]}"])
    assert [p["tasks.alignment.gain"] for p in generated.points] == [0.0, 0.25, 0.5, 0.75, 1.0]


def test_command_line_sweep_problems_are_located_against_their_option():
    mission = REPO / "missions" / "ex3.yaml"
    assert _problems(lambda: validate_sweep(multirun(mission, ["tasks.alignment.gain=0.5,-1"]))) == [
        "--param: tasks.alignment.gain[1]: point 1: tasks.alignment.gain = -1: "
        "Input should be greater than or equal to 0"
    ]
    assert _problems(lambda: multirun(mission, ["a=1,2", "b=1"], mode="zip")) == [
        "--param: parameters: mode zip needs the same number of values for every parameter (a: 2, b: 1)"
    ]
    assert _problems(lambda: multirun(mission, ["x=1"], mode="shuffle", name="a/b")) == [
        "--name: a name is letters, digits, '_', '-' and '.' only, not '/' (it names a folder)",
        "--mode: Input should be 'grid', 'zip' or 'random'",
    ]
    assert _problems(lambda: multirun(mission, ["tasks.alignment.gain=[0.5"])) == [
        "--param: tasks.alignment.gain: values '[0.5': YAML syntax error: expected ',' or ']', but got '<stream end>'"
    ]
    assert _problems(lambda: multirun(mission, ["x=1"], overrides=["simulation.dt=-1"])) == [
        "--set: simulation.dt: Input should be greater than 0"
    ]
    assert _problems(lambda: multirun(mission, [])) == ["--param: a sweep of a mission file needs at least one --param"]
    sweep_file = REPO / "missions" / "sweeps" / "ex3_alignment_gain.yaml"
    assert _problems(lambda: load_sweep(sweep_file, ["tasks.landing.gain=-1"])) == [
        "--set: tasks.landing.gain: Input should be greater than or equal to 0"
    ]


def test_cli_multirun_runs_resumes_and_matches_the_equivalent_sweep_file(tmp_path):
    shutil.copy(ASSETS / "small.yaml", tmp_path / "small.yaml")
    options = ["--param", "tasks.position.gain=0.4,0.8", "--set", "simulation.duration=4", "-w", "1", "-q"]
    first = runner.invoke(app, ["sweep", str(tmp_path / "small.yaml"), "-o", str(tmp_path / "multi"), *options])
    assert first.exit_code == 0, first.output
    again = runner.invoke(
        app, ["sweep", str(tmp_path / "small.yaml"), "-o", str(tmp_path / "multi"), *options, "--resume"]
    )
    assert again.exit_code == 0, again.output
    # DIR/sweep.yaml is an equivalent sweep file: run as a file it gives the same table.
    copy = tmp_path / "multi" / "sweep.yaml"
    assert yaml.safe_load(copy.read_text())["name"] == "small_multirun"
    with InProcessExecutor() as executor:
        run_sweep(load_sweep(copy), tmp_path / "file", executor)

    def table(path):
        with path.open(newline="") as handle:
            return [
                {k: v for k, v in row.items() if k not in ("wall_time", "reused")} for row in csv.DictReader(handle)
            ]

    multi = table(tmp_path / "multi" / "sweep.csv")
    assert [row["tasks.position.gain"] for row in multi] == ["0.4", "0.8"]
    assert multi == table(tmp_path / "file" / "sweep.csv")
    with (tmp_path / "multi" / "sweep.csv").open(newline="") as handle:
        assert [row["reused"] for row in csv.DictReader(handle)] == ["true", "true"]


def test_cli_sweep_of_a_mission_without_param_says_what_to_do():
    result = runner.invoke(app, ["sweep", str(REPO / "missions" / "ex3.yaml"), "--dry-run"])
    assert result.exit_code == 2
    assert "is a mission file: vary it with --param" in result.output
    sweep_file = str(REPO / "missions" / "sweeps" / "ex3_alignment_gain.yaml")
    result = runner.invoke(app, ["sweep", sweep_file, "--mode", "zip", "--dry-run"])
    assert result.exit_code == 2 and "--mode: is for a sweep of a mission file" in result.output
    result = runner.invoke(app, ["sweep", sweep_file, "--param", "tasks.landing.gain=0.3,0.6", "--dry-run"])
    assert result.exit_code == 0 and "6 runs" in result.output
