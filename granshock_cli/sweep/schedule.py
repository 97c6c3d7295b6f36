"""Running a task graph on an executor: dependencies, failures, dead workers.

A task is submitted once all its dependencies are done; a task whose
dependency failed fails too, without running. A worker that dies takes its
task with it: the pool is restarted and every task it held is resubmitted (at
most :data:`MAX_ATTEMPTS` times each). The scheduler knows nothing of
packings or runs: the caller hears of every outcome through two callbacks.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable

from granshock_cli.sweep.graph import Task

MAX_ATTEMPTS = 3

OnDone = Callable[[str, object], None]  # (task key, result)
OnFailed = Callable[[str, str, str], None]  # (task key, message, traceback)


class Scheduler:
    """Drives ``tasks`` (key -> :class:`Task`) on ``executor`` to the end."""

    def __init__(self, tasks: dict[str, Task], executor, log=None):
        self.tasks = tasks
        self.executor = executor
        self.log = log or (lambda msg: None)
        self.waiting = list(tasks)
        self.running: dict = {}  # future -> key
        self.done: set[str] = set()
        self.failed: dict[str, str] = {}
        self.attempts: dict[str, int] = {}

    def run(self, on_done: OnDone, on_failed: OnFailed) -> None:
        while self.waiting or self.running:
            self._release(on_failed)
            if self.running:
                self._collect(on_done, on_failed)

    def _release(self, on_failed: OnFailed) -> None:
        """Submit the waiting tasks that are ready; fail those whose dependency failed."""
        for key in list(self.waiting):
            deps = self.tasks[key].deps
            why = next((self.failed[d] for d in deps if d in self.failed), None)
            if why is not None:
                self.waiting.remove(key)
                self.failed[key] = f"dependency failed: {why}"
                on_failed(key, self.failed[key], "")
            elif all(d in self.done for d in deps):
                self.waiting.remove(key)
                self._submit(key)

    def _submit(self, key: str) -> None:
        task = self.tasks[key]
        self.attempts[key] = self.attempts.get(key, 0) + 1
        self.running[self.executor.submit(task.fn, *task.args)] = key

    def _collect(self, on_done: OnDone, on_failed: OnFailed) -> None:
        """Wait for at least one task to end and hand on what it gave."""
        finished, _ = self.executor.wait_first(set(self.running))
        for fut in finished:
            key = self.running.pop(fut)
            try:
                result = fut.result()
            except Exception as exc:
                if self.executor.worker_died(exc) and self.attempts[key] < MAX_ATTEMPTS:
                    self._restart(key)
                    return
                msg = f"{type(exc).__name__}: {exc}"
                self.failed[key] = msg
                on_failed(key, msg, "".join(traceback.format_exception(exc)))
                continue
            self.done.add(key)
            on_done(key, result)

    def _restart(self, key: str) -> None:
        self.log(f"a worker died while running {key}; restarting the pool")
        lost = list(self.running.values())
        self.running.clear()
        self.executor.restart()
        for k in (key, *lost):
            self._submit(k)
