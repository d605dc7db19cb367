"""Path following: the steer comes from a closed-loop driver that follows a reference path.

``[steer] shape = "path"`` with one of

- ``radius = R`` [m]: a circle, a left turn for R > 0 (right for R < 0), starting at the origin
  tangent to +x, centre (0, R) — where the car starts;
- ``file = "path.csv"``: a polyline of columns ``x_m, y_m`` (ground frame, m; ``#`` lines are
  comments; relative to the scenario file), followed from its first point and extended
  straight beyond both ends.

The driver's law, its ``[driver]`` keys and limits are in :mod:`exu_bicycle.physics.driver`;
the car runs it once per solver step inside the Exudyn model, and the applied steer (the
front block's yaw relative to the body, recorded by a sensor) is the ``steer_deg`` column.

The geometry (:class:`CirclePath`, :class:`PolylinePath`) answers one question for a point
(x, y): the signed lateral offset e from the path (+ left of it), the path's heading and
arc length at the nearest point, and the curvature κ(s) ahead — in plain Python floats for the
once-per-step driver and vectorised in numpy for the metrics.

What it measures and its theory are registered downstream: the lateral error, settled
steer and peaks in :mod:`exu_bicycle.analysis.path_metrics`; the linear 2-DOF bicycle driven
by the same driver law in closed loop in :mod:`exu_bicycle.theory.manoeuvres`
(:func:`exu_bicycle.theory.closed_loop.closed_loop_response`).
"""
from __future__ import annotations

import bisect
import functools
import math
import pathlib
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..errors import ScenarioError
from ..schema import PathKey, key_field, keys_from_fields, not_a_key, tidy
from .base import ClosedLoop
from .pairs_file import PairsFile, read_pairs

RESAMPLE_SPACING_M = 0.5
"""[m] a polyline is resampled at this arc-length spacing (linear between the file's points);
its curvature is the heading change between neighbouring samples over their spacing."""

MAX_PATH_POINTS = 100_000
MAX_PATH_BYTES = 8 * 1024 * 1024
MAX_PATH_LENGTH_M = 100_000.0
"""[m] longest path a file may give (100 km: 200 001 samples at :data:`RESAMPLE_SPACING_M`,
~13 MB of arrays; a car at 50 m/s covers it in 2000 s)."""

SMOOTHING_M = 2.0
"""[m] a polyline's heading at a sample is that of the chord from SMOOTHING_M behind to
SMOOTHING_M ahead, its curvature the heading change over that arc (a moving mean over 4 m:
a path given as chords turns only at its corners)."""

SEARCH_WINDOW = 40
"""Resampled segments searched on either side of the previous nearest one (20 m at 0.5 m): the
car moves < 1 m a step, so the nearest point is inside; a search that ends at the window's
edge is repeated over the whole path."""


class CirclePath:
    """A circle of signed radius R through the origin, tangent to +x there, centre (0, R).

    Left turn (counter-clockwise) for R > 0, right turn for R < 0. The lateral offset of a
    point at distance d from the centre is e = sign(R)·(|R| - d), + left of the path.
    """

    def __init__(self, radius: float):
        self.radius = float(radius)
        self.curvature_value = 1.0 / self.radius

    def locate(self, x: float, y: float, hint: int = 0) -> tuple[float, float, float, int]:
        """(e [m], path heading [rad], arc length s [m], hint) at the point nearest (x, y)."""
        r = self.radius
        dx, dy = x, y - r
        d = math.hypot(dx, dy)
        theta = math.atan2(dy, dx)
        if r > 0:
            return r - d, theta + 0.5 * math.pi, r * (theta + 0.5 * math.pi), 0
        return d + r, theta - 0.5 * math.pi, -r * (0.5 * math.pi - theta), 0

    def curvature(self, s: float) -> float:
        """κ [1/m] at arc length s: 1/R everywhere."""
        return self.curvature_value

    def lateral_error(self, x, y) -> np.ndarray:
        """e [m] of points (numpy arrays), + left of the path."""
        d = np.hypot(np.asarray(x, dtype=float), np.asarray(y, dtype=float) - self.radius)
        return np.sign(self.radius) * (abs(self.radius) - d)

    def points(self, length: float, spacing: float = 1.0) -> np.ndarray:
        """(n, 2) points [m] of the first ``length`` metres (for files and figures)."""
        s = np.arange(0.0, length + 0.5 * spacing, spacing)
        angle = s / self.radius
        return np.column_stack([self.radius * np.sin(angle), self.radius * (1.0 - np.cos(angle))])


class PolylinePath:
    """A polyline of (x, y) points [m], resampled every :data:`RESAMPLE_SPACING_M` of arc
    length and extended straight beyond both ends.

    The nearest point is searched on the resampled segments around the previous one
    (:data:`SEARCH_WINDOW`); the offset is signed by the segment's left normal. Heading and
    curvature at the samples are smoothed over ±:data:`SMOOTHING_M` and linear in s between
    samples.
    """

    def __init__(self, x, y):
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        steps = np.hypot(np.diff(x), np.diff(y))
        keep = np.concatenate([[True], steps > 1e-9])
        x, y = x[keep], y[keep]
        s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
        count = max(2, int(math.ceil(s[-1] / RESAMPLE_SPACING_M)) + 1)
        grid = np.linspace(0.0, s[-1], count)
        self.x = np.interp(grid, s, x)
        self.y = np.interp(grid, s, y)
        self.s = grid
        dx, dy = np.diff(self.x), np.diff(self.y)
        self.length_of = np.hypot(dx, dy)
        # heading and curvature at the samples over ±SMOOTHING_M of arc (a polyline of chords
        # turns only at its corners; the driver needs them spread along the arc)
        m = max(1, int(round(SMOOTHING_M / RESAMPLE_SPACING_M)))
        ahead, behind = np.minimum(np.arange(count) + m, count - 1), np.maximum(np.arange(count) - m, 0)
        self.heading = np.unwrap(np.arctan2(self.y[ahead] - self.y[behind], self.x[ahead] - self.x[behind]))
        self.kappa = (self.heading[ahead] - self.heading[behind]) / (self.s[ahead] - self.s[behind])
        self.tx, self.ty = dx / self.length_of, dy / self.length_of
        self._lists = (self.x.tolist(), self.y.tolist(), self.tx.tolist(), self.ty.tolist(),
                       self.length_of.tolist(), self.heading.tolist(), self.s.tolist(),
                       self.kappa.tolist())

    @property
    def length(self) -> float:
        """[m] arc length of the path."""
        return float(self.s[-1])

    def _nearest(self, x: float, y: float, lo: int, hi: int) -> tuple[float, int, float]:
        """(squared distance, segment, projection parameter in [0, 1]) over segments lo..hi-1."""
        px, py, tx, ty, ls = self._lists[:5]
        best = (math.inf, lo, 0.0)
        last = len(ls) - 1
        for i in range(lo, hi):
            rx, ry = x - px[i], y - py[i]
            along = rx * tx[i] + ry * ty[i]
            t = along / ls[i]
            if t < 0.0 and i > 0:
                t = 0.0
            elif t > 1.0 and i < last:
                t = 1.0
            qx, qy = rx - t * ls[i] * tx[i], ry - t * ls[i] * ty[i]
            dist = qx * qx + qy * qy
            if dist < best[0]:
                best = (dist, i, t)
        return best

    def locate(self, x: float, y: float, hint: int = 0) -> tuple[float, float, float, int]:
        """(e [m], path heading [rad], arc length s [m], segment) at the point nearest (x, y);
        ``hint`` is the previous call's segment."""
        segments = len(self._lists[4])
        lo, hi = max(0, hint - SEARCH_WINDOW), min(segments, hint + SEARCH_WINDOW + 1)
        distance, i, t = self._nearest(x, y, lo, hi)
        if ((i == lo and lo > 0) or (i == hi - 1 and hi < segments)
                or distance > (0.5 * SEARCH_WINDOW * RESAMPLE_SPACING_M) ** 2):
            _, i, t = self._nearest(x, y, 0, segments)
        px, py, tx, ty, ls, heading, s = self._lists[:7]
        e = tx[i] * (y - py[i]) - ty[i] * (x - px[i])
        return e, heading[i] + t * (heading[i + 1] - heading[i]), s[i] + t * ls[i], i

    def curvature(self, s: float) -> float:
        """κ [1/m] at arc length s (0 beyond the ends)."""
        grid, kappa = self._lists[6], self._lists[7]
        if s <= 0.0 or s >= grid[-1]:
            return 0.0
        i = bisect.bisect_right(grid, s) - 1
        return kappa[i] + (kappa[i + 1] - kappa[i]) * (s - grid[i]) / (grid[i + 1] - grid[i])

    def lateral_error(self, x, y) -> np.ndarray:
        """e [m] of points (numpy arrays), + left of the path (nearest segment of all)."""
        x, y = np.atleast_1d(np.asarray(x, dtype=float)), np.atleast_1d(np.asarray(y, dtype=float))
        out = np.empty(x.shape)
        hint = 0
        for k, (xk, yk) in enumerate(zip(x.tolist(), y.tolist())):
            e, _, _, hint = self.locate(xk, yk, hint)
            out[k] = e
        return out

    def points(self, length: float | None = None, spacing: float | None = None) -> np.ndarray:
        """(n, 2) resampled points [m]."""
        return np.column_stack([self.x, self.y])


class PathFileKey(PathKey):
    """The ``file`` key of a path: a CSV path (text), or empty when ``radius`` is given."""

    ALLOWED = "a path to a CSV file with columns x_m, y_m (or \"\" with radius)"


def _path_row(x: float, y: float, xs: list, ys: list) -> str | None:
    """A path file's own check of a row (``x_m``, ``y_m`` [m])."""
    if xs and math.hypot(x - xs[-1], y - ys[-1]) <= 1e-9:
        return "the same point as the line before"
    return None


PATH_FILE = PairsFile("the path file", ("x_m", "y_m"), MAX_PATH_BYTES, MAX_PATH_POINTS, _path_row)


def read_path_file(path: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """(x, y) [m] of a path CSV; ScenarioError naming the file and line
    (:func:`exu_bicycle.manoeuvres.pairs_file.read_pairs`: read once per file version), or
    the file if the path is longer than :data:`MAX_PATH_LENGTH_M`."""
    x, y = read_pairs(path, PATH_FILE)
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow is a length of inf
        length = float(np.sum(np.hypot(np.diff(x), np.diff(y))))
    if not length <= MAX_PATH_LENGTH_M:  # also an overflow to inf
        raise ScenarioError(f"the path is {length:.4g} m long; at most {MAX_PATH_LENGTH_M:g} m "
                            f"(it is resampled every {RESAMPLE_SPACING_M:g} m)",
                            key="steer.file", value=str(path))
    return x, y


@keys_from_fields
@dataclass(frozen=True)
class Path(ClosedLoop):
    """Closed-loop path following (module docstring).

    Attributes
    ----------
    radius : float
        Circle radius [m], + left turn; 0 when the path is a file.
    file : str
        Path CSV (x_m, y_m); "" when the path is a circle.
    """

    start: float = not_a_key(0.0)  # the driver follows the path from t = 0: no start key
    radius: float = key_field(0.0, "m", "circle radius, + left turn, centre (0, R), the car "
                              "starts on it tangent to +x (0: the path is file)",
                              minimum=-1e5, maximum=1e5)
    file: str = key_field("", "", "CSV of x_m, y_m (relative to the scenario file) the driver "
                          "follows (\"\": the path is a circle of radius)", choices=(),
                          kind=PathFileKey)
    points: tuple = not_a_key((), compare=False, repr=False)

    SHAPE: ClassVar[str] = "path"

    def _check_together(self) -> None:
        has_radius, has_file = self.radius != 0.0, bool(self.file.strip())
        if has_radius == has_file:
            raise ScenarioError('give either radius (a circle, non-zero) or file (a polyline), '
                                'not both' if has_radius else 'give radius = R [m] (a circle) or '
                                'file = "path.csv" (a polyline of x_m, y_m)',
                                key="steer.radius", value=tidy(self.radius))
        if has_radius and abs(self.radius) < 1.0:
            raise ScenarioError("expected |radius| >= 1 m", key="steer.radius",
                                value=tidy(self.radius))
        if has_file and not self.points:
            object.__setattr__(self, "points", read_path_file(self.file))

    @functools.cached_property
    def geometry(self):
        """The reference path: :class:`CirclePath` or :class:`PolylinePath`."""
        if self.radius != 0.0:
            return CirclePath(self.radius)
        return PolylinePath(*self.points)

    def reference_path(self, scenario=None):
        """The path the driver follows (a scenario's; the lane change's depends on the car)."""
        return self.geometry

    def describe(self) -> str:
        if self.radius != 0.0:
            return (f"path: circle R = {abs(self.radius):g} m "
                    f"({'left' if self.radius > 0 else 'right'} turn), driver closed loop")
        return (f"path: {pathlib.Path(self.file).name} ({len(self.points[0])} points, "
                f"{self.geometry.length:.4g} m), driver closed loop")
