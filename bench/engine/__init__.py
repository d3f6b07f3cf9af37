"""The procedure engine: declared parameters, one event stream, explicit states, pause and abort.

A procedure is a script that declares its parameters once and takes steps through a
:class:`~bench.engine.context.StepContext`; the engine runs it on a worker thread and publishes
every state change, step, measurement and log line as events that the CLI, the recorder and the
GUI subscribe to.
"""
