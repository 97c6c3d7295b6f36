"""The box geometry shared by the kernels: walls in x, periodic in y."""

from __future__ import annotations

from granshock_cli.md.jit import inline


@inline
def separation(xi, yi, pos, j, half, ly):
    """(x_i - x_j, y_i - y_j) with the minimum image in y (``half`` = ly / 2).

    Valid for |y_i - y_j| < 1.5 ly, which holds for y wrapped into [0, ly) at the
    last list build plus a drift below the skin.
    """
    dx = xi - pos[j, 0]
    dy = yi - pos[j, 1]
    if dy > half:
        dy -= ly
    elif dy < -half:
        dy += ly
    return dx, dy
