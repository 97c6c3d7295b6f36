"""``make bench``: every benchmark, results in benchmarks/results/*.json.

    python -m benchmarks.run [md] [md3d] [fire_step] [pack] [shock] [sweep] [scenes] [startup]
                             [import_memory]

(the speed/accuracy study is make accuracy: benchmarks/accuracy.py)
"""

from __future__ import annotations

import sys

from benchmarks import (
    bench_fire_step,
    bench_import,
    bench_md,
    bench_md3d,
    bench_pack,
    bench_scenes,
    bench_shock,
    bench_startup,
    bench_sweep,
)
from benchmarks.common import reference_available

SUITES = {"md": bench_md.run, "md3d": bench_md3d.run, "fire_step": bench_fire_step.run,
          "pack": bench_pack.run,
          "shock": bench_shock.run, "sweep": bench_sweep.run, "scenes": bench_scenes.run,
          "startup": bench_startup.run, "import_memory": bench_import.run}


def main(argv=None) -> int:
    names = (argv if argv is not None else sys.argv[1:]) or list(SUITES)
    if not reference_available():
        print("reference engines not installed (.venv-ref): granshock alone is measured; "
              "make bench installs them", file=sys.stderr)
    for name in names:
        print(f"== {name}", flush=True)
        SUITES[name](log=lambda msg: print(msg, flush=True))
    print("results in benchmarks/results/", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
