"""What sets the FIRE iterations of a large packing, and whether tiles help (issue 15).

    python -m benchmarks.pack_scaling [--seeds 1 2]

One thread, delta0 = 1e-3, the default protocol (scenes/disordered.py), three
measurements written to benchmarks/results/pack_scaling.json:

1. ``same_n``: N = 10^4 at aspect ratio 4 and 40 (Lx 194 d and 604 d). If the
   iterations followed N they would be equal.
2. ``same_lx``: N = 5000 at aspect 20 and N = 10^4 at aspect 10 (Lx ~ 300 d
   both). If they followed the box length they would be equal.
3. ``join``: the tile-and-join protocol the issue proposes, tried along y (the
   periodic direction, so no kernel change is needed): two independently
   jammed N = 5000 strips (aspect 20) are stacked into one N = 10^4 box and
   relaxed together at their target pressure, FIRE to the overlap hunt's
   tolerance (1e-5) as round 1 of the protocol does. ``join_mirror`` stacks a
   strip on its own mirror image, so that the two have exactly the same box
   and only the seams are new; ``join_pair`` stacks the two seeds, rescaled in
   x to their mean length. A join is worth building (with x-periodic tiles, to
   shorten Lx) only if it takes far fewer iterations than packing the joined
   box from random positions.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from benchmarks.common import environment, write
from granshock_cli import config as cfgmod
from granshock_cli.md.fire import FireParams, minimize
from granshock_cli.md.jit import set_threads
from granshock_cli.md.law_scales import time_unit
from granshock_cli.md.system import Box, System
from granshock_cli.scenes import build, disordered
from granshock_cli.scenes.law import overlap_guess

BASE = {"scene": {"kind": "disordered", "polydispersity": 0.2}, "target": {"delta0": 1e-3}}


def pack(n: int, aspect: float, seed: int):
    raw = cfgmod.apply_overrides(BASE, [f"scene.n_particles={n}", f"scene.aspect_ratio={aspect}",
                                        f"scene.seed={seed}"])
    t = time.process_time()
    p = build(cfgmod.validate(cfgmod.PackConfig, raw, "pack_scaling"))
    row = {"n": n, "aspect_ratio": aspect, "seed": seed, "lx": p.box.lx, "ly": p.box.ly,
           "fire_iterations": p.diagnostics["fire_iterations"],
           "cpu_seconds": time.process_time() - t}
    print(f"  pack N={n} aspect {aspect} seed {seed}: {row['fire_iterations']} iterations, "
          f"Lx {p.box.lx:.0f}", flush=True)
    return p, row


def join(tiles, mirror_second: bool) -> dict:
    """Stack ``tiles`` in y (x rescaled to their mean length) and relax at their
    mean target pressure to the round tolerance; the FIRE iterations that took."""
    lx = float(np.mean([t.box.lx for t in tiles]))
    pos, y0 = [], 0.0
    for k, t in enumerate(tiles):
        q = t.pos.copy()
        q[:, 0] *= lx / t.box.lx
        if mirror_second and k % 2 == 1:
            q[:, 1] = -q[:, 1]
        q[:, 1] = np.mod(q[:, 1], t.box.ly) + y0
        y0 += t.box.ly
        pos.append(q)
    pos = np.concatenate(pos)
    law = tiles[0].law
    s = System(pos, np.zeros_like(pos), np.concatenate([t.radius for t in tiles]),
               np.concatenate([t.mass for t in tiles]), Box(0.0, lx, y0), law)
    s.reorder(np.argsort(s.pos[:, 0], kind="stable"))
    p = float(np.mean([t.diagnostics["target_pressure"] for t in tiles]))
    t0 = time.process_time()
    res = minimize(s, FireParams(force_tol=disordered.ROUND_TOL, pressure_tol=1e-5,
                                 stall_window=0, dt_max=0.3),
                   time_unit(law, overlap_guess(law, p)), p)
    row = {"n": s.n, "lx": lx, "ly": y0, "status": res.status,
           "fire_iterations": res.iterations, "cpu_seconds": time.process_time() - t0,
           "tile_strain_x": [t.box.lx / lx - 1.0 for t in tiles]}
    print(f"  join ({'mirror' if mirror_second else 'pair'}): {res.iterations} iterations",
          flush=True)
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args(argv)
    set_threads(1)
    out = {"what": __doc__.split("\n\n")[2].strip(), "same_n": [], "same_lx": [],
           "join_mirror": [], "join_pair": []}
    strips = []
    for seed in args.seeds:
        for aspect in (4.0, 40.0):
            out["same_n"].append(pack(10_000, aspect, seed)[1])
        strip, row = pack(5000, 20.0, seed)
        strips.append(strip)
        out["same_lx"].append(row)
        out["same_lx"].append(pack(10_000, 10.0, seed)[1])
        out["join_mirror"].append(join([strip, strip], mirror_second=True))
    for a, b in zip(strips[::2], strips[1::2], strict=False):
        out["join_pair"].append(join([a, b], mirror_second=False))
    out["environment_end"] = environment()
    write("pack_scaling", out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
