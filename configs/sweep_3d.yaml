# The 3D master curve (issue 25's item d): jammed Hertzian sphere packings at
# 3 overlaps over two decades x 10 piston speeds from the linear to the strongly
# nonlinear regime x 3 seeds, N = 2 x 10^4 spheres, 120 d x 12 d x 12 d
# (90 runs, 9 packings, 9 weak-piston c0 runs). make fig5-3d runs it.
# Speeds are relative to each delta0's u_P*, as in sweep_fig5.yaml; points whose
# predicted overlap exceeds integration.max_overlap are refused.
name: sweep_3d
base:
  scene:
    kind: disordered
    dimension: 3
    n_particles: 20000
    aspect_ratio: 10.0
  record:
    n_records: 150
axes:
  target.delta0: {log: [1.0e-4, 1.0e-2, 3]}
  piston.speed_ratio: {log: [0.1, 300.0, 10]}
seeds: [1, 2, 3]
