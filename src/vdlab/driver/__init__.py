"""Closed-loop driver models: path following, speed control, automatic gears.

=============  ===============================================================
module         what it holds
=============  ===============================================================
``path``       path tables uniform in arc length; compiled preview look-up
``steering``   predictive (preview-point) steering driver, τ dδ/dt + δ = -K_d[...]
``speed``      target-speed tables; tire force needed → accelerator or brake
``gear``       automatic up/down-shifts with shift time; launch clutch law
``corridor``   the line through a corridor of gates: least peak curvature, widest
``tracking``   tracking law at the limit: curvature ahead + error feedback
``limits``     the friction limits: lateral acceleration and front slip
=============  ===============================================================

Every compiled kernel takes flat SI floats and float64 arrays, so the
compiled run loop calls them directly; the Python helpers build their
tables and parameter records. Each module's docstring says how the loop
calls its kernels.
"""

from vdlab.driver.corridor import least_curvature_line, widest_line
from vdlab.driver.gear import GearParams, clutch_pedal_law, gear_control, gear_params, gear_state
from vdlab.driver.limits import curvature_window, limited_steering_rate, slip_window
from vdlab.driver.path import PathTable, path_from_centreline, path_from_curvature, path_from_points, path_preview
from vdlab.driver.speed import SpeedProfile, profile_lookup, speed_control, speed_profile, throttle_for_torque
from vdlab.driver.steering import (SteeringDriver, limit_steering_rate, preview_distance, steering_driver,
                                   steering_gain, steering_rate)

__all__ = ["PathTable", "path_from_points", "path_from_centreline", "path_from_curvature", "path_preview",
           "SteeringDriver", "steering_driver", "preview_distance", "steering_gain", "steering_rate",
           "limit_steering_rate", "SpeedProfile", "speed_profile", "profile_lookup", "speed_control",
           "throttle_for_torque", "GearParams", "gear_params", "gear_state", "gear_control", "clutch_pedal_law",
           "least_curvature_line", "widest_line", "curvature_window", "slip_window", "limited_steering_rate",
           "heading_at", "window_curvature", "tracking_curvature", "tracking_steering_rate"]
