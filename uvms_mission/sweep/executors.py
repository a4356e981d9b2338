"""Where the runs of a sweep execute: in this process, a local process pool, or a Dask cluster.

Every executor takes ``(key, payload)`` jobs and a module-level function, runs ``function(payload)``
where it runs things, and yields ``(key, value, error)`` as jobs finish, in any order
(:meth:`Executor.run`); :meth:`Executor.map` does that for compiled plans. Jobs are taken from
their iterable only when a worker is free (a pool) or a bounded batch has room (Dask), so a
caller can generate them lazily and this process never holds all of them. The simulation is
deterministic, so the numbers do not depend on the executor or the number of workers.

A per-point time limit (``point_timeout`` [s]) makes a run that takes longer a failed point
("timed out after N s") and the sweep goes on. Every executor checks it between simulation steps;
the local pool also kills a worker that does not answer shortly after the limit (stuck inside
one step) and starts another. Local pool workers are spawned in this process's group, ignore
Ctrl-C (this process stops them) and exit by themselves, quietly, when this process dies, even by
kill -9 (a worker whose answer has nowhere to go exits without a traceback).
"""

from __future__ import annotations

import abc
import itertools
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from multiprocessing.connection import Connection, wait
from multiprocessing.process import BaseProcess
from types import FrameType, TracebackType
from typing import Any

from uvms_mission.base.interrupts import sigint_handled
from uvms_mission.errors import SimulationError, UvmsMissionError
from uvms_mission.simulation.plan import Plan
from uvms_mission.simulation.run_result import RunResult
from uvms_mission.simulation.simulate import simulate

DASK_MISSING = "Dask is not installed; install the extra: pip install 'uvms-mission[dask]'"
PARENT_POLL_S = 0.25  # how often a worker checks that the process that started it is alive [s]
KILL_GRACE_S = 5.0  # after the time limit, before a worker that does not answer is killed [s]
MAIN_GUARD_HINT = (
    'put the code that starts the sweep under `if __name__ == "__main__":` '
    "(worker processes import the main script again and must not start a sweep themselves)"
)


@dataclass(frozen=True)
class Outcome:
    """What one run gives back: its result, or the one-line reason it failed."""

    result: RunResult | None
    error: str | None = None


class _TimeLimitError(Exception):
    pass


def timed_out_message(seconds: float) -> str:
    """The reason recorded for a point that exceeded its time limit."""
    return f"timed out after {seconds:g} s"


def simulate_plan(plan: Plan, timeout: float | None = None) -> Outcome:
    """Run one plan, turning a numeric failure or an exceeded time limit into an :class:`Outcome`.

    Args:
        plan: the compiled point.
        timeout: time limit [s] (wall clock), checked between simulation steps; None for none.
    """
    deadline = None if timeout is None else time.monotonic() + timeout

    def check_deadline(t: float, phase: str) -> None:
        if deadline is not None and time.monotonic() > deadline:
            raise _TimeLimitError

    try:
        return Outcome(simulate(plan, progress=check_deadline if deadline is not None else None))
    except _TimeLimitError:
        return Outcome(None, timed_out_message(timeout or 0.0))
    except (SimulationError, FloatingPointError, ValueError, ArithmeticError) as error:
        return Outcome(None, _one_line(error))


def _one_line(error: BaseException) -> str:
    return f"{type(error).__name__}: {error}".replace("\n", " ")


def _simulate_job(job: tuple[Plan, float | None]) -> Outcome:
    return simulate_plan(*job)


def _call(job: tuple[Callable[[Any], Any], Any]) -> Any:
    function, payload = job
    return function(payload)


Result = tuple[Any, Any, str | None]
"""What :meth:`Executor.run` yields: ``(key, value, error)``; ``error`` is None when the job returned ``value``."""


def _refuse_worker_bootstrap() -> None:
    """Stop a worker process that is starting a sweep while it imports the user's script again."""
    if getattr(multiprocessing.current_process(), "_inheriting", False):
        raise SystemExit(f"uvms_mission: a worker process was asked to start a sweep; {MAIN_GUARD_HINT}")


class Executor(abc.ABC):
    """Runs jobs and yields their outcomes as they finish.

    Attributes:
        workers: how many jobs run at once.
        description: where they run, for the report.
        point_timeout: time limit of one simulation [s]; None for none.
        shares_files: whether the workers see this machine's files (they can write the run folders).
    """

    workers: int
    description: str
    point_timeout: float | None = None
    shares_files: bool = True

    @abc.abstractmethod
    def run(self, function: Callable[[Any], Any], jobs: Iterable[tuple[Any, Any]]) -> Iterator[Result]:
        """Run ``function(payload)`` for every ``(key, payload)`` job; yield ``(key, value, error)`` as they finish.

        ``function`` is a module-level function (workers import it by name). ``error`` is why a
        job gave no value: the exception it raised, its worker's death or the time limit.
        Closing the iterator early stops the jobs still running.
        """

    def map(self, jobs: Iterable[tuple[int, Plan]]) -> Iterator[tuple[int, Outcome]]:
        """Simulate every ``(key, plan)`` job; yield ``(key, outcome)`` in completion order."""
        timeout = self.point_timeout
        for key, value, error in self.run(_simulate_job, ((key, (plan, timeout)) for key, plan in jobs)):
            yield key, value if error is None else Outcome(None, error)

    def close(self) -> None:  # noqa: B027 - executors without resources need nothing
        """Release workers and connections."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None) -> None:
        self.close()


class InProcessExecutor(Executor):
    """One run after the other in this process (``--workers 1``): no start-up cost.

    The time limit is checked between simulation steps (a run stuck inside one step is not stopped).
    """

    def __init__(self, point_timeout: float | None = None) -> None:
        self.workers = 1
        self.point_timeout = point_timeout
        self.description = "this process"

    def run(self, function: Callable[[Any], Any], jobs: Iterable[tuple[Any, Any]]) -> Iterator[Result]:
        """See :class:`Executor`."""
        for key, payload in jobs:
            try:
                value = function(payload)
            except Exception as error:  # a job's failure is the job's, as on a worker
                yield key, None, _one_line(error)
                continue
            yield key, value, None


_READY = "ready"
_END: Any = object()  # the end of a source of jobs


def _exit_with_parent(parent_pid: int) -> None:
    # A worker whose parent died (even by kill -9) is reparented: then nobody waits for its result.
    while True:
        time.sleep(PARENT_POLL_S)
        if os.getppid() != parent_pid:
            os._exit(1)


def _answered(connection: Connection, message: Any) -> bool:
    """Send to the pool; False when its end is gone (the parent died or closed it): nobody is listening."""
    try:
        connection.send(message)
    except OSError:  # BrokenPipeError, ConnectionResetError
        return False
    return True


def _serve(connection: Connection, parent_pid: int, function: Callable[[Any], Any]) -> None:
    """A worker's life: tell the pool it is ready, then run jobs until told to stop or orphaned.

    A worker whose pool has gone (its parent killed, its pipe closed) exits quietly: there is no
    one to tell, and a traceback on the terminal the sweep was started from would only be noise.
    A busy worker the pool stops (``SIGTERM``: the pool closing on Ctrl-C or an error) unwinds, so
    that the run folder it was writing is removed, not left half-written beside the finished ones.
    """
    signal.signal(signal.SIGTERM, _unwind)
    threading.Thread(target=_exit_with_parent, args=(parent_pid,), daemon=True).start()
    if not _answered(connection, _READY):
        return
    while True:
        try:
            job = connection.recv()
        except (EOFError, OSError):
            return
        if job is None:
            return
        key, payload = job
        answer: Result
        try:
            answer = (key, function(payload), None)
        except Exception as error:  # a point's failure is the point's, never the sweep's
            answer = (key, None, _one_line(error))
        if not _answered(connection, answer):
            return


def _unwind(number: int, frame: FrameType | None) -> None:
    raise SystemExit(128 + number)  # what a shell reports for a process ended by the signal


@contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Ctrl-C ignored while a worker is spawned: it starts (and stays) deaf to it; the pool stops it."""
    with sigint_handled(signal.SIG_IGN):
        yield


def _exit_text(code: int | None) -> str:
    if code is not None and code < 0:
        with suppress(ValueError):
            return f"killed by {signal.Signals(-code).name}"
    return f"exit code {code}"


@dataclass
class _Worker:
    process: BaseProcess
    connection: Connection
    ready: bool = False
    busy: bool = False
    key: Any = None
    deadline: float = 0.0  # time.monotonic() after which the worker is killed


class WorkerPool:
    """Spawned worker processes running ``function(payload)``, each replaceable on its own.

    Unlike :class:`concurrent.futures.ProcessPoolExecutor`, a worker that exceeds the time limit
    or dies is replaced without breaking the other jobs, and every worker exits with this process.

    Args:
        workers: number of worker processes (started at the first :meth:`map`).
        function: module-level function of one argument, run in the workers.
        timeout: time limit per job [s]; a job without an answer by then (plus ``grace``) is
            reported as timed out and its worker killed. None for none.
        grace: extra time given to a job that enforces the limit itself [s].
    """

    def __init__(
        self, workers: int, function: Callable[[Any], Any], timeout: float | None = None, grace: float = 0.0
    ) -> None:
        self.size = workers
        self.timeout = timeout
        self.grace = grace
        self._function = function
        self._context = multiprocessing.get_context("spawn")
        self._workers: list[_Worker] = []

    def _start(self) -> None:
        parent_end, child_end = self._context.Pipe()
        process = self._context.Process(
            target=_serve, args=(child_end, os.getpid(), self._function), daemon=True, name="uvms-worker"
        )
        with _sigint_ignored():
            process.start()
        child_end.close()
        self._workers.append(_Worker(process, parent_end))

    def _drop(self, worker: _Worker, kill: bool = False) -> None:
        if kill and worker.process.is_alive():
            worker.process.kill()
        worker.process.join(timeout=5)
        worker.connection.close()
        self._workers.remove(worker)

    def map(self, jobs: Iterable[tuple[Any, Any]]) -> Iterator[tuple[Any, Any, str | None]]:
        """Run every ``(key, payload)`` job; yield ``(key, value, error)`` as they finish.

        ``error`` is None for a job that returned, else why it failed: the time limit, the
        worker's death, or the exception ``function`` raised.

        Raises:
            UvmsMissionError: a worker process exited while starting (its error is printed).
        """
        try:
            yield from self._serve_jobs(iter(jobs))
        finally:
            # Stopped early (the caller closed the iterator): busy workers would answer the next map.
            for worker in [worker for worker in self._workers if worker.busy or not worker.ready]:
                self._drop(worker, kill=True)

    def _serve_jobs(self, source: Iterator[tuple[Any, Any]]) -> Iterator[tuple[Any, Any, str | None]]:
        # A job is taken from the source only when a worker is free to run it: a caller that stops
        # its source (an early-stopped sweep) has nothing handed out after that. The first job is
        # taken before the workers start, to start none for an empty source.
        first = next(source, _END)
        if first is _END:
            return
        taken: list[Any] = [first]
        exhausted = False
        while True:
            while not exhausted and len(self._workers) < self.size:  # at the start, and to replace one
                self._start()
            for worker in self._workers:
                if worker.ready and not worker.busy:
                    job = taken.pop() if taken else next(source, _END)
                    if job is _END:
                        exhausted = True
                        break
                    worker.key, payload = job
                    worker.connection.send((worker.key, payload))
                    worker.busy = True
                    worker.deadline = time.monotonic() + (self.timeout or 0.0) + self.grace
            if exhausted and not any(worker.busy for worker in self._workers):
                return
            deadlines = [worker.deadline for worker in self._workers if worker.busy and self.timeout is not None]
            wait_s = max(0.0, min(deadlines) - time.monotonic()) if deadlines else None
            waited = [worker.connection for worker in self._workers]
            events = set(wait(waited + [worker.process.sentinel for worker in self._workers], wait_s))
            for worker in list(self._workers):
                message = None
                if worker.connection in events:
                    try:
                        message = worker.connection.recv()
                    except (EOFError, OSError):
                        worker.process.join(timeout=1)
                if message == _READY:
                    worker.ready = True
                elif message is not None:
                    worker.busy = False
                    key, value, error = message
                    yield key, value, error
                elif not worker.process.is_alive():
                    self._drop(worker)
                    if not worker.ready:
                        raise UvmsMissionError(
                            f"a worker process exited while starting ({_exit_text(worker.process.exitcode)}; "
                            f"its error is printed above); if the sweep is started from a script, {MAIN_GUARD_HINT}"
                        )
                    if worker.busy:
                        yield worker.key, None, f"the worker process died ({_exit_text(worker.process.exitcode)})"
                elif worker.busy and self.timeout is not None and time.monotonic() > worker.deadline:
                    self._drop(worker, kill=True)
                    yield worker.key, None, timed_out_message(self.timeout)

    def close(self) -> None:
        """Stop every worker: idle ones are told to exit, busy or starting ones are terminated."""
        for worker in self._workers:
            if worker.ready and not worker.busy:
                with suppress(OSError):
                    worker.connection.send(None)
            else:
                worker.process.terminate()
        for worker in list(self._workers):
            worker.process.join(timeout=2)
            self._drop(worker, kill=True)


class LocalPoolExecutor(Executor):
    """A pool of worker processes on this machine (spawned: no state inherited from the caller)."""

    def __init__(self, workers: int, point_timeout: float | None = None) -> None:
        _refuse_worker_bootstrap()
        self.workers = workers
        self.point_timeout = point_timeout
        self.description = f"local process pool, {workers} workers"
        self._pool = WorkerPool(workers, _call, timeout=point_timeout, grace=KILL_GRACE_S)

    def run(self, function: Callable[[Any], Any], jobs: Iterable[tuple[Any, Any]]) -> Iterator[Result]:
        """See :class:`Executor`."""
        return self._pool.map((key, (function, payload)) for key, payload in jobs)

    def close(self) -> None:
        """See :class:`Executor`."""
        self._pool.close()


class DaskExecutor(Executor):
    """A ``dask.distributed`` cluster: a running scheduler's address, or ``local`` for a LocalCluster.

    Workers of a remote cluster need ``uvms-mission`` installed; they receive what a job needs
    (the mission's data, not its file) and return results, so they need no access to the mission
    files or the output directory (``shares_files`` is false: this process writes the run folders);
    the workers of a LocalCluster write them themselves. The time limit is checked between
    simulation steps, on the worker. At most ``in_flight`` jobs (default: twice the workers) are
    submitted at a time; more are submitted as results come back.
    """

    def __init__(
        self, address: str, workers: int, point_timeout: float | None = None, in_flight: int | None = None
    ) -> None:
        _refuse_worker_bootstrap()
        self.point_timeout = point_timeout
        self.shares_files = address == "local"
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:
            raise UvmsMissionError(DASK_MISSING) from None
        self._cluster: Any = None
        if address == "local":
            self._cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
            self._client = Client(self._cluster)
            self.description = f"Dask LocalCluster, {workers} workers"
        else:
            try:
                self._client = Client(address, timeout=30)
            except (OSError, TimeoutError) as error:
                raise UvmsMissionError(f"cannot reach the Dask scheduler at {address}: {error}") from None
            self.description = f"Dask scheduler {address}"
        self.workers = max(1, len(self._client.scheduler_info().get("workers", {})))
        self.in_flight = in_flight or 2 * self.workers

    def run(self, function: Callable[[Any], Any], jobs: Iterable[tuple[Any, Any]]) -> Iterator[Result]:
        """See :class:`Executor`."""
        from dask.distributed import as_completed

        source = iter(jobs)
        keys: dict[Any, Any] = {}

        def submit(count: int) -> list[Any]:
            futures = []
            for key, payload in itertools.islice(source, count):
                future = self._client.submit(function, payload, pure=False)
                keys[future.key] = key
                futures.append(future)
            return futures

        running = as_completed(submit(self.in_flight))
        try:
            for future in running:
                key = keys.pop(future.key)
                try:
                    value, error = future.result(), None
                except Exception as failure:  # the job's failure, as on a local worker
                    value, error = None, _one_line(failure)
                future.release()
                for more in submit(1):
                    running.add(more)
                yield key, value, error
        finally:
            for future in running.futures:
                future.cancel()

    def close(self) -> None:
        """See :class:`Executor`."""
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(workers: int | None = None, dask: str | None = None, point_timeout: float | None = None) -> Executor:
    """The executor for the CLI options: Dask when ``dask`` is given, else a local pool.

    Args:
        workers: worker processes (default: one per core); 1 runs in this process.
        dask: a scheduler address, or ``local`` for a LocalCluster.
        point_timeout: time limit of one point [s]; None for none.

    Raises:
        UvmsMissionError: Dask requested but not installed, or its scheduler unreachable.
    """
    count = workers if workers is not None else max(1, multiprocessing.cpu_count())
    if dask is not None:
        return DaskExecutor(dask, count, point_timeout)
    return InProcessExecutor(point_timeout) if count == 1 else LocalPoolExecutor(count, point_timeout)
