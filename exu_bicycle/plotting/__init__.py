"""Figures, drawn with matplotlib's object-oriented API (no pyplot, no backend chosen, never a
window: the package never sets a matplotlib backend). Imported only when a figure is drawn.

Every ``*_figure`` function takes computed data (Results, tables) and returns a
``matplotlib.figure.Figure``; :func:`save` writes it. No physics is computed here.

- :mod:`.time`: speed and yaw rate against time, multibody against theory;
- :mod:`.tyres`: lateral force against slip angle;
- :mod:`.sweeps`: metrics against a swept key, the damping-ratio map over two keys;
- :mod:`.fmvss126`: the FMVSS 126 sine-with-dwell procedure;
- :mod:`.modes`: the root locus against speed, the modes about steady turns;
- :mod:`.steady_state`: ISO 4138 handling diagrams;
- :mod:`.lane_change`: the ISO 3888-1 double lane change seen from above.
"""
from __future__ import annotations

import io
import pathlib
import sys

from matplotlib import rc_context
from matplotlib.figure import Figure

from ..export.atomic import check_target, write_bytes

A4_WIDTH_IN = 6.3
"""Text width of an A4 page with 25 mm margins [in]: figures are drawn at this width so the
fonts read at print size."""

STYLE = {"font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "legend.fontsize": 8,
         "axes.grid": True, "grid.alpha": 0.3, "lines.linewidth": 1.4, "savefig.dpi": 200}


def new_figure(height_in: float = 3.4, **subplots):
    """A report-width figure and its axes (``Figure.subplots`` arguments), in the project style."""
    with rc_context(STYLE):
        figure = Figure(figsize=(A4_WIDTH_IN, height_in), layout="constrained")
        axes = figure.subplots(**subplots)
    return figure, axes


def save(figure, path: str | pathlib.Path, *also: str | pathlib.Path) -> pathlib.Path:
    """Save a figure (format from the suffix, PNG by default) atomically
    (:func:`exu_bicycle.export.atomic.write_bytes`: no half file) and return the path; a figure
    that pyplot manages is closed. ``also``: more paths (same suffix) that get the same bytes,
    for one figure written under two names (it is rendered once).

    Raises :class:`exu_bicycle.errors.OutputError` (one line naming the file) if it cannot be
    written (checked before the figure is rendered)."""
    path = check_target(pathlib.Path(path))
    copies = [check_target(pathlib.Path(other)) for other in also]
    buffer = io.BytesIO()
    try:
        with rc_context(STYLE):
            figure.savefig(buffer, format=path.suffix.lstrip(".") or None)
    finally:
        pyplot = sys.modules.get("matplotlib.pyplot")  # only if someone else imported it
        if pyplot is not None:
            pyplot.close(figure)
    data = buffer.getvalue()
    written = write_bytes(path, data)
    for other in copies:
        write_bytes(other, data)
    return written
