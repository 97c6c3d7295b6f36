"""SIGINT and SIGTERM as exceptions raised where the state is consistent.

``with handled():`` (the command line wraps every command in it) turns both
signals into :class:`Interrupted`, raised at once, so atomic writes clean up
and nothing half-written is left. Inside ``with deferred():`` a signal is only
noted; the code inside (the run loop) asks :func:`pending` at a point where
its state is whole (after a record), writes a checkpoint and raises itself.
"""

from __future__ import annotations

import contextlib
import signal
import threading

SIGNALS = (signal.SIGINT, signal.SIGTERM)
_state = {"pending": None, "deferring": 0}


class Interrupted(BaseException):
    """The process was asked to stop (BaseException: no ``except Exception`` eats it).

    exit_code: 128 + the signal number (130 for SIGINT, 143 for SIGTERM).
    """

    def __init__(self, signum: int, message: str = ""):
        super().__init__(message or f"interrupted by {signal.Signals(signum).name}")
        self.signum = signum
        self.exit_code = 128 + signum


def _handler(signum, frame):
    if _state["deferring"]:
        _state["pending"] = signum
        return
    raise Interrupted(signum)


def install() -> None:
    """Turn SIGINT and SIGTERM into :class:`Interrupted` for this process (a worker's
    initialiser calls it; only the main thread can)."""
    if threading.current_thread() is threading.main_thread():
        for sig in SIGNALS:
            signal.signal(sig, _handler)


@contextlib.contextmanager
def handled():
    """Within the block, SIGINT and SIGTERM raise :class:`Interrupted`."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.getsignal(sig) for sig in SIGNALS}
    install()
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


@contextlib.contextmanager
def deferred():
    """Within the block a signal is noted, not raised (see :func:`pending`)."""
    _state["deferring"] += 1
    try:
        yield
    finally:
        _state["deferring"] -= 1


def pending() -> int | None:
    """The signal noted inside :func:`deferred`, if any (it stays noted)."""
    return _state["pending"]


def clear() -> None:
    _state["pending"] = None
