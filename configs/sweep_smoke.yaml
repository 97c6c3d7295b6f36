# Smoke sweep: 3 overlaps x 5 piston speeds, N = 1000 (about a minute on 2 cores).
# The piston speed is given relative to the theory's u_P* of each delta0, so
# every delta0 spans the same regime, from nearly linear to strongly nonlinear.
name: sweep_smoke
base:
  scene:
    kind: disordered
    n_particles: 1000
    aspect_ratio: 10.0
    seed: 1
  record:
    n_records: 150
axes:
  target.delta0: {log: [1.0e-4, 2.0e-3, 3]}
  piston.speed_ratio: {log: [0.3, 80.0, 5]}
