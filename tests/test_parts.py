"""Which units compile where: a worker process only when it pays for its own start."""

import json
import signal
import subprocess
import sys
import types
from pathlib import Path

import pytest

from uvms_mission.base import jit
from uvms_mission.simulation import parts


class Unit:
    """A stand-in for a kernel that is neither compiled nor cached; records where it compiled."""

    def __init__(self, name: str, size: int, compiled_here: list[str]) -> None:
        self.__module__ = "fake_units"
        self.name = name
        self.is_compiled = False
        code = types.SimpleNamespace(co_code=b"x" * size, co_names=(), co_consts=())
        self.py_func = types.SimpleNamespace(__code__=code)
        self._compiled_here = compiled_here

    def dispatcher(self):
        if not self.is_compiled:
            self._compiled_here.append(self.name)
            self.is_compiled = True
        return self


@pytest.fixture
def units(monkeypatch):
    compiled_here: list[str] = []
    module = types.ModuleType("fake_units")
    monkeypatch.setitem(sys.modules, "fake_units", module)

    def make(count):
        made = [Unit(f"unit{i}", 100 - i, compiled_here) for i in range(count)]
        for unit in made:
            setattr(module, unit.name, unit)
        return made

    sent: list[list[tuple[str, str]]] = []
    pace = {"started": 100}

    def start_worker(names, claims):
        sent.append(names)
        # A worker that has started (claimed) its first `started` units by the time this process
        # looks: they land in the cache, and loading them compiles nothing here.
        for owner in names[: pace["started"]]:
            assert parts._claim(Path(claims), owner)
            getattr(module, owner[1]).is_compiled = True
        return types.SimpleNamespace(wait=lambda timeout=None: 0, poll=lambda: 0)

    monkeypatch.setattr(parts, "_start_worker", start_worker)
    monkeypatch.setattr(jit, "is_cached", lambda marked, signature=None: False)
    monkeypatch.setattr(jit, "cache_dir", lambda: "/a/cache")
    return make, compiled_here, sent, pace


@pytest.mark.parametrize("count", [1, 2])
def test_one_or_two_units_compile_here_without_a_worker(units, count):
    make, compiled_here, sent, _ = units
    parts.compile_units(make(count), workers=2, started=lambda: None)
    assert sent == [] and sorted(compiled_here) == [f"unit{i}" for i in range(count)]


def test_more_units_share_the_work_with_a_worker(units):
    make, compiled_here, sent, pace = units
    pace["started"] = 2  # the worker has claimed the two heaviest by the time this process looks
    parts.compile_units(make(5), workers=2, started=lambda: None)
    # Both take every unit heaviest first, each the other has not claimed.
    assert sent == [[("fake_units", f"unit{i}") for i in range(5)]]
    assert compiled_here == ["unit2", "unit3", "unit4"]


def test_the_worker_takes_every_unit_while_this_process_compiles_the_step(units):
    make, compiled_here, sent, _ = units
    stepped = []
    parts.compile_units(make(1), workers=2, started=lambda: None, compile_here=lambda: stepped.append(True))
    assert sent == [[("fake_units", "unit0")]] and compiled_here == [] and stepped == [True]


def test_this_process_takes_the_units_the_worker_has_not_started_heaviest_first(units):
    make, compiled_here, sent, pace = units
    pace["started"] = 1  # the step loop done, the worker is still at its first (heaviest) unit
    parts.compile_units(make(4), workers=2, started=lambda: None, compile_here=lambda: None)
    assert [name for _, name in sent[0]] == ["unit0", "unit1", "unit2", "unit3"]
    # In the worker's order: the process that finishes last is then on a light unit.
    assert compiled_here == ["unit1", "unit2", "unit3"]


def test_a_unit_is_claimed_once(tmp_path):
    assert parts._claim(tmp_path, ("a.module", "unit")) and not parts._claim(tmp_path, ("a.module", "unit"))
    assert parts._claim(tmp_path, ("a.module", "other"))


def test_one_core_compiles_everything_here(units):
    make, compiled_here, sent, _ = units
    parts.compile_units(make(5), workers=1, started=lambda: None)
    assert sent == [] and len(compiled_here) == 5


def test_ctrl_c_while_the_worker_compiles_stops_it_and_compiles_nothing_more(units, monkeypatch):
    from uvms_mission.base.interrupts import HOLD

    make, compiled_here, sent, _ = units
    workers = []

    def start_worker(names, claims):  # a worker that would take a minute
        sent.append(names)
        workers.append(subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"], start_new_session=True))
        return workers[-1]

    monkeypatch.setattr(parts, "_start_worker", start_worker)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt), HOLD.held():  # as a run holds it while the units compile
            parts.compile_units(make(4), workers=2, started=lambda: None, compile_here=lambda: signal.raise_signal(2))
    finally:
        signal.signal(signal.SIGINT, previous)
    # The worker was stopped at once, not waited for; nothing more compiled here, serially.
    assert workers[0].returncode == -signal.SIGTERM and compiled_here == []


def test_a_worker_that_fails_is_said_in_one_note_and_its_units_compile_here(units, monkeypatch, capsys):
    make, compiled_here, sent, _ = units

    def start_worker(names, claims):  # dies before it compiles anything, as a broken install would
        sent.append(names)
        with open(Path(claims) / parts.WORKER_LOG, "wb") as log:
            worker = subprocess.Popen(
                [sys.executable, "-c", "import sys; sys.exit('ImportError: a module the worker needs')"],
                stderr=log,
                start_new_session=True,
            )
        worker.wait()
        return worker

    monkeypatch.setattr(parts, "_start_worker", start_worker)
    parts.compile_units(make(4), workers=2, started=lambda: None, compile_here=lambda: None)
    assert sorted(compiled_here) == ["unit0", "unit1", "unit2", "unit3"]
    assert capsys.readouterr().err.splitlines() == [
        "note: the compile worker stopped with exit code 1 (ImportError: a module the worker needs); "
        "this process compiled its units"
    ]


def test_a_worker_that_succeeds_says_nothing(units, capsys):
    make = units[0]
    parts.compile_units(make(4), workers=2, started=lambda: None, compile_here=lambda: None)
    assert capsys.readouterr().err == ""


def test_the_worker_writes_its_errors_where_the_note_reads_them(tmp_path):
    worker = parts._start_worker([("no_module_of_this_name", "unit")], str(tmp_path))
    assert worker is not None and worker.wait(timeout=300) != 0
    note = parts._worker_failure(worker.returncode, tmp_path)
    assert note.startswith("note: the compile worker stopped with exit code 1 (")
    assert "No module named 'no_module_of_this_name'" in note


@pytest.mark.parametrize(
    ("mission", "plant", "disturbance"),
    [
        ("ex3", "_no_plant", "_no_disturbance"),
        ("ex6", "_no_plant", "disturbance_into"),
        ("variants/ex6_dynamic", "advance_in_run", "disturbance_into"),
    ],
)
def test_a_run_compiles_the_plant_and_the_disturbance_only_when_it_has_them(mission, plant, disturbance):
    from uvms_mission.api import compile, load

    units = parts.units_for(compile(load(Path(__file__).parent.parent / "missions" / f"{mission}.yaml")))
    assert units["plant"].__name__ == plant and units["disturbance"].__name__ == disturbance
    assert units["plant_step"].__name__ == ("advance" if plant == "advance_in_run" else "_no_plant_step")
    assert units["log_row"].__name__ == "log_row" and units["frames"].__name__ == "frames_part"  # every run


def test_a_fresh_process_finds_every_unit_of_every_mission_with_its_signature():
    # The worker imports each unit by name: a task's measurement only gets its signature when its
    # type is registered, and without one the worker would compile nothing, silently.
    from uvms_mission.api import compile, load

    from .trajectories import shipped_missions

    owners = set()
    for path in shipped_missions().values():
        for marked in parts.unit_list(parts.units_for(compile(load(path)))):
            owner = parts._owner(marked)
            assert owner is not None, marked
            owners.add(owner)
    code = (
        "import json, sys; from uvms_mission.simulation.parts import worker_kernels; "
        "print(json.dumps([k.signature is not None for k in worker_kernels(json.loads(sys.argv[1]))]))"
    )
    names = sorted(owners)
    found = subprocess.run([sys.executable, "-c", code, json.dumps(names)], capture_output=True, text=True, check=True)
    assert dict(zip(names, json.loads(found.stdout), strict=True)) == dict.fromkeys(names, True)
