"""Bad input, everywhere: every command and the Python API answer with exit 2 (an
InputError), one message naming the key or the file, no traceback, and nothing
created or changed on disk."""

from __future__ import annotations

import shutil
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from granshock_cli import api
from granshock_cli.cli import app
from granshock_cli.errors import InputError

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
CHAIN = {"scene": {"kind": "chain", "n_particles": 40}, "target": {"delta0": 1e-3}}


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A packing, a finished run, a sweep folder and a few broken files (read only)."""
    d = tmp_path_factory.mktemp("bad")
    api.pack(CHAIN, d / "pack.h5", threads=1)
    api.shock({"packing": str(d / "pack.h5"), "piston": {"speed_ratio": 5.0},
               "analysis": {"c0": "theory"}, "checkpoint": {"every": 0}}, d / "run.h5",
              threads=1)
    crystal = {"scene": {"kind": "hexagonal", "n_particles": 60, "aspect_ratio": 4.0},
               "target": {"delta0": 0.0}}
    api.pack(crystal, d / "vacuum.h5", threads=1)
    raw = (d / "run.h5").read_bytes()
    (d / "truncated.h5").write_bytes(raw[: len(raw) // 2])
    (d / "text.h5").write_text("not an HDF5 file\n")
    shutil.copy(d / "pack.h5", d / "newer.h5")
    with h5py.File(d / "newer.h5", "a") as f:
        f.attrs["format_version"] = 99
    with h5py.File(d / "foreign.h5", "w") as f:
        f.create_dataset("x", data=[1, 2, 3])
    (d / "sweep_dir").mkdir()
    return d


def write(tmp: Path, name: str, text: str) -> Path:
    path = tmp / name
    path.write_text(text)
    return path


def shock_cfg(tmp, files, extra: str = "") -> Path:
    return write(tmp, "s.yaml", f"packing: {files / 'pack.h5'}\ncheckpoint: {{every: 0}}\n"
                 + extra)


def sweep_cfg(tmp, axes: str, base: str = "scene: {kind: chain, n_particles: 40}") -> Path:
    return write(tmp, "sw.yaml", f"base:\n  {base}\naxes:\n{axes}\n")


# (id, argv builder (tmp, files) -> argv, text the one message must contain)
CASES = [
    ("yaml-syntax", lambda t, f: ["pack", write(t, "c.yaml", "scene: {kind: chain\n")],
     "c.yaml: not valid YAML"),
    ("yaml-python-tag", lambda t, f: ["pack", write(
        t, "c.yaml", "scene: !!python/object/apply:os.system ['true']\n")], "not valid YAML"),
    ("yaml-duplicate-key", lambda t, f: ["pack", write(
        t, "c.yaml", "scene: {kind: chain}\nscene: {kind: chain}\n")], "duplicate key"),
    ("yaml-not-a-mapping", lambda t, f: ["pack", write(t, "c.yaml", "- scene\n")],
     "must be a mapping"),
    ("unknown-section", lambda t, f: ["pack", write(t, "c.yaml", "scene: {kind: chain}\n"
                                                    "sceen: {}\n")], "sceen: unknown key"),
    ("unknown-key", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                  "scene.n_partcles=10"], "scene.n_partcles: unknown key"),
    ("missing-kind", lambda t, f: ["pack", write(t, "c.yaml", "scene: {n_particles: 4}\n")],
     "scene.kind: required key is missing"),
    ("wrong-type", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                 "scene.n_particles=many"], "scene.n_particles:"),
    ("too-few-grains", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                     "scene.n_particles=1"], "scene.n_particles:"),
    ("negative-delta0", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                      "target.delta0=-1e-3"], "target.delta0:"),
    ("delta0-half-a-radius", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml",
                                           "--set", "target.delta0=0.5"], "target.delta0:"),
    ("nan-delta0", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                 "target.delta0=.nan"], "target.delta0:"),
    ("inf-pressure", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                   "target.pressure=.inf"], "target.pressure:"),
    ("alpha-below-2", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                    "contact.alpha=1.5"], "contact.alpha:"),
    ("unknown-prefactor", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                        "contact.prefactor=hooke"], "contact.prefactor:"),
    ("delta0-and-pressure", lambda t, f: ["pack", write(
        t, "c.yaml", "scene: {kind: chain}\ntarget: {delta0: 1.0e-3, pressure: 1.0e-4}\n")],
     "target.delta0: give delta0 or pressure"),
    ("crystal-polydisperse", lambda t, f: ["pack", ROOT / "configs/pack_hexagonal.yaml",
                                           "--set", "scene.polydispersity=0.1"],
     "scene.polydispersity"),
    ("unknown-preset", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                     "preset=quick"], "preset:"),
    ("config-missing", lambda t, f: ["pack", t / "nope.yaml"], "nope.yaml: config file"),
    ("config-is-a-directory", lambda t, f: ["pack", f / "sweep_dir"], "sweep_dir"),
    ("output-is-a-directory", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "-o",
                                            f / "sweep_dir"], "is a directory"),
    ("output-parent-missing", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "-o",
                                            t / "no" / "p.h5"], "does not exist"),
    ("set-without-equals", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                         "scene.kind"], "expected key.path=value"),
    ("set-empty-key", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                    "scene..kind=chain"], "empty key"),
    ("set-bad-value", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                    "scene.n_particles=[1,"], "--set scene.n_particles"),
    ("set-into-a-value", lambda t, f: ["pack", ROOT / "configs/pack_chain.yaml", "--set",
                                       "scene.kind.x=1"], "scene.kind is a value"),
    ("packing-not-found", lambda t, f: ["shock", write(t, "s.yaml", "packing: gone.h5\n")],
     "gone.h5: packing file not found"),
    ("run-given-as-packing", lambda t, f: ["shock", write(t, "s.yaml",
                                                          f"packing: {f / 'run.h5'}\n")],
     "not a granshock packing file"),
    ("text-as-packing", lambda t, f: ["shock", write(t, "s.yaml", f"packing: {f / 'text.h5'}\n")],
     "text.h5: a text file, not a granshock packing or run file"),
    ("truncated-packing", lambda t, f: ["shock", write(
        t, "s.yaml", f"packing: {f / 'truncated.h5'}\n")], "truncated.h5"),
    ("foreign-hdf5", lambda t, f: ["shock", write(t, "s.yaml", f"packing: {f / 'foreign.h5'}\n")],
     "foreign.h5: not a granshock packing file"),
    ("newer-file-format", lambda t, f: ["shock", write(t, "s.yaml",
                                                       f"packing: {f / 'newer.h5'}\n")],
     "written by a newer granshock"),
    ("speed-and-ratio", lambda t, f: ["shock", shock_cfg(
        t, f, "piston: {speed: 1.0e-3, speed_ratio: 2.0}\n")], "piston.speed: give speed"),
    ("ratio-in-a-sonic-vacuum", lambda t, f: ["shock", write(
        t, "s.yaml", f"packing: {f / 'vacuum.h5'}\npiston: {{speed_ratio: 2.0}}\n")],
     "piston.speed_ratio"),
    ("law-mismatch", lambda t, f: ["shock", shock_cfg(t, f, "contact: {alpha: 3.0}\n")],
     "a packing is force-balanced only under its own law"),
    ("dt-zero", lambda t, f: ["shock", shock_cfg(t, f), "--set", "integration.dt=0"],
     "integration.dt: should be greater than 0"),
    ("duration-negative", lambda t, f: ["shock", shock_cfg(t, f), "--set",
                                        "integration.duration=-5"], "integration.duration:"),
    ("piston-speed-zero", lambda t, f: ["shock", shock_cfg(t, f), "--set", "piston.speed=0"],
     "piston.speed:"),
    ("piston-too-fast", lambda t, f: ["shock", shock_cfg(t, f), "--set", "piston.speed=0.5"],
     "integration.max_overlap"),
    ("packing-given-to-analyze", lambda t, f: ["analyze", f / "pack.h5"],
     "pack.h5: not a granshock run file"),
    ("analyze-missing-file", lambda t, f: ["analyze", t / "none.h5"], "none.h5: file not found"),
    ("analyze-non-analysis-key", lambda t, f: ["analyze", f / "run.h5", "--set",
                                               "piston.speed=1"], "only analysis.* keys"),
    ("analyze-negative-c0", lambda t, f: ["analyze", f / "run.h5", "--c0", "-1"],
     "analysis.c0"),
    ("sweep-unknown-axis", lambda t, f: ["sweep", sweep_cfg(t, "  scene.n_partcles: [10, 20]"),
                                         "-o", t / "out"], "scene.n_partcles: unknown key"),
    ("sweep-empty-axis", lambda t, f: ["sweep", sweep_cfg(t, "  piston.speed: []"), "-o",
                                       t / "out"], "at least one value"),
    ("sweep-bad-range", lambda t, f: ["sweep", sweep_cfg(t, "  piston.speed: {log: [0, 1, 3]}"),
                                      "-o", t / "out"], "positive ends"),
    ("sweep-seed-twice", lambda t, f: ["sweep", write(
        t, "sw.yaml", "base: {scene: {kind: chain}}\naxes: {scene.seed: [1, 2]}\n"
        "seeds: [1]\n"), "-o", t / "out"], "seeds and an axis scene.seed"),
    ("sweep-repeated-point", lambda t, f: ["sweep", sweep_cfg(t, "  piston.speed: [1.0e-3, "
                                                              "1.0e-3]"), "-o", t / "out"],
     "two grid points give the same config"),
    ("sweep-bad-base", lambda t, f: ["sweep", sweep_cfg(t, "  piston.speed: [1.0e-3]",
                                                        base="scene: {kind: disk}"),
                                     "-o", t / "out"], "scene.kind"),
    ("report-nothing-there", lambda t, f: ["report", t / "nothing"], "nothing: no such"),
    ("report-not-a-sweep", lambda t, f: ["report", f / "sweep_dir"], "not a sweep directory"),
    ("report-corrupt-run", lambda t, f: ["report", f / "truncated.h5"], "truncated.h5"),
]


def snapshot(*dirs: Path) -> dict:
    return {p: p.stat().st_mtime_ns for d in dirs for p in d.rglob("*")}


@pytest.mark.parametrize(("argv", "needle"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_exits_2_naming_it(argv, needle, files, tmp_path):
    args = [str(a) for a in argv(tmp_path, files)]
    before = snapshot(files, tmp_path)
    res = runner.invoke(app, args, catch_exceptions=False)
    assert res.exit_code == 2, res.output
    assert needle in res.stderr, res.stderr
    assert "Traceback" not in res.output
    assert res.stderr.count("error:") == 1
    assert snapshot(files, tmp_path) == before  # nothing created, changed or left behind


def test_there_are_at_least_forty_cases():
    assert len(CASES) >= 40 and len({c[0] for c in CASES}) == len(CASES)


@pytest.mark.parametrize(("call", "needle"), [
    (lambda t, f: api.pack(7, t / "p.h5"), "expected a path, a mapping"),
    (lambda t, f: api.pack({"scene": {"kind": "chain", "n_particles": -3}}, t / "p.h5"),
     "scene.n_particles"),
    (lambda t, f: api.shock({"packing": str(f / "run.h5")}, t / "r.h5"),
     "not a granshock packing file"),
    (lambda t, f: api.analyze(f / "pack.h5"), "not a granshock run file"),
    (lambda t, f: api.sweep({"base": CHAIN, "axes": {"piston.speed": []}}, t / "out"),
     "at least one value"),
    (lambda t, f: api.report([t / "nothing"]), "no such sweep directory or run file"),
], ids=["pack-type", "pack-range", "shock-run-as-packing", "analyze-packing", "sweep-empty",
        "report-missing"])
def test_the_api_raises_input_errors(call, needle, files, tmp_path):
    before = snapshot(files, tmp_path)
    with pytest.raises(InputError, match=needle.replace(".", r"\.")):
        call(tmp_path, files)
    assert snapshot(files, tmp_path) == before


def test_debug_shows_the_traceback(tmp_path):
    res = runner.invoke(app, ["--debug", "pack", str(tmp_path / "nope.yaml")])
    assert res.exit_code == 2 and "Traceback" in res.output and "InputError" in res.output
