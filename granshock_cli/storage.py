"""HDF5 files (the only module that imports h5py).

Layout (docs/reference/files.md): particle data follow H5MD 1.1 under
``particles/all`` (box with ``edges`` and boundary ["none", "periodic"],
``position`` and ``velocity`` as time-dependent elements, ``radius``,
``mass`` and ``id`` as time-independent datasets), so OVITO, MDAnalysis or a
few lines of h5py read them. granshock's own data live in ``parameters``
(the resolved config as YAML, its hash, provenance) and ``observables``
(scalar datasets with a ``unit`` attribute). Files are written under a
temporary name and renamed once complete; the root attribute ``complete``
marks a finished file.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from granshock_cli import __version__
from granshock_cli.atomic import check_writable, write_bytes
from granshock_cli.config import config_hash, parse_yaml, to_yaml
from granshock_cli.config.loading import HDF5_SIGNATURE
from granshock_cli.errors import InputError
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.system import Box
from granshock_cli.scenes.packing import Packing

FORMAT_VERSION = 1

# Text diagnostics of a packing (the packer's warnings): stored as attributes of
# ``parameters`` under their own names (``observables/pack`` holds numbers only)
# and read back into the diagnostics.
PACK_TEXT = ("fire_warning",)

# Units of the pack summary keys (d: mean diameter, E*: effective modulus).
UNITS = {
    "delta0": "d", "pressure": "E*", "sigma_xx": "E*", "sigma_yy": "E*", "sigma_xy": "E*",
    "wall_pressure_left": "E*", "wall_pressure_right": "E*", "overlap_std": "d",
    "overlap_min": "d", "overlap_max": "d", "mean_contact_force": "E* d^2",
    "max_net_force": "E* d^2", "lx": "d", "ly": "d", "max_overlap_any": "d",
    "wall_seconds": "s", "target_pressure": "E*", "delta0_lattice": "d",
    "piston_speed": "d/t", "v_S": "d/t", "v_S_err": "d/t", "c0": "d/t", "u_behind": "d/t",
    "rho_S": "rho", "P_S": "E*", "delta_S": "d", "width": "d", "roughness": "d", "dt": "t",
    "rho0": "rho", "P0": "E*", "sigma_xx_S": "E*", "sigma_yy_S": "E*", "duration": "t",
    # elastic moduli of a packing (scenes.moduli): 2D stresses per unit strain, in the
    # pressure unit; on a chain the longitudinal modulus is a force, like its pressure
    "bulk_modulus": "E*", "shear_modulus": "E*", "longitudinal_modulus": "E*",
    "bulk_modulus_affine": "E*", "shear_modulus_affine": "E*", "bulk_modulus_box": "E*",
    "shear_modulus_box": "E*", "longitudinal_modulus_box": "E*", "c_longitudinal": "d/t",
    "c_longitudinal_xx": "d/t", "c_longitudinal_all_mass": "d/t", "density_bulk": "rho",
    "density_bulk_all": "rho", "excess_contacts": "1", "isostatic_contacts": "1",
    "excess_contact_number": "1", "isotropy_error": "1", "moduli_strain": "1",
    "moduli_solve_residual": "1", "moduli_contact_changes": "1", "moduli_shear_coupling": "1",
    "moduli_nonaffine_rms": "d", "moduli_bulk_area_ratio": "1", "moduli_bulk_grains": "1",
    "moduli_bulk_margin": "d", "hessian_negative_modes": "1", "moduli_measured": "1",
    # spheres (scene.dimension 3): the further stresses (force per area), the z period,
    # and the fcc crystal's layers and cells across
    "sigma_zz": "E*", "sigma_xz": "E*", "sigma_yz": "E*", "lz": "d", "fcc_layers": "1",
    "fcc_cells": "1",
}

# A run's scalar time series and their units (written by the recorder of a native run
# and by ingest.to_run for an imported one).
SERIES = {
    "step": "1",
    "time": "t",
    "kinetic_energy": "E* d^3",
    "elastic_energy": "E* d^3",
    "work": "E* d^3",
    "dissipated": "E* d^3",
    "piston_position": "d",
    "piston_force": "E* d^2",
    "wall_force": "E* d^2",
    "front": "d",
    "n_active": "1",
    "max_overlap": "d",
}


def _memory_file(name: str, mode: str) -> h5py.File:
    # HDF5's core driver: the whole file in memory, read from ``name`` for "a"; HDF5
    # itself never writes to disk. A write that fails inside HDF5 leaves its objects
    # half-freed (tracebacks from every deallocation, once a segfault), so the disk
    # write is done by write_bytes, where a failure is a plain OSError.
    return h5py.File(name, mode, driver="core", backing_store=False)


@contextlib.contextmanager
def atomic_h5(path: str | Path):
    """A new HDF5 file built in memory and written to ``path`` when complete.

    On any exception (KeyboardInterrupt included) nothing is written, so a failed
    command leaves nothing at ``path``.
    """
    path = check_writable(path)
    with _memory_file(f"{path.name}.in-memory", "w") as f:
        yield f
        f.attrs["complete"] = True
        f.flush()
        image = f.id.get_file_image()
    write_bytes(path, image)


def _write_h5md_header(f: h5py.File) -> None:
    h5md = f.create_group("h5md")
    h5md.attrs["version"] = np.array([1, 1], dtype=np.int32)
    h5md.create_group("author").attrs["name"] = "granshock"
    creator = h5md.create_group("creator")
    creator.attrs["name"] = "granshock"
    creator.attrs["version"] = __version__


def _write_box(grp: h5py.Group, box: Box) -> None:
    """H5MD box: walls in x (boundary none), periodic in y (and z for spheres)."""
    b = grp.create_group("box")
    b.attrs["dimension"] = np.int32(box.dim)
    b.attrs["boundary"] = np.array([b"none"] + [b"periodic"] * (box.dim - 1), dtype="S8")
    b.create_dataset("edges", data=np.array(box.lengths)).attrs["unit"] = "d"


def _box_attrs(box: Box) -> dict:
    """The box as parameters attributes; ``lz`` only in 3D, so 2D files keep their layout."""
    attrs = {"x_lo": box.x_lo, "x_hi": box.x_hi, "ly": box.ly}
    if box.lz is not None:
        attrs["lz"] = box.lz
    return attrs


def _box_of(par) -> Box:
    """The box from parameters attributes (see :func:`_box_attrs`)."""
    lz = float(par["lz"]) if "lz" in par else None
    return Box(float(par["x_lo"]), float(par["x_hi"]), float(par["ly"]), lz)


def write_particles(f: h5py.File, pos, vel, radius, mass, box: Box, step=0, time=0.0) -> None:
    """H5MD particle group ``particles/all`` with a single frame."""
    grp = f.create_group("particles/all")
    _write_box(grp, box)
    for name, data, unit in (("position", pos, "d"), ("velocity", vel, "d/t")):
        g = grp.create_group(name)
        g.create_dataset("step", data=np.array([step], dtype=np.int64))
        g.create_dataset("time", data=np.array([time]))
        v = g.create_dataset("value", data=np.asarray(data)[None, :, :])
        v.attrs["unit"] = unit
    grp.create_dataset("radius", data=radius).attrs["unit"] = "d"
    grp.create_dataset("mass", data=mass).attrs["unit"] = "rho d^3"
    grp.create_dataset("id", data=np.arange(len(radius), dtype=np.int64))


def write_parameters(f: h5py.File, config: dict, config_yaml: str, config_hash: str,
                     provenance: dict, law: ContactLaw, extra: dict) -> None:
    p = f.create_group("parameters")
    p.attrs["config"] = config_yaml
    p.attrs["config_json"] = json.dumps(config, sort_keys=True)
    p.attrs["config_hash"] = config_hash
    p.attrs["contact_law"] = law.describe()
    p.attrs["alpha"] = law.alpha
    p.attrs["prefactor"] = law.prefactor
    p.attrs["eps"] = law.eps
    for key, val in {**provenance, **extra}.items():
        p.attrs[key] = val


def write_scalars(group: h5py.Group, values: dict) -> None:
    for key, val in values.items():
        if val is None:
            continue
        ds = group.create_dataset(key, data=val)
        if key in UNITS:
            ds.attrs["unit"] = UNITS[key]


def write_packing(path, packing: Packing, provenance: dict) -> None:
    """The packing file: its one frame, the resolved pack config it carries (see
    :func:`granshock_cli.scenes.build`), provenance and the diagnostics."""
    with atomic_h5(path) as f:
        f.attrs["granshock_file"] = "packing"
        f.attrs["format_version"] = FORMAT_VERSION
        _write_h5md_header(f)
        write_particles(f, packing.pos, np.zeros_like(packing.pos), packing.radius, packing.mass,
                        packing.box)
        write_parameters(
            f, packing.config, to_yaml(packing.config), packing.config_hash, provenance,
            packing.law,
            {
                "scene_kind": packing.kind,
                "skin": packing.skin,
                "seed": int(packing.config.get("scene", {}).get("seed", 0)),
                **_box_attrs(packing.box),
                "mass_model": packing.mass_model,
                **{k: str(packing.diagnostics[k]) for k in PACK_TEXT
                   if packing.diagnostics.get(k)},
            },
        )
        write_scalars(f.create_group("observables/pack"),
                      {k: v for k, v in packing.diagnostics.items() if k not in PACK_TEXT})


def what_file(path: Path) -> str:
    """What a file that is not HDF5 looks like, for a message: a YAML config (a
    mapping with a config's sections), some other text, or binary data."""
    head = Path(path).read_bytes()[:4096]
    try:
        text = head.decode("utf-8")
    except UnicodeDecodeError:
        return "binary data that is not HDF5"
    sections = {"scene", "target", "contact", "piston", "packing", "base", "axes", "record",
                "integration", "analysis", "minimize"}
    keys = {line.split(":", 1)[0].strip() for line in text.splitlines()
            if ":" in line and not line.startswith((" ", "\t", "#"))}
    if keys & sections:
        return "a YAML config"
    return "a text file"


def _open(path) -> h5py.File:
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{p}: is a directory, not a granshock packing or run file")
    if not p.is_file():
        raise InputError(f"{p}: file not found")
    with p.open("rb") as fh:
        signature = fh.read(8)
    if signature != HDF5_SIGNATURE:
        raise InputError(f"{p}: {what_file(p)}, not a granshock packing or run file "
                         "(HDF5); a config goes to granshock pack, shock or sweep")
    try:
        return h5py.File(p, "r")
    except OSError as exc:
        raise InputError(f"{p}: not a readable HDF5 file ({exc})") from None


def _check_file(f: h5py.File, path, kind: str) -> None:
    """A complete granshock file of ``kind`` that this version can read, whose stored
    config still has the hash recorded with it; InputError naming the file if not."""
    found = f.attrs.get("granshock_file")
    if found != kind:
        hint = {"run": "; give it to a command that takes a run file (shock -o, analyze)",
                "packing": "; give it to a command that takes a packing (packing: in a "
                "shock config)"}.get(str(found), "")
        raise InputError(f"{path}: not a granshock {kind} file (it is a {found or 'foreign'} "
                         f"file{hint})")
    if not f.attrs.get("complete", False):
        raise InputError(f"{path}: incomplete {kind} file (the run that wrote it failed)")
    version = int(f.attrs.get("format_version", 0))
    if version > FORMAT_VERSION:
        raise InputError(f"{path}: written by a newer granshock (file format {version}; this "
                         f"version {__version__} reads up to {FORMAT_VERSION}): upgrade granshock")
    par = f["parameters"].attrs if "parameters" in f else {}
    if "config_json" in par and "config_hash" in par:
        stored = str(par["config_hash"])
        if config_hash(json.loads(par["config_json"])) != stored:
            raise InputError(f"{path}: the config stored in the file does not match its hash "
                             f"{stored} (the file was edited or damaged)")


def read_packing(path) -> Packing:
    """Read a packing file; :class:`InputError` naming the file if it is not one."""
    with _open(path) as f:
        _check_file(f, path, "packing")
        try:
            grp = f["particles/all"]
            pos = grp["position/value"][-1]
            radius = grp["radius"][()]
            mass = grp["mass"][()]
            par = f["parameters"].attrs
            law = ContactLaw(float(par["alpha"]), str(par["prefactor"]), float(par["eps"]))
            box = _box_of(par)
            config = json.loads(par["config_json"])
            diag = {k: v[()].item() for k, v in f["observables/pack"].items()}
            diag.update({k: str(par[k]) for k in PACK_TEXT if k in par})
            mass_model = str(par.get("mass_model", config.get("contact", {}).get("mass",
                                                                                 "disk")))
            packing = Packing(
                str(par["scene_kind"]), pos, radius, mass, box, law, float(par["skin"]), diag,
                config, str(par["config_hash"]), mass_model,
            )
        except (KeyError, ValueError, TypeError) as exc:
            raise InputError(f"{path}: corrupt packing file ({exc})") from None
    n = len(radius)
    if pos.shape != (n, box.dim) or mass.shape != (n,):
        raise InputError(f"{path}: corrupt packing file (inconsistent particle arrays)")
    return packing


# ---------------------------------------------------------------------------
# shock runs and checkpoints


def write_state(path, arrays: dict, attrs: dict) -> None:
    """A flat bag of arrays and attributes (checkpoints), written atomically."""
    with atomic_h5(path) as f:
        f.attrs["granshock_file"] = "checkpoint"
        for key, val in attrs.items():
            f.attrs[key] = val
        for key, val in arrays.items():
            f.create_dataset(key, data=val)


def read_state(path) -> tuple[dict, dict]:
    with _open(path) as f:
        if f.attrs.get("granshock_file") != "checkpoint" or not f.attrs.get("complete", False):
            raise InputError(f"{path}: not a complete granshock checkpoint")
        arrays = {}

        def grab(name, obj):
            if isinstance(obj, h5py.Dataset):
                arrays[name] = obj[()]

        f.visititems(grab)
        return arrays, dict(f.attrs)


def _observable(group: h5py.Group, name: str, steps, times, value, unit: str) -> None:
    g = group.create_group(name)
    g.create_dataset("step", data=np.asarray(steps, dtype=np.int64))
    g.create_dataset("time", data=np.asarray(times, dtype=np.float64))
    v = g.create_dataset("value", data=value, compression="gzip" if np.ndim(value) > 1 else None)
    v.attrs["unit"] = unit


def write_run(path, *, packing: Packing, records: dict, series_units: dict, profile_units: dict,
              edges, frames: dict | None, config: dict, config_yaml: str, config_hash: str,
              provenance: dict, plan_attrs: dict, summary: dict, packing_source: str,
              final_pos, final_vel) -> None:
    """The run file: H5MD particles (initial, trajectory and final frames), the
    time series and profiles as H5MD observables, the plan, the summary."""
    steps = records["series/step"]
    times = records["series/time"]
    with atomic_h5(path) as f:
        f.attrs["granshock_file"] = "run"
        f.attrs["format_version"] = FORMAT_VERSION
        _write_h5md_header(f)
        grp = f.create_group("particles/all")
        _write_box(grp, packing.box)
        fsteps = [0]
        ftimes = [0.0]
        fpos = [packing.pos]
        fvel = [np.zeros_like(packing.pos)]
        if frames:
            for i in range(len(frames["frames/step"])):
                if frames["frames/step"][i] == 0:
                    continue
                fsteps.append(int(frames["frames/step"][i]))
                ftimes.append(float(frames["frames/time"][i]))
                fpos.append(frames["frames/position"][i])
                fvel.append(frames["frames/velocity"][i])
        if fsteps[-1] != int(steps[-1]):
            fsteps.append(int(steps[-1]))
            ftimes.append(float(times[-1]))
            fpos.append(final_pos)
            fvel.append(final_vel)
        for name, data, unit in (("position", fpos, "d"), ("velocity", fvel, "d/t")):
            g = grp.create_group(name)
            g.create_dataset("step", data=np.array(fsteps, dtype=np.int64))
            g.create_dataset("time", data=np.array(ftimes))
            g.create_dataset("value", data=np.stack(data), compression="gzip").attrs["unit"] = unit
        grp.create_dataset("radius", data=packing.radius).attrs["unit"] = "d"
        grp.create_dataset("mass", data=packing.mass).attrs["unit"] = "rho d^3"
        grp.create_dataset("id", data=np.arange(packing.n, dtype=np.int64))

        write_parameters(f, config, config_yaml, config_hash, provenance, packing.law, {
            "scene_kind": packing.kind, "packing_source": packing_source,
            "packing_config_hash": packing.config_hash,
            "packing_config_json": json.dumps(packing.config, sort_keys=True),
            "packing_diagnostics_json": json.dumps(packing.diagnostics, sort_keys=True),
            **_box_attrs(packing.box), "skin": packing.skin,
        })
        plan = f["parameters"].create_group("plan")
        for key, val in plan_attrs.items():
            plan.attrs[key] = val

        obs = f.create_group("observables")
        for key, unit in series_units.items():
            if key in ("step", "time"):
                continue
            _observable(obs, key, steps, times, records[f"series/{key}"], unit)
        prof = obs.create_group("profiles")
        prof.create_dataset("bin_edges", data=edges).attrs["unit"] = "d"
        for key, unit in profile_units.items():
            _observable(prof, key, steps, times, records[f"profiles/{key}"], unit)
        _observable(obs, "front_strips", steps, times, records["strips"], "d")
        summ = obs.create_group("summary")
        write_scalars(summ, {k: v for k, v in summary.items() if isinstance(v, (int, float))})
        f.attrs["summary_json"] = json.dumps(summary, sort_keys=True)


@dataclass
class RunData:
    """A run file read back: enough for analysis and figures."""

    path: str
    config: dict
    summary: dict
    plan: dict
    series: dict[str, np.ndarray]
    profiles: dict[str, np.ndarray]
    edges: np.ndarray
    strips: np.ndarray
    packing_diagnostics: dict
    frames_step: np.ndarray
    frames_time: np.ndarray
    positions: h5py.Dataset | np.ndarray | None = None
    radius: np.ndarray | None = None
    mass: np.ndarray | None = None
    alpha: float = 2.5
    box: Box | None = None
    scene_kind: str = ""
    analysis: dict | None = None


def read_run(path, frames: bool = False) -> RunData:
    """Read a finished run file; :class:`InputError` naming the file otherwise."""
    with _open(path) as f:
        _check_file(f, path, "run")
        try:
            par = f["parameters"].attrs
            obs = f["observables"]
            series = {"step": obs["front/step"][()], "time": obs["front/time"][()]}
            for key in obs:
                if key in ("profiles", "summary", "front_strips", "analysis"):
                    continue
                series[key] = obs[key]["value"][()]
            prof = obs["profiles"]
            profs = {k: prof[k]["value"][()] for k in prof if k != "bin_edges"}
            grp = f["particles/all"]
            data = RunData(
                path=str(path),
                config=json.loads(par["config_json"]),
                summary=json.loads(f.attrs["summary_json"]),
                plan=dict(f["parameters/plan"].attrs),
                series=series,
                profiles=profs,
                edges=prof["bin_edges"][()],
                strips=obs["front_strips/value"][()],
                packing_diagnostics=json.loads(par["packing_diagnostics_json"]),
                frames_step=grp["position/step"][()],
                frames_time=grp["position/time"][()],
                radius=grp["radius"][()],
                mass=grp["mass"][()],
                alpha=float(par["alpha"]),
                box=_box_of(par),
                scene_kind=str(par["scene_kind"]),
            )
            if frames:
                data.positions = grp["position/value"][()]
            if "analysis_json" in f.attrs:
                data.analysis = json.loads(f.attrs["analysis_json"])
        except (KeyError, ValueError, TypeError, OSError) as exc:
            raise InputError(f"{path}: corrupt run file ({exc})") from None
    return data


def iter_frames(path, indices=None):
    """The stored particle frames of a run file, one at a time (a long trajectory is
    never held whole): (step, time [t], pos (N, 2) [d], vel (N, 2) [d/t]) for every
    frame, or for the frame ``indices`` given."""
    with _open(path) as f:
        _check_file(f, path, "run")
        grp = f["particles/all"]
        steps, times = grp["position/step"][()], grp["position/time"][()]
        for i in range(len(steps)) if indices is None else indices:
            yield (int(steps[i]), float(times[i]), grp["position/value"][i],
                   grp["velocity/value"][i])


def file_kind(path) -> str:
    """What granshock file ``path`` is (packing, run, checkpoint: its ``granshock_file``
    attribute); InputError naming the file for a missing file, a directory, a file
    that is not HDF5 and an HDF5 file granshock did not write."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{p}: is a directory, not a granshock file")
    if p.is_file() and not h5py.is_hdf5(p):
        raise InputError(f"{p}: {what_file(p)}, not an HDF5 file, so not a granshock "
                         "packing, run or checkpoint")
    with _open(p) as f:
        kind = f.attrs.get("granshock_file")
    if kind is None:
        raise InputError(f"{p}: an HDF5 file granshock did not write (no granshock_file "
                         "attribute)")
    return str(kind)


def _units(group: h5py.Group, skip=()) -> dict[str, str]:
    return {k: str(g["value"].attrs.get("unit", "")) for k, g in group.items()
            if k not in skip and isinstance(g, h5py.Group) and "value" in g}


def file_layout(path) -> dict:
    """What a granshock file holds, for ``granshock info``: its root attributes, the
    parameters' attributes (provenance, config), and for a run its plan, the
    frames (steps, times), the records and the units of every series and profile;
    for a checkpoint the names and shapes of its arrays. Plain data, read without
    checks."""
    with _open(path) as f:
        out = {"attrs": {k: _plain(v) for k, v in f.attrs.items()},
               "parameters": ({k: _plain(v) for k, v in f["parameters"].attrs.items()}
                              if "parameters" in f else {})}
        if "parameters/plan" in f:
            out["plan"] = {k: _plain(v) for k, v in f["parameters/plan"].attrs.items()}
        if "particles/all/position" in f:
            pos = f["particles/all/position"]
            out["frames"] = {"step": pos["step"][()].tolist(), "time": pos["time"][()].tolist(),
                             "n_particles": int(pos["value"].shape[1])}
        if "observables/front" in f:
            obs = f["observables"]
            out["records"] = {"n": int(obs["front/step"].shape[0]),
                              "series": _units(obs, ("profiles", "summary", "analysis")),
                              "profiles": _units(obs["profiles"]),
                              "n_bins": int(obs["profiles/bin_edges"].shape[0]) - 1}
        if out["attrs"].get("granshock_file") == "checkpoint":
            shapes = {}
            f.visititems(lambda name, obj: shapes.__setitem__(name, list(obj.shape))
                         if isinstance(obj, h5py.Dataset) else None)
            out["arrays"] = shapes
    return out


def _plain(v):
    """An HDF5 attribute value as plain data (numpy scalars and arrays, bytes)."""
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray):
        return [_plain(x) for x in v.tolist()]
    if isinstance(v, np.generic):
        return v.item()
    return v


def _rewrite(path, edit) -> None:
    """Apply ``edit(h5file)`` to ``path`` in memory and replace the file atomically."""
    path = Path(path)
    with _memory_file(str(path), "a") as f:
        edit(f)
        f.flush()
        image = f.id.get_file_image()
    write_bytes(path, image)


def read_c0(packing_path, key: str) -> dict | None:
    with _open(packing_path) as f:
        grp = f.get(f"observables/c0/{key}")
        return json.loads(grp.attrs["json"]) if grp is not None else None


def write_c0(packing_path, key: str, result: dict) -> None:
    def edit(f):
        g = f.require_group("observables/c0")
        if key in g:
            del g[key]
        sub = g.create_group(key)
        sub.attrs["json"] = json.dumps(result, sort_keys=True)
        if result.get("c0") is not None:
            sub.create_dataset("c0", data=float(result["c0"])).attrs["unit"] = "d/t"

    _rewrite(packing_path, edit)


def write_analysis(run_path, analysis: dict, options: dict | None = None) -> None:
    """Store an analysis in the run file: group ``observables/analysis`` (scalars,
    with units where known) and the attribute ``analysis_json`` (everything).
    ``options``: the analysis config that produced it (plain data), stored as the
    attributes ``analysis_config`` (YAML) and ``analysis_config_hash`` of that group,
    so the file says which analysis its summary comes from."""
    def edit(f):
        obs = f["observables"]
        if "analysis" in obs:
            del obs["analysis"]
        grp = obs.create_group("analysis")
        write_scalars(grp, {k: v for k, v in analysis.items()
                            if isinstance(v, (int, float)) and not isinstance(v, bool)})
        for k, v in analysis.items():
            if isinstance(v, bool):
                grp.attrs[k] = v
        if options is not None:
            grp.attrs["analysis_config"] = to_yaml({"analysis": options})
            grp.attrs["analysis_config_hash"] = config_hash(options)
        f.attrs["analysis_json"] = json.dumps(analysis, sort_keys=True)
        summary = json.loads(f.attrs["summary_json"])
        summary.update({k: v for k, v in analysis.items() if not isinstance(v, (dict, list))})
        f.attrs["summary_json"] = json.dumps(summary, sort_keys=True)

    _rewrite(run_path, edit)


def analysis_config(path) -> dict | None:
    """The analysis config that produced a run file's stored analysis (plain data), or
    None for a file written before it was recorded."""
    with _open(path) as f:
        grp = f.get("observables/analysis")
        text = grp.attrs.get("analysis_config") if grp is not None else None
    if text is None:
        return None
    return parse_yaml(str(text), f"{path}: analysis_config")["analysis"]


@contextlib.contextmanager
def h5_attrs(path, group: str = "/"):
    """The attributes of one group of a file, as a dict (read only)."""
    with _open(path) as f:
        yield dict(f[group].attrs)


@contextlib.contextmanager
def h5_dataset(path, name: str, index=None):
    """One dataset (or one index of its first axis) as an array."""
    with _open(path) as f:
        ds = f[name]
        yield ds[()] if index is None else ds[index]
