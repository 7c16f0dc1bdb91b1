"""The state vector of the 14-DOF vehicle model: one named index map.

Layout (all SI, ISO 8855 axes; wheel order FL, FR, RL, RR)::

    X_X, X_Y, X_Z          position of the sprung-mass CG in earth axes [m]
    X_ROLL, X_PITCH, X_YAW Euler angles z-y'-x'' (yaw, then pitch, then roll) [rad]
    X_U, X_V, X_W          velocity of the sprung-mass CG in body axes [m/s]
    X_P, X_Q, X_R          angular velocity of the sprung mass in body axes [rad/s]
    X_ZU + w               wheel-centre travel along the body z axis relative to the
                           design (static) position, positive in bump [m]
    X_ZU_DOT + w           its rate [m/s]
    X_OMEGA + w            wheel spin speed, positive rolling forward [rad/s]
    X_TIRE_U + w           longitudinal tire deflection state u (transient slip) [m]
    X_TIRE_V + w           lateral tire deflection state v (transient slip) [m]
    X_ENGINE_SPEED         engine speed [rad/s]
    X_ABS + w              ABS brake-pressure factor of each wheel [-] (1 = full pressure)
    X_DRIVER_STEER         closed-loop driver: steering-wheel angle δ of the preview model [rad]
    X_DRIVER_SPEED         closed-loop driver: integral action of the speed loop [m/s²]
    X_STATE_OF_CHARGE      battery state of charge of an electric drive [-] (0 without one)
    X_STEERING_PINION      pinion angle of the steering gear, read at the steering wheel (rack travel times
                           the overall ratio over the steering arm) [rad]; moves only when the steering
                           system has dynamics (steer by torque, a compliant column), else it rests at its start
    X_STEERING_PINION_RATE its rate [rad/s]

14 mechanical degrees of freedom (6 sprung, 4 unsprung vertical, 4 wheel spins)
plus 8 tire transient states, the engine speed, 4 ABS factors and 2 driver
states (their rates are zero when no closed-loop driver runs), the battery's state of charge and the
steering gear's pinion angle and rate (steering-wheel and rack inertia, :mod:`vdlab.model.steering_system`).
Python and the compiled kernels share these constants; nothing indexes the
state with a bare number.
"""

from __future__ import annotations

import numpy as np

WHEELS = ("fl", "fr", "rl", "rr")
N_WHEELS = 4
FL, FR, RL, RR = 0, 1, 2, 3

X_X = 0
X_Y = 1
X_Z = 2
X_ROLL = 3
X_PITCH = 4
X_YAW = 5
X_U = 6
X_V = 7
X_W = 8
X_P = 9
X_Q = 10
X_R = 11
X_ZU = 12  # + wheel (4 slots)
X_ZU_DOT = 16  # + wheel
X_OMEGA = 20  # + wheel
X_TIRE_U = 24  # + wheel
X_TIRE_V = 28  # + wheel
X_ENGINE_SPEED = 32
X_ABS = 33  # + wheel
X_DRIVER_STEER = 37
X_DRIVER_SPEED = 38
X_STATE_OF_CHARGE = 39
X_STEERING_PINION = 40
X_STEERING_PINION_RATE = 41
N_STATE = 42

_SCALAR = ("x", "y", "z", "roll", "pitch", "yaw", "u", "v", "w", "p", "q", "r")
_PER_WHEEL = ("zu", "zu_dot", "omega", "tire_u", "tire_v")
STATE_UNITS = {"x": "m", "y": "m", "z": "m", "roll": "rad", "pitch": "rad", "yaw": "rad", "u": "m/s",
               "v": "m/s", "w": "m/s", "p": "rad/s", "q": "rad/s", "r": "rad/s", "zu": "m",
               "zu_dot": "m/s", "omega": "rad/s", "tire_u": "m", "tire_v": "m", "engine_speed": "rad/s",
               "abs": "1", "driver_steering_wheel": "rad", "driver_speed_integral": "m/s^2",
               "state_of_charge": "1", "steering_pinion_angle": "rad", "steering_pinion_rate": "rad/s"}


def _names() -> tuple[str, ...]:
    names = list(_SCALAR)
    for base in _PER_WHEEL:
        names += [f"{base}_{w}" for w in WHEELS]
    names.append("engine_speed")
    names += [f"abs_{w}" for w in WHEELS]
    names += ["driver_steering_wheel", "driver_speed_integral"]
    names.append("state_of_charge")
    names += ["steering_pinion_angle", "steering_pinion_rate"]
    return tuple(names)


STATE_NAMES = _names()
assert len(STATE_NAMES) == N_STATE


def state_index(name: str) -> int:
    """Index of a state by name (``"roll"``, ``"omega_fl"``...); KeyError lists the valid names."""
    try:
        return STATE_NAMES.index(name)
    except ValueError:
        raise KeyError(f"unknown state {name!r}; valid names: {list(STATE_NAMES)}") from None


def state_dict(x: np.ndarray) -> dict[str, float]:
    """The state vector as a name -> value mapping (for display and debugging)."""
    return {n: float(x[i]) for i, n in enumerate(STATE_NAMES)}


def empty_state() -> np.ndarray:
    """A zero state vector of the right length (float64)."""
    return np.zeros(N_STATE)
