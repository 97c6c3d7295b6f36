"""c0 of a packing: the front speed of a weak-piston run, cached in the packing file.

The weak run drives the piston at u_P = weak_ratio x u_P* (well inside the
linear regime); its measured front speed is divided by the 1D theory's Mach
number at that u_P / u_P* (1 + (alpha-2)/4 weak_ratio to first order, 0.6 % at
the default 0.05), which removes the leading nonlinear correction.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

from granshock_cli import config as cfgmod
from granshock_cli import storage, theory
from granshock_cli.errors import InputError, RunFailure
from granshock_cli.experiment import shock
from granshock_cli.experiment.limits import chain_of
from granshock_cli.scenes import Packing


def c0_key(options, cfg: cfgmod.ShockConfig) -> str:
    return cfgmod.content_hash({
        "weak_ratio": options.weak_ratio, "integration": cfgmod.resolved(cfg.integration),
        "record": cfgmod.resolved(cfg.record), "neighbors": cfgmod.resolved(cfg.neighbors),
    })


def weak_config(cfg: cfgmod.ShockConfig, packing_path: str) -> cfgmod.ShockConfig:
    """The weak-piston run that measures c0: the config's integration and records, the
    piston at analysis.weak_ratio u_P*, no checkpoints, no frames, c0 from the theory
    (only to normalise its own Mach number)."""
    data = cfgmod.resolved(cfg)
    data["piston"] = {"speed": None, "speed_ratio": cfg.analysis.weak_ratio}
    data["analysis"] = {**data["analysis"], "c0": "theory"}
    data["packing"] = packing_path
    for sec in ("scene", "target", "contact"):
        data[sec] = None
    data["checkpoint"] = {"every": 0}
    data["record"]["trajectory"] = False
    return cfgmod.validate(cfgmod.ShockConfig, data, "weak-piston run")


def measure_c0(packing: Packing, packing_path: str, cfg: cfgmod.ShockConfig, log=None) -> dict:
    """The packing's c0 (cached under ``observables/c0/<key>`` in the packing file)."""
    log = log or (lambda msg: None)
    options = cfg.analysis
    delta0 = float(packing.diagnostics.get("delta0", 0.0))
    if delta0 <= 0.0:
        return {"c0": 0.0, "source": "sonic vacuum (delta0 = 0)"}
    key = c0_key(options, cfg)
    cached = storage.read_c0(packing_path, key)
    if cached is not None:
        return cached
    weak_cfg = weak_config(cfg, packing_path)
    log(f"measuring c0: weak-piston run at u_P = {options.weak_ratio} u_P*")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "weak.h5"
        weak = shock.simulate(weak_cfg, out)
        c0_1d = float(weak.summary["c0_theory"])  # only to normalise M; v_S is measured
        summary = shock.analyze_file(out, c0_1d, None, "1D theory", weak_cfg.analysis)
    r, _, _ = chain_of(packing)
    mach = float(theory.master_curve(options.weak_ratio, alpha=packing.law.alpha,
                                     delta0=delta0, R=r))
    v_weak = summary.get("v_S")
    result = {
        "c0": v_weak / mach if v_weak else None,
        "c0_err": (summary.get("v_S_err") or 0.0) / mach if v_weak else None,
        "v_weak": v_weak,
        "weak_ratio": options.weak_ratio,
        "mach_correction": mach,
        "steady": summary.get("steady"),
        "source": "weak-piston run",
        "key": key,
    }
    if result["c0"] is not None:
        try:
            storage.write_c0(packing_path, key, result)
        except (OSError, RunFailure) as exc:  # a read-only packing: measured, not cached
            log(f"could not cache c0 in {packing_path}: {exc}")
    return result


def resolve_c0(options, packing: Packing | None, packing_path: str | None,
               cfg: cfgmod.ShockConfig | None, summary: dict, log=None,
               diagnostics: dict | None = None) -> tuple[float | None, float | None, str]:
    """(c0, its standard error or None, where it came from) by the ``analysis.c0`` rule.

    diagnostics: the packing's (for ``moduli``; default the packing's own)."""
    if isinstance(options.c0, (int, float)):
        return float(options.c0), None, "config"
    if options.c0 == "theory":
        return float(summary.get("c0_theory", float("nan"))), None, "1D theory"
    if options.c0 == "moduli":
        if diagnostics is None and packing is not None:
            diagnostics = packing.diagnostics
        return c0_of_moduli(diagnostics or {})
    if packing is None or cfg is None:
        return None, None, "unavailable"
    res = measure_c0(packing, packing_path, cfg, log=log)
    return (res.get("c0"), res.get("c0_err"),
            res.get("source", "") + (" (cached)" if "key" in res else ""))



def c0_of_moduli(diagnostics: dict) -> tuple[float, None, str]:
    """c0 = the packing's c_longitudinal, sqrt((B + G) / rho) in 2D and
    sqrt((B + 4G/3) / rho) in 3D, from its exact Hessian
    (scenes.moduli): the long-wavelength sound speed a weak shock tends to, with no
    weak-piston run. InputError when the packing has none."""
    c_l = diagnostics.get("c_longitudinal")
    if c_l is None or not math.isfinite(float(c_l)):
        why = ("the moduli were not measured" if not diagnostics.get("moduli_measured")
               else "it has no c_longitudinal")
        raise InputError(f"analysis.c0 = moduli: the packing's moduli give no c0 ({why}); "
                         "use --set analysis.c0=theory or --c0 VALUE")
    return float(c_l), None, "moduli (exact Hessian)"
