"""What the rest of vdlab asks of a vehicle's drive, for an engine with its gearbox or an electric drive.

An electric drive (``[electric_drive]``, :mod:`vdlab.model.electric`) has one forward gear, the
single-speed reduction (its ratio here as the gear ratio, final drive 1), reverse by turning the motor
backwards, and the motor's largest speed in place of the rev limit.
"""

from __future__ import annotations

__all__ = ["is_electric", "gear_ratios", "final_drive_ratio", "max_shaft_speed", "drive_layout"]


def is_electric(vehicle) -> bool:
    """True for a vehicle driven by an electric drive."""
    return vehicle.data.electric_drive is not None


def gear_ratios(vehicle) -> tuple[float, ...]:
    """Forward gear ratios, first gear first (an electric drive: its reduction ratio alone)."""
    d = vehicle.data
    return (d.electric_drive.reduction_ratio,) if d.electric_drive is not None else tuple(d.transmission.gear_ratios)


def final_drive_ratio(vehicle) -> float:
    """Final-drive ratio (1 for an electric drive: its reduction is the gear ratio)."""
    d = vehicle.data
    return 1.0 if d.electric_drive is not None else d.transmission.final_drive_ratio


def max_shaft_speed(vehicle) -> float:
    """Largest speed of the engine (rev limiter) or of the motor [rad/s]."""
    d = vehicle.data
    return d.electric_drive.max_speed if d.electric_drive is not None else d.engine.max_speed


def drive_layout(vehicle) -> str:
    """Driven wheels: 'front', 'rear' or 'all' (a dual-motor electric drive drives all four)."""
    d = vehicle.data
    if d.electric_drive is not None:
        return {"front": "front", "rear": "rear", "dual": "all"}[d.electric_drive.layout]
    return d.transmission.drive
