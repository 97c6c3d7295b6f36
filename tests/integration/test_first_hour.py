"""What a newcomer meets in the first hour: work is never replaced without being
told, analyze writes only when asked, errors say what a file is and which key was
meant, output is for a person (and whole when piped), help shows no type names and
its examples run."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import pytest
import typer
from typer.testing import CliRunner

from granshock_cli.cli import app

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
COMMANDS = ["pack", "shock", "analyze", "sweep", "report", "export", "config", "info"]


def invoke(args: list[str]):
    return runner.invoke(app, args, prog_name="granshock")


@pytest.fixture(scope="module")
def work(tmp_path_factory, jammed_path):
    """A folder with a shock config on a copy of the stored packing and its run."""
    d = tmp_path_factory.mktemp("first_hour")
    pack = d / "packing.h5"
    shutil.copyfile(jammed_path, pack)
    cfg = d / "shock.yaml"
    cfg.write_text(f"packing: {pack}\npiston:\n  speed_ratio: 10\n")
    res = invoke(["shock", str(cfg), "-o", str(d / "run.h5"), "-q", "--threads", "1"])
    assert res.exit_code == 0, res.output
    return d


def _granshock(args: list[str], cwd: Path, **env) -> subprocess.CompletedProcess:
    """The command line in a process of its own, its output to a pipe."""
    return subprocess.run([sys.executable, "-m", "granshock_cli", *args], cwd=cwd,
                          env={**os.environ, "NUMBA_NUM_THREADS": "1", **env},
                          capture_output=True, text=True, timeout=300)


# -- nothing replaced without being told ------------------------------------------------

def test_shock_refuses_an_existing_output_and_force_replaces_it(work):
    run = work / "run.h5"
    before = run.stat().st_mtime_ns
    res = invoke(["shock", str(work / "shock.yaml"), "-o", str(run), "-q"])
    assert res.exit_code == 2
    assert "exists already" in res.output and "--force" in res.output
    assert run.stat().st_mtime_ns == before  # untouched
    res = invoke(["shock", str(work / "shock.yaml"), "-o", str(work / "again.h5"), "-q"])
    assert res.exit_code == 0, res.output
    first = (work / "again.h5").stat().st_mtime_ns
    res = invoke(["shock", str(work / "shock.yaml"), "-o", str(work / "again.h5"), "-q",
                  "--force"])
    assert res.exit_code == 0, res.output
    assert (work / "again.h5").stat().st_mtime_ns != first


def test_a_checkpoint_is_never_ignored_or_overwritten(work):
    """An interrupted run's checkpoint: a plain rerun is refused (it would start again
    and overwrite the checkpoint at its first save); --resume or --force say which."""
    out = work / "long.h5"
    ckpt = work / "long.h5.ckpt"
    ckpt.write_bytes(b"a checkpoint stand-in")
    res = invoke(["shock", str(work / "shock.yaml"), "-o", str(out), "-q"])
    assert res.exit_code == 2
    assert str(ckpt) in res.output and "--resume" in res.output and "--force" in res.output
    assert ckpt.read_bytes() == b"a checkpoint stand-in"
    assert not out.exists()
    res = invoke(["shock", str(work / "shock.yaml"), "-o", str(out), "-q", "--force"])
    assert res.exit_code == 0, res.output
    assert out.exists() and not ckpt.exists()


def test_resume_of_a_finished_run_is_refused(work):
    res = invoke(["shock", str(work / "shock.yaml"), "-o", str(work / "run.h5"), "-q",
                  "--resume"])
    assert res.exit_code == 2
    assert "nothing to resume" in res.output


@pytest.mark.parametrize("command", ["pack", "export", "report"])
def test_other_outputs_are_refused_too(work, command):
    target = work / f"exists_{command}"
    if command == "pack":
        target = target.with_suffix(".h5")
        target.write_bytes(b"precious")
        args = ["pack", str(ROOT / "configs/pack_chain.yaml"), "-o", str(target), "-q"]
    elif command == "export":
        target = target.with_suffix(".xyz")
        target.write_bytes(b"precious")
        args = ["export", str(work / "run.h5"), "-o", str(target)]
    else:
        target.mkdir()
        (target / "report.html").write_bytes(b"precious")
        args = ["report", str(work / "run.h5"), "-o", str(target), "-q"]
    res = invoke(args)
    assert res.exit_code == 2, res.output
    assert "--force" in res.output
    kept = target / "report.html" if command == "report" else target
    assert kept.read_bytes() == b"precious"
    res = invoke([*args, "--force"])
    assert res.exit_code == 0, res.output
    assert kept.read_bytes() != b"precious"


# -- analyze: a second opinion is printed, saved only when asked ------------------------

def _stored(run: Path) -> tuple[dict, str | None]:
    with h5py.File(run, "r") as f:
        summary = json.loads(f.attrs["summary_json"])
        text = f["observables/analysis"].attrs.get("analysis_config")
    return summary, text


def test_analyze_set_prints_and_writes_only_with_save(work):
    run = work / "analyzed.h5"
    shutil.copyfile(work / "run.h5", run)
    stored, text = _stored(run)
    assert stored["c0_source"] != "1D theory"
    assert "c0: measure" in text  # the file says which analysis produced its summary
    bytes_before = run.read_bytes()
    res = invoke(["analyze", str(run), "--set", "analysis.c0=theory", "--json"])
    assert res.exit_code == 0, res.output
    opinion = json.loads(res.stdout)
    assert opinion["c0_source"] == "1D theory" and opinion["saved"] is False
    assert run.read_bytes() == bytes_before  # not a byte changed
    res = invoke(["analyze", str(run), "--set", "analysis.c0=theory", "--save", "--json"])
    assert res.exit_code == 0, res.output
    stored, text = _stored(run)
    assert stored["c0_source"] == "1D theory"
    assert "c0: theory" in text
    info = json.loads(invoke(["info", str(run), "--json"]).stdout)
    assert info["analysis_config"]["c0"] == "theory"


def test_analyze_refuses_keys_outside_analysis_naming_them(work):
    res = invoke(["analyze", str(work / "run.h5"), "--set", "scene.n_particles=4000"])
    assert res.exit_code == 2
    assert "scene.n_particles" in res.output and "analysis.*" in res.output


# -- errors that say what a file is and which key was meant ----------------------------

def test_a_run_file_given_as_a_config(work):
    res = invoke(["shock", str(work / "run.h5"), "-o", str(work / "x.h5")])
    assert res.exit_code == 2
    assert "HDF5 file" in res.output and "not a YAML config" in res.output
    assert "codec" not in res.output


def test_a_config_given_as_a_run_file(work):
    for args in (["report", str(work / "shock.yaml"), "-o", str(work / "rep_of_yaml")],
                 ["analyze", str(work / "shock.yaml")],
                 ["export", str(work / "shock.yaml"), "-o", str(work / "x.gsd")],
                 ["info", str(work / "shock.yaml")]):
        res = invoke(args)
        assert res.exit_code == 2, args
        assert "a YAML config" in res.output, (args, res.output)
        assert "signature" not in res.output
    assert not (work / "rep_of_yaml").exists() and not (work / "x.gsd").exists()


def test_a_packing_given_as_a_run_file(work):
    res = invoke(["analyze", str(work / "packing.h5")])
    assert res.exit_code == 2
    assert "packing file" in res.output


def test_an_unknown_key_gets_the_nearest_valid_one(work, tmp_path):
    cfg = tmp_path / "typo.yaml"
    cfg.write_text(f"packing: {work / 'packing.h5'}\npiston:\n  speed_ration: 10\n")
    res = invoke(["shock", str(cfg), "-o", str(tmp_path / "r.h5")])
    assert res.exit_code == 2
    assert "piston.speed_ration: unknown key (did you mean piston.speed_ratio?)" in res.output
    res = invoke(["shock", str(work / "shock.yaml"), "-o", str(tmp_path / "r.h5"),
                  "--set", "integraton.dt=0.01"])
    assert res.exit_code == 2
    assert "did you mean integration?" in res.output
    assert not (tmp_path / "r.h5").exists()


def test_a_set_that_contradicts_the_file_is_refused(work, tmp_path):
    """The config gives speed_ratio: --set piston.speed would silently drop it."""
    res = invoke(["shock", str(work / "shock.yaml"), "-o", str(tmp_path / "r.h5"),
                  "--set", "piston.speed=1e-3", "--dry-run"])
    assert res.exit_code == 2
    assert "piston.speed_ratio" in res.output and "null" in res.output
    res = invoke(["shock", str(work / "shock.yaml"), "-o", str(tmp_path / "r.h5"),
                  "--set", "piston.speed_ratio=null", "--set", "piston.speed=1e-3",
                  "--dry-run", "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["piston_speed"] == pytest.approx(1e-3)


def test_a_sweep_axis_error_names_the_axis(tmp_path):
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base:\n  scene: {kind: chain, n_particles: 20}\naxes:\n"
                     "  target.delta0: {log: [1.0e-3, 1.0e-2, 0]}\n")
    res = invoke(["sweep", str(sweep), "--dry-run"])
    assert res.exit_code == 2
    assert "axes.target.delta0: n must be >= 1" in res.output


# -- output for a person ---------------------------------------------------------------

def test_shock_and_analyze_print_a_headline(work):
    res = invoke(["analyze", str(work / "run.h5")])
    assert res.exit_code == 0, res.output
    lines = res.stdout.splitlines()
    assert 8 <= len(lines) <= 16
    text = res.stdout
    assert re.search(r"v_S = [0-9.]+ \+- [0-9.e-]+ d/t", text)
    for part in ("M = v_S / c0", "c0 = ", "u_P = ", "steady", "|W - dE| / W"):
        assert part in text, part
    assert "[" not in text and "None" not in text  # no lists, no Python values


def test_piped_output_is_not_wrapped(work):
    """A line longer than 80 columns stays one line in a pipe (grep finds it whole)."""
    res = _granshock(["analyze", str(work / "run.h5")], work, COLUMNS="40")
    assert res.returncode == 0, res.stderr
    steady = [line for line in res.stdout.splitlines() if "steady" in line]
    assert len(steady) == 1 and len(steady[0]) > 80
    assert "tolerance" in steady[0] and "M - 1 resolved by it: " in steady[0]
    res = _granshock(["shock", str(work / "run.h5")], work, COLUMNS="40")
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1  # one error, one line


# -- help --------------------------------------------------------------------------------

TYPE_NAMES = re.compile(r"<bool>|<path>|<int|<float|<text>|list\[|\{[a-z_]+\}|x>=|range\]")


@pytest.mark.parametrize("command", [[], *([c] for c in COMMANDS)])
def test_help_shows_no_type_names(command):
    res = runner.invoke(app, [*command, "--help"], env={"COLUMNS": "100"},
                        prog_name="granshock")
    assert res.exit_code == 0
    assert TYPE_NAMES.findall(res.output) == []


def test_sweep_takes_threads():
    res = runner.invoke(app, ["sweep", "--help"], env={"COLUMNS": "100"})
    assert "--threads" in res.output


def test_completion_offers_set_keys():
    res = subprocess.run(
        [sys.executable, "-c", "from granshock_cli.cli import app; app(prog_name='granshock')"],
        env={**os.environ, "_GRANSHOCK_COMPLETE": "complete_bash",
             "COMP_WORDS": "granshock shock configs/shock.yaml --set piston.sp",
             "COMP_CWORD": "4"}, capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert res.returncode == 0, res.stderr
    assert set(res.stdout.split()) == {"piston.speed=", "piston.speed_ratio="}


def _examples(command: str) -> list[list[str]]:
    """The example command lines of a command's help, without a shell redirection."""
    cmd = typer.main.get_command(app).commands[command]
    return [line.split(">")[0].split()[1:] for line in (cmd.help or "").splitlines()
            if line.strip().startswith("granshock ")]


def test_every_help_example_runs(tmp_path, jammed_path):
    """Each command's examples, run in a folder laid out as the README's first session
    leaves it (configs/, results/packing.h5, results/run.h5). Commands that would
    take minutes at the example's size are checked as far as they go without running:
    shock and sweep with --dry-run, pack at 200 grains."""
    shutil.copytree(ROOT / "configs", tmp_path / "configs")
    results = tmp_path / "results"
    results.mkdir()
    shutil.copyfile(jammed_path, results / "packing.h5")
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(f"packing: {results / 'packing.h5'}\npiston:\n  speed_ratio: 10\n")
    res = _granshock(["shock", str(cfg), "-o", "results/run.h5", "-q"], tmp_path)
    assert res.returncode == 0, res.stderr
    sweep = tmp_path / "tiny_sweep.yaml"
    sweep.write_text("base:\n  scene: {kind: chain, n_particles: 30}\n  analysis: {c0: theory}"
                     "\naxes:\n  piston.speed_ratio: [2.0, 20.0]\n")
    res = _granshock(["sweep", str(sweep), "-o", "results/sweep_smoke", "-q", "--workers", "1"],
                     tmp_path)
    assert res.returncode == 0, res.stderr
    ran = 0
    for command in COMMANDS:
        for args in _examples(command):
            assert args[0] == command, args
            if command in ("shock", "sweep"):
                args = [*args, "--dry-run"]
            if command == "pack":  # rebuild the example's own output, small
                (tmp_path / args[args.index("-o") + 1]).unlink(missing_ok=True)
                args = [*args, "--set", "scene.n_particles=200"]
            res = _granshock(args, tmp_path)
            assert res.returncode == 0, (args, res.stderr)
            ran += 1
    assert ran >= len(COMMANDS)


def test_sweep_threads_reach_the_workers(tmp_path, monkeypatch):
    """sweep --threads N: each local worker's runs use N Numba threads (recorded in the
    run file's provenance), and the caller's environment is left as it was."""
    monkeypatch.delenv("GRANSHOCK_WORKER_THREADS", raising=False)
    sweep = tmp_path / "s.yaml"
    sweep.write_text("base:\n  scene: {kind: chain, n_particles: 20}\n  analysis: {c0: theory}"
                     "\naxes:\n  piston.speed_ratio: [5.0]\n")
    res = invoke(["sweep", str(sweep), "-o", str(tmp_path / "out"), "-q", "--workers", "1",
                  "--threads", "2"])
    assert res.exit_code == 0, res.output
    (run,) = (tmp_path / "out" / "runs").glob("*.h5")
    info = json.loads(invoke(["info", str(run), "--json"]).stdout)
    assert int(info["provenance"]["threads"]) == 2
    assert "GRANSHOCK_WORKER_THREADS" not in os.environ
