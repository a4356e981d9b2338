"""Ctrl-C while numba compiles reaches the program's handler once, after the compile."""

import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from uvms_mission.base import jit
from uvms_mission.base.interrupts import HOLD


@pytest.fixture
def handler():
    calls = []

    def on_interrupt(number, frame):
        calls.append(number)
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, on_interrupt)
    yield calls
    signal.signal(signal.SIGINT, previous)


def press_ctrl_c_when_compiling(times: int):
    """A numba event listener that sends SIGINT to this process as a compile starts."""
    from numba.core import event

    class Press(event.Listener):
        def on_start(self, event_):
            for _ in range(times):
                signal.raise_signal(signal.SIGINT)

        def on_end(self, event_):
            pass

    return event.install_listener("numba:compile", Press())


def fresh_function():
    import numba

    # Defined here so that no cache holds it: calling it compiles.
    @numba.njit
    def add_one(x):
        return x + 1

    return add_one


def test_an_interrupt_during_a_compile_is_handled_after_it(handler, capsys):
    jit.activate()
    add_one = fresh_function()
    with press_ctrl_c_when_compiling(1), pytest.raises(KeyboardInterrupt):
        add_one(1)
    # The compile finished before the handler ran (without the hold it is interrupted half-way).
    assert handler == [signal.SIGINT] and len(add_one.overloads) == 1
    assert signal.getsignal(signal.SIGINT) is not HOLD._record and HOLD.depth == 0
    assert capsys.readouterr().err.splitlines() == [
        "interrupted: stopping once the compile in progress is done (Ctrl-C again to quit now)"
    ]
    assert add_one(1) == 2


SECOND_PRESS = f"""
import signal, sys
sys.path.insert(0, {str(Path(__file__).parent)!r})
from test_interrupts import fresh_function, press_ctrl_c_when_compiling
from uvms_mission.base import jit
jit.activate()
signal.signal(signal.SIGINT, signal.SIG_IGN if sys.argv[1] == "ignored" else signal.default_int_handler)
add_one = fresh_function()
with press_ctrl_c_when_compiling(2):
    print(add_one(1))
"""


def test_a_second_interrupt_during_a_compile_quits_at_once():
    done = subprocess.run([sys.executable, "-c", SECOND_PRESS, "handled"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 130 and done.stdout == "", done.stderr
    assert done.stderr.splitlines()[-2:] == [
        "interrupted: stopping once the compile in progress is done (Ctrl-C again to quit now)",
        "interrupted",
    ]


def test_a_process_that_ignores_interrupts_is_left_alone():
    done = subprocess.run([sys.executable, "-c", SECOND_PRESS, "ignored"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout == "2\n" and "interrupted" not in done.stderr, done.stderr


def test_a_compile_without_an_interrupt_leaves_the_handler_alone(handler):
    jit.activate()
    before = signal.getsignal(signal.SIGINT)
    assert fresh_function()(2) == 3
    assert handler == [] and signal.getsignal(signal.SIGINT) is before


def test_a_compile_on_another_thread_holds_nothing(handler):
    jit.activate()
    seen = []

    def compile_there():
        seen.append(fresh_function()(3))
        seen.append(signal.getsignal(signal.SIGINT))

    worker = threading.Thread(target=compile_there)
    worker.start()
    worker.join()
    assert seen[0] == 4 and seen[1] is not HOLD._record and HOLD.depth == 0


def test_a_held_block_gives_the_default_handler_a_keyboard_interrupt():
    previous = signal.signal(signal.SIGINT, signal.SIG_DFL)
    try:
        with pytest.raises(KeyboardInterrupt), HOLD.held():
            signal.raise_signal(signal.SIGINT)  # would end the process without the hold
            reached = True
        assert reached and signal.getsignal(signal.SIGINT) == signal.SIG_DFL
    finally:
        signal.signal(signal.SIGINT, previous)
