"""The sweep's units of work: each writes its file once and returns what is on disk
when it is there, and a worker runs on one thread with the signal handlers."""

from __future__ import annotations

import signal

import numba
import pytest

from granshock_cli import interrupts, storage
from granshock_cli.errors import InputError
from granshock_cli.md.jit import set_threads
from granshock_cli.sweep import tasks

CHAIN = {"scene": {"kind": "chain", "n_particles": 20}, "target": {"delta0": 1e-3}}
RUN = {**CHAIN, "analysis": {"c0": "theory"}, "checkpoint": {"every": 0}}


def test_pack_task_builds_once_and_rebuilds_a_broken_file(tmp_path):
    path = tmp_path / "p.h5"
    built = tasks.pack_task(CHAIN, str(path))
    assert built["n_particles"] == 20 and built["delta0"] == pytest.approx(1e-3, rel=1e-6)
    stamp = path.stat().st_mtime_ns
    # the file keeps the diagnostics that have a value (a chain has no bulk modulus)
    assert tasks.pack_task(CHAIN, str(path)) == {k: v for k, v in built.items()
                                                 if v is not None}
    assert path.stat().st_mtime_ns == stamp  # read, not rebuilt
    path.write_bytes(b"half a file")
    assert tasks.pack_task(CHAIN, str(path))["n_particles"] == 20
    assert storage.read_packing(path).n == 20


def test_c0_task_of_a_sonic_vacuum_needs_no_run(tmp_path):
    """delta0 = 0: no sound speed; it must say so without a weak-piston run (which
    would write its c0 into the packing)."""
    path = tmp_path / "vacuum.h5"
    tasks.pack_task({**CHAIN, "target": {"delta0": 0.0}}, str(path))
    stamp = path.stat().st_mtime_ns
    got = tasks.c0_task({"packing": str(path)}, str(path))
    assert got["c0"] == 0.0 and "sonic vacuum" in got["source"]
    assert path.stat().st_mtime_ns == stamp


def test_run_task_runs_once_then_returns_the_finished_file(tmp_path):
    out = tmp_path / "runs" / "r.h5"
    out.parent.mkdir()
    summary = tasks.run_task(RUN, str(out), str(tmp_path))
    assert summary["n_particles"] == 20 and summary["output"] == str(out)
    stamp = out.stat().st_mtime_ns
    again = tasks.run_task(RUN, str(out), str(tmp_path))
    assert out.stat().st_mtime_ns == stamp
    assert again["v_S"] == summary["v_S"] and again["n_steps"] == summary["n_steps"]


def test_worker_init_sets_the_worker_thread_count_and_the_handlers(monkeypatch):
    monkeypatch.setenv("GRANSHOCK_WORKER_THREADS", "2")
    previous = {s: signal.getsignal(s) for s in interrupts.SIGNALS}
    set_threads(1)
    try:
        tasks.worker_init()
        assert numba.get_num_threads() == 2
        assert all(signal.getsignal(s) is interrupts._handler for s in interrupts.SIGNALS)
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def test_a_task_validates_its_config_naming_where_it_comes_from(tmp_path):
    with pytest.raises(InputError, match=r"sweep run.*piston") as exc:
        tasks.run_task({**RUN, "piston": {"speed": -1.0}}, str(tmp_path / "r.h5"),
                       str(tmp_path))
    assert exc.value.exit_code == 2 and not (tmp_path / "r.h5").exists()
