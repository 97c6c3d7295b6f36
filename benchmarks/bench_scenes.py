"""Each scene at its minimum (issue 12, item 5): the saving of every reduction.

    python -m benchmarks.bench_scenes [chain] [crystal] [dashpot] [--repeats N]

* chain: configs/pack_chain.yaml's scene at N = 2000 (delta0 = 1e-3), pistons at
  1, 3, 10 and 30 u_P*, without a dashpot and with eta = 0.5 (issue 23, item 5):
  the run's own ``wall_seconds`` as a 1D system (the default) and with
  ``integration.reduced_models: false`` (the 2D machinery, the first build's run
  loop).
* crystal: the Fig. 3 runs of configs/sweep_crystal.yaml (N = 1500, aspect 12,
  delta0 = 0, u_P = 1e-3, eta in {0, 0.02, 0.25}) at ``scene.height: minimal``
  (3 rows) and ``full`` (10 rows).
* dashpot: the 2D Verlet step at eta = 0 as run (md.parts.NoDamping: the dashpot
  compiled out) against the same step with the dashpot compiled in, eta = 0 (a
  Dashpot part of eta = 0), on the same system, alternately.

Runs and steps are timed in this process after one untimed warm-up of each
variant (the JIT cache is loaded then), interleaved, one thread; figures are
medians, with the samples. A run's time is split into the integrator's calls
and the rest (records: profiles, fronts, observables). Each case also records the largest difference
between the two variants' records, over the scales the tests use
(tests/unit/experiment/test_run.py), as a check that the timed runs agree.
"""

from __future__ import annotations

import contextlib
import json
import sys
import time

import numpy as np

from benchmarks.bench_md import PACK_SETS
from benchmarks.common import RESULTS, ROOT, ensure_packing, environment, median, write

CHAIN_N = 2000
CHAIN_RATIOS = (1.0, 3.0, 10.0, 30.0)
CHAIN_ETAS = (0.0, 0.5)
CRYSTAL_ETAS = (0.0, 0.02, 0.25)


def _config(data: dict):
    from granshock_cli import config as cfgmod

    return cfgmod.validate(cfgmod.ShockConfig, {**data, "checkpoint": {"every": 0}}, "bench")


def _runner(cfg):
    """A function that runs ``cfg`` once on its (prebuilt) packing: its PistonLoop."""
    from granshock_cli.experiment.loop import PistonLoop
    from granshock_cli.experiment.plan import make_plan
    from granshock_cli.scenes import build

    packing = build(cfg.pack_config())
    plan = make_plan(cfg, packing)

    def once():
        r = PistonLoop(cfg, packing, plan)
        run_steps = r.vv.run
        r.integration_seconds = 0.0

        def timed(n_steps):  # the integrator's share of the run's wall_seconds
            t = time.perf_counter()
            run_steps(n_steps)
            r.integration_seconds += time.perf_counter() - t

        r.vv.run = timed
        r.start()
        r.run()
        return r

    return once


def _largest_difference(ref, red) -> dict:
    """max |red - ref| over the scale of each record (u_P for velocities, the
    piston's work for energies, ...), extensive records per grain."""
    a, b = ref.recorder.arrays(), red.recorder.arrays()
    if len(a["series/step"]) != len(b["series/step"]):
        return {"n_records": abs(len(a["series/step"]) - len(b["series/step"]))}
    ratio = ref.packing.n / red.packing.n
    u_p = ref.plan.u_p
    work = np.abs(a["series/work"]).max()
    out = {}
    for key in ("series/kinetic_energy", "series/elastic_energy", "series/work"):
        out[key] = float(np.abs(a[key] - ratio * b[key]).max() / work)
    out["series/front"] = float(np.abs(a["series/front"] - b["series/front"]).max()
                                / ref.packing.box.lx)
    out["profiles/u_x"] = float(np.abs(a["profiles/u_x"] - b["profiles/u_x"]).max() / u_p)
    sigma = np.abs(a["profiles/sigma_xx"]).max()
    out["profiles/sigma_xx"] = float(np.abs(a["profiles/sigma_xx"] - b["profiles/sigma_xx"])
                                     .max() / sigma)
    return out


def _pair(label: str, variants: dict, repeats: int, log) -> dict:
    """Time the variants' runs (name -> runner), interleaved after a warm-up."""
    last = {name: fn() for name, fn in variants.items()}  # warm-up: JIT cache, page faults
    samples = {name: [] for name in variants}
    inner = {name: [] for name in variants}
    for rep in range(repeats):
        names = list(variants) if rep % 2 == 0 else list(variants)[::-1]
        for name in names:
            last[name] = variants[name]()
            samples[name].append(last[name].wall_seconds)
            inner[name].append(last[name].integration_seconds)
    ref, red = (last[name] for name in variants)
    med = {name: median(v) for name, v in samples.items()}
    med_inner = {name: median(v) for name, v in inner.items()}
    names = list(variants)
    out = {"median_wall_seconds": med, "samples": samples,
           "saving": med[names[0]] / med[names[1]],
           "median_integration_seconds": med_inner,
           "integration_saving": med_inner[names[0]] / med_inner[names[1]],
           "n_particles": {name: r.packing.n for name, r in last.items()},
           "n_steps": ref.vv.step, "n_records": ref.recorder.n_records,
           "largest_difference": _largest_difference(ref, red)}
    log(f"  {label}: {names[0]} {med[names[0]]:.3f} s, {names[1]} {med[names[1]]:.3f} s, "
        f"saving {out['saving']:.2f}x (integration alone {out['integration_saving']:.2f}x: "
        f"{med_inner[names[0]]:.3f} s, {med_inner[names[1]]:.3f} s); largest difference "
        f"{max(out['largest_difference'].values()):.2g}")
    return out


def chain(repeats: int = 5, log=print) -> dict:
    out = {"scene": f"configs/pack_chain.yaml at N = {CHAIN_N}, delta0 = 1e-3",
           "target_saving": 10.0, "cases": {}, "saving_median": {}}
    for eta in CHAIN_ETAS:
        savings = []
        for ratio in CHAIN_RATIOS:
            base = {"scene": {"kind": "chain", "n_particles": CHAIN_N},
                    "target": {"delta0": 1.0e-3}, "piston": {"speed_ratio": ratio},
                    "dissipation": {"eta": eta}}
            variants = {
                "2d": _runner(_config({**base, "integration": {"reduced_models": False}})),
                "1d": _runner(_config(base)),
            }
            label = f"u_P = {ratio:g} u_P*" + (f", eta = {eta:g}" if eta else "")
            out["cases"][label] = case = _pair(f"chain {label}", variants, repeats, log)
            savings.append(case["saving"])
        out["saving_median"][f"eta = {eta:g}"] = median(savings)
    return out


def crystal(repeats: int = 5, log=print) -> dict:
    out = {"scene": "configs/sweep_crystal.yaml (Fig. 3): hexagonal N = 1500, aspect 12, "
           "delta0 = 0, u_P = 1e-3", "target_saving": 5.0, "cases": {}}
    for eta in CRYSTAL_ETAS:
        def cfg(height, eta=eta):
            return _config({"scene": {"kind": "hexagonal", "n_particles": 1500,
                                      "aspect_ratio": 12.0, "height": height},
                            "target": {"delta0": 0.0}, "piston": {"speed": 1.0e-3},
                            "dissipation": {"eta": eta}})
        variants = {"full": _runner(cfg("full")), "minimal": _runner(cfg("minimal"))}
        out["cases"][f"eta = {eta:g}"] = _pair(f"crystal eta {eta:g}", variants, repeats, log)
    out["saving_median"] = median([c["saving"] for c in out["cases"].values()])
    return out


@contextlib.contextmanager
def _dashpot_branches():
    """VelocityVerlet with the eta = 0 step compiled with its dashpot (a Dashpot
    part of eta = 0 instead of NoDamping)."""
    from granshock_cli.md import bundles, integrate
    from granshock_cli.md.parts import Dashpot

    def with_branches(law, eta=0.0):
        return bundles.law_terms(law, eta)._replace(damping=Dashpot(eta=float(eta)))

    integrate.law_terms = with_branches
    try:
        yield
    finally:
        integrate.law_terms = bundles.law_terms


def _step_ns(vv, n_steps: int, branches: bool) -> float:
    ctx = _dashpot_branches() if branches else contextlib.nullcontext()
    with ctx:
        t = time.perf_counter()
        vv.run(n_steps)
        return (time.perf_counter() - t) / (n_steps * vv.n_active) * 1e9


def dashpot(repeats: int = 41, log=print) -> dict:
    from granshock_cli.md.integrate import Piston, VelocityVerlet
    from granshock_cli.scenes import build
    from granshock_cli.storage import read_packing

    hexagonal = build(_config({"scene": {"kind": "hexagonal", "n_particles": 1500,
                                         "aspect_ratio": 12.0},
                               "target": {"delta0": 1e-3}}).pack_config())
    packings = {
        "jammed N=300": read_packing(ROOT / "tests/data/jammed_300.h5"),
        "crystal N=450 (minimal Fig. 3, delta0 = 1e-3)": hexagonal,
        "disordered N=1e4": read_packing(ensure_packing("disordered_10k", PACK_SETS)),
    }
    out = {"what": "ns per particle-step of the 2D Verlet step at eta = 0, dt 0.01, "
           "u_P = 1e-3", "cases": {}}
    for label, p in packings.items():
        vv = VelocityVerlet(p.system(skin=0.1), 0.01, piston=Piston(p.box.x_lo, 1e-3))
        vv.prime()
        n_steps = max(20, round(2e5 / p.n))
        for branches in (False, True):
            _step_ns(vv, n_steps, branches)  # warm-up, both builds
        samples = {"elastic": [], "branches": []}
        for rep in range(repeats):
            order = (False, True) if rep % 2 == 0 else (True, False)
            for branches in order:
                samples["branches" if branches else "elastic"].append(
                    _step_ns(vv, n_steps, branches))
        ratios = [b / e for b, e in zip(samples["branches"], samples["elastic"], strict=True)]
        case = {"median_ns": {k: median(v) for k, v in samples.items()},
                "cost_of_branches": median(ratios) - 1.0,
                "cost_quartiles": [float(np.percentile(ratios, 25) - 1.0),
                                   float(np.percentile(ratios, 75) - 1.0)],
                "samples": samples, "n_steps_per_sample": n_steps}
        out["cases"][label] = case
        log(f"  dashpot {label}: elastic {case['median_ns']['elastic']:.1f} ns, branches "
            f"{case['median_ns']['branches']:.1f} ns: cost {100 * case['cost_of_branches']:+.1f} %"
            f" (quartiles {100 * case['cost_quartiles'][0]:+.1f}, "
            f"{100 * case['cost_quartiles'][1]:+.1f})")
    return out


SUITES = {"chain": chain, "crystal": crystal, "dashpot": dashpot}


def run(log=print, names=None, repeats=None) -> dict:
    """The suites ``names`` (default all) into benchmarks/results/scenes.json, each
    with its own number of repeats unless ``repeats`` is given (a loaded machine);
    the suites not run keep their last results there."""
    from granshock_cli.md.jit import set_threads

    set_threads(1)
    path = RESULTS / "scenes.json"
    out = json.loads(path.read_text()) if path.exists() else {}
    last = out.pop("environment", None)
    for suite in out.values():  # the machine a kept suite was measured on stays with it
        suite.setdefault("environment", last)
    kw = {} if repeats is None else {"repeats": repeats}
    for name in names or SUITES:
        out[name] = {**SUITES[name](log=log, **kw), "environment": environment()}
    write("scenes", out)
    return out


if __name__ == "__main__":
    args = sys.argv[1:]
    n_rep = None
    if "--repeats" in args:
        k = args.index("--repeats")
        n_rep = int(args[k + 1])
        del args[k:k + 2]
    run(names=args or None, repeats=n_rep)
