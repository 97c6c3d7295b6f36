"""Sweep configs and their grids.

A sweep YAML has ``base`` (any pack and shock keys), ``axes`` (key path ->
a list, ``{log: [start, stop, n]}`` or ``{lin: [start, stop, n]}``) and
optional ``seeds`` (values of scene.seed). The grid is the product of the
axes and the seeds; every point is validated as a shock config before
anything runs, and errors name the axis or the point.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from granshock_cli import config as cfgmod
from granshock_cli.config import printer
from granshock_cli.errors import InputError


class Range(BaseModel):
    """Values of an axis spaced evenly (lin) or in ratio (log) from start to stop."""

    model_config = ConfigDict(extra="forbid")
    log: tuple[float, float, int] | None = Field(
        None, description="[start, stop, n]: n values from start to stop, evenly in log")
    lin: tuple[float, float, int] | None = Field(
        None, description="[start, stop, n]: n values from start to stop, evenly spaced")

    def values(self) -> list[float]:
        if (self.log is None) == (self.lin is None):
            raise ValueError("give exactly one of log: [start, stop, n] or lin: [start, stop, n]")
        a, b, n = self.log if self.log is not None else self.lin
        if n < 1:
            raise ValueError("n must be >= 1")
        if self.log is not None:
            if a <= 0 or b <= 0:
                raise ValueError("log ranges need positive ends")
            return [float(v) for v in np.geomspace(a, b, n)]
        return [float(v) for v in np.linspace(a, b, n)]


class SweepConfig(BaseModel):
    """A sweep config (granshock sweep): a grid of shock runs, the product of the axes
    and the seeds, each point the base with its axis values set."""

    model_config = ConfigDict(extra="forbid")
    base: dict[str, Any] = Field(
        default_factory=dict, description="the shock config every point shares: any key "
        "of a shock config, each printed with its meaning and unit by `granshock config "
        "shock`; keys left out take their defaults, and the axes and seeds are set on top")
    axes: dict[str, list[Any] | Range] = Field(
        default_factory=dict, description="key path -> its values: a list, {log: [start, "
        "stop, n]} or {lin: [start, stop, n]}, e.g. target.delta0: {log: [1.0e-4, 1.0e-2, "
        "3]}; piston.speed_ratio (u_P / u_P*) may stand in for piston.speed; no axes: one "
        "run")
    seeds: list[int] | None = Field(
        None, description="values of scene.seed: every point is run once per seed, each "
        "on its own packing")
    name: str | None = Field(
        None, description="the sweep's name, and its default output folder results/NAME "
        "(default: the file's stem)")

    @field_validator("axes")
    @classmethod
    def _axes(cls, axes):
        for key, spec in axes.items():
            if not all(part.isidentifier() for part in key.split(".")):
                raise ValueError(f"{key}: not a key path")
            try:
                vals = spec.values() if isinstance(spec, Range) else spec
            except ValueError as exc:  # the Range's own check, named by its axis
                raise ValueError(f"{key}: {exc}") from None
            if len(vals) == 0:
                raise ValueError(f"{key}: an axis needs at least one value")
        return axes


@dataclass(frozen=True)
class Point:
    """One run of the grid: its overrides, its validated config and its ids."""

    index: int
    values: dict  # axis key -> value (and "scene.seed" when seeds are given)
    config: cfgmod.ShockConfig
    run_id: str  # content hash of the resolved shock config
    pack_id: str  # content hash of the resolved pack part

    @property
    def cfg_packing_file(self) -> str | None:
        return self.config.packing


def axis_values(sweep: SweepConfig) -> dict[str, list]:
    return {k: (v.values() if isinstance(v, Range) else list(v)) for k, v in sweep.axes.items()}


def expand(sweep: SweepConfig, source: str = "sweep") -> list[Point]:
    """Every grid point, validated. Raises :class:`InputError` naming the point."""
    axes = axis_values(sweep)
    if sweep.seeds is not None:
        if "scene.seed" in axes:
            raise InputError(f"{source}: seeds and an axis scene.seed cannot both be given")
        axes["scene.seed"] = list(sweep.seeds)
    keys = list(axes)
    points = []
    combos = itertools.product(*(axes[k] for k in keys)) if keys else [()]
    for i, combo in enumerate(combos):
        values = dict(zip(keys, combo, strict=True))
        sets = [f"{k}={cfgmod.to_yaml(v).strip()}" if not isinstance(v, str) else f"{k}={v}"
                for k, v in values.items()]
        where = ", ".join(f"{k}={v}" for k, v in values.items()) or "the base"
        # an axis of speed_ratio over a base that gives speed replaces it: the grid
        # says so for every point
        data = cfgmod.apply_overrides(sweep.base, sets, replace_exclusive=True)
        try:
            cfg = cfgmod.validate(cfgmod.ShockConfig, data, f"{source} point {i} ({where})")
        except InputError as exc:
            raise InputError(str(exc)) from None
        if cfg.packing is None:
            pack_id = cfgmod.config_hash(cfg.pack_config())
        else:
            pack_id = cfgmod.content_hash({"file": cfg.packing})
        points.append(Point(i, values, cfg, cfgmod.config_hash(cfg), pack_id))
    ids = [p.run_id for p in points]
    if len(set(ids)) != len(ids):
        raise InputError(f"{source}: two grid points give the same config (repeated axis value?)")
    return points


def from_data(data: dict, overrides=None, source: str = "sweep") -> SweepConfig:
    """Validate sweep data; ``--set`` overrides apply to its base (``base.`` optional)."""
    fixed = []
    for item in overrides or []:
        key = item.split("=", 1)[0]
        fixed.append(item if key.split(".")[0] in ("base", "axes", "seeds", "name")
                     else "base." + item)
    data = cfgmod.apply_overrides(data, fixed)
    return cfgmod.validate(SweepConfig, data, source)


def example() -> SweepConfig:
    """The sweep ``granshock config sweep`` prints: the defaults, with the one key a
    base needs (scene.kind, the only key without a default)."""
    return SweepConfig(base={"scene": {"kind": "disordered"}})


KEY_PATH = r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$"


def _optional(node):
    """A schema with every ``required`` list removed (recursively)."""
    if isinstance(node, dict):
        return {k: _optional(v) for k, v in node.items() if k != "required"}
    if isinstance(node, list):
        return [_optional(v) for v in node]
    return node


def json_schema() -> dict:
    """The sweep config's JSON Schema, with ``base`` checked as a shock config (its
    keys, types and ranges) whose keys may all be left out: the axes complete it."""
    shock = printer.json_schema(cfgmod.ShockConfig, "granshock shock config")
    out = printer.json_schema(SweepConfig, "granshock sweep config")
    defs = {**_optional(shock.pop("$defs")), **out.pop("$defs", {})}
    base = out["properties"]["base"]
    shock_props = {k: v for k, v in _optional(shock).items() if k not in ("$schema", "title")}
    out["properties"]["base"] = {**shock_props, "description": base["description"],
                                 "default": {}}
    out["properties"]["axes"]["propertyNames"] = {"pattern": KEY_PATH}
    return {**out, "$defs": defs}


def load(path, overrides=None) -> SweepConfig:
    """Read a sweep YAML (see :func:`from_data`)."""
    return from_data(cfgmod.read_yaml(path), overrides, str(path))
