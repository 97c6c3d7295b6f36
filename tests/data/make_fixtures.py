"""Build the stored test fixtures (run once; the result is checked into git).

    python -m tests.data.make_fixtures

``jammed_300.h5``: a jammed disordered packing, N = 300, delta0 = 1e-3, seed 3,
the default protocol. Tests read it instead of running FIRE every session;
tests/unit/scenes/test_disordered.py checks that rebuilding it gives the
same packing, to the tolerances of tests/data/compare.py: bit for bit only on
the CPU that built it (docs/reproducibility.md).
"""

from __future__ import annotations

from pathlib import Path

from granshock_cli import config as cfgmod

HERE = Path(__file__).resolve().parent
JAMMED = HERE / "jammed_300.h5"
JAMMED_CONFIG = {"scene": {"kind": "disordered", "n_particles": 300, "seed": 3},
                 "target": {"delta0": 1e-3}}


def jammed_config() -> cfgmod.PackConfig:
    return cfgmod.validate(cfgmod.PackConfig, JAMMED_CONFIG, "fixture")


def main() -> None:
    from granshock_cli.experiment.source import build_and_write
    from granshock_cli.md.jit import set_threads

    set_threads(1)
    build_and_write(jammed_config(), JAMMED, threads=1)
    print(JAMMED)


if __name__ == "__main__":
    main()
