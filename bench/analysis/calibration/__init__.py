"""Multi-position and rate-test calibration: observation windows, their model, the least-squares fit,
and the coefficients a unit stores."""
