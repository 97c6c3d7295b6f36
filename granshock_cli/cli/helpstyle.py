"""How ``--help`` shows arguments and options: names a person reads, no type names.

Typer (0.2x) prints a type column (``<bool>`` after every flag, ``<path>``,
``<list[Path]>``, ``<int range> [x>=1]``) and braces around required arguments
in the usage line (``{config}``). Its help renderer reads these from three
methods of its parameter classes; they are replaced here, once, so an option
shows its metavar (FILE, N, KEY.PATH=VALUE) or nothing for a flag, and an
argument its upper-case name. ``tests/integration/test_help_cli.py`` checks
every command's help for the type names, so a typer that renders them another
way fails there.
"""

from __future__ import annotations

from typer import core


def _argument_type(self, ctx):
    return None


def _option_type(self, ctx):
    return self.metavar or None


def _upper_name(self):
    return (self.metavar or self.name or "").upper()


def _usage_name(self):
    name = _upper_name(self) + ("..." if self.nargs != 1 else "")
    return name if self.required else f"[{name}]"


def _argument_name(self):
    return _upper_name(self) + ("..." if self.nargs != 1 else "")


def _no_range(self):
    return None


def apply() -> None:
    core.TyperArgument.display_type_rich = _argument_type
    core.TyperArgument._usage_display_name = _usage_name
    core.TyperArgument._rich_display_name = _argument_name
    core.TyperArgument.display_name_raw = property(_upper_name)
    core.TyperOption.display_type_rich = _option_type
    core.TyperOption._get_number_range_help_str = _no_range
