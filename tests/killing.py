"""kill -9 a sweep at moments chosen by its progress, never by the clock.

A kill after a fixed or random number of seconds lands in a different phase on
every machine, and on a fast one after the sweep has finished (it then kills
nothing, and a test that counts it proves nothing). Here each kill waits for an
event on disk: a packing written, a run file written, a checkpoint (re)written;
the sweep is killed the moment it is seen, and the kill must land (the sweep
still running, exit by SIGKILL). The events always come while work remains: a
trigger asks for at most ``n_runs - 3`` finished runs (two workers cannot write
the three others and the table within one poll) or for a packing (runs wait for
their packing). Only a sweep that stops making progress for ``stall`` seconds
fails on time: a hang guard, not a verdict.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

POLL = 0.005  # s between looks at the folder: far below the shortest phase


@dataclass(frozen=True)
class Progress:
    packings: int
    runs: int
    checkpoints: frozenset[tuple[str, int]]  # (name, mtime_ns): a rewrite is new

    @classmethod
    def of(cls, out: Path) -> Progress:
        ck = set()
        for p in (out / "runs").glob("*.ckpt"):
            with contextlib.suppress(FileNotFoundError):  # renamed between glob and stat
                ck.add((p.name, p.stat().st_mtime_ns))
        return cls(len(list((out / "packings").glob("*.h5"))),
                   len(list((out / "runs").glob("*.h5"))), frozenset(ck))


@dataclass(frozen=True)
class Trigger:
    """Kill when ``packings`` packings or ``runs`` run files exist, or (``checkpoint``)
    when a checkpoint is written during this cycle, whichever comes first."""

    packings: int | None = None
    runs: int | None = None
    checkpoint: bool = False

    def fired(self, now: Progress, start: Progress) -> bool:
        return ((self.packings is not None and now.packings >= self.packings)
                or (self.runs is not None and now.runs >= self.runs)
                or (self.checkpoint and bool(now.checkpoints - start.checkpoints)))

    def describe(self) -> str:
        parts = [f"{self.packings} packings" if self.packings is not None else "",
                 f"{self.runs} runs" if self.runs is not None else "",
                 "a new checkpoint" if self.checkpoint else ""]
        return " or ".join(p for p in parts if p)


def kill_when(cmd: list, out: Path, trigger: Trigger, env: dict, stall: float = 900.0
              ) -> tuple[Progress, Progress]:
    """Start the sweep ``cmd`` writing to ``out``, kill -9 its process group when
    ``trigger`` fires; assert the kill landed. Returns the progress at the start
    and at the kill."""
    start = Progress.of(out)
    proc = subprocess.Popen(cmd, env=env, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    last, seen = time.monotonic(), start
    try:
        while True:
            now = Progress.of(out)
            if proc.poll() is not None:
                raise AssertionError(f"the sweep ended (exit {proc.returncode}) before "
                                     f"{trigger.describe()}: at {now}")
            if trigger.fired(now, start):
                os.killpg(proc.pid, signal.SIGKILL)
                break
            if now != seen:
                last, seen = time.monotonic(), now
            elif time.monotonic() - last > stall:
                raise AssertionError(f"no progress in {stall} s at {now}")
            time.sleep(POLL)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    # the sweep was running when the trigger was seen; it died of the kill, not
    # by finishing between the look and the kill
    assert proc.returncode == -signal.SIGKILL, f"exit {proc.returncode}: the kill missed"
    return start, now
