"""The piston experiment: planning, the run loop, recording, checkpoints."""
