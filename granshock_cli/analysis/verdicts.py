"""Verdicts of a measurement against a statement, and how they are written.

A number the paper gives is judged two-sided (:func:`two_sided`), a bound
one-sided (:func:`bound`), a range by :func:`interval`; a statement about every
run by the chi2 of the runs against it (:func:`consistency`), converted to the
same k-sigma scale. :class:`Claim` is one row of the paper-against-data table.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

AGREE_SIGMA = 2.0  # two-sided 95 %: a measurement this close to the paper agrees
APPROX_REL = 0.2  # the paper's "~": its value read as the band +- 20 % (see approximately)
NOT = "not measured"


# ---- numbers as text ----

def finite(x) -> bool:
    return x is not None and isinstance(x, (int, float, np.floating)) and math.isfinite(x)


def present_errors(*errs) -> list[float]:
    return [float(e) for e in errs if finite(e) and e > 0]


def fmt_pm(value, stat=None, syst=None, *, labels: bool = False, sig: int = 2) -> str:
    """value +- stat +- syst, the errors to ``sig`` digits and the value to match.

    Values below 1e-3 or from 1e4 share a power of ten: (3.27 +- 0.17)e-06.
    ``labels`` names the errors (stat), (syst). "n/a" for a missing value;
    an error that is missing is left out.
    """
    if not finite(value):
        return "n/a"
    value = float(value)
    errs = present_errors(stat, syst)
    power = math.floor(math.log10(abs(value))) if value else 0
    scale = 10.0**power if (power < -3 or power >= 4) else 1.0
    if not errs:
        body = f"{value / scale:.4g}"
        return body if scale == 1.0 else f"{body}e{power:+03d}"
    dec = max(0, sig - 1 - math.floor(math.log10(min(errs) / scale)))
    parts = [f"{value / scale:.{dec}f}"]
    for name, e in (("stat", stat), ("syst", syst)):
        if finite(e) and e > 0:
            parts.append(f"{e / scale:.{dec}f}" + (f" ({name})" if labels else ""))
    body = " +- ".join(parts)
    return body if scale == 1.0 else f"({body})e{power:+03d}"


# ---- verdicts ----

@dataclass(frozen=True)
class Verdict:
    """agrees: True, False, or None (not measured); sigma: the distance in errors."""

    agrees: bool | None
    text: str
    sigma: float = math.nan


def not_measured(why: str) -> Verdict:
    return Verdict(None, f"{NOT}: {why}")


def _from_distance(distance: float, err: float, n_sigma: float) -> Verdict:
    """distance > 0 counts against the statement (beyond a bound, or off a value)."""
    if finite(err) and err > 0:
        k = distance / err
        if k <= n_sigma:
            return Verdict(True, "agrees", k)
        return Verdict(False, f"differs by {k:.1f} sigma", k)
    # no error to judge with: only an exact match or a bound kept can agree
    if distance <= 0:
        return Verdict(True, "agrees (no error estimate)")
    return Verdict(False, "differs (no error estimate)")


def two_sided(value, err, expected, expected_err=0.0, n_sigma=AGREE_SIGMA) -> Verdict:
    """The value against the paper's, errors (both) combined in quadrature."""
    if not finite(value):
        return not_measured("no value")
    sig = math.hypot(*([*present_errors(err, expected_err)] or [0.0]))
    return _from_distance(abs(value - expected), sig, n_sigma)


def bound(value, err, limit, side: str, n_sigma=AGREE_SIGMA) -> Verdict:
    """The statement value < limit (side "upper") or > limit ("lower")."""
    if not finite(value):
        return not_measured("no value")
    beyond = value - limit if side == "upper" else limit - value
    e = err if finite(err) else math.nan
    if beyond <= 0:
        return Verdict(True, "agrees", beyond / e if finite(e) and e > 0 else math.nan)
    return _from_distance(beyond, e, n_sigma)


def interval(value, err, lo, hi, n_sigma=AGREE_SIGMA) -> Verdict:
    """The statement lo <= value <= hi."""
    if not finite(value):
        return not_measured("no value")
    return bound(value, err, hi, "upper", n_sigma) if value > hi else \
        bound(value, err, lo, "lower", n_sigma)


def approximately(value, err, expected, rel=APPROX_REL, n_sigma=AGREE_SIGMA) -> Verdict:
    """The statement value ~ expected, read as the band expected (1 -+ rel).

    Judged as :func:`interval` on that band: inside it agrees, outside it
    differs when beyond the nearer edge by more than ``n_sigma`` of the
    measurement's own error (with no error, any point outside differs). The
    band is the one stated, +-rel: not rel added in quadrature to the error
    and then widened to n_sigma (which read "~50" as 30-70 at zero error).
    """
    return interval(value, err, expected * (1.0 - rel), expected * (1.0 + rel), n_sigma)


# ---- one row ----

@dataclass(frozen=True)
class Claim:
    """One statement of the paper beside the data.

    key: a short name; statement: the paper's words; where: its place in the
    paper; expected: the paper's value as text; measured: the data's, with
    errors; verdict; note: how it was measured, what it rests on.
    """

    key: str
    statement: str
    where: str
    expected: str
    measured: str
    verdict: Verdict
    note: str = ""

    def row(self) -> list[str]:
        return [self.statement, self.where, self.expected, self.measured, self.verdict.text,
                self.note]


HEAD = ("statement", "where", "paper", "measured", "verdict", "how / why")


def number(d: dict | None, key: str) -> float:
    v = (d or {}).get(key)
    return float(v) if finite(v) else math.nan


def pool(values, errs=None) -> tuple[float, float]:
    """Mean of several runs' values and its error.

    With an error for every value: the weighted mean, its error scaled up by
    sqrt(chi2/dof) when the values scatter more than their errors say (the
    PDG rule). Otherwise the plain mean and the standard error of the scatter
    (nan for one value).
    """
    v = np.asarray(values, float)
    e = np.asarray(errs if errs is not None else np.full(len(v), np.nan), float)
    ok = np.isfinite(v)
    v, e = v[ok], e[ok]
    if not len(v):
        return math.nan, math.nan
    if np.all(np.isfinite(e) & (e > 0)):
        w = 1.0 / e**2
        mean = float(np.sum(w * v) / w.sum())
        err = 1.0 / math.sqrt(float(w.sum()))
        if len(v) > 1:
            chi2 = float(np.sum(w * (v - mean) ** 2)) / (len(v) - 1)
            err *= math.sqrt(max(chi2, 1.0))
        return mean, err
    if len(v) < 2:
        return float(v[0]), math.nan
    return float(v.mean()), float(v.std(ddof=1) / math.sqrt(len(v)))


def consistency(values, errs, expected: float) -> tuple[float, int, float]:
    """chi2 of every run against ``expected`` in its own errors, and its p-value as sigma.

    Returns (chi2, n, k): k is the two-sided normal deviation with the same
    p-value as chi2 with n degrees of freedom (no parameter is fitted), so that
    a statement about every run is judged on the same k-sigma scale as a single
    number. Runs without an error are left out; (nan, 0, nan) when none has one.
    """
    v, e = np.asarray(values, float), np.asarray(errs, float)
    ok = np.isfinite(v) & np.isfinite(e) & (e > 0)
    n = int(ok.sum())
    if not n:
        return math.nan, 0, math.nan
    chi2 = float(np.sum(((v[ok] - expected) / e[ok]) ** 2))
    return chi2, n, sigma_from_log_p(chi2_log_sf(chi2, n))


def chi2_log_sf(chi2: float, n: int) -> float:
    """log P(chi2_n > chi2), also where scipy's own underflows to -inf.

    There (chi2 of thousands) the upper incomplete gamma's asymptotic series,
    Gamma(a, x) = x^(a-1) e^-x (1 + (a-1)/x + (a-1)(a-2)/x^2 + ...), a = n/2,
    x = chi2/2, to its third term.
    """
    log_p = float(stats.chi2.logsf(chi2, n))
    if math.isfinite(log_p):
        return log_p
    a, x = 0.5 * n, 0.5 * chi2
    series = 1.0 + (a - 1.0) / x + (a - 1.0) * (a - 2.0) / x**2
    return (a - 1.0) * math.log(x) - x - math.lgamma(a) + math.log(series)


def sigma_from_log_p(log_p: float) -> float:
    """The two-sided normal deviation k with P(|z| > k) = exp(log_p).

    From the logarithm, so that a far-off statement (p below the smallest float)
    still has a k: there the Gaussian tail p/2 = phi(k)/k (Mills' ratio, exact to
    1/k^2) is solved for k by fixed-point iteration.
    """
    tail = log_p - math.log(2.0)
    if tail > -700.0:
        return float(stats.norm.isf(math.exp(tail)))
    k = math.sqrt(-2.0 * tail)
    for _ in range(8):
        k = math.sqrt(-2.0 * (tail + math.log(k * math.sqrt(2.0 * math.pi))))
    return k
