"""The solver's step schedule: steps where the physics needs them, computed from the manoeuvre.

A run is cut into segments (start, end, number of steps); the solver takes equal steps inside
each and lands exactly on every segment end. ``simulation.step_schedule`` picks how:

``"fixed"``
    one segment of ``solver_step`` = output_step / ceil(output_step / max_solver_step) from 0
    to the end time: the solve as it was before schedules existed, bit for bit.
``"manoeuvre"`` (default)
    segments from an open-loop input's breakpoints
    (:meth:`exu_bicycle.manoeuvres.OpenLoop.breakpoints`) and the car's time scales, by the
    rules below; the output is interpolated onto the grid
    (:func:`exu_bicycle.simulate.kinematics_on_grid`). A closed-loop input
    (:class:`exu_bicycle.manoeuvres.ClosedLoop`, decided during the run) gets the fixed schedule.

The rules (every step is also at most ``simulation.max_solver_step``):

1. **Knots.** Every breakpoint inside the run ends a segment: no step straddles a corner of
   δ(t). A step longer than the corner's neighbourhood moves the corner in time (the study's
   0.01 s step ramp in fixed 0.02 s steps: 0.9–1.2 °/s off the independent ODE, measured).
2. **Straight running.** Before the first breakpoint only the speed moves: ``constant``
   speed starts at its target (no step bound); ``drive`` settles from the initial speed to
   the drive/drag balance √(F/c_d) at σ_u = 2 c_d u₀ / m, and rule 4 applies to that one mode
   from t = 0, with the error per step scaled by the offset from the balance
   (:data:`SPEED_OFFSET`): a car that starts far from it settles in finer steps.
3. **The input.** Inside each stretch between breakpoints the step resolves δ(t) itself:
   h ≤ :data:`INPUT_STEP` / ω_δ, ω_δ = √(max|δ''| / A) over the stretch (A the input's
   amplitude): ω_δ = 2πf for a sine, √6 / T for the step's cubic ramp of duration T; a
   straight stretch (ramp, pulse, table rows) sets no bound.
4. **The modes.** After each breakpoint a transient of the car's modes λ_i (the linear
   bicycle's (β, r) eigenvalues at the straight-running speed at the breakpoint,
   :func:`straight_speed`, tyres' slope at zero slip, and the drive-mode speed mode −σ_u)
   follows; after a corner of a speed ramp (``speed_breakpoints``: the fed-forward
   acceleration jumps) the speed controller's mode −k_u does too, decaying on its own whatever
   the tyres. A second-order method's error per step goes as
   h³ |x'''|, and x''' of the transient as Σ|λ_i|³ e^{Re λ_i τ}, τ the time since the
   breakpoint; so h(τ) = :data:`CAR_STEP` / (Σ|λ_i|³ e^{Re λ_i τ})^{1/3} keeps the error
   per step of the start (≈ CAR_STEP / max|λ_i|) while the transient decays. h(τ) is used
   in powers of two of its start (few segments). With nonlinear tyres, or a car with a
   mode that does not decay, h stays at its start (a tyre past its peak need not settle),
   or follows the modes at the held speed where a speed ramp raises it (in 10 % bands).
5. **The turn.** The model moves in ground coordinates, where a steady turn is not a steady
   state: the velocities rotate at the yaw rate r. The error that leaves grows as h²|r|³,
   so h·|r|^{3/2} ≤ :data:`ROTATION_STEP`. The yaw rate comes from the response: each
   segment's step is held to the yaw rate of the segment before plus its rise
   (:func:`turning_step`), and every solved segment is checked against its own (rule 6).
6. **The response.** After each segment the solve checks the yaw rate it reached (rule 5)
   and, for nonlinear tyres or a car with a mode that does not decay, the yaw acceleration's
   second difference per step, h·|Δ²ṙ| ≈ h³·|d³r/dt³| ≤ :data:`RESPONSE_TOLERANCE` (a tyre
   passing its peak, a weave, a spin). A segment past a bound is solved again from its
   start (the state saved before it) with the step the bound asks for, 10 % finer
   (:func:`step_excess`); the next segments keep that step and let it grow by at most
   :data:`RESPONSE_GROWTH` a segment, afresh at each breakpoint. Segments are at most
   :data:`RESPONSE_SPAN` long where the response check applies, :data:`TURN_SPAN` otherwise.

The error budget these constants hold, measured against the independent ODE on the study's
cars and the test set of tests/test_schedule.py (docs/schedule.md): 0.03 °/s with linear and
Magic Formula tyres, 0.1 °/s with the study's tyre function; the output interpolation adds
less than 1e-5 °/s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .manoeuvres import ClosedLoop
from .mathops import MATH, NUMPY
from .physics.speed_control import SPEED_GAIN, reference_speed, speed_breakpoints, straight_speed
from .theory.bicycle import car_modes, lag_poles

CAR_STEP = 0.1
"""h·max|λ| just after a breakpoint (rule 4)."""
INPUT_STEP = 0.15
"""h·ω_δ inside a stretch of the input (rule 3)."""
ROTATION_STEP = 0.055
"""h·|r|^(3/2) [s (rad/s)^(3/2)] (rule 5): the heading turned per step, h·|r|, at most 0.055 rad
at 1 rad/s, less at higher yaw rates (the error the rotation leaves grows as h²|r|³). The
study's cars (62-121 °/s) are 0.008-0.016 °/s from the independent ODE with it, the budget
0.02; 0.06 takes the over car to 0.0197, 0.065 to 0.023 (measured)."""
RESPONSE_TOLERANCE = 1e-4
"""[rad/s] h·|Δ²ṙ| per step (rule 6)."""
RESPONSE_SPAN = 0.5
"""[s] longest segment when rule 6 applies."""
RESPONSE_GROWTH = 2.0
"""Rule 6: the step may grow by at most this from one segment to the next."""
TURN_SPAN = 2.0
"""[s] longest segment otherwise (rule 5 follows the yaw rate from segment to segment)."""
SPEED_OFFSET = 0.05
"""Rule 2: the drive-mode speed's offset from its balance, |√(F/c_d) − u₀| / u₀, at which the
speed mode takes rule 4's steps; a larger offset takes steps finer by the offset's cube root
(the step error scales with the transient's size)."""
SPEED_BAND = 0.1
"""Rule 4 with nonlinear tyres: the held step follows a rising held speed in bands of 10 %."""
KNOT_TOLERANCE = 1e-9
"""Breakpoints closer than this (times max(1 s, end time)) to another knot are that knot."""


@dataclass(frozen=True)
class Segment:
    """``count`` equal solver steps from ``start`` to ``end`` [s]."""

    start: float
    end: float
    count: int
    knot: bool = False
    """Whether ``start`` is a breakpoint of the input (rule 6 starts afresh there)."""

    @property
    def step(self) -> float:
        """The segment's step [s]."""
        return (self.end - self.start) / self.count


@dataclass(frozen=True)
class Bounds:
    """What the solve checks after each segment (rules 5 and 6)."""

    rotation: float = ROTATION_STEP
    """[s (rad/s)^(3/2)] largest h·|r|^(3/2)."""
    response: float | None = None
    """[rad/s] largest h·|Δ²ṙ|, or None where rule 6's response check does not apply."""


MAX_KNOTS = 1000
"""An input with more breakpoints (a steer table of more rows) is solved at the fixed step: the
schedule ends a segment at every breakpoint and starts the solver afresh there, ~1 ms each (a
4000-row table: 4.5 s against 0.9 s at the fixed step, measured), while breakpoints that dense
are closer than the solver's steps anyway."""


def fixed_schedule(scenario) -> tuple[Segment, ...]:
    """One segment of ``simulation.solver_step`` from 0 to the end time."""
    simulation = scenario.simulation
    return (Segment(0.0, simulation.end_time,
                    (simulation.sample_count - 1) * simulation.solver_substeps),)


def step_schedule(scenario, scales: dict | None = None) -> tuple[Segment, ...]:
    """The solver's segments for a scenario (module docstring).

    Parameters
    ----------
    scenario : exu_bicycle.parameters.Scenario
    scales : dict, optional
        ``time_scales(scenario)``, if the caller has it (computed here otherwise).

    Returns
    -------
    tuple of Segment
        Contiguous from 0 to ``simulation.end_time``; every step ≤ ``max_solver_step``.
    """
    simulation = scenario.simulation
    end = simulation.end_time
    if simulation.step_schedule == "fixed":
        return fixed_schedule(scenario)
    if isinstance(scenario.steer, ClosedLoop):  # the input is decided during the run
        return fixed_schedule(scenario)
    breakpoints = scenario.steer.breakpoints()
    if len(breakpoints) > MAX_KNOTS:  # corners as dense as the steps
        return fixed_schedule(scenario)
    tolerance = KNOT_TOLERANCE * max(1.0, end)
    knots = [0.0]
    for t in sorted(float(b) for b in (*breakpoints, *speed_breakpoints(scenario.speed))):
        if knots[-1] + tolerance < t < end - tolerance:
            knots.append(t)
    knots.append(end)
    speed_knots = [float(t) for t in speed_breakpoints(scenario.speed)]
    scales = time_scales(scenario) if scales is None else scales
    largest = simulation.max_solver_step
    first = float(min(breakpoints)) if breakpoints else end
    inputs = _input_steps(scenario.steer, knots)
    span = TURN_SPAN if scales["decaying"] else RESPONSE_SPAN
    segments: list[Segment] = []
    modes, modes_speed = scales["modes"], straight_speed(scenario, 0.0)
    for left, right, input_step in zip(knots[:-1], knots[1:], inputs):
        if right <= first + tolerance:  # straight running (rule 2)
            pieces = _mode_steps(scales["speed_modes"], 0.0, left, right, largest, grow=True,
                                 amplitude=scales["speed_offset"] / SPEED_OFFSET)
        else:
            speed = straight_speed(scenario, left)
            if abs(speed - modes_speed) > 0.01 * modes_speed:  # the modes at the speed then
                modes, modes_speed = time_scales(scenario, left)["modes"], speed
            pieces = (_mode_steps(modes, left, left, right, largest, grow=scales["decaying"])
                      if scales["decaying"] else _held_steps(scenario, modes, left, right, largest))
            if len(scales.get("lag_modes", ())):  # the tyre lags' transient (rule 4, grows)
                pieces = _finest(pieces, _mode_steps(scales["lag_modes"], left, left, right, largest, True))
        if any(abs(left - t) <= tolerance for t in speed_knots):  # the controller's transient
            pieces = _finest(pieces, _mode_steps(scales["controller_modes"], left, left, right,
                                                 largest, grow=True))
        for a, b, h in pieces:
            h = min(h, input_step, largest)
            cuts = max(1, math.ceil((b - a) / span - 1e-9))
            for i in range(cuts):
                lo, hi = a + (b - a) * i / cuts, a + (b - a) * (i + 1) / cuts
                segments.append(Segment(lo, hi, max(1, steps_within(hi - lo, h)),
                                        knot=i == 0 and a == left and left > 0.0))
    return tuple(_merged(segments, span))


def response_bounds(scenario, scales: dict | None = None) -> Bounds:
    """Rules 5 and 6 as the solve checks them: the response check for nonlinear tyres or a
    car with a mode that does not decay (``scales``: ``time_scales(scenario)`` if the caller
    has it)."""
    scales = time_scales(scenario) if scales is None else scales
    return Bounds(response=None if scales["decaying"] else RESPONSE_TOLERANCE)


def step_excess(segment: Segment, bounds: Bounds, yaw_rate: np.ndarray,
                yaw_acceleration: np.ndarray) -> tuple[float, float]:
    """Rules 5 and 6 on a solved segment: by what factors its step exceeds the bounds
    (<= 1: within).

    Parameters
    ----------
    segment : Segment
        The segment as solved.
    bounds : Bounds
    yaw_rate, yaw_acceleration : numpy.ndarray
        r [rad/s] and its rate [rad/s^2] at the segment's solver steps, its start included.

    Returns
    -------
    rotation : float
        h max|r|^(3/2) / ``bounds.rotation`` (linear in h; r in rad/s).
    response : float
        (h max|Δ²ṙ| / ``bounds.response``)^(1/3), Δ²ṙ the second difference of the yaw
        acceleration over the steps (h·Δ²ṙ ≈ h³ times the yaw rate's third derivative, so
        the cube root is linear in h); 0 where the response check does not apply.
    """
    h = segment.step
    rotation = h * float(np.max(np.abs(yaw_rate), initial=0.0)) ** 1.5 / bounds.rotation
    response = 0.0
    if bounds.response is not None and len(yaw_acceleration) >= 3:
        response = (h * float(np.max(np.abs(np.diff(yaw_acceleration, 2)))) / bounds.response) ** (1.0 / 3.0)
    return rotation, response


def turning_step(yaw_rate: np.ndarray, bounds: Bounds) -> float:
    """Rule 5's step [s] for the segment after one with yaw rates ``yaw_rate`` [rad/s]: the
    yaw rate there predicted as the largest of this one or its last value plus this
    segment's rise (the rate may still be climbing)."""
    if len(yaw_rate) == 0:
        return math.inf
    last = abs(float(yaw_rate[-1]))
    ahead = max(float(np.max(np.abs(yaw_rate))), last + abs(last - abs(float(yaw_rate[0]))))
    return math.inf if ahead <= 0.0 else bounds.rotation / ahead ** 1.5


def refined(segment: Segment, step: float) -> Segment:
    """The segment with steps of at most ``step`` [s] (never fewer steps than it has)."""
    return Segment(segment.start, segment.end,
                   max(segment.count, steps_within(segment.end - segment.start, step)), segment.knot)


def steps_within(length: float, step: float) -> int:
    """⌈length / step⌉: the fewest equal steps of at most ``step`` over ``length`` [s] (a
    quotient within 1e-12 above an integer counts as that integer)."""
    return math.ceil(length / step * (1.0 - 1e-12))


def _mode_steps(modes: np.ndarray, origin: float, left: float, right: float, largest: float,
                grow: bool, amplitude: float = 1.0) -> list[tuple[float, float, float]]:
    """Rule 4 on [left, right]: (a, b, h) pieces of :func:`mode_step`'s h(τ), τ = t - origin,
    in powers of two of h(left - origin) (constant if not ``grow``)."""
    if modes.size == 0 or amplitude <= 0.0:
        return [(left, right, largest)]
    weights = [(abs(complex(mode)) ** 3, complex(mode).real) for mode in modes]
    # the ends in plain floats (a table has many stretches), the levels at once in numpy
    base = mode_step(left - origin, weights, amplitude, largest, MATH)
    last = mode_step(right - origin, weights, amplitude, largest, MATH)
    if not grow or base >= largest or right - left <= 2.0 * base or last < 2.0 * base:
        return [(left, right, min(base, largest))]  # no doubling inside the stretch
    points = int(min(201, 4 * math.ceil((right - left) / base) + 2))
    tau = np.linspace(left - origin, right - origin, points)  # a level starts at the first point past it
    steps = mode_step(tau, weights, amplitude, largest)
    level = np.floor(np.log2(np.maximum(steps / base, 1.0)) + 1e-9)
    pieces, a = [], left
    for j in range(int(level[-1]) + 1):
        h = base * 2.0 ** j
        ahead = np.flatnonzero(level > j)
        b = right if not ahead.size else origin + tau[ahead[0]]
        if h >= largest:
            pieces.append((a, right, largest))
            return pieces
        if b > a:
            pieces.append((a, b, h))
            a = b
    return pieces


def _held_steps(scenario, modes, left: float, right: float, largest: float) -> list:
    """Rule 4's held step (nonlinear tyres) on [left, right]; where a speed ramp holds the car
    faster than ``modes``' speed u_0 (rises, or has risen), at the modes of the held speed in
    bands over which it grows by at most :data:`SPEED_BAND`, each at its slower end."""
    speed = scenario.speed
    u_left, u_right = (float(reference_speed(speed, t, MATH)) for t in (left, right))
    if speed.mode != "ramp" or u_right <= speed.initial * (1.0 + SPEED_BAND):
        return _mode_steps(modes, left, left, right, largest, grow=False)
    count = max(1, math.ceil(math.log(u_right / u_left) / math.log1p(SPEED_BAND)))
    bands = [u_left * (1.0 + SPEED_BAND) ** k for k in range(count)]
    ends = [left + (right - left) * (u - u_left) / (u_right - u_left) for u in bands[1:]]
    pieces = []
    for u, a, b in zip(bands, [left, *ends], [*ends, right]):
        pieces += _mode_steps(car_modes(scenario, u), a, a, b, largest, grow=False)
    return pieces


def mode_step(tau, weights: list[tuple[float, float]], amplitude: float, largest: float, ops=NUMPY):
    """Rule 4's step [s] at τ [s] after the transient's start (float: ``ops`` MATH, or array):
    h(τ) = C / max(a Σ w_i e^{σ_i τ}, (C / h_max)³ / 8)^{1/3}, C = :data:`CAR_STEP`, a the
    ``amplitude``, ``weights`` the modes' (w_i = |λ_i|³, σ_i = Re λ_i), h_max = ``largest``."""
    floor = (CAR_STEP / largest) ** 3 / 8.0
    weight = amplitude * sum(w * ops.exp(rate * tau) for w, rate in weights)
    return CAR_STEP / ops.maximum(weight, floor) ** (1.0 / 3.0)


def _finest(first: list[tuple[float, float, float]],
            second: list[tuple[float, float, float]]) -> list[tuple[float, float, float]]:
    """Two (a, b, h) piece lists over the same stretch as one: the smaller h everywhere."""
    cuts = sorted({a for a, _, _ in first} | {a for a, _, _ in second} | {first[-1][1]})

    def at(pieces, t):
        return next(h for a, b, h in pieces if a <= t < b)

    return [(a, b, min(at(first, a), at(second, a))) for a, b in zip(cuts[:-1], cuts[1:])]


def _input_steps(steer, knots) -> list[float]:
    """Rule 3's bound on each stretch between knots, from δ sampled inside each: 64 points
    and one every 5 ms, the largest second difference over the stretch (all stretches in one
    call: a table's rows are many)."""
    lo, hi = np.asarray(knots[:-1], dtype=float), np.asarray(knots[1:], dtype=float)
    counts = 64 + np.ceil((hi - lo) / 0.005).astype(int)
    piece = np.repeat(np.arange(lo.size), counts)
    local = np.arange(piece.size) - np.repeat(np.cumsum(counts) - counts, counts)
    t = lo[piece] + (hi - lo)[piece] * (local + 1) / (counts[piece] + 1)
    delta = np.asarray(steer.steer_angle(t), dtype=float)
    second = np.abs(delta[2:] - 2.0 * delta[1:-1] + delta[:-2])
    second[piece[2:] != piece[:-2]] = 0.0  # no difference across a knot
    largest = np.zeros(lo.size)
    np.maximum.at(largest, piece[1:-1], second)
    dt = (hi - lo) / (counts + 1)
    curvature = largest / (dt * dt)
    amplitude = steer.amplitude
    return [math.inf if amplitude <= 0.0 or c <= 1e-9 * amplitude
            else INPUT_STEP / math.sqrt(c / amplitude) for c in curvature]


def time_scales(scenario, at: float = 0.0) -> dict:
    """What rules 2 and 4 use at time ``at`` [s]: ``modes`` (the car's (β, r) eigenvalues and,
    in drive mode, the speed mode −σ_u [1/s], at the straight-running speed then,
    :func:`straight_speed`: a coasting car's modes quicken as it slows), ``speed_modes``
    (the speed mode alone: empty at constant speed, which starts at its target and whose
    controller, at k = 20 1/s, follows the turn within 1e-4 m/s at 0.1 s steps) and
    ``decaying`` (linear tyres and every car mode decays); ``lag_modes`` (theory.bicycle.lag_poles)."""
    vehicle, speed = scenario.vehicle, scenario.speed
    u = max(straight_speed(scenario, at), 0.1)
    car = car_modes(scenario, u)
    if speed.mode == "drive":
        speed_modes = np.array([-2.0 * speed.drag_coefficient * u / vehicle.mass], dtype=complex)
        speed_modes = speed_modes[speed_modes.real < 0.0]
    else:  # the controller starts at its target
        speed_modes = np.zeros(0, dtype=complex)
    # the speed controller's own mode, du/dt = -k_u (u - u_0): a ramp's corner (its fed-forward
    # acceleration jumps) starts a transient of it (rule 4 after a speed breakpoint)
    controller_modes = np.array([-SPEED_GAIN] if speed.mode == "ramp" else [], dtype=complex)
    modes = np.concatenate([car, speed_modes])
    stable = bool(np.all(car.real < 0.0))
    offset = 0.0
    if speed.mode == "drive" and speed.drag_coefficient > 0.0:
        offset = abs(math.sqrt(speed.drive_force / speed.drag_coefficient) - speed.initial) / speed.initial
    return {"modes": modes, "speed_modes": speed_modes, "controller_modes": controller_modes,
            "lag_modes": lag_poles(scenario, u), "speed_offset": offset,
            "decaying": stable and scenario.tyres.model == "linear"}


def _merged(segments: list[Segment], span: float) -> list[Segment]:
    """Neighbouring segments with the same step as one (fewer solver calls), at most
    ``span`` long."""
    out: list[Segment] = []
    for segment in segments:
        if (out and abs(out[-1].step - segment.step) <= 1e-12 * segment.step
                and segment.end - out[-1].start <= span + 1e-12):
            last = out.pop()
            segment = Segment(last.start, segment.end, last.count + segment.count, last.knot)
        out.append(segment)
    return out


def solver_times(segments) -> np.ndarray:
    """Every solver time [s] of a schedule, 0 and the end included."""
    parts = [np.array([segments[0].start])]
    for segment in segments:
        parts.append(segment.start + segment.step * np.arange(1, segment.count + 1))
    return np.concatenate(parts)
