"""Configs: pydantic models (:mod:`.models`), YAML loading, ``--set`` overrides and
content hashes (:mod:`.loading`).

Every key has a default except ``scene.kind``. Unknown keys are errors, and
every error names its key path. YAML is read with the safe loader only.
"""

from granshock_cli.config.loading import (
    EXCLUSIVE,
    apply_overrides,
    coerce,
    config_hash,
    content_hash,
    format_validation_error,
    load,
    parse_yaml,
    read_yaml,
    resolved,
    to_yaml,
    validate,
)
from granshock_cli.config.models import (
    PACK_SECTIONS,
    SHOCK_SECTIONS,
    Activation,
    Analysis,
    Checkpoint,
    Contact,
    Dissipation,
    Integration,
    Minimize,
    Neighbors,
    PackConfig,
    Piston,
    Record,
    Scene,
    Section,
    ShockConfig,
    Target,
)
from granshock_cli.config.presets import PRESETS

__all__ = [
    "EXCLUSIVE", "PACK_SECTIONS", "PRESETS", "SHOCK_SECTIONS", "Activation", "Analysis",
    "Checkpoint", "Contact", "Dissipation", "Integration", "Minimize", "Neighbors",
    "PackConfig", "Piston", "Record", "Scene", "Section", "ShockConfig", "Target",
    "apply_overrides", "coerce", "config_hash", "content_hash", "format_validation_error",
    "load", "parse_yaml", "read_yaml", "resolved", "to_yaml", "validate",
]
