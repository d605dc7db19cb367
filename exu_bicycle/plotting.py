"""Figures (matplotlib, Agg backend, never a window). Imported only when a figure is drawn.

Every function takes computed data (Results, tables) and returns or saves a figure; no
physics is computed here.
"""
from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

A4_WIDTH_IN = 6.3
"""Text width of an A4 page with 25 mm margins [in]: figures are drawn at this width so the
fonts read at print size."""

STYLE = {"font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "legend.fontsize": 8,
         "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.4, "savefig.dpi": 200}


def new_figure(height_in: float = 3.4, **subplots):
    """A report-width figure and its axes, in the project style."""
    with plt.rc_context(STYLE):
        figure, axes = plt.subplots(figsize=(A4_WIDTH_IN, height_in), constrained_layout=True,
                                    **subplots)
    return figure, axes


def save(figure, path: str | pathlib.Path) -> pathlib.Path:
    """Save as PNG (written beside and renamed, so no half file) and close the figure."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.stem}.tmp{path.suffix}")
    with plt.rc_context(STYLE):
        figure.savefig(temporary)
    plt.close(figure)
    temporary.replace(path)
    return path
