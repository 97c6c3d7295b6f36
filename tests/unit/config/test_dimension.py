"""scene.dimension: the 3D keys, the values that follow from it, the refusals, and
the hashes of 2D configs, which must not change (they name cached packings and files)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from granshock_cli import config as cfgmod
from granshock_cli.errors import InputError

CONFIGS = Path(__file__).resolve().parents[3] / "configs"

# config_hash of the configs as committed, computed on the tree before scene.dimension
# existed (PYTHONPATH=main, commit 723ec3b): adding the key must leave them alone.
HASHES_BEFORE = {
    "pack_disordered": "1417b3a3d2bcf12f", "pack_hexagonal": "402e53709cf8ed3d",
    "pack_chain": "b47cd212c6b88a43", "shock": "ba015802e14a165d",
    "shock_movie": "db374d0a7fac86dc",
}


def pack(**sections):
    return cfgmod.validate(cfgmod.PackConfig, sections, "test")


@pytest.mark.parametrize("name", sorted(HASHES_BEFORE))
def test_2d_config_hashes_are_unchanged(name):
    model = cfgmod.PackConfig if name.startswith("pack") else cfgmod.ShockConfig
    cfg = cfgmod.load(model, CONFIGS / f"{name}.yaml")
    assert cfgmod.config_hash(cfg) == HASHES_BEFORE[name]
    assert "dimension" not in cfgmod.resolved(cfg)["scene"]


def test_a_changed_2d_config_changes_its_hash():
    """The check above can fail: any change to the resolved form moves the hash."""
    cfg = cfgmod.load(cfgmod.PackConfig, CONFIGS / "pack_disordered.yaml",
                      ["scene.seed=2"])
    assert cfgmod.config_hash(cfg) != HASHES_BEFORE["pack_disordered"]


def test_explicit_dimension_2_hashes_like_none():
    a = pack(scene={"kind": "disordered"})
    b = pack(scene={"kind": "disordered", "dimension": 2})
    assert cfgmod.config_hash(a) == cfgmod.config_hash(b)
    assert a.contact.mass == "disk" and a.minimize.newton


def test_3d_resolves_sphere_masses_and_fire_alone():
    cfg = pack(scene={"kind": "disordered", "dimension": 3})
    data = cfgmod.resolved(cfg)
    assert data["scene"]["dimension"] == 3
    assert data["contact"]["mass"] == "sphere"
    assert data["minimize"]["newton"] is False
    # Newton's finish works in 3D too, when asked for
    on = pack(scene={"kind": "disordered", "dimension": 3}, minimize={"newton": True})
    assert on.minimize.newton and "newton" not in cfgmod.resolved(on)["minimize"]
    # the resolved form loads back to itself (what a packing file records)
    again = cfgmod.validate(cfgmod.PackConfig, json.loads(json.dumps(data)), "resolved")
    assert cfgmod.resolved(again) == data
    assert cfgmod.config_hash(again) != cfgmod.config_hash(pack(scene={"kind": "disordered"}))


def test_fcc_is_3d_by_default():
    cfg = pack(scene={"kind": "fcc"})
    assert cfg.scene.dimension == 3 and cfg.contact.mass == "sphere"
    assert cfg.scene.polydispersity == 0.0


@pytest.mark.parametrize("data, key, words", [
    ({"scene": {"kind": "fcc", "dimension": 2}}, "scene.dimension", "fcc crystal is 3D"),
    ({"scene": {"kind": "hexagonal", "dimension": 3}}, "scene.dimension", "hexagonal"),
    ({"scene": {"kind": "chain", "dimension": 3}}, "scene.dimension", "chain"),
    ({"scene": {"kind": "disordered", "dimension": 3}, "contact": {"mass": "disk"}},
     "contact.mass", "sphere masses"),
    ({"scene": {"kind": "fcc", "polydispersity": 0.1}}, "scene.polydispersity", "must be 0"),
    ({"scene": {"kind": "disordered", "dimension": 4}}, "scene.dimension", "2 or 3"),
])
def test_refusals_name_the_key(data, key, words):
    with pytest.raises(InputError) as err:
        cfgmod.validate(cfgmod.PackConfig, data, "cfg")
    assert f"cfg: {key}: " in str(err.value)
    assert words in str(err.value)


@pytest.mark.parametrize("data", [
    {"scene": {"kind": "disordered", "dimension": 3}, "contact": {"mass": "sphere"}},
    {"scene": {"kind": "disordered", "dimension": 3}, "minimize": {"newton": False}},
    {"scene": {"kind": "disordered", "dimension": 3}, "minimize": {"newton": True}},
    {"scene": {"kind": "fcc", "dimension": 3}},
    {"scene": {"kind": "disordered"}, "contact": {"mass": "disk"}, "minimize": {"newton": True}},
])
def test_the_admitted_values_pass(data):
    cfgmod.validate(cfgmod.PackConfig, data, "cfg")


def test_shock_config_resolves_its_scene_too():
    cfg = cfgmod.validate(cfgmod.ShockConfig, {"scene": {"kind": "disordered",
                                                         "dimension": 3}}, "cfg")
    assert cfg.contact.mass == "sphere" and cfg.pack_config().contact.mass == "sphere"
    with pytest.raises(InputError, match=r"contact\.mass"):
        cfgmod.validate(cfgmod.ShockConfig, {"scene": {"kind": "disordered", "dimension": 3},
                                             "contact": {"mass": "disk"}}, "cfg")
