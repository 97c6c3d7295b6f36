# A weakly nonlinear shock (u_P ~ 5 u_P*) in a jammed packing at delta0 = 1e-3.
# The packing is built from the scene/target/contact sections and cached.
scene:
  kind: disordered
  n_particles: 2000
  aspect_ratio: 8.0
  seed: 1
target:
  delta0: 1.0e-3
piston:
  speed: 1.0e-3            # u_P [d/t]; or speed_ratio: u_P / u_P*
integration:
  dt: auto                 # from the stiffest contact the 1D theory predicts
  duration: auto           # until the front nears the far wall
record:
  bin_width: 1.0           # [d]
