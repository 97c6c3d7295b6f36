"""Same config and seed, same bits (issue 13): two packings, two runs, and runs
on 1 and 2 threads above the size where the parallel kernels take over. Resume
is checked bit for bit in test_shock_cli.py (a checkpoint, and kill -9) and
test_interruptions.py (SIGINT / SIGTERM).

Bit identity holds on one machine and build: two CPUs may pick other OpenBLAS
kernels and round the packing's Newton polish differently (docs/reproducibility.md),
so nothing here compares with a file made elsewhere; make test-portable reruns
the tests marked portable under other kernels, where each must hold again."""

from __future__ import annotations

from pathlib import Path

import h5py
import numba
import numpy as np
import pytest
from typer.testing import CliRunner

from granshock_cli.cli import app
from granshock_cli.md import jit
from granshock_cli.md.fire import fire_kernel
from granshock_cli.md.integrate import verlet_kernel

runner = CliRunner()
TIMING = ("wall_seconds", "particle_steps_per_second")
N = 300


def datasets(path: Path) -> dict[str, np.ndarray]:
    """Every dataset of a file but the timings (attributes hold the provenance:
    dates, host, thread count, which differ by design)."""
    out = {}
    with h5py.File(path) as f:
        f.visititems(lambda n, o: out.__setitem__(n, o[()])
                     if isinstance(o, h5py.Dataset) and not any(t in n for t in TIMING)
                     else None)
    return out


def assert_same_bits(a: Path, b: Path) -> None:
    da, db = datasets(a), datasets(b)
    assert sorted(da) == sorted(db)
    differ = [n for n in da if not np.array_equal(da[n], db[n])]
    assert differ == []


def invoke(command: str, config: Path, text: str, output: Path, threads: int) -> None:
    """Write ``text`` to ``config`` and run ``granshock COMMAND`` on it."""
    config.write_text(text)
    res = runner.invoke(app, [command, str(config), "-o", str(output), "-q", "--threads",
                              str(threads)])
    assert res.exit_code == 0, res.output


def pack_and_shock(tmp: Path, threads: int, tag: str) -> tuple[Path, Path]:
    pack, run = tmp / f"p{tag}.h5", tmp / f"r{tag}.h5"
    invoke("pack", tmp / "pack.yaml", f"scene: {{kind: disordered, n_particles: {N}, "
           "aspect_ratio: 8.0, seed: 7}\ntarget: {delta0: 1.0e-3}\n", pack, threads)
    invoke("shock", tmp / "shock.yaml", f"packing: {pack}\npiston: {{speed_ratio: 10.0}}\n"
           "analysis: {c0: theory}\ncheckpoint: {every: 0}\nrecord: {every: 10}\n", run,
           threads)
    return pack, run


@pytest.mark.portable  # make test-portable reruns it under other CPU kernels
def test_two_runs_of_one_config_and_seed_are_bit_identical(tmp_path):
    (pa, ra), (pb, rb) = (pack_and_shock(tmp_path, 1, t) for t in "ab")
    assert_same_bits(pa, pb)
    assert_same_bits(ra, rb)


def test_the_comparison_sees_a_different_seed(tmp_path):
    """The check can fail: another seed is another packing, dataset by dataset."""
    pa, _ = pack_and_shock(tmp_path, 1, "a")
    cfg = tmp_path / "pack.yaml"
    invoke("pack", cfg, cfg.read_text().replace("seed: 7", "seed: 8"), tmp_path / "p8.h5", 1)
    with pytest.raises(AssertionError):
        assert_same_bits(pa, tmp_path / "p8.h5")


@pytest.mark.portable
def test_one_and_two_threads_give_the_same_bits_above_the_serial_threshold(tmp_path):
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs NUMBA_NUM_THREADS >= 2")
    # the parallel builds run at this size on 2 threads (tests lower the threshold
    # from 4096 to 64 with GRANSHOCK_PARALLEL_MIN, see conftest.py)
    assert N >= jit.PARALLEL_MIN
    jit.set_threads(2)
    assert fire_kernel.for_size(N) is fire_kernel.parallel
    assert verlet_kernel.for_size(N) is verlet_kernel.parallel
    p1, r1 = pack_and_shock(tmp_path, 1, "1")
    p2, r2 = pack_and_shock(tmp_path, 2, "2")
    with h5py.File(r2) as f:
        assert f["parameters"].attrs["threads"] == 2
    assert_same_bits(p1, p2)
    assert_same_bits(r1, r2)
