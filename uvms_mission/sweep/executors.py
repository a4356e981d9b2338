"""Where the runs of a sweep execute: in this process, a local process pool, or a Dask cluster.

Every executor takes ``(key, plan)`` jobs and yields ``(key, outcome)`` as runs finish, in any
order; the simulation is deterministic, so the numbers do not depend on the executor or the
number of workers. Plans are compiled (and validated) by the caller; only the simulation travels.
"""

from __future__ import annotations

import abc
import multiprocessing
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from types import TracebackType
from typing import Any

from uvms_mission.errors import SimulationError, UvmsMissionError
from uvms_mission.plan import Plan
from uvms_mission.run_result import RunResult
from uvms_mission.simulate import simulate

DASK_MISSING = "Dask is not installed; install the extra: pip install 'uvms-mission[dask]'"


@dataclass(frozen=True)
class Outcome:
    """What one run gives back: its result, or the one-line reason it failed."""

    result: RunResult | None
    error: str | None = None


def simulate_plan(plan: Plan) -> Outcome:
    """Run one plan, turning a numeric failure into an :class:`Outcome` (runs on the workers)."""
    try:
        return Outcome(simulate(plan))
    except (SimulationError, FloatingPointError, ValueError, ArithmeticError) as error:
        return Outcome(None, f"{type(error).__name__}: {error}".replace("\n", " "))


class Executor(abc.ABC):
    """Runs plans and yields their outcomes as they finish."""

    workers: int
    description: str

    @abc.abstractmethod
    def map(self, jobs: Iterable[tuple[int, Plan]]) -> Iterator[tuple[int, Outcome]]:
        """Run every job; yield ``(key, outcome)`` in completion order."""

    def close(self) -> None:  # noqa: B027 - executors without resources need nothing
        """Release workers and connections."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None) -> None:
        self.close()


class InProcessExecutor(Executor):
    """One run after the other in this process (``--workers 1``): no start-up cost."""

    def __init__(self) -> None:
        self.workers = 1
        self.description = "this process"

    def map(self, jobs: Iterable[tuple[int, Plan]]) -> Iterator[tuple[int, Outcome]]:
        """See :class:`Executor`."""
        for key, plan in jobs:
            yield key, simulate_plan(plan)


class LocalPoolExecutor(Executor):
    """A pool of worker processes on this machine (spawned: no state inherited from the caller)."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.description = f"local process pool, {workers} workers"
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))

    def map(self, jobs: Iterable[tuple[int, Plan]]) -> Iterator[tuple[int, Outcome]]:
        """See :class:`Executor`."""
        pending: dict[Future[Outcome], int] = {self._pool.submit(simulate_plan, plan): key for key, plan in jobs}
        try:
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    yield pending.pop(future), future.result()
        finally:
            for future in pending:
                future.cancel()

    def close(self) -> None:
        """See :class:`Executor`."""
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor(Executor):
    """A ``dask.distributed`` cluster: a running scheduler's address, or ``local`` for a LocalCluster.

    Workers of a remote cluster need ``uvms-mission`` installed; they receive compiled plans and
    return results, so they need no access to the mission files or the output directory.
    """

    def __init__(self, address: str, workers: int) -> None:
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

    def map(self, jobs: Iterable[tuple[int, Plan]]) -> Iterator[tuple[int, Outcome]]:
        """See :class:`Executor`."""
        from dask.distributed import as_completed

        keys: dict[Any, int] = {}
        futures = []
        for key, plan in jobs:
            future = self._client.submit(simulate_plan, plan, pure=False)
            keys[future.key] = key
            futures.append(future)
        try:
            for future, outcome in as_completed(futures, with_results=True):
                yield keys[future.key], outcome
        finally:
            for future in futures:
                future.cancel()

    def close(self) -> None:
        """See :class:`Executor`."""
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


def make_executor(workers: int | None = None, dask: str | None = None) -> Executor:
    """The executor for the CLI options: Dask when ``dask`` is given, else a local pool.

    Args:
        workers: worker processes (default: one per core); 1 runs in this process.
        dask: a scheduler address, or ``local`` for a LocalCluster.

    Raises:
        UvmsMissionError: Dask requested but not installed, or its scheduler unreachable.
    """
    count = workers if workers is not None else max(1, multiprocessing.cpu_count())
    if dask is not None:
        return DaskExecutor(dask, count)
    return InProcessExecutor() if count == 1 else LocalPoolExecutor(count)
