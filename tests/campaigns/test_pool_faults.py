"""The pool's own faults, each forced: a worker killed halfway through sending its result, a
pool broken between two submits, a future cancelled under a healthy executor, and
distributed's ``UnboundLocalError`` path of ``Future.result`` (dask/distributed#8514)."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time
from concurrent.futures import Future
from concurrent.futures.process import BrokenProcessPool

import pytest

from fovca_verify.campaigns.runner import RESUBMITS, ExecutorChoice, Pool
from fovca_verify.errors import EnvironmentFault

# Run in a fresh interpreter: it forks, and the test process may hold other threads' locks.
HALF_SENT = textwrap.dedent(
    """
    import os, signal, struct, sys, time
    from fovca_verify.campaigns.runner import ExecutorChoice, Pool
    from fovca_verify.errors import EnvironmentFault

    def call(i):
        if i == 3:  # send the header of a 1000-byte result and 10 bytes of it, then die
            frame = sys._getframe()
            while "result_queue" not in frame.f_locals:
                frame = frame.f_back
            writer = frame.f_locals["result_queue"]._writer
            os.write(writer.fileno(), struct.pack("!i", 1000) + bytes(10))
            os.kill(os.getpid(), signal.SIGKILL)
        time.sleep(0.05)
        return i

    start = time.monotonic()
    try:
        with Pool(ExecutorChoice("processes", 2)) as pool:
            print(list(pool.map(call, [(i,) for i in range(40)])))
    except EnvironmentFault as fault:
        print("fault:", fault)
    print(f"closed after {time.monotonic() - start:.1f} s")
    """
)


def test_a_worker_killed_halfway_through_its_result_is_a_fault_not_a_hang():
    # Python's pool alone waits forever here: its manager thread reads the half-sent result
    done = subprocess.run([sys.executable, "-c", HALF_SENT], capture_output=True, text=True,
                          timeout=90)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "fault: a worker process died (out of memory or killed)" in done.stdout, done.stdout
    assert done.stderr == ""  # nothing printed at exit either (no traceback, no warning)
    seconds = float(done.stdout.split("closed after ")[1].split()[0])
    assert seconds < 30, done.stdout


class Broken:
    """An executor whose pool broke: every submit raises, as a broken ProcessPoolExecutor's."""

    def submit(self, *_: object) -> None:
        raise BrokenProcessPool("A child process terminated abruptly")


def test_a_pool_broken_between_two_submits_is_a_fault():
    pool = Pool(ExecutorChoice("processes", 2))
    pool._executor = Broken()  # type: ignore[assignment]
    with pytest.raises(EnvironmentFault, match="a worker process died"):
        pool.submit(abs, -1)


def cancelled() -> Future:
    future: Future = Future()
    future.cancel()
    return future


def finished(value: object) -> Future:
    future: Future = Future()
    future.set_result(value)
    return future


def test_a_future_cancelled_under_a_healthy_executor_is_submitted_again():
    pool = Pool(ExecutorChoice("processes", 2))  # never opened, so nothing of it is lost
    again = iter([cancelled(), finished(42)])
    value, future = pool._result(cancelled(), lambda: next(again))
    assert value == 42 and future.result() == 42
    assert pool.tasks_retried == 2


def test_a_future_cancelled_again_and_again_is_a_fault_not_a_loop():
    pool = Pool(ExecutorChoice("processes", 2))
    with pytest.raises(EnvironmentFault, match=f"cancelled while processes:2 was healthy, "
                                               f"{RESUBMITS} times"):  # fmt: skip
        pool._result(cancelled(), cancelled)
    assert pool.tasks_retried == RESUBMITS
    with pytest.raises(EnvironmentFault, match="a task was cancelled while"):
        pool._result(cancelled())  # nothing to submit again


def test_a_cancelled_future_of_a_lost_cluster_is_the_cluster_fault(monkeypatch):
    pool = Pool(ExecutorChoice("processes", 2))
    monkeypatch.setattr(pool, "lost", lambda: ("the scheduler of X was lost", True))
    with pytest.raises(EnvironmentFault, match=r"^the scheduler of X was lost$"):
        pool._result(cancelled(), lambda: pytest.fail("a lost cluster is not submitted to"))


class Unbound:
    """A Dask future whose ``result`` first hits distributed's UnboundLocalError path."""

    def __init__(self, status: str) -> None:
        self.status, self.calls = status, 0

    def result(self, timeout: float) -> int:
        self.calls += 1
        if self.calls == 1:
            raise UnboundLocalError("cannot access local variable 'result'")
        return 7


def test_distributeds_unbound_local_error_is_looked_at_again_not_raised():
    pool = Pool(ExecutorChoice("processes", 2))
    start = time.monotonic()
    assert pool._result(Unbound("finished"))[0] == 7
    assert time.monotonic() - start < 5


def test_a_tasks_own_unbound_local_error_is_raised():
    with pytest.raises(UnboundLocalError):
        Pool(ExecutorChoice("processes", 2))._result(Unbound("error"))
