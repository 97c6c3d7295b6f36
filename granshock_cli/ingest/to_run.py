"""Another engine's piston run (its frames) written as a granshock run file.

One frame at a time: each is converted to granshock's units, checked against
the first (atoms, piston motion, time), and measured with granshock's own
observables, the per-grain table of :meth:`System.grain_observables` on the
frame's positions and velocities under the stated contact law, binned by
:func:`analysis.profiles.profiles`, so that an imported run and a native one
are measured the same way. The grains of the piston and of the far wall
(:mod:`~granshock_cli.ingest.piston`) take part in the contacts but not in the
profiles: in a native run they are walls. Their contact forces are the piston
and wall forces; the piston's work is their integral over the frames
(trapezoids, so its accuracy is the frames' spacing). The first frame is the
packing (:mod:`~granshock_cli.ingest.packing`: delta0, moduli, c_longitudinal).
Only the records and a thinned set of frames (:data:`FRAME_BUDGET`) are kept,
so memory is that of one frame plus the records, whatever the length of the run.
A 3D run (a z that varies) is of spheres in a box walled in x and periodic in y
and z; its grains have sphere masses.
"""

from __future__ import annotations

import hashlib
import json
import math
import time as clock
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np

from granshock_cli import config as cfgmod
from granshock_cli import provenance, storage, theory
from granshock_cli.errors import InputError
from granshock_cli.ingest import detect_format, open_frames
from granshock_cli.ingest import packing as first_frame
from granshock_cli.ingest.frames import Frame
from granshock_cli.ingest.lammps_dump import read_data
from granshock_cli.ingest.piston import PistonTrack, group
from granshock_cli.ingest.record import FrameRecorder, Layout
from granshock_cli.ingest.units import Units, units_of
from granshock_cli.md.contact import ContactLaw
from granshock_cli.md.material import grain_mass
from granshock_cli.progress import Progress, emitter
from granshock_cli.scenes import Packing

FORMAT_NAMES = {"lammps-dump": "LAMMPS text dump", "gsd": "GSD trajectory"}
# --moduli auto measures the first frame's moduli up to this many atoms (by dimension),
# so that an import stays within 2 GB at any size (--moduli yes: to scenes.moduli's
# MAX_GRAINS). Measured (benchmarks/NOTES.md): the sparse LU ~4.8 KB a disk; for
# spheres 0.73 GB at 2 x 10^4 and 16 GB at 10^5 (it grows as N^1.9).
MODULI_AUTO_ATOMS = {2: 100_000, 3: 20_000}
MODULI = ("auto", "yes", "no")
MASS_MODELS = ("disk", "sphere")


@dataclass(frozen=True)
class Options:
    """What the frames cannot say, as the user states it (lengths, speeds and dt in
    the file's units; see :mod:`~granshock_cli.ingest.units`)."""

    piston_speed: float | None = None
    piston_layer: float | None = None
    piston_type: int | None = None
    wall_layer: float | None = None
    wall_type: int | None = None
    data: str | None = None
    alpha: float = 2.5
    prefactor: str = "hertz"
    eps: float = 1.0
    mass: str | None = None  # None: disk in 2D, sphere in 3D (resolved_mass)
    units: str = "granshock"
    modulus: float | None = None
    density: float | None = None
    length_unit: float | None = None
    dt: float | None = None
    bin_width: float = 1.0
    strips: int | None = None
    moduli: str = "auto"


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def data_radii(path: str, first: Frame) -> np.ndarray:
    """The radii of a LAMMPS data file, checked against the dump's atom ids."""
    atoms = read_data(path)
    if not np.array_equal(atoms["ids"], first.ids):
        raise InputError(f"--data {path}: its {len(atoms['ids'])} atom ids are not the "
                         f"{first.n} of the dump's first frame")
    return atoms["radius"]


def law_of(opts: Options) -> ContactLaw:
    try:
        return ContactLaw(float(opts.alpha), opts.prefactor, float(opts.eps))
    except ValueError as exc:
        raise InputError(f"--alpha {opts.alpha:g} / --prefactor {opts.prefactor}: {exc}") \
            from None


def frames_of(path: Path, opts: Options, kind: str):
    """(the first frame with radii, the iterator of the others); ``kind`` is the file's
    format. Radii from --data (or GSD's default) are attached to the frames as they
    stream, so the first frame is parsed once."""
    frames = open_frames(path, kind=kind)
    first = next(frames)
    if first.radius is None:
        if opts.data is not None:
            radius = data_radii(opts.data, first)
        elif kind == "gsd":
            # a GSD file stores a chunk only where it differs from the default: no
            # particles/diameter chunk means every diameter is GSD's default, 1
            radius = np.full(first.n, 0.5)
        else:
            raise InputError(f"{path}: no radius or diameter column; give the radii with "
                             "--data DATAFILE (the LAMMPS data file the run read)")
        first = replace(first, radius=radius)
        frames = with_radius(frames, radius)
    if not first.periodic[1]:
        raise InputError(f"{path}: y is not periodic in the first frame: granshock's "
                         "scene has walls in x and a periodic y")
    if first.dimension == 3 and not first.periodic[2]:
        raise InputError(f"{path}: a 3D run (z varies) whose z is not periodic in the first "
                         "frame: granshock's 3D scene has walls in x and periodic y and z "
                         "(LAMMPS: boundary f p p)")
    return first, frames


def resolved_mass(opts: Options, dimension: int) -> Options:
    """``opts`` with its mass model: as stated, or disk in 2D and sphere in 3D; a 3D run
    stated to have disk masses is refused (its grains are spheres)."""
    if opts.mass is None:
        return replace(opts, mass="sphere" if dimension == 3 else "disk")
    if opts.mass not in MASS_MODELS:
        raise InputError(f"--mass {opts.mass}: one of {', '.join(MASS_MODELS)}")
    if dimension == 3 and opts.mass != "sphere":
        raise InputError(f"--mass {opts.mass}: a 3D run's grains are spheres (--mass sphere, "
                         "the default in 3D)")
    return opts


def with_radius(frames, radius: np.ndarray):
    """The frames of a file without radii, each given ``radius`` (by atom id; the
    readers refuse a frame whose atom count differs from the first's)."""
    for frame in frames:
        yield frame if frame.radius is not None else replace(frame, radius=radius)


def frame_time(frame: Frame, units: Units, opts: Options) -> float:
    """The frame's time [t]: its own (LAMMPS ITEM: TIME, a GSD's granshock/time), else
    its timestep times --dt."""
    if frame.time is not None:
        return frame.time
    if opts.dt is None:
        raise InputError(f"frame {frame.index} (timestep {frame.step}) has no time (a LAMMPS "
                         "dump without ITEM: TIME): give --dt, the engine's timestep")
    return frame.step * opts.dt / units.time


def layout_of(first: Frame, opts: Options, law: ContactLaw) -> Layout:
    """The piston, the far wall and the grains of the first frame (granshock units)."""
    piston = group(first, layer=opts.piston_layer, type_id=opts.piston_type, side="low",
                   option="--piston")
    if not piston.any():
        raise InputError("the piston: give --piston-layer W (grains within W of the low-x "
                         "end) or --piston-type T")
    wall = group(first, layer=opts.wall_layer, type_id=opts.wall_type, side="high",
                 option="--wall")
    if np.any(piston & wall):
        raise InputError("--piston-* and --wall-*: some grains are in both")
    x = first.pos[:, 0]
    mobile = ~piston & ~wall
    for name, behind in (("--piston", x[mobile] < x[piston].min()),
                         ("--wall", x[mobile] > x[wall].max() if wall.any()
                          else np.zeros(0, bool))):
        if behind.any():
            side = "low" if name == "--piston" else "high"
            raise InputError(f"{name}-*: {int(behind.sum())} grains lie beyond it on the "
                             f"{side}-x side; the {name[2:]} must be the {side}-x end of the "
                             "packing")
    if not opts.bin_width > 0.0:
        raise InputError(f"--bin-width {opts.bin_width:g} (record.bin_width): must be > 0 [d]")
    if opts.strips is not None and opts.strips < 1:
        raise InputError(f"--strips {opts.strips} (record.strips): at least 1")
    if opts.mass not in MASS_MODELS:
        raise InputError(f"--mass {opts.mass}: one of {', '.join(MASS_MODELS)}")
    mass = grain_mass(first.radius, opts.mass)
    return Layout.build(first, piston, wall, mass, law, opts.bin_width, opts.strips)


def wants_moduli(choice: str, n: int, log, dim: int = 2) -> bool:
    """Whether the first frame's moduli are measured (``--moduli``, see
    :data:`MODULI_AUTO_ATOMS`; ``dim``: the frame's dimension)."""
    if choice not in MODULI:
        raise InputError(f"--moduli {choice}: one of {', '.join(MODULI)}")
    limit = MODULI_AUTO_ATOMS[3 if dim == 3 else 2]
    if choice == "auto" and n > limit:
        log(f"moduli not measured: {n} atoms > {limit} in {dim}D (--moduli auto; the sparse "
            "LU's memory): c0 from the 1D theory; --moduli yes measures them")
        return False
    return choice != "no"


def scaled(opts: Options, units: Units) -> Options:
    """``opts`` with its lengths and speed in granshock's units (dt stays the engine's)."""
    def length(v):
        return None if v is None else v / units.length

    speed = None if opts.piston_speed is None else opts.piston_speed / units.velocity
    return Options(**{**asdict(opts), "piston_layer": length(opts.piston_layer),
                      "wall_layer": length(opts.wall_layer), "piston_speed": speed})


class Importer:
    """The frames of one file, streamed into records (see the module's docstring)."""

    def __init__(self, path: Path, opts: Options, log=None, progress=None):
        self.path, self.opts = Path(path), opts
        self.log = log or (lambda msg: None)
        self.report = emitter(progress)
        self.format = detect_format(self.path)
        self.law = law_of(opts)
        first, self.frames = frames_of(self.path, opts, self.format)
        self.opts = opts = resolved_mass(opts, first.dimension)
        self.units = units_of(opts.units, first.radius, opts.modulus, opts.density,
                              opts.length_unit)
        self.first = self.units.frame(first)
        self.layout = layout_of(self.first, scaled(opts, self.units), self.law)
        lay = self.layout
        self.log(f"{FORMAT_NAMES[self.format]} {self.path.name}: {first.n} atoms, "
                 f"{len(lay.grains)} grains, piston {int(lay.piston.sum())}, far wall "
                 f"{int(lay.wall.sum())}; length unit {self.units.length:.6g}, time unit "
                 f"{self.units.time:.6g} ({self.units.system})")
        with_moduli = wants_moduli(opts.moduli, first.n, self.log, first.dimension)
        self.log("the first frame's packing: contacts, delta0" + (
            " and moduli (exact Hessian)" if with_moduli else ""))
        self.diagnostics = first_frame.measure(lay.positions(self.first), lay.radius,
                                               lay.mass, lay.box.ly, self.law, log=self.log,
                                               with_moduli=with_moduli, lz=lay.box.lz)
        self.t0 = frame_time(self.first, self.units, opts)
        self.step0 = self.first.step
        self.track = PistonTrack(self.piston_x(self.first), self.t0,
                                 scaled(opts, self.units).piston_speed)
        self.recorder: FrameRecorder | None = None

    def piston_x(self, frame: Frame) -> float:
        return float(frame.pos[self.layout.piston, 0].mean())

    def run(self) -> FrameRecorder:
        """Every frame into the records; the recorder."""
        previous = self.first
        for raw in self.frames:
            frame = self.units.frame(raw)
            t = frame_time(frame, self.units, self.opts)
            t_prev = frame_time(previous, self.units, self.opts)
            if not t > t_prev:
                raise InputError(f"{self.path}: frame {frame.index} (timestep {frame.step}): "
                                 f"time {t:.6g} t does not follow frame {previous.index}'s "
                                 f"{t_prev:.6g} t")
            self.track.update(frame.index, frame.step, t, self.piston_x(frame))
            if self.recorder is None:  # the first record waits for the piston's speed
                # the options a run config refuses (piston.speed, record.*) fail here,
                # not after the last frame
                run_config(self, float(self.track.speed), 1, t - self.t0, t - self.t0)
                self.recorder = FrameRecorder(self.layout, float(self.track.speed))
                self._record(self.first)
            self._record(frame)
            previous = frame
        if self.recorder is None:
            raise InputError(f"{self.path}: one frame only; a shock needs the frames of the "
                             "run (dump every N steps)")
        return self.recorder

    def _record(self, frame: Frame) -> None:
        t = frame_time(frame, self.units, self.opts) - self.t0
        face = self.layout.box.x_lo + self.piston_x(frame) - self.track.x0
        values = self.recorder.record(frame, frame.step - self.step0, t, face)
        self.report(Progress("import", frame.index + 1, None,
                             f"frame {frame.index}: front {values['front']:.2f} d",
                             {"front": values["front"], "frame": frame.index}))


def theory_values(law: ContactLaw, mass_model: str, u_p: float, delta0: float) -> dict:
    """The 1D theory's numbers for this packing and piston, as a native plan has them."""
    r, m, eps = theory.chain_parameters(law.alpha, law.prefactor, law.eps, mass_model)
    tk = {"alpha": law.alpha, "R": r, "m": m, "eps": eps}
    return {"chain": [r, m, eps],
            "u_star": float(theory.crossover_speed(delta0, **tk)),
            "delta_s_theory": float(theory.shocked_overlap(u_p, delta0, **tk)),
            "v_s_theory": float(theory.shock_speed(u_p, delta0, **tk)),
            "c0_theory": float(theory.sound_speed(delta0, **tk))}


def time_step(imp: Importer, rec: FrameRecorder) -> float:
    """The engine's timestep [t]: --dt, else the frames' time over their steps."""
    if imp.opts.dt is not None:
        return imp.opts.dt / imp.units.time
    s = rec.series
    return float((s["time"][-1] - s["time"][0]) / max(s["step"][-1] - s["step"][0], 1))


def run_config(imp: Importer, u_p: float, stride: int, dt: float,
               duration: float) -> cfgmod.ShockConfig:
    """The shock config an imported run is stored with: the piston, the records and
    the analysis; c0 from the first frame's moduli when they were measured."""
    moduli = bool(imp.diagnostics.get("moduli_measured")) and \
        imp.diagnostics.get("c_longitudinal") is not None
    data = {"packing": str(imp.path), "piston": {"speed": u_p},
            "record": {"bin_width": imp.opts.bin_width, "strips": imp.layout.n_strips,
                       "trajectory": True, "trajectory_every": stride},
            "integration": {"dt": dt, "duration": duration},
            "activation": {"enabled": False}, "checkpoint": {"every": 0},
            "analysis": {"c0": "moduli" if moduli else "theory"}}
    return cfgmod.validate(cfgmod.ShockConfig, data, f"{imp.path} (import options)")


def plan_attrs(rec: FrameRecorder, dt: float, expected: dict, box) -> dict:
    """The run's plan attributes: what a native plan holds that an imported run has."""
    steps = np.asarray(rec.series["step"])
    return {**expected, "u_p": rec.u_p, "eta": 0.0, "dt": dt, "dt_auto": False,
            "duration": float(rec.series["time"][-1]), "max_duration": float(
                rec.series["time"][-1]), "stop_front": box.x_hi,
            "record_every": int(np.median(np.diff(steps))), "expected_steps": int(steps[-1]),
            "n_strips": rec.layout.n_strips, "source": "imported"}


def origin(imp: Importer) -> dict:
    """Where an imported run came from, for its parameters (and the report's line)."""
    speed_src = speed_source(imp)
    sha = sha256(imp.path)
    return {"imported_from": f"{FORMAT_NAMES[imp.format]} {imp.path.resolve()} (sha256 "
                             f"{sha[:16]}..., units {imp.units.system}, piston speed "
                             f"{speed_src})",
            "import_source": str(imp.path.resolve()), "import_format": imp.format,
            "import_sha256": sha, "import_options_json": json.dumps(asdict(imp.opts),
                                                                    sort_keys=True),
            "piston_speed_source": speed_src, "import_measured_speed": imp.track.measured,
            **imp.units.as_attrs()}


def write(imp: Importer, rec: FrameRecorder, output: Path, wall_seconds: float) -> dict:
    """Write the run file of an import (atomically); its summary."""
    lay, diag = imp.layout, imp.diagnostics
    dt = time_step(imp, rec)
    cfg = run_config(imp, rec.u_p, rec.stride, dt, float(rec.series["time"][-1]))
    resolved = cfgmod.resolved(cfg)
    chash = cfgmod.config_hash(resolved)
    delta0 = float(diag["delta0"])
    expected = theory_values(imp.law, imp.opts.mass, rec.u_p, delta0)
    g = lay.grains
    packing = Packing("disordered", lay.positions(imp.first)[g], lay.radius[g], lay.mass[g],
                      lay.box, imp.law, first_frame.SKIN, diag, mass_model=imp.opts.mass)
    s = rec.series
    summary = {"piston_speed": rec.u_p, "delta0": delta0,
               "energy_balance_error": rec.energy_balance_error(), "dt": dt,
               "n_steps": int(s["step"][-1]), "wall_seconds": wall_seconds,
               "duration": float(s["time"][-1]), "stop_reason": "end of the imported frames",
               "n_particles": len(g), "n_records": len(s["step"]),
               "front_final": s["front"][-1],
               "speed_ratio": rec.u_p / expected["u_star"] if expected["u_star"] > 0 else None,
               **{k: v for k, v in expected.items() if k != "chain"}, "eta": 0.0,
               "scene_kind": packing.kind, "packing": str(imp.path), "config_hash": chash,
               "c_longitudinal": diag.get("c_longitudinal"), "imported": True,
               "piston_speed_source": speed_source(imp)}
    arrays = rec.arrays()
    last = rec.last
    storage.write_run(
        output, packing=packing, records=arrays, series_units=storage.SERIES,
        profile_units=dict(lay.fields), edges=lay.edges, frames=arrays, config=resolved,
        config_yaml=cfgmod.to_yaml(resolved), config_hash=chash,
        provenance={**provenance.record(), **origin(imp)},
        plan_attrs=plan_attrs(rec, dt, expected, lay.box), summary=summary,
        packing_source=str(imp.path), final_pos=last[2], final_vel=last[3])
    return summary


def speed_source(imp: Importer) -> str:
    """Where u_P came from: the user, or the frames (ingest.piston)."""
    return "stated (--piston-speed)" if imp.opts.piston_speed is not None else \
        "measured from the frames"


def convert(path, output, opts: Options, *, log=None, progress=None) -> dict:
    """Import the run at ``path`` into the run file ``output``; the run's summary
    (before analysis). InputError (nothing written) for anything the frames or the
    options get wrong."""
    start = clock.perf_counter()
    imp = Importer(Path(path), opts, log=log, progress=progress)
    rec = imp.run()
    wall = clock.perf_counter() - start
    if not math.isfinite(rec.series["front"][-1]):
        raise InputError(f"{path}: the front is not finite in the last frame")
    return write(imp, rec, Path(output), wall)
