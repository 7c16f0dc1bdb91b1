"""The output-channel registry: every channel declared once.

Each :class:`Channel` has a name, an SI unit, a group (for tables and plots),
a description and the stage of the staged right-hand side
(:mod:`vdlab.model.derivatives`) that fills it. The registry generates the
integer index constants the compiled kernels use: ``CH_<NAME>`` for every
channel, and for per-wheel channels (suffixes ``_fl _fr _rl _rr``, stored
contiguously in that order) ``CH_<BASE>`` = the index of the FL channel, so
that a kernel writes ``work[CH_FX + w]`` for wheel ``w``.

Stages (in evaluation order): ``driver`` (closed-loop driver: path preview, speed
target; once per integration stage before the inputs are used), ``inputs``
(driver-input interpolation and the driver's overrides),
``kinematics`` (steering geometry, body and wheel kinematics), ``road``
(road contact, tire vertical force), ``tires`` (slips and forces),
``suspension`` (corner forces), ``actuators`` (powertrain, brakes, aero,
wheel spin), ``body`` (Newton-Euler accelerations).

Signs and axes: ISO 8855 (x forward, y left, z up); ``ax, ay, az`` are the
accelerations of the sprung-mass CG in the intermediate (horizontal) axes,
gravity excluded (standards.md §1).
"""

from __future__ import annotations

from dataclasses import dataclass

from vdlab.model.state import WHEELS

__all__ = ["Channel", "CHANNELS", "N_CHANNELS", "channel_index", "CHANNEL_NAMES", "STAGES"]

STAGES = ("loop", "driver", "inputs", "kinematics", "road", "tires", "suspension", "actuators", "body")


@dataclass(frozen=True)
class Channel:
    """One output channel: name, SI unit, group, description, filling stage."""

    name: str
    unit: str
    group: str
    description: str
    stage: str


# (name, unit, group, description, stage); per-wheel entries are expanded to _fl _fr _rl _rr
_SCALARS = (
    ("time", "s", "time", "Simulation time", "loop"),
    ("x", "m", "motion", "Earth-fixed X position of the sprung-mass CG", "kinematics"),
    ("y", "m", "motion", "Earth-fixed Y position of the sprung-mass CG (left)", "kinematics"),
    ("z", "m", "motion", "Height of the sprung-mass CG above the road reference", "kinematics"),
    ("roll", "rad", "motion", "Roll angle φ, positive right side down", "kinematics"),
    ("pitch", "rad", "motion", "Pitch angle θ, positive nose down", "kinematics"),
    ("yaw", "rad", "motion", "Yaw angle ψ, positive to the left", "kinematics"),
    ("vx", "m/s", "motion", "Longitudinal velocity of the sprung-mass CG, vehicle axes", "kinematics"),
    ("vy", "m/s", "motion", "Lateral velocity of the sprung-mass CG, vehicle axes", "kinematics"),
    ("vz", "m/s", "motion", "Vertical velocity of the sprung-mass CG, vehicle axes", "kinematics"),
    ("speed", "m/s", "motion", "Magnitude of the CG velocity", "kinematics"),
    ("ax", "m/s^2", "motion", "Longitudinal CG acceleration, intermediate axes, gravity excluded", "body"),
    ("ay", "m/s^2", "motion", "Lateral CG acceleration, intermediate axes, gravity excluded", "body"),
    ("az", "m/s^2", "motion", "Vertical CG acceleration, intermediate axes, gravity excluded", "body"),
    ("roll_rate", "rad/s", "motion", "Roll velocity p (body x axis)", "kinematics"),
    ("pitch_rate", "rad/s", "motion", "Pitch velocity q (body y axis)", "kinematics"),
    ("yaw_rate", "rad/s", "motion", "Yaw velocity r (body z axis)", "kinematics"),
    ("sideslip", "rad", "motion", "Vehicle sideslip angle β = atan2(vy, vx) at the CG", "kinematics"),
    ("course_angle", "rad", "motion", "Course angle ν = ψ + β", "kinematics"),
    ("path_curvature", "1/m", "motion", "Path curvature κ = ay / v² (0 below 0.5 m/s)", "body"),
    ("steering_wheel_angle", "rad", "driver", "Steering-wheel angle δ_H, positive for a left turn", "inputs"),
    ("throttle", "1", "driver", "Accelerator pedal position", "inputs"),
    ("brake_pedal", "1", "driver", "Brake pedal position", "inputs"),
    ("clutch_pedal", "1", "driver", "Clutch pedal position (1 = pressed, clutch open)", "inputs"),
    ("gear", "1", "driver", "Selected gear (0 neutral, -1 reverse)", "inputs"),
    ("road_friction", "1", "driver", "Road friction scaling μ_road", "inputs"),
    ("wind_speed", "m/s", "aero", "Wind speed over ground at the car W: the wind input plus the road map's "
     "crosswind", "actuators"),
    ("wind_direction", "rad", "aero", "Direction the wind at the car blows to χ, earth axes from X towards Y",
     "actuators"),
    ("engine_speed", "rad/s", "powertrain", "Engine speed", "actuators"),
    ("engine_torque", "N*m", "powertrain", "Engine torque at the crankshaft", "actuators"),
    ("clutch_torque", "N*m", "powertrain", "Torque through the clutch", "actuators"),
    ("aero_drag", "N", "aero", "Aerodynamic drag force (positive rearwards)", "actuators"),
    ("aero_lift_front", "N", "aero", "Aerodynamic lift at the front axle (positive up)", "actuators"),
    ("aero_lift_rear", "N", "aero", "Aerodynamic lift at the rear axle (positive up)", "actuators"),
    ("air_speed", "m/s", "aero", "Speed of the CG relative to the air, horizontal body plane", "actuators"),
    ("aero_yaw_angle", "rad", "aero", "Aerodynamic yaw angle β_aero = atan2(v_rel,y, v_rel,x) of the CG's velocity "
     "relative to the air (positive: relative wind from the left)", "actuators"),
    ("aero_side_force", "N", "aero", "Aerodynamic side force, body y (positive left)", "actuators"),
    ("aero_yaw_moment", "N*m", "aero", "Aerodynamic yaw moment about the wheelbase mid-point on the ground, "
     "body z (positive left)", "actuators"),
    ("aero_roll_moment", "N*m", "aero", "Aerodynamic roll moment about the wheelbase mid-point on the ground, "
     "body x (positive right side down)", "actuators"),
    ("lateral_deviation", "m", "driver", "Distance of the CG from the driver's path, positive left of it "
     "(0 without a closed-loop driver)", "driver"),
    ("path_distance", "m", "driver", "Arc length s of the CG's foot point on the driver's path", "driver"),
    ("preview_heading", "rad", "driver", "Path heading Ψ1 at the driver's preview point", "driver"),
    ("preview_distance", "m", "driver", "Driver's preview distance L = max(L_min, T_p v)", "driver"),
    ("target_speed", "m/s", "driver", "Speed the closed-loop driver aims at", "driver"),
    ("road_height", "m", "road", "Road height under the CG", "loop"),
    ("road_grade", "1", "road", "Road slope under the CG along the vehicle heading (rise/run, + uphill)", "loop"),
    ("road_bank", "1", "road", "Road cross slope under the CG across the vehicle heading (rise/run, + left "
     "side up)", "loop"),
    ("esc_reference_yaw_rate", "rad/s", "control", "ESC reference yaw rate: single-track steady state v δ / (L + "
     "U v²) limited to μ g / v, after its lag (0 with the ESC off; held over its cycle)", "loop"),
    ("esc_yaw_rate_error", "rad/s", "control", "ESC yaw-rate error r - r_ref (held over its cycle)", "loop"),
    ("esc_sideslip_estimate", "rad", "control", "ESC sideslip estimate, the integrated a_y / v - r (held over "
     "its cycle)", "loop"),
    ("esc_active", "1", "control", "1 while the ESC requests a brake pressure or an engine torque reduction",
     "loop"),
    ("esc_torque_reduction", "1", "control", "ESC engine torque reduction: the throttle is scaled by 1 minus it",
     "actuators"),
    ("gearbox_output_torque", "N*m", "powertrain", "Gearbox output torque at the wheels, i η T_c: the torque into "
     "the (centre) differential", "actuators"),
    ("front_axle_drive_torque", "N*m", "powertrain", "Drive torque into the front differential (the centre "
     "differential's front output)", "actuators"),
    ("rear_axle_drive_torque", "N*m", "powertrain", "Drive torque into the rear differential (the centre "
     "differential's rear output)", "actuators"),
    ("front_axle_speed", "rad/s", "powertrain", "Front differential's carrier speed, the mean of the front wheel "
     "speeds (the centre differential's front output speed)", "actuators"),
    ("rear_axle_speed", "rad/s", "powertrain", "Rear differential's carrier speed, the mean of the rear wheel "
     "speeds", "actuators"),
    ("front_differential_torque_difference", "N*m", "powertrain", "Front differential's output torque "
     "difference T_fl - T_fr (0 open; limited slip: at most max(preload, (TBR-1)/(TBR+1) |T_in|))",
     "actuators"),
    ("rear_differential_torque_difference", "N*m", "powertrain", "Rear differential's output torque difference "
     "T_rl - T_rr", "actuators"),
    ("centre_differential_transfer_torque", "N*m", "powertrain", "Torque the centre differential or coupling "
     "moves to the front axle beyond the split s T (negative: to the rear)", "actuators"),
    ("tcs_active", "1", "control", "1 while the traction control requests a brake pressure or an engine torque "
     "reduction", "loop"),
    ("tcs_slip", "1", "control", "Drive slip the traction control measures: the largest driven axle's mean "
     "(ω R - v) / max(|v|, v_min) (held over its cycle)", "loop"),
    ("tcs_torque_reduction", "1", "control", "Traction control's engine torque reduction (after its lag): the "
     "throttle is scaled by 1 minus the larger of it and the ESC's", "actuators"),
    # the electric drive (model.electric); zero for a vehicle with an engine
    ("motor_torque_front", "N*m", "electric", "Torque of the front motor at its shaft (negative regenerating)",
     "actuators"),
    ("motor_torque_rear", "N*m", "electric", "Torque of the rear motor at its shaft (negative regenerating)",
     "actuators"),
    ("motor_speed_front", "rad/s", "electric", "Speed of the front motor, reduction ratio times the axle's mean "
     "wheel speed", "actuators"),
    ("motor_speed_rear", "rad/s", "electric", "Speed of the rear motor", "actuators"),
    ("regen_torque_front", "N*m", "electric", "Braking torque the front motor takes at the wheels of its axle "
     "(regenerative part of the brake request; the friction part is brake_torque)", "actuators"),
    ("regen_torque_rear", "N*m", "electric", "Braking torque the rear motor takes at the wheels of its axle",
     "actuators"),
    ("brake_torque_request", "N*m", "electric", "Braking torque the brake pedal asks of all four wheels, "
     "friction and regenerative together", "actuators"),
    ("electric_power", "W", "electric", "Electrical power of the motors (negative regenerating)", "actuators"),
    ("motor_loss_power", "W", "electric", "Losses of the motors and inverters", "actuators"),
    ("battery_power", "W", "electric", "Battery power at its terminals (positive discharging)", "actuators"),
    ("battery_loss_power", "W", "electric", "Joule loss in the battery's internal resistance", "actuators"),
    ("battery_current", "A", "electric", "Battery current (positive discharging)", "actuators"),
    ("state_of_charge", "1", "electric", "Battery state of charge (share of its energy content)", "actuators"),
    ("battery_energy_used", "J", "electric", "Chemical energy taken from the battery since the start, "
     "(SOC0 - SOC) E (negative after a net recovery)", "actuators"),
    # the steering system (model.steering_system): kingpin moments, rack force, torques at the steering wheel
    ("steering_wheel_torque", "N*m", "steering", "Driver's torque on the steering wheel T_H, positive turning "
     "left (steer by angle: the torque that holds the angle; steer by torque: the input)", "tires"),
    ("rack_force", "N", "steering", "Force the steering must put on the rack to balance the tie rods, -(M_k,FL + "
     "M_k,FR) / steering arm, positive towards a left turn (0 without a steering arm)", "tires"),
    ("kingpin_moment_fl", "N*m", "steering", "Moment of the tire forces and moments about the FL steering axis, "
     "positive turning the wheel left (aligning moment, trail, scrub and jacking terms)", "tires"),
    ("kingpin_moment_fr", "N*m", "steering", "Moment of the tire forces and moments about the FR steering axis, "
     "positive turning the wheel left", "tires"),
    ("assist_torque", "N*m", "steering", "Power-assist torque at the pinion, read at the steering wheel, from the "
     "boost table at the torsion-bar torque and the speed (0 manual)", "tires"),
    ("column_twist", "rad", "steering", "Twist of the steering column and torsion bar, steering-wheel angle less "
     "pinion angle (0 with a rigid column)", "tires"),
    ("steering_by_torque", "1", "driver", "1 while the driver steers by torque (free steering wheel), 0 steering by "
     "angle", "inputs"),
)

_PER_WHEEL = (
    ("fx", "N", "tires", "Longitudinal tire force, wheel axes", "tires"),
    ("fy", "N", "tires", "Lateral tire force, wheel axes", "tires"),
    ("fz", "N", "tires", "Vertical tire load", "road"),
    ("mz", "N*m", "tires", "Aligning moment", "tires"),
    ("slip_ratio", "1", "tires", "Longitudinal slip κ (transient), positive driving", "tires"),
    ("slip_angle", "rad", "tires", "Slip angle α (transient), ISO sign", "tires"),
    ("camber", "rad", "tires", "Inclination angle to the road, ISO-W sign", "kinematics"),
    ("wheel_speed", "rad/s", "wheels", "Wheel spin speed", "kinematics"),
    ("steer_angle", "rad", "steering", "Road-wheel steer angle, positive to the left", "kinematics"),
    ("toe", "rad", "steering", "Toe angle of the wheel to the body (static toe, toe curve against travel, "
     "compliance steer), positive toe-in", "tires"),
    ("suspension_deflection", "m", "suspension", "Wheel travel from the design position, positive in bump",
     "kinematics"),
    ("suspension_force", "N", "suspension", "Spring + damper + stop force on the body (positive up)",
     "suspension"),
    ("anti_roll_bar_force", "N", "suspension", "Anti-roll bar force on the body (positive up)", "suspension"),
    ("jacking_force", "N", "suspension", "Vertical force of the tire forces along the bars or the wheel's "
     "path (track-change and longitudinal curves), positive lifting the body", "suspension"),
    ("unsprung_z", "m", "unsprung", "Height of the wheel centre above the road", "kinematics"),
    ("tire_deflection", "m", "tires", "Radial tire deflection", "road"),
    ("brake_torque", "N*m", "brakes", "Brake torque on the wheel (signed, opposing the spin)", "actuators"),
    ("drive_torque", "N*m", "powertrain", "Drive torque at the wheel", "actuators"),
    ("abs_factor", "1", "brakes", "ABS brake-pressure factor", "actuators"),
    ("esc_pressure", "1", "control", "Brake pressure the ESC builds at the wheel, as a fraction of the full-pedal "
     "pressure (after its actuator lag)", "actuators"),
    ("wheel_vx", "m/s", "tires", "Contact-point velocity along the wheel x axis", "kinematics"),
    ("surface_friction", "1", "road", "Friction scaling under the tire: road map (per side) times μ_road",
     "road"),
    ("spring_force", "N", "suspension", "Coil-spring force on the body, preload included (positive up)",
     "suspension"),
    ("damper_force", "N", "suspension", "Damper force on the body (positive up: the wheel moving into bump)",
     "suspension"),
    ("stop_force", "N", "suspension", "Bump or rebound stop force on the body (positive up; 0 inside the "
     "clearances)", "suspension"),
    ("rolling_resistance_force", "N", "wheels", "Rolling-resistance force (f0 + fv v²) Fz at the contact, "
     "positive opposing the wheel's spin (its moment on the wheel over the rolling radius)", "actuators"),
    ("rolling_radius", "m", "wheels", "Effective rolling radius R_e of the tire at its load (v = ω R_e in free "
     "rolling)", "road"),
    ("brake_pressure", "1", "brakes", "Brake pressure at the wheel as a fraction of the full-pedal pressure: the "
     "pedal through the proportioning valve, the ABS valve and any stability-control request together (the "
     "wheel's brake torque capacity over its full-pedal torque)", "actuators"),
    ("tcs_pressure", "1", "control", "Brake pressure the traction control builds at the wheel, as a fraction of "
     "the full-pedal pressure (after its actuator lag)", "actuators"),
    ("caster", "rad", "suspension", "Caster angle of the steering axis: static caster plus the caster curve's "
     "change with wheel travel (top rearwards positive)", "kinematics"),
    ("half_track_change", "m", "suspension", "Lateral movement of the wheel centre from the design position, "
     "outwards positive: the track-change curve against travel plus the lateral compliance", "tires"),
    ("wheel_movement", "m", "suspension", "Longitudinal movement of the wheel centre from the design position, "
     "forwards positive: the longitudinal curve against travel plus the longitudinal compliance", "tires"),
)


def _build() -> tuple[Channel, ...]:
    chans = [Channel(*c) for c in _SCALARS]
    for name, unit, group, desc, stage in _PER_WHEEL:
        for w in WHEELS:
            chans.append(Channel(f"{name}_{w}", unit, group, f"{desc} ({w.upper()})", stage))
    return tuple(chans)


CHANNELS = _build()
N_CHANNELS = len(CHANNELS)
CHANNEL_NAMES = tuple(c.name for c in CHANNELS)
_INDEX = {c.name: i for i, c in enumerate(CHANNELS)}
assert len(_INDEX) == N_CHANNELS, "channel names must be unique"


def channel_index(name: str) -> int:
    """Column of channel ``name``; KeyError lists the valid names."""
    try:
        return _INDEX[name]
    except KeyError:
        raise KeyError(f"unknown channel {name!r}; valid names: {list(CHANNEL_NAMES)}") from None


# generated index constants for the compiled kernels
for _c in CHANNELS:
    globals()["CH_" + _c.name.upper()] = _INDEX[_c.name]
for _p in _PER_WHEEL:
    globals()["CH_" + _p[0].upper()] = _INDEX[_p[0] + "_fl"]
del _c, _p
