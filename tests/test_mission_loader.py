import json
from pathlib import Path

import pytest

from tests.fuzz import ALIAS_BOMB
from uvms_mission.api import compile as compile_mission
from uvms_mission.errors import InputError
from uvms_mission.formats.mission.loader import load_mission
from uvms_mission.tasks import task_types

ASSETS = Path(__file__).parent / "assets"
REPO = Path(__file__).parent.parent
BROKEN = sorted((ASSETS / "broken").glob("*.yaml"))


def _problems(path, overrides=()):
    with pytest.raises(InputError) as caught:
        compile_mission(load_mission(path, overrides))
    return [str(problem) for problem in caught.value.problems]


@pytest.mark.parametrize("path", BROKEN, ids=lambda path: path.stem)
def test_broken_file_reports_the_expected_line(path):
    # {task_types}: the registered task types, as the message lists them.
    expected = path.read_text().splitlines()[0].removeprefix("# expect: ")
    expected = expected.replace("{task_types}", ", ".join(sorted(task_types())))
    assert f"{path}:{expected}" in _problems(path)


def test_every_problem_is_reported_at_once(tmp_path):
    mission = tmp_path / "many.yaml"
    mission.write_text(
        "name: many\nrobot: robust\nenvironment: robust_site\nsimulation: {dt: 0, duration: -1}\n"
        "initial_state: {pose: [0, 0, -35]}\n"
        "tasks: {p: {type: vehicle_position, target: [0, 0, -36]}}\nhierarchy: [p]\n"
    )
    problems = _problems(mission)
    assert any("simulation.dt" in p for p in problems)
    assert any("simulation.duration" in p for p in problems)
    assert any("initial_state.pose" in p for p in problems)


def test_overrides_are_typed_and_validated():
    loaded = load_mission(
        ASSETS / "small.yaml",
        ["simulation.duration=5", "tasks.position.gain=0.3", "initial_state.pose=[1, 2, -30, 0, 0, pi/2]"],
    )
    assert loaded.spec.simulation.duration == 5
    assert loaded.spec.tasks["position"].gain == 0.3
    assert loaded.spec.initial_state.pose[5] == pytest.approx(1.5707963267948966)
    problems = _problems(ASSETS / "small.yaml", ["simulation.dt=fast"])
    assert any("simulation.dt" in p and "number" in p for p in problems)
    # A bad overridden value is blamed on --set, not on the file line it replaced.
    problems = _problems(ASSETS / "small.yaml", ["simulation.dt=-1", "tasks.position.gainx=1"])
    assert problems == [
        "--set: simulation.dt: Input should be greater than 0",
        "--set: tasks.position.gainx: unknown field; did you mean 'gain'? "
        "valid fields: type, description, gain, max_speed, kind, minimum, maximum, buffer, target",
    ]
    with pytest.raises(InputError, match=r"dotted\.path=value"):
        load_mission(ASSETS / "small.yaml", ["simulation.duration"])
    with pytest.raises(InputError, match="out of range"):
        load_mission(ASSETS / "small.yaml", ["hierarchy.9=position"])


SMALL_TASKS = "hold, horizontal, orientation, position"


@pytest.mark.parametrize(
    ("overrides", "expected"),
    [
        (
            ["tasks.positon.gain=0.1"],
            [
                "--set: tasks.positon: unknown task id 'positon'; did you mean 'position'? "
                f"valid choices: {SMALL_TASKS} (a new task needs tasks.positon.type)"
            ],
        ),
        (  # nothing close: no guess; a whole mapping without a type is the same mistake
            ["tasks.zz={gain: 1}"],
            [f"--set: tasks.zz: unknown task id 'zz'; valid choices: {SMALL_TASKS} (a new task needs tasks.zz.type)"],
        ),
        (  # one line per unknown id, whatever else its overrides set; other problems still reported
            ["tasks.hld.gain=1", "tasks.hld.max_speed=2", "simulation.dt=-1"],
            [
                "--set: tasks.hld: unknown task id 'hld'; did you mean 'hold'? "
                f"valid choices: {SMALL_TASKS} (a new task needs tasks.hld.type)",
                "--set: simulation.dt: Input should be greater than 0",
            ],
        ),
        (["hierarchy.1=hodl"], None),  # a reference: checked below
    ],
)
def test_an_override_into_a_task_the_mission_lacks_names_the_id_as_unknown(overrides, expected):
    problems = _problems(ASSETS / "small.yaml", overrides)
    if expected is not None:
        assert problems == expected
    else:
        assert (
            problems[0]
            == f"--set: hierarchy[1]: unknown task 'hodl'; did you mean 'hold'? valid choices: {SMALL_TASKS}"
        )


def test_an_override_may_still_define_a_new_task_with_its_type():
    loaded = load_mission(ASSETS / "small.yaml", ["tasks.extra.target=0.5", "tasks.extra.type=altitude"])
    assert loaded.spec.tasks["extra"].type == "altitude" and loaded.spec.tasks["extra"].target == 0.5
    # A task defined in the file without a type is the file's mistake: its missing type is named.
    problems = _problems(ASSETS / "small.yaml", ["tasks.hold={}"])
    assert problems == ["--set: tasks.hold.type: Field required"]


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        (
            "simulation.dtt=0.1",
            "simulation.dtt: unknown field; did you mean 'dt'? valid fields: dt, duration, log_every, integrator",
        ),
        (
            "initial_state.poze=[0, 0, -35, 0, 0, 0]",
            "initial_state.poze: unknown field; did you mean 'pose'? valid fields: pose, joints",
        ),
        (
            "phases.0.untill=1",
            "phases[0].untill: unknown field; did you mean 'until'? valid fields: name, action, until",
        ),
        (
            "phases.0.until.all.0.error_below.tsk=position",
            "phases[0].until.all[0].error_below.tsk: unknown field; did you mean 'task'? valid fields: task, value",
        ),
        (
            "hierarchy.0={tasks: [horizontal], wieght: 1}",
            "hierarchy[0].wieght: unknown field; did you mean 'weight'? valid fields: tasks, lambda, threshold, weight",
        ),
        (
            "tasks.hold.xyz=1",
            "tasks.hold.xyz: unknown field; valid fields: type, description, kind",
        ),
    ],
)
def test_an_unknown_field_is_named_with_the_closest_valid_one(override, expected):
    assert _problems(ASSETS / "small.yaml", [override]) == [f"--set: {expected}"]


def test_an_unknown_field_or_id_in_a_file_is_named_with_the_closest_valid_one(tmp_path):
    text = (ASSETS / "small.yaml").read_text()
    mission = tmp_path / "typos.yaml"
    mission.write_text(
        text.replace("simulation: {dt: 0.01,", "simulation: {dtt: 0.01, dt: 0.01,")
        .replace("  - hold\n", "  - hodl\n")
        .replace("action: stop", "action: stp")
    )
    problems = _problems(mission)
    fields = "dt, duration, log_every, integrator"
    assert problems == [f"{mission}:5:14: simulation.dtt: unknown field; did you mean 'dt'? valid fields: {fields}"]
    mission.write_text(text.replace("  - hold\n", "  - hodl\n").replace("action: stop", "action: stp"))
    problems = _problems(mission)
    assert (
        f"{mission}:15:5: hierarchy[1]: unknown task 'hodl'; did you mean 'hold'? valid choices: {SMALL_TASKS}"
        in problems
    )
    assert any(
        p.endswith("phases[1].action: unknown action 'stp'; did you mean 'stop'? valid choices: go, stop")
        for p in problems
    )


def test_unknown_robot_and_site_list_choices(tmp_path):
    problems = _problems(ASSETS / "small.yaml", ["robot=nautilus", "environment=moon"])
    assert any("robot" in p and "dexrov, robust" in p for p in problems)
    assert any("environment" in p and "dexrov_site, robust_site" in p for p in problems)


def test_shipped_missions_are_valid():
    for path in sorted((REPO / "missions").rglob("*.yaml")):
        if "sweeps" in path.parts or "studies" in path.parts:  # their own schemas (test_schemas)
            continue
        text = path.read_text()
        header = text.splitlines()[0]
        assert header.startswith("# yaml-language-server: $schema="), path
        assert (path.parent / header.split("=", 1)[1]).resolve() == REPO / "schemas" / "mission.schema.json", path
        compile_mission(load_mission(path))


def test_the_readme_override_and_new_paths_are_blamed_on_set():
    problems = _problems(REPO / "missions" / "ex3.yaml", ["hierarchy.2=landing"])
    assert problems == [
        "--set: hierarchy[3]: task 'landing' is already at hierarchy[2] (with hierarchy.2=landing)",
        "--set: actions.land[1]: task 'alignment' is not in the hierarchy (with hierarchy.2=landing)",
    ]
    problems = _problems(ASSETS / "small.yaml", ["tasks.nope.gain=1"])
    assert problems and all(p.startswith("--set: tasks.nope") for p in problems)
    # Of several overrides, the one that brings the problem in is named.
    problems = _problems(
        ASSETS / "small.yaml", ["simulation.duration=5", "simulation.dt=1e-7", "tasks.hold.description=held"]
    )
    assert problems == [
        "--set: simulation.duration: 5 s at dt = 1e-07 s is 5e+07 steps; the limit is 10000000 (--max-steps)"
    ]
    problems = _problems(ASSETS / "small.yaml", ["tasks.hold.description=held", "simulation.dt=1e-7"])
    assert problems == [
        "--set: simulation.duration: 30 s at dt = 1e-07 s is 3e+08 steps; the limit is 10000000 (--max-steps)"
        " (with simulation.dt=1e-7)"
    ]
    # Compile-time problems in an overridden value too.
    problems = _problems(REPO / "missions" / "ex3.yaml", ["tasks.alignment.target=rok"])
    assert problems == [
        "--set: tasks.alignment.target: unknown point 'rok' in site robust_site; did you mean 'rock'? "
        "valid choices: rock, rock_goal"
    ]


@pytest.mark.parametrize(
    ("override", "expected"),
    [
        ("tasks.x.joints.1=--1", "--set: tasks.x"),
        ("tasks.position.target={a: 1, a: 2}", "--set: tasks.position.target.a: value '{a: 1, a: 2}': duplicate key"),
        (f"description={ALIAS_BOMB}", "the document holds more than 100000 values; aliases (*name) repeat"),
        ("name=" + "[" * 100 + "]" * 100, "nested more than 64 levels deep"),
        ("name=!!python/object/apply:os.system [true]", "unsupported YAML tag"),
        ('description="\\ud800"', "--set: description: value '\"\\\\ud800\"': '\\ud800' is not valid Unicode text"),
        ("simulation.dt=.nan", "--set: simulation.dt: expected a finite number, got nan"),
        ("simulation.duration=-.inf", "--set: simulation.duration: expected a finite number, got -inf"),
        ("name=../../elsewhere", "--set: name: a name cannot start with a dot"),
        ("name.x.²=1", "--set: name.x.²: name is not a mapping"),
        ("a." * 70 + "b=1", "a path has at most 64 parts"),
    ],
)
def test_hostile_overrides_are_located_against_set(override, expected):
    problems = _problems(ASSETS / "small.yaml", [override])
    assert any(expected in problem for problem in problems), problems


def test_every_override_problem_is_reported_at_once():
    problems = _problems(ASSETS / "small.yaml", ['description="\\ud800"', "name=a/b", "simulation.dt=-1"])
    assert [p.split(":")[1].strip() for p in problems] == ["description", "name", "simulation.dt"]


def test_overrides_leave_the_file_data_alone():
    from uvms_mission.formats.mission.loader import mission_from_data
    from uvms_mission.formats.yamlfile import read_yaml

    data, positions = read_yaml(ASSETS / "small.yaml")
    before = json.dumps(data)
    first = mission_from_data(data, positions, ASSETS / "small.yaml", ["tasks.position.target.0=1", "name=other"])
    assert first.spec.name == "other" and first.spec.tasks["position"].target[0] == 1
    assert json.dumps(data) == before
    assert mission_from_data(data, positions, ASSETS / "small.yaml").spec.name == "small"


def test_work_is_bounded_before_anything_runs():
    mission = ASSETS / "small.yaml"
    raised = load_mission(mission, ["simulation.dt=1e-6", "simulation.log_every=100"], max_steps=10**8)
    assert raised.spec.simulation.dt == 1e-6
    problems = _problems(mission, ["simulation.dt=1e-6"])
    assert problems == [
        "--set: simulation.duration: 30 s at dt = 1e-06 s is 3e+07 steps; the limit is 10000000 (--max-steps)"
        " (with simulation.dt=1e-6)"
    ]
    problems = _problems(mission, ["simulation.dt=1e-5", "simulation.log_every=1"])
    assert len(problems) == 1 and "makes 3000003 rows of results; the limit is 1000000" in problems[0]
    assert _problems(mission, ["simulation.dt=31"]) == [
        "--set: simulation.dt: the time step 31 s is longer than the duration 30 s"
    ]


@pytest.mark.parametrize("name", ["ex1", "ex1_2", "a-b.c", "_x", "A" * 100])
def test_plain_names_are_accepted(name):
    assert load_mission(ASSETS / "small.yaml", [f"name={name}"]).spec.name == name


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("a/b", "not '/'"),
        ("..", "cannot start with a dot"),
        (".hidden", "cannot start with a dot"),
        ("''", "cannot be empty"),
        ("A" * 101, "at most 100 characters"),
        ("a:b", "not ':'"),
        ("'a b'", "not ' '"),
        ("é", "not 'é'"),
    ],
)
def test_names_that_are_not_plain_are_refused(name, message):
    problems = _problems(ASSETS / "small.yaml", [f"name={name}"])
    assert len(problems) == 1 and problems[0].startswith("--set: name: ") and message in problems[0], problems


def test_a_task_that_cannot_be_built_is_a_problem_not_an_example(tmp_path, monkeypatch):
    from uvms_mission.tasks import task_class

    def no_fixture_here(cls, robot):
        raise AssertionError("example() is a test fixture; the compiler must not call it")

    for name in ("preferred_shape", "joint_limits", "tool_position"):
        monkeypatch.setattr(task_class(name), "example", classmethod(no_fixture_here))
    mission = tmp_path / "unbuildable.yaml"
    mission.write_text(
        "name: unbuildable\nrobot: robust\nenvironment: robust_site\nsimulation: {duration: 1}\n"
        "initial_state: {pose: [0, 0, -35, 0, 0, 0]}\ntasks:\n"
        "  shape: {type: preferred_shape, joints: [2, 9], shape: [0.1, 0.2]}\n"
        "  limits: {type: joint_limits, joint_min: [0, 0]}\n"
        "  tool: {type: tool_position, goal: no_such_frame}\n"
        "  twice: {type: preferred_shape, joints: [1, 2], shape: [0.1]}\n"
        "hierarchy: [shape, limits, tool, twice]\n"
    )
    assert _problems(mission) == [
        f"{mission}:7:34: tasks.shape.joints: joint 9 does not exist; the robot has joints 1..7",
        f"{mission}:8:32: tasks.limits.joint_min: has 2 entries, the robot has 7 joints",
        f"{mission}:9:31: tasks.tool.goal: unknown frame 'no_such_frame' in site robust_site; valid choices: rock_goal",
        f"{mission}:10:50: tasks.twice.shape: joints has 2 entries but shape has 1",
    ]


def test_a_mistyped_frame_robot_or_site_is_named_with_the_closest_valid_one(tmp_path):
    mission = tmp_path / "typos.yaml"
    mission.write_text(
        "name: typos\nrobot: robust\nenvironment: robust_site\nsimulation: {duration: 1}\n"
        "initial_state: {pose: [0, 0, -35, 0, 0, 0]}\n"
        "tasks: {tool: {type: tool_position, goal: rock_gaol}}\nhierarchy: [tool]\n"
    )
    assert _problems(mission) == [
        f"{mission}:6:37: tasks.tool.goal: unknown frame 'rock_gaol' in site robust_site; "
        "did you mean 'rock_goal'? valid choices: rock_goal"
    ]
    robot = _problems(mission, ["robot=robsut"])
    assert len(robot) == 1 and "unknown robot 'robsut'; did you mean 'robust'? valid choices:" in robot[0]
