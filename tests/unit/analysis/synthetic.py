"""Synthetic inputs with answers known in closed form, shared by the analysis tests."""

from __future__ import annotations

import math

import numpy as np

from granshock_cli.md.system import Box
from granshock_cli.storage import RunData


def ar1(n: int, sigma: float, rho: float, rng) -> np.ndarray:
    """Stationary AR(1) noise: standard deviation sigma, lag-1 correlation rho."""
    e = np.zeros(n)
    e[0] = rng.normal(scale=sigma)
    for i in range(1, n):
        e[i] = rho * e[i - 1] + rng.normal(scale=sigma * math.sqrt(1 - rho**2))
    return e


def ramp(x: np.ndarray, half_width: float) -> np.ndarray:
    """1 behind (x < -half_width), 0 ahead, linear in between: a front of compact support.

    Its width u_P / max|du/dx| is 2 half_width and it is point-symmetric (Q = 1).
    """
    return np.clip((half_width - x) / (2.0 * half_width), 0.0, 1.0)


# A shocked state that satisfies the mass and momentum jump conditions exactly
# for u_P = 1e-3 and v_S = 0.2 (rho_S = rho0 v/(v - u), sigma_S = sigma_0 + rho0 v u).
STATE = {
    "u_p": 1e-3, "v_s": 0.2, "rho0": 0.84, "sigma_xx0": 2.5e-5, "sigma_yy0": 2.4e-5,
    "kinetic_xx": 1e-9, "delta0": 1e-3, "delta_s": 4e-3, "temperature": 2e-10,
}
STATE["rho_s"] = STATE["rho0"] * STATE["v_s"] / (STATE["v_s"] - STATE["u_p"])
STATE["sigma_xx_s"] = (STATE["sigma_xx0"] + STATE["rho0"] * STATE["v_s"] * STATE["u_p"]
                       - STATE["kinetic_xx"])
STATE["sigma_yy_s"] = 3.0e-5


def logistic(x: np.ndarray, width: float) -> np.ndarray:
    """1 / (1 + exp(4 x / width)): the one-term front model of width ``width``, Q = 1."""
    return 1.0 / (1.0 + np.exp(np.clip(4.0 * x / width, -700.0, 700.0)))


def synthetic_run(n_records: int = 120, record_dt: float = 5.0, front_of_t=None,
                  strip_spread: float = 0.6, x_hi: float = 200.0, ly: float = 10.0,
                  shape=None, bin_width: float = 1.0) -> RunData:
    """A run whose every observable is known: a ramp front of half-width 2 d.

    The piston moves at u_P from x = 0; the front sits at ``front_of_t(t)``
    (default v_S t). Behind the front every profile field takes the jump-consistent
    :data:`STATE` values, ahead of it the undisturbed ones. The three strip fronts
    are the front + (-1, 0, 1) ``strip_spread``, so Delta_x = strip_spread sqrt(2/3).
    The wall force never rises: the far-wall approach never starts.
    ``shape(X, t)``: the shocked fraction at X = x - front and time t instead of
    the ramp (1 behind, 0 ahead).
    """
    s = STATE
    front_of_t = front_of_t or (lambda tt: s["v_s"] * tt)
    t = record_dt * np.arange(n_records)
    front = np.asarray(front_of_t(t), float)
    piston = s["u_p"] * t
    edges = np.arange(0.0, x_hi + 0.5 * bin_width, bin_width)
    centres = 0.5 * (edges[1:] + edges[:-1])
    shape = shape or (lambda xx, tt: ramp(xx, 2.0))
    shocked = np.stack([shape(centres - f, tk) for f, tk in zip(front, t, strict=True)])

    def field(ahead, behind):
        return ahead + (behind - ahead) * shocked

    sxx = field(s["sigma_xx0"], s["sigma_xx_s"])
    syy = field(s["sigma_yy0"], s["sigma_yy_s"])
    density = field(s["rho0"], s["rho_s"])
    profiles = {
        "count": np.full_like(shocked, 10.0), "packing_fraction": density,
        "density": density, "u_x": field(0.0, s["u_p"]), "u_y": np.zeros_like(shocked),
        "temperature": field(0.0, s["temperature"]), "sigma_xx": sxx, "sigma_yy": syy,
        "sigma_xy": np.zeros_like(shocked), "pressure": 0.5 * (sxx + syy),
        "kinetic_xx": field(0.0, s["kinetic_xx"]), "kinetic_yy": np.zeros_like(shocked),
        "overlap": field(s["delta0"], s["delta_s"]), "elastic_energy": np.zeros_like(shocked),
    }
    series = {
        "time": t, "step": np.arange(n_records) * 100, "front": front,
        "piston_position": piston, "piston_force": np.linspace(0.0, 1e-3, n_records),
        "wall_force": np.full(n_records, 2e-4),
    }
    p0 = 0.5 * (s["sigma_xx0"] + s["sigma_yy0"])
    return RunData(
        path="synthetic", config={}, summary={
            "piston_speed": s["u_p"], "c0_theory": 0.25, "v_s_theory": 0.21,
            "energy_balance_error": 1e-7, "dt": 0.03, "n_steps": 1000, "wall_seconds": 1.0},
        plan={"chain": np.array([0.5, math.pi / 4, 2.0 / 3.0])},
        series=series, profiles=profiles, edges=edges,
        strips=front[:, None] + strip_spread * np.array([-1.0, 0.0, 1.0]),
        packing_diagnostics={"delta0": s["delta0"], "pressure": p0, "sigma_xx": s["sigma_xx0"]},
        frames_step=np.array([0]), frames_time=np.array([0.0]), alpha=2.5,
        box=Box(0.0, x_hi, ly),
    )
