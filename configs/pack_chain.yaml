# The theory's own system: a precompressed chain of equal grains.
scene:
  kind: chain
  n_particles: 400
target:
  delta0: 1.0e-3
