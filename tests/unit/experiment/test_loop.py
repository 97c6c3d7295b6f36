"""The run loop's reduced models give the full model's observables; resume stays
bit-identical; the energy guard stops a run that does not conserve energy."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from granshock_cli import config as cfgmod
from granshock_cli.analysis.shock_analysis import front_speed, wall_approach_index
from granshock_cli.errors import InputError, RunFailure
from granshock_cli.experiment.loop import PistonLoop
from granshock_cli.experiment.plan import make_plan
from granshock_cli.md.chain import ChainVerlet
from granshock_cli.md.integrate import VelocityVerlet
from granshock_cli.scenes import build
from granshock_cli.storage import read_packing

# Series compared exactly, extensive (scaled by the grain count), and the rest.
EXACT = ("step", "time", "piston_position")
ENERGIES = ("kinetic_energy", "elastic_energy", "work", "dissipated")
FORCES = ("piston_force", "wall_force")


def shock_cfg(scene, **sets):
    data = {**scene, "checkpoint": {"every": 0}}
    data = cfgmod.apply_overrides(data, [f"{k}={v}" for k, v in sets.items()])
    return cfgmod.validate(cfgmod.ShockConfig, data, "test")


def chain_scene(n=300, delta0=1e-3):
    return {"scene": {"kind": "chain", "n_particles": n}, "target": {"delta0": delta0}}


def run(cfg, packing=None, on_record=None):
    packing = packing or build(cfg.pack_config())
    r = PistonLoop(cfg, packing, make_plan(cfg, packing))
    r.start()
    return r, r.run(on_record)


def differences(ref, red, u_p, ratio=1.0) -> dict:
    """max |red - ref| of every recorded series and profile of two runs, each over a
    scale of its own kind; ``ratio``: N_ref / N_red, by which extensive records
    (energies, wall forces, counts) of the reduced run are multiplied. Keys as in
    :meth:`Recorder.arrays`, over the records both have, and ``n_records``: how
    many more one has; the strip fronts of ``red`` are broadcast to ``ref``'s
    strips (a reduced scene has one)."""
    a, b = ref.recorder.arrays(), red.recorder.arrays()
    k = min(len(a["series/step"]), len(b["series/step"]))
    out = {"n_records": abs(len(a["series/step"]) - len(b["series/step"]))}
    a, b = {key: v[:k] for key, v in a.items()}, {key: v[:k] for key, v in b.items()}
    work = np.abs(a["series/work"]).max()
    force = np.abs(a["series/piston_force"]).max()
    sigma = np.abs(a["profiles/sigma_xx"]).max()
    rho = np.abs(a["profiles/density"]).max()
    m = ref.packing.mass.mean()
    scales = {"series/front": ref.packing.box.lx, "strips": ref.packing.box.lx,
              "profiles/u_x": u_p, "profiles/u_y": u_p, "profiles/temperature": m * u_p**2,
              "profiles/kinetic_xx": rho * u_p**2, "profiles/kinetic_yy": rho * u_p**2,
              **{f"series/{k}": work for k in ENERGIES},
              **{f"series/{k}": force for k in FORCES},
              **{f"profiles/{k}": sigma for k in ("sigma_xx", "sigma_yy", "sigma_xy",
                                                  "pressure")},
              **{f"series/{k}": 1.0 for k in EXACT}}
    extensive = {f"series/{k}" for k in ENERGIES + FORCES + ("n_active",)} | {"profiles/count"}
    for key, x in a.items():
        y = b[key] if key != "strips" else np.broadcast_to(b[key][:, :1], x.shape)
        y = y * ratio if key in extensive else y
        out[key] = float(np.abs(x - y).max() / scales.get(key, np.abs(x).max() or 1.0))
    return out


def test_a_chain_runs_as_a_1d_system_unless_switched_off():
    cfg = shock_cfg(chain_scene(40))
    packing = build(cfg.pack_config())
    r = PistonLoop(cfg, packing, make_plan(cfg, packing))
    assert isinstance(r.vv, ChainVerlet) and r.static_nl is None
    off = shock_cfg(chain_scene(40), **{"integration.reduced_models": False})
    assert isinstance(PistonLoop(off, packing, make_plan(off, packing)).vv, VelocityVerlet)
    hexagonal = shock_cfg({"scene": {"kind": "hexagonal", "n_particles": 120}})
    hp = build(hexagonal.pack_config())
    assert isinstance(PistonLoop(hexagonal, hp, make_plan(hexagonal, hp)).vv, VelocityVerlet)


def test_a_chain_off_its_line_is_refused():
    cfg = shock_cfg(chain_scene(40))
    packing = build(cfg.pack_config())
    packing.pos[5, 1] += 1e-3
    with pytest.raises(InputError, match="reduced_models: false"):
        PistonLoop(cfg, packing, make_plan(cfg, packing))


CHAIN_CASES = [(3.0, 0.0), (30.0, 0.0), (10.0, 0.05)]


@pytest.mark.parametrize(("ratio", "eta"), CHAIN_CASES)
def test_the_1d_chain_records_what_the_2d_machinery_records(ratio, eta):
    """Every series and profile of a whole run, 1D against 2D (N = 300, ~25000
    steps). The two integrate the same equations; they differ in the rounding of
    the pair force ((f / r) dx against f) and of the dashpot, and a shocked chain
    amplifies such differences: measured up to 2.3e-10 of each quantity's scale
    (u_x at 30 u_P*; u_P for velocities, the piston's work for energies, ...),
    1e-15 at 3 u_P*. Tolerance 1e-8;
    counts, steps, times and the piston are exact."""
    sets = {"piston.speed_ratio": ratio, "dissipation.eta": eta}
    cfg = shock_cfg(chain_scene(), **sets)
    packing = build(cfg.pack_config())
    red = run(cfg, packing)[0]
    ref = run(shock_cfg(chain_scene(), **sets, **{"integration.reduced_models": False}),
              packing)[0]
    diff = differences(ref, red, red.plan.u_p)
    for key in ("n_records", "series/step", "series/time", "series/piston_position",
                "series/n_active", "profiles/count"):
        assert diff[key] == 0.0, key
    worst = max(diff, key=diff.get)
    assert diff[worst] < 1e-8, (worst, diff[worst])
    assert red.vv.work > 0.0 and (red.vv.dissipated > 0.0) == (eta > 0.0)


def test_the_chain_comparison_sees_a_wrong_1d_force():
    """The test above can fail: the same run with the 1D bond prefactor off by 1e-6
    differs by 1.5e-4 of u_P in u_x (measured), 10^4 x the tolerance."""
    cfg = shock_cfg(chain_scene(), **{"piston.speed_ratio": 3.0})
    packing = build(cfg.pack_config())
    broken = PistonLoop(cfg, packing, make_plan(cfg, packing))
    broken.vv.sys.bond_eps *= 1.0 + 1e-6
    broken.start()
    broken.run()
    ref = run(shock_cfg(chain_scene(), **{"piston.speed_ratio": 3.0,
                                          "integration.reduced_models": False}), packing)[0]
    diff = differences(ref, broken, broken.plan.u_p)
    assert max(diff.values()) > 1e-5


class Stop(Exception):
    pass


@pytest.mark.portable
@pytest.mark.parametrize("reduced", [True, False])
def test_a_resumed_chain_run_is_bit_identical(tmp_path, reduced):
    """Stop at a checkpoint after 37 records, resume in a new run: every record
    and the final state equal an uninterrupted run's, bit for bit."""
    cfg = shock_cfg(chain_scene(200), **{"piston.speed_ratio": 5.0, "dissipation.eta": 0.01,
                                         "integration.reduced_models": reduced})
    packing = build(cfg.pack_config())
    full = run(cfg, packing)[0]
    ckpt = tmp_path / "run.ckpt"

    def stop_after(r, values):
        if r.recorder.n_records == 38:
            r.save_checkpoint(ckpt)
            raise Stop

    with pytest.raises(Stop):
        run(cfg, packing, stop_after)
    resumed = PistonLoop(cfg, packing, make_plan(cfg, packing))
    resumed.restore_checkpoint(ckpt)
    resumed.run()
    a, b = full.recorder.arrays(), resumed.recorder.arrays()
    assert a.keys() == b.keys()
    for key in a:
        assert np.array_equal(a[key], b[key]), key
    for name in ("pos", "vel", "force"):
        assert np.array_equal(getattr(full.vv.sys, name), getattr(resumed.vv.sys, name))
    assert np.array_equal(full.vv.totals, resumed.vv.totals)


def crystal_scene(height, n=1500):
    """The paper's Fig. 3 crystal (configs/sweep_crystal.yaml): delta0 = 0, u_P = 1e-3."""
    return {"scene": {"kind": "hexagonal", "n_particles": n, "aspect_ratio": 12.0,
                      "height": height},
            "target": {"delta0": 0.0}, "piston": {"speed": 1e-3}}


def shock_speed(r) -> float:
    a, box, opt = r.recorder.arrays(), r.packing.box, r.cfg.analysis
    t = a["series/time"]
    fit = front_speed(t, a["series/front"], wall_approach_index(r.recorder.series,
                                                                opt.wall_fraction),
                      box.x_lo, box.x_hi, opt.piston_exclusion, opt.steady_tol)
    return fit.v_s


@pytest.fixture(scope="module")
def fig3_full():
    """The full-height Fig. 3 runs (150 columns x 10 rows), one per eta."""
    return {eta: run(shock_cfg(crystal_scene("full"), **{"dissipation.eta": eta}))[0]
            for eta in (0.0, 0.02, 0.25)}


@pytest.mark.parametrize("eta", [0.0, 0.02, 0.25])
def test_the_minimal_crystal_records_what_the_full_crystal_records(fig3_full, eta):
    """Fig. 3 at minimal height (3 rows) against the full crystal (10 rows): the
    same columns, box and shock path; profiles per unit height, the front, v_S,
    and energies, forces and counts per grain (x 10/3). A planar shock is uniform
    in y; the full crystal's rows differ only by the rounding of their y
    coordinates. Measured: 1.3e-10 of the scale (u_x at eta = 0; 5e-12 at eta = 0.25);
    v_S to 1e-14. Tolerance 1e-8. Left out: the strip fronts (one strip against
    two) and, at eta = 0, the mean overlap per contact: without a dashpot the
    grains drift in y by ~1e-13 d, the 1e-13 d gap between neighbours in a column
    closes here and there, and such force-free contacts (1 in 10 bonds of a full
    column, 1 in 3 of a minimal one) change the contact count the mean divides by
    (an 18 % difference, in bins next to the piston) while no force sees them."""
    full = fig3_full[eta]
    mini = run(shock_cfg(crystal_scene("minimal"), **{"dissipation.eta": eta}))[0]
    assert mini.packing.n == full.packing.n * 3 // 10 and mini.plan.n_strips == 1
    assert mini.packing.box.lx == full.packing.box.lx
    diff = differences(full, mini, 1e-3, full.packing.n / mini.packing.n)
    # the force-free contacts (above) also come and go under the weak dashpot: eta =
    # 0.02 damps the 1e-13 d drift in y too slowly, and with records at the cadence
    # n_records gives since it counts on the crystal's sound speed, one record met
    # such a contact (measured 0.13 of the mean overlap); eta = 0.25 damps it
    skip = {"strips"} | ({"profiles/overlap"} if eta < 0.25 else set())
    for key in ("n_records", "series/step", "series/n_active", "profiles/count"):
        assert diff[key] == 0.0, key
    worst = max((k for k in diff if k not in skip), key=diff.get)
    assert diff[worst] < 1e-8, (worst, diff[worst])
    assert shock_speed(mini) == pytest.approx(shock_speed(full), rel=1e-10)


def test_the_crystal_comparison_sees_a_wrong_period(fig3_full):
    """The test above can fail: 3 rows in a period 0.1 % longer than 3 a (rows cut
    without keeping the lattice's period: the bonds across the seam open by
    1.5e-3 d, so the seam row starts apart) record another shock: u_x differs by
    2 u_P in places and the run stops 8 records later (measured)."""
    cfg = shock_cfg(crystal_scene("minimal"))
    packing = build(cfg.pack_config())
    packing.box = replace(packing.box, ly=packing.box.ly * 1.001)
    broken = run(cfg, packing)[0]
    full = fig3_full[0.0]
    diff = differences(full, broken, 1e-3, full.packing.n / broken.packing.n)
    assert diff["profiles/u_x"] > 0.1 and diff["n_records"] > 0


def test_scenes_uniform_in_y_record_one_strip():
    """A chain and a minimal-height crystal have one y strip (no roughness to
    measure; a chain's other strips would be empty, with a front at the piston);
    asking for more is refused. The full crystal keeps strips ~5 d high."""
    for scene in (chain_scene(40), crystal_scene("minimal", 300)):
        cfg = shock_cfg(scene)
        packing = build(cfg.pack_config())
        assert make_plan(cfg, packing).n_strips == 1
        many = shock_cfg(scene, **{"record.strips": 3})
        with pytest.raises(InputError, match=r"record\.strips = 3: a"):
            make_plan(many, packing)
    cfg = shock_cfg(crystal_scene("full"))
    assert make_plan(cfg, build(cfg.pack_config())).n_strips == 2  # Ly = 10 d


def test_a_period_too_short_for_the_skin_is_refused():
    """A minimal crystal has the rows its own skin needs; shocked with a larger
    skin, the neighbour list would see pairs twice: an input error naming the key."""
    packing = build(shock_cfg(crystal_scene("minimal", 300)).pack_config())
    cfg = shock_cfg(crystal_scene("minimal", 300), **{"neighbors.skin": 0.6})
    with pytest.raises(InputError, match=r"neighbors\.skin = 0\.6"):
        PistonLoop(cfg, packing, make_plan(cfg, packing))


# ---- the energy guard ----

def jammed_cfg(jammed_path, **sets):
    return shock_cfg({"packing": str(jammed_path), "analysis": {"c0": "theory"}}, **sets)


def test_a_step_near_the_stability_limit_stops_on_the_energy_guard(jammed_path):
    """dt = 3 is about twice the contact time of the stiffest contact (dt_factor ~2):
    Verlet is still stable, but the energy balance is off by percents."""
    cfg = jammed_cfg(jammed_path, **{"integration.dt": 3.0})
    with pytest.raises(RunFailure, match=r"energy balance error .* exceeds its bound "
                       r"integration.max_energy_error = 0.001") as err:
        run(cfg, read_packing(jammed_path))
    assert err.value.exit_code == 1 and "lower integration.dt" in err.value.hint
    # with the bound raised to 1 it runs on until the error exceeds the work itself
    loose = jammed_cfg(jammed_path, **{"integration.dt": 3.0, "integration.max_energy_error": 1})
    with pytest.raises(RunFailure, match=r"energy balance error 1\.\d+ .* = 1:"):
        run(loose, read_packing(jammed_path))


def test_the_energy_guard_waits_for_the_start_up_impulse(jammed_path):
    """fast's dt, a strong piston, a record every step: while the work is small the
    start-up impulse puts the error above 1e-3; the guard judges from 5 contact
    times on, where it is ~30x below the bound (measured 3.8e-5), and the run ends."""
    cfg = jammed_cfg(jammed_path, **{"integration.dt_factor": 0.08, "record.every": 1,
                                     "piston.speed_ratio": 100.0})
    r, out = run(cfg, read_packing(jammed_path))
    ser = r.recorder.series
    work = np.asarray(ser["work"]) - ser["work"][0]
    de = sum(np.asarray(ser[k]) - ser[k][0] for k in ("kinetic_energy", "elastic_energy"))
    err = np.abs(work[1:] - de[1:]) / work[1:]
    judged = np.asarray(ser["time"][1:]) >= 5.0 * r.plan.contact_time
    assert err[~judged].max() > 1e-3 > 10 * err[judged].max()
    assert out.stop_reason == "front_reached_far_wall"


def test_the_energy_bound_at_its_default_changes_no_hash(jammed_path):
    """Configs from before the key keep their identity; another bound is another run."""
    plain = cfgmod.config_hash(jammed_cfg(jammed_path))
    assert cfgmod.config_hash(jammed_cfg(jammed_path, **{"integration.max_energy_error": 1e-3})) \
        == plain
    assert cfgmod.config_hash(jammed_cfg(jammed_path, **{"integration.max_energy_error": 1e-2})) \
        != plain


def test_the_static_list_is_the_packing_list_at_start_and_on_resume(jammed_path, tmp_path):
    """start takes the static list from the run's first (full) list, a resume
    builds it from the packing: both hold the pairs and offsets of a list built on
    the untouched packing, bit for bit (the records read it; prefactors are not
    kept, the records derive them); and the comparison sees a list built on
    moved grains."""
    from granshock_cli.md import neighbors

    packing = read_packing(jammed_path)
    cfg = jammed_cfg(jammed_path)
    ref = packing.system(skin=cfg.neighbors.skin)
    ref.rebuild()
    want = neighbors.frozen(ref.nl)

    def same(nl):
        return nl.eps.size == 0 and all(np.array_equal(getattr(nl, a), getattr(want, a))
                                        for a in ("start", "index"))

    r = PistonLoop(cfg, packing, make_plan(cfg, packing))
    assert r.static_nl is None
    r.start()
    r._advance()
    assert same(r.static_nl)
    assert r.vv.sys.nl.n_rows < packing.n  # the run's own list was cut to the front
    ckpt = tmp_path / "run.ckpt"
    r.save_checkpoint(ckpt)
    resumed = PistonLoop(cfg, packing, make_plan(cfg, packing))
    resumed.restore_checkpoint(ckpt)
    assert same(resumed.static_nl)
    moved = packing.system(skin=cfg.neighbors.skin)
    moved.pos[:, 0] *= 1.01
    moved.rebuild()
    assert not same(neighbors.frozen(moved.nl))
