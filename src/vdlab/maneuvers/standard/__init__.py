"""Standard maneuvers: ISO and regulatory tests where the user gives only characteristic values.

One module per family; each maneuver is declared once (standard, characteristic
values with units, defaults and status tags, metrics) and registered in the
catalogue of :mod:`vdlab.maneuvers`:

=================  ==========================================================================
module             maneuvers
=================  ==========================================================================
``steady_state``   ISO 4138: constant_radius, constant_steering_angle, constant_speed_circle
``lane_change``    ISO 3888-1 double_lane_change, ISO 3888-2 obstacle_avoidance (speed search)
``transient``      ISO 7401: step_steer_response, sine_steer_response, swept_sine, pulse_steer
``braking``        stopping_distance (ISO 21994), braking_in_turn (ISO 7975)
``split_mu``       split_mu_braking (ISO 14512 / UN R13-H), split_mu_acceleration (launch); both with
                   ``compare_controls`` (:mod:`~vdlab.maneuvers.standard.controls`: a control on and off)
``power_off``      power_off_in_turn (ISO 9816)
``longitudinal``   acceleration_0_100, elasticity, max_speed, gradeability, coast_down_test
``esc``            slowly_increasing_steer, sine_with_dwell (FMVSS 126 / UN R140), fishhook
``crosswind``      ISO 12021: crosswind_sensitivity (wind generator, open loop)
=================  ==========================================================================

>>> from vdlab.maneuvers.standard import run
>>> r = run("step_steer_response", "compact_hatchback", speed="80 km/h")  # doctest: +SKIP
>>> r.metrics["yaw_rate_gain"]  # doctest: +SKIP
"""

from vdlab.maneuvers.standard import (braking, crosswind, esc, lane_change, longitudinal,  # noqa: F401
                                      power_off, split_mu, steady_state, transient)
from vdlab.maneuvers.standard.common import StandardManeuver, run

__all__ = ["StandardManeuver", "run", "names"]


def names() -> list[str]:
    """Names of the standard maneuvers in the catalogue."""
    from vdlab.maneuvers import describe

    return [e.name for e in describe() if e.kind == "standard"]
