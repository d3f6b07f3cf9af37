"""Inertial sensor error models (IEEE Std 952 gyros, IEEE Std 1293 accelerometers)."""
