"""The procedure engine: declared parameters and measurements, keyed steps, one event stream, states.

A procedure (``procedures/<name>.py``, loaded by :mod:`bench.engine.procedure`) declares its
parameters, its measurements and its plan of steps once, and takes keyed steps through a
:class:`~bench.engine.engine.StepContext`; the engine runs it on a worker thread, skips the steps
a record already holds, decides every measurement's verdict and the campaign's, and publishes
every state change, step, measurement and log line as events that the CLI, the recorder and
the GUI subscribe to.
"""
