"""The driver inputs the compiled run loop reads, and their layout.

Python turns a maneuver into a table of inputs sampled on a uniform time
grid (``inputs[IN_x, k]`` at ``t = k * input_dt``); the compiled loop
interpolates it linearly at every integration stage (the gear is held, not
interpolated). Closed-loop driver models (see ``vdlab.driver``) overwrite
these values inside the loop.
"""

from __future__ import annotations

IN_STEERING_WHEEL = 0  # steering-wheel angle δ_H [rad], positive for a left turn (ISO 8855)
IN_THROTTLE = 1  # accelerator pedal position [0..1]
IN_BRAKE = 2  # brake pedal position [0..1] (1 = the vehicle's maximum braking torque)
IN_CLUTCH = 3  # clutch pedal position [0..1] (0 = released, clutch engaged; 1 = pressed, clutch open)
IN_GEAR = 4  # selected gear: 0 neutral, 1..n forward, -1 reverse (held, not interpolated)
IN_ROAD_FRICTION = 5  # road friction scaling μ_road for all wheels [-] (1 = the tires' own friction)
# the wind: its velocity over ground, horizontal, in earth axes (ISO 8855): speed and the direction it blows
# *to*, measured from the earth X axis counter-clockwise (a wind blowing to -Y, -90°, comes from the left of
# a car heading along X); see vdlab.model.aero
IN_WIND_SPEED = 6  # wind speed over ground W >= 0 [m/s]
IN_WIND_DIRECTION = 7  # direction the wind blows to, χ [rad] (ISO 8855 earth axes, from X towards Y)
# steering by torque (vdlab.model.steering_system): the driver's torque on the steering wheel, and whether it
# steers (1: the steering wheel is free, turned by this torque and the road wheels' kingpin moments; 0: the
# steering-wheel angle above is the input and the torque an output)
IN_STEERING_TORQUE = 8  # steering-wheel torque of the driver T_H [N m], positive turning left
IN_STEERING_BY_TORQUE = 9  # 1 = steer by torque (free steering wheel), 0 = steer by angle [-]
N_INPUTS = 10
# An input table may carry one more row, not an input: 1 at a sample where the inputs start a new smooth
# piece (a signal's value or slope jumps between that sample and the one before; Signal.breakpoints), else 0.
# The default Adams-Bashforth steps take their slopes from one smooth piece, so the loop starts them afresh
# there (vdlab.sim.loop); a table without the row (the Simulator's, a hand-made one) marks none.
IN_NEW_PIECE = N_INPUTS
N_TABLE_ROWS = N_INPUTS + 1

INPUT_NAMES = ("steering_wheel_angle", "throttle", "brake_pedal", "clutch_pedal", "gear", "road_friction",
               "wind_speed", "wind_direction", "steering_wheel_torque", "steering_by_torque")
INPUT_UNITS = ("rad", "1", "1", "1", "1", "1", "m/s", "rad", "N*m", "1")
