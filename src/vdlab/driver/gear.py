"""Automatic gear control of the closed-loop driver, with launch from standstill.

A shift-point automatic as a transmission control unit (TCU) runs it, on the
engine speed each gear would have at the current vehicle speed,
``omega_k = v i_k i_0 / R`` (the gearbox output speed times the ratio), not
on the engine speed itself, which a shift's open clutch or a launch's
slipping clutch makes meaningless for the choice of gear:

* **Shift lines against the accelerator pedal** theta (a TCU's shift map;
  Naunheimer et al., *Automotive Transmissions*, 2nd ed., §9.3): up-shift
  above ``up(theta) = up_light + (up_full - up_light) theta``, down-shift
  below ``down(theta) = down_coast + (down_full - down_coast) theta``. At full
  throttle the gears are used to the power peak; lifting off or braking, the
  engine is let down to just above the clutch's engagement speed.
* **Limits after the shift**: a down-shift is taken only when the lower gear's
  engine speed stays below the up-shift line (no immediate up-shift, no
  over-rev), an up-shift only when the higher gear's stays above the
  down-shift line (hysteresis; :func:`gear_params` checks the lines leave
  room for both).
* **No down-shift while the driven wheels slip** in braking (their speed more
  than ``BRAKING_SLIP_INHIBIT`` below the vehicle's: ABS or locking), as
  engine braking in a lower gear would lock them further.
* A shift lasts ``shift_time``: the clutch is open (pedal 1) and the
  throttle is cut; the new gear is selected at the start, and no other
  shift is decided until the shift ends ("holds gear").
* **Launch and anti-stall clutch law** (in every gear): the clutch pedal is a
  function of engine speed, like a centrifugal clutch,

  .. math::

      p_{clutch} = \\mathrm{clip}\\Big(\\frac{\\omega_{full} - \\omega_e}{\\omega_{full} - \\omega_{open}}, 0, 1\\Big)

  fully open at or below ``clutch_open_speed`` (above idle) and fully
  engaged at or above ``clutch_full_speed``. From standstill the engine revs
  up on the throttle, the clutch closes progressively and the vehicle moves
  off in first gear; the engine is held above ``clutch_open_speed`` (> idle)
  because the clutch can only load it above that speed. Braking to a stop
  opens the clutch the same way, so the engine never stalls.
* Below ``stop_speed`` (vehicle speed) the gearbox returns to first gear.

Discrete state (a float64 array of ``GS_N`` values, updated once per step,
not per integration stage)::

    GS_GEAR         engaged gear 1..n (as a float)
    GS_TIMER        time left in the current shift [s] (0 = not shifting)
    GS_TARGET       gear being shifted to (= GS_GEAR when not shifting)
    GS_LAST_SHIFT   time at which the last shift started [s] (-1: none yet)
    GS_FROM         gear engaged before the current shift

Output array (``GO_N`` values): ``GO_GEAR`` gear for the input table,
``GO_CLUTCH`` clutch pedal [0..1] (1 = open), ``GO_THROTTLE`` throttle after
the shift cut [0..1], ``GO_BLIP`` the throttle of a down-shift's rev-matching
blip [0..1].

Rev matching. With the clutch open during a down-shift the engine would idle
down while the lower gear needs it faster; closing the clutch would then spin
the engine up through the gears (in first gear its inertia weighs as about a
quarter of the car) and jerk the car. As automatic transmissions and
rev-matching manual boxes do, the engine is blipped to the new gear's speed
during the shift, ``blip = clip((omega_k - omega_e) / (BLIP_BAND omega_k), 0, 1)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vdlab.checks import check_positive
from vdlab.errors import InputError, Problem
from vdlab.jit import jit

__all__ = ["GS_GEAR", "GS_TIMER", "GS_TARGET", "GS_LAST_SHIFT", "GS_FROM", "GS_N", "GO_GEAR", "GO_CLUTCH",
           "GO_THROTTLE", "GO_BLIP", "BLIP_BAND", "GO_N", "GearParams", "gear_params", "gear_state", "gear_control", "clutch_pedal_law",
           "BRAKING_SLIP_INHIBIT"]

BRAKING_SLIP_INHIBIT = 0.1  # braking slip of the driven wheels above which no down-shift is taken

GS_GEAR, GS_TIMER, GS_TARGET, GS_LAST_SHIFT, GS_FROM, GS_N = 0, 1, 2, 3, 4, 5
GO_GEAR, GO_CLUTCH, GO_THROTTLE, GO_BLIP, GO_N = 0, 1, 2, 3, 4
BLIP_BAND = 0.1  # fraction of the new gear's speed over which the rev-matching blip closes


@dataclass(frozen=True)
class GearParams:
    """Shift parameters (SI): n_gears; the full-throttle lines upshift_speed, downshift_speed and the
    closed-throttle lines upshift_light_speed, downshift_coast_speed [rad/s]; shift_time [s];
    clutch_open_speed, clutch_full_speed [rad/s]; stop_speed [m/s]."""

    n_gears: int
    upshift_speed: float
    downshift_speed: float
    shift_time: float
    clutch_open_speed: float
    clutch_full_speed: float
    stop_speed: float
    upshift_light_speed: float
    downshift_coast_speed: float

    def packed(self) -> tuple:
        """The parameters in :func:`gear_control`'s order, as floats."""
        return (float(self.n_gears), self.upshift_speed, self.downshift_speed, self.upshift_light_speed,
                self.downshift_coast_speed, self.shift_time, self.clutch_open_speed, self.clutch_full_speed,
                self.stop_speed)


def gear_params(vehicle=None, *, gear_ratios=None, idle_speed=None, max_power_speed=None, upshift_speed=None,
                downshift_speed=None, shift_time=0.3, clutch_open_speed=None, clutch_full_speed=None,
                stop_speed=1.0, upshift_light_speed=None, downshift_coast_speed=None) -> GearParams:
    """Shift parameters with defaults from the vehicle.

    Defaults (design choices): at full throttle up-shift at 95 % of the
    max-power speed and down-shift at 80 % of the up-shift speed times the
    smallest ratio step; at closed throttle down-shift at 1.15 × the clutch's
    full-engagement speed and up-shift at 1.25 × that over the smallest ratio
    step (so that an up-shift lands above the down-shift line); clutch open at
    1.2 × idle, fully closed at 1.8 × idle (capped at 90 % of the full-throttle
    down-shift speed); shift time 0.3 s; back to first below 1 m/s.
    """
    if vehicle is not None:
        from vdlab.params.derived import derive

        from vdlab.params.drivetrain import gear_ratios as ratios_of

        gear_ratios = ratios_of(vehicle) if gear_ratios is None else gear_ratios
        if idle_speed is None and vehicle.data.engine is None:
            # an electric drive has no clutch (its pedal law acts on nothing): a nominal 5 % of the motor's range
            idle_speed = 0.05 * vehicle.data.electric_drive.max_speed
        idle_speed = vehicle.data.engine.idle_speed if idle_speed is None else idle_speed
        if max_power_speed is None and upshift_speed is None:
            max_power_speed = derive(vehicle).max_power_speed
    if gear_ratios is None or idle_speed is None or (upshift_speed is None and max_power_speed is None):
        raise InputError([Problem("gear", "give a vehicle, or gear_ratios, idle_speed and max_power_speed "
                                  "(or upshift_speed)")])
    ratios = np.asarray(gear_ratios, dtype=float)
    step = float(np.min(ratios[1:] / ratios[:-1])) if ratios.size > 1 else 1.0
    up = check_positive("upshift_speed", upshift_speed if upshift_speed is not None else 0.95 * max_power_speed)
    down = check_positive("downshift_speed", downshift_speed if downshift_speed is not None else 0.8 * up * step)
    idle = check_positive("idle_speed", idle_speed)
    c_open = check_positive("clutch_open_speed", clutch_open_speed if clutch_open_speed is not None else 1.2 * idle)
    c_full = check_positive("clutch_full_speed", clutch_full_speed if clutch_full_speed is not None
                            else min(1.8 * idle, 0.9 * down))
    coast = check_positive("downshift_coast_speed", downshift_coast_speed if downshift_coast_speed is not None
                           else min(1.15 * c_full, down))
    light = check_positive("upshift_light_speed", upshift_light_speed if upshift_light_speed is not None
                           else min(max(1.25 * coast / step, coast), up))
    problems = []
    if ratios.size > 1 and coast >= light * step:
        problems.append(Problem("downshift_coast_speed", f"{coast:.1f} rad/s is not below upshift_light_speed × "
                                f"smallest ratio step = {light * step:.1f} rad/s: the gearbox would hunt", coast))
    if not coast <= down:
        problems.append(Problem("downshift_coast_speed", f"{coast:.1f} rad/s is above the full-throttle "
                                f"downshift_speed {down:.1f} rad/s", coast))
    if not light <= up:
        problems.append(Problem("upshift_light_speed", f"{light:.1f} rad/s is above the full-throttle "
                                f"upshift_speed {up:.1f} rad/s", light))
    if ratios.size > 1 and down >= up * step:
        problems.append(Problem("downshift_speed", f"{down:.1f} rad/s is not below upshift_speed × smallest ratio "
                                f"step = {up * step:.1f} rad/s: the gearbox would hunt", down))
    if not idle < c_open < c_full:
        problems.append(Problem("clutch_open_speed", f"need idle ({idle:.1f}) < clutch_open_speed ({c_open:.1f}) "
                                f"< clutch_full_speed ({c_full:.1f}) rad/s", c_open))
    if ratios.size > 1 and c_full >= down:
        problems.append(Problem("clutch_full_speed", f"{c_full:.1f} rad/s must be below downshift_speed "
                                f"{down:.1f} rad/s", c_full))
    if problems:
        raise InputError(problems)
    return GearParams(int(ratios.size), up, down, check_positive("shift_time", shift_time), c_open, c_full,
                      check_positive("stop_speed", stop_speed, allow_zero=True), light, coast)


def gear_state(initial_gear: int, n_gears: int) -> np.ndarray:
    """Fresh discrete state: ``initial_gear`` engaged, not shifting."""
    if not 1 <= int(initial_gear) <= n_gears:
        raise InputError([Problem("initial_gear", f"got {initial_gear!r}, expected 1..{n_gears}", initial_gear)])
    s = np.zeros(GS_N)
    s[GS_GEAR] = s[GS_TARGET] = s[GS_FROM] = float(initial_gear)
    s[GS_LAST_SHIFT] = -1.0
    return s


@jit
def clutch_pedal_law(engine_speed, clutch_open_speed, clutch_full_speed):
    """Clutch pedal [0..1] (1 = open) from engine speed [rad/s]: open below ω_open, closed above ω_full."""
    # linear engagement between the two engine speeds (centrifugal-clutch law)
    p = (clutch_full_speed - engine_speed) / (clutch_full_speed - clutch_open_speed)
    return min(max(p, 0.0), 1.0)


@jit
def gear_control(state, engine_speed, vehicle_speed, speed_per_ratio, ratios, pedal, braking_slip,
                 throttle_request, t, dt, n_gears, upshift_speed, downshift_speed, upshift_light_speed,
                 downshift_coast_speed, shift_time, clutch_open_speed, clutch_full_speed, stop_speed, out):
    """One step of the automatic gearbox; updates ``state`` (GS_*) and fills ``out`` (GO_*).

    Parameters
    ----------
    state : 1-D float64 array (GS_N,)
        Discrete state, updated in place (call once per step).
    engine_speed : float
        ω_e [rad/s] (for the clutch law).
    vehicle_speed : float
        v [m/s].
    speed_per_ratio : float
        Engine speed per unit gear ratio at the current vehicle speed, v i_0 / R [rad/s]: gear k
        would run the engine at ``ratios[k-1] * speed_per_ratio``.
    ratios : 1-D float64 array (n,)
        Gear ratios i_1..i_n.
    pedal : float
        Accelerator pedal [0..1] for the shift lines (the driver's last value).
    braking_slip : float
        Braking slip of the driven wheels, 1 - ω R / v [-] (0 when rolling).
    throttle_request : float
        Throttle passed through when not shifting [0..1].
    t, dt : float
        Time at the start of the step and step length [s].
    n_gears : float
        Number of forward gears.
    upshift_speed, downshift_speed : float
        Full-throttle shift lines [rad/s].
    upshift_light_speed, downshift_coast_speed : float
        Closed-throttle shift lines [rad/s].
    shift_time : float
        Duration of a shift (clutch open, throttle cut) [s].
    clutch_open_speed, clutch_full_speed : float
        Clutch-pedal law engine speeds [rad/s].
    stop_speed : float
        Below this vehicle speed first gear is selected [m/s].
    out : 1-D float64 array (GO_N,)
        Gear, clutch pedal, throttle.
    """
    gear = state[GS_GEAR]
    if state[GS_TIMER] > 0.0:
        state[GS_TIMER] = max(state[GS_TIMER] - dt, 0.0)
    else:
        theta = min(max(pedal, 0.0), 1.0)
        up = upshift_light_speed + (upshift_speed - upshift_light_speed) * theta  # shift map: lines vs pedal
        down = downshift_coast_speed + (downshift_speed - downshift_coast_speed) * theta
        k = int(gear)
        here = ratios[k - 1] * speed_per_ratio  # engine speed of the engaged gear with the clutch closed
        new = gear
        if abs(vehicle_speed) < stop_speed and gear > 1.0:
            new = 1.0
        elif here > up and k < n_gears and ratios[k] * speed_per_ratio > down:
            new = gear + 1.0
        elif here < down and k > 1 and abs(vehicle_speed) >= stop_speed and \
                ratios[k - 2] * speed_per_ratio < up and braking_slip < BRAKING_SLIP_INHIBIT:
            new = gear - 1.0
        if new != gear:
            state[GS_FROM] = gear
            state[GS_TARGET] = new
            state[GS_GEAR] = new
            state[GS_TIMER] = shift_time
            state[GS_LAST_SHIFT] = t
    out[GO_GEAR] = state[GS_GEAR]
    out[GO_BLIP] = 0.0
    if state[GS_TIMER] > 0.0:
        out[GO_CLUTCH] = 1.0
        out[GO_THROTTLE] = 0.0
        if state[GS_GEAR] < state[GS_FROM]:  # down-shift: blip the engine to the new gear's speed
            target = ratios[int(state[GS_GEAR]) - 1] * speed_per_ratio
            if target > 0.0:
                out[GO_BLIP] = min(max((target - engine_speed) / (BLIP_BAND * target), 0.0), 1.0)
    else:
        out[GO_CLUTCH] = clutch_pedal_law(engine_speed, clutch_open_speed, clutch_full_speed)
        out[GO_THROTTLE] = min(max(throttle_request, 0.0), 1.0)
