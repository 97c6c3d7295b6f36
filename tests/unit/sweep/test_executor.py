"""The local process pool a sweep runs on: results, one Numba thread a worker, a
killed worker recognised and the pool restarted; Dask's absence is an input error."""

from __future__ import annotations

import operator
import os
import signal
import sys

import numba
import pytest

from granshock_cli.errors import InputError
from granshock_cli.sweep.executor import DaskExecutor, LocalExecutor


@pytest.fixture(scope="module")
def pool():
    ex = LocalExecutor(1)
    yield ex
    ex.shutdown()


def result(ex, fn, *args):
    fut = ex.submit(fn, *args)
    done, pending = ex.wait_first({fut}, timeout=120)
    assert done == {fut} and not pending
    return fut.result()


def test_a_task_returns_its_value_from_another_process(pool):
    assert pool.name == "local" and pool.workers == 1
    assert result(pool, operator.pow, 2, 10) == 1024
    assert result(pool, os.getpid) != os.getpid()


def test_a_worker_runs_on_one_numba_thread(pool):
    """The workers already fill the cores; the tests' process has two Numba threads
    (conftest), which a spawned worker inherits unless worker_init sets one."""
    assert numba.config.NUMBA_NUM_THREADS >= 2
    assert result(pool, numba.get_num_threads) == 1


def test_a_killed_worker_is_recognised_and_the_pool_restarts(pool):
    os.kill(result(pool, os.getpid), signal.SIGKILL)
    fut = pool.submit(operator.add, 1, 2)
    pool.wait_first({fut}, timeout=120)
    exc = fut.exception()
    assert exc is not None and LocalExecutor.worker_died(exc)
    pool.restart()
    assert result(pool, operator.add, 1, 2) == 3
    assert not LocalExecutor.worker_died(ValueError("a task's own error"))


def test_dask_missing_is_an_input_error_saying_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails
    with pytest.raises(InputError, match=r"pip install 'granshock\[dask\]'") as exc:
        DaskExecutor("tcp://127.0.0.1:1")
    assert exc.value.exit_code == 2
