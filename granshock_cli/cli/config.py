"""``granshock config``: the complete default config of a command, each key explained."""

from __future__ import annotations

import enum
import json
import sys
from typing import Annotated

import typer

from granshock_cli.cli.common import handle_errors


class Kind(enum.StrEnum):
    pack = "pack"
    shock = "shock"
    sweep = "sweep"


@handle_errors
def config(
    kind: Annotated[Kind, typer.Argument(metavar="KIND", help="Which config: pack, shock or "
                                                              "sweep.")],
    schema: Annotated[bool, typer.Option(
        "--schema", help="Print the config's JSON Schema instead, for editors with a YAML "
        "language server (they check and complete the keys).")] = False,
) -> None:
    """Print the complete default config as YAML, each key's meaning and unit above it.

    The comments are generated from the config models that validate a config, so they
    cannot drift from the code; the printed config loads back unchanged. A null is a
    key not given (its value follows from other keys); keys printed commented out take
    the preset's value. A sweep's base holds shock keys: granshock config shock
    documents them.

    Example:

        granshock config shock > my_shock.yaml
        granshock config shock --schema > shock.schema.json
    """
    from granshock_cli import api

    if schema:
        sys.stdout.write(json.dumps(api.config_schema(kind.value), indent=2) + "\n")
    else:
        sys.stdout.write(api.config_text(kind.value))
