"""Path following as a Gymnasium environment: the 14-DOF car, a reference path, an agent at the wheel and pedals.

The agent acts at ``control_rate`` (default 20 Hz); between two actions the
model runs ``1 / (control_rate · dt)`` steps of ``dt`` (default 1 ms) through
:class:`vdlab.sim.stepper.Simulator` with the action held.

Action (``Box(-1, 1, (2,), float32)``):

- ``a[0]``: steering-wheel angle as a fraction of ``max_steering_wheel_angle``
  (default 4 rad, positive left, ISO 8855);
- ``a[1]``: longitudinal pedal: ``a[1] > 0`` is the accelerator at ``a[1]``,
  ``a[1] < 0`` the brake pedal at ``-a[1]`` (1 = the car's full braking torque).

The gear is the one the run starts in (the highest at 2000 rpm or more at the
target speed), the clutch stays engaged.

Observation (``Box(float32)``, 9 values, each divided by the scale named, so that
they are of order one in a normal run):

====  ==========================================================  ==========================
 i     quantity (SI)                                               scale
====  ==========================================================  ==========================
 0     lateral deviation from the path, + left of it [m]          ``max_deviation``
 1     heading error ψ − ψ_path at the foot point [rad]            0.5 rad
 2     speed error (v − v_target) [m/s]                            v_target
 3     yaw rate r [rad/s]                                          1 rad/s
 4     lateral velocity v_y [m/s]                                  5 m/s
 5     steering-wheel angle held now [rad]                         ``max_steering_wheel_angle``
 6-8   path curvature 10, 20 and 30 m ahead of the foot point     0.05 1/m (20 m radius)
       [1/m]
====  ==========================================================  ==========================

The bounds (scaled) are ±1.5 for the deviation and ±π for the heading error
(an episode ends at 1 and at π/2 rad, that is π scaled, before a value passes
them) and ±1000 for the others (nothing a running car reaches).

Reward per action, with Δs the progress of the foot point along the path over
the action's interval Δt:

.. math::

    R = \\frac{\\Delta s}{v_{target}\\,\\Delta t} - \\left(\\frac{e_y}{e_{ref}}\\right)^2
        - \\left(\\frac{v - v_{target}}{v_{target}}\\right)^2

(progress of about 1 per action at the target speed; ``e_ref`` = 0.5 m by
default), and −``crash_penalty`` (default 10) on an action that ends the episode
by failure.

Termination: success when the foot point reaches the path's end; failure when
the deviation exceeds ``max_deviation`` (default 2 m), the heading error exceeds
π/2, or the model stops (rollover, two wheels off the ground, a non-finite
state: :attr:`Simulator.stop_reason`). Truncation: after ``max_episode_time``
[s] (default: twice the path's length at the target speed). ``info`` holds the
time, the arc length, the deviation and the stop reason.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.errors import InputError, Problem

__all__ = ["PathFollowingEnv", "default_path", "OBSERVATION_NAMES"]

OBSERVATION_NAMES = ("lateral_deviation", "heading_error", "speed_error", "yaw_rate", "lateral_velocity",
                     "steering_wheel_angle", "curvature_10m", "curvature_20m", "curvature_30m")
PREVIEW = (10.0, 20.0, 30.0)  # m ahead of the foot point: the curvatures observed
HEADING_SCALE, YAW_RATE_SCALE, LATERAL_VELOCITY_SCALE, CURVATURE_SCALE = 0.5, 1.0, 5.0, 0.05
BIG = 1000.0  # the bound of an observation that no running car reaches (in its scaled units)


def default_path():
    """The path of ``vdlab/PathFollowing-v0``: 20 m straight, a 90° left bend of radius 40 m, 15 m straight,
    a 90° right bend of radius 30 m, 40 m straight (from the origin along x)."""
    from vdlab.driver.path import path_from_curvature

    return path_from_curvature([20.0, 0.5 * math.pi * 40.0, 15.0, 0.5 * math.pi * 30.0, 40.0],
                               [0.0, 1 / 40.0, 0.0, -1 / 30.0, 0.0], spacing=0.25)


def _gym():
    try:
        import gymnasium
    except ImportError:  # pragma: no cover - the extra is not installed
        raise InputError([Problem("gymnasium", "the Gymnasium environments need the package gymnasium: "
                                  "pip install 'vdlab[gym]'")]) from None
    return gymnasium


class PathFollowingEnv(_gym().Env):
    """Follow ``path`` at ``target_speed`` with the 14-DOF model (module docstring: spaces, reward, ends).

    Parameters: vehicle (Vehicle, library name or file; default the compact hatchback), path
    (:class:`vdlab.driver.PathTable`, default :func:`default_path`), target_speed [m/s] (default 15),
    control_rate [Hz] (default 20), dt [s] (default 1 ms), max_steering_wheel_angle [rad] (default 4),
    max_deviation [m] (default 2), deviation_scale e_ref [m] (default 0.5), crash_penalty (default 10),
    start_offset [m]: the start's lateral offset from the path is drawn uniformly in ±start_offset
    (default 0.3; seeded by ``reset(seed=...)``), max_episode_time [s].
    """

    metadata = {"render_modes": []}

    def __init__(self, vehicle="compact_hatchback", path=None, target_speed=15.0, control_rate=20.0, dt=1e-3,
                 max_steering_wheel_angle=4.0, max_deviation=2.0, deviation_scale=0.5, crash_penalty=10.0,
                 start_offset=0.3, max_episode_time=None, render_mode=None):
        gym = _gym()
        from vdlab.driver.path import PathTable
        from vdlab.sim.simulate import choose_gear
        from vdlab.sim.stepper import Simulator

        problems = []
        for name, value in (("target_speed", target_speed), ("control_rate", control_rate),
                            ("max_steering_wheel_angle", max_steering_wheel_angle), ("max_deviation", max_deviation),
                            ("deviation_scale", deviation_scale),
                            *((("max_episode_time", max_episode_time),) if max_episode_time is not None else ())):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0 \
                    or not math.isfinite(value):
                problems.append(Problem(name, f"got {value!r}, expected a finite number > 0", value))
        for name, value in (("crash_penalty", crash_penalty), ("start_offset", start_offset)):
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < math.inf:
                problems.append(Problem(name, f"got {value!r}, expected a finite number >= 0", value))
        if path is not None and not isinstance(path, PathTable):
            problems.append(Problem("path", f"got {type(path).__name__}, expected a vdlab.driver.PathTable "
                                    "(path_from_points, path_from_curvature)", None))
        if render_mode is not None:
            problems.append(Problem("render_mode", f"got {render_mode!r}, expected None (no rendering)", render_mode))
        if problems:
            raise InputError(problems, source="PathFollowingEnv")
        self.path = default_path() if path is None else path
        self.sim = Simulator(vehicle, dt=dt)
        dt = self.sim.dt
        self.steps_per_action = max(1, int(round(1.0 / (control_rate * dt))))
        if abs(self.steps_per_action * control_rate * dt - 1.0) > 1e-6:
            raise InputError([Problem("control_rate", f"got {control_rate:g} Hz, expected a divisor of the step "
                                      f"rate 1/dt = {1 / dt:g} Hz", control_rate)], source="PathFollowingEnv")
        self.action_period = self.steps_per_action * dt
        self.target_speed = float(target_speed)
        self.max_steer = float(max_steering_wheel_angle)
        self.max_deviation = float(max_deviation)
        self.deviation_scale = float(deviation_scale)
        self.crash_penalty = float(crash_penalty)
        self.start_offset = float(start_offset)
        self.max_episode_time = 2.0 * self.path.length / self.target_speed if max_episode_time is None \
            else float(max_episode_time)
        self.gear = choose_gear(self.sim.vehicle, self.target_speed)
        self.render_mode = None
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        high = np.full(len(OBSERVATION_NAMES), BIG, dtype=np.float32)
        high[0] = 1.5  # the deviation ends the episode at 1
        high[1] = math.pi  # the heading error ends it at π/2 (scaled: π)
        self.observation_space = gym.spaces.Box(-high, high, dtype=np.float32)
        self._arrays = self.path.arrays()[:4] + (float(self.path.ds),)
        self._index = [self.sim.state_names.index(n) for n in ("x", "y", "yaw", "u", "v", "r")]
        self._hint = 0.0
        self._s = 0.0

    # -- the path -------------------------------------------------------
    def _foot(self, x, y, psi):
        """(heading error [rad], deviation [m], arc length [m]) of the CG on the path."""
        from vdlab.driver.path import path_preview

        psi1, dev, s, _s_prev, hint = path_preview(*self._arrays, x, y, psi, 0.0, self._hint)
        self._hint = hint
        return (psi - psi1 + math.pi) % (2.0 * math.pi) - math.pi, dev, s

    def _observe(self):
        x, y, psi, u, v, r = (float(c) for c in self.sim.state_vector[self._index])
        heading_error, dev, s = self._foot(x, y, psi)
        speed = math.hypot(u, v)
        curv = np.interp(s + np.array(PREVIEW), self.path.s, self.path.curvature)
        obs = np.array([dev / self.max_deviation, heading_error / HEADING_SCALE,
                        (speed - self.target_speed) / self.target_speed, r / YAW_RATE_SCALE,
                        v / LATERAL_VELOCITY_SCALE, self.sim.inputs["steering_wheel_angle"] / self.max_steer,
                        *(curv / CURVATURE_SCALE)], dtype=np.float64)
        self._last = {"deviation": dev, "heading_error": heading_error, "s": s, "speed": speed, "pose": (x, y, psi)}
        bound = self.observation_space.high.astype(np.float64)
        return np.clip(obs, -bound, bound).astype(np.float32)

    # -- Gymnasium API --------------------------------------------------
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        offset = float(self.np_random.uniform(-self.start_offset, self.start_offset)) if self.start_offset else 0.0
        p = self.path
        x0, y0, psi0 = float(p.x[0]), float(p.y[0]), float(p.heading[0])
        self.sim.reset(self.target_speed, self.gear,
                       state={"x": x0 - offset * math.sin(psi0), "y": y0 + offset * math.cos(psi0), "yaw": psi0})
        self._hint = 0.0
        obs = self._observe()
        self._s = self._last["s"]
        return obs, self._info()

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,) or not np.all(np.isfinite(a)):
            raise InputError([Problem("action", f"got {action!r}, expected 2 finite values in [-1, 1]", None)],
                             source=type(self).__name__)
        a = np.clip(a, -1.0, 1.0)
        pedal = float(a[1])
        # an action is held until the next: the inputs jump at each, and the model's multistep method starts
        # afresh there (two Heun steps in the action's 50)
        self.sim.step({"steering_wheel_angle": float(a[0]) * self.max_steer, "throttle": max(pedal, 0.0),
                       "brake_pedal": max(-pedal, 0.0)}, self.steps_per_action, new_piece=True)
        obs = self._observe()
        info = self._info()
        s_before, self._s = self._s, self._last["s"]
        dev, speed = self._last["deviation"], self._last["speed"]
        reward = (self._s - s_before) / (self.target_speed * self.action_period) \
            - (dev / self.deviation_scale) ** 2 - ((speed - self.target_speed) / self.target_speed) ** 2
        failed = self.sim.stop_reason is not None or abs(dev) > self.max_deviation \
            or abs(self._last["heading_error"]) > 0.5 * math.pi or self._failed()
        done = failed or self._s >= self.path.length - 1e-9
        if failed:
            reward -= self.crash_penalty
        truncated = not done and self.sim.t >= self.max_episode_time - 1e-9
        info["success"] = done and not failed
        return obs, float(reward), bool(done), bool(truncated), info

    def _failed(self) -> bool:
        """A further reason to end in failure (a task's own rule; none here)."""
        return False

    def _info(self) -> dict:
        return {"time": self.sim.t, "s": self._last["s"], "deviation": self._last["deviation"],
                "stop_reason": self.sim.stop_reason}
