"""The report's pictures of a 3D run: the spheres' section by the mid-plane z = Lz/2
against a naive computation and the fcc crystal's closed form; the snapshot and the
movie draw those circles and say so; a 2D run's pictures get the arrays they had."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pytest

from granshock_cli import storage
from granshock_cli.export.frames import open_source
from granshock_cli.md.system import Box
from granshock_cli.report import movie
from granshock_cli.report import run_figures as rf
from granshock_cli.report.data import Run
from tests.unit.export.fcc_files import fcc_packing, write_fcc_packing, write_fcc_run


def naive_section(pos, radius, lz):
    """Each sphere on its own: its centre's z distance to the plane z = lz / 2 or to
    that plane's images a period away, and the circle the nearest one cuts."""
    out = []
    for (_, _, z), r in zip(pos, radius, strict=True):
        dz = min(abs(z - (0.5 + k) * lz) for k in range(-3, 3))
        out.append(math.sqrt(r * r - dz * dz) if dz < r else 0.0)
    return np.array(out)


def test_the_fcc_mid_plane_cuts_one_layer_of_spheres_through_their_centres():
    """lz = n a and the lattice's z planes are a / 2 apart, so z = lz / 2 is the lattice
    plane m = n: its spheres (1 in 2n) are cut through their centres (radius R), the
    next planes are a / 2 = 0.707 d > R away and missed."""
    packing = fcc_packing(nx=4, n=2)
    cut = rf.section_radius(packing.pos, packing.radius, packing.box.lz)
    on_plane = np.isclose(packing.pos[:, 2], 0.5 * packing.box.lz, rtol=0, atol=1e-12)
    assert on_plane.sum() == packing.n // 4
    np.testing.assert_allclose(cut[on_plane], packing.radius[on_plane], rtol=1e-12)
    assert not cut[~on_plane].any()


@pytest.mark.parametrize("shift", [0.0, 0.3, -0.45, 2.61])
def test_the_section_is_the_naive_one(shift):
    """Shifted in z (beyond the period too: 2.61 d > lz), against the naive loop."""
    packing = fcc_packing(nx=3, n=2)
    pos = packing.pos + np.array([0.0, 0.0, shift])
    lz = packing.box.lz
    got = rf.section_radius(pos, packing.radius, lz)
    np.testing.assert_allclose(got, naive_section(pos, packing.radius, lz), rtol=1e-12,
                               atol=1e-12)
    assert (got > 0).sum() >= packing.n // 6  # some cut, and not every sphere
    assert (got == 0).sum() >= packing.n // 2


def test_disks_are_drawn_as_they_are():
    pos, radius = np.ones((3, 2)), np.full(3, 0.5)
    xy, r = rf.plane_view(pos, radius, Box(0.0, 2.0, 3.0))
    assert xy is pos and r is radius  # the very arrays: the 2D pictures are unchanged
    assert rf.section_note(Box(0.0, 2.0, 3.0)) == ""


@pytest.fixture
def fcc_run_file(tmp_path):
    packing = write_fcc_packing(tmp_path / "fcc.h5")
    write_fcc_run(tmp_path / "run.h5", packing)
    return Run(tmp_path / "run.h5", storage.read_run(tmp_path / "run.h5").summary), packing


def collection(ax):
    (coll,) = ax.collections
    return coll


def test_the_3d_snapshot_draws_the_section(fcc_run_file):
    run, packing = fcc_run_file
    ax = rf.plot_snapshot(run)
    try:
        coll = collection(ax)
        last = run.frames.positions[-1]
        np.testing.assert_array_equal(coll.get_offsets(), last[:, :2])
        want = 2 * naive_section(last, packing.radius, packing.box.lz)
        np.testing.assert_allclose(coll.get_widths(), want, rtol=1e-12, atol=1e-12)
        assert 0 < np.count_nonzero(want) < packing.n
        assert "section" in ax.get_title(loc="left")
    finally:
        plt.close(ax.figure)
    from granshock_cli.report.figures import Pick, snapshot_caption

    text = snapshot_caption(Pick((run,), "steady"))
    assert f"mid-plane z = Lz/2 = {0.5 * packing.box.lz:.3g} d" in text
    assert "sqrt(R^2 - dz^2)" in text


def test_the_2d_snapshot_gets_the_positions_and_diameters(frames_run):
    run = Run(frames_run[0], storage.read_run(frames_run[0]).summary)
    ax = rf.plot_snapshot(run)
    try:
        coll = collection(ax)
        np.testing.assert_array_equal(coll.get_offsets(), run.frames.positions[-1])
        np.testing.assert_array_equal(coll.get_widths(), 2 * run.frames.radius)
        assert "section" not in ax.get_title(loc="left")
    finally:
        plt.close(ax.figure)


def test_the_3d_movie_redraws_the_section_every_frame(fcc_run_file, monkeypatch):
    """Each frame's circles are that frame's section (the spheres move in z between
    frames); the caption says what is drawn."""
    run, packing = fcc_run_file
    seen = []
    real = rf.grain_collection

    def keep(*args, **kw):
        coll = real(*args, **kw)
        seen.append(coll)
        return coll

    monkeypatch.setattr(rf, "grain_collection", keep)
    src = open_source(run.path)
    widths = []
    for _ in movie.frames_rgb(run, list(range(src.n_frames))):
        widths.append(np.array(seen[0].get_widths()))
    for w, frame in zip(widths, src.frames(), strict=True):
        np.testing.assert_allclose(w, 2 * naive_section(frame.pos, packing.radius,
                                                        packing.box.lz), atol=1e-12)
    assert not np.array_equal(widths[0], widths[-1])
    assert "sqrt(R^2 - dz^2)" in movie.caption(run, 5, 5, "gif")


def test_the_roughness_caption_names_the_cells_of_a_3d_run(fcc_run_file, frames_run):
    from granshock_cli.report.figures import fig10_caption

    run, _ = fcc_run_file
    assert "over the y-z columns" in fig10_caption([run])
    flat = Run(frames_run[0], storage.read_run(frames_run[0]).summary)
    assert "over the y strips" in fig10_caption([flat])
