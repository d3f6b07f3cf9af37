"""bench: test-and-calibration bench for strapdown gyrocompasses.

Data flows one way: drivers (turntable over CAN, unit over serial) -> campaign
records -> analysis -> reports; the CLI and the GUI only subscribe.
"""

__version__ = "0.1.0"
