"""Parameter sweeps: grids, executors (local pool or Dask), tables, the master curve."""
