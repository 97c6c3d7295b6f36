"""The columns of the per-grain contact table, named once.

:meth:`System.grain_observables <granshock_cli.md.system.System.grain_observables>`
(kernel :func:`granshock_cli.md.forces.grain_observables`) and
:meth:`ChainSystem.grain_observables <granshock_cli.md.chain.ChainSystem.grain_observables>`
(kernel :func:`granshock_cli.md.chain.chain_observables`) return an (N, :data:`WIDTH`)
float64 table, one row per grain: its elastic energy (half of each grain-grain
contact's plus all of its wall contacts') [E* d^3]; its virial W_xx, W_yy, W_xy
(half of each pair's r_ij (x) f_ij, plus the wall contacts with the branch from
the wall plane to the centre; W_yy and W_xy are 0 on a chain) [E* d^3]; its
number of grain-grain contacts and of wall contacts (counts stored as floats);
and the sum of its grain-grain overlaps [d]. Spheres in 3D have (N, :data:`WIDTH_3D`):
the same seven columns, then W_zz, W_xz, W_yz [E* d^3], so that a 2D table is
the 3D one's first columns and keeps its width. Everything that reads or writes
the table uses these names (tests/test_architecture.py checks it); plain ints,
so a Numba kernel sees them as compile-time constants.
"""

from __future__ import annotations

# Columns of the table.
G_ENERGY, G_WXX, G_WYY, G_WXY, G_CONTACTS, G_WALL_CONTACTS, G_OVERLAP = range(7)
WIDTH = 7
# The 3D table's further columns.
G_WZZ, G_WXZ, G_WYZ = range(WIDTH, WIDTH + 3)
WIDTH_3D = WIDTH + 3


def width(dim: int) -> int:
    """The table's width for grains in ``dim`` = 2 or 3 dimensions (a chain: 2)."""
    return WIDTH_3D if dim == 3 else WIDTH

# The virial tensor's columns W_xx, W_yy, W_xy, as one slice (numpy code only).
G_VIRIAL = slice(G_WXX, G_WXY + 1)
