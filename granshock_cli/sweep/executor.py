"""Where tasks run: a local process pool (default) or a Dask cluster.

Both expose ``submit(fn, *args) -> future`` and ``wait_first(futures)``; the
sweep has no code path of its own for either beyond that.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os

from granshock_cli.errors import InputError
from granshock_cli.sweep.tasks import worker_init


class LocalExecutor:
    """A pool of ``workers`` processes (spawned: no state leaks from the parent)."""

    name = "local"

    def __init__(self, workers: int | None = None):
        self.workers = workers or os.cpu_count() or 1
        self._start()

    def _start(self):
        ctx = multiprocessing.get_context("spawn")
        self.pool = cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx,
                                           initializer=worker_init)

    def submit(self, fn, *args):
        return self.pool.submit(fn, *args)

    def wait_first(self, futures, timeout=None):
        done, pending = cf.wait(futures, timeout=timeout, return_when=cf.FIRST_COMPLETED)
        return done, pending

    @staticmethod
    def worker_died(exc: BaseException) -> bool:
        return isinstance(exc, cf.process.BrokenProcessPool)

    def restart(self):
        self.pool.shutdown(wait=False, cancel_futures=True)
        self._start()

    def interrupt(self, signum: int) -> None:
        """Pass a SIGINT / SIGTERM on to the workers: each run checkpoints and stops."""
        for proc in list(getattr(self.pool, "_processes", {}).values()):
            with contextlib.suppress(ProcessLookupError):
                os.kill(proc.pid, signum)

    def shutdown(self):
        self.pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """Tasks on a dask.distributed scheduler (``tcp://host:port``).

    SLURM / PBS: start the cluster with dask-jobqueue (e.g. ``SLURMCluster(...)``,
    ``cluster.scale(jobs=N)``) and pass ``cluster.scheduler_address``.
    """

    name = "dask"

    def __init__(self, address: str):
        try:
            from dask.distributed import Client
        except ImportError:
            raise InputError(
                "--scheduler needs dask.distributed: pip install 'granshock[dask]'"
            ) from None
        try:
            self.client = Client(address, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--scheduler {address}: cannot connect ({exc})") from None
        self.workers = max(1, len(self.client.scheduler_info().get("workers", {})))
        self.client.run(worker_init)

    def submit(self, fn, *args):
        return self.client.submit(fn, *args, pure=False)

    def wait_first(self, futures, timeout=None):
        from dask.distributed import wait

        res = wait(list(futures), timeout=timeout, return_when="FIRST_COMPLETED")
        return set(res.done), set(res.not_done)

    @staticmethod
    def worker_died(exc: BaseException) -> bool:
        from distributed.scheduler import KilledWorker

        return isinstance(exc, KilledWorker)

    def restart(self):
        pass  # the scheduler reschedules tasks of lost workers itself

    def interrupt(self, signum: int) -> None:
        """Cancel what was submitted: the cluster's runs keep their last checkpoints."""
        self.client.cancel(list(self.client.futures.values()))

    def shutdown(self):
        self.client.close()
