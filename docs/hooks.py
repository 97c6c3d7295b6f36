"""MkDocs hook: the reference pages generated from the code at build time.

A page asks for a generated block with a marker line of its own:

    <!-- granshock:cli -->             every command of the typer app: help, arguments, options
    <!-- granshock:config KIND -->     every key of a pack, shock or sweep config (pydantic models)
    <!-- granshock:config-yaml KIND --> what `granshock config KIND` prints
    <!-- granshock:summary -->         the public summary keys (granshock_cli.summary), with units
    <!-- granshock:presets -->         the presets' values (granshock_cli.config.presets)
    <!-- granshock:figures -->         the report's figures (granshock_cli.report.figures.SPECS)
    <!-- granshock:series -->          a run's time series and units (experiment.recorder.SERIES)
    <!-- granshock:profiles -->        a run's profile fields and units (analysis.profiles.FIELDS)

The blocks are built from the same objects the program uses (the typer app's
click command, the config models through granshock_cli.config.printer,
granshock_cli.summary's key lists with storage.UNITS), so the pages cannot
drift from the code. A public summary key without a meaning in
granshock_cli.summary.MEANINGS fails the build (mkdocs build --strict) and
tests/unit/test_summary.py.
"""

from __future__ import annotations

import inspect
import logging
import re

log = logging.getLogger("mkdocs.plugins.granshock")

MARKER = re.compile(r"^<!-- granshock:([a-z-]+)(?: (\w+))? -->$", re.MULTILINE)


try:
    from mkdocs.exceptions import PluginError as _Base
except ImportError:  # imported outside mkdocs
    _Base = Exception


class DocsError(_Base):
    """A generated page could not be built (fails the build)."""


def on_page_markdown(markdown, page, config, files):
    def replace(match):
        what, arg = match.group(1), match.group(2)
        try:
            return BLOCKS[what](arg) if arg else BLOCKS[what]()
        except KeyError:
            raise DocsError(f"{page.file.src_path}: unknown generated block {what!r}") from None

    return MARKER.sub(replace, markdown)


ROLE = re.compile(r":(?:class|func|mod|meth|attr|data|exc):<code>(~?)([\w.]+)</code>")


def on_post_page(output, page, config):
    """The docstrings' reST roles (:class:`~a.b.C`) as plain code (C, or a.b.C without ~)
    on the pages mkdocstrings renders, and their "Example::" as "Example:"."""
    if "::: " not in (page.markdown or "") and "doc doc-" not in output:
        return output
    def plain(m):
        name = m.group(2).rsplit(".", 1)[-1] if m.group(1) else m.group(2)
        return f"<code>{name}</code>"

    return ROLE.sub(plain, output).replace("Example::", "Example:")


# ---------------------------------------------------------------------------
# helpers


def _cell(text) -> str:
    """Text for a Markdown table cell."""
    return " ".join(str(text).split()).replace("|", "\\|")


def _code(value) -> str:
    return f"`{value}`" if value not in ("", None) else ""


# ---------------------------------------------------------------------------
# the command line


def _param_row(param) -> str:

    if param.param_type_name == "argument":
        name = f"`{param.name.upper()}`"
        kind = "argument" + (" (one or more)" if param.nargs == -1 else "")
    else:
        flags = [*param.opts, *param.secondary_opts]
        name = ", ".join(f"`{f}`" for f in flags)
        kind = "flag" if getattr(param, "is_flag", False) else (
            "option" + (" (repeatable)" if param.multiple else ""))
    type_name = "" if getattr(param, "is_flag", False) else _type_text(param)
    default = param.default
    if getattr(param, "is_flag", False):
        default = "off" if not default else "on"
    elif callable(default) or default is None or default == ():
        default = "required" if param.required else ""
    else:
        default = _code(default)
    help_text = getattr(param, "help", None) or ""
    return f"| {name} | {kind} | {_cell(type_name)} | {_cell(default)} | {_cell(help_text)} |"


def _type_text(param) -> str:
    """What a parameter accepts; typer >= 0.2x describes its parameters by their Python
    annotation (type_descriptor), older typer through click's types."""
    import enum

    td = getattr(param, "type_descriptor", None)
    ann = getattr(td, "annotation", None)
    if ann is not None:
        if isinstance(ann, type) and issubclass(ann, enum.Enum):
            return " | ".join(str(m.value) for m in ann)
        name = getattr(ann, "__name__", str(ann))
        args = getattr(ann, "__args__", ())
        if args:
            name = getattr(args[0], "__name__", str(args[0]))
    else:
        t = getattr(param, "type", None)
        if hasattr(t, "choices"):
            return " | ".join(str(c) for c in t.choices)
        name = getattr(t, "name", str(t))
    low = getattr(param, "min", None)
    if low is None:
        low = getattr(getattr(param, "type", None), "min", None)
    text = {"Path": "path", "path": "path", "int": "integer", "integer": "integer",
            "float": "number", "str": "text", "text": "text"}.get(name, name)
    return text + (f" >= {low}" if low is not None else "")


def _params_table(params) -> str:
    rows = [_param_row(p) for p in params if not getattr(p, "hidden", False)]
    if not rows:
        return ""
    return "\n".join(["| name | kind | accepts | default | meaning |",
                      "|---|---|---|---|---|", *rows])


def _usage(name: str, cmd) -> str:

    parts = [f"granshock {name}"]
    for p in cmd.params:
        if p.param_type_name == "argument":
            parts.append(p.name.upper() + ("..." if p.nargs == -1 else ""))
    parts.append("[OPTIONS]")
    return " ".join(parts)


def cli_block() -> str:
    import typer

    from granshock_cli.cli import app

    group = typer.main.get_command(app)
    out = ["## granshock", "", "```text", "granshock [GLOBAL OPTIONS] COMMAND [ARGS] [OPTIONS]",
           "```", "", inspect.cleandoc(group.help or ""), "", "Global options (before the "
           "command):", "", _params_table(group.params), ""]
    for name, cmd in group.commands.items():
        out += [f"## granshock {name}", "", "```text", _usage(name, cmd), "```", "",
                inspect.cleandoc(cmd.help or ""), "", _params_table(cmd.params), ""]
    return "\n".join(out)


# ---------------------------------------------------------------------------
# configs

UNIT = re.compile(r"\[([A-Za-z*/^0-9 .\-]+)\]")


def _unit(text: str) -> str:
    found = [u for u in UNIT.findall(text) if "," not in u]
    return found[-1] if found else ""


def _yaml_inline(value) -> str:
    from granshock_cli.config.loading import to_yaml

    text = to_yaml(value).removesuffix("\n...\n").strip()
    return " ".join(text.split())


def _config_rows(model, prefix: str, governed: frozenset, rows: list) -> None:
    from pydantic import BaseModel

    from granshock_cli.config import printer

    cls = type(model)
    props = cls.model_json_schema()["properties"]
    for name, field in cls.model_fields.items():
        value = getattr(model, name)
        path = f"{prefix}{name}"
        if isinstance(value, BaseModel):
            doc = printer._section_doc(field, type(value))
            rows.append(f"| **`{path}`** | | | | section: {_cell(doc)} |")
            _config_rows(value, f"{path}.", governed, rows)
            continue
        text = " ".join((field.description or "").split())
        if field.is_required():
            default = "required"
        elif field.default is None:
            default = "null" + (f" (resolves to `{_yaml_inline(value)}` here)"
                                if value is not None else "")
        else:
            default = _code(_yaml_inline(value))
        if path in governed:
            default += " (preset)"
        rows.append(f"| `{path}` | {_cell(default)} | {_cell(printer.allowed(props[name]))} | "
                    f"{_cell(_unit(text))} | {_cell(text)} |")


HEAD = ["| key | default | accepts | unit | meaning |", "|---|---|---|---|---|"]


def config_block(kind: str) -> str:
    from granshock_cli import api
    from granshock_cli.config import printer

    if kind == "sweep":
        from granshock_cli.config import sweep as grid

        rows = list(HEAD)
        props = grid.SweepConfig.model_json_schema()["properties"]
        for name, field in grid.SweepConfig.model_fields.items():
            default = "`{}`" if name in ("base", "axes") else "null"
            text = " ".join((field.description or "").split())
            rows.append(f"| `{name}` | {default} | {_cell(printer.allowed(props[name]))} | | "
                        f"{_cell(text)} |")
        for name, field in grid.Range.model_fields.items():
            rows.append(f"| `axes.KEY.{name}` | | [start, stop, n] | | "
                        f"{_cell(field.description)} |")
        return "\n".join(rows)
    model, _ = api._config_model(kind)
    rows = list(HEAD)
    _config_rows(model, "", printer.preset_keys(), rows)
    return "\n".join(rows)


def config_yaml_block(kind: str) -> str:
    from granshock_cli import api

    text = api.config_text(kind)
    body = "\n".join("    " + line if line else "" for line in text.splitlines())
    return (f'??? example "`granshock config {kind}` prints"\n\n    ```yaml\n'
            + body + "\n    ```\n")


def presets_block() -> str:
    from granshock_cli.config import presets

    keys = sorted({f"{s}.{k}" for knobs in presets.PRESETS.values()
                   for s, vals in knobs.items() for k in vals})
    default = _defaults(keys)
    rows = ["| preset | " + " | ".join(f"`{k}`" for k in keys) + " |",
            "|---|" + "---|" * len(keys)]
    for name, knobs in presets.PRESETS.items():
        vals = []
        for key in keys:
            s, k = key.split(".")
            vals.append(_yaml_inline(knobs.get(s, {}).get(k, default[key])))
        rows.append(f"| `{name}` | " + " | ".join(vals) + " |")
    return "\n".join(rows)


def _defaults(keys) -> dict:
    from granshock_cli.config import ShockConfig, printer

    model = printer.default_config(ShockConfig)
    out = {}
    for key in keys:
        s, k = key.split(".")
        out[key] = getattr(getattr(model, s), k)
    return out


# ---------------------------------------------------------------------------
# summary keys: granshock_cli.summary.MEANINGS, units from storage.UNITS


def _summary_table(keys) -> str:
    from granshock_cli import storage
    from granshock_cli.summary import MEANINGS

    rows = ["| key | unit | meaning |", "|---|---|---|"]
    missing = [k for k in keys if k not in MEANINGS]
    if missing:
        raise DocsError(f"granshock_cli/summary.py MEANINGS: no meaning for the public summary "
                        f"keys {missing}")
    for key in keys:
        unit, meaning = MEANINGS[key]
        unit = storage.UNITS.get(key, unit)
        if unit is None:
            raise DocsError(f"summary key {key}: no unit in storage.UNITS or summary.MEANINGS")
        rows.append(f"| `{key}` | {_cell(unit)} | {_cell(meaning)} |")
    return "\n".join(rows)


def summary_block() -> str:
    from granshock_cli import summary

    return "\n".join([
        "## granshock pack", "", _summary_table(summary.PACK_KEYS), "",
        "## granshock shock and granshock analyze", "", _summary_table(summary.SHOCK_KEYS), "",
        "## granshock sweep", "", _summary_table(summary.SWEEP_KEYS), "",
        "Beside these, when the sweep has enough points for the collapse, the entries of "
        "`collapse.json` it repeats:", "", _summary_table(summary.SWEEP_COLLAPSE_KEYS), ""])


def figures_block() -> str:
    from granshock_cli.report import figures

    rows = ["| file | figure |", "|---|---|"]
    rows += [f"| `{spec.name}.png`, `.pdf` | {_cell(spec.title)} |" for spec in figures.SPECS]
    return "\n".join(rows)


def series_block() -> str:
    from granshock_cli.experiment.recorder import SERIES

    rows = ["| series | unit |", "|---|---|"]
    rows += [f"| `observables/{k}` | {_cell(u)} |" for k, u in SERIES.items()
             if k not in ("step", "time")]
    return "\n".join(rows)


def profiles_block() -> str:
    from granshock_cli.analysis.profiles import FIELDS, FIELDS_3D

    rows = ["| profile | unit | runs |", "|---|---|---|"]
    rows += [f"| `observables/profiles/{k}` | {_cell(u)} | "
             f"{'disks and spheres' if k in FIELDS else 'spheres (3D) only'} |"
             for k, u in FIELDS_3D.items()]
    rows += [f"| `observables/profiles/{k}` | {_cell(u)} | disks (2D) only |"
             for k, u in FIELDS.items() if k not in FIELDS_3D]
    return "\n".join(rows)


BLOCKS = {
    "series": series_block,
    "profiles": profiles_block,
    "figures": figures_block,
    "cli": cli_block,
    "config": config_block,
    "config-yaml": config_yaml_block,
    "summary": summary_block,
    "presets": presets_block,
}
