"""HDF5 files: round trips, the H5MD layout, atomic writes, refusals of foreign files."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from granshock_cli import provenance, storage
from granshock_cli.analysis.profiles import FIELDS
from granshock_cli.config import config_hash
from granshock_cli.errors import InputError
from granshock_cli.experiment.recorder import SERIES


def test_packing_round_trip_is_exact(jammed, tmp_path):
    path = tmp_path / "p.h5"
    storage.write_packing(path, jammed, provenance.record(1))
    back = storage.read_packing(path)
    for name in ("pos", "radius", "mass"):
        assert np.array_equal(getattr(back, name), getattr(jammed, name)), name
    assert back.box == jammed.box and back.law == jammed.law
    assert (back.kind, back.skin, back.mass_model) == (jammed.kind, jammed.skin,
                                                       jammed.mass_model)
    assert back.config == jammed.config and back.config_hash == jammed.config_hash
    assert back.diagnostics == jammed.diagnostics
    with h5py.File(path) as f:  # H5MD: a ten-line h5py script can read it
        assert f["particles/all/position/value"].shape == (1, jammed.n, 2)
        assert f["observables/pack/delta0"].attrs["unit"] == "d"
        assert f["parameters"].attrs["mass_model"] == jammed.mass_model


def sphere_packing(jammed, rng):
    """A 3D Packing from arrays (the layout a sphere packing file must hold)."""
    from dataclasses import replace

    from granshock_cli.md.system import Box
    n = 40
    box = Box(0.0, 6.0, 3.0, 2.5)
    pos = rng.uniform(0.0, 1.0, (n, 3)) * np.array([box.lx, box.ly, box.lz])
    return replace(jammed, pos=pos, radius=jammed.radius[:n], mass=jammed.mass[:n], box=box,
                   mass_model="sphere")


def test_sphere_packing_round_trip_keeps_the_third_dimension(jammed, tmp_path):
    sph = sphere_packing(jammed, np.random.default_rng(3))
    path = tmp_path / "p3.h5"
    storage.write_packing(path, sph, provenance.record(1))
    back = storage.read_packing(path)
    assert back.box == sph.box and back.box.dim == 3
    assert np.array_equal(back.pos, sph.pos)
    with h5py.File(path) as f:
        box = f["particles/all/box"]
        assert box.attrs["dimension"] == 3
        assert list(box.attrs["boundary"]) == [b"none", b"periodic", b"periodic"]
        assert np.array_equal(box["edges"][()], [6.0, 3.0, 2.5])
    # a 2D file stays as it was: no lz attribute, two edges
    flat = tmp_path / "p2.h5"
    storage.write_packing(flat, jammed, provenance.record(1))
    with h5py.File(flat) as f:
        assert "lz" not in f["parameters"].attrs
        assert f["particles/all/box/edges"].shape == (2,)
    # positions of the wrong width for the stored box are refused
    with h5py.File(path, "r+") as f:
        del f["parameters"].attrs["lz"]
    with pytest.raises(InputError, match="inconsistent"):
        storage.read_packing(path)
    rec = fake_records(3, 4, 2, np.random.default_rng(1))
    run_path = tmp_path / "r3.h5"
    storage.write_run(run_path, packing=sph, records=rec, series_units=SERIES,
                      profile_units=FIELDS, edges=np.linspace(0.0, 6.0, 5), frames=None,
                      config={"a": 1}, config_yaml="a: 1\n", config_hash=config_hash({"a": 1}),
                      provenance=provenance.record(1), plan_attrs={}, summary={},
                      packing_source="p3.h5", final_pos=sph.pos, final_vel=sph.pos * 0)
    run = storage.read_run(run_path, frames=True)
    assert run.box == sph.box and run.positions.shape == (2, sph.n, 3)


def fake_records(n_records: int, n_bins: int, n_strips: int, rng) -> dict:
    rec = {f"series/{k}": rng.normal(size=n_records) for k in SERIES}
    rec["series/step"] = np.arange(n_records) * 10
    rec["series/time"] = rec["series/step"] * 0.01
    rec.update({f"profiles/{k}": rng.normal(size=(n_records, n_bins)) for k in FIELDS})
    rec["strips"] = rng.normal(size=(n_records, n_strips))
    return rec


def test_run_round_trip(jammed, tmp_path):
    rng = np.random.default_rng(0)
    rec = fake_records(7, 12, 3, rng)
    edges = np.linspace(jammed.box.x_lo, jammed.box.x_hi, 13)
    final = jammed.pos + 0.01
    summary = {"piston_speed": 1e-3, "n_steps": 60, "note": "text", "ratio": None}
    path = tmp_path / "r.h5"
    storage.write_run(path, packing=jammed, records=rec, series_units=SERIES,
                      profile_units=FIELDS, edges=edges, frames=None, config={"a": 1},
                      config_yaml="a: 1\n", config_hash=config_hash({"a": 1}),
                      provenance=provenance.record(1),
                      plan_attrs={"dt": 0.01}, summary=summary, packing_source="p.h5",
                      final_pos=final, final_vel=np.ones_like(final))
    run = storage.read_run(path, frames=True)
    assert run.box == jammed.box
    assert run.summary == summary and run.config == {"a": 1} and run.plan["dt"] == 0.01
    for k in SERIES:
        assert np.array_equal(run.series[k], rec[f"series/{k}"]), k
    for k in FIELDS:
        assert np.array_equal(run.profiles[k], rec[f"profiles/{k}"]), k
    assert np.array_equal(run.strips, rec["strips"]) and np.array_equal(run.edges, edges)
    # the initial frame is the packing, the last one the final state
    assert list(run.frames_step) == [0, 60]
    assert np.array_equal(run.positions[0], jammed.pos)
    assert np.array_equal(run.positions[-1], final)
    storage.write_analysis(path, {"v_S": 0.2, "steady": True, "profile": {"X": [1.0]}})
    again = storage.read_run(path)
    assert again.summary["v_S"] == 0.2 and again.summary["note"] == "text"
    assert "profile" not in again.summary and again.analysis["profile"] == {"X": [1.0]}


def test_c0_cache_in_the_packing_file(jammed, tmp_path):
    path = tmp_path / "p.h5"
    storage.write_packing(path, jammed, provenance.record(1))
    assert storage.read_c0(path, "k1") is None
    storage.write_c0(path, "k1", {"c0": 0.21, "c0_err": 0.001})
    storage.write_c0(path, "k1", {"c0": 0.22, "c0_err": 0.002})  # replaced, not appended
    assert storage.read_c0(path, "k1") == {"c0": 0.22, "c0_err": 0.002}
    assert storage.read_packing(path).diagnostics == jammed.diagnostics


def test_a_failed_write_leaves_nothing(tmp_path):
    path = tmp_path / "out.h5"
    with pytest.raises(RuntimeError), storage.atomic_h5(path) as f:
        f.create_dataset("x", data=np.arange(3))
        raise RuntimeError("interrupted")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("kind", ["text", "foreign_h5", "incomplete", "run_as_packing"])
def test_files_that_are_not_packings_are_refused_by_name(kind, jammed, tmp_path):
    path = tmp_path / "x.h5"
    if kind == "text":
        path.write_text("not hdf5")
    elif kind == "foreign_h5":
        with h5py.File(path, "w") as f:
            f.attrs["creator"] = "someone else"
    elif kind == "incomplete":
        storage.write_packing(path, jammed, provenance.record(1))
        with h5py.File(path, "a") as f:
            f.attrs["complete"] = False
    else:
        with h5py.File(path, "w") as f:
            f.attrs["granshock_file"] = "run"
    with pytest.raises(InputError, match=str(path)):
        storage.read_packing(path)


def test_newer_and_edited_files_are_refused(jammed, tmp_path):
    path = tmp_path / "p.h5"
    storage.write_packing(path, jammed, provenance.record(1))
    with h5py.File(path, "a") as f:
        f.attrs["format_version"] = storage.FORMAT_VERSION + 1
    with pytest.raises(InputError, match="written by a newer granshock"):
        storage.read_packing(path)
    storage.write_packing(path, jammed, provenance.record(1))
    with h5py.File(path, "a") as f:  # someone edits the stored config by hand
        f["parameters"].attrs["config_json"] = f["parameters"].attrs["config_json"].replace(
            '"seed": 3', '"seed": 4')
    with pytest.raises(InputError, match="does not match its hash"):
        storage.read_packing(path)


# ---- what export and info read --------------------------------------------------


def test_iter_frames_reads_the_frames_one_by_one(frames_run):
    run_path, _ = frames_run
    run = storage.read_run(run_path, frames=True)
    frames = list(storage.iter_frames(run_path))
    assert [f[0] for f in frames] == run.frames_step.tolist()
    assert [f[1] for f in frames] == run.frames_time.tolist()
    for f, pos in zip(frames, run.positions, strict=True):
        np.testing.assert_array_equal(f[2], pos)
    last = list(storage.iter_frames(run_path, [len(frames) - 1]))
    np.testing.assert_array_equal(last[0][3], frames[-1][3])


def test_file_kind_names_what_is_not_granshock(tmp_path, jammed_path):
    assert storage.file_kind(jammed_path) == "packing"
    text = tmp_path / "a.txt"
    text.write_text("hello\n")
    foreign = tmp_path / "b.h5"
    with h5py.File(foreign, "w") as f:
        f["x"] = 1
    for path, words in ((text, "not an HDF5 file"), (foreign, "did not write"),
                        (tmp_path, "is a directory"), (tmp_path / "none.h5", "not found")):
        with pytest.raises(InputError, match=words) as err:
            storage.file_kind(path)
        assert str(path) in str(err.value)


def test_file_layout_of_a_run(frames_run):
    run_path, _ = frames_run
    run = storage.read_run(run_path)
    lay = storage.file_layout(run_path)
    assert lay["attrs"]["granshock_file"] == "run" and lay["attrs"]["complete"] is True
    assert lay["frames"]["step"] == run.frames_step.tolist()
    assert lay["records"]["n"] == len(run.series["time"])
    assert set(lay["records"]["series"]) >= {"front", "work", "piston_position"}
    assert lay["records"]["series"]["front"] == "d"
    assert lay["records"]["profiles"]["u_x"] == "d/t"
    assert lay["records"]["n_bins"] == len(run.edges) - 1
    assert lay["plan"]["dt"] == run.summary["dt"]
