"""Closed-loop maneuvers: a path and a speed target, followed by the driver model in the run loop.

>>> from vdlab.maneuvers.closed_loop import ClosedLoop
>>> m = ClosedLoop(path=[(0, 0), (200, 0)], speed="50 km/h", duration="5 s")
>>> round(m.initial_speed, 3)  # default: the target at the start
13.889

The driver (:mod:`vdlab.driver`) runs inside the compiled loop
(:mod:`vdlab.sim.loop`): a preview steering driver whose steering-wheel
angle is a state, a speed controller on the needed tire force (with integral
action), and an automatic gearbox with a launch clutch. Each input channel
is, at every instant, set by the driver, held at its last driver value, or
taken from an open-loop signal (``steering=``, ``throttle=``...):

* steering: the driver until ``steering_control_until`` (default: always, or
  never when a ``steering`` signal is given); ``hold_steering_from=t0`` holds
  the wheel at its angle at t0 from then on;
* throttle and brake: the speed controller until ``speed_control_until``
  (default: always, or never when a ``throttle`` or ``brake`` signal is
  given), then the signals (default 0);
* clutch and gear: the gearbox (``gear="auto"`` or a fixed gear), unless a
  ``clutch`` signal or a gear signal (``gear=Step(...)``) is given;
* road friction: always its signal (default 1), times the road map's.

The path is a list of (x, y) points, a :class:`~vdlab.driver.PathTable`, a
:class:`~vdlab.road.RoadMap` (its centreline; the map is then also the
contact surface) or an ISO 3888 track (its reference centreline). The speed
is a constant, a :class:`~vdlab.driver.SpeedProfile` (against distance or
time) or a signal of time.

The run starts at distance ``start`` along the path, on it and heading along
it, in static equilibrium on the road's local slope and bank.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from vdlab.errors import InputError, Problem
from vdlab.maneuvers.open_loop import OpenLoop, to_inputs
from vdlab.maneuvers.signals import Signal, as_signal
from vdlab.sim import inputs as layout
from vdlab.units import UnitError, to_si
from vdlab.params.drivetrain import final_drive_ratio, gear_ratios, max_shaft_speed

__all__ = ["ClosedLoop", "DriverSettings", "ClosedLoopSetup"]

DEFAULT_DEAD_BAND = 100.0  # N: between closed throttle and braking (design choice, a calm driver)
DEFAULT_SPEED_INTEGRAL_TIME = 8.0  # s: T_i = 4 T_speed makes the PI speed loop critically damped
DEFAULT_ROAD_MARGIN = 1.0  # m beyond the lane edge before "left the road"
PATH_SPACING = 0.25  # m: path table spacing
PROFILE_DT = 0.05  # s: sampling of a speed signal into a time profile
DEFAULT_WINDOW_TIME = 0.2  # s: T_w of the tracking law's feed-forward window (design choice)
TIRES = "tires"  # a driver limit taken from the vehicle's tires


def _si(name: str, value, unit: str, problems: list, positive=True, allow_none=False):
    if value is None and allow_none:
        return None
    if isinstance(value, bool):
        problems.append(Problem(name, f"got {value!r}, expected a number in {unit}", value))
        return None
    try:
        number = to_si(value, unit)
    except UnitError as exc:
        problems.append(Problem(name, str(exc), value))
        return None
    if not math.isfinite(number) and not (math.isinf(number) and not positive):
        problems.append(Problem(name, f"got {value!r}, expected a finite value in {unit}", value))
        return None
    if positive and not number > 0:
        problems.append(Problem(name, f"got {value!r}, expected a value greater than 0 {unit}", value))
        return None
    return number


@dataclass(frozen=True)
class DriverSettings:
    """Parameters of the closed-loop driver (SI; unit strings accepted).

    preview_time T_p [s] and min_preview L_min [m] (preview distance L = max(L_min, T_p v));
    tau: response delay τ [s] (< L/v for stability); gain: K_d [-], or None for the derived
    gain i_s (l + K_us v²)/L (zero steady path deviation for the linear single-track model,
    K_us its understeer gradient); speed_time T_speed [s] and speed_integral_time T_i [s]
    (None: no integral action) of the speed loop; dead_band [N] between throttle and brake;
    max_rate: steering-wheel rate limit [rad/s]; heading: "course" (compare the path with the
    direction of travel ψ + β: no offset from the CG's sideslip) or "yaw" (ψ, the textbook form).
    lateral_limit: a_lim [m/s²] of the curvature the driver asks for, |κ| ≤ a_lim/v²; slip_limit: the
    front slip angle α_peak [rad] the steering stays within (:mod:`vdlab.driver.limits`); each None
    (off, the default) or "tires" (the vehicle's own: the smaller axle peak μ_y times g, and the front
    tires' peak slip angle, at the static loads). lead_time T_a [s] (None: the preview-point law) and
    window_time T_w [s]: the tracking law of :mod:`vdlab.driver.tracking` (mean path curvature over
    T_w around T_a ahead as feed-forward, the error at the car fed back with ω = 1/T_p).
    """

    preview_time: Any = 1.0
    min_preview: Any = 5.0
    tau: Any = 0.15
    gain: Any = None
    speed_time: Any = 2.0
    speed_integral_time: Any = DEFAULT_SPEED_INTEGRAL_TIME
    dead_band: Any = DEFAULT_DEAD_BAND
    max_rate: Any = math.radians(1000.0)
    heading: str = "course"
    lateral_limit: Any = None
    slip_limit: Any = None
    lead_time: Any = None
    window_time: Any = DEFAULT_WINDOW_TIME

    def __post_init__(self):
        p: list[Problem] = []
        for key, unit in (("preview_time", "s"), ("min_preview", "m"), ("tau", "s"), ("speed_time", "s"),
                          ("max_rate", "rad/s")):
            object.__setattr__(self, key, _si(f"driver.{key}", getattr(self, key), unit, p))
        object.__setattr__(self, "gain", _si("driver.gain", self.gain, "1", p, allow_none=True))
        object.__setattr__(self, "speed_integral_time",
                           _si("driver.speed_integral_time", self.speed_integral_time, "s", p, allow_none=True))
        band = _si("driver.dead_band", self.dead_band, "N", p, positive=False)
        if band is not None and band < 0:
            p.append(Problem("driver.dead_band", f"got {band:g} N, expected at least 0 N", band))
        object.__setattr__(self, "dead_band", band)
        for key, unit in (("lateral_limit", "m/s^2"), ("slip_limit", "rad")):
            if getattr(self, key) != TIRES:
                object.__setattr__(self, key, _si(f"driver.{key}", getattr(self, key), unit, p, allow_none=True))
        object.__setattr__(self, "lead_time", _si("driver.lead_time", self.lead_time, "s", p, allow_none=True))
        object.__setattr__(self, "window_time", _si("driver.window_time", self.window_time, "s", p))
        if self.heading not in ("course", "yaw"):
            p.append(Problem("driver.heading", f"got {self.heading!r}, expected 'course' or 'yaw'", self.heading))
        if p:
            raise InputError(p)


@dataclass
class ClosedLoopSetup:
    """What the run needs from a closed-loop maneuver: input table, road, driver arrays, start pose."""

    table: np.ndarray
    input_dt: float
    road: tuple
    driver: Any
    position: tuple
    u0: np.ndarray


def _path_table(path, road):
    from vdlab.driver.path import PathTable, path_from_centreline, path_from_points
    from vdlab.road import RoadMap

    if isinstance(path, PathTable):
        return path, road
    if isinstance(path, RoadMap):
        return path_from_centreline(path.column("x"), path.column("y"), PATH_SPACING), path if road is None else road
    if hasattr(path, "gates") and hasattr(path, "centreline"):  # an ISO 3888 track
        x, y = path.centreline()
        return path_from_centreline(x, y, PATH_SPACING), road
    try:
        pts = np.asarray(path, dtype=float)
    except (TypeError, ValueError):
        raise InputError([Problem("path", f"got {type(path).__name__}, expected (x, y) points in m, a PathTable, "
                                  "a RoadMap or an ISO 3888 track", None)]) from None
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
        raise InputError([Problem("path", f"expected at least 2 (x, y) points, got an array of shape {pts.shape}",
                                  None)])
    try:
        return path_from_points(pts, PATH_SPACING), road
    except InputError as exc:
        raise InputError([Problem(f"path.{q.path}", q.message, q.value) for q in exc.problems]) from None


def _speed(speed):
    """A SpeedProfile, or a Signal of time (sampled at run time), from what the API accepts."""
    from vdlab.driver.speed import SpeedProfile, speed_profile

    if isinstance(speed, SpeedProfile):
        return speed
    if isinstance(speed, Signal):
        return speed
    if isinstance(speed, (int, float, str)) and not isinstance(speed, bool):
        try:
            v = to_si(speed, "m/s")
        except UnitError as exc:
            raise InputError([Problem("speed", str(exc), speed)]) from None
        if not (math.isfinite(v) and v >= 0):
            raise InputError([Problem("speed", f"got {speed!r}, expected a speed of at least 0 m/s", speed)])
        return speed_profile([0.0], [v], axis="distance")
    raise InputError([Problem("speed", f"got {speed!r} ({type(speed).__name__}), expected a speed, a "
                              "SpeedProfile or a signal of time", speed)])


@dataclass(frozen=True)
class ClosedLoop:
    """A closed-loop maneuver (see the module docstring for what each argument owns).

    Times (``duration``, ``hold_steering_from``, ``steering_control_until``,
    ``speed_control_until``) in s, ``initial_speed`` in m/s, ``start`` (distance
    along the path), ``max_lateral_deviation`` and ``road_margin`` in m; unit strings
    accepted. ``max_lateral_deviation``: stop ("left the road at s = ...") when the CG
    is farther from the path; ``road_margin``: distance beyond the lane edge of a road
    map that counts as leaving the road; ``stop_at_path_end``: stop ("end of path")
    when the CG's foot point reaches the path's end. ``wind_speed`` (m/s) and
    ``wind_direction`` (rad, the direction it blows to, ISO 8855 earth axes) are open-loop
    signals as in :class:`vdlab.maneuvers.OpenLoop`; the driver does not own them.
    ``learned_steering``: a table ``(s [m], δ [rad])`` of steering-wheel angles the tracking driver
    (``DriverSettings.lead_time``) adds to its steer at each distance s along the path, what practice runs of
    the course taught it (:mod:`vdlab.driver.practice`); linear between the points, held beyond them.
    """

    path: Any
    speed: Any
    road: Any = None
    driver: DriverSettings = field(default_factory=DriverSettings)
    gear: Any = "auto"
    duration: Any = None
    initial_speed: Any = None
    initial_gear: int | None = None
    name: str = "closed_loop"
    description: str = ""
    steering: Any = None
    throttle: Any = None
    brake: Any = None
    clutch: Any = None
    road_friction: Any = None
    wind_speed: Any = None
    wind_direction: Any = None
    start: Any = 0.0
    hold_steering_from: Any = None
    steering_control_until: Any = None
    speed_control_until: Any = None
    stop_at_path_end: bool = True
    max_lateral_deviation: Any = None
    road_margin: Any = DEFAULT_ROAD_MARGIN
    learned_steering: Any = None
    kind = "closed_loop"

    def __post_init__(self):
        from vdlab.driver.path import PathTable

        p: list[Problem] = []
        table, road = _path_table(self.path, self.road)
        object.__setattr__(self, "path", table)
        object.__setattr__(self, "road", road)
        object.__setattr__(self, "speed", _speed(self.speed))
        if not isinstance(self.driver, DriverSettings):
            p.append(Problem("driver", f"got {self.driver!r}, expected DriverSettings(...)", self.driver))
        gear = self.gear
        if isinstance(gear, str) and gear == "auto":
            pass
        elif isinstance(gear, (int, np.integer)) and not isinstance(gear, bool):
            object.__setattr__(self, "gear", int(gear))
        elif isinstance(gear, (Signal, dict)):
            object.__setattr__(self, "gear", as_signal(gear, "1", "gear"))
        else:
            p.append(Problem("gear", f"got {gear!r}, expected 'auto', a gear number or a gear signal", gear))
        for key in ("steering", "throttle", "brake", "clutch", "road_friction", "wind_speed", "wind_direction"):
            value = getattr(self, key)
            if value is not None:
                unit = {"steering": "rad", "wind_direction": "rad", "wind_speed": "m/s"}.get(key, "1")
                try:
                    object.__setattr__(self, key, as_signal(value, unit, key))
                except InputError as exc:
                    p += exc.problems
        for key in ("duration",):
            object.__setattr__(self, key, _si(key, getattr(self, key), "s", p, allow_none=True))
        for key in ("hold_steering_from", "steering_control_until", "speed_control_until"):
            object.__setattr__(self, key, _si(key, getattr(self, key), "s", p, positive=False, allow_none=True))
        object.__setattr__(self, "max_lateral_deviation",
                           _si("max_lateral_deviation", self.max_lateral_deviation, "m", p, allow_none=True))
        object.__setattr__(self, "road_margin", _si("road_margin", self.road_margin, "m", p, positive=False))
        s0 = _si("start", self.start, "m", p, positive=False)
        if s0 is not None and isinstance(self.path, PathTable) and not 0 <= s0 < self.path.length:
            p.append(Problem("start", f"got {s0:g} m, expected a distance from 0 to the path length "
                             f"{self.path.length:.1f} m", self.start))
        object.__setattr__(self, "start", s0)
        if self.initial_speed is None:
            object.__setattr__(self, "initial_speed", self._target_at_start())
        else:
            v0 = _si("initial_speed", self.initial_speed, "m/s", p, positive=False)
            if v0 is not None and v0 < 0:
                p.append(Problem("initial_speed", f"got {v0:g} m/s, expected at least 0 m/s", v0))
            object.__setattr__(self, "initial_speed", v0)
        if self.initial_gear is None and isinstance(self.gear, int):
            object.__setattr__(self, "initial_gear", self.gear)
        if not isinstance(self.stop_at_path_end, bool):
            p.append(Problem("stop_at_path_end", f"got {self.stop_at_path_end!r}, expected True or False"))
        if self.learned_steering is not None:
            object.__setattr__(self, "learned_steering", _learned_table(self.learned_steering, p))
        if p:
            raise InputError(p, source=self.name)

    # ------------------------------------------------------------------ helpers
    def _target_at_start(self) -> float:
        from vdlab.driver.speed import profile_lookup

        if isinstance(self.speed, Signal):
            return float(np.asarray(self.speed.value(np.array([0.0])))[0])
        sp = self.speed
        pos = (self.start or 0.0) if sp.axis == "distance" else 0.0
        return float(profile_lookup(sp.at, sp.speed, sp.acceleration, pos)[0])

    def with_changes(self, **values) -> "ClosedLoop":
        """A copy with fields replaced (same arguments as the constructor)."""
        return replace(self, **values)

    def _open_loop(self, initial_gear) -> OpenLoop:
        gear = self.gear if isinstance(self.gear, Signal) else None
        return OpenLoop(steering_wheel=self.steering, throttle=self.throttle, brake=self.brake, clutch=self.clutch,
                        gear=gear, road_friction=self.road_friction, wind_speed=self.wind_speed,
                        wind_direction=self.wind_direction, duration=self.duration,
                        initial_speed=self.initial_speed, initial_gear=initial_gear, name=self.name)

    def inputs(self, duration: float, input_dt: float) -> tuple[np.ndarray, float]:
        """The open-loop input table of the channels the driver does not own (see :func:`to_inputs`)."""
        return to_inputs(self._open_loop(self.initial_gear or 1), duration, input_dt)

    def speed_profile(self, duration: float):
        """The speed target as a SpeedProfile (a speed signal is sampled every PROFILE_DT over ``duration``)."""
        from vdlab.driver.speed import speed_profile

        if not isinstance(self.speed, Signal):
            return self.speed
        t = np.arange(0.0, duration + PROFILE_DT, PROFILE_DT)
        v = np.asarray(self.speed.value(t), dtype=float)
        if not np.all(np.isfinite(v)) or v.min() < 0:
            raise InputError([Problem("speed", "the speed signal gives negative or non-finite values")])
        return speed_profile(t, v, axis="time")

    def control_times(self) -> np.ndarray:
        """[2, N_INPUTS]: driver_until and hold_from of each input channel [s]."""
        inf = math.inf
        until = np.full(layout.N_INPUTS, -inf)
        hold = np.full(layout.N_INPUTS, inf)
        steer_until = self.steering_control_until
        if steer_until is None:
            steer_until = -inf if self.steering is not None else inf
        if self.hold_steering_from is not None:
            steer_until = min(steer_until, self.hold_steering_from)
            hold[layout.IN_STEERING_WHEEL] = self.hold_steering_from
        until[layout.IN_STEERING_WHEEL] = steer_until
        pedals = self.speed_control_until
        if pedals is None:
            pedals = -inf if (self.throttle is not None or self.brake is not None) else inf
        until[layout.IN_THROTTLE] = until[layout.IN_BRAKE] = pedals
        until[layout.IN_CLUTCH] = -inf if self.clutch is not None or isinstance(self.gear, Signal) else inf
        until[layout.IN_GEAR] = -inf if isinstance(self.gear, Signal) else inf
        return np.vstack((until, hold))

    def auto_initial_gear(self, vehicle, initial_speed=None) -> int | None:
        """With the automatic gearbox and no initial gear: the gear the gearbox holds at the start.

        The highest gear that can carry the road load at the initial speed (on the start's grade) and
        whose engine speed lies between the shift lines at the pedal it needs there, θ ≈ road load /
        full-load tractive force (Wong §3.1); first gear when none does. None when the gear is not
        automatic or is given.
        """
        from vdlab.analysis.performance import driving_resistance, tractive_force, wheel_radius
        from vdlab.driver.gear import gear_params

        if self.gear != "auto" or self.initial_gear is not None:
            return None
        try:
            v = to_si(initial_speed, "m/s") if initial_speed is not None else float(self.initial_speed)
        except UnitError:
            return None  # check_execution reports it
        grade = 0.0
        if self.road is not None:
            s0 = float(to_si(self.start, "m")) if not isinstance(self.start, (int, float)) else float(self.start)
            grade = float(np.interp(s0, self.road.column("s"), self.road.column("grade")))
        gp = gear_params(vehicle)
        load = float(driving_resistance(vehicle, v, grade))
        best = 1
        for k, ratio in enumerate(gear_ratios(vehicle), start=1):
            we = v / wheel_radius(vehicle) * ratio * final_drive_ratio(vehicle)  # engine speed ω_e = v i / R
            if we > max_shaft_speed(vehicle):
                continue
            full = float(tractive_force(vehicle, k, v))
            if full < load:
                continue
            theta = min(max(load / full, 0.0), 1.0) if full > 0.0 else 1.0
            up = gp.upshift_light_speed + (gp.upshift_speed - gp.upshift_light_speed) * theta  # shift map
            down = gp.downshift_coast_speed + (gp.downshift_speed - gp.downshift_coast_speed) * theta
            if down < we < up:
                best = k
        return best

    # ------------------------------------------------------------------ the run
    def setup(self, vehicle, model, ex: dict) -> ClosedLoopSetup:
        """Check against ``vehicle`` and build the arrays of the run (called by :func:`vdlab.simulate`)."""
        from vdlab.analysis.performance import wheel_radius
        from vdlab.driver.gear import clutch_pedal_law, gear_params, gear_state
        from vdlab.model.contact import pack_road
        from vdlab.model.pack import P_BRAKE_CAPACITY, P_IDLE_SPEED, P_WHEEL_INERTIA
        from vdlab.sim import loop as L

        duration, dt = ex["duration"], ex["dt"]
        v0, g0 = ex["initial_speed"], ex["initial_gear"]
        prof = self.speed_profile(duration)
        check_reachable(vehicle, prof, self.road)
        d = vehicle.data
        n_gears = len(gear_ratios(vehicle))
        gp = gear_params(vehicle)
        control = self.control_times()
        owns_gear = control[0, layout.IN_GEAR] > 0
        if owns_gear:
            g0 = self.gear if isinstance(self.gear, int) else g0
            gear_state(g0 if g0 is not None else 0, n_gears)  # InputError unless a forward gear 1..n
        K_us = _understeer(vehicle)
        drv = np.zeros(L.N_DRIVER)
        st = self.driver
        drv[L.D_ACTIVE] = 1.0
        drv[L.D_PREVIEW_TIME], drv[L.D_MIN_PREVIEW], drv[L.D_TAU] = st.preview_time, st.min_preview, st.tau
        drv[L.D_GAIN] = st.gain if st.gain is not None else 0.0
        drv[L.D_STEERING_RATIO], drv[L.D_WHEELBASE] = d.steering.ratio, d.general.wheelbase
        drv[L.D_UNDERSTEER] = K_us
        drv[L.D_MAX_ANGLE], drv[L.D_MAX_RATE] = d.steering.max_steering_wheel_angle, st.max_rate
        drv[L.D_COURSE] = 1.0 if st.heading == "course" else 0.0
        drv[L.D_SPEED_TIME] = st.speed_time
        drv[L.D_SPEED_INTEGRAL_TIME] = st.speed_integral_time or 0.0
        drv[L.D_DEAD_BAND] = st.dead_band
        drv[L.D_LATERAL_LIMIT], drv[L.D_SLIP_LIMIT] = _driver_limits(vehicle, st)
        drv[L.D_CG_TO_FRONT] = d.general.cg_to_front_axle
        drv[L.D_LEAD_TIME], drv[L.D_WINDOW_TIME] = st.lead_time or 0.0, st.window_time
        drv[L.D_SPEED_AXIS] = prof.axis_code
        drv[L.D_GEAR_AUTO] = 1.0 if self.gear == "auto" else 0.0
        drv[L.D_FIXED_GEAR] = float(self.gear) if isinstance(self.gear, int) else 0.0
        (drv[L.D_N_GEARS], drv[L.D_UPSHIFT], drv[L.D_DOWNSHIFT], drv[L.D_UPSHIFT_LIGHT], drv[L.D_DOWNSHIFT_COAST],
         drv[L.D_SHIFT_TIME], drv[L.D_CLUTCH_OPEN], drv[L.D_CLUTCH_FULL], drv[L.D_STOP_SPEED]) = gp.packed()
        drv[L.D_WHEEL_RADIUS] = wheel_radius(vehicle)
        drv[L.D_BRAKE_MAX] = float(np.sum(model.P[P_BRAKE_CAPACITY:P_BRAKE_CAPACITY + 4]))
        drv[L.D_SPIN_INERTIA] = float(np.sum(model.P[P_WHEEL_INERTIA:P_WHEEL_INERTIA + 4]))
        path = self.path
        drv[L.D_PATH_DS], drv[L.D_PATH_LENGTH] = path.ds, path.length
        drv[L.D_STOP_AT_END] = 1.0 if self.stop_at_path_end else 0.0
        drv[L.D_MAX_DEVIATION] = self.max_lateral_deviation if self.max_lateral_deviation is not None else math.inf
        drv[L.D_ROAD_CHECK] = 1.0 if self.road is not None else 0.0
        drv[L.D_ROAD_MARGIN] = self.road_margin
        gs = gear_state(g0, n_gears) if owns_gear else gear_state(1, n_gears)
        s0 = self.start
        hint = float(min(int(s0 / path.ds), path.s.size - 2))
        learned = (np.zeros(path.s.size) if self.learned_steering is None
                   else np.interp(path.s, *self.learned_steering))
        arrays = L.DriverArrays(drv, np.vstack((path.x, path.y, path.heading, path.curvature, learned)),
                                np.vstack((prof.at, prof.speed, prof.acceleration)), control, gs, hint)
        position = (float(np.interp(s0, path.s, path.x)), float(np.interp(s0, path.s, path.y)),
                    float(np.interp(s0, path.s, path.heading)))
        from vdlab.sim.integrators import input_step  # a sample at every stage time of the method

        table, input_dt = to_inputs(self._open_loop(g0 if g0 is not None else 1), duration,
                                    input_step(ex["method"], dt))
        u0 = table[:layout.N_INPUTS, 0].copy()  # the inputs (not the new-piece row)
        if control[0, layout.IN_STEERING_WHEEL] > 0:
            # steady-state steering of the linear single-track model on the start curvature (Wong §5.1)
            kappa = float(np.interp(s0, path.s, path.curvature))
            u0[layout.IN_STEERING_WHEEL] = d.steering.ratio * (d.general.wheelbase + K_us * v0 * v0) * kappa
        if control[0, layout.IN_THROTTLE] > 0:
            u0[layout.IN_THROTTLE] = u0[layout.IN_BRAKE] = 0.0
        if owns_gear:
            u0[layout.IN_GEAR] = g0
        if control[0, layout.IN_CLUTCH] > 0:
            ratio = gear_ratios(vehicle)[max(int(u0[layout.IN_GEAR]), 1) - 1] * final_drive_ratio(vehicle)
            we = max(v0 / drv[L.D_WHEEL_RADIUS] * ratio, float(model.P[P_IDLE_SPEED]))  # wheels through the gear
            u0[layout.IN_CLUTCH] = clutch_pedal_law(we, gp.clutch_open_speed, gp.clutch_full_speed)
        return ClosedLoopSetup(table, input_dt, pack_road(self.road), arrays, position, u0)


def _learned_table(table, problems):
    """The (s, δ) arrays of ``learned_steering``: finite, of one length ≥ 2, s increasing; None after a Problem."""
    try:
        s, delta = (np.asarray(a, dtype=float) for a in table)
    except (TypeError, ValueError):
        problems.append(Problem("learned_steering", "expected a pair of arrays (s in m, steering-wheel angle in "
                                "rad)", None))
        return None
    if s.ndim != 1 or s.shape != delta.shape or s.size < 2:
        problems.append(Problem("learned_steering", f"got arrays of shapes {s.shape} and {delta.shape}, expected "
                                "two 1-D arrays of one length of at least 2", None))
    elif not (np.all(np.isfinite(s)) and np.all(np.isfinite(delta))):
        problems.append(Problem("learned_steering", "expected finite distances and angles, got nan or inf", None))
    elif np.any(np.diff(s) <= 0):
        problems.append(Problem("learned_steering", "expected distances s increasing along the path", None))
    else:
        return s, delta
    return None


def _driver_limits(vehicle, settings) -> tuple[float, float]:
    """(a_lim [m/s²], α_peak [rad]) of the driver's limits, 0 where off; "tires": from the vehicle's tires."""
    lateral, slip = settings.lateral_limit, settings.slip_limit
    if TIRES in (lateral, slip):
        from vdlab.analysis.tire_theory import axle_tires
        from vdlab.params.derived import G

        front, rear = axle_tires(vehicle)
        lateral = min(front.mu_y, rear.mu_y) * G if lateral == TIRES else lateral  # a_y ≤ μ_y g
        slip = front.alpha_peak if slip == TIRES else slip
    return float(lateral or 0.0), float(slip or 0.0)


def _understeer(vehicle) -> float:
    """Understeer gradient of the linear single-track model [rad/(m/s²)] (0 when it cannot be derived)."""
    from vdlab.analysis.lateral import bicycle_model, understeer_gradient

    try:
        return float(understeer_gradient(bicycle_model(vehicle)))
    except InputError:
        return 0.0


def check_reachable(vehicle, profile, road=None) -> None:
    """InputError naming the first profile point the vehicle cannot follow (a quick estimate).

    Acceleration: the best gear's tractive force less the road load (Wong §3.1, §3.3,
    :mod:`vdlab.analysis.performance`) over the equivalent mass λ m, bounded by the driven
    axle's adhesion; deceleration: at most μ g (all wheels braked) plus the road load.
    μ is the smallest friction of the road map (1 without one), the grade its steepest.
    Speeds above the top speed are refused too. A 5 % margin covers the estimate.
    """
    from vdlab.analysis import performance as perf
    from vdlab.params.derived import G

    d = vehicle.data
    m = d.general.mass
    mu, grade = 1.0, 0.0
    if road is not None:
        mu = float(min(road.column("friction_left").min(), road.column("friction_right").min()))
        grade = float(np.max(np.abs(road.column("grade"))))
    unit = "m" if profile.axis == "distance" else "s"
    n = len(gear_ratios(vehicle))
    v_max = float(np.max(profile.speed))
    # top speed: some gear's tractive force still exceeds the level road load at the highest target
    # (cheap test first; the full top-speed search only for the message)
    load = float(perf.driving_resistance(vehicle, v_max))
    forces = [float(np.nan_to_num(perf.tractive_force(vehicle, g, v_max), nan=-math.inf)) for g in range(1, n + 1)]
    if v_max > 0 and max(forces) < load:
        v_top = perf.max_speed(vehicle).speed
        for k, v in enumerate(profile.speed):
            if v <= v_top * 1.001:
                continue
            raise InputError([Problem(f"speed[{k}]", f"the profile asks for {v * 3.6:.1f} km/h at {profile.axis} "
                                      f"{profile.at[k]:g} {unit}, above the vehicle's top speed "
                                      f"{v_top * 3.6:.1f} km/h", float(v))])
    adhesion = perf.adhesion_limit(vehicle, max(mu, 1e-6))
    for k in range(profile.at.size - 1):
        a = float(profile.acceleration[k])
        v = float(max(profile.speed[k], profile.speed[k + 1]))
        resist = float(perf.driving_resistance(vehicle, v, grade if a > 0 else 0.0))
        if a > 0:
            best = -math.inf
            for gear in range(1, n + 1):
                lo, hi = perf.gear_speed_range(vehicle, gear)
                if v > hi:
                    continue
                ft = float(np.nan_to_num(perf.tractive_force(vehicle, gear, max(v, lo)), nan=-math.inf))
                best = max(best, (min(ft, adhesion) - resist) / (perf.rotating_mass_factor(vehicle, gear) * m))
            limit = best
            word = "the engine and the driven wheels' adhesion give"
        else:
            limit = mu * G + resist / m
            word = "braking on all wheels gives"
        if abs(a) > 1.05 * limit:
            raise InputError([Problem(
                f"speed[{k + 1}]", f"the profile asks for {a:+.2f} m/s² from {profile.speed[k] * 3.6:.1f} to "
                f"{profile.speed[k + 1] * 3.6:.1f} km/h ({profile.axis} {profile.at[k]:g} to "
                f"{profile.at[k + 1]:g} {unit}); {word} at most {limit:.2f} m/s²", a)])
