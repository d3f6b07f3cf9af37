"""Command-line front end: each sub-command is a module with ``add_parser`` and ``run``."""
