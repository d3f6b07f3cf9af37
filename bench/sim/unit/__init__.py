"""The simulated SG unit: its model, its sensors, its motion and its serial side."""
