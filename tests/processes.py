"""Helpers for tests about real processes: the ``uvms`` command, process groups, waiting, privileges."""

from __future__ import annotations

import ctypes
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

PR_CAPBSET_DROP = 24


def uvms(*args: str) -> list[str]:
    """The ``uvms`` command of this environment with its arguments."""
    return [str(Path(sys.executable).with_name("uvms")), *args]


def group_members(pgid: int) -> list[int]:
    """The live (not zombie) processes of a process group (Linux ``/proc``)."""
    members = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[0] != "Z" and int(fields[2]) == pgid:
            members.append(int(stat.parent.name))
    return members


def wait_until(condition: Callable[[], bool], timeout: float, interval: float = 0.05) -> bool:
    """Poll ``condition`` until it holds or ``timeout`` [s] has passed; whether it held."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(interval)
    return condition()


def needs_proc() -> None:
    if not Path("/proc/self/stat").is_file():
        pytest.skip("needs Linux /proc to see process groups")


def unprivileged() -> Callable[[], None] | None:
    """A ``preexec_fn`` that makes a root child obey file permissions (drops every capability).

    Returns None when the tests do not run as root (permissions already apply).
    """
    if os.geteuid() != 0:
        return None

    def drop() -> None:
        libc = ctypes.CDLL(None, use_errno=True)
        for capability in range(64):
            if libc.prctl(PR_CAPBSET_DROP, capability, 0, 0, 0) != 0:
                break

    return drop


# Jobs for worker-pool tests (module level: spawned workers import them by name).


def sleep_then_pid(seconds: float) -> int:
    time.sleep(seconds)
    return os.getpid()


def sleep_then_exit(job: tuple[float, int | None]) -> int:
    """Sleep, then end the worker with the exit code, or return its pid when the code is None."""
    seconds, code = job
    time.sleep(seconds)
    if code is not None:
        os._exit(code)
    return os.getpid()


def exit_with(code: int) -> None:
    os._exit(code)


def kill_myself(_: object) -> None:
    os.kill(os.getpid(), 9)


def stage_then_sleep(folder: str) -> None:
    """A job that begins writing a run folder (its staging folder exists) and is still at it."""
    from uvms_mission.runs.folders import stage_run

    with stage_run(Path(folder)) as staged:
        (staged.staging / "results.csv").write_text("t\n0\n")
        time.sleep(60)
