"""The mean Hertz disk chain worked out by hand: the reference parameters of these tests.

Project units: lengths in mean diameters, so R = 1/2; density 1 and E* = 1.  Two equal
grains have R_ij = R R/(R + R) = 1/4, so the Hertz prefactor 4/3 sqrt(R_ij) is
4/3 * 1/2 = 2/3, and a disk of radius 1/2 has mass pi R^2 = pi/4.  The tests write their
expected values with these numbers rather than with the module's DEFAULT_* constants,
so a wrong default cannot agree with itself.
"""

from __future__ import annotations

import math

R = 0.5
M = math.pi / 4.0
EPS = 2.0 / 3.0
