"""Simulated station parts: the same protocols as the hardware, on a simulated clock."""
