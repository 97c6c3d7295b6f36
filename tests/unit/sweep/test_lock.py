"""One sweep per output folder; a crashed sweep's lock does not block forever."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time

import pytest

from granshock_cli.errors import InputError
from granshock_cli.sweep import lock


def test_a_second_sweep_is_refused_naming_the_first(tmp_path):
    first = rf"pid {os.getpid()} on {socket.gethostname()}"
    with lock.SweepLock(tmp_path), pytest.raises(InputError, match=first):
        lock.SweepLock(tmp_path).acquire()
    assert not (tmp_path / lock.NAME).exists()  # released
    with lock.SweepLock(tmp_path):  # and free again
        pass


def test_the_lock_of_a_dead_process_is_taken_over(tmp_path):
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()  # a pid that has ended
    (tmp_path / lock.NAME).write_text(json.dumps({
        "host": socket.gethostname(), "pid": proc.pid, "started": "earlier",
        "heartbeat": time.time()}))
    notes = []
    with lock.SweepLock(tmp_path, log=notes.append):
        assert json.loads((tmp_path / lock.NAME).read_text())["pid"] == os.getpid()
    assert "stale" in notes[0]


def test_a_recycled_pid_is_not_taken_for_the_owner(tmp_path):
    """The pid is alive (it is ours) but the start time recorded is not its own."""
    info = {"host": socket.gethostname(), "pid": os.getpid(), "start_ticks": "1",
            "heartbeat": time.time()}
    assert lock.stale(info)
    info["start_ticks"] = lock._start_ticks(os.getpid())
    assert not lock.stale(info)


def test_another_hosts_lock_is_stale_only_without_a_heartbeat(tmp_path):
    now = time.time()
    fresh = {"host": "elsewhere", "pid": 1, "heartbeat": now - 10.0}
    old = {"host": "elsewhere", "pid": 1, "heartbeat": now - lock.STALE - 1.0}
    assert not lock.stale(fresh, now) and lock.stale(old, now)
    (tmp_path / lock.NAME).write_text(json.dumps(fresh))
    with pytest.raises(InputError, match="on elsewhere"):
        lock.SweepLock(tmp_path).acquire()
    assert lock.stale(None) and lock.stale({})
