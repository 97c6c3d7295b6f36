"""Reading configs: the safe YAML loader, ``--set`` overrides, validation with errors
that name the key path, the resolved form and its content hash."""

from __future__ import annotations

import difflib
import hashlib
import json
import re
import typing
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ValidationError

from granshock_cli.errors import InputError


class _SafeLoader(yaml.SafeLoader):
    """Safe loader; duplicate keys are an error rather than silently overwritten."""


def _construct_mapping(loader, node, deep=False):
    loader.flatten_mapping(node)
    out = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in out:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r}", key_node.start_mark
            )
        out[key] = loader.construct_object(value_node, deep=deep)
    return out


_SafeLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
# YAML 1.1 (PyYAML) reads 1e-3 as a string; physicists write it everywhere, so
# floats follow YAML 1.2: an exponent without a decimal point is a float too.
_SafeLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+][0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def parse_yaml(text: str, source: str) -> Any:
    try:
        return yaml.load(text, Loader=_SafeLoader)
    except yaml.YAMLError as exc:
        raise InputError(f"{source}: not valid YAML (only plain data is accepted): {exc}") from exc


HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def read_yaml(path: str | Path) -> dict:
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{p}: is a directory, not a config file (YAML)")
    if not p.is_file():
        raise InputError(f"{p}: config file not found")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise InputError(f"{p}: cannot read config: {exc.strerror}") from None
    if raw.startswith(HDF5_SIGNATURE):
        raise InputError(f"{p}: an HDF5 file (a granshock packing or run?), not a YAML "
                         "config; a run file goes to granshock analyze, report, export or "
                         "info, a packing to a shock config's packing: key")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(f"{p}: binary data, not a YAML config (text)") from None
    data = parse_yaml(text, str(p))
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise InputError(f"{p}: the config must be a mapping of sections")
    return data


# Keys of which a config gives one: an override of one replaces the other.
EXCLUSIVE = {
    "target.delta0": "target.pressure", "target.pressure": "target.delta0",
    "piston.speed": "piston.speed_ratio", "piston.speed_ratio": "piston.speed",
}


def apply_overrides(data: dict, overrides: list[str] | None,
                    replace_exclusive: bool = False) -> dict:
    """Apply ``key.path=value`` overrides (value parsed as YAML) to a nested dict.

    Setting one of a pair of exclusive keys (:data:`EXCLUSIVE`) while ``data``
    gives the other is refused, as a config giving both is: the user says which
    one goes (``--set piston.speed_ratio=null``). ``replace_exclusive``: drop the
    other instead (a sweep's axis over a base that gives its alternative).
    """
    data = json.loads(json.dumps(data))  # deep copy of plain data
    for item in overrides or []:
        if "=" not in item:
            raise InputError(f"--set {item!r}: expected key.path=value")
        path, raw = item.split("=", 1)
        keys = [k.strip() for k in path.strip().split(".")]
        if not all(keys):
            raise InputError(f"--set {item!r}: empty key in {path!r}")
        value = parse_yaml(raw, f"--set {path}")
        node = data
        for depth, key in enumerate(keys[:-1]):
            nxt = node.setdefault(key, {})
            if not isinstance(nxt, dict):
                where = ".".join(keys[: depth + 1])
                raise InputError(f"--set {path}: {where} is a value, not a section")
            node = nxt
        node[keys[-1]] = value
        other = EXCLUSIVE.get(".".join(keys[-2:]))
        if other is not None and value is not None:
            name = other.split(".")[1]
            if replace_exclusive or node.get(name) is None:
                node.pop(name, None)
            elif not any(o.split("=", 1)[0].strip().endswith(other) for o in overrides):
                raise InputError(
                    f"--set {path}: the config gives {other} = {node[name]!r}, and only one "
                    f"of the two may be given; add --set {other}=null to replace it")
    return data


# pydantic names the branches of a union in the error location ("constrained-float",
# "literal['auto']", "int"): they are not config keys
_TYPE_TAGS = {"float", "int", "str", "bool", "none", "dict", "list"}


def _key_path(loc) -> str:
    parts = [str(p) for p in loc]
    return ".".join(p for p in parts if p.isidentifier() and p not in _TYPE_TAGS)


def _message(err: dict) -> tuple[str, str]:
    """(key path, message) of one pydantic error, in the config's own words."""
    loc = _key_path(err["loc"])
    msg = err["msg"]
    if err["type"] == "value_error":
        # our validators say "key: message"; fold the key into the path
        msg = msg.removeprefix("Value error, ")
        key, sep, rest = msg.partition(": ")
        if sep and all(part.isidentifier() for part in key.split(".")):
            loc, msg = (f"{loc}.{key}" if loc else key), rest
    elif err["type"] == "extra_forbidden":
        msg = "unknown key"
    elif err["type"] == "missing":
        msg = "required key is missing"
    return loc or "(top level)", msg


def section_model(ann):
    """The config model inside an annotation (``Piston``, ``Piston | None``), or None."""
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return ann
    for arg in typing.get_args(ann):
        found = section_model(arg)
        if found is not None:
            return found
    return None


def section_keys(model: type[BaseModel], parts: list[str]) -> list[str] | None:
    """The keys of the section at key path ``parts`` of ``model`` (None: not a section)."""
    cls = model
    for part in parts:
        field = cls.model_fields.get(part)
        cls = section_model(field.annotation) if field is not None else None
        if cls is None:
            return None
    return list(cls.model_fields)


def suggestion(model: type[BaseModel] | None, loc: str) -> str:
    """For an unknown key: the nearest valid key of its section, or the keys it takes."""
    if model is None:
        return ""
    *parent, name = loc.split(".")
    keys = section_keys(model, parent)
    if not keys:
        return ""
    where = ".".join(parent)
    near = difflib.get_close_matches(name, keys, n=1, cutoff=0.6)
    if near:
        return f" (did you mean {where + '.' if where else ''}{near[0]}?)"
    return f"; {where or 'a config'} takes " + ", ".join(keys)


def format_validation_error(exc: ValidationError, source: str,
                            model: type[BaseModel] | None = None) -> str:
    """One line per offending key, ``source: key.path: message``; the branches of a
    union (a number or 'auto') are joined into one line with the value given; an
    unknown key is told the nearest valid one of ``model``."""
    by_key: dict[str, list[str]] = {}
    given: dict[str, object] = {}
    for err in exc.errors():
        loc, msg = _message(err)
        if err["type"] == "extra_forbidden":
            msg += suggestion(model, loc)
        by_key.setdefault(loc, [])
        if msg not in by_key[loc]:
            by_key[loc].append(msg)
        if len(err["loc"]) > len(loc.split(".")):
            given[loc] = err.get("input")
    lines = []
    for loc, msgs in by_key.items():
        if len(msgs) > 1:
            alts = [m.removeprefix("Input should be ") for m in msgs]
            text = "should be " + " or ".join(alts) + f" (got {given.get(loc)!r})"
        else:
            text = msgs[0]
        lines.append(f"{source}: {loc}: {text}")
    return "\n".join(lines)


def validate(model: type[BaseModel], data: dict, source: str):
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise InputError(format_validation_error(exc, source, model)) from None


def load(model: type[BaseModel], path: str | Path, overrides: list[str] | None = None):
    """Read, override and validate a config file; raises :class:`InputError`."""
    data = apply_overrides(read_yaml(path), overrides)
    return validate(model, data, str(path))


def coerce(model: type[BaseModel], config, overrides: list[str] | None = None):
    """A config given as a YAML path, a plain dict or a ``model`` instance, validated
    with ``overrides`` applied. Returns (config, the directory relative paths in it
    are taken from: a file's directory, else None)."""
    if isinstance(config, (str, Path)):
        return load(model, config, overrides), Path(config).parent
    if isinstance(config, model):
        if not overrides:
            return config, None
        # a resolved model has defaults filled in (piston.speed 1e-3 when neither speed
        # was given): an override of the alternative replaces what nobody chose
        data = apply_overrides(resolved(config), overrides, replace_exclusive=True)
        return validate(model, data, "config"), None
    if not isinstance(config, dict):
        raise InputError(f"config: expected a path, a mapping or a {model.__name__}, got "
                         f"{type(config).__name__}")
    return validate(model, apply_overrides(config, overrides), "config"), None


def resolved(cfg: BaseModel) -> dict:
    """The fully resolved config as plain data (defaults filled in)."""
    return cfg.model_dump(mode="json")


def content_hash(data: Any) -> str:
    """Stable hash of plain data: sha256 of canonical JSON, 16 hex digits."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


# Keys of a resolved config that do not change what a run computes: a preset is
# fully represented by the values it filled in, so it is not part of identity.
NOT_IDENTITY = ("preset",)


def config_hash(cfg: BaseModel | dict) -> str:
    """The identity of a config (a model or its resolved dict): the content hash of
    the resolved form without :data:`NOT_IDENTITY`. Run ids, packing cache keys and
    checkpoints use it, so ``preset: default`` hashes like no preset at all."""
    data = resolved(cfg) if isinstance(cfg, BaseModel) else cfg
    return content_hash({k: v for k, v in data.items() if k not in NOT_IDENTITY})


def to_yaml(data: Any) -> str:
    return yaml.safe_dump(data, sort_keys=False, default_flow_style=False)
