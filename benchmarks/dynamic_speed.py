"""Benchmark: each dynamic procedure's simulated campaign at its default parameters, unit time against wall time.

The sim-paper unit on the embedded default station, through the real CAN and serial paths (target, issue
17: >= 300x real time). The unit time is split into the part the table moves in (the trajectories, run in
interpolated position mode with the master attending every SYNC) and the rest. Prints figures; asserts
nothing. The simulated unit's memory goes to a temporary folder.
Run: .venv/bin/python benchmarks/dynamic_speed.py [rate_of_turn] [ship_motion] [tumbling] [settling]
"""

from __future__ import annotations

import sys

from timed_campaigns import timed_campaigns

PROCEDURES = ("rate_of_turn", "ship_motion", "tumbling", "settling")


def main(procedures: list[str]) -> None:
    for procedure, results in timed_campaigns(procedures, (60.0, "min")):
        section = results.get(procedure, {})
        records = section.get("turns", []) or section.get("motions", [])  # tumbling and settling keep no series
        moving = sum(r["series"]["time_s"][-1] - r["series"]["time_s"][0] for r in records)
        if records:
            print(f"  of which about {moving / 60:.1f} min in the trajectories' records (the table moving, or "
                  "at rest within them)")


if __name__ == "__main__":
    main(sys.argv[1:] or list(PROCEDURES))
