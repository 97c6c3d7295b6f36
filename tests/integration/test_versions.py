"""Reproducibility checks on load (issue 13): the granshock version, git revision,
numba and numpy a file records are compared with this build when a run is
analysed or resumed, and between the files of a report; a mix warns (and the
report says so), files of one build do not."""

from __future__ import annotations

import shutil
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from granshock_cli import provenance
from granshock_cli.cli import app

runner = CliRunner()


def shock_yaml(tmp: Path, packing: Path) -> Path:
    cfg = tmp / "s.yaml"
    cfg.write_text(f"packing: {packing}\nanalysis: {{c0: theory}}\ncheckpoint: {{every: 0}}\n"
                   "piston: {speed_ratio: 10.0}\n")
    return cfg


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def err(res) -> str:
    """stderr with the console's line wrapping undone."""
    return " ".join(res.stderr.split())


@pytest.fixture(scope="module")
def run_file(tmp_path_factory, jammed_path):
    tmp = tmp_path_factory.mktemp("versions")
    out = tmp / "r.h5"
    res = invoke("shock", shock_yaml(tmp, jammed_path), "-o", out, "-q", "--threads", "1")
    assert res.exit_code == 0, res.output
    return out


def edited(src: Path, dst: Path, **attrs) -> Path:
    """A copy of ``src`` whose parameters record other versions."""
    shutil.copy(src, dst)
    with h5py.File(dst, "a") as f:
        for k, v in attrs.items():
            f["parameters"].attrs[k] = v
    return dst


def test_a_run_file_records_the_versions_of_this_build(run_file):
    with h5py.File(run_file) as f:
        assert provenance.recorded_versions(f["parameters"].attrs) == provenance.versions()


def test_analysing_a_run_of_another_build_warns(run_file, tmp_path):
    old = edited(run_file, tmp_path / "old.h5", numba="0.58.0", git_revision="0123abc")
    res = invoke("analyze", old, "--threads", "1")
    assert res.exit_code == 0, res.output
    assert f"warning: {old} was written by other software versions" in err(res)
    assert "numba 0.58.0 (here " in err(res) and "git_revision 0123abc (here " in err(res)
    assert "numpy" not in err(res).split("other software versions")[1].split(";")[0]
    same = shutil.copy(run_file, tmp_path / "same.h5")
    res = invoke("analyze", same, "--threads", "1")
    assert res.exit_code == 0, res.output
    assert "other software versions" not in err(res)


def test_a_report_of_runs_from_two_builds_warns_and_says_so(run_file, tmp_path):
    a = shutil.copy(run_file, tmp_path / "a.h5")
    b = edited(run_file, tmp_path / "b.h5", granshock_version="0.0.1")
    res = invoke("report", a, b, "-o", tmp_path / "mixed")
    assert res.exit_code == 0, res.output
    assert "warning: the runs come from different software versions" in err(res)
    assert "granshock_version: 0.0.1 (1 run)" in err(res)
    md = (tmp_path / "mixed" / "report.md").read_text()
    assert "The runs come from different software versions" in md
    assert "granshock_version 0.0.1: b.h5" in md  # the odd file named
    assert "mixed: 0.0.1 (1 run)" in md  # and the provenance table shows both


def test_a_report_of_runs_from_one_build_does_not_warn(run_file, tmp_path):
    a = shutil.copy(run_file, tmp_path / "a.h5")
    b = shutil.copy(run_file, tmp_path / "b.h5")
    res = invoke("report", a, b, "-o", tmp_path / "same")
    assert res.exit_code == 0, res.output
    assert "different software versions" not in err(res)
    assert "different software versions" not in (tmp_path / "same" / "report.md").read_text()


def test_resuming_a_checkpoint_of_another_build_warns(jammed_path, tmp_path):
    from granshock_cli import config as cfgmod
    from granshock_cli.experiment.loop import PistonLoop
    from granshock_cli.experiment.plan import make_plan
    from granshock_cli.experiment.shock import checkpoint_path
    from granshock_cli.storage import read_packing

    cfgfile = shock_yaml(tmp_path, jammed_path)
    cfg = cfgmod.load(cfgmod.ShockConfig, cfgfile)
    packing = read_packing(jammed_path)
    for name, numpy_version in (("same", None), ("other", "1.0.0")):
        out = tmp_path / f"{name}.h5"
        run = PistonLoop(cfg, packing, make_plan(cfg, packing), cfgmod.config_hash(cfg))
        run.start()
        run.save_checkpoint(checkpoint_path(out))
        if numpy_version:
            with h5py.File(checkpoint_path(out), "a") as f:
                f.attrs["numpy"] = numpy_version
        res = invoke("shock", cfgfile, "-o", out, "--resume", "--threads", "1")
        assert res.exit_code == 0, res.output
        warned = "was written by other software versions" in err(res)
        assert warned is (numpy_version is not None), err(res)
        if warned:
            assert "numpy 1.0.0 (here " in err(res)
