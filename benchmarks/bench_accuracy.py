"""Speed against accuracy for every knob a shock run has (DESIGN.md section 6).

One packing (N = 4000, delta0 = 1e-3, aspect ratio 16), one piston
(u_P = 10 u_P*); each knob varied alone around its default, the rest at
defaults. Reported: wall time of the run and what the knob controls: the
energy balance error (dt), v_S and width (bins, size), and the largest change
of u_x against a run without the activation front (margin).
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

from benchmarks.common import CACHE, ensure_packing, run_json, write

PACK_SETS = ["scene.n_particles=4000", "scene.aspect_ratio=16", "target.delta0=1e-3",
             "scene.seed=2"]


def shock(pack, sets, tag):
    tmp = CACHE / "accuracy"
    tmp.mkdir(parents=True, exist_ok=True)
    cfg = tmp / "s.yaml"
    cfg.write_text(f"packing: {pack}\npiston: {{speed_ratio: 10.0}}\nanalysis: {{c0: theory}}\n"
                   "checkpoint: {every: 0}\n")
    out = tmp / f"{tag}.h5"
    cmd = [sys.executable, "-m", "granshock_cli", "shock", str(cfg), "-o", str(out), "--json",
           "-q", "--threads", "1"]
    for s in sets:
        cmd += ["--set", s]
    t = time.perf_counter()
    r = run_json(cmd)
    r["command_seconds"] = time.perf_counter() - t
    return r, out


def u_profiles(path):
    from granshock_cli.storage import read_run

    return read_run(path).profiles["u_x"]


def _du(u_ref):
    """Largest |u_x - u_x(no activation)| / u_P over the common records."""
    def extra(out, r):
        u = u_profiles(out)
        n = min(len(u), len(u_ref))
        return {"max_du_over_u_p": float(np.abs(u[:n] - u_ref[:n]).max() / r["piston_speed"])}
    return extra


def run(log=print) -> dict:
    pack = ensure_packing("disordered_4k_long", PACK_SETS)
    table = {}

    def row(knob, value, sets, extra=None):
        r, out = shock(pack, sets, f"{knob}_{value}")
        entry = {"seconds": r["wall_seconds"], "energy_balance_error": r["energy_balance_error"],
                 "v_S": r["v_S"], "width": r["width"], "dt": r["dt"], "n_steps": r["n_steps"],
                 "integrated_fraction": r["integrated_fraction"]}
        if extra:
            entry.update(extra(out, r))
        table.setdefault(knob, {})[str(value)] = entry
        log(f"  {knob} = {value}: {entry['seconds']:.2f} s, energy error "
            f"{entry['energy_balance_error']:.1e}, v_S {entry['v_S']:.5f}, width "
            f"{entry['width']:.2f}")
        return out

    for f in (0.005, 0.01, 0.02, 0.05, 0.1):
        row("dt_factor", f, [f"integration.dt_factor={f}"])
    for s in (0.05, 0.1, 0.2, 0.4):
        row("skin", s, [f"neighbors.skin={s}"])
    for b in (0.5, 1.0, 2.0, 4.0):
        row("bin_width", b, [f"record.bin_width={b}"])
    ref = row("activation", "off", ["activation.enabled=false"])
    u_ref = u_profiles(ref)
    for m in (0.0, 2.0, 10.0, 30.0):
        row("activation_margin", m, [f"activation.margin={m}"], extra=_du(u_ref))
    write("accuracy", {"packing": "N=4000, delta0=1e-3, aspect 16", "piston": "10 u_P*",
                       "knobs": table})
    return table


if __name__ == "__main__":
    print(json.dumps(run(), indent=1))
