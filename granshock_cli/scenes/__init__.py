"""Scene builders for ``granshock pack`` (docs/packing.md)."""

from __future__ import annotations

from granshock_cli import config as cfgmod
from granshock_cli.config import PackConfig
from granshock_cli.errors import InputError
from granshock_cli.scenes.crystal import build_chain, build_fcc, build_hexagonal
from granshock_cli.scenes.disordered import build as build_disordered
from granshock_cli.scenes.geometry import height_refusal
from granshock_cli.scenes.packing import Packing

BUILDERS = {"disordered": build_disordered, "hexagonal": build_hexagonal, "chain": build_chain,
            "fcc": build_fcc}


def build(cfg: PackConfig, log=None, progress=None) -> Packing:
    """Build the packing a pack config describes, stamped with that config.

    The stamp (the resolved config, its content hash and the mass model) is what
    a packing file records, what the packing cache is keyed by, and what a shock
    plan reads the grains' mass model from. A box too low for the neighbour list
    is refused (InputError) before anything is built.
    """
    why = height_refusal(cfg)
    if why is not None:
        raise InputError(why)
    packing = BUILDERS[cfg.scene.kind](cfg, log=log, progress=progress)
    packing.config = cfgmod.resolved(cfg)
    packing.config_hash = cfgmod.config_hash(packing.config)
    packing.mass_model = cfg.contact.mass
    return packing


__all__ = ["Packing", "build"]
