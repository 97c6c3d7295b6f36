# A jammed disordered sphere packing at mean overlap 1e-3: frictionless Hertzian
# spheres between flat walls in x, periodic in y and z (Lz = Ly).
scene:
  kind: disordered
  dimension: 3             # spheres (masses 4/3 pi R^3)
  n_particles: 2000
  aspect_ratio: 4.0        # Lx / Ly
  polydispersity: 0.2      # radii uniform in [0.8, 1.2] x 1/2
  seed: 1
target:
  delta0: 1.0e-3           # mean overlap over contacts [mean diameters]
contact:
  alpha: 2.5               # Hertz
  prefactor: hertz         # eps_ij = 4/3 sqrt(R_ij)
