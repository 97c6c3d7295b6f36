"""c0 of a packing: the weak-piston run's config, its cache key, the chain's c0
against the 1D theory, the cache, and the ``analysis.c0`` rule."""

from __future__ import annotations

import pytest

from granshock_cli import config as cfgmod
from granshock_cli.errors import InputError
from granshock_cli.experiment import shock, sound
from granshock_cli.experiment.plan import make_plan
from granshock_cli.experiment.source import build_and_write


def chain_file(tmp_path, n=100, delta0=1e-3):
    pc = cfgmod.validate(cfgmod.PackConfig, {"scene": {"kind": "chain", "n_particles": n},
                                             "target": {"delta0": delta0}}, "t")
    path = tmp_path / f"chain_{n}_{delta0}.h5"
    return build_and_write(pc, path), path


def shock_cfg(**data):
    return cfgmod.validate(cfgmod.ShockConfig, data, "t")


def test_the_weak_run_keeps_the_integration_and_drops_everything_else(tmp_path):
    cfg = shock_cfg(scene={"kind": "chain", "n_particles": 30}, piston={"speed": 0.01},
                    integration={"dt_factor": 0.01}, checkpoint={"every": 5.0},
                    record={"trajectory": True}, analysis={"weak_ratio": 0.02})
    weak = sound.weak_config(cfg, "p.h5")
    assert (weak.piston.speed, weak.piston.speed_ratio) == (None, 0.02)
    assert weak.packing == "p.h5" and weak.scene is None and weak.target is None
    assert weak.analysis.c0 == "theory"  # normalises its own Mach number only
    assert weak.checkpoint.every == 0 and weak.record.trajectory is False
    assert weak.integration == cfg.integration


def test_the_cache_key_follows_what_changes_the_measurement_only():
    """A sweep over the piston shares one c0; a step or a weak ratio changes it."""
    base = shock_cfg(scene={"kind": "chain", "n_particles": 30})
    key = sound.c0_key(base.analysis, base)
    faster = shock_cfg(scene={"kind": "chain", "n_particles": 30}, piston={"speed": 0.02})
    finer = shock_cfg(scene={"kind": "chain", "n_particles": 30},
                      integration={"dt_factor": 0.01})
    weaker = shock_cfg(scene={"kind": "chain", "n_particles": 30},
                       analysis={"weak_ratio": 0.02})
    assert sound.c0_key(faster.analysis, faster) == key
    assert sound.c0_key(finer.analysis, finer) != key
    assert sound.c0_key(weaker.analysis, weaker) != key


def test_the_chains_c0_is_the_1d_theorys_and_is_cached(tmp_path, monkeypatch):
    """The chain is the 1D theory's own system: its weak-piston c0 must be the theory's
    sound speed; measured 0.54 % below it at N = 100 (the discrete front), within 2 %.
    The second call reads the packing file and runs nothing."""
    packing, path = chain_file(tmp_path)
    cfg = shock_cfg(packing=str(path))
    got = sound.measure_c0(packing, str(path), cfg)
    theory = make_plan(cfg, packing).c0_theory
    assert got["c0"] == pytest.approx(theory, rel=0.02) and got["steady"]
    assert got["c0"] == pytest.approx(got["v_weak"] / got["mach_correction"], rel=1e-12)

    def no_run(*args, **kwargs):
        raise AssertionError("a cached c0 was measured again")

    monkeypatch.setattr(shock, "simulate", no_run)
    assert sound.measure_c0(packing, str(path), cfg) == got
    c0, err, src = sound.resolve_c0(cfg.analysis, packing, str(path), cfg, {})
    assert (c0, err, src) == (got["c0"], got["c0_err"], "weak-piston run (cached)")


def test_a_sonic_vacuum_has_no_sound_to_measure(tmp_path, monkeypatch):
    monkeypatch.setattr(shock, "simulate", lambda *a, **k: pytest.fail("ran a weak piston"))
    packing, path = chain_file(tmp_path, n=20, delta0=0.0)
    got = sound.measure_c0(packing, str(path), shock_cfg(packing=str(path)))
    assert got["c0"] == 0.0 and "sonic vacuum" in got["source"]


def test_the_c0_rule_a_number_the_theory_or_unavailable():
    cfg = shock_cfg(scene={"kind": "chain", "n_particles": 20}, analysis={"c0": 0.25})
    assert sound.resolve_c0(cfg.analysis, None, None, cfg, {}) == (0.25, None, "config")
    theory = shock_cfg(scene={"kind": "chain", "n_particles": 20}, analysis={"c0": "theory"})
    assert sound.resolve_c0(theory.analysis, None, None, theory, {"c0_theory": 0.2}) == \
        (0.2, None, "1D theory")
    measure = shock_cfg(scene={"kind": "chain", "n_particles": 20})
    assert sound.resolve_c0(measure.analysis, None, None, measure, {}) == \
        (None, None, "unavailable")


def test_the_c0_rule_moduli_is_the_packings_longitudinal_speed():
    cfg = shock_cfg(scene={"kind": "chain", "n_particles": 20}, analysis={"c0": "moduli"})
    diag = {"c_longitudinal": 0.0731, "moduli_measured": True}
    assert sound.resolve_c0(cfg.analysis, None, None, cfg, {}, diagnostics=diag) == \
        (0.0731, None, "moduli (exact Hessian)")
    with pytest.raises(InputError, match=r"analysis\.c0 = moduli.*not measured"):
        sound.resolve_c0(cfg.analysis, None, None, cfg, {},
                         diagnostics={"c_longitudinal": None, "moduli_measured": False})
