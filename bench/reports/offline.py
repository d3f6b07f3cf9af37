"""Offline rendering: a URL fetcher that reads only local files and data: URLs, and local fonts.

A report must render the same on a bench PC with no network and no fonts installed, and must
never leak a request; so anything but ``file:`` and ``data:`` stops the rendering.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib
from weasyprint.urls import URLFetcher

ALLOWED_SCHEMES = ("file", "data")
_FONTS = {("normal", "normal"): "DejaVuSans.ttf", ("bold", "normal"): "DejaVuSans-Bold.ttf",
          ("normal", "italic"): "DejaVuSans-Oblique.ttf", ("bold", "italic"): "DejaVuSans-BoldOblique.ttf"}
_MONO = "DejaVuSansMono.ttf"


def offline_fetcher() -> URLFetcher:
    """WeasyPrint's fetcher restricted to file: and data: URLs; any failure aborts the render."""
    return URLFetcher(allowed_protocols=ALLOWED_SCHEMES, fail_on_errors=True)


def font_dir() -> Path:
    """The DejaVu TrueType fonts shipped inside matplotlib (σ, ′ and ± included)."""
    return Path(matplotlib.get_data_path()) / "fonts" / "ttf"


def font_faces_css() -> str:
    """@font-face rules for "DejaVu Sans" and "DejaVu Sans Mono" from file: URLs."""
    rules = [
        f'@font-face {{ font-family: "DejaVu Sans"; font-weight: {weight}; font-style: {style}; '
        f'src: url("{(font_dir() / name).as_uri()}"); }}'
        for (weight, style), name in _FONTS.items()
    ]
    rules.append(f'@font-face {{ font-family: "DejaVu Sans Mono"; src: url("{(font_dir() / _MONO).as_uri()}"); }}')
    return "\n".join(rules)
