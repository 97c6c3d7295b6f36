"""The paper's quantitative statements, one by one, against the data.

Gomez, Turner & Vitelli (PRE 86, 041302, 2012), Sec. III and IV, state numbers
(exponents, widths, bounds) and behaviours (oscillating or monotonic crystal
profiles, stable shocks). :func:`claims` turns each into a :class:`Claim`: what
the paper says, what the data measure with their errors, and a verdict that
can say no (``AGREE_SIGMA``, ``APPROX_REL`` and ``approximately`` are those of
:mod:`granshock_cli.analysis.verdicts`):

* a number the paper gives (an exponent): ``agrees`` when the measurement is
  within ``AGREE_SIGMA`` combined errors of it, else ``differs by k sigma``;
* a number the paper gives as approximate ("~50 grains", "Q ~ 1"): the band
  it states, the paper's value +- ``APPROX_REL`` (``approximately``):
  inside agrees, beyond an edge by more than ``AGREE_SIGMA`` errors differs;
* a bound ("below 5-6 grains", "Q < 1"): ``differs`` only when the data lie
  beyond it by more than ``AGREE_SIGMA`` errors;
* a behaviour (oscillating / monotonic, stable): ``agrees`` or ``differs``, the
  numbers behind it in the note;
* ``not measured`` with the reason, when the data cannot decide (no run in the
  regime, a width still growing, no error to judge with).

The statements live by subject: :mod:`.exponents` (Fig. 5 and Dyakov's
stability, Fig. 9), :mod:`.front` (steady, behind, jumps, width, asymmetry,
roughness: Fig. 7 and 10), :mod:`.thermal` (Sec. IV), :mod:`.crystal` (Fig. 3)
and :mod:`.common` (the regimes of runs they share).

Inputs are plain data: the ``collapse.json`` dict, run summaries (dicts), and
for the crystal the co-moving profile arrays. No I/O.
"""

from __future__ import annotations

from collections.abc import Sequence

from granshock_cli.analysis.paper import exponents, front, thermal
from granshock_cli.analysis.paper.crystal import crystal_claim
from granshock_cli.analysis.verdicts import Claim, not_measured, number

# ---- all of them ----

def claims(collapse: dict | None, runs: Sequence[dict], crystal: Sequence[dict] = (),
           alpha: float = 2.5) -> list[Claim]:
    """Every statement of the paper this module knows, in the paper's order.

    collapse: the collapse.json dict (None without a sweep: the exponent rows
    are then not measured); runs: the disordered runs' summaries (with
    ``roughness_err`` when the caller has the series); crystal: the crystal
    runs for :func:`crystal_claim`.
    """
    runs = list(runs)
    per = (collapse or {}).get("per_delta0")
    if collapse:
        sweep = [exponents.c0_claim(collapse), exponents.ustar_claim(collapse),
                 *exponents.strong_claims(collapse), exponents.strong_delta0_claim(collapse)]
    else:
        why = not_measured("needs a sweep over delta0 and u_P (collapse.json)")
        sweep = [Claim(k, s, w, e, "n/a", why) for k, s, w, e in (
            ("c0_exponent", "c0 ~ delta0^(1/4)", "Sec. III.C, Fig. 5a inset", "1/4"),
            ("ustar_exponent", "u_P* ~ delta0^(5/4)", "Sec. III.C, Fig. 5b inset", "5/4"),
            ("strong_exponent", "v_S ~ u_P^(1/5) for strong shocks", "Sec. III.C, Fig. 5b",
             "1/5"),
            ("strong_delta0", "Strong shocks do not feel the precompression: v_S at a fixed "
             "u_P independent of delta0", "Sec. III.C (the strong-shock scaling)", "0"))]
    out = [front.steady_claim(runs), front.behind_claim(runs), *front.jump_claims(runs), *sweep,
           front.width_claim(runs, per, "weak", 50.0), front.width_claim(runs, per, "strong", 10.0),
           *front.asymmetry_claims(runs, per), front.roughness_claim(runs)]
    out += [crystal_claim(c, alpha) for c in sorted(crystal, key=lambda c: number(c, "eta"))]
    out.append(thermal.thermal_claim(runs, per, alpha))
    if collapse:
        out.append(exponents.dyakov_claim(collapse))
    else:
        out.append(Claim("dyakov", "Shocks are stable (Dyakov)", "Sec. III.E, Fig. 9", "stable",
                         "n/a", not_measured("needs a sweep over u_P (collapse.json)")))
    return out
