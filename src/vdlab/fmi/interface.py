"""The variables of a vdlab FMU, derived from vdlab's own declarations.

Nothing here is a second list of names or units: the driver inputs are the
input layout of the compiled loop (:data:`vdlab.sim.inputs.INPUT_NAMES`), their
and the outputs' units and descriptions come from the channel registry
(:mod:`vdlab.sim.channels`), and the vehicle parameters from the vehicle-data
schema (:func:`vdlab.params.schema.iter_parameters`).

An FMU has four kinds of variables (FMI 2.0 causality):

* ``parameter`` (variability ``fixed``: set before initialisation, then
  constant): ``initial_speed`` and every scalar physical parameter the
  vehicle file sets, under its dotted path (``general.mass``,
  ``general.cg_height``, ``tire.front.cornering_stiffness``...; a Pacejka or
  Magic Formula tire carries its friction in its coefficients, so
  ``tire.front.friction`` is there only for a Dugoff tire). The vehicle is
  validated again with the changed values when the FMU initialises: a change
  that breaks a rule of the vehicle data (``cg_to_front_axle +
  cg_to_rear_axle = wheelbase``) is reported in the FMU's log.
* ``input``: the driver inputs, held over each communication step;
  ``gear`` is an Integer (0 neutral, -1 reverse). Their values at
  initialisation are the initial inputs, the gear among them the initial gear.
* ``output``: :data:`DEFAULT_OUTPUTS` plus the channels asked for when the
  FMU is built.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from vdlab.errors import InputError, Problem, did_you_mean

__all__ = ["FmuVariable", "DEFAULT_OUTPUTS", "INITIAL_SPEED", "variables", "vehicle_parameters", "check_outputs",
           "CONFIG_FILE", "VEHICLE_FILE"]

CONFIG_FILE = "vdlab_fmu.json"  # in the FMU's resources: model step, method, outputs, vdlab version
VEHICLE_FILE = "vehicle.toml"  # in the FMU's resources: the vehicle, in SI, tire files beside it in tires/
INITIAL_SPEED = "initial_speed"

# The main channels of vehicle motion, steering and wheels (names of vdlab.sim.channels).
DEFAULT_OUTPUTS: tuple[str, ...] = (
    "speed", "vx", "vy", "yaw_rate", "ax", "ay", "x", "y", "yaw", "roll", "pitch", "sideslip",
    *(f"steer_angle_{w}" for w in ("fl", "fr", "rl", "rr")),
    *(f"wheel_speed_{w}" for w in ("fl", "fr", "rl", "rr")),
)


@dataclass(frozen=True)
class FmuVariable:
    """One scalar variable of the FMU: name, causality, FMI type, SI unit, description, start value."""

    name: str
    causality: str  # "parameter", "input" or "output"
    type: str  # "Real" or "Integer"
    unit: str
    description: str
    start: float | int | None = None  # None for outputs (calculated)


def vehicle_parameters(vehicle) -> list[tuple[str, str, str, float]]:
    """(path, unit, description, value) of every scalar physical parameter the vehicle sets, in schema order.

    Curves, lists, choices, flags, texts and parameters left unset are not FMU parameters.
    """
    from vdlab.params.schema import iter_parameters

    out = []
    for p in iter_parameters():
        if p.unit is None or p.is_curve:
            continue
        value = vehicle.get(p.path)
        if type(value) is float:
            out.append((p.path, p.unit, p.description, value))
    return out


def check_outputs(extra: Iterable[str]) -> tuple[str, ...]:
    """The FMU's outputs: :data:`DEFAULT_OUTPUTS` and the ``extra`` channel names, each once.

    Raises :class:`InputError` naming ``output`` for a name that is no channel, or that is a driver input
    (an input is a variable of its own).
    """
    from vdlab.sim.channels import CHANNEL_NAMES
    from vdlab.sim.inputs import INPUT_NAMES

    outputs = list(DEFAULT_OUTPUTS)
    problems = []
    if isinstance(extra, str):  # one name, not its letters
        extra = (extra,)
    for name in extra:
        if name in INPUT_NAMES:
            problems.append(Problem("output", f"{name!r} is a driver input of the FMU, not an output", name))
        elif name == "time":
            problems.append(Problem("output", "'time' is the co-simulation time of the importer, not an output",
                                    name))
        elif name not in CHANNEL_NAMES:
            problems.append(Problem("output", f"unknown channel {name!r}{did_you_mean(name, CHANNEL_NAMES)}; "
                                    "expected a channel name (vdlab's manual, Output channels)", name))
        elif name not in outputs:
            outputs.append(name)
    if problems:
        raise InputError(problems)
    return tuple(outputs)


def variables(vehicle, initial_speed: float, initial_gear: int, outputs: Iterable[str]) -> list[FmuVariable]:
    """Every variable of the FMU of ``vehicle``, in value-reference order: parameters, inputs, outputs."""
    from vdlab.maneuvers.open_loop import INPUT_CHANNELS
    from vdlab.sim.channels import CHANNELS, channel_index
    from vdlab.sim.inputs import INPUT_NAMES

    out = [FmuVariable(INITIAL_SPEED, "parameter", "Real", "m/s", "Speed at t = 0 (static equilibrium, straight "
                       "ahead, in the gear of the gear input)", float(initial_speed))]
    out += [FmuVariable(path, "parameter", "Real", unit, description, value)
            for path, unit, description, value in vehicle_parameters(vehicle)]
    defaults = {c.index: c.default for c in INPUT_CHANNELS}
    for index, name in enumerate(INPUT_NAMES):
        channel = CHANNELS[channel_index(name)]
        if name == "gear":
            out.append(FmuVariable(name, "input", "Integer", channel.unit, channel.description, int(initial_gear)))
        else:
            out.append(FmuVariable(name, "input", "Real", channel.unit, channel.description,
                                   float(defaults.get(index, 0.0))))  # the by-torque switch: off
    for name in outputs:
        channel = CHANNELS[channel_index(name)]
        out.append(FmuVariable(name, "output", "Real", channel.unit, channel.description))
    return out
