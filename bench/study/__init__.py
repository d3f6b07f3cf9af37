"""Monte Carlo studies of a procedure: many simulated campaigns on Dask, and their statistics."""
