"""The pipeline of one experiment: what it refuses to overwrite, what a finished
shock leaves on disk, and what a re-analysis may change."""

from __future__ import annotations

import pytest

from granshock_cli import config as cfgmod
from granshock_cli import storage
from granshock_cli.errors import InputError
from granshock_cli.experiment import pipeline
from granshock_cli.summary import PACK_KEYS, SHOCK_KEYS

CHAIN = {"scene": {"kind": "chain", "n_particles": 20}, "target": {"delta0": 1e-3}}
RUN = {**CHAIN, "analysis": {"c0": "theory"}, "checkpoint": {"every": 0}}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = tmp_path_factory.mktemp("pipeline")
    out = d / "run.h5"
    summary = pipeline.shock(cfgmod.validate(cfgmod.ShockConfig, RUN, "t"), out, cache_dir=d,
                             threads=1)
    return out, summary, d


@pytest.mark.parametrize(("files", "resume", "force", "message"), [
    ((), False, False, None),
    (("ckpt",), True, False, None),
    (("ckpt",), False, False, "--resume continues it"),
    (("out",), False, False, "exists already; give another"),
    (("out",), True, False, "the run finished; nothing to resume"),
    (("out", "ckpt"), False, True, None),
])
def test_check_checkpoint_refuses_to_replace_work_unless_told(tmp_path, files, resume, force,
                                                              message):
    out = tmp_path / "run.h5"
    ckpt = tmp_path / "run.h5.ckpt"
    for name in files:
        (out if name == "out" else ckpt).write_bytes(b"x")
    if message is None:
        pipeline.check_checkpoint(out, resume=resume, force=force)
    else:
        with pytest.raises(InputError, match=message) as exc:
            pipeline.check_checkpoint(out, resume=resume, force=force)
        assert exc.value.exit_code == 2
    assert ckpt.exists() == ("ckpt" in files and not force)  # force discards it


def test_a_shock_leaves_its_file_and_nothing_else(run):
    out, summary, d = run
    assert summary["output"] == str(out)
    assert list(summary)[: len(SHOCK_KEYS)] == list(SHOCK_KEYS)
    assert not out.with_name("run.h5.ckpt").exists() and not list(d.glob(".*.tmp"))
    data = storage.read_run(out)
    assert data.summary["n_steps"] == summary["n_steps"]
    assert data.analysis["v_S"] == pytest.approx(summary["v_S"], rel=1e-12)


def test_analyze_changes_only_analysis_keys_naming_the_key(run):
    out, _, _ = run
    with pytest.raises(InputError, match=r"--set piston\.speed: analyze changes only") as exc:
        pipeline.analyze(out, ["piston.speed=0.01"])
    assert exc.value.exit_code == 2


def test_analyze_with_a_given_c0_leaves_the_file_unless_saved(run):
    """Mach number = v_S / c0: with c0 given as twice the theory's, half the Mach
    number the run's own analysis found."""
    out, summary, _ = run
    before = out.read_bytes()
    got = pipeline.analyze(out, c0=2.0 * summary["c0"])
    assert got["c0"] == pytest.approx(2.0 * summary["c0"], rel=1e-12)
    assert got["mach"] == pytest.approx(0.5 * summary["mach"], rel=1e-9)
    assert got["saved"] is False and out.read_bytes() == before


def test_measuring_c0_needs_the_packing_file_and_says_how_to_do_without(run, tmp_path):
    out, _, d = run
    moved = tmp_path / "run.h5"
    moved.write_bytes(out.read_bytes())
    for packing in (d / "packings").glob("*.h5"):
        packing.rename(tmp_path / packing.name)
    try:
        with pytest.raises(InputError, match=r"analysis\.c0=theory or --c0 VALUE"):
            pipeline.analyze(moved, ["analysis.c0=measure"])
    finally:
        for packing in tmp_path.glob("*.h5"):
            if packing.name != "run.h5":
                packing.rename(d / "packings" / packing.name)


def test_pack_summarises_the_file_it_wrote(tmp_path):
    out = tmp_path / "p.h5"
    summary = pipeline.pack(cfgmod.validate(cfgmod.PackConfig, CHAIN, "t"), out, threads=1)
    assert list(summary)[: len(PACK_KEYS)] == list(PACK_KEYS)
    packing = storage.read_packing(out)
    assert summary["config_hash"] == packing.config_hash and summary["output"] == str(out)
    assert summary["n_particles"] == packing.n == 20
