"""The first frame as a packing: walls placed where they carry the load across the
mid-plane, against a triangular lattice's closed form and a granshock packing's own
walls; delta0 of the lattice, whose every contact overlaps by the same delta."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granshock_cli.ingest import packing as first_frame
from granshock_cli.md.contact import ContactLaw
from granshock_cli.scenes.packing import masses

HERTZ = ContactLaw(2.5, "hertz", 1.0)


def lattice(delta, n_cols=12, n_rows=8):
    """Columns along y of disks R = 1/2 at spacing a = 1 - delta, every contact delta."""
    a = 1.0 - delta
    x = np.repeat(np.arange(n_cols) * a * math.sqrt(3.0) / 2.0 + 0.5, n_rows)
    y = (np.tile(np.arange(n_rows), n_cols) + 0.5 * np.repeat(np.arange(n_cols) % 2, n_rows)) * a
    radius = np.full(n_cols * n_rows, 0.5)
    return np.c_[x, y], radius, n_rows * a


def test_lattice_walls_carry_its_load_at_the_closed_form_overlap():
    delta = 1e-3
    pos, radius, ly = lattice(delta)
    free = first_frame.free_system(pos, 0 * pos, radius, masses(radius, "disk"), ly, HERTZ)
    lo, hi = first_frame.wall_planes(free)
    # per disk of a column: two contacts at 30 degrees, each f = 4/3 sqrt(1/4) delta^1.5,
    # against one wall contact 4/3 sqrt(1/2) w^1.5: w = (sqrt(3) (2/3) / (4/3 sqrt(1/2)))^(2/3)
    w = (math.sqrt(3.0) * (2.0 / 3.0) / (4.0 / 3.0 * math.sqrt(0.5))) ** (2.0 / 3.0) * delta
    edge_lo, edge_hi = (pos[:, 0] - radius).min(), (pos[:, 0] + radius).max()
    assert lo - edge_lo == pytest.approx(w, rel=1e-9)
    assert edge_hi - hi == pytest.approx(w, rel=1e-9)


def test_lattice_delta0_is_its_one_overlap():
    delta = 2e-3
    pos, radius, ly = lattice(delta)
    diag = first_frame.measure(pos, radius, masses(radius, "disk"), ly, HERTZ)
    assert diag["delta0"] == pytest.approx(delta, rel=1e-9)
    assert diag["rattler_fraction"] == 0.0


def test_a_granshock_packing_gets_its_own_walls_back(jammed):
    free = first_frame.free_system(jammed.pos, 0 * jammed.pos, jammed.radius, jammed.mass,
                                   jammed.box.ly, jammed.law)
    lo, hi = first_frame.wall_planes(free)
    # its walls balance its grains to the protocol's residual (force_tol 1e-9 of a
    # contact force): the planes come back to ~1e-9 of an overlap
    assert lo == pytest.approx(jammed.box.x_lo, abs=1e-9 * jammed.diagnostics["delta0"])
    assert hi == pytest.approx(jammed.box.x_hi, abs=1e-9 * jammed.diagnostics["delta0"])


def test_an_unloaded_packing_gets_walls_at_its_edges():
    pos, radius, ly = lattice(-1e-3)  # spacing above the diameter: no contact
    free = first_frame.free_system(pos, 0 * pos, radius, masses(radius, "disk"), ly, HERTZ)
    assert first_frame.wall_planes(free) == ((pos[:, 0] - radius).min(),
                                              (pos[:, 0] + radius).max())
