"""The step API: the compiled vehicle model advanced step by step from Python.

``sim = Simulator(vehicle, road=None, dt=1e-3, method=None)`` packs the
vehicle once (the constant model); ``sim.reset(speed, gear)`` puts it in the
same initial equilibrium :func:`vdlab.simulate` starts from; ``sim.step(inputs,
n)`` advances it ``n`` steps of ``dt`` through the very loop
:func:`vdlab.simulate` runs (:func:`vdlab.sim.loop.run_loop`, called in
chunks: its state, run data and AB3 slope history persist between calls), so
a controller written in Python closes the loop around the 14-DOF model at its
own rate, while the model itself is integrated in compiled code.

What "the same inputs" means. :func:`vdlab.simulate` samples a maneuver's
inputs on the step grid and interpolates that table linearly at every stage of
a step; the Simulator knows only the inputs up to now, so it holds them over
each step (a zero-order hold: every stage of step k, at t_k + c_i dt, sees
u_k). :func:`vdlab.simulate` starts AB3 afresh (two Heun steps) at the steps
and corners of a maneuver's signals; the Simulator does where ``step`` is told
so (``new_piece``, or the mark of a table column): a controller's updates are
integrated across, as before. The two give the same numbers, bit for bit,
wherever the table does not change across a step that evaluates the model more
than once: with the default method (AB3 at dt <= 1 ms, one evaluation at the
step's start) on every step it takes itself, whatever the inputs; at its Heun
steps (the first two of a run, the two after a discrete change — gear, ABS
mode, an input's corner — and a wheel held by its brake:
:func:`vdlab.sim.loop.run_loop`) and on every step of the Runge-Kutta methods,
where the inputs keep their value over the step. The gear is held over each
step in both.

``sim.channels`` are the channels at the current time ``sim.t``: the
loop's own evaluation of the model at the current state with the inputs last
given (the row :func:`vdlab.simulate` records there when the next inputs equal
them). They are computed when first asked for after a step, without touching
the run (a copy of its run data), so a controller that reads only ``sim.state``
does not pay for them. ``Simulator(..., output_rate=...)`` also keeps rows at
that rate, as :func:`vdlab.simulate` records them, for :meth:`Simulator.result`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from vdlab.errors import InputError, Problem, VdlabError, did_you_mean
from vdlab.sim.channels import CHANNEL_NAMES, CHANNELS, N_CHANNELS
from vdlab.sim.inputs import IN_BRAKE, IN_CLUTCH, IN_GEAR, IN_NEW_PIECE, IN_ROAD_FRICTION, IN_THROTTLE, \
    INPUT_NAMES, INPUT_UNITS, N_INPUTS, N_TABLE_ROWS

__all__ = ["Simulator", "Linearization", "NamedValues", "NOT_STOPPED"]

NOT_STOPPED = None  # stop_reason of a run that goes on
_INPUT_INDEX = {n: i for i, n in enumerate(INPUT_NAMES)}
_CHANNEL_INDEX = {n: i for i, n in enumerate(CHANNEL_NAMES)}
_PEDALS = ((IN_THROTTLE, "throttle"), (IN_BRAKE, "brake_pedal"), (IN_CLUTCH, "clutch_pedal"))
_NEVER = 1e18  # steps: "no end" for the loop's total-step count (it is compared as an integer)
# relative finite-difference steps of the linearization: central differences have an error O(h²) against a
# rounding error O(eps/h), balanced near eps^(1/3) ≈ 6e-6 of the value's scale
_FD_STEP = 6e-6
# the gear and the switch to steering by torque are discrete: no derivative
CONTINUOUS_INPUTS = tuple(n for n in INPUT_NAMES if n not in ("gear", "steering_by_torque"))


class NamedValues(Mapping):
    """A read-only mapping name -> float over one vector (a snapshot of the state or of a row of channels).

    ``values`` is the vector (``np.ndarray``), ``units`` the unit of each name (``units[name]``).
    """

    __slots__ = ("values", "_index", "units")

    def __init__(self, values: np.ndarray, index: dict[str, int], units: Mapping[str, str]):
        self.values = values
        self._index = index
        self.units = units

    def __getitem__(self, name):
        try:
            return float(self.values[self._index[name]])
        except KeyError:
            raise KeyError(f"unknown name {name!r}{did_you_mean(name, self._index)}; valid names: "
                           f"{list(self._index)}") from None

    def __iter__(self):
        return iter(self._index)

    def __len__(self):
        return len(self._index)

    def __repr__(self):
        shown = ", ".join(f"{n}={self[n]:.6g}" for n in list(self._index)[:6])
        return f"NamedValues({shown}{', ...' if len(self) > 6 else ''})"


class Linearization:
    """The linear model x' = A x + B u, y = C x + D u about an operating point, with names.

    Unpacks as ``A, B, C, D = sim.linearize(...)``; ``states``, ``inputs``, ``outputs`` name the rows and
    columns (SI units: :data:`vdlab.model.state.STATE_UNITS`, :data:`vdlab.sim.inputs.INPUT_UNITS`, the
    channel registry).
    """

    def __init__(self, A, B, C, D, states, inputs, outputs):
        self.A, self.B, self.C, self.D = A, B, C, D
        self.states, self.inputs, self.outputs = tuple(states), tuple(inputs), tuple(outputs)

    def __iter__(self):
        return iter((self.A, self.B, self.C, self.D))

    def steady_state_gain(self) -> np.ndarray:
        """The steady-state gain -C A⁻¹ B + D [outputs × inputs] (the final value of a step response)."""
        return self.D - self.C @ np.linalg.solve(self.A, self.B)

    def eigenvalues(self) -> np.ndarray:
        """The eigenvalues of A [1/s]."""
        return np.linalg.eigvals(self.A)


def _names_problem(field: str, given, valid) -> Problem:
    return Problem(field, f"unknown name {given!r}{did_you_mean(given, valid)}; expected one of {', '.join(valid)}",
                   given)


class Simulator:
    """The 14-DOF vehicle model advanced step by step from Python, through the loop simulate() runs.

    ``reset`` starts a run in the initial equilibrium :func:`vdlab.simulate` computes, ``step(inputs, n)``
    advances it ``n`` steps of ``dt`` with the inputs held, ``state`` and ``channels`` read it by name (SI),
    ``linearize`` gives (A, B, C, D) about the current state. The inputs are held over each step (every stage
    of a step sees the step's inputs), where :func:`vdlab.simulate` interpolates its sampled table inside a
    step: with the default method (AB3 at dt <= 1 ms, one evaluation per step) the two give the same numbers
    bit for bit for inputs that change on the step grid; the Runge-Kutta methods (and AB3's Heun steps: the
    first two, and the step of a gear or ABS mode change with the one after it) agree where the inputs keep
    their value across a step.

    Parameters
    ----------
    vehicle : Vehicle, str or path
        A vehicle, a library name (``"compact_hatchback"``) or a vehicle TOML file.
    road : RoadMap, optional
        The contact surface; the run starts at its beginning on the centreline and stops when the CG leaves
        it (as :func:`vdlab.simulate` does). Default: a flat level road.
    dt : float or str
        Integration step [s], 0 < dt <= 0.01 (default 1 ms).
    method : str, optional
        Integration method (:func:`vdlab.simulate`'s ``method``); default AB3 up to 1 ms, RK4 beyond.
    output_rate : float or str, optional
        Keep channel rows at this rate [Hz] for :meth:`result` (as :func:`vdlab.simulate` records them);
        default None: keep none.

    Attributes
    ----------
    t : float
        Simulated time [s]. ``input_names``, ``channel_names``, ``state_names``: the names, in the order of
        the vectors (``sim.inputs`` holds the current inputs).
    stop_reason : str or None
        Why the run stopped (``"rollover at t = 3.21 s"``, as :func:`vdlab.simulate` words it), None while it
        goes on; a stopped run takes no more steps until ``reset``.
    initial : dict
        The start of the run: ``speed`` [m/s] and ``gear``.
    """

    input_names = INPUT_NAMES
    input_units = dict(zip(INPUT_NAMES, INPUT_UNITS))
    channel_names = CHANNEL_NAMES

    def __init__(self, vehicle, road=None, dt=1e-3, method=None, output_rate=None):
        from vdlab.model.pack import pack_vehicle
        from vdlab.model.state import N_STATE, STATE_NAMES, STATE_UNITS
        from vdlab.sim import loop
        from vdlab.sim.integrators import MULTISTEP, TABLEAUS
        from vdlab.sim.simulate import _vehicle, check_execution, gear_range

        self.vehicle = _vehicle(vehicle)
        ex, notes = _checked(check_execution, self.vehicle, None, initial_speed=0.0, initial_gear=0, duration=dt,
                             dt=dt, output_rate=output_rate if output_rate is not None else _rate_of(dt),
                             method=method)
        self.notes = notes if output_rate is not None else []  # e.g. an output rate rounded to whole steps
        self.dt, self.method = ex["dt"], ex["method"]
        self.output_rate = None if output_rate is None else ex["output_rate"]
        self.record_every = 1 if output_rate is None else max(1, int(round(1.0 / (ex["output_rate"] * self.dt))))
        self.model = pack_vehicle(self.vehicle)
        self.state_names = STATE_NAMES
        self._state_index = {n: i for i, n in enumerate(STATE_NAMES)}
        self._state_units = {n: STATE_UNITS.get(n) or STATE_UNITS[n.rsplit('_', 1)[0]] for n in STATE_NAMES}
        self._channel_units = {c.name: c.unit for c in CHANNELS}
        self._loop = loop
        self.road_map = road
        if road is None:
            self._road, self._driver, self._position = self.model.road, loop.open_loop_driver(), (0.0, 0.0, 0.0)
        else:
            from vdlab.model.contact import pack_road
            from vdlab.sim.simulate import _start_on_road

            self._position = _start_on_road(road)
            self._road, self._driver = pack_road(road), loop.open_loop_driver(road_check=True)
        self._multistep = 3 if self.method in MULTISTEP else 0
        self._tableau = TABLEAUS[MULTISTEP.get(self.method, self.method)].arrays()
        self._n_state = N_STATE
        self._table = np.zeros((N_INPUTS, 1))  # the held inputs: a one-column table is constant in time
        self._x = np.zeros(N_STATE)
        self._history = np.zeros((2, N_STATE))
        self._run_data = loop.new_run_data()
        self._scratch = loop.new_run_data()
        self._flags = np.array([0.0, _NEVER])
        self._peek_flags = np.array([0.0, 0.0])
        self._peek = np.zeros((1, N_CHANNELS))
        self._no_rows = np.zeros((0, N_CHANNELS))
        self._rows: list[np.ndarray] = []
        self._gear_range = gear_range(self.vehicle)
        self._ready = False
        self.stop_reason = NOT_STOPPED

    # -- start ----------------------------------------------------------
    def reset(self, speed=0.0, gear=None, state=None, inputs=None) -> None:
        """Start a run at t = 0: the initial equilibrium :func:`vdlab.simulate` computes for ``speed`` [m/s]
        (``"72 km/h"`` accepted) in ``gear`` (default: the highest gear at 2000 rpm or more) with ``inputs``
        (mapping or vector; default straight ahead, no pedals, friction 1), or ``state``: a full state vector
        [N_STATE] or a mapping of state names that replace those of that equilibrium."""
        from vdlab.model.equilibrium import initial_state
        from vdlab.sim import stability
        from vdlab.sim.simulate import check_execution

        loop = self._loop
        ex, _notes = _checked(check_execution, self.vehicle, None, initial_speed=speed, initial_gear=gear,
                              duration=self.dt, dt=self.dt, output_rate=_rate_of(self.dt), method=self.method)
        u0 = np.zeros(N_INPUTS)
        u0[IN_ROAD_FRICTION] = 1.0
        u0[IN_GEAR] = ex["initial_gear"]
        if inputs is not None:
            u0 = self._merged_inputs(inputs, u0)
        placement = {} if self.road_map is None else {"road": self._road, "position": self._position}
        x0 = initial_state(self.model, ex["initial_speed"], int(u0[IN_GEAR]), inputs=u0, **placement)
        if state is not None:
            x0 = self._state_from(state, x0)
        problem = stability.check_step(self.model, x0, u0, self.dt, self.method, road=self._road)
        if problem is not None:  # the method would blow up on the vehicle's fastest mode: say so before running
            raise InputError([problem], source="Simulator")
        self._x[:] = x0
        self._table[:, 0] = u0
        self._history[:] = 0.0
        rd = self._run_data
        rd[:] = loop.new_run_data()
        rd[loop.RD_GEAR_STATE:loop.RD_GEAR_STATE + len(self._driver.gear_state)] = self._driver.gear_state
        rd[loop.RD_PATH_HINT] = self._driver.path_hint
        rd[loop.RD_HELD:loop.RD_HELD + N_INPUTS] = self._driver.held_inputs
        self._rows = []
        self._channels_at = -1  # the step whose channels _peek holds (-1: none)
        self.stop_reason = NOT_STOPPED
        self.initial = {"speed": ex["initial_speed"], "gear": int(u0[IN_GEAR])}
        drv = self._driver
        A, w, d, c = self._tableau
        # run_loop's arguments; slot 9 is n_steps, 10 record_every, 11 out, 12 row0, 13 stop flags, 14 run data
        self._args = [self._x, self.model.P, self.model.tire_model, self.model.tire_p, self.model.tables,
                      self._road, self._table, 1.0, float(self.dt), 1, self.record_every, self._no_rows, 0,
                      self._flags, rd, drv.record, drv.path, drv.profile, drv.control, A, w, d, c,
                      self._multistep, self._history]
        # the evaluation of the current step alone (channel_vector): one step, recorded into _peek, on the copy
        # _scratch of the run data, with the total-step count _peek_flags[1] set to the current step
        self._peek_args = list(self._args)
        self._peek_args[9:15] = [1, 1, self._peek, 0, self._peek_flags, self._scratch]
        self._ready = True

    # -- stepping -------------------------------------------------------
    def step(self, inputs=None, n: int = 1, new_piece: bool = False) -> None:
        """Advance ``n`` steps of ``dt`` with ``inputs`` held over them: a mapping name -> value (SI, the
        names of :attr:`input_names`; a name left out keeps its last value) or a vector [N_INPUTS]; None
        keeps every input. ``new_piece``: the inputs jump here (a step, a corner) rather than follow a
        smooth signal, so the multistep method starts afresh (AB3: two Heun steps; a controller's updates
        need not say so). A column of a maneuver's input table (``maneuver.inputs()``, N_TABLE_ROWS values)
        carries that mark itself, so that stepping through the table gives :func:`vdlab.simulate`'s run bit
        for bit. Stops early when the run leaves the model's domain (:attr:`stop_reason`)."""
        if not self._ready:
            raise VdlabError("Simulator: call reset() before step()")
        if self.stop_reason is not NOT_STOPPED:
            raise VdlabError(f"Simulator: the run has stopped ({self.stop_reason}); call reset() to start again")
        marked = False if inputs is None else self._set_inputs(inputs)
        if type(n) is not int:
            if isinstance(n, (bool, float)) or not isinstance(n, (int, np.integer)):
                raise InputError([Problem("n", f"got {n!r}, expected a whole number of steps >= 1", n)],
                                 source="Simulator")
            n = int(n)
        if n < 1:
            raise InputError([Problem("n", f"got {n}, expected a whole number of steps >= 1", n)], source="Simulator")
        if marked or new_piece:  # the slopes from before belong to another piece of the motion
            self._run_data[self._loop.RD_SMOOTH_STEPS] = 0.0
        args = self._args
        args[9] = n
        if self.output_rate is not None:
            step = int(self._run_data[self._loop.RD_STEP])
            first = -(-step // self.record_every) * self.record_every  # the first row step at or after `step`
            out = np.zeros(((step + n - 1 - first) // self.record_every + 2 if first < step + n else 1, N_CHANNELS))
            args[11] = out
            rows, code, _steps = self._loop.run_loop(*args)
            args[11] = self._no_rows
            if rows:
                self._rows.append(out[:rows])
        else:
            rows, code, _steps = self._loop.run_loop(*args)
        if code != self._loop.STOP_RUNNING:
            self._stopped(code)

    def _stopped(self, code: int) -> None:
        loop, rd = self._loop, self._run_data
        self.stop_reason = loop.stop_reason_text(code, float(rd[loop.RD_TIME]), float(rd[loop.RD_STOP_S]),
                                                 float(rd[loop.RD_STOP_DEVIATION]),
                                                 float(self._driver.record[loop.D_MAX_DEVIATION]))

    def _set_inputs(self, inputs) -> bool:
        """Put ``inputs`` into the held table (checked; on a bad one the table keeps its values). Returns the
        new-piece mark of a table column (False for the other forms)."""
        table = self._table
        marked = False
        before = table[:, 0].copy()
        gear = before[IN_GEAR]
        if isinstance(inputs, Mapping):
            for name, value in inputs.items():
                j = _INPUT_INDEX.get(name)
                if j is None:
                    table[:, 0] = before
                    raise InputError([_names_problem("inputs", name, INPUT_NAMES)], source="Simulator")
                table[j, 0] = value
        else:
            try:
                vector = np.asarray(inputs, dtype=float)
                if vector.shape == (N_TABLE_ROWS,):  # a column of a maneuver's input table, with its mark
                    table[:, 0] = vector[:N_INPUTS]
                    marked = vector[IN_NEW_PIECE] > 0.5
                else:
                    table[:, 0] = vector
            except (ValueError, TypeError):
                raise InputError([Problem("inputs", f"got {np.shape(inputs)} values, expected a mapping of input "
                                          f"names or {N_INPUTS} values ({', '.join(INPUT_NAMES)}; or a column "
                                          f"of a maneuver's input table, {N_TABLE_ROWS} values)",
                                          inputs)], source="Simulator") from None
        column = table[:, 0]
        bad = not (0.0 <= column[IN_THROTTLE] <= 1.0 and 0.0 <= column[IN_BRAKE] <= 1.0
                   and 0.0 <= column[IN_CLUTCH] <= 1.0 and column[IN_ROAD_FRICTION] >= 0.0
                   and math.isfinite(column[0]) and column[IN_GEAR] == gear)
        if bad:
            self._input_problem(column, before)
        return bool(marked)

    def _input_problem(self, column, before) -> None:
        """Name the bad input (the table keeps its previous values)."""
        problems = []
        if not math.isfinite(column[0]):
            problems.append(Problem("steering_wheel_angle", f"got {float(column[0])}, expected a finite angle [rad]",
                                    column[0]))
        for j, name in _PEDALS:
            if not 0.0 <= column[j] <= 1.0:
                problems.append(Problem(name, f"got {float(column[j]):g}, expected a pedal position from 0 to 1",
                                        column[j]))
        if not column[IN_ROAD_FRICTION] >= 0.0:
            problems.append(Problem("road_friction", f"got {float(column[IN_ROAD_FRICTION]):g}, expected a friction "
                                    "scale >= 0", column[IN_ROAD_FRICTION]))
        new_gear, gear = column[IN_GEAR], before[IN_GEAR]
        low, high = self._gear_range
        if new_gear != gear and not _whole(new_gear, low, high):
            problems.append(Problem("gear", f"got {float(new_gear):g}, expected an integer gear from {low} (reverse) "
                                    f"to {high} for {self.vehicle.name} (0 = neutral)", new_gear))
        if problems:
            self._table[:, 0] = before  # a step with bad inputs changes nothing
            raise InputError(problems, source="Simulator")

    # -- reading --------------------------------------------------------
    @property
    def t(self) -> float:
        """Simulated time [s]."""
        return float(self._run_data[self._loop.RD_TIME])

    @property
    def inputs(self) -> NamedValues:
        """The inputs held now (a snapshot, SI)."""
        return NamedValues(self._table[:, 0].copy(), _INPUT_INDEX, self.input_units)

    @property
    def state(self) -> NamedValues:
        """The state now, by name (a snapshot; :data:`vdlab.model.state.STATE_NAMES`, SI)."""
        self._require()
        return NamedValues(self._x.copy(), self._state_index, self._state_units)

    @property
    def state_vector(self) -> np.ndarray:
        """The state now [N_STATE] (a copy)."""
        self._require()
        return self._x.copy()

    @property
    def channels(self) -> NamedValues:
        """Every channel at the current time, by name (SI units; a snapshot)."""
        return NamedValues(self.channel_vector, _CHANNEL_INDEX, self._channel_units)

    @property
    def channel_vector(self) -> np.ndarray:
        """Every channel at the current time [N_CHANNELS] (registry order; a copy). NaN when the state is not
        finite."""
        self._require()
        loop = self._loop
        step = int(self._run_data[loop.RD_STEP])
        if self._channels_at != step:
            # the loop's own evaluation of the current step, stopped before it integrates (the total-step count
            # is this step) on a copy of the run data: the run itself is not touched
            np.copyto(self._scratch, self._run_data)
            self._peek_flags[1] = step
            rows, _code, _steps = loop.run_loop(*self._peek_args)
            if rows == 0:
                self._peek[0] = math.nan
            self._channels_at = step
        return self._peek[0].copy()

    def result(self):
        """The rows kept so far (``output_rate``) as a :class:`vdlab.sim.result.Result`."""
        from vdlab.sim.result import Result

        self._require()
        if self.output_rate is None:
            raise VdlabError("Simulator: no rows are kept; create it with output_rate=... to get a result")
        data = np.concatenate(self._rows) if self._rows else np.zeros((0, N_CHANNELS))
        return Result(data, stop_reason=self.stop_reason or "end", stop_time=self.t, vehicle=self.vehicle,
                      notes=self.notes, settings={"dt": self.dt, "method": self.method, "output_rate": self.output_rate,
                                "initial_speed": self.initial["speed"], "initial_gear": self.initial["gear"],
                                "model": "full", "stepped": True})

    # -- linearization --------------------------------------------------
    def linearize(self, outputs=("yaw_rate", "ay"), states=None, inputs=CONTINUOUS_INPUTS) -> Linearization:
        """The linear model about the current state and inputs, by central differences of the compiled
        right-hand side and of its channels (the model's own equations; nothing is stepped).

        ``outputs``: channel names (C, D rows); ``states``: the state names kept (default all; the others are
        held at their values, e.g. leave out the positions ``x``, ``y``, ``yaw`` that the motion does not
        depend on, so that A can be inverted); ``inputs``: the input names (B, D columns; the gear is
        discrete and has none). The relative step is 6e-6 of each value's scale (at least 1); a pedal at a
        bound of its range is differenced one-sided inwards.
        """
        from vdlab.model.derivatives import W_HINT, rhs
        from vdlab.model.equilibrium import fresh_work

        self._require()
        outputs = _select("outputs", outputs, CHANNEL_NAMES)
        states = self.state_names if states is None else _select("states", states, self.state_names)
        inputs = _select("inputs", inputs, CONTINUOUS_INPUTS)
        si = [self._state_index[n] for n in states]
        ci = [_CHANNEL_INDEX[n] for n in outputs]
        P = self.model.P
        work = fresh_work(self.model, self.dt)  # the friction band of a held wheel as the loop sizes it
        loop = self._loop
        rd = self._run_data
        mode = np.array([int(rd[loop.RD_ABS_MODE + i]) for i in range(4)], dtype=np.int64)
        hints = rd[loop.RD_HINT:loop.RD_HINT + 4].copy()
        t = self.t
        args = (P, self.model.tire_model, self.model.tire_p, self.model.tables, self._road, mode, work)
        f = np.zeros(self._n_state)

        def evaluate(x, u):
            work[W_HINT:W_HINT + 4] = hints
            f[:] = 0.0
            rhs(t, x, u, *args, f)
            return f[si].copy(), work[ci].copy()

        x0, u0 = self._x.copy(), self._table[:, 0].copy()
        A = np.zeros((len(si), len(si)))
        C = np.zeros((len(ci), len(si)))
        for col, j in enumerate(si):
            h = _FD_STEP * max(1.0, abs(x0[j]))
            xp, xm = x0.copy(), x0.copy()
            xp[j] += h
            xm[j] -= h
            (fp, yp), (fm, ym) = evaluate(xp, u0), evaluate(xm, u0)
            A[:, col], C[:, col] = (fp - fm) / (2 * h), (yp - ym) / (2 * h)  # central difference
        B = np.zeros((len(si), len(inputs)))
        D = np.zeros((len(ci), len(inputs)))
        for col, name in enumerate(inputs):
            j = _INPUT_INDEX[name]
            h = _FD_STEP * max(1.0, abs(u0[j]))
            up, um = u0.copy(), u0.copy()
            bounded = j in (IN_THROTTLE, IN_BRAKE, IN_CLUTCH)
            low = 0.0 if bounded or j == IN_ROAD_FRICTION else -math.inf
            high = 1.0 if bounded else math.inf
            up[j] = min(u0[j] + h, high)
            um[j] = max(u0[j] - h, low)
            (fp, yp), (fm, ym) = evaluate(x0, up), evaluate(x0, um)
            B[:, col], D[:, col] = (fp - fm) / (up[j] - um[j]), (yp - ym) / (up[j] - um[j])
        return Linearization(A, B, C, D, states, inputs, outputs)

    # -- helpers --------------------------------------------------------
    def _require(self) -> None:
        if not self._ready:
            raise VdlabError("Simulator: call reset() first")

    def _merged_inputs(self, inputs, base: np.ndarray) -> np.ndarray:
        """``base`` with ``inputs`` (mapping or vector) put in, checked as :meth:`step` checks them."""
        self._table[:, 0] = base
        self._set_inputs(inputs)
        gear = self._table[IN_GEAR, 0]
        low, high = self._gear_range
        if not _whole(gear, low, high):
            raise InputError([Problem("gear", f"got {float(gear):g}, expected an integer gear from {low} to {high} for "
                                      f"{self.vehicle.name}", gear)], source="Simulator")
        return self._table[:, 0].copy()

    def _state_from(self, state, x0: np.ndarray) -> np.ndarray:
        if isinstance(state, Mapping):
            x = x0.copy()
            for name, value in state.items():
                if name not in self._state_index:
                    raise InputError([_names_problem("state", name, self.state_names)], source="Simulator")
                x[self._state_index[name]] = value
        else:
            x = np.array(state, dtype=float)
            if x.shape != x0.shape:
                raise InputError([Problem("state", f"got {x.shape[0] if x.ndim == 1 else x.shape} values, expected "
                                          f"{x0.shape[0]} (vdlab.model.state.STATE_NAMES) or a mapping of names",
                                          None)], source="Simulator")
        if not np.all(np.isfinite(x)):
            bad = self.state_names[int(np.flatnonzero(~np.isfinite(x))[0])]
            raise InputError([Problem(f"state.{bad}", "got a non-finite value, expected a finite number",
                                      None)], source="Simulator")
        return x

    def __repr__(self):
        where = f"t = {self.t:.4g} s" if self._ready else "not reset"
        return f"Simulator({self.vehicle.name!r}, dt={self.dt:g}, method={self.method!r}, {where})"


def _rate_of(dt) -> float | str:
    """The step rate 1/dt as an output rate (what check_execution accepts whatever dt's form)."""
    from vdlab.units import UnitError, to_si

    try:
        return 1.0 / to_si(dt, "s")
    except (UnitError, TypeError, ZeroDivisionError):
        return 1.0  # dt itself is reported


def _whole(value, low: int, high: int) -> bool:
    """Whether ``value`` is a whole number from ``low`` to ``high`` (a gear)."""
    return math.isfinite(value) and value == int(value) and low <= value <= high


def _checked(check, *args, **kwargs):
    try:
        return check(*args, **kwargs)
    except InputError as exc:
        raise InputError(exc.problems, source="Simulator") from None


def _select(field: str, names, valid) -> tuple[str, ...]:
    if isinstance(names, str):
        names = (names,)
    names = tuple(names)
    for name in names:
        if name not in valid:
            raise InputError([_names_problem(field, name, valid)], source="Simulator")
    if not names:
        raise InputError([Problem(field, "got no names, expected at least one", names)], source="Simulator")
    return names

