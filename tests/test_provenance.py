import json
import platform
from datetime import UTC, datetime, timedelta
from pathlib import Path

import numba
import numpy
import pytest

from uvms_mission import __version__, api
from uvms_mission.formats.mission.loader import load_mission
from uvms_mission.runs.provenance import PROVENANCE_KEY, iso_utc, mission_hash, parse_iso_utc
from uvms_mission.sweep import InProcessExecutor, load_sweep, run_sweep
from uvms_mission.sweep.point_run import overrides_of

ASSETS = Path(__file__).parent / "assets"
SMALL = ASSETS / "small.yaml"
OVERRIDES = ["simulation.duration=2", "tasks.position.gain=0.5"]


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    before = datetime.now(UTC).replace(microsecond=0)
    out = tmp_path_factory.mktemp("provenance") / "run"
    api.run(SMALL, overrides=OVERRIDES, output=out)
    after = datetime.now(UTC)
    return json.loads((out / "summary.json").read_text()), before, after


def test_summary_records_what_produced_the_run(recorded):
    summary, before, after = recorded
    provenance = summary[PROVENANCE_KEY]
    assert set(provenance) == {
        "uvms_mission",
        "started_at",
        "mission_file",
        "overrides",
        "mission_hash",
        "python",
        "numpy",
        "numba",
        "platform",
        "host",
    }
    assert provenance["uvms_mission"] == __version__
    assert provenance["overrides"] == OVERRIDES  # as given, in order
    assert provenance["mission_file"] == str(SMALL.resolve())
    assert provenance["mission_hash"] == mission_hash(load_mission(SMALL, OVERRIDES).record())
    assert provenance["python"] == platform.python_version()
    assert (provenance["numpy"], provenance["numba"]) == (numpy.__version__, numba.__version__)
    assert provenance["platform"] == platform.platform() and provenance["host"] == platform.node()
    assert provenance["started_at"].endswith("Z")
    assert before <= parse_iso_utc(provenance["started_at"]) <= after


def test_provenance_stays_apart_from_the_results(recorded):
    summary, _, _ = recorded
    # Two seconds at gain 0.5 do not reach the waypoint (1.1 m away at 0.5 m/s at most): the stop phase never runs.
    assert (summary["completed"], summary["end_reason"], summary["end_time"]) == (False, "duration", 2.0)
    assert [phase["entered_at"] for phase in summary["phases"]] == [0.0, None]
    assert "uvms_mission" not in summary and "overrides" not in summary


def test_the_hash_follows_the_effective_mission():
    base = mission_hash(load_mission(SMALL).record())
    assert mission_hash(load_mission(SMALL).record()) == base
    assert mission_hash(load_mission(SMALL, ["tasks.position.gain=0.5"]).record()) != base
    # The same effective mission, however it was written, has the same hash.
    assert mission_hash(load_mission(SMALL, ["simulation.duration=30"]).record()) == base


def test_iso_utc_round_trips():
    moment = datetime(2026, 12, 14, 20, 30, 15, tzinfo=UTC)
    assert iso_utc(moment) == "2026-12-14T20:30:15Z"
    assert parse_iso_utc(iso_utc(moment)) == moment
    assert iso_utc(moment.astimezone(datetime.now().astimezone().tzinfo)) == "2026-12-14T20:30:15Z"


def test_sweep_points_carry_provenance_with_the_resume_hash(tmp_path):
    before = datetime.now(UTC).replace(microsecond=0)
    sweep = load_sweep(ASSETS / "sweep_small.yaml")
    with InProcessExecutor() as executor:
        report = run_sweep(sweep, tmp_path, executor)
    after = datetime.now(UTC)
    assert report.failed == 0
    for row in report.rows:
        run_dir = tmp_path / row.run_dir
        provenance = json.loads((run_dir / "summary.json").read_text())[PROVENANCE_KEY]
        point = json.loads((run_dir / "point.json").read_text())
        assert provenance["mission_hash"] == point["hash"]
        assert provenance["overrides"] == overrides_of({**sweep.spec.overrides, **row.parameters})
        assert provenance["overrides"][0] == "simulation.duration=15"
        assert before - timedelta(seconds=1) <= parse_iso_utc(provenance["started_at"]) <= after
