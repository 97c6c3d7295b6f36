"""Where a shock run's packing comes from: a file, or built and cached by hash.

:func:`build_and_write` is the one way a packing is made and stored: the
``pack`` command, the packing cache of ``shock`` and the sweep's packing tasks
all call it.
"""

from __future__ import annotations

import os
from pathlib import Path

from granshock_cli import config as cfgmod
from granshock_cli import provenance, storage
from granshock_cli.errors import InputError
from granshock_cli.scenes import Packing, build


def default_cache_dir() -> Path:
    env = os.environ.get("GRANSHOCK_CACHE")
    if env:
        return Path(env)
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "granshock"


def build_and_write(cfg: cfgmod.PackConfig, path: Path, log=None, progress=None,
                    threads: int | None = None) -> Packing:
    """Build the packing of ``cfg`` (stamped with its config) and write it to ``path``.

    ``progress(stage, iteration, fire_result)`` reports FIRE; ``threads`` goes into
    the file's provenance (None: the current Numba thread count).
    """
    packing = build(cfg, log=log, progress=progress)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    storage.write_packing(path, packing, provenance.record(threads))
    return packing


def _check_matches(packing: Packing, cfg: cfgmod.ShockConfig, path: str) -> None:
    """Sections given beside ``packing:`` must agree with the file."""
    if cfg.scene is not None and cfg.scene.kind != packing.kind:
        raise InputError(
            f"{path}: a {packing.kind} packing, but the config's scene.kind is {cfg.scene.kind}"
        )
    if cfg.contact is not None:
        law = packing.law
        mine = (cfg.contact.alpha, cfg.contact.prefactor)
        if mine != (law.alpha, law.prefactor) or (
            law.prefactor == "constant" and cfg.contact.eps != law.eps
        ):
            raise InputError(
                f"{path}: packed with alpha = {law.alpha}, prefactor = {law.prefactor}, but "
                f"the config's contact section says alpha = {mine[0]}, prefactor = {mine[1]} "
                "(a packing is force-balanced only under its own law)"
            )


def packing_cache_path(cache_dir: Path, pack_hash: str) -> Path:
    return Path(cache_dir) / "packings" / f"{pack_hash}.h5"


def packing_file(cfg: cfgmod.ShockConfig, base_dir: Path | None = None) -> Path:
    """The file named by ``packing:`` (relative to ``base_dir``, the config's directory,
    when it is not found as given)."""
    path = Path(cfg.packing)
    if not path.is_absolute() and base_dir is not None and not path.exists():
        path = base_dir / path
    if not path.exists():
        raise InputError(f"{cfg.packing}: packing file not found (config key packing)")
    return path


def resolve(cfg: cfgmod.ShockConfig, cache_dir: Path | None = None, log=None,
            progress=None, base_dir: Path | None = None) -> tuple[Packing, str]:
    """The packing of a shock config and where it lives (a path).

    A ``packing:`` file is read and checked against the config's own sections.
    Otherwise the pack sections are hashed and the packing is read from the
    cache, or built and stored there.
    """
    log = log or (lambda msg: None)
    if cfg.packing is not None:
        path = packing_file(cfg, base_dir)
        packing = storage.read_packing(path)
        _check_matches(packing, cfg, str(path))
        return packing, str(path)
    pack_cfg = cfg.pack_config()
    pack_hash = cfgmod.config_hash(pack_cfg)
    cached = packing_cache_path(cache_dir or default_cache_dir(), pack_hash)
    if cached.exists():
        try:
            packing = storage.read_packing(cached)
            log(f"packing {pack_hash} from the cache ({cached})")
            return packing, str(cached)
        except InputError:
            log(f"cached packing {cached} is unreadable; rebuilding it")
    log(f"building packing {pack_hash} ({pack_cfg.scene.kind}, N = {pack_cfg.scene.n_particles})")
    packing = build_and_write(pack_cfg, cached, log=log, progress=progress)
    return packing, str(cached)
