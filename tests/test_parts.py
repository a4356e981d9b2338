"""Which units compile where: a worker process only when it pays for its own start."""

import signal
import subprocess
import sys
import types

import pytest

from uvms_mission.base import jit
from uvms_mission.simulation import parts


class Unit:
    """A stand-in for a kernel that is neither compiled nor cached; records where it compiled."""

    def __init__(self, name: str, size: int, compiled_here: list[str]) -> None:
        self.__module__ = "fake_units"
        self.name = name
        self.is_compiled = False
        self.py_func = types.SimpleNamespace(__code__=types.SimpleNamespace(co_code=b"x" * size))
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

    def start_worker(names):
        sent.append(names)
        for _, name in names:  # the worker's units land in the cache: loading them compiles nothing here
            getattr(module, name).is_compiled = True
        return types.SimpleNamespace(wait=lambda timeout=None: 0, poll=lambda: 0)

    monkeypatch.setattr(parts, "_start_worker", start_worker)
    monkeypatch.setattr(jit, "is_cached", lambda marked, signature=None: False)
    monkeypatch.setattr(jit, "cache_dir", lambda: "/a/cache")
    return make, compiled_here, sent


@pytest.mark.parametrize("count", [1, 2])
def test_one_or_two_units_compile_here_without_a_worker(units, count):
    make, compiled_here, sent = units
    parts.compile_units(make(count), workers=2, started=lambda: None)
    assert sent == [] and sorted(compiled_here) == [f"unit{i}" for i in range(count)]


def test_more_units_share_the_work_with_a_worker(units):
    make, compiled_here, sent = units
    parts.compile_units(make(5), workers=2, started=lambda: None)
    # Heaviest first, every other one to the worker.
    assert sent == [[("fake_units", "unit1"), ("fake_units", "unit3")]]
    assert compiled_here == ["unit0", "unit2", "unit4"]


def test_the_worker_takes_every_unit_while_this_process_compiles_the_step(units):
    make, compiled_here, sent = units
    stepped = []
    parts.compile_units(make(1), workers=2, started=lambda: None, compile_here=lambda: stepped.append(True))
    assert sent == [[("fake_units", "unit0")]] and compiled_here == [] and stepped == [True]


def test_one_core_compiles_everything_here(units):
    make, compiled_here, sent = units
    parts.compile_units(make(5), workers=1, started=lambda: None)
    assert sent == [] and len(compiled_here) == 5


def test_ctrl_c_while_the_worker_compiles_stops_it_and_compiles_nothing_more(units, monkeypatch):
    from uvms_mission.base.interrupts import HOLD

    make, compiled_here, sent = units
    workers = []

    def start_worker(names):  # a worker that would take a minute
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
