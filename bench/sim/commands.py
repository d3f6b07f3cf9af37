"""What the simulation-only commands (``bench sim serve``, ``bench simulate``) use, reached through
:func:`bench.station.open.simulation_commands`: the seam stays the only importer of ``bench.sim``."""

from bench.sim.serve import ServedStation
from bench.sim.station import default_memory
from bench.sim.unit.definition import load_unit
from bench.sim.unit.static_run import Tumble, alignment_seconds, simulate

__all__ = ["ServedStation", "study_tools", "Tumble", "alignment_seconds", "default_memory", "load_unit", "simulate"]


def study_tools():  # noqa: ANN201 - (StudySpec, run_study, write_report)
    """The Monte Carlo study's spec, runner and report, imported on demand (Dask is heavy)."""
    from bench.sim.study.report import write_report
    from bench.sim.study.runner import StudySpec, run_study

    return StudySpec, run_study, write_report
