"""The config models: one pydantic model per section, with units in the descriptions.

Every key has a default except ``scene.kind``. Unknown keys are errors. The
key paths listed in docs/reference/cli.md are a public contract.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, model_serializer, model_validator

from granshock_cli.config import presets

PresetName = Literal["fast", "default", "precise"]
PRESET_DESCRIPTION = (
    "accuracy preset: fills the knobs it governs (dt_factor, records, bin width, activation "
    "margin, packing force_tol) where the config leaves them out; an explicit key wins"
)


class Section(BaseModel):
    # NaN and inf are never a valid setting: a NaN dt or speed would run and write NaNs
    model_config = ConfigDict(extra="forbid", validate_assignment=True, frozen=False,
                              allow_inf_nan=False)


Positive = Annotated[float, Field(gt=0.0)]
Count = Annotated[int, Field(ge=1)]


class Scene(Section):
    """What is packed: the kind of scene, its size and shape, the seed."""

    kind: Literal["disordered", "hexagonal", "chain", "fcc"] = Field(
        description="disordered: jammed amorphous packing (disks, or spheres with "
        "dimension: 3); hexagonal: monodisperse triangular crystal (2D); chain: grains on a "
        "line; fcc: monodisperse face-centred cubic crystal of spheres, cube axes along x, "
        "y, z, compressed uniformly (every contact at delta0, the piston along [100]; 3D "
        "only)"
    )
    dimension: Literal[2, 3] = Field(
        2, description="2: disks in a box walled in x, periodic in y; 3: spheres, walled in "
        "x, periodic in y and z (disordered: Lz = Ly; fcc: a square y-z section). Default 2 "
        "(fcc: 3)"
    )
    n_particles: int = Field(
        1000, ge=2, le=20_000_000, description="number of grains (hexagonal, fcc: "
        "approximate)"
    )
    aspect_ratio: float = Field(
        4.0, gt=0.0, le=1e4, description="box length / height Lx/Ly (ignored for chains; "
        "in 3D Ly = Lz)"
    )
    polydispersity: float | None = Field(
        None,
        ge=0.0,
        lt=1.0,
        description="radii uniform in [(1-p), (1+p)] x 1/2 [d]; default 0.2 for disordered, "
        "0 (required) for hexagonal and chain",
    )
    seed: int = Field(0, ge=0, description="random seed of the packing")
    height: Literal["minimal", "full"] | None = Field(
        None,
        description="hexagonal: minimal builds only the rows the periodic box needs (Ly >= "
        "2 x the neighbour cutoff, 3 rows at the default skin: a planar shock in the crystal "
        "is uniform in y), with the box length n_particles and aspect_ratio give at full "
        "height, so n_particles counts the full crystal; full: the whole crystal (for "
        "transverse instabilities). Default minimal for hexagonal; the other scenes are "
        "always full",
    )

    @model_validator(mode="after")
    def _polydispersity(self):
        if self.polydispersity is None:
            object.__setattr__(self, "polydispersity", 0.2 if self.kind == "disordered" else 0.0)
        elif self.kind != "disordered" and self.polydispersity != 0.0:
            raise ValueError(f"polydispersity: must be 0 for a {self.kind} scene")
        return self

    @model_validator(mode="after")
    def _height(self):
        if self.height is None:
            object.__setattr__(self, "height", "minimal" if self.kind == "hexagonal" else "full")
        elif self.kind != "hexagonal" and self.height == "minimal":
            raise ValueError(f"height: minimal applies to hexagonal scenes, not {self.kind} "
                             "(a chain is one line already; a disordered packing is not "
                             "uniform in y)")
        return self

    @model_validator(mode="after")
    def _dimension(self):
        given = "dimension" in self.model_fields_set
        if self.kind == "fcc":
            if given and self.dimension != 3:
                raise ValueError("dimension: an fcc crystal is 3D: scene.dimension must be 3 "
                                 "(or left out) for kind fcc")
            object.__setattr__(self, "dimension", 3)
        elif self.dimension == 3 and self.kind != "disordered":
            raise ValueError(f"dimension: a {self.kind} scene is "
                             f"{'2D' if self.kind == 'hexagonal' else '1D'}; scene.dimension "
                             "3 takes kind disordered or fcc")
        return self

    @model_serializer(mode="wrap")
    def _without_fixed_height(self, handler):
        """The resolved form leaves ``height`` out where it is fixed (full) by the
        kind: the key then changes no content hash, so the cached and stored
        disordered and chain packings (FIRE runs) keep their identity. Likewise
        ``dimension`` at 2: every config from before the key keeps its hash."""
        data = handler(self)
        if self.kind != "hexagonal":
            data.pop("height", None)
        if self.dimension == 2:
            data.pop("dimension", None)
        return data


class Target(Section):
    """The packing's precompression: a mean overlap or a pressure (one of the two)."""

    delta0: float | None = Field(
        None,
        ge=0.0,
        le=0.2,
        description="target mean overlap over grain-grain contacts [d] (default 1e-3 "
        "when pressure is not given)",
    )
    pressure: float | None = Field(
        None, gt=0.0, le=1.0, description="target pressure [E*]: the mean normal stress, a "
        "force per length in 2D (E* d^2 / d: trace/2 of the virial over the area) and a force "
        "per area in 3D (E* d^2 / d^2, so a number in E*: trace/3 of the virial over the "
        "volume)")

    @model_validator(mode="after")
    def _one_target(self):
        if self.delta0 is not None and self.pressure is not None:
            raise ValueError("delta0: give delta0 or pressure, not both")
        if self.delta0 is None and self.pressure is None:
            object.__setattr__(self, "delta0", 1e-3)
        return self


class Contact(Section):
    """The contact law U = eps_ij / alpha delta^alpha and the grains' masses."""

    alpha: float = Field(2.5, ge=2.0, le=10.0, description="exponent: U = eps/alpha delta^alpha")
    prefactor: Literal["hertz", "paper", "constant"] = Field(
        "hertz",
        description="hertz: 4/3 sqrt(R_ij); paper: 4/3 R_ij; constant: eps (E* = 1)",
    )
    eps: float = Field(1.0, gt=0.0, description="prefactor for prefactor: constant")
    mass: Literal["disk", "sphere"] = Field(
        "disk", description="mass from density 1: disk pi R^2 or sphere 4/3 pi R^3 "
        "(default disk in 2D; in 3D always sphere, the default there)"
    )


class Neighbors(Section):
    """The Verlet neighbour list."""

    skin: float = Field(0.1, gt=0.0, le=2.0, description="Verlet list skin [d]")


# Defaults of the stall keys of Minimize, named: the resolved form leaves them out.
STALL_ACCEPT = 3.0
PUSH_OFF_SKIN = None


class Minimize(Section):
    """Packing protocol: FIRE 2.0 with the box lengths as degrees of freedom."""

    force_tol: float = Field(
        1e-9,
        gt=0.0,
        lt=1.0,
        description="converged when max |net force| <= force_tol x mean contact force "
        "(raised to the float64 floor at tiny overlaps, with a warning)",
    )
    stress_tol: float = Field(
        1e-4, gt=0.0, lt=0.1, description="box relaxation: |sigma_aa - P|/P at convergence"
    )
    target_tol: float = Field(
        1e-3, gt=0.0, le=5e-3, description="relative tolerance on the delta0 or pressure target"
    )
    max_iter: int = Field(5_000_000, ge=1, description="FIRE iteration cap per minimisation")
    max_rounds: int = Field(12, ge=1, le=100, description="pressure updates to hit delta0")
    phi_initial: float = Field(
        0.9, gt=0.3, lt=1.5, description="packing fraction of the random initial state"
    )
    dt_max: float = Field(
        0.3, gt=0.0, le=2.0, description="FIRE dt_max in units of sqrt(m/k) at the target"
    )
    box: Literal["independent", "isotropic"] = Field(
        "independent",
        description="independent: Lx, Ly relax separately (isotropic stress, aspect ratio "
        "drifts by ~delta0); isotropic: one scale factor (fixed aspect ratio)",
    )
    stall_accept_factor: float = Field(
        STALL_ACCEPT, ge=1.0, le=1e3,
        description="a minimisation at force_tol that stops making progress (FIRE restarted "
        "with shorter steps and still stalled) is accepted, with a warning in the packing "
        "file and the summary (fire_warning), if its force residual and stress error are "
        "within this "
        "factor of force_tol and stress_tol; beyond it the pack fails (exit 1); 1: never "
        "accept a stalled state [dimensionless]",
    )
    push_off_skin: float | None = Field(
        PUSH_OFF_SKIN, gt=0.0, le=2.0,
        description="neighbour-list skin of the first minimisation, the push-off from random "
        "positions, where grains travel far [d] (capped so that the period stays wider than "
        "twice the neighbour cutoff; null: neighbors.skin). Measured at 0.5 on the slowest "
        "make fig5 packings (delta0 1e-5, N 10^4): 1.64x, 0.37x and 0.97x the FIRE "
        "iterations of the default for seeds 1-3, 0.87x in all; the other twelve not "
        "measured, so the default stays (benchmarks/results/pack_fig5.json)",
    )

    newton: bool = Field(
        True, description="finish each minimisation with Newton's method on the exact "
        "sparse Hessian once FIRE has reached a force residual of 1e-5 (FIRE takes over again "
        "if Newton does not reach a minimum); false: FIRE alone. Default true in 2D, false "
        "with scene.dimension 3, where the sparse LU of the spheres' Hessian costs more "
        "than the FIRE iterations it saves (measured at N = 10^4, delta0 = 1e-3: 231 s "
        "against 121 s; equal at N = 2000)"
    )

    @model_serializer(mode="wrap")
    def _without_default_keys(self, handler):
        """The resolved form leaves ``stall_accept_factor``, ``push_off_skin`` and
        ``newton`` out at their defaults, so that configs, packing caches and sweep
        folders from before the keys keep their hashes: the acceptance changes only a
        run that would have failed, the default push-off skin is what packings were
        built with, and Newton and FIRE stop at the same tolerances in the same
        minimum (tests/unit/scenes/test_newton.py)."""
        data = handler(self)
        if self.stall_accept_factor == STALL_ACCEPT:
            data.pop("stall_accept_factor", None)
        if self.push_off_skin == PUSH_OFF_SKIN:
            data.pop("push_off_skin", None)
        if self.newton:
            data.pop("newton", None)
        return data


class PackConfig(Section):
    """A pack config (granshock pack): the scene, its target and the packing protocol."""

    preset: PresetName = Field("default", description=PRESET_DESCRIPTION)
    scene: Scene
    target: Target = Field(default_factory=Target)
    contact: Contact = Field(default_factory=Contact)
    neighbors: Neighbors = Field(default_factory=Neighbors)
    minimize: Minimize = Field(default_factory=Minimize)

    @model_validator(mode="before")
    @classmethod
    def _preset(cls, data):
        return presets.fill(data, PACK_SECTIONS)

    @model_validator(mode="after")
    def _scene_target(self):
        if self.scene.kind == "disordered" and self.target.delta0 == 0.0:
            raise ValueError("target.delta0: must be > 0 for a disordered packing")
        resolve_dimension(self.scene, self.contact, self.minimize)
        return self


def resolve_dimension(scene: Scene, contact: Contact, minimize: Minimize) -> None:
    """The keys whose default follows scene.dimension: spheres' masses, and FIRE alone
    (minimize.newton false) in 3D. A 2D config is left as it is, so its resolved form
    and hash do not change; an explicit disk mass in 3D is refused."""
    if scene.dimension != 3:
        return
    if "newton" not in minimize.model_fields_set:
        object.__setattr__(minimize, "newton", False)
    if contact.mass == "sphere":
        return
    if "mass" in contact.model_fields_set:
        raise ValueError("contact.mass: spheres (scene.dimension 3) have sphere masses "
                         "4/3 pi R^3; use contact.mass: sphere or leave it out")
    object.__setattr__(contact, "mass", "sphere")


PACK_SECTIONS = ("scene", "target", "contact", "neighbors", "minimize")


class Piston(Section):
    """The left wall, driven into the packing at a constant speed."""

    speed: float | None = Field(
        None, gt=0.0, le=1.0, description="piston speed u_P [d/t] (default 1e-3)"
    )
    speed_ratio: float | None = Field(
        None,
        gt=0.0,
        le=1e8,
        description="u_P in units of the theory's crossover speed u_P* at the packing's "
        "delta0 (instead of speed)",
    )

    @model_validator(mode="after")
    def _one_speed(self):
        if self.speed is not None and self.speed_ratio is not None:
            raise ValueError("speed: give speed or speed_ratio, not both")
        if self.speed is None and self.speed_ratio is None:
            object.__setattr__(self, "speed", 1e-3)
        return self


class Dissipation(Section):
    """Optional normal dashpot on overlapping pairs (off by default)."""

    eta: float = Field(
        0.0, ge=0.0, description="normal dashpot on overlapping contacts [mass/t]; 0: none"
    )


# Default of integration.max_energy_error: 25x above the largest error any judged
# record reached (fast preset; docs/validation.md, the energy guard), 1000x above
# default's: a run beyond it has a step far too long for its contacts.
MAX_ENERGY_ERROR = 1e-3


class Integration(Section):
    """Velocity Verlet: the time step, the duration and the refusals."""

    dt: Positive | Literal["auto"] = Field(
        "auto", description="time step [t]; auto: dt_factor x the contact time at the "
        "stiffest contact the run will see"
    )
    duration: Positive | Literal["auto"] = Field(
        "auto", description="simulated time [t]; auto: until the front is within "
        "front_margin of the far wall (or max_duration)"
    )
    dt_factor: float = Field(
        0.02, gt=0.0, le=0.5, description="dt = dt_factor sqrt(m_red / k_max) for dt: auto"
    )
    overlap_factor: float = Field(
        2.0, ge=1.0, le=10.0, description="stiffest overlap = overlap_factor x max(shocked "
        "overlap of the 1D theory, largest overlap of the packing)"
    )
    max_overlap: float = Field(
        0.1, gt=0.0, le=0.5, description="refuse pistons whose predicted shocked overlap "
        "exceeds this [d]: Hertz contacts assume overlaps small against the radius"
    )
    front_margin: float = Field(
        0.15, gt=0.0, lt=1.0, description="duration auto: stop when the front is this "
        "fraction of the box length from the far wall"
    )
    max_duration: float | None = Field(
        None, gt=0.0, description="cap on the simulated time [t] (default: 3 x the time "
        "the 1D theory's shock needs to cross the box)"
    )
    max_energy_error: float = Field(
        MAX_ENERGY_ERROR, gt=0.0, le=1.0,
        description="the run stops (exit 1) when its energy balance error |W - dE| / W "
        "exceeds this, checked at records once the piston's work is large enough (from the "
        "second record and 5 contact times on) [dimensionless]; measured errors are 1e-7 to "
        "1e-6 for the default preset, at most 1.1e-5 for fast at the end of a run and 3.8e-5 "
        "at any record after 5 contact times",
    )
    reduced_models: bool = Field(
        True, description="integrate each scene with the least the scene requires: a chain "
        "as a 1D system (nearest-neighbour bonds, no y components, no neighbour list; the "
        "same equations, rounding-level differences; a chain run at N = 2000 ~11x faster); "
        "false: the full 2D machinery for every scene (for checks)"
    )

    @model_serializer(mode="wrap")
    def _without_default_reduction(self, handler):
        """The resolved form leaves ``reduced_models`` out at its default (true): it
        changes no observable beyond rounding (tests/unit/experiment/test_loop.py),
        so runs and sweep folders from before the key keep their identity; false
        is kept, so a check against the full model is a run of its own. Likewise
        ``max_energy_error`` at its default: a guard changes no run it lets finish."""
        data = handler(self)
        if self.reduced_models:
            data.pop("reduced_models", None)
        if self.max_energy_error == MAX_ENERGY_ERROR:
            data.pop("max_energy_error", None)
        return data


class Record(Section):
    """What a run records, and how often: profiles on x bins, fronts, frames."""

    every: Count | Literal["auto"] = Field(
        "auto", description="steps between records; auto: about n_records over the run"
    )
    n_records: int = Field(
        200, ge=10, le=100_000, description="records per run for every: auto (about: the "
        "run's length is predicted from the packing's sound speed before it starts)")
    bin_width: float = Field(1.0, gt=0.0, description="width of the x bins of profiles [d]")
    strips: Count | Literal["auto"] = Field(
        "auto", description="y strips for the front roughness; auto: strips ~5 d high. "
        "Spheres (3D): k, the side of a k x k grid of y-z columns; auto: k = "
        "round(sqrt(Ly Lz) / 5), at least 1"
    )
    trajectory: bool = Field(False, description=(
        "store particle positions and velocities every trajectory_every records (about "
        "21 bytes per grain per frame on disk); granshock export writes them as GSD or XYZ "
        "for OVITO and MDAnalysis, granshock report makes a movie of them"))
    trajectory_every: int = Field(10, ge=1, description="records between trajectory frames")


class Activation(Section):
    """Grains ahead of the front are static: integrate only those a signal may have
    reached.
    """

    enabled: bool = Field(
        True, description="integrate only grains a disturbance may have reached"
    )
    margin: float = Field(
        10.0, ge=0.0, description="distance kept between the farthest disturbed grain and "
        "the activation boundary [d], on top of what the fastest signal covers between checks"
    )
    velocity_threshold: float = Field(
        1e-9, gt=0.0, lt=1.0, description="a grain is disturbed when |v| > this x u_P"
    )


class Checkpoint(Section):
    """Checkpoints of a running shock, for --resume."""

    every: float = Field(
        300.0, ge=0.0, description="wall-clock seconds between checkpoints; 0: none"
    )


class Analysis(Section):
    """How ``granshock analyze`` (and shock, at the end) reads a run."""

    c0: Literal["measure", "theory", "moduli"] | Positive = Field(
        "measure", description="sound speed of the packing: measure (weak-piston run, cached "
        "with the packing), theory (1D chain value), moduli (the packing's c_longitudinal "
        "from its exact Hessian) or a number [d/t]"
    )
    weak_ratio: float = Field(
        0.05, gt=0.0, le=0.5, description="u_P / u_P* of the weak-piston run that measures c0"
    )
    piston_exclusion: float = Field(
        5.0, ge=0.0, description="profile bins within this of the piston are left out [d]"
    )
    wall_fraction: float = Field(
        0.05, gt=0.0, lt=1.0, description="the far-wall approach starts when the wall force "
        "has risen by this fraction of the piston's force rise; later records are left out"
    )
    steady_tol: float = Field(
        0.05, gt=0.0, lt=1.0, description="steady if the slopes of the two halves of the "
        "fit window differ by at most this fraction"
    )
    fields: Literal["bins", "cg"] = Field(
        "bins", description="the fields the shocked state and the Hugoniot are read from: "
        "bins (x bins) or cg (coarse-grained with a Lucy kernel, recorded during the run)"
    )
    cg_width: float = Field(
        0.5, gt=0.0, le=5.0, description="standard deviation of the CG Lucy kernel [d] "
        "(its cutoff is 3.24 times this); used with fields: cg"
    )


SHOCK_SECTIONS = (
    "piston", "dissipation", "integration", "record", "activation", "checkpoint", "analysis",
)


class ShockConfig(Section):
    """A shock config (granshock shock): a packing (a file or the sections that build it),
    the piston and how the run is integrated, recorded and analysed.
    """

    preset: PresetName = Field("default", description=PRESET_DESCRIPTION)
    packing: str | None = Field(
        None, description="packing file (HDF5) to shock; otherwise scene/target/contact "
        "describe the packing, which is built and cached"
    )
    scene: Scene | None = None
    target: Target | None = None
    contact: Contact | None = None
    neighbors: Neighbors = Field(default_factory=Neighbors)
    minimize: Minimize = Field(default_factory=Minimize)
    piston: Piston = Field(default_factory=Piston)
    dissipation: Dissipation = Field(default_factory=Dissipation)
    integration: Integration = Field(default_factory=Integration)
    record: Record = Field(default_factory=Record)
    activation: Activation = Field(default_factory=Activation)
    checkpoint: Checkpoint = Field(default_factory=Checkpoint)
    analysis: Analysis = Field(default_factory=Analysis)

    @model_validator(mode="before")
    @classmethod
    def _preset(cls, data):
        return presets.fill(data, PACK_SECTIONS + SHOCK_SECTIONS)

    @model_validator(mode="after")
    def _packing_source(self):
        if self.packing is None and self.scene is None:
            raise ValueError("scene: give a packing file (packing: PATH) or a scene section")
        if self.packing is None:
            if self.target is None:
                object.__setattr__(self, "target", Target())
            if self.contact is None:
                object.__setattr__(self, "contact", Contact())
            if self.scene.kind == "disordered" and self.target.delta0 == 0.0:
                raise ValueError("target.delta0: must be > 0 for a disordered packing")
            resolve_dimension(self.scene, self.contact, self.minimize)
        return self

    def pack_config(self) -> PackConfig:
        """The pack part (only when the packing is built from scene/target/contact)."""
        return PackConfig(
            scene=self.scene, target=self.target, contact=self.contact,
            neighbors=self.neighbors, minimize=self.minimize,
        )
