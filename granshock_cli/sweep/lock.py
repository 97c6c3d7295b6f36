"""One sweep at a time per output folder: a lock file that a crash cannot leave behind.

``DIR/.sweep.lock`` holds the owner's host, process id, start time and a
heartbeat that a background thread renews every :data:`HEARTBEAT` seconds. A
second sweep on the same folder is refused (InputError, exit 2) with the first
one named, unless the lock is stale: on the same host, its process is gone; on
another host (a shared filesystem), its heartbeat is older than :data:`STALE`.
The lock is created with O_EXCL, so two sweeps starting together cannot both
take it.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import socket
import threading
import time
from pathlib import Path

from granshock_cli.errors import InputError

NAME = ".sweep.lock"
HEARTBEAT = 30.0  # seconds between renewals of the heartbeat
STALE = 300.0  # a lock of another host whose heartbeat is older than this is stale


def _start_ticks(pid: int) -> str:
    """The process's start time in clock ticks since boot (Linux), '' where unknown:
    with it a recycled pid is not taken for the sweep that held the lock."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        return stat.rsplit(")", 1)[1].split()[19]
    except (OSError, IndexError):
        return ""


def _alive(pid: int, ticks: str = "") -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass  # someone else's process: alive
    now = _start_ticks(pid)
    return not (ticks and now and now != ticks)


def _read(path: Path) -> dict | None:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return None


def stale(info: dict | None, now: float | None = None) -> bool:
    """Is the sweep that wrote this lock gone (or the lock unreadable)?"""
    if not info:
        return True
    now = time.time() if now is None else now
    if info.get("host") == socket.gethostname():
        return not _alive(int(info.get("pid", -1)), str(info.get("start_ticks", "")))
    return now - float(info.get("heartbeat", 0.0)) > STALE


class SweepLock:
    """``with SweepLock(out_dir):`` the sweep owns ``out_dir`` until the block ends."""

    def __init__(self, out_dir: Path, log=None):
        self.path = Path(out_dir) / NAME
        self.log = log or (lambda msg: None)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.info = {"host": socket.gethostname(), "pid": os.getpid(),
                     "start_ticks": _start_ticks(os.getpid()),
                     "started": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")}

    def _write(self, flags: int) -> None:
        self.info["heartbeat"] = time.time()
        fd = os.open(self.path, flags, 0o644)
        with os.fdopen(fd, "w") as f:
            json.dump(self.info, f)

    def acquire(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        for _ in range(3):
            try:
                self._write(os.O_WRONLY | os.O_CREAT | os.O_EXCL)
                break
            except FileExistsError:
                other = _read(self.path)
                if not stale(other):
                    raise InputError(
                        f"{self.path.parent}: another sweep is writing to this folder (pid "
                        f"{other.get('pid')} on {other.get('host')}, started "
                        f"{other.get('started')}); wait for it to end, or use another -o. If "
                        f"it is not running, remove {self.path}") from None
                self.log(f"taking over a stale lock of pid {other and other.get('pid')} on "
                         f"{other and other.get('host')}")
                with contextlib.suppress(FileNotFoundError):
                    self.path.unlink()
        else:
            raise InputError(f"{self.path}: could not take the sweep lock")
        self._thread = threading.Thread(target=self._beat, daemon=True)
        self._thread.start()

    def _beat(self) -> None:
        while not self._stop.wait(HEARTBEAT):
            if (_read(self.path) or {}).get("pid") != self.info["pid"]:
                return  # taken over: not ours to renew
            with contextlib.suppress(OSError):
                tmp = self.path.with_name(f"{NAME}.{os.getpid()}.tmp")
                self.info["heartbeat"] = time.time()
                tmp.write_text(json.dumps(self.info))
                os.replace(tmp, self.path)

    def release(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)
        if (_read(self.path) or {}).get("pid") == self.info["pid"]:
            with contextlib.suppress(FileNotFoundError):
                self.path.unlink()

    def __enter__(self):
        self.acquire()
        return self

    def __exit__(self, *exc):
        self.release()
        return False
