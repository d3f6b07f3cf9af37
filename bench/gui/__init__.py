"""The operator's GUI (PyQt6): a front end that subscribes to the engine's events.

Nothing here talks to hardware on the GUI thread: campaigns run on a worker thread
(:mod:`bench.gui.campaign`), the idle station on another (:mod:`bench.gui.station`), and the GUI
reads only what their drivers have already received (cached axis samples, parser counts, the
unit's messages buffered by :mod:`bench.gui.live`).
"""
