"""Config validation: every error names its key path."""

from __future__ import annotations

import pytest

from granshock_cli import config as cfgmod
from granshock_cli.errors import InputError


def check(data, *expected, overrides=None):
    with pytest.raises(InputError) as err:
        cfgmod.validate(cfgmod.PackConfig, cfgmod.apply_overrides(data, overrides), "cfg.yaml")
    text = str(err.value)
    for e in expected:
        assert e in text, text


def test_only_scene_kind_is_required():
    cfg = cfgmod.validate(cfgmod.PackConfig, {"scene": {"kind": "chain"}}, "x")
    assert cfg.target.delta0 == 1e-3 and cfg.contact.alpha == 2.5
    assert cfg.scene.polydispersity == 0.0
    cfg = cfgmod.validate(cfgmod.PackConfig, {"scene": {"kind": "disordered"}}, "x")
    assert cfg.scene.polydispersity == 0.2
    check({}, "cfg.yaml: scene: required key is missing")
    check({"scene": {}}, "scene.kind: required key is missing")


def test_unknown_key():
    check({"scene": {"kind": "chain", "n_partcles": 5}}, "scene.n_partcles: unknown key")
    check({"scene": {"kind": "chain"}, "contct": {}}, "contct: unknown key")


def test_wrong_type_and_range():
    check({"scene": {"kind": "disordered", "n_particles": "many"}}, "scene.n_particles:")
    check({"scene": {"kind": "disordered"}, "contact": {"alpha": 1.5}}, "contact.alpha:")
    check({"scene": {"kind": "disordered"}, "contact": {"prefactor": "hooke"}},
          "contact.prefactor:")
    check({"scene": {"kind": "hexagonal", "polydispersity": 0.1}}, "scene.polydispersity:")
    check({"scene": {"kind": "disordered"}, "target": {"delta0": 1e-3, "pressure": 1e-4}},
          "target.delta0: give delta0 or pressure")


def test_overrides():
    data = cfgmod.apply_overrides({"scene": {"kind": "chain"}},
                                  ["scene.n_particles=12", "target.delta0=1e-4"])
    cfg = cfgmod.validate(cfgmod.PackConfig, data, "x")
    assert cfg.scene.n_particles == 12 and cfg.target.delta0 == 1e-4
    check({"scene": {"kind": "chain"}}, "scene.n: unknown key", overrides=["scene.n=3"])
    with pytest.raises(InputError, match=r"expected key\.path=value"):
        cfgmod.apply_overrides({}, ["scene.kind"])
    with pytest.raises(InputError, match=r"scene\.kind is a value, not a section"):
        cfgmod.apply_overrides({"scene": {"kind": "chain"}}, ["scene.kind.x=1"])


def test_yaml_is_data_only(tmp_path):
    p = tmp_path / "evil.yaml"
    p.write_text("scene: !!python/object/apply:os.system ['echo hi']\n")
    with pytest.raises(InputError, match=r"evil\.yaml: not valid YAML"):
        cfgmod.read_yaml(p)
    p.write_text("scene: {kind: chain}\nscene: {kind: hexagonal}\n")
    with pytest.raises(InputError, match="duplicate key"):
        cfgmod.read_yaml(p)
    with pytest.raises(InputError, match="config file not found"):
        cfgmod.read_yaml(tmp_path / "missing.yaml")


def test_hash_is_stable_and_sensitive():
    a = cfgmod.resolved(cfgmod.validate(cfgmod.PackConfig, {"scene": {"kind": "chain"}}, "x"))
    b = cfgmod.resolved(cfgmod.validate(
        cfgmod.PackConfig, {"scene": {"kind": "chain", "n_particles": 1000}}, "x"))
    seeded = {"scene": {"kind": "chain", "seed": 1}}
    c = cfgmod.resolved(cfgmod.validate(cfgmod.PackConfig, seeded, "x"))
    assert cfgmod.content_hash(a) == cfgmod.content_hash(b)  # 1000 is the default
    assert cfgmod.content_hash(a) != cfgmod.content_hash(c)


@pytest.mark.parametrize(("setting", "needle"), [
    ("integration.dt=0", "integration.dt: should be greater than 0 or 'auto' (got 0)"),
    ("integration.duration=-5", "integration.duration: should be greater than 0 or 'auto'"),
    ("integration.dt=.nan", "integration.dt: should be a finite number or 'auto'"),
    ("contact.eps=.inf", "contact.eps: Input should be a finite number"),
    ("record.every=0", "record.every: should be greater than or equal to 1 or 'auto'"),
    ("analysis.c0=-1", "analysis.c0: should be 'measure', 'theory' or 'moduli' or greater than 0"),
    ("piston.speed=.nan", "piston.speed: Input should be a finite number"),
])
def test_bad_numbers_are_refused_with_one_line_naming_the_key(setting, needle):
    data = cfgmod.apply_overrides({"scene": {"kind": "chain"}}, [setting])
    with pytest.raises(InputError) as err:
        cfgmod.validate(cfgmod.ShockConfig, data, "cfg.yaml")
    assert str(err.value) == f"cfg.yaml: {needle}" or needle in str(err.value)
    assert len(str(err.value).splitlines()) == 1
