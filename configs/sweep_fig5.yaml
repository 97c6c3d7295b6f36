# The paper's Fig. 5 at its scale: 5 overlaps over three decades x 12 piston
# speeds from the linear to the strongly nonlinear regime, N = 10^4, 3 seeds
# (180 runs, 15 packings, 15 weak-piston c0 runs). make fig5 runs it.
# Speeds are relative to each delta0's u_P*, so every delta0 spans the same
# regime; points whose predicted overlap exceeds integration.max_overlap are
# refused (listed in the table), which trims the strongest shocks at the
# largest delta0.
name: sweep_fig5
base:
  scene:
    kind: disordered
    n_particles: 10000
    aspect_ratio: 4.0
  record:
    n_records: 150
axes:
  target.delta0: {log: [1.0e-5, 1.0e-2, 5]}
  piston.speed_ratio: {log: [0.1, 300.0, 12]}
seeds: [1, 2, 3]
