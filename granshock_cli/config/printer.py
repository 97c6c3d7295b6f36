"""Configs that explain themselves: a config model printed as YAML with every
key's meaning, unit and allowed values as comments, and its JSON Schema.

Both are generated from the pydantic models (the field descriptions, the
constraints), so the printed documentation cannot drift from the code that
validates. ``granshock config pack|shock|sweep`` prints them.

A printed config loads back to the config it was printed from, and each key
can be edited in place:

* a key whose default is null is printed as null, with the value null stands
  for where it follows from other keys (``target.delta0`` is 1e-3 unless
  ``pressure`` is given, ``scene.polydispersity`` depends on the kind): written
  out as a number it would conflict with the other key once that is set;
* a key a preset governs (``integration.dt_factor``, ...) is printed commented
  out with the value it takes: written out, it would win over a
  ``preset: fast`` set later.
"""

from __future__ import annotations

import textwrap
from typing import Any

from pydantic import BaseModel
from pydantic.fields import FieldInfo

from granshock_cli.config import presets
from granshock_cli.config.loading import to_yaml

WIDTH = 88  # of the comment lines
INDENT = "  "
# the JSON Schema dialect pydantic's schemas follow
DIALECT = "https://json-schema.org/draft/2020-12/schema"


def preset_keys() -> frozenset[str]:
    """Key paths (``section.key``) that some preset fills in."""
    return frozenset(f"{section}.{key}" for knobs in presets.PRESETS.values()
                     for section, values in knobs.items() for key in values)


def _num(v: float) -> str:
    return str(int(v)) if float(v).is_integer() and abs(v) < 1e9 else f"{v:g}"


_BOUNDS = (("exclusiveMinimum", ">"), ("minimum", ">="), ("exclusiveMaximum", "<"),
           ("maximum", "<="))
_WORDS = {"boolean": "true | false", "string": "text", "array": "a list",
          "object": "a mapping"}


def _branch(b: dict) -> str | None:
    """One alternative of a key's schema in words; None for null (shown as "null")."""
    if "enum" in b:
        return " | ".join(str(v) for v in b["enum"])
    if "const" in b:
        return str(b["const"])
    kind = b.get("type")
    if kind == "null" or kind is None:
        return None
    if kind in ("number", "integer"):
        bounds = [f"{op} {_num(b[key])}" for key, op in _BOUNDS if key in b]
        word = "an integer" if kind == "integer" else "a number"
        return word + (" " + ", ".join(bounds) if bounds else "")
    return _WORDS.get(kind, kind)


def allowed(prop: dict) -> str:
    """What a key accepts, from its JSON Schema: "a number > 0 or auto"."""
    words = [w for w in (_branch(b) for b in prop.get("anyOf", [prop])) if w]
    return " or ".join(words)


def _comment(text: str, indent: str) -> list[str]:
    return textwrap.wrap(text, WIDTH - len(indent), initial_indent=f"{indent}# ",
                         subsequent_indent=f"{indent}# ", break_on_hyphens=False)


def _section_doc(field: FieldInfo, cls: type[BaseModel]) -> str:
    doc = field.description or (cls.__doc__ or "").strip().split("\n\n")[0]
    return " ".join(doc.split())


def _value_lines(name: str, value: Any, indent: str, commented: bool) -> list[str]:
    text = to_yaml({name: value}).rstrip("\n").splitlines()
    mark = "# " if commented else ""
    return [f"{indent}{mark}{line}" for line in text]


def _note(field: FieldInfo, value, path: str, governed: frozenset[str]) -> tuple[str, bool]:
    """(what the comment adds about the printed value, whether the key is commented out)."""
    if path in governed:
        return "the preset's value; uncomment to fix it", True
    if not field.is_required() and field.default is None:
        if value is None:
            return "null: not set", False
        return f"null: the default, which follows from other keys: {_plain(value)} here", False
    return "", False


def _plain(value) -> str:
    return to_yaml(value).removesuffix("\n...\n").strip()


def _fields(model: BaseModel, indent: str, prefix: str, governed: frozenset[str]) -> list[str]:
    """The lines of one model's keys (sections recursively), each after its comment."""
    cls = type(model)
    props = cls.model_json_schema()["properties"]
    lines: list[str] = []
    for name, field in cls.model_fields.items():
        value = getattr(model, name)
        path = f"{prefix}{name}"
        if isinstance(value, BaseModel):
            if not indent:
                lines.append("")
            lines += _comment(_section_doc(field, type(value)), indent)
            inner = _fields(value, indent + INDENT, f"{path}.", governed)
            # a section whose keys are all commented out is an empty mapping, not null
            empty = all(line.lstrip().startswith("#") for line in inner)
            lines += [f"{indent}{name}:" + (" {}" if empty else ""), *inner]
            continue
        text = " ".join((field.description or "").split())
        kinds = allowed(props[name])
        required = "; required (no default)" if field.is_required() else ""
        note, commented = _note(field, value, path, governed)
        lines += _comment(f"{text}; accepts {kinds}{required}" + (f" ({note})" if note else ""),
                          indent)
        shown = None if field.default is None and not field.is_required() else value
        lines += _value_lines(name, shown, indent, commented)
    return lines


HEADER = """granshock {kind} config: every key with its default, its meaning and unit
({command}), generated from the config models that validate it. Units: lengths in mean
grain diameters d, time t = d sqrt(rho / E*), velocities d/t, pressure and stress E*.

A null is a key not given: its value follows from other keys (said beside it). Keys
printed commented out take the preset's value: uncomment one to fix it.

Editors with a YAML language server check and complete the keys with the schema: write
it with {command} --schema > {kind}.schema.json and start the config with the comment
"# yaml-language-server: $schema={kind}.schema.json"."""


def header(kind: str) -> str:
    """The opening comment of a printed ``kind`` (pack, shock, sweep) config."""
    return HEADER.format(kind=kind, command=f"granshock config {kind}")


def commented_yaml(model: BaseModel, header: str) -> str:
    """``model`` as YAML, every key after a comment with its meaning, unit and the
    values it accepts; ``header`` (plain text) is printed first as comment lines."""
    lines = [line for para in header.strip().split("\n\n") for line in [*_comment(para, ""), "#"]]
    lines = [*lines[:-1], "", *_fields(model, "", "", preset_keys())]
    return "\n".join(lines).rstrip() + "\n"


def default_config(cls: type[BaseModel]) -> BaseModel:
    """The defaults of a pack or shock config, with the one key that has none
    (scene.kind) set to disordered."""
    return cls.model_validate({"scene": {"kind": "disordered"}})


def missing_descriptions(cls: type[BaseModel], prefix: str = "") -> list[str]:
    """Key paths of ``cls`` (sections recursively) without a description: each key
    must say what it means, or the printed config cannot."""
    out = []
    for name, field in cls.model_fields.items():
        section = _section_class(field)
        if section is not None:
            if not _section_doc(field, section):
                out.append(f"{prefix}{name}")
            out += missing_descriptions(section, f"{prefix}{name}.")
        elif not field.description:
            out.append(f"{prefix}{name}")
    return out


def _section_class(field: FieldInfo) -> type[BaseModel] | None:
    args = getattr(field.annotation, "__args__", (field.annotation,))
    for arg in args:
        if isinstance(arg, type) and issubclass(arg, BaseModel):
            return arg
    return None


def json_schema(cls: type[BaseModel], title: str) -> dict:
    """The JSON Schema of a config model (draft 2020-12), for editors and validators."""
    schema = cls.model_json_schema()
    return {"$schema": DIALECT, **schema, "title": title}
