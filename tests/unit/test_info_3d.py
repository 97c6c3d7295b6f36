"""``granshock info`` of 3D files (the fcc crystal's packing and a run of it, built by
hand): the box with its z period, the dimension and the volume; a 2D file's box as
it was."""

from __future__ import annotations

import pytest

from granshock_cli import info
from granshock_cli.cli.info import headline
from tests.unit.export.fcc_files import write_fcc_packing, write_fcc_run


@pytest.mark.parametrize("kind", ["packing", "run"])
def test_a_3d_file_describes_its_box(kind, tmp_path):
    packing = write_fcc_packing(tmp_path / "fcc.h5")
    path = tmp_path / "fcc.h5"
    if kind == "run":
        path = tmp_path / "run.h5"
        write_fcc_run(path, packing)
    d = info.describe_file(path)
    box = packing.box
    assert d["readable"] and d["n_particles"] == packing.n
    assert d["box"] == {"x_lo": box.x_lo, "x_hi": box.x_hi, "ly": box.ly, "lz": box.lz,
                        "dimension": 3, "volume": pytest.approx(box.volume, rel=1e-15)}
    text = "\n".join(headline(d))
    assert f"y and z periods {box.ly:.6g} and {box.lz:.6g} d" in text


def test_a_2d_file_describes_its_box_as_before(jammed_path, jammed):
    d = info.describe_file(jammed_path)
    box = jammed.box
    assert d["box"] == {"x_lo": box.x_lo, "x_hi": box.x_hi, "ly": box.ly}
    text = "\n".join(headline(d))
    assert f"y period {box.ly:.6g} d" in text and "z period" not in text
