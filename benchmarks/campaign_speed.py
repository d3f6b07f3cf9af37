"""Benchmark: simulated campaigns with default parameters, wall time and speed-up.

The sim-paper unit on the embedded default station, through the real CAN and serial paths:
the acceptance campaign (targets, issue 5: <= 10 minutes on the CI machine, >= 300x; issue 18:
<= 30 s on the 2-core machine) and the calibration campaign. Prints wall time and the process's CPU
time (benchmarks/timed_campaigns.py). Prints figures; asserts nothing.
Run: .venv/bin/python benchmarks/campaign_speed.py [acceptance] [calibration]
"""

from __future__ import annotations

import sys

from timed_campaigns import timed_campaigns


def headline(results: dict) -> str:
    if "static_characteristic" in results:
        return (f"static max |heading error| {results['static_characteristic']['max_abs_heading_error_deg']:.3f} deg, "
                f"run-to-run sigma {results['run_to_run']['sigma_heading_deg']:.4f} deg")
    calibration = results["calibration"]
    return (f"gyro bias u {max(calibration['gyro_bias_u_dph']):.4f} deg/h, accel bias u "
            f"{max(calibration['accel_bias_u_ug']):.2f} ug, azimuth offset u {results['table']['azimuth_offset_u_deg']:.4f} deg")


def main(procedures: list[str]) -> None:
    for _, results in timed_campaigns(procedures):
        if results:
            print(f"  {headline(results)}")


if __name__ == "__main__":
    main(sys.argv[1:] or ["acceptance", "calibration"])
