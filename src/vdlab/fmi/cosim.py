"""One co-simulation instance of a vdlab FMU: its variables' values and a :class:`vdlab.Simulator`.

This is the whole behaviour of the FMU, kept free of the FMI wrapper
(:mod:`vdlab.fmi.slave` only forwards to it), so that it can be tested and
used from Python directly. It follows the FMI 2.0 co-simulation life cycle:

1. values of parameters and inputs are set (their start values stand
   otherwise);
2. :meth:`VehicleCoSimulation.initialize` applies the changed vehicle
   parameters (validating the vehicle again), builds the simulator and starts
   it at ``initial_speed`` in the steady state of the initial inputs, in the
   gear of the ``gear`` input;
3. :meth:`VehicleCoSimulation.step` advances from one communication point to
   the next with the inputs held (zero-order hold), in model steps of the
   ``dt`` the FMU was built with, and reads the outputs.

The model runs on its own grid ``t0 + k·dt``: a communication point is
reached to the nearest model step (a communication step that is a multiple
of ``dt``, the usual case, is met exactly).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from vdlab.errors import InputError, Problem, VdlabError
from vdlab.fmi.interface import CONFIG_FILE, INITIAL_SPEED, VEHICLE_FILE, variables

__all__ = ["VehicleCoSimulation", "FmuError"]


class FmuError(VdlabError):
    """A call the FMU cannot honour (bad value, wrong phase, the model left its domain); the message says why."""


class VehicleCoSimulation:
    """The state of one FMU instance, read from the FMU's ``resources`` folder."""

    def __init__(self, resources: str | Path):
        from vdlab.params import loads_vehicle

        resources = Path(resources)
        config = json.loads((resources / CONFIG_FILE).read_text(encoding="utf-8"))
        vehicle_file = resources / VEHICLE_FILE
        self.vehicle = loads_vehicle(vehicle_file.read_text(encoding="utf-8"), base_dir=resources,
                                     source=f"FMU {VEHICLE_FILE}")
        self.dt = float(config["dt"])
        self.method = config["method"]
        self.built_with = config["vdlab"]
        self.variables = variables(self.vehicle, config["initial_speed"], config["initial_gear"], config["outputs"])
        self._by_name = {v.name: v for v in self.variables}
        self.values: dict[str, float | int] = {v.name: v.start for v in self.variables if v.causality != "output"}
        self.outputs: dict[str, float] = {v.name: math.nan for v in self.variables if v.causality == "output"}
        self.simulator = None
        self.start_time = 0.0
        self._held: dict = {}  # the inputs at the last communication point

    # -- values -----------------------------------------------------------
    def get(self, name: str) -> float | int:
        """The value of a variable (an output: its value at the last communication point)."""
        if name in self.outputs:
            return self.outputs[name]
        return self.values[name]

    def set(self, name: str, value) -> None:
        """Set a parameter (before :meth:`initialize` only) or an input."""
        var = self._by_name[name]
        if var.causality == "output":
            raise FmuError(f"{name} is an output of the FMU; it cannot be set")
        if var.causality == "parameter" and self.simulator is not None:
            raise FmuError(f"{name} is a fixed parameter: set it before the FMU is initialised")
        if var.type == "Integer":
            self.values[name] = int(value)
            return
        value = float(value)
        if not math.isfinite(value):
            raise FmuError(f"{name}: got {value}, expected a finite number [{var.unit}]")
        self.values[name] = value

    def _inputs(self) -> dict[str, float | int]:
        from vdlab.sim.inputs import INPUT_NAMES

        return {name: self.values[name] for name in INPUT_NAMES}

    # -- life cycle ---------------------------------------------------------
    def initialize(self, start_time: float = 0.0) -> None:
        """Build the simulator from the (changed) vehicle and start it; raises :class:`InputError` naming the
        parameter for a value the vehicle data or the execution data rejects."""
        from vdlab import Simulator

        changes = {v.name: self.values[v.name] for v in self.variables
                   if v.causality == "parameter" and v.name != INITIAL_SPEED and self.values[v.name] != v.start}
        vehicle = self.vehicle.with_changes(changes) if changes else self.vehicle
        speed = self.values[INITIAL_SPEED]
        if not speed >= 0:
            raise InputError([Problem(INITIAL_SPEED, f"got {speed:g} m/s, expected a speed of at least 0", speed)],
                             source="FMU parameters")
        simulator = Simulator(vehicle, dt=self.dt, method=self.method)
        self._held = self._inputs()  # the inputs the model runs with (their changes start a new piece)
        simulator.reset(speed=speed, gear=int(self.values["gear"]), inputs=self._held)
        self.simulator = simulator
        self.start_time = float(start_time)
        self._read_outputs()

    def step(self, current_time: float, step_size: float) -> None:
        """Advance from ``current_time`` to ``current_time + step_size`` with the inputs held."""
        sim = self.simulator
        if sim is None:
            raise FmuError("do_step before the FMU was initialised")
        if not step_size >= 0:
            raise FmuError(f"communication step {step_size:g} s: expected a step of at least 0 s")
        n = round((current_time + step_size - self.start_time - sim.t) / self.dt)
        if n > 0:
            # inputs held between communication points jump at them: where they change, the model's
            # multistep method starts afresh (as vdlab.simulate does at a maneuver's steps)
            inputs = self._inputs()
            sim.step(inputs, n=n, new_piece=inputs != self._held)
            self._held = inputs
        self._read_outputs()
        if sim.stop_reason is not None:  # the model left its domain (rollover, non-finite state...)
            raise FmuError(f"the model stopped at t = {self.start_time + sim.t:g} s: {sim.stop_reason}")

    def _read_outputs(self) -> None:
        channels = self.simulator.channels
        for name in self.outputs:
            self.outputs[name] = float(channels[name])
