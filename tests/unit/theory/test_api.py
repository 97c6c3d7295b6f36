"""The package granshock_cli.theory as a whole: its public names, layering, broadcasting."""

from __future__ import annotations

import importlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from granshock_cli import theory as th

SUBMODULES = ("chain", "shock", "master", "thermal", "solitary", "potential", "steady", "hugoniot",
              "elastic", "jamming")


def test_public_api_is_reexported_from_exactly_one_module():
    # Callers write theory.<name>: every submodule's public name is in the package's
    # __all__, and each is defined in exactly one submodule (no copies).
    owners = {}
    for name in SUBMODULES:
        module = importlib.import_module(f"granshock_cli.theory.{name}")
        for public in module.__all__:
            assert public not in owners, f"{public} in {owners.get(public)} and {name}"
            owners[public] = name
            assert getattr(th, public) is getattr(module, public)
    assert set(owners) == set(th.__all__)
    assert len(th.__all__) == len(set(th.__all__))


def test_theory_imports_only_material_below_it():
    # The theory sits just above md: importing it must load no other granshock module
    # and, in particular, not Numba (a fresh interpreter, so earlier imports do not count;
    # run from the checkout that holds the package under test, so it is the one imported).
    root = Path(th.__file__).resolve().parents[2]
    code = (
        "import sys; import granshock_cli.theory; "
        "print(sorted(m for m in sys.modules if m.startswith('granshock_cli') "
        "and not m.startswith('granshock_cli.theory'))); print('numba' in sys.modules)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root
    ).stdout.split("\n")
    assert out[0] == "['granshock_cli', 'granshock_cli.md', 'granshock_cli.md.material']"
    assert out[1] == "False"


def test_vectorisation_broadcasts():
    u = np.geomspace(1e-6, 1e-1, 5)[:, None]
    d0 = np.array([0.0, 1e-4, 1e-3])[None, :]
    assert th.shocked_overlap(u, d0).shape == (5, 3)
    assert th.shock_speed(u, d0).shape == (5, 3)
    ds = th.shocked_overlap(u, d0)
    for f in (
        th.shock_speed_from_overlap,
        th.piston_speed_from_overlap,
        th.thermal_energy,
        th.thermal_energy_ratio,
        th.shock_curvature,
        th.dyakov_parameter_theory,
    ):
        assert np.shape(f(ds, d0)) == (5, 3)
    v = th.shock_speed(u, d0)
    assert th.overlap_from_shock_speed(v, d0).shape == (5, 3)
    assert th.critical_viscosity(v, d0).shape == (5, 3)
    assert th.solitary_overlap(v, d0).shape == (5, 3)
    assert th.effective_potential(ds, v, d0).shape == (5, 3)
    assert th.sound_speed(d0).shape == (1, 3)
    assert th.master_curve(np.ones((2, 4))).shape == (2, 4)
    assert th.energy_budget_per_grain(ds, d0).residual.shape == (5, 3)
    assert th.hugoniot(u, v, 1.0, d0).pressure.shape == (5, 3)
    # element-wise equality with scalar calls: same algorithm, same result to round-off
    assert th.shock_speed(u, d0)[2, 1] == pytest.approx(
        float(th.shock_speed(float(u[2, 0]), float(d0[0, 1]))), rel=1e-14
    )


@pytest.mark.parametrize(
    "call",
    [
        lambda: th.sound_speed(-1e-3),
        lambda: th.shock_speed(1e-3, 1e-3, alpha=1.5),
        lambda: th.critical_viscosity(0.3, -1e-3),
        lambda: th.effective_potential(1e-3, 0.3, -1e-3),
    ],
)
def test_arguments_are_checked_everywhere(call):
    # negative overlaps and alpha < 2 (a concave force law) are refused, not computed
    with pytest.raises(ValueError):
        call()
