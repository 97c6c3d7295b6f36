"""The envelope figure draws what it is given: the reason codes, the admitted outline
per alpha, and each grid point at its (delta0, u_P), delta0 = 0 in its own strip."""

from __future__ import annotations

import numpy as np

from granshock_cli.report.style import plt
from tests.validation.extremes_figures import by_dimension, plot_envelope, vacuum_x


def envelope(alpha):
    d0 = np.logspace(-6, -1, 6)
    u = np.logspace(-9, 0, 10)
    codes = np.zeros((10, 6), int)
    codes[-2:, :] = 1  # too fast
    codes[:, -1] = 2  # delta0 above max_overlap
    codes[:3, :] = 3  # too weak
    return {"alpha": alpha, "n_particles": 100, "max_overlap": 0.1, "delta0": d0.tolist(),
            "u_p": u.tolist(), "u_star": (d0 ** (alpha / 2)).tolist(), "codes": codes.tolist(),
            "reasons": ["admitted", "fast", "compressed", "weak", "short", "other"]}


POINTS = [
    {"outcome": "ran", "piston_speed": 1e-4, "delta0": 1e-5, "alpha": 2.5, "scene": "disordered"},
    {"outcome": "refused", "u_p_requested": 0.5, "delta0_target": 1e-5, "alpha": 3.0,
     "scene": "chain"},
    {"outcome": "ran", "piston_speed": 1e-2, "delta0": 0.0, "alpha": 2.5, "scene": "chain"},
    {"outcome": "refused", "u_p_requested": float("nan"), "delta0_target": 0.0, "alpha": 2.5,
     "scene": "chain"},  # a speed_ratio where u_P* = 0: no u_P to draw
    {"outcome": "failed", "u_p_requested": 1e-3, "delta0_target": 1e-3, "alpha": 2.0,
     "scene": "disordered"},
]


def test_the_envelope_shows_the_codes_outlines_and_points():
    fig, ax = plt.subplots()
    envs = [envelope(2.5), envelope(3.0)]
    plot_envelope(envs, POINTS, ax)
    mesh = ax.collections[0]
    assert np.array_equal(np.asarray(mesh.get_array()).reshape(10, 6), envs[0]["codes"])
    drawn = [(ln.get_xdata()[0], ln.get_ydata()[0], ln.get_marker()) for ln in ax.lines
             if len(ln.get_xdata()) == 1]
    assert (1e-5, 1e-4, "o") in drawn and (1e-5, 0.5, "x") in drawn
    assert (vacuum_x(envs[0]), 1e-2, "D") in drawn  # delta0 = 0 in the strip
    assert (1e-3, 1e-3, "s") in drawn
    assert len(drawn) == 4
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert sum("admitted" in t for t in labels) == 2
    assert {"refused (2.5): fast", "refused (2.5): compressed", "refused (2.5): weak"} <= set(
        labels) and not any("short" in t for t in labels)
    plt.close(fig)


def test_each_dimension_is_its_own_panel():
    """Spheres' points go with the 3D envelope only, rows and envelopes without a
    dimension (files from before 3D) with the 2D one; an fcc point is a triangle."""
    env3 = {**envelope(2.5), "dimension": 3}
    sphere = {**POINTS[0], "dimension": 3, "scene": "fcc"}
    refused = {**POINTS[1], "dimension": 3, "scene": "hexagonal"}
    panels = by_dimension([envelope(2.5), env3, envelope(3.0)], [*POINTS, sphere, refused])
    assert list(panels) == [2, 3]
    assert [e["alpha"] for e in panels[2][0]] == [2.5, 3.0] and panels[3][0] == [env3]
    assert panels[2][1] == POINTS and panels[3][1] == [sphere, refused]
    fig, ax = plt.subplots()
    plot_envelope(*panels[3], ax)
    drawn = [ln.get_marker() for ln in ax.lines if len(ln.get_xdata()) == 1]
    assert drawn == ["^", "x"]
    assert "spheres" in ax.get_title()
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "ran: fcc" in labels and "ran: hexagonal" not in labels  # only refused here
    plt.close(fig)
