# An fcc crystal of spheres, cube axes along x, y, z, compressed uniformly to a
# mean overlap of 1e-3 (every contact), between flat walls in x (the piston's
# [100] axis), periodic in y and z.
scene:
  kind: fcc                # 3D: scene.dimension is 3
  n_particles: 2000        # approximate: 40 layers of 2 x 5^2 spheres
  aspect_ratio: 4.0        # Lx / Ly, square y-z section
target:
  delta0: 1.0e-3           # overlap of every contact [d]
contact:
  alpha: 2.5               # Hertz
  prefactor: hertz
