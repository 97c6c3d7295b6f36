"""Every key path a config takes, from the models: for ``--set`` completion and the
docs' reference."""

from __future__ import annotations

from pydantic import BaseModel

from granshock_cli.config.loading import section_model
from granshock_cli.config.models import Analysis, PackConfig, ShockConfig

SWEEP_TOP = ("name", "seeds")


def model_key_paths(model: type[BaseModel], prefix: str = "") -> list[str]:
    """The leaf key paths of ``model`` (``scene.n_particles``, ``piston.speed``, ...)."""
    out = []
    for name, field in model.model_fields.items():
        sub = section_model(field.annotation)
        path = f"{prefix}{name}"
        out.extend(model_key_paths(sub, path + ".") if sub is not None else [path])
    return out


def key_paths(kind: str) -> list[str]:
    """The key paths ``--set`` takes for a ``kind`` of config: pack, shock, sweep (its
    base's shock keys, which need no ``base.`` prefix, and its own top-level keys) or
    analysis (what ``granshock analyze`` may change)."""
    if kind == "pack":
        return model_key_paths(PackConfig)
    if kind == "analysis":
        return model_key_paths(Analysis, "analysis.")
    shock = model_key_paths(ShockConfig)
    return shock + list(SWEEP_TOP) if kind == "sweep" else shock
