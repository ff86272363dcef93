"""Studies: parametric grids, calibration, and the executors that run them."""
