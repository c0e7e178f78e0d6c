"""The campaign runner: a search cut into tasks, run on any ``concurrent.futures.Executor``.

A :class:`~fovca_verify.search.tasks.Task` is a run of consecutive simulation indices
``[start, stop)``; its points are a pure function of ``(seed, index)`` (drawn inside the worker
by the task's point source) or, for an optimiser whose points come from its own state, carried
with the task. :func:`evaluate_task` is the top-level, picklable function a worker runs: it
rebuilds the evaluator and returns the margins. The driver folds results strictly in index
order (:meth:`Runner.run` yields them so), so a campaign's outcome is the same on one process,
on ``K`` local processes or on a Dask cluster.

Executors (:class:`Pool`): ``serial`` runs tasks in the calling process, ``processes`` a
``ProcessPoolExecutor`` of ``K`` forked workers, ``dask-local`` a ``distributed.LocalCluster``
of ``K`` single-threaded worker processes, ``dask`` a running scheduler at ``HOST:PORT``. A pool
is opened only when a search has more than one task to hand out.

A failed executor ends the run within a bounded time, never a hang: a scheduler that cannot
be reached at start, a scheduler lost mid-run, or a cluster with no live worker for
``lost_after`` seconds (:data:`LOST_AFTER` unless configured), and a process pool broken by a
dead worker, each raise :class:`~fovca_verify.errors.EnvironmentFault` (exit code 3); the
checkpoint so far stays valid and ``--resume`` continues on any executor. A worker death the
executor recovers from (Dask reschedules its task) changes no result; the runner counts
those tasks (:attr:`Runner.tasks_retried`).
"""

from __future__ import annotations

import itertools
import json
import logging
import multiprocessing
import multiprocessing.connection
import os
import signal
import threading
import time
from collections import deque
from collections.abc import Callable, Generator, Iterable, Iterator
from concurrent.futures import CancelledError, Executor, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import ExitStack, closing
from dataclasses import dataclass
from typing import Any, TypeVar

from .. import interrupts as signals
from ..errors import EnvironmentFault, ExecutorError, Ref
from ..files import JSONObject
from ..libraries import LibraryFailure, errors_of
from ..model.law import Controller, PaperLaw
from ..requirements.property import RequirementProperty
from ..search import tasks as search_tasks
from ..search.spaces import SearchSpace
from ..search.tasks import TASK_SIZE, Task, TaskResult

__all__ = [
    "BROKEN_POOL",
    "LOST_AFTER",
    "MAX_WORKERS",
    "POLL",
    "RESUBMITS",
    "TASK_SIZE",
    "TEAR_DOWN",
    "EvalSpec",
    "ExecutorChoice",
    "ExecutorError",
    "Pool",
    "R",
    "Runner",
    "Task",
    "TaskResult",
    "evaluate_task",
]

R = TypeVar("R")

WORKERS, EXECUTOR = Ref("workers"), Ref("executor")
"""The arguments an :class:`ExecutorChoice` comes from (``--workers``, ``--executor``)."""

MAX_WORKERS = 512
"""Local worker processes at most (each is a forked Python with numba loaded)."""

LOST_AFTER = 30.0
"""Seconds a scheduler that does not answer, or a cluster with no live worker, is waited for
before the run stops (also the connect timeout of ``dask://``)."""

POLL = 1.0
"""Seconds between two looks at the executor's health while a task's result is awaited."""

RESUBMITS = 3
"""Times a call whose future was cancelled under a healthy executor is submitted again."""

BROKEN_POOL = "a worker process died (out of memory or killed) and broke the process pool"

TEAR_DOWN = 10.0
"""Seconds a broken process pool's manager thread is given to finish once its workers are
killed (it then ends at once: this only bounds the wait)."""


@dataclass(frozen=True)
class EvalSpec:
    """What a worker needs to evaluate points: space, controller, property (picklable).

    A built-in law travels as itself (a frozen dataclass); any other controller travels as its
    spec (``{"import": "package.module:name"}``) and is re-imported in the worker.
    """

    space: SearchSpace
    controller: Controller
    property: str | RequirementProperty
    controller_spec: JSONObject | None = None

    def __reduce__(self) -> tuple[Any, ...]:
        if isinstance(self.controller, PaperLaw) or self.controller_spec is None:
            return (EvalSpec, (self.space, self.controller, self.property, self.controller_spec))
        return (_rebuild_spec, (self.space, self.property, self.controller_spec))


_CONTROLLERS: dict[str, Controller] = {}


def _rebuild_spec(
    space: SearchSpace, property_name: str | RequirementProperty, spec: JSONObject
) -> EvalSpec:
    from ..model.loading import Consent, controller_from_spec

    key = json.dumps(spec, sort_keys=True)
    if key not in _CONTROLLERS:  # the driver's user chose this controller: their consent
        _CONTROLLERS[key] = controller_from_spec(spec, Consent(controller=spec.get("import")))
    return EvalSpec(space, _CONTROLLERS[key], property_name, spec)


def evaluate_task(spec: EvalSpec, task: Task) -> TaskResult:
    """Run one task (the function a worker executes)."""
    return search_tasks.evaluate_task(spec.space, spec.controller, spec.property, task)


@dataclass(frozen=True)
class ExecutorChoice:
    """Which executor: ``serial``, ``processes`` (K), ``dask-local`` (K) or ``dask`` (address)."""

    kind: str = "serial"
    workers: int = 1
    address: str | None = None

    @classmethod
    def parse(cls, executor: str | None, workers: int | None) -> ExecutorChoice:
        """From ``executor`` and ``workers`` (default: one local process per CPU); an error
        names them (the CLI: ``--executor``, ``--workers``)."""
        if executor is not None and workers is not None:
            raise ExecutorError(WORKERS, " and ", EXECUTOR, ": give one or the other")
        if executor is None:
            k = workers if workers is not None else (os.cpu_count() or 1)
            if not 1 <= k <= MAX_WORKERS:
                raise ExecutorError(WORKERS, f" {k}: must be between 1 and {MAX_WORKERS}")
            return cls("serial", 1) if k == 1 else cls("processes", k)
        if executor.startswith("dask-local:"):
            text = executor.removeprefix("dask-local:")
            if not text.isdigit() or not 1 <= int(text) <= MAX_WORKERS:
                raise ExecutorError(
                    EXECUTOR, f" {executor!r}: expected dask-local:K with 1 <= K <= {MAX_WORKERS}"
                )
            return cls("dask-local", int(text))
        if executor.startswith("dask://"):
            host, sep, port = executor.removeprefix("dask://").rpartition(":")
            if not sep or not host or not port.isdigit() or not 0 < int(port) < 65536:
                raise ExecutorError(EXECUTOR, f" {executor!r}: expected dask://HOST:PORT")
            return cls("dask", 0, f"tcp://{host}:{port}")
        raise ExecutorError(
            EXECUTOR, f" {executor!r}: expected dask-local:K or dask://HOST:PORT (or ", WORKERS,
            " K for local processes)",
        )  # fmt: skip

    def describe(self) -> str:
        if self.kind == "dask":
            return f"dask {self.address}"
        return self.kind if self.kind == "serial" else f"{self.kind}:{self.workers}"


class Pool:
    """An executor opened on first need and closed with the pool (a context manager).

    Parameters
    ----------
    choice : ExecutorChoice, optional
        Which executor (default serial).
    lost_after : float, optional
        Seconds a lost or unreachable scheduler, or a cluster without live workers, is
        waited for before :class:`~fovca_verify.errors.EnvironmentFault` (:data:`LOST_AFTER`).
    """

    def __init__(self, choice: ExecutorChoice | None = None, lost_after: float = LOST_AFTER):
        self.choice = choice or ExecutorChoice()
        self.lost_after = float(lost_after)
        self._stack = ExitStack()
        self._executor: Executor | None = None
        self._client: Any = None
        self._workers = self.choice.workers
        self.tasks_retried = 0
        """Calls a cluster ran again after their worker died (their results are the same)."""

    @property
    def parallel(self) -> bool:
        return self.choice.kind != "serial"

    @property
    def workers(self) -> int:
        """Workers that run tasks at once (a remote cluster is asked, connecting to it)."""
        if self.choice.kind == "dask":
            self.executor()
        return max(1, self._workers)

    def executor(self) -> Executor:
        if self._executor is None:
            self._executor = self._open()
        return self._executor

    def submit(self, function: Callable[..., Any], *args: Any) -> Any:
        """Hand ``function(*args)`` to a worker: a future with ``result(timeout)`` and
        ``cancel()`` (Dask's own future on a cluster, so that its retries can be counted)."""
        executor = self.executor()
        if self._client is not None:
            return self._client.submit(function, *args, pure=False)
        try:
            return executor.submit(function, *args)
        except BrokenProcessPool:  # broken since the last result was taken
            raise EnvironmentFault(BROKEN_POOL) from None

    def retried(self, futures: list[Any]) -> int:
        """How many of ``futures`` (a cluster's) were rescheduled after their worker died."""
        if self._client is None or not futures:
            return 0
        keys = [future.key for future in futures]
        try:
            count: int = self._client.run_on_scheduler(
                lambda keys, dask_scheduler: sum(  # by value: the scheduler need not import us
                    dask_scheduler.tasks[k].suspicious for k in keys if k in dask_scheduler.tasks
                ),
                keys,
            )
        except Exception:  # a scheduler lost meanwhile: lost() tells, not this count
            return 0
        return count

    @property
    def cluster(self) -> bool:
        """Whether tasks run on an open Dask cluster."""
        return self._client is not None

    def lost(self) -> tuple[str, bool] | None:
        """Why the executor can run no task now, and whether for good (None: it can, or it is
        serial).

        A process pool is lost for good when one of its workers is dead: Python's own check
        misses a worker killed halfway through sending its result (its manager thread then
        waits on the half-sent message forever), this one does not.
        """
        client = self._client
        if isinstance(self._executor, ProcessPoolExecutor):
            return (BROKEN_POOL, True) if self._broken_pool() else None
        if client is None:
            return None
        where = self.choice.describe()
        if client.status == "connecting":
            return f"the scheduler of {where} does not answer", False
        if client.status != "running":
            return f"the scheduler of {where} was lost (its client gave up and closed)", True
        answer: list[int] = []
        probe = threading.Thread(
            target=lambda: answer.append(len(client.scheduler_info(n_workers=-1)["workers"])),
            daemon=True,
        )  # a frozen scheduler would hang the call: ask it aside, with a deadline
        probe.start()
        probe.join(timeout=max(POLL, self.lost_after / 3))
        if not answer:
            return f"the scheduler of {where} does not answer", False
        return None if answer[0] else (f"{where} has no live worker", False)

    def _open(self) -> Executor:
        kind, k = self.choice.kind, self.choice.workers
        if kind == "processes":
            context = multiprocessing.get_context("fork")
            pool = ProcessPoolExecutor(k, mp_context=context, initializer=_worker_start)
            self._stack.push(_shutdown_on_exit(pool))
            return pool
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise ExecutorError(EXECUTOR, f" {self.choice.describe()}: needs dask.distributed "
                                "(pip install 'dask[distributed]')") from None  # fmt: skip
        try:
            # nothing on stderr, at start, at close or when the scheduler is lost (distributed
            # logs that from distributed.client, whose level it sets): a lost cluster is the
            # one line of its EnvironmentFault
            for name in ("distributed", "distributed.client"):
                quiet = logging.getLogger(name)
                self._stack.callback(quiet.setLevel, quiet.level)
                quiet.setLevel(logging.CRITICAL)
            if kind == "dask-local":
                cluster = LocalCluster(
                    n_workers=k, threads_per_worker=1, processes=True,
                    dashboard_address=":0", silence_logs=logging.CRITICAL,
                )  # fmt: skip
                self._stack.callback(cluster.close)
                client = Client(cluster, timeout=self.lost_after)
            else:
                client = Client(self.choice.address, timeout=self.lost_after)
                self._workers = len(client.scheduler_info(n_workers=-1).get("workers", {}))
        except (OSError, TimeoutError) as exc:
            raise EnvironmentFault(
                f"{self.choice.describe()}: cannot start or reach the cluster within "
                f"{self.lost_after:g} s ({exc})"
            ) from None
        except errors_of("distributed") as exc:  # a configuration or version it refuses
            raise LibraryFailure("distributed", f"{self.choice.describe()} start-up", exc) from None
        self._stack.callback(client.close)
        self._client = client
        executor: Executor = client.get_executor(pure=False)
        return executor

    def map(self, function: Callable[..., R], calls: Iterable[tuple[Any, ...]]) -> Generator[R]:
        """``function(*args)`` for each ``args`` of ``calls``, yielded in order.

        At most ``2 x workers`` calls are in flight; the executor is opened only when there
        are two calls or more (one runs here). ``function`` and its arguments must pickle
        (a top-level function) for a parallel pool. A lost executor is an
        :class:`~fovca_verify.errors.EnvironmentFault` within ``lost_after`` seconds (see
        :meth:`_result`); the calls a cluster ran again count in :attr:`tasks_retried`.
        """
        calls = iter(calls)
        first = next(calls, None)
        if first is None:
            return
        second = next(calls, None)
        if second is None or not self.parallel:
            for args in (first, *((second,) if second is not None else ()), *calls):
                yield function(*args)
            return
        window: deque[tuple[Any, tuple[Any, ...]]] = deque()  # (future, its call's args)
        done: list[Any] = []  # a cluster's finished futures, until their retries are counted
        try:
            for args in itertools.chain((first, second), calls):
                window.append((self.submit(function, *args), args))
                if len(window) >= 2 * self.workers:
                    yield self._next(function, window, done)
            while window:
                yield self._next(function, window, done)
        finally:
            if not self._broken_pool():  # a broken pool fails them itself: a cancel races it
                for future, _ in window:  # (Python 3.11 then dies on InvalidStateError)
                    future.cancel()
            self.tasks_retried += self.retried(done)

    def _broken_pool(self) -> bool:
        """Whether this is a process pool that a dead worker broke (Python knows it or not)."""
        pool = self._executor
        if not isinstance(pool, ProcessPoolExecutor):
            return False
        return bool(getattr(pool, "_broken", False)) or _dead_worker(pool)

    def _next(
        self, function: Callable[..., Any], window: deque[tuple[Any, tuple[Any, ...]]],
        done: list[Any],
    ) -> Any:  # fmt: skip
        """The oldest call's result; every ``2 x workers`` results, count the retries."""
        future, args = window.popleft()
        result, future = self._result(future, lambda: self.submit(function, *args))
        if self.cluster:
            done.append(future)
            if len(done) >= 2 * self.workers:
                self.tasks_retried += self.retried(done)
                done.clear()
        return result

    def _result(self, future: Any, again: Callable[[], Any] | None = None) -> tuple[Any, Any]:
        """``future``'s result and the future that gave it, looking at the executor's health
        every :data:`POLL` seconds.

        An executor lost for ``lost_after`` seconds (at once, if it is closed for good) is an
        :class:`~fovca_verify.errors.EnvironmentFault`, never a hang. A future cancelled while
        the executor is healthy (a cluster under load can cancel one) is submitted again by
        ``again`` up to :data:`RESUBMITS` times (counted in :attr:`tasks_retried`; the call
        is a pure function of its arguments, so the result is the same), then a fault.
        """
        lost_since: float | None = None
        resubmits = 0
        while True:
            try:
                return future.result(timeout=POLL), future
            except TimeoutError:
                pass
            except BrokenProcessPool:
                raise EnvironmentFault(BROKEN_POOL) from None
            except (CancelledError, OSError) as exc:  # a closed client: its futures cancelled,
                lost = self.lost()  # or its connection closed under a result
                if lost is not None:
                    raise EnvironmentFault(lost[0]) from None
                if not isinstance(exc, CancelledError) or again is None or resubmits == RESUBMITS:
                    why = "cancelled" if isinstance(exc, CancelledError) else f"lost ({exc})"
                    raise EnvironmentFault(
                        f"a task was {why} while {self.choice.describe()} was healthy"
                        + (f", {resubmits} times" if resubmits else "")
                    ) from None
                future, resubmits = again(), resubmits + 1
                self.tasks_retried += 1
                continue
            except UnboundLocalError:
                if getattr(future, "status", "error") == "error":
                    raise  # the task's own error, raised again here
                # distributed's sync() lost its wait to a cancellation (dask/distributed#8514):
                # no answer yet; the future's state decides on the next look
            except Exception as exc:
                if type(exc).__name__ == "KilledWorker":  # Dask gave up on a task: workers died
                    raise EnvironmentFault(f"{self.choice.describe()}: {exc}") from None
                raise
            lost = self.lost()
            if lost is None:
                lost_since = None
                continue
            now = time.monotonic()
            lost_since = now if lost_since is None else lost_since
            why, final = lost
            if final:
                raise EnvironmentFault(why)
            if now - lost_since >= self.lost_after:
                raise EnvironmentFault(f"{why} (waited {now - lost_since:.0f} s)")

    def close(self) -> None:
        self._stack.close()
        self._executor = self._client = None

    def __enter__(self) -> Pool:
        return self

    def __exit__(self, *exc: Any) -> None:
        self._stack.__exit__(*exc)  # an exception on its way out: queued tasks are cancelled
        self._executor = self._client = None


def _shutdown_on_exit(pool: ProcessPoolExecutor) -> Callable[..., bool]:
    """Shut ``pool`` down: wait for its tasks normally; on an exception (Ctrl-C, SIGTERM, an
    error) cancel the queued ones and do not wait for the rest of a map."""

    def exit_(kind: type[BaseException] | None, *_: object) -> bool:
        if getattr(pool, "_broken", False) or _dead_worker(pool):
            _tear_down(pool)  # it cancels what is queued, in the pool's own thread
        else:
            pool.shutdown(wait=kind is None, cancel_futures=kind is not None)
        return False

    return exit_


def _workers_of(pool: ProcessPoolExecutor) -> list[Any]:
    """``pool``'s worker processes (its private table: the pool has no public one)."""
    return list((getattr(pool, "_processes", None) or {}).values())


def _dead_worker(pool: ProcessPoolExecutor) -> bool:
    """Whether a worker of ``pool`` has ended (its sentinel is ready; nothing is reaped here).
    A worker never ends by itself while its pool is open, so any end is a death."""
    sentinels = [process.sentinel for process in _workers_of(pool)]
    return bool(sentinels and multiprocessing.connection.wait(sentinels, timeout=0))


def _tear_down(pool: ProcessPoolExecutor) -> None:
    """End a process pool that a dead worker broke, and wait (bounded) for its manager thread.

    Python's cleanup of a broken pool can wait forever twice: on survivors, which ignore its
    SIGTERM (:func:`_worker_start`), and on a result the dead worker sent halfway (the driver
    holds the pipe's write end too, so no end of file comes). The survivors are killed and the
    driver's write end closed, so the manager thread meets the end of file and finishes; it is
    joined here, not left running into the interpreter's exit, whose own wake-up of that thread
    races the thread closing its pipe (``OSError: Bad file descriptor`` printed at exit).
    """
    manager = getattr(pool, "_executor_manager_thread", None)  # shutdown() forgets it
    for process in _workers_of(pool):
        process.kill()
    results = getattr(pool, "_result_queue", None)
    if results is not None:
        results._writer.close()
    pool.shutdown(wait=False, cancel_futures=True)
    if manager is not None:
        manager.join(timeout=TEAR_DOWN)


def _worker_start() -> None:
    """A forked worker ignores SIGTERM: a signal to the process group is the driver's to act
    on (it cancels the pool); a worker killed mid-task would break the pool's queues. It
    exits by itself when its driver is gone (``kill -9``), rather than wait on the pool."""
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    driver = os.getppid()

    def watch() -> None:
        while os.getppid() == driver:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="fovca-driver-watch", daemon=True).start()


class Runner:
    """Runs tasks on a pool and yields their results in task order (a
    :class:`~fovca_verify.search.tasks.TaskRunner`).

    ``on_result`` sees every result the moment it arrives (before the in-order fold), which is
    where a campaign writes its raw findings.
    """

    def __init__(
        self,
        spec: EvalSpec,
        pool: Pool | None = None,
        on_result: Callable[[TaskResult], None] | None = None,
    ) -> None:
        self.spec = spec
        self.pool = pool or Pool()
        self.on_result = on_result
        self.tasks_run = 0
        self.tasks_retried = 0
        """Tasks a cluster ran again after their worker died (the results are the same)."""

    @property
    def workers(self) -> int:
        return self.pool.workers if self.pool.parallel else 1

    def _received(self, result: TaskResult) -> TaskResult:
        signals.check()  # a SIGTERM swallowed while the pool forked is raised here
        self.tasks_run += 1
        if self.on_result is not None:
            self.on_result(result)
        return result

    def run(self, tasks: Iterable[Task]) -> Iterator[TaskResult]:
        """Results of ``tasks`` in order; at most ``2 x workers`` tasks are in flight."""
        calls = ((self.spec, task) for task in tasks)
        before = self.pool.tasks_retried
        try:
            with closing(self.pool.map(evaluate_task, calls)) as results:  # a stop cancels
                for result in results:
                    yield self._received(result)
        finally:
            self.tasks_retried += self.pool.tasks_retried - before
