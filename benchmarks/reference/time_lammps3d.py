"""Timing of LAMMPS's 3D piston decks at N ~ 10^4 (a benchmark, not a test).

Two studies, written to benchmarks/results/lammps3d.json with the CPU model and
the load average:

- ``pairs``: the three pair styles of in.flatwall3d that give granshock's law
  (granular hertz, gran/hertz/history, lepton/sphere) and the 3D form of the
  frozen-layer deck in.frozen, serial, a short run on the same packings, to
  pick LAMMPS's best serial 3D deck;
- ``throughput``: in.flatwall3d with the fastest pair style (gran/hertz/history)
  and in.frozen in 3D, particle-steps per second on the fcc crystal and the
  polydisperse configuration, serial and mpi2, repeats interleaved, median.

Usage: python time_lammps3d.py [pairs|throughput|all] [--repeat 3] [--data FILE ...] [--out NAME]
(``--data``: e.g. granshock's 3D packing exported as LAMMPS data, timed on the same decks.)
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
import lammps_ref as lr
import lammps_ref3d as l3

from benchmarks import common

HERE = Path(__file__).resolve().parent

SCENES = {"fcc_50x10x10": lambda: l3.fcc_crystal(50, 10, 10, delta0=1e-3),
          "random_40x16x16": lambda: l3.random_config3d(40, 16, 16, seed=1)}
COMMON = {"dt": 0.01, "skin": 0.1, "u_piston": 1e-3, "nwarm": 200}


def frozen3d_deck(work: Path) -> Path:
    """in.frozen in 3D: ``dimension 3`` and no ``fix enforce2d`` (an error in 3D),
    nothing else; written to ``work`` so that in.frozen itself stays as it is."""
    text = (HERE / "in.frozen").read_text(encoding="ascii")
    edits = (("dimension   2\n", "dimension   3\n"),
             ("fix          2d    all enforce2d\n", ""))
    for old, new in edits:
        if text.count(old) != 1:
            raise RuntimeError(f"in.frozen changed: {old.strip()!r} not found once")
        text = text.replace(old, new)
    deck = work / "in.frozen3d"
    deck.write_text(text, encoding="ascii")
    return deck


def run_frozen3d(deck: Path, data: Path, nsteps: int, mode: str = "serial") -> dict:
    """The frozen-layer deck in 3D (gran/hertz/history), timed run only."""
    cmd, env = lr.lammps_command(mode)
    args = ["-in", str(deck), "-log", "none", "-nocite", "-var", "data", str(data),
            "-var", "style", "hertzhist", "-var", "nsteps", str(nsteps),
            "-var", "nwarm", str(COMMON["nwarm"]), "-var", "uP", lr._f(COMMON["u_piston"])]
    proc = subprocess.run(cmd + args, cwd=deck.parent, env=env, capture_output=True,
                          text=True, check=False)
    if proc.returncode != 0 or "FROZEN_TIMED_RUN" not in proc.stdout:
        raise RuntimeError("in.frozen3d failed:\n" + (proc.stdout + proc.stderr)[-2000:])
    timed = proc.stdout.split("FROZEN_TIMED_RUN", 1)[1]
    return lr.loop_timing(lr._LOOP_RE.search(timed), timed)


def sample(kind: str, data: Path, nsteps: int, mode: str, deck: Path | None) -> dict:
    """One timed run: a pair style of in.flatwall3d, or ``frozen`` for in.frozen3d."""
    load = os.getloadavg()[0]
    if kind == "frozen":
        r = run_frozen3d(deck, data, nsteps, mode)
    else:
        r = l3.run_lammps3d(data, nsteps, COMMON["dt"], COMMON["skin"], COMMON["u_piston"],
                            mode, nwarm=COMMON["nwarm"], pair=kind)
    keep = ("particle_steps_per_second", "particle_steps_per_cpu_second", "cpu_use_percent",
            "loop_time_s", "procs", "n_atoms", "kinetic_energy", "piston_force")
    return {"load_1min_before": load, **{k: r.get(k) for k in keep}}


def scene_files(work: Path, data_files) -> dict[str, Path]:
    """The built-in scenes written to ``work``, or the given data files (e.g. a
    granshock 3D packing exported as LAMMPS data) by their stems."""
    if data_files:
        return {Path(d).stem: Path(d).resolve() for d in data_files}
    return {name: l3.write_lammps_data3d(work / f"{name}.data", **build())
            for name, build in SCENES.items()}


def data_atoms(path: Path) -> int:
    """The atom count of a LAMMPS data file's header."""
    with open(path, encoding="ascii") as fh:
        for line in fh:
            if line.strip().endswith(" atoms"):
                return int(line.split()[0])
    raise ValueError(f"{path}: no 'N atoms' line")


def study(cases, datas: dict[str, Path], nsteps: int, repeat: int, work: Path) -> dict:
    """Interleaved repeats of every (kind, mode) on every data file; medians of the rates."""
    deck = frozen3d_deck(work)
    scenes = list(datas)
    runs = {f"{name}/{kind}/{mode}": [] for name in scenes for kind, mode in cases}
    for rep in range(repeat):
        for name in scenes:
            for kind, mode in cases:
                s = sample(kind, datas[name], nsteps, mode, deck)
                runs[f"{name}/{kind}/{mode}"].append(s)
                print(f"{rep} {name} {kind} {mode}: {s['particle_steps_per_second']:.3e} "
                      f"(load {s['load_1min_before']:.2f})", flush=True)
    return {key: {"median_particle_steps_per_second":
                  statistics.median(s["particle_steps_per_second"] for s in samples),
                  "samples": samples} for key, samples in runs.items()}


def merged(old: dict | None, new: dict) -> dict:
    """``new`` with the samples of ``old`` (a session with the same settings) in front,
    medians over both: repeated sessions on a shared machine pool into one figure."""
    if not old or old["settings"] != new["settings"]:
        return new
    runs = {}
    for key, run in new["runs"].items():
        samples = old["runs"].get(key, {"samples": []})["samples"] + run["samples"]
        runs[key] = {"median_particle_steps_per_second":
                     statistics.median(x["particle_steps_per_second"] for x in samples),
                     "samples": samples}
    return {"settings": new["settings"], "sessions": old.get("sessions", 1) + 1, "runs": runs}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("what", choices=("pairs", "throughput", "all"), nargs="?", default="all")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--pair", default="hertzhist", help="in.flatwall3d's pair style to time")
    ap.add_argument("--pair-steps", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--data", nargs="+", default=None,
                    help="time these 3D data files instead of the built-in scenes")
    ap.add_argument("--out", default="lammps3d", help="results name (benchmarks/results/)")
    ap.add_argument("--append", action="store_true",
                    help="add the throughput samples to the recorded ones (same settings)")
    ns = ap.parse_args(argv)
    path = common.RESULTS / f"{ns.out}.json"
    out = json.loads(path.read_text())["studies"] if path.exists() else {}
    with tempfile.TemporaryDirectory(prefix="lmp_time3d_") as tmp:
        work = Path(tmp)
        datas = scene_files(work, ns.data)
        scenes = {name: {"data": str(p), "n_atoms": data_atoms(p)} for name, p in datas.items()}
        if ns.what in ("pairs", "all"):
            cases = [(k, "serial") for k in ("granular", "hertzhist", "lepton", "frozen")]
            out["pairs"] = {"settings": {**COMMON, "nsteps": ns.pair_steps, "mode": "serial"},
                            "runs": study(cases, datas, ns.pair_steps, ns.repeat, work)}
        if ns.what in ("throughput", "all"):
            cases = [(ns.pair, "serial"), (ns.pair, "mpi2"), ("frozen", "serial"),
                     ("frozen", "mpi2")]
            new = {"settings": {**COMMON, "nsteps": ns.steps, "pair": ns.pair},
                   "runs": study(cases, datas, ns.steps, ns.repeat, work)}
            out["throughput"] = merged(out.get("throughput") if ns.append else None, new)
    print(common.write(ns.out, {"deck": "benchmarks/reference/in.flatwall3d",
                                    "scenes": scenes, "studies": out}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
