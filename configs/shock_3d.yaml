# A weakly nonlinear shock (u_P ~ 5 u_P*) in a jammed packing of Hertzian spheres
# at delta0 = 1e-3: walls in x, periodic in y and z (Lz = Ly). The packing is
# built from the scene/target/contact sections and cached, as in 2D.
scene:
  kind: disordered
  dimension: 3             # spheres, masses 4/3 pi R^3
  n_particles: 4000
  aspect_ratio: 10.0       # Lx / Ly: about 70 d long, 7 d across
  seed: 1
target:
  delta0: 1.0e-3
piston:
  speed_ratio: 5.0         # u_P / u_P*
integration:
  dt: auto
  duration: auto
record:
  bin_width: 1.0           # [d]; slabs of bin_width x Ly x Lz
