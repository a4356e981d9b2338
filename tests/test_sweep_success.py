"""Monte Carlo sweeps: success conditions, random distributions, intervals and the sequential stop."""

import json
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import binomtest, norm
from typer.testing import CliRunner

from uvms_mission.cli import app
from uvms_mission.errors import InputError
from uvms_mission.sweep import InProcessExecutor, LocalPoolExecutor, SweepSpec, load_sweep, run_sweep
from uvms_mission.sweep.intervals import SuccessRate, clopper_pearson_interval, wilson_halfwidth, wilson_interval
from uvms_mission.sweep.points import Points
from uvms_mission.sweep.success import parse_condition
from uvms_mission.sweep.table import read_table_rows

ASSETS = Path(__file__).parent / "assets"

MONTE_CARLO = """name: mc
mission: small.yaml
mode: random
n: {n}
seed: 5
parameters:
  tasks.position.gain: {{uniform: [0.05, 1.0]}}
  initial_state.pose.5: {{normal: [0.0, 0.3], bounds: [-0.5, 0.5]}}
overrides: {{simulation.duration: 8}}
metrics: [completed, entered.stop]
success: completed and entered.stop < 5
"""


def write_sweep(tmp_path: Path, text: str) -> Path:
    shutil.copy(ASSETS / "small.yaml", tmp_path / "small.yaml")
    path = tmp_path / "mc.yaml"
    path.write_text(text)
    return path


# Intervals


def test_intervals_match_scipys_published_example():
    # scipy.stats.binomtest documentation: 7 successes in 50 trials, exact 95 % interval.
    low, high = clopper_pearson_interval(7, 50)
    assert (round(low, 4), round(high, 4)) == (0.0582, 0.2674)
    wilson = binomtest(7, 50).proportion_ci(method="wilson")
    assert wilson_interval(7, 50) == pytest.approx((wilson.low, wilson.high), abs=1e-15)


@pytest.mark.parametrize("runs", [1, 10, 37])
def test_intervals_at_none_and_all_successes(runs):
    z = norm.ppf(0.975)
    assert clopper_pearson_interval(0, runs) == pytest.approx((0.0, 1 - 0.025 ** (1 / runs)), abs=1e-12)
    assert clopper_pearson_interval(runs, runs) == pytest.approx((0.025 ** (1 / runs), 1.0), abs=1e-12)
    assert wilson_interval(0, runs) == pytest.approx((0.0, z**2 / (runs + z**2)), abs=1e-12)
    assert wilson_interval(runs, runs) == pytest.approx((runs / (runs + z**2), 1.0), abs=1e-12)


def test_a_higher_level_widens_the_interval_and_bad_counts_are_refused():
    assert wilson_halfwidth(20, 50, 0.99) > wilson_halfwidth(20, 50, 0.95) > wilson_halfwidth(20, 50, 0.8)
    for successes, runs, level in ((3, 2, 0.95), (0, 0, 0.95), (1, 2, 1.0)):
        with pytest.raises(ValueError):
            wilson_interval(successes, runs, level)
    document = SuccessRate(7, 50).document()
    assert document["rate"] == 0.14 and document["clopper_pearson"] == list(clopper_pearson_interval(7, 50))


# Conditions


@pytest.mark.parametrize(
    ("text", "metrics", "expected"),
    [
        ("completed and final.alignment < 0.05", {"completed": True, "final.alignment": 0.01}, True),
        ("completed and final.alignment < 0.05", {"completed": False, "final.alignment": 0.01}, False),
        ("completed and final.alignment < 0.05", {"completed": True, "final.alignment": 0.05}, False),
        ("not completed or min_altitude >= -1e-3", {"completed": True, "min_altitude": 0.0}, True),
        ("entered.land < 20", {"entered.land": None}, False),  # never entered: not a success
        ("not entered.land < 20", {"entered.land": None}, True),
        ("(a > 1 or b > 1) and c", {"a": 0, "b": 2, "c": 1}, True),
        ("mean.x.tool_position@manipulate+10 < 0.01", {"mean.x.tool_position@manipulate+10": 0.005}, True),
        ("x > -pi", {"x": -1.0}, True),
        ("yaw > -1.5", {"yaw": -1.0}, True),
        ("completed == true", {"completed": True}, True),
        ("end_reason == 1", {"end_reason": "completed"}, False),
    ],
)
def test_conditions(text, metrics, expected):
    assert parse_condition(text).holds(metrics) is expected


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty"),
        ("completed and", "ends where a value"),
        ("a < b < c", "chained comparison"),
        ("(a < 1", "not closed"),
        ("a $ 1", "unexpected '$ 1' at character 3"),
        ("a < 1 b", "unexpected 'b'"),
        ("x > pi/2", "unexpected '/2'"),  # no arithmetic
    ],
)
def test_malformed_conditions_say_where(text, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        parse_condition(text)


def test_a_success_condition_with_an_unknown_metric_is_located(tmp_path):
    path = write_sweep(tmp_path, MONTE_CARLO.format(n=3).replace("entered.stop < 5", "entered.nowhere < 5"))
    with pytest.raises(InputError) as caught:
        load_sweep(path)
    [problem] = caught.value.problems
    assert str(problem).startswith(f"{path}:11:1: success: in ") and "unknown phase 'nowhere'" in str(problem)


# Distributions


def test_random_draws_follow_their_distributions_and_the_seed():
    spec = SweepSpec.model_validate(
        {
            "name": "r",
            "mission": "m",
            "mode": "random",
            "n": 4000,
            "seed": 11,
            "parameters": {
                "a": {"normal": [1.0, 0.5], "bounds": [0.5, 2.0]},
                "b": {"choice": ["x", "y", "z"], "weights": [1, 0, 3]},
                "c": {"normal": [0.0, 2.0]},
                "d": [[0, 1], [2, 3]],
            },
        }
    )
    points = list(Points(spec))
    a = np.array([p["a"] for p in points])
    assert a.min() >= 0.5 and a.max() <= 2.0
    # The mean of a normal truncated to [mean - sd, mean + 2 sd].
    alpha, beta = -1.0, 2.0
    expected = 1.0 + 0.5 * (norm.pdf(alpha) - norm.pdf(beta)) / (norm.cdf(beta) - norm.cdf(alpha))
    assert abs(a.mean() - expected) < 4 * a.std() / math.sqrt(a.size)
    b = [p["b"] for p in points]
    assert b.count("y") == 0 and abs(b.count("z") / len(b) - 0.75) < 0.03
    c = np.array([p["c"] for p in points])
    assert abs(c.std() - 2.0) < 0.1
    assert {json.dumps(p["d"]) for p in points} == {"[0, 1]", "[2, 3]"}
    # The first points of a longer sweep are those of a shorter one, and indexing gives the same.
    shorter = list(Points(spec.model_copy(update={"n": 50})))
    assert shorter == points[:50] and Points(spec)[49] == points[49]


def test_a_grid_point_is_built_from_its_index_without_expanding():
    grid = SweepSpec.model_validate(
        {"name": "g", "mission": "m", "parameters": {"a": {"linspace": [0, 999, 1000]}, "b": list(range(100))}}
    )
    points = Points(grid)
    assert len(points) == 100_000
    assert points[0] == {"a": 0.0, "b": 0} and points[12_345] == {"a": 123.0, "b": 45}
    assert points[-1] == {"a": 999.0, "b": 99}
    assert list(points[2:4]) == [{"a": 0.0, "b": 2}, {"a": 0.0, "b": 3}]


@pytest.mark.parametrize(
    ("parameters", "message"),
    [
        ("{normal: [0, -1]}", "greater than 0"),
        ("{normal: [5, 1], bounds: [0, 1]}", "the mean must lie within the bounds"),
        ("{choice: [1, 2], weights: [1]}", "1 weights for 2 values"),
        ("{choice: [1, 2], weights: [0, 0]}", "at least one weight must be positive"),
    ],
)
def test_bad_distributions_are_located(tmp_path, parameters, message):
    head = "name: bad\nmission: small.yaml\nmode: random\nn: 2\nparameters:\n"
    path = write_sweep(tmp_path, f"{head}  tasks.position.gain: {parameters}\n")
    with pytest.raises(InputError) as caught:
        load_sweep(path)
    assert any(message in str(p) and str(p).startswith(f"{path}:6:") for p in caught.value.problems), caught.value


def test_distributions_need_mode_random(tmp_path):
    path = write_sweep(tmp_path, "name: bad\nmission: small.yaml\nparameters:\n  a.b: {normal: [0, 1]}\n")
    with pytest.raises(InputError, match="normal draws need mode random"):
        load_sweep(path)


# Running


def _rows(directory: Path) -> list[dict[str, str]]:
    _, rows = read_table_rows(directory / "sweep.csv")
    return [{k: v for k, v in row.items() if k not in ("wall_time", "reused")} for row in rows]


def test_the_success_rate_counts_the_table_and_matches_scipy(tmp_path):
    path = write_sweep(tmp_path, MONTE_CARLO.format(n=12))
    with InProcessExecutor() as executor:
        report = run_sweep(load_sweep(path), tmp_path / "out", executor, level=0.9)
    rows = _rows(tmp_path / "out")
    successes = sum(row["success"] == "true" for row in rows)
    assert 0 < successes < 12  # the gain range spans both outcomes
    for row in rows:
        reached = row["entered.stop"] != "" and float(row["entered.stop"]) < 5
        assert (row["success"] == "true") == (row["completed"] == "true" and reached)
    block = json.loads((tmp_path / "out" / "sweep.json").read_text())["success"]
    exact = binomtest(successes, 12).proportion_ci(confidence_level=0.9, method="exact")
    assert block["successes"] == successes and block["runs"] == 12 and block["level"] == 0.9
    assert block["clopper_pearson"] == [exact.low, exact.high]
    assert report.success is not None and report.success.successes == successes


def test_until_halfwidth_stops_at_the_first_narrow_prefix_the_same_on_every_executor(tmp_path):
    path = write_sweep(tmp_path, MONTE_CARLO.format(n=60))
    sweep = load_sweep(path)
    with LocalPoolExecutor(2) as executor:
        pooled = run_sweep(sweep, tmp_path / "pool", executor, until_halfwidth=0.2)
    with InProcessExecutor() as executor:
        serial = run_sweep(sweep, tmp_path / "serial", executor, until_halfwidth=0.2)
    rows = _rows(tmp_path / "pool")
    assert rows == _rows(tmp_path / "serial")
    stop = pooled.stopped_at
    assert stop is not None and stop == serial.stopped_at and stop < 60
    assert [int(row["index"]) for row in rows] == list(range(stop))
    outcomes = [row["success"] == "true" for row in rows]
    halfwidths = [wilson_halfwidth(sum(outcomes[:k]), k) for k in range(1, stop + 1)]
    assert halfwidths[-1] <= 0.2 and all(h > 0.2 for h in halfwidths[:-1])
    assert sorted(p.name for p in (tmp_path / "pool" / "runs").iterdir()) == [f"{i:04d}" for i in range(stop)]
    summary = json.loads((tmp_path / "pool" / "sweep.json").read_text())
    assert summary["stopped_at"] == stop and summary["success"]["runs"] == stop


def test_the_command_line_reports_the_rate_and_refuses_a_stop_without_condition(tmp_path):
    shutil.copy(ASSETS / "small.yaml", tmp_path / "small.yaml")
    base = [
        "sweep",
        str(tmp_path / "small.yaml"),
        "--param",
        "tasks.position.gain={uniform: [0.05, 1.0]}",
        "--mode",
        "random",
        "--n",
        "6",
        "--seed",
        "2",
        "--set",
        "simulation.duration=8",
        "-w",
        "1",
    ]
    result = CliRunner().invoke(app, [*base, "-o", str(tmp_path / "a"), "--success", "completed", "--json"])
    assert result.exit_code == 0, result.output
    document = json.loads(result.stdout)
    block = document["success"]
    assert block["runs"] == 6 and block["successes"] == sum(row["success"] for row in document["rows"])
    assert "success" in document["columns"]
    refused = CliRunner().invoke(app, [*base, "-o", str(tmp_path / "b"), "--until-halfwidth", "0.1"])
    assert refused.exit_code == 2 and "--until-halfwidth: needs a success condition" in refused.output
    assert (tmp_path / "a" / "sweep.yaml").read_text().count("success: completed") == 1
