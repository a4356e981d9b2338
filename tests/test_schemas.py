"""The committed JSON Schemas are current, and an independent validator agrees with ours where it can."""

import json
from pathlib import Path

import jsonschema
import pytest

from uvms_mission.errors import InputError
from uvms_mission.formats.mission.schema import mission_json_schema
from uvms_mission.formats.yamlfile import load_yaml
from uvms_mission.study import StudySpec
from uvms_mission.sweep import SweepSpec
from uvms_mission.tasks import register
from uvms_mission.tasks.registry import unregister
from uvms_mission.tasks.vehicle_position import VehiclePosition

REPO = Path(__file__).parent.parent
BROKEN = Path(__file__).parent / "assets" / "broken"
MISSION_SCHEMA = json.loads((REPO / "schemas" / "mission.schema.json").read_text())
SWEEP_SCHEMA = json.loads((REPO / "schemas" / "sweep.schema.json").read_text())
STUDY_SCHEMA = json.loads((REPO / "schemas" / "study.schema.json").read_text())
# Every broken file, by whether JSON Schema can express its mistake. The others need the YAML text
# (not YAML data), a cross-reference, another file, arithmetic, or a rule between two fields.
SCHEMA_EXPRESSIBLE = {
    "bad_condition",
    "bad_name",
    "negative_dt",
    "number_as_text",
    "unknown_field",
    "unknown_type",
}
NOT_YAML_DATA = {"duplicate_key", "python_tag", "syntax"}  # refused while reading the text
SCHEMA_INEXPRESSIBLE = {
    "action_not_in_hierarchy",  # a cross-reference
    "unknown_id",  # a cross-reference
    "unknown_point",  # the site file's points
    "bad_expression",  # arithmetic text: any string is a number to the schema
    "dt_longer_than_duration",  # two fields compared
    "too_many_steps",  # arithmetic over two fields
    "infinite_duration",  # ".inf" in YAML: a float to the schema
    "upper_without_maximum",  # a rule between a task's kind and its fields
}


def _data(path: Path):
    return load_yaml(path.read_text(encoding="utf-8"), str(path))[0]


def _errors(schema: dict, data) -> list[str]:
    validator = jsonschema.Draft202012Validator(schema)
    return [error.message for error in validator.iter_errors(data)]


def _committed_mission_schema_is_current() -> None:
    # The committed schema describes the built-in task types: installed plug-ins are left out.
    assert json.loads(json.dumps(mission_json_schema(include_plugins=False))) == MISSION_SCHEMA, (
        "regenerate with: uvms schema --builtin > schemas/mission.schema.json"
    )


def test_committed_schemas_are_current():
    _committed_mission_schema_is_current()
    assert json.loads(json.dumps(SweepSpec.model_json_schema(by_alias=True))) == SWEEP_SCHEMA, (
        "regenerate with: uvms schema sweep > schemas/sweep.schema.json"
    )
    assert json.loads(json.dumps(StudySpec.model_json_schema(by_alias=True))) == STUDY_SCHEMA, (
        "regenerate with: uvms schema study > schemas/study.schema.json"
    )
    jsonschema.Draft202012Validator.check_schema(MISSION_SCHEMA)
    jsonschema.Draft202012Validator.check_schema(SWEEP_SCHEMA)
    jsonschema.Draft202012Validator.check_schema(STUDY_SCHEMA)


@pytest.fixture
def plugin_type():
    """A task type registered as a plug-in's would be (not built in)."""
    cls = type("Beacon", (VehiclePosition,), {"name": "beacon", "summary": "vehicle origin to a beacon (3 rows)"})
    register(cls, "uvms-beacon")
    yield cls
    unregister("beacon")


def test_an_installed_plugin_leaves_the_committed_schema_current(plugin_type):
    assert '"BeaconSpec"' in json.dumps(mission_json_schema())  # `uvms schema` describes it
    _committed_mission_schema_is_current()


@pytest.mark.parametrize(
    "path",
    sorted((REPO / "missions").glob("*.yaml")) + sorted((REPO / "missions" / "variants").glob("*.yaml")),
    ids=lambda path: path.stem,
)
def test_shipped_missions_pass_the_schema(path):
    assert _errors(MISSION_SCHEMA, _data(path)) == []


@pytest.mark.parametrize("path", sorted((REPO / "missions" / "sweeps").glob("*.yaml")), ids=lambda path: path.stem)
def test_shipped_sweeps_pass_the_schema(path):
    assert _errors(SWEEP_SCHEMA, _data(path)) == []


@pytest.mark.parametrize("path", sorted((REPO / "missions" / "studies").glob("*.yaml")), ids=lambda path: path.stem)
def test_shipped_studies_pass_the_schema(path):
    assert path.read_text().startswith("# yaml-language-server: $schema=../../schemas/study.schema.json")
    assert _errors(STUDY_SCHEMA, _data(path)) == []
    broken = {**_data(path), "sampler": "annealing", "trials": 0}
    assert len(_errors(STUDY_SCHEMA, broken)) == 2


@pytest.mark.parametrize("stem", sorted(SCHEMA_EXPRESSIBLE))
def test_broken_files_the_schema_can_express_fail_it(stem):
    assert _errors(MISSION_SCHEMA, _data(BROKEN / f"{stem}.yaml"))


def test_every_broken_file_is_classified_once():
    classes = [SCHEMA_EXPRESSIBLE, NOT_YAML_DATA, SCHEMA_INEXPRESSIBLE]
    assert sum(len(names) for names in classes) == len(set().union(*classes))  # no file in two classes
    assert {path.stem for path in BROKEN.glob("*.yaml")} == set().union(*classes)  # each file in one


@pytest.mark.parametrize("stem", sorted(SCHEMA_INEXPRESSIBLE))
def test_broken_files_the_schema_cannot_express_pass_it(stem):
    # Caught only by our loader: if the schema starts catching one, it moves to SCHEMA_EXPRESSIBLE.
    assert _errors(MISSION_SCHEMA, _data(BROKEN / f"{stem}.yaml")) == []


@pytest.mark.parametrize("stem", sorted(NOT_YAML_DATA))
def test_broken_files_that_are_not_yaml_data_are_refused_while_read(stem):
    with pytest.raises(InputError):
        _data(BROKEN / f"{stem}.yaml")


@pytest.mark.parametrize(
    ("change", "valid"),
    [
        ({"simulation": {"dt": -0.005, "duration": 10}}, False),
        ({"simulation": {"dt": 0, "duration": 10}}, False),
        ({"simulation": {"dt": "abc", "duration": 10}}, False),
        ({"simulation": {"dt": "pi/600", "duration": "2*pi"}}, True),
        ({"simulation": {"dt": 0.005, "duration": 10, "integrator": "rk4"}}, False),
        ({"simulation": {"dt": 0.005, "duration": 10, "log_every": 0}}, False),
        ({"transition_time": -1}, False),
        ({"coordination": "both"}, False),
        ({"name": "../x"}, False),
        ({"name": ""}, False),
        ({"initial_state": {"pose": [0, 0, -35, 0, 0, "pi/2"]}}, True),
        ({"initial_state": {"pose": [0, 0, -35, 0, 0, "south"]}}, False),
        ({"initial_state": {"pose": [0, 0, -35]}}, False),
    ],
)
def test_the_mission_schema_is_as_strict_as_it_can_say(change, valid):
    data = {**_data(REPO / "missions" / "ex3.yaml"), **change}
    assert (_errors(MISSION_SCHEMA, data) == []) is valid


@pytest.mark.parametrize(
    ("change", "valid"),
    [
        ({"mode": "shuffle"}, False),
        ({"name": "a/b"}, False),
        ({"parameters": {}}, False),
        ({"parameters": {"tasks.alignment.gain": []}}, False),
        ({"parameters": {"tasks.alignment.gain": {"linspace": [0, 1, 0]}}}, False),
        ({"parameters": {"tasks.alignment.gain": {"linspace": [0, 1, 1000000000]}}}, False),
        ({"parameters": {"tasks.alignment.gain": {"linspace": [0, "pi", 5]}}}, True),
        ({"parameters": {"tasks.alignment.gain": {"linspace": [0, 1, 5], "x": 1}}}, False),
        ({"seed": -1}, False),
        ({"mode": "random", "n": 0, "parameters": {"tasks.alignment.gain": {"uniform": [0, 1]}}}, False),
        ({"mode": "random", "n": 5, "parameters": {"tasks.alignment.gain": {"uniform": [0, 1]}}}, True),
    ],
)
def test_the_sweep_schema_is_as_strict_as_it_can_say(change, valid):
    data = {**_data(REPO / "missions" / "sweeps" / "ex3_alignment_gain.yaml"), **change}
    assert (_errors(SWEEP_SCHEMA, data) == []) is valid
