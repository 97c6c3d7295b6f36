"""Where a run's packing comes from: a file (checked against the config) or the cache."""

from __future__ import annotations

import pytest

from granshock_cli import config as cfgmod
from granshock_cli.errors import InputError
from granshock_cli.experiment import source

CHAIN = {"scene": {"kind": "chain", "n_particles": 30}, "target": {"delta0": 1e-3}}


def shock_cfg(data):
    return cfgmod.validate(cfgmod.ShockConfig, data, "test")


def test_the_cache_builds_once_and_is_keyed_by_the_pack_config(tmp_path):
    notes = []
    p1, path1 = source.resolve(shock_cfg(CHAIN), tmp_path, log=notes.append)
    p2, path2 = source.resolve(shock_cfg(CHAIN), tmp_path, log=notes.append)
    assert path1 == path2 and "building" in notes[0] and "from the cache" in notes[1]
    assert p1.config_hash == p2.config_hash == cfgmod.config_hash(
        shock_cfg(CHAIN).pack_config())
    other = {**CHAIN, "target": {"delta0": 2e-3}}
    _, path3 = source.resolve(shock_cfg(other), tmp_path)
    assert path3 != path1


def test_an_unreadable_cache_entry_is_rebuilt(tmp_path):
    _, path = source.resolve(shock_cfg(CHAIN), tmp_path)
    with open(path, "wb") as f:
        f.write(b"torn")
    notes = []
    packing, again = source.resolve(shock_cfg(CHAIN), tmp_path, log=notes.append)
    assert again == path and packing.n == 30 and "unreadable" in notes[0]


def test_a_packing_file_must_match_the_config_law(tmp_path):
    path = tmp_path / "c.h5"
    source.build_and_write(shock_cfg(CHAIN).pack_config(), path)
    ok, where = source.resolve(shock_cfg({"packing": str(path)}))
    assert where == str(path) and ok.mass_model == "disk"
    with pytest.raises(InputError, match=r"alpha = 3\.0"):
        source.resolve(shock_cfg({"packing": str(path), "contact": {"alpha": 3.0}}))
    with pytest.raises(InputError, match=r"scene\.kind is hexagonal"):
        source.resolve(shock_cfg({"packing": str(path), "scene": {"kind": "hexagonal"}}))


def test_relative_packing_paths_are_taken_from_the_config_folder(tmp_path, monkeypatch):
    (tmp_path / "cfgs").mkdir()
    source.build_and_write(shock_cfg(CHAIN).pack_config(), tmp_path / "cfgs" / "c.h5")
    monkeypatch.chdir(tmp_path)
    packing, where = source.resolve(shock_cfg({"packing": "c.h5"}),
                                    base_dir=tmp_path / "cfgs")
    assert packing.n == 30 and where == str(tmp_path / "cfgs" / "c.h5")
    with pytest.raises(InputError, match=r"c\.h5: packing file not found"):
        source.resolve(shock_cfg({"packing": "c.h5"}))
