"""Progress reports from long work (packing, a shock run, a sweep) to whoever shows them.

The pipeline never prints: it calls an optional ``progress(event)`` with a
:class:`Progress` and an optional ``log(message)`` with a line of text. The
command line turns them into rich bars on stderr; a notebook can draw its own.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Progress:
    """One progress report.

    task: "pack", "shock" or "sweep". done, total: work done and expected, in the
    task's unit (FIRE iterations with total None; steps; runs). message: one
    line for a person. values: the numbers behind it (e.g. ``front`` [d] and
    ``rate`` [particle-steps/s] for a shock; the point and its summary for a
    finished sweep run).
    """

    task: str
    done: float
    total: float | None = None
    message: str = ""
    values: dict = field(default_factory=dict)


ProgressFn = Callable[[Progress], None]
LogFn = Callable[[str], None]


def quiet(_message: str) -> None:
    """A ``log`` that drops everything."""


def emitter(progress: ProgressFn | None) -> ProgressFn:
    """``progress`` itself, or a callable that drops every report."""
    return progress if progress is not None else (lambda event: None)
