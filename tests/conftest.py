"""Shared fixtures: tiny seeded systems and one small jammed packing per session."""

from __future__ import annotations

import os

# Two Numba threads must exist for the thread-independence tests, even on a
# one-core runner; and the parallel builds must be exercised at test sizes.
os.environ.setdefault("NUMBA_NUM_THREADS", "2")
os.environ.setdefault("GRANSHOCK_PARALLEL_MIN", "64")

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.jit import set_threads
from granshock_cli.md.system import Box, System

# One thread unless a test asks for more: on a shared 2-core machine a parallel
# region waits at its barrier for whichever core another process holds.
set_threads(1)


@pytest.fixture(autouse=True)
def _one_thread():
    """Commands set the thread count for the process; put it back after each test."""
    yield
    set_threads(1)


def random_system(n=200, seed=0, law=None, lx=16.0, ly=12.0, skin=0.1, overlap_scale=1.0):
    """Random (not force-balanced) disks in a walled, y-periodic box."""
    rng = np.random.default_rng(seed)
    radius = 0.5 * rng.uniform(0.8, 1.2, n) * overlap_scale
    pos = np.column_stack([rng.uniform(0.2, lx - 0.2, n), rng.uniform(0.0, ly, n)])
    vel = rng.normal(scale=1e-3, size=(n, 2))
    law = law or ContactLaw()
    return System(pos, vel, radius, np.pi * radius**2, Box(0.0, lx, ly), law, skin=skin)


@pytest.fixture
def make_system():
    return random_system


def pack_config(**overrides) -> cfgmod.PackConfig:
    data = {"scene": {"kind": "disordered", "n_particles": 300, "seed": 3}}
    for path, value in overrides.items():
        node = data
        keys = path.split("__")
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        node[keys[-1]] = value
    return cfgmod.validate(cfgmod.PackConfig, data, "test")


@pytest.fixture(scope="session")
def jammed_path(tmp_path_factory):
    """A session copy of the stored jammed packing (tests/data/jammed_300.h5, see
    make_fixtures.py): a run on a packing caches its c0 in the packing file, and
    a test must never change a tracked file (one did, unnoticed)."""
    import shutil

    from tests.data.make_fixtures import JAMMED

    copy = tmp_path_factory.mktemp("fixtures") / JAMMED.name
    shutil.copyfile(JAMMED, copy)
    return copy


@pytest.fixture(scope="session")
def jammed(jammed_path):
    """A jammed disordered packing, N = 300, delta0 = 1e-3, read from tests/data."""
    from granshock_cli.storage import read_packing

    return read_packing(jammed_path)


# A short run with trajectory frames on a copy of the stored packing (a run
# caches c0 in its packing file, so never on the stored one): a frame every 5th
# record (record 0 is the initial frame) and the final one, about 20 in all.
FRAMES_RUN = {"piston": {"speed_ratio": 10.0}, "analysis": {"c0": "theory"},
              "checkpoint": {"every": 0},
              "record": {"n_records": 60, "trajectory": True, "trajectory_every": 5}}


@pytest.fixture(scope="session")
def frames_run(tmp_path_factory, jammed_path):
    """(run file with trajectory frames, its packing file), built once per session."""
    import shutil

    from granshock_cli import api

    tmp = tmp_path_factory.mktemp("frames_run")
    packing = tmp / "packing.h5"
    shutil.copyfile(jammed_path, packing)
    run = tmp / "run.h5"
    api.shock({**FRAMES_RUN, "packing": str(packing)}, run, threads=1)
    return run, packing
