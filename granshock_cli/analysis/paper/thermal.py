"""U_thermal against U_total (Sec. IV): the 1D theory's ratio, and why 2D runs
have none to compare with."""

from __future__ import annotations

import math
from collections.abc import Sequence

from granshock_cli import theory
from granshock_cli.analysis.paper.common import REGIME_TEXT, n_runs, regime, value_range
from granshock_cli.analysis.verdicts import (
    Claim,
    Verdict,
    finite,
    fmt_pm,
    interval,
    not_measured,
    number,
    pool,
)

# ---- U_thermal (Sec. IV) ----

def thermal_ratio_error(run: dict, alpha: float) -> float:
    """Error of thermal_ratio from those of the temperature and of delta_S.

    thermal_ratio = 2 T / U_thermal(delta_S, delta0); U_thermal's relative error
    from delta_S_err by a central difference (eps and R cancel in the ratio).
    """
    ratio, t, t_err = (number(run, k) for k in ("thermal_ratio", "temperature_S",
                                              "temperature_S_err"))
    d_s, d_err, d0 = (number(run, k) for k in ("delta_S", "delta_S_err", "delta0"))
    if not (finite(ratio) and t > 0):
        return math.nan
    rel_t = t_err / t if finite(t_err) else 0.0
    rel_u = 0.0
    if finite(d_err) and d_err > 0 and d_s - d_err > d0 >= 0:
        hi, lo, mid = (float(theory.thermal_energy(x, d0, alpha=alpha, eps=1.0, per="grain"))
                       for x in (d_s + d_err, d_s - d_err, d_s))
        rel_u = abs(hi - lo) / (2.0 * mid) if mid > 0 else math.nan
    elif finite(d_err) and d_err > 0:
        return math.nan  # delta_S - delta0 is within its error: U_thermal is unknown
    return abs(ratio) * math.hypot(rel_t, rel_u)


def thermal_claim(runs: Sequence[dict], per_delta0: dict | None, alpha: float) -> Claim:
    """The fluctuation energy behind strong shocks against the paper's U_thermal.

    thermal_ratio is the fluctuation *kinetic* energy per grain over U_thermal,
    which is all of the thermal energy: under equipartition the kinetic share is
    1/2, if it were all kinetic 1, so for the chain the statement is
    1/2 <= ratio <= 1. That U_thermal is the chain's, one contact per grain; a
    grain of a 2D packing has z/2 ~ 2 contacts whose overlaps do not all jump
    from delta0 to the mean delta_S, and the paper gives no 2D form, so the
    disordered runs' ratio is quoted with the verdict ``no 2D theory`` (None):
    the [1/2, 1] interval would judge a 2D measurement against a 1D number.
    Sphere runs (``dimension`` 3) say ``no 3D theory``, with z/2 ~ 3.
    Runs marked ``chain: True`` (a 1D chain) are judged on the interval.
    """
    what = "The thermal energy behind strong shocks is U_thermal (energy jump condition)"
    where = "Sec. IV, Eq. (U_thermal)"
    sel = [r for r in regime(runs, per_delta0, "strong") if finite(r.get("thermal_ratio"))]
    weak = [number(r, "thermal_ratio") for r in regime(runs, per_delta0, "weak")]
    if not sel:
        return Claim("thermal", what, where, "0.5 to 1", "n/a",
                     not_measured(f"no run with {REGIME_TEXT['strong']} and a thermal ratio"))
    v, e = pool([r["thermal_ratio"] for r in sel], [thermal_ratio_error(r, alpha) for r in sel])
    chain = all(r.get("chain") is True for r in sel)
    note = (f"{n_runs(len(sel))} with {REGIME_TEXT['strong']}: fluctuation kinetic energy per "
            "grain over the paper's U_thermal per grain at the measured delta_S (1/2 under "
            "equipartition, 1 if all kinetic); U_thermal is the chain's, one contact per "
            "grain")
    if chain:
        verdict = interval(v, e, 0.5, 1.0)
    else:
        # z/2 = D contacts a grain at isostaticity (z = 2D)
        dim = max(int(number(r, "dimension")) if finite(r.get("dimension")) else 2
                  for r in sel)
        verdict = Verdict(None, f"no {dim}D theory: the paper's U_thermal is the chain's")
        note += (f", where a grain of a {dim}D packing has about z/2 = {dim} contacts and the "
                 f"paper gives no {dim}D form: no verdict")
    if any(finite(w) for w in weak):
        note += f"; weak shocks ({REGIME_TEXT['weak']}): {value_range(weak, '{:.3g}')}"
    return Claim("thermal", what, where, "0.5 to 1 (chain)", fmt_pm(v, e), verdict, note)
