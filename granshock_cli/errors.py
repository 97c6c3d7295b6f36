"""Errors that the command line turns into exit codes (docs/reference/cli.md)."""

from __future__ import annotations


class InputError(Exception):
    """Bad input: a config, a file or an argument. Exit code 2.

    The message names the offending key path or file.
    """

    exit_code = 2


class RunFailure(Exception):
    """A run that failed (diverged, did not converge). Exit code 1.

    ``hint`` says what to change.
    """

    exit_code = 1

    def __init__(self, message: str, hint: str = ""):
        super().__init__(message)
        self.hint = hint

    def __str__(self) -> str:
        base = super().__str__()
        return f"{base}\n  what to change: {self.hint}" if self.hint else base
