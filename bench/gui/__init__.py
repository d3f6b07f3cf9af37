"""The operator's GUI (PyQt6): a front end that subscribes to the engine's events.

Nothing here talks to hardware on the GUI thread: campaigns run in a child process
(:mod:`bench.gui.campaign_process`) that sends events, live samples and station views over a pipe,
so their threads never compete with the window for the interpreter lock; the idle station between
campaigns runs on a worker thread (:mod:`bench.gui.station`), and the GUI reads only what its
drivers have already received (cached axis samples, parser counts, the unit's messages buffered by
:mod:`bench.gui.live_feed`).
"""
