# A shock to watch: make demo runs it for the report's movie. Particle frames are
# stored only when asked (record.trajectory): here one every 4th record, 62 in
# all with the initial and final states (the run records 243 times, not 150:
# the front is slower than the plan's theory guess, so the run lasts longer), at
# about 21 bytes per grain per frame (1.3 MB of the file's 3.3 MB). The packing
# is the smoke sweep's middle overlap with another seed, at a piston speed
# between two of the sweep's; the run takes ~5 s on one core.
scene:
  kind: disordered
  n_particles: 1000
  aspect_ratio: 10.0
  seed: 2
target:
  delta0: 4.4721e-4        # the smoke sweep's middle delta0 [d]
piston:
  speed_ratio: 2.5         # u_P / u_P*
record:
  n_records: 150
  trajectory: true         # positions and velocities of every grain ...
  trajectory_every: 4      # ... every 4th record
