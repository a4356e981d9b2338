"""Ctrl-C held while numba compiles, then acted on as the program's own handler would.

numba compiles through LLVM, which calls back into Python (its object cache). A ``SIGINT``
handler that raises while one of those callbacks runs has its exception printed as "ignored"
with a traceback, and lost: the program goes on as if Ctrl-C had not been pressed. So while this
process holds numba's compiler lock on its main thread, an interrupt is only recorded; when the
outermost compile releases the lock, the handler that was installed before is called with it
(or ``KeyboardInterrupt`` raised, for the default one). A compile can take tens of seconds, so the
first Ctrl-C says so, and a second one ends the process at once with exit code 130 (as a kill
would: the cache writes its entries whole, and result files are written under temporary names).
A process that ignores ``SIGINT`` (a sweep's worker) is left as it is. The hold follows numba's public event
API (``numba:compiler_lock``), so every compile is covered: a run's step loop, a kernel first
called while a mission compiles, a sweep point's.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

_Handler = Any  # a callable, signal.SIG_DFL or signal.SIG_IGN

EXIT_INTERRUPTED = 130  # what a shell reports for a process ended by SIGINT
_FIRST_PRESS = "interrupted: stopping once the compile in progress is done (Ctrl-C again to quit now)"


class InterruptHold:
    """Nested sections of the main thread during which ``SIGINT`` is recorded, not raised."""

    def __init__(self) -> None:
        self.depth = 0
        self.previous: _Handler = None
        self.received: list[tuple[int, FrameType | None]] = []
        self.listening = False  # to numba's compiler lock
        self.companions: list[Any] = []  # processes (``subprocess.Popen``) killed with this one on a second press

    @property
    def pending(self) -> bool:
        """Whether an interrupt was held and waits for the end of the section (stop what can be stopped)."""
        return bool(self.received)

    def _record(self, number: int, frame: FrameType | None) -> None:
        if self.received:
            print("interrupted", file=sys.stderr, flush=True)
            for process in self.companions:
                process.kill()
            os._exit(EXIT_INTERRUPTED)
        self.received.append((number, frame))
        print(_FIRST_PRESS, file=sys.stderr, flush=True)

    @contextmanager
    def companion(self, process: Any) -> Iterator[None]:
        """``process`` (a ``subprocess.Popen`` in a session of its own) dies with this one if Ctrl-C quits it."""
        self.companions.append(process)
        try:
            yield
        finally:
            self.companions.remove(process)

    def enter(self) -> None:
        """Start a held section (sections nest; only the outermost installs the hold)."""
        if threading.current_thread() is not threading.main_thread():
            return
        if self.depth == 0:
            previous = signal.getsignal(signal.SIGINT)
            # None: installed outside Python, so it cannot be restored; ignored: nothing to hold.
            if previous is None or previous == signal.SIG_IGN:
                return
            self.previous, self.received = previous, []
            signal.signal(signal.SIGINT, self._record)
        self.depth += 1

    def leave(self) -> None:
        """End a held section; at the outermost, restore the handler and give it what was held."""
        if threading.current_thread() is not threading.main_thread() or self.depth == 0:
            return
        self.depth -= 1
        if self.depth:
            return
        signal.signal(signal.SIGINT, self.previous)
        received, self.received = self.received, []
        if not received:
            return
        if callable(self.previous):
            self.previous(*received[0])
        elif self.previous == signal.SIG_DFL:
            raise KeyboardInterrupt

    @contextmanager
    def held(self) -> Iterator[None]:
        """A held section around a block (e.g. waiting for a process that compiles)."""
        self.enter()
        try:
            yield
        finally:
            self.leave()


HOLD = InterruptHold()


@contextmanager
def sigint_handled(handler: _Handler) -> Iterator[bool]:
    """``handler`` takes ``SIGINT`` during the block; yields whether it was installed.

    Only the main thread may set a handler, and one installed outside Python (``None``) could not
    be restored: there the block runs with the handler as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield False
        return
    previous = signal.getsignal(signal.SIGINT)
    if previous is None:
        yield False
        return
    signal.signal(signal.SIGINT, handler)
    try:
        yield True
    finally:
        signal.signal(signal.SIGINT, previous)


def hold_while_compiling() -> None:
    """Hold Ctrl-C whenever numba's compiler lock is held (once per process; needs numba)."""
    from numba.core import event

    if HOLD.listening:
        return

    class _CompilerLockListener(event.Listener):  # type: ignore[misc]
        def on_start(self, event_: event.Event) -> None:
            HOLD.enter()

        def on_end(self, event_: event.Event) -> None:
            HOLD.leave()

    event.register("numba:compiler_lock", _CompilerLockListener())
    HOLD.listening = True
