"""The scheduler on an in-process executor: order, failures, dead workers."""

from __future__ import annotations

import concurrent.futures as cf

import pytest

from granshock_cli.sweep.graph import Task
from granshock_cli.sweep.schedule import MAX_ATTEMPTS, Scheduler


class WorkerDied(Exception):
    pass


class InlineExecutor:
    """Runs each task at submit time; ``deaths[fn_name]`` kills its first attempts."""

    name = "inline"
    workers = 1

    def __init__(self, deaths=None):
        self.deaths = dict(deaths or {})
        self.order = []
        self.restarts = 0

    def submit(self, fn, *args):
        fut = cf.Future()
        self.order.append(args[0])
        if self.deaths.get(args[0], 0) > 0:
            self.deaths[args[0]] -= 1
            fut.set_exception(WorkerDied())
            return fut
        try:
            fut.set_result(fn(*args))
        except Exception as exc:
            fut.set_exception(exc)
        return fut

    def wait_first(self, futures):
        return set(futures), set()

    @staticmethod
    def worker_died(exc):
        return isinstance(exc, WorkerDied)

    def restart(self):
        self.restarts += 1


def job(name):
    if name.startswith("bad"):
        raise ValueError(f"{name} went wrong")
    return name.upper()


def graph():
    return {"a": Task(job, ("a",)), "b": Task(job, ("b",), ("a",)),
            "bad": Task(job, ("bad",), ("a",)), "c": Task(job, ("c",), ("b", "bad"))}


def run(tasks, executor):
    done, failed = {}, {}
    Scheduler(tasks, executor).run(lambda k, r: done.setdefault(k, r),
                                   lambda k, m, tb: failed.setdefault(k, m))
    return done, failed


def test_dependencies_run_first_and_failures_propagate():
    ex = InlineExecutor()
    done, failed = run(graph(), ex)
    assert done == {"a": "A", "b": "B"}
    assert failed["bad"] == "ValueError: bad went wrong"
    assert failed["c"] == "dependency failed: ValueError: bad went wrong"
    assert ex.order.index("a") < ex.order.index("b") and "c" not in ex.order


def test_a_dead_worker_is_survived_up_to_the_attempt_limit():
    ex = InlineExecutor({"b": MAX_ATTEMPTS - 1})
    done, failed = run(graph(), ex)
    assert done["b"] == "B" and ex.restarts == MAX_ATTEMPTS - 1
    ex = InlineExecutor({"b": MAX_ATTEMPTS})
    done, failed = run(graph(), ex)
    assert "b" not in done and failed["b"] == "WorkerDied: "
    assert failed["c"].startswith("dependency failed")


@pytest.mark.parametrize("n", [0, 1])
def test_an_empty_or_single_graph_ends(n):
    tasks = {"a": Task(job, ("a",))} if n else {}
    assert run(tasks, InlineExecutor())[0] == ({"a": "A"} if n else {})
