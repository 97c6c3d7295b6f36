# The paper's Fig. 3: a hexagonal crystal at delta0 = 0 (a sonic vacuum) hit at
# u_P = 1e-3, without a dashpot (it rings behind the front) and with one below
# and above the critical viscosity of App. B (eta_c ~ 0.075 here, in dashpot
# units: m x the paper's eta).
name: sweep_crystal
base:
  scene:
    kind: hexagonal
    n_particles: 1500
    aspect_ratio: 12.0
  target:
    delta0: 0.0
  piston:
    speed: 1.0e-3
axes:
  dissipation.eta: [0.0, 0.02, 0.25]
