# The paper's Fig. 3: a hexagonal crystal at delta0 = 0 (a sonic vacuum) hit at
# u_P = 1e-3, without a dashpot (it rings behind the front) and with one below
# and above the critical viscosity of App. B (eta_c ~ 0.075 here, in dashpot
# units: m x the paper's eta).
# A planar shock in the crystal is uniform in y, so the crystal is built at its
# minimal periodic height (scene.height: minimal, 3 rows of the 150 columns;
# the same velocity and stress profiles per unit height, front and v_S as the
# full 10 rows, to 1e-10): set scene.height: full for transverse instabilities.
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
