# The paper's Fig. 3 crystal: monodisperse triangular lattice, just touching
# (delta0 = 0 is the sonic vacuum).
scene:
  kind: hexagonal
  n_particles: 2000
  aspect_ratio: 8.0
target:
  delta0: 0.0
