"""Studies behind a kept decision: rerun one when the decision is questioned.

Each writes its numbers to ``benchmarks/results/`` and the decision is in
``benchmarks/NOTES.md``; none is part of ``make bench``.

- :mod:`~benchmarks.studies.pack_fig5`: the fig5 packings' FIRE iterations
  and restarts (the push-off skin default and ``FireParams.stall_window``).
- :mod:`~benchmarks.studies.float_floor`: the force residual float64
  positions allow (positions stay plain float64).
- :mod:`~benchmarks.studies.profile_fire_passes`: where a FIRE iteration's
  time goes, pass by pass (the scatter pass left out: it changes the bits).
"""
