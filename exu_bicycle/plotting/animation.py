"""The top-view animation of a run: the car from above, to scale (:mod:`.car`), with its CoG
path behind it and its lateral tyre-force vectors, a readout of time, steer angle, yaw rate,
sideslip and speed, an overview of the whole path and a synchronised yaw-rate trace; a spin is
marked from the sample where it is detected (:func:`exu_bicycle.physics.spin.spin_index`).

Written with matplotlib's animation module: a GIF with :class:`matplotlib.animation.PillowWriter`
(Pillow is one of matplotlib's own dependencies) and, when ffmpeg is on the PATH, an MP4 with
:class:`matplotlib.animation.FFMpegWriter`. Both grab each frame from a blitted render (the
parts that do not move are rendered once; :meth:`_Scene.render`) rather than a full redraw,
and GIF frames are reduced to 256 colours with Pillow's fast octree: the study's 7 s run at
20 fps went from 24 s to 8 s (measured on the project's 2-core VM).

Timing (:func:`frame_plan`): frame k shows the sample nearest to t_k = k · X / f (X the
speed-up, f the frame rate) and lasts 1/f s, so the animation plays X times faster than real
time. A GIF stores each frame's duration in hundredths of a second, so f must divide 100 for
the rate to be exact (10, 20, 25 or 50 fps; others are rounded down to the next 10 ms).
Long runs stay under :data:`MAX_FRAMES` by frame skipping: every n-th frame is kept, the
smallest n that fits, and each kept frame lasts n/f s, so the playback speed stays X and only
the frame rate drops to f/n.
"""
from __future__ import annotations

import math
import pathlib
import shutil
import tempfile
import textwrap
from dataclasses import dataclass

import numpy as np
from matplotlib import rc_context
from matplotlib.backend_bases import FigureCanvasBase
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from matplotlib.ticker import MaxNLocator

from ..export.atomic import check_target, write_bytes
from ..manoeuvres import ClosedLoop, LaneChange
from ..manoeuvres.lane_change import cones
from ..physics.spin import spin_index
from . import STYLE
from .car import CarDrawing, CarGeometry

MAX_FRAMES = 300
"""Most frames in one animation (frame skipping beyond, see :func:`frame_plan`). A frame of
640 x 360 pixels is ~6 kB in the GIF (measured on the study's cars) and 0.23 MB in memory
(matplotlib's Pillow writer keeps every frame until the end): 300 frames keep a GIF near 2 MB
and the writer near 70 MB, and take ~20 s to render."""

DEFAULT_FPS = 20
"""Default frame rate [1/s] (exact in a GIF: 5/100 s a frame)."""

MAX_FPS = 50
"""Highest frame rate [1/s]: a GIF's frame lasts a whole number of 1/100 s, and viewers show
frames shorter than 2/100 s at 1/10 s."""

FRAME_SIZE_IN, DPI = (8.0, 4.5), 80
"""Figure size [in] and resolution [1/in] of a frame: 640 x 360 pixels."""

GRID_M = 5.0
"""Spacing of the ground grid drawn under the car [m]."""

VIEW_HALF_WIDTH_M = 9.0
"""Half the width of the ground seen around the car [m] (the view follows the CoG)."""

TEXT_PT = 10
"""Size [pt] of the frame's texts (readout, titles, labels, ticks): at 80 dpi 11 pixels, read
on a 640 x 360 frame as shown; the caption and tick labels are one size smaller."""

TITLE_CHARS = 80
"""The title is wrapped at this many characters (at :data:`TEXT_PT` a line of ~90 fills the
frame's width)."""

#: columns the animation reads (all in exu_bicycle.result.COLUMNS)
NEEDED = ("time_s", "x_m", "y_m", "heading_deg", "steer_deg", "yaw_rate_deg_s", "sideslip_deg",
          "speed_m_s", "lateral_force_front_N", "lateral_force_rear_N")


@dataclass(frozen=True)
class FramePlan:
    """Which samples become frames and for how long each is shown.

    Attributes
    ----------
    samples : numpy.ndarray
        Sample index of each frame.
    frame_duration_s : float
        Wall-clock time each frame is shown [s]: ``skip / fps``.
    skip : int
        Frames kept: every ``skip``-th of the requested rate (1: none skipped).
    fps, speed_up : float
        As requested.
    """

    samples: np.ndarray
    frame_duration_s: float
    skip: int
    fps: float
    speed_up: float

    def __len__(self) -> int:
        return len(self.samples)


def frame_plan(time, fps: float = DEFAULT_FPS, speed_up: float = 1.0,
               max_frames: int = MAX_FRAMES) -> FramePlan:
    """The frames of an animation of samples at ``time`` (uniform, from 0).

    Frame k shows simulated time t_k = k · n · X / f (nearest sample), k = 0 ... floor(T f /
    (n X)), for the smallest whole n >= 1 that keeps the frame count <= ``max_frames``; it is
    shown n / f seconds, so the run plays X times faster than real time whatever n is.

    Parameters
    ----------
    time : numpy.ndarray
        Sample times [s], uniform from 0.
    fps : float
        Requested frame rate f [1/s], > 0.
    speed_up : float
        Playback speed X: simulated seconds per wall-clock second, > 0.
    max_frames : int
        Frame limit, >= 2.
    """
    time = np.asarray(time, dtype=float)
    end = float(time[-1])
    step = float(time[1] - time[0]) if len(time) > 1 else 1.0
    per_frame = speed_up / fps  # simulated seconds per requested frame

    def count(skip: int) -> int:
        return int(math.floor(end / (skip * per_frame) + 1e-9)) + 1

    skip = max(1, math.ceil((count(1) - 1) / (max_frames - 1)))
    while count(skip) > max_frames:
        skip += 1
    times = np.arange(count(skip)) * skip * per_frame
    samples = np.minimum(np.rint(times / step).astype(int), len(time) - 1)
    return FramePlan(samples, skip / fps, skip, fps, speed_up)


def _grid_lines(x: float, y: float, half_width: float, half_height: float) -> list:
    """Segments of the ground grid (every :data:`GRID_M`) that cross the view around (x, y)."""
    xs = np.arange(math.floor((x - half_width) / GRID_M), math.ceil((x + half_width) / GRID_M) + 1) * GRID_M
    ys = np.arange(math.floor((y - half_height) / GRID_M), math.ceil((y + half_height) / GRID_M) + 1) * GRID_M
    bottom, top = y - half_height, y + half_height
    left, right = x - half_width, x + half_width
    return ([[(gx, bottom), (gx, top)] for gx in xs] + [[(left, gy), (right, gy)] for gy in ys])


class _Scene:
    """The figure of the animation and how to draw frame k."""

    def __init__(self, result, plan: FramePlan):
        scenario = result.scenario
        self.plan = plan
        c = {name: np.asarray(result[name], dtype=float) for name in NEEDED}
        self.c = c
        self.heading, self.steer = np.radians(c["heading_deg"]), np.radians(c["steer_deg"])
        threshold = scenario.simulation.spin_sideslip
        self.spin = spin_index(np.radians(c["sideslip_deg"]), threshold)
        self.threshold_deg = math.degrees(threshold)
        with rc_context(STYLE):
            self.figure = Figure(figsize=FRAME_SIZE_IN, dpi=DPI)
            # an Agg canvas of the scene's own for :meth:`render`; the figure keeps a plain
            # canvas, whose draw (which the animation calls after each frame) does nothing
            self.canvas = FigureCanvasAgg(self.figure)
            FigureCanvasBase(self.figure)
            grid = self.figure.add_gridspec(2, 2, width_ratios=[1.55, 1.0], left=0.02, right=0.98,
                                            bottom=0.13, top=0.88, wspace=0.3, hspace=0.6)
            self.view = self.figure.add_subplot(grid[:, 0])
            self.overview = self.figure.add_subplot(grid[0, 1])
            self.trace = self.figure.add_subplot(grid[1, 1])
            self._draw_static(result)

    def _draw_static(self, result):
        c, scenario = self.c, result.scenario
        title = f"{scenario.name}: {scenario.steer.describe()}  (×{self.plan.speed_up:g} real time)"
        self.figure.suptitle(textwrap.fill(title, TITLE_CHARS), fontsize=TEXT_PT, y=0.99)
        view = self.view
        view.set_aspect("equal", adjustable="box")
        box = view.get_position()  # figure fraction: the ground window fills it at equal scale
        self.view_ratio = (box.height * FRAME_SIZE_IN[1]) / (box.width * FRAME_SIZE_IN[0])
        # the view moves every frame, so it is redrawn every frame: no axis (its ticks and labels
        # were most of a frame's cost), a drawn ground grid; its frame and caption are static
        view.set_axis_off()
        self.figure.add_artist(Rectangle((box.x0, box.y0), box.width, box.height, fill=False,
                                         edgecolor="0.15", linewidth=0.8,
                                         transform=self.figure.transFigure))
        self.figure.text(box.x0 + 0.5 * box.width, box.y0 - 0.02,
                         f"ground grid {GRID_M:g} m; the view ({2 * VIEW_HALF_WIDTH_M:g} m wide) "
                         "follows the CoG", ha="center", va="top", fontsize=TEXT_PT - 1)
        self.ground = LineCollection([], colors="0.85", linewidths=0.6, zorder=0)
        view.add_collection(self.ground)
        (self.trail,) = view.plot([], [], color="0.2", linewidth=1.4, zorder=3)
        self.course = _draw_course(scenario, (view, self.overview))
        self.car = CarDrawing(view, CarGeometry.of(scenario.vehicle), forces=True,
                              mass=scenario.vehicle.mass)
        self.readout = view.text(0.02, 0.98, "", transform=view.transAxes, va="top", ha="left",
                                 family="monospace", fontsize=TEXT_PT, zorder=10,
                                 bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "0.7"})
        self.spin_text = view.text(0.98, 0.02, "", transform=view.transAxes, va="bottom",
                                   ha="right", color="C3", fontsize=TEXT_PT + 1, fontweight="bold",
                                   zorder=10)
        over = self.overview
        over.plot(c["x_m"], c["y_m"], color="0.4", linewidth=0.8)
        over.set_aspect("equal", adjustable="datalim")
        over.tick_params(labelsize=TEXT_PT - 1)
        over.xaxis.set_major_locator(MaxNLocator(4))
        over.yaxis.set_major_locator(MaxNLocator(3))
        over.set_xlabel("x [m]", fontsize=TEXT_PT, labelpad=1)
        over.set_ylabel("y [m]", fontsize=TEXT_PT, labelpad=1)
        over.set_title("whole path", fontsize=TEXT_PT)
        (self.where,) = over.plot([], [], "o", color="C0", markersize=4)
        trace = self.trace
        trace.plot(c["time_s"], c["yaw_rate_deg_s"], color="C0", linewidth=1.0)
        (self.cursor,) = trace.plot([], [], color="0.2", linewidth=0.8)
        (self.dot,) = trace.plot([], [], "o", color="C0", markersize=4)
        trace.tick_params(labelsize=TEXT_PT - 1)
        trace.xaxis.set_major_locator(MaxNLocator(5))
        trace.yaxis.set_major_locator(MaxNLocator(4))
        trace.set_xlabel("time [s]", fontsize=TEXT_PT, labelpad=1)
        trace.set_ylabel("yaw rate r [°/s]", fontsize=TEXT_PT, labelpad=1)
        self.spin_marks = []
        if self.spin is not None:
            t_spin = c["time_s"][self.spin]
            self.spin_marks = [
                trace.axvline(t_spin, color="C3", linestyle="--", linewidth=1.0, visible=False),
                view.plot(c["x_m"][self.spin], c["y_m"][self.spin], "X", color="C3",
                          markersize=10, zorder=7, visible=False)[0],
                over.plot(c["x_m"][self.spin], c["y_m"][self.spin], "X", color="C3",
                          markersize=6, visible=False)[0]]
        low, high = float(np.min(c["yaw_rate_deg_s"])), float(np.max(c["yaw_rate_deg_s"]))
        margin = 0.08 * max(high - low, 1.0)
        self.trace_limits = (low - margin, high + margin)
        trace.set_ylim(*self.trace_limits)
        self.moving = [self.view, self.where, self.cursor, self.dot] + [
            mark for mark in self.spin_marks if mark.axes is not self.view]
        for artist in self.moving:
            artist.set_animated(True)  # left out of the background (matplotlib draws animated
        self.canvas.draw()             # artists anyway while the figure is being saved)
        self._background = self.canvas.copy_from_bbox(self.figure.bbox)

    def draw(self, frame: int) -> list:
        c, i = self.c, int(self.plan.samples[frame])
        x, y = c["x_m"][i], c["y_m"][i]
        self.car.place(x, y, self.heading[i], self.steer[i], c["lateral_force_front_N"][i],
                       c["lateral_force_rear_N"][i])
        self.trail.set_data(c["x_m"][: i + 1], c["y_m"][: i + 1])
        self.view.set_xlim(x - VIEW_HALF_WIDTH_M, x + VIEW_HALF_WIDTH_M)
        half_height = VIEW_HALF_WIDTH_M * self.view_ratio
        self.view.set_ylim(y - half_height, y + half_height)
        self.ground.set_segments(_grid_lines(x, y, VIEW_HALF_WIDTH_M, half_height))
        self.readout.set_text(
            f"t = {c['time_s'][i]:6.2f} s\n"
            f"δ = {c['steer_deg'][i]:+6.2f} °\n"
            f"r = {c['yaw_rate_deg_s'][i]:+6.1f} °/s\n"
            f"β = {c['sideslip_deg'][i]:+6.1f} °\n"
            f"V = {c['speed_m_s'][i]:6.1f} m/s")
        self.where.set_data([x], [y])
        t = c["time_s"][i]
        self.cursor.set_data([t, t], list(self.trace_limits))
        self.dot.set_data([t], [c["yaw_rate_deg_s"][i]])
        spun = self.spin is not None and i >= self.spin
        for mark in self.spin_marks:
            mark.set_visible(spun)
        self.spin_text.set_text(f"SPIN at {c['time_s'][self.spin]:g} s (|β| > "
                                f"{self.threshold_deg:g}°)" if spun else "")
        return []

    def render(self):
        """The current frame as RGBA bytes, blitted: the static parts (titles, the overview's
        path, the trace and their tick labels) are rendered once, then each frame restores
        them and draws only what moves (the whole car view, which follows the car, and the
        markers). Text rendering was most of a full redraw (measured ~85 ms a frame)."""
        self.canvas.restore_region(self._background)
        renderer = self.canvas.get_renderer()
        for artist in self.moving:
            artist.draw(renderer)
        return self.canvas.buffer_rgba()


def _draw_course(scenario, axes) -> list:
    """The course of a manoeuvre that has one, on each of ``axes``: a lane change's cones and
    lane limits (``gates``), a path-following manoeuvre's centre line (``reference_path``,
    dashed). Returns the artists (none for an open-loop input)."""
    steer, artists = scenario.steer, []
    gates = steer.gates(scenario.vehicle) if isinstance(steer, LaneChange) else ()
    path = steer.reference_path(scenario).points() if isinstance(steer, ClosedLoop) else None
    if gates:
        cone_xy = cones(gates)
    for ax, size in zip(axes, (6, 2)):
        if path is not None:
            artists += ax.plot(path[:, 0], path[:, 1], "--", color="0.5", linewidth=0.8, zorder=1)
        for gate in gates:
            for limit in (gate.right, gate.left):
                artists += ax.plot([gate.x_start, gate.x_end], [limit, limit], color="0.55",
                                   linewidth=0.8, zorder=1)
        if gates:
            artists += ax.plot(cone_xy[:, 0], cone_xy[:, 1], "^", color="C1", markersize=size,
                               linestyle="none", zorder=2)
    return artists


def _blitting_writer(kind: str, scene: _Scene, fps: float):
    """matplotlib's movie writer of ``kind`` (``"gif"``: :class:`~matplotlib.animation.PillowWriter`,
    ``"mp4"``: :class:`~matplotlib.animation.FFMpegWriter`, H.264) grabbing each frame from
    :meth:`_Scene.render` instead of a full ``savefig``; the writer writes the file as usual
    (the GIF with ``duration = 1000 / fps`` ms, looping; each frame with its own palette)."""
    from matplotlib.animation import FFMpegWriter, PillowWriter
    from PIL import Image

    class BlittingPillowWriter(PillowWriter):
        def grab_frame(self, **savefig_kwargs):
            rgba = Image.frombuffer("RGBA", self.frame_size, scene.render(), "raw", "RGBA", 0, 1)
            # to the GIF's 256 colours here, with Pillow's fast octree (8 ms a frame; the GIF
            # writer's default median cut on RGB frames took 30-45 ms, most of a frame's cost)
            self._frames.append(rgba.convert("RGB").quantize(method=Image.Quantize.FASTOCTREE))

    class BlittingFFMpegWriter(FFMpegWriter):
        def grab_frame(self, **savefig_kwargs):  # frame_format "rgba": raw RGBA into ffmpeg
            self._proc.stdin.write(bytes(scene.render()))

    if kind == "gif":
        return BlittingPillowWriter(fps=fps)
    return BlittingFFMpegWriter(fps=fps, codec="libx264", extra_args=["-pix_fmt", "yuv420p"])


def ffmpeg_available() -> bool:
    """Whether an ``ffmpeg`` executable is on the PATH (for the MP4)."""
    return shutil.which("ffmpeg") is not None


def write_animation(result, path: str | pathlib.Path, fps: float = DEFAULT_FPS,
                    speed_up: float = 1.0, max_frames: int = MAX_FRAMES,
                    mp4: bool | None = None, progress=None) -> tuple[list[pathlib.Path], FramePlan]:
    """Write the animation of a run as a GIF (and an MP4 beside it with ffmpeg).

    Parameters
    ----------
    result : Result
        Needs the columns of :data:`NEEDED` and its scenario (vehicle, steer, spin threshold).
    path : path-like
        The GIF; the MP4 is the same path with the suffix ``.mp4``.
    fps, speed_up, max_frames
        As for :func:`frame_plan`.
    mp4 : bool, optional
        Write the MP4 too; default: if ffmpeg is on the PATH (:func:`ffmpeg_available`).
    progress : callable, optional
        Called with no arguments after each frame of each file is written.

    Returns
    -------
    paths : list of pathlib.Path
        The files written (GIF first).
    plan : FramePlan

    Each file is rendered into a temporary directory and then written atomically
    (:func:`exu_bicycle.export.atomic.write_bytes`): a failure leaves no half file.
    """
    from matplotlib.animation import FuncAnimation
    gif = check_target(pathlib.Path(path))
    targets = [gif] + ([check_target(gif.with_suffix(".mp4"))]
                       if (ffmpeg_available() if mp4 is None else mp4) else [])
    plan = frame_plan(result["time_s"], fps, speed_up, max_frames)
    scene = _Scene(result, plan)
    rate = 1.0 / plan.frame_duration_s
    written = []
    with rc_context(STYLE), tempfile.TemporaryDirectory(prefix="exu_bicycle_anim_") as scratch:
        for target in targets:
            animation = FuncAnimation(scene.figure, scene.draw, frames=len(plan), blit=False,
                                      repeat=False, cache_frame_data=False)
            writer = _blitting_writer(target.suffix.lstrip("."), scene, rate)
            temporary = pathlib.Path(scratch) / f"frames{target.suffix}"
            animation.save(temporary, writer=writer, dpi=DPI, progress_callback=(
                None if progress is None else lambda frame, total: progress()))
            written.append((target, temporary.read_bytes()))
    return [write_bytes(target, data) for target, data in written], plan
