"""Earth model and attitude mathematics in the project's conventions (NED, FRD, ZYX)."""
