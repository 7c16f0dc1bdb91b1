"""Speed and memory of the compiled vehicle simulation (a report, not a timed test).

The benchmark maneuver is the library's ``sine_steer_80`` (10 s of sine
steering at 80 km/h) on the ``suv`` (Magic Formula 6.1 sample tire) with
100 Hz output: the defaults (AB3 at dt = 1 ms), and RK4 at 1 ms and 5 ms.
One table, measured in one run: (a) the run after compilation in each of
these settings, with its accuracy against RK4 at 0.1 ms, (b) the same model
uncompiled, (c) compile time cold and cached, (d) CommonRoad's multi-body model, (e) the closed-loop ISO 3888-1
double lane change against the open loop, (h) that run with the ESC on against off, (i) with ESC and traction
control on against both off, (j) the open-loop run with every K&C curve and compliance on against off, (f) the
whole ``vdlab run``
command with and without plots, (g) memory of a 60-s run against a process
that only loads numba, (h) where the time of one run goes (Python set-up,
tire kernel, rest of the right-hand side, integrator). Each measurement that needs a fresh process runs
this file again as a child (``--child MODE``) so that nothing is shared
with the parent.

Run: ``.venv/bin/python benchmarks/bench_core.py`` (or ``make bench``);
``--quick`` uses fewer repetitions.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))  # bench_tires's compiled four-tire loop
VEHICLE = "suv"
MANEUVER = "sine_steer_80"
DT = 1e-3
DT_COARSE = 5e-3  # RK4 at 5 ms: bench_integrators.py shows it within 0.00014 % of a 0.1 ms reference here
REFERENCE_DT = 1e-4  # the accuracy reference (as in bench_integrators.py)
ACCURACY_CHANNELS = ("yaw_rate", "ay", "roll", "sideslip")
RATE = 100.0
NOJIT_DURATION = 0.2  # s simulated uncompiled, scaled to the 10 s run
MEMORY_DURATION = 60.0  # s simulated for the memory measurement
RUN_TARGET_S, RUN_GOAL_S = 0.050, 0.010  # the 10-s benchmark run after compilation
CLI_TARGET_S = 2.0
MEMORY_INCREMENT_TARGET_MB = 30.0  # VmRSS over a process that only loads numba (the floor)
COMMONROAD_TARGET = 5.0  # vdlab at least this many times faster
CLOSED_LOOP_TARGET = 1.5  # closed-loop cost per simulated second at most this many times the open loop's
ESC_TARGET = 1.2  # the closed-loop run with the stability control on at most this many times the run without
TRACTION_TARGET = 1.2  # the closed-loop run with ESC and traction control on at most this many times without both
KC_TARGET = 1.3  # the 10-s run with every K&C curve and compliance on at most this many times the run without
# a full K&C set (kinematics.py) in the schema's typical ranges, per axle: curves, compliance steer and camber
# under lateral and longitudinal force, wheel-centre compliances
KC_ON = {"camber_gain": -0.8, "camber_gain_quadratic": 4.0, "bump_steer": -0.1, "caster_gain": 0.3,
         "track_change": 0.1, "longitudinal_wheel_movement": 0.1, "lateral_force_compliance_steer": -2e-6,
         "lateral_force_compliance_camber": -2e-6, "aligning_moment_compliance_steer": 5e-5,
         "aligning_moment_compliance_camber": 5e-5,
         "longitudinal_force_compliance_steer": -1e-6, "longitudinal_force_compliance_camber": 1e-6,
         "lateral_compliance": 5e-7, "longitudinal_compliance": 2e-6}


def _vehicle():
    """The benchmark vehicle: the SUV (MF tires) or, where it is missing, the compact car with MF tires."""
    import vdlab

    if VEHICLE in vdlab.list_vehicles():
        return vdlab.load_vehicle(VEHICLE)
    tir = str(ROOT / "src/vdlab/library/tires/MagicFormula61_Parameters.tir")
    car = vdlab.load_vehicle("compact_hatchback")
    return car.with_changes({"tire.front.model": "mf", "tire.front.tir_file": tir,
                             "tire.rear.model": "mf", "tire.rear.tir_file": tir})


def _run(duration: float | None = None, dt: float = DT, rate: float = RATE, method: str | None = None):
    from vdlab.sim.simulate import simulate

    return simulate(_vehicle(), MANEUVER, duration=duration, dt=dt, output_rate=rate, method=method)


def _best(fn, repeats: int) -> tuple[float, object]:
    """Smallest wall time of ``repeats`` calls [s] and the last result."""
    best, out = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def accuracy(dt: float, method: str | None = None) -> float:
    """Largest error of yaw rate, ay, roll and sideslip with ``method`` at step ``dt`` against RK4 at 0.1 ms,
    relative to each channel's peak (the measure of bench_integrators.py), on the 50 Hz output grid."""
    import numpy as np

    ref = _run(dt=REFERENCE_DT, rate=50.0, method="rk4")
    res = _run(dt=dt, rate=50.0, method=method)
    n = min(len(ref), len(res))
    worst = 0.0
    for name in ACCURACY_CHANNELS:
        a, b = res.data[:n, res._index(name)], ref.data[:n, ref._index(name)]
        worst = max(worst, float(np.max(np.abs(a - b)) / np.max(np.abs(b))))
    return worst


def closed_loop_maneuver():
    """The ISO 3888-1 double lane change at 80 km/h as one closed-loop run (as a trial of
    :mod:`vdlab.maneuvers.standard.lane_change` builds it: 60 m lead-in, the track, 40 m run-out)."""
    import numpy as np

    from vdlab.maneuvers import ClosedLoop
    from vdlab.maneuvers.closed_loop import DriverSettings
    from vdlab.maneuvers.iso3888 import iso3888_1

    speed = 80 / 3.6
    lead_in, run_out = 60.0, 40.0
    track = iso3888_1(_vehicle().data.general.width)
    x, y = track.centreline(spacing=0.5, lead_in=lead_in, run_out=run_out)
    return ClosedLoop(path=np.column_stack((x + lead_in, y)), speed=speed, initial_speed=speed,
                      duration=(lead_in + track.length + run_out) / speed, name="iso3888_1_80",
                      stop_at_path_end=True, driver=DriverSettings(min_preview=3.0))


def _switch_cost(man, repeats: int, switches: tuple[str, ...]):
    """The closed-loop run ``man`` with the control ``switches`` (brakes.* flags) all on against all off, same
    vehicle and step, timed in turn: (best wall time on [s], the ratio of the best wall times, the "on" Result)."""
    from vdlab.sim.simulate import simulate

    cars = {on: _vehicle().with_changes({f"brakes.{name}": on for name in switches}) for on in (False, True)}
    walls = {False: math.inf, True: math.inf}
    runs = {on: simulate(cars[on], man, dt=DT, output_rate=RATE) for on in (False, True)}  # loads the kernels
    for _ in range(repeats):
        for on in (False, True):
            wall, runs[on] = _best(lambda: simulate(cars[on], man, dt=DT, output_rate=RATE), 1)
            walls[on] = min(walls[on], wall)
    return walls[True], walls[True] / walls[False], runs[True]


def kc_cost(repeats: int) -> tuple[str, str, str]:
    """(j) The 10-s benchmark run with every K&C curve and compliance on (KC_ON, both axles) against all of them
    off, same vehicle and step, timed in turn: the ratio of the best wall times."""
    from vdlab.sim.simulate import simulate

    from vdlab.params.schema import kc_off

    # off: both axles' K&C switched off (the library car's own data unused); on: every curve and compliance
    on = {f"suspension.{axle}.{name}": value for axle in ("front", "rear") for name, value in KC_ON.items()}
    cars = {False: _vehicle().with_changes(kc_off()), True: _vehicle().with_changes(on)}
    walls = {False: math.inf, True: math.inf}
    for on in (False, True):
        simulate(cars[on], MANEUVER, dt=DT, output_rate=RATE)  # loads the kernels
    for _ in range(repeats):
        for on in (False, True):
            wall, _res = _best(lambda: simulate(cars[on], MANEUVER, dt=DT, output_rate=RATE), 1)
            walls[on] = min(walls[on], wall)
    ratio = walls[True] / walls[False]
    verdict = "meets" if ratio <= KC_TARGET else "misses"
    return (f"(j) the {MANEUVER} run with K&C curves and compliances on against off (one tire pass; the compliance "
            "camber's fixed point with the tire linearised in camber)", f"{walls[True] * 1e3:.0f} ms",
            f"{ratio:.2f}x the run without ({verdict} the ≤ {KC_TARGET:g} target)")


def traction_cost(man, repeats: int) -> tuple[str, str, str]:
    """(i) The closed-loop run ``man`` with the stability and the traction control on against both off, timed in
    turn as (h): the ratio of the best wall times, and how long the traction control intervened."""
    wall, ratio, run = _switch_cost(man, repeats, ("esc_enabled", "tcs_enabled"))
    active = float(run.df["tcs_active"].mean() * run.stop_time)
    verdict = "meets" if ratio <= TRACTION_TARGET else "misses"
    return (f"(i) the run of (e) with ESC and traction control on against both off ({active:.2f} s of traction "
            "control intervention)", f"{wall * 1e3:.0f} ms",
            f"{ratio:.2f}x the run without ({verdict} the ≤ {TRACTION_TARGET:g} target)")


def esc_cost(man, repeats: int) -> tuple[str, str, str]:
    """(h) The closed-loop run ``man`` with the stability control on against off, same vehicle and step, timed in
    turn: the ratio of the best wall times, and how long the ESC intervened."""
    wall, ratio, run = _switch_cost(man, repeats, ("esc_enabled",))
    active = float(run.df["esc_active"].mean() * run.stop_time)
    verdict = "meets" if ratio <= ESC_TARGET else "misses"
    return (f"(h) the run of (e) with the ESC on against off ({active:.2f} s of ESC intervention)",
            f"{wall * 1e3:.0f} ms", f"{ratio:.2f}x the run without ({verdict} the ≤ {ESC_TARGET:g} target)")


def _status_kb() -> dict:
    """VmRSS, RssAnon, RssFile and VmHWM of this process [kB] from /proc/self/status."""
    found = {}
    with open("/proc/self/status", encoding="ascii") as f:
        for line in f:
            key, _, value = line.partition(":")
            if key in ("VmRSS", "RssAnon", "RssFile", "VmHWM"):
                found[key] = int(value.split()[0])
    return found


# -- where the time of one run goes ---------------------------------------------

def _rhs_loop_kernel():
    """A compiled loop of n rhs evaluations at one state (the stages write into ``work``: nothing is hoisted)."""
    from vdlab.jit import jit
    from vdlab.model.derivatives import rhs

    @jit(cache=False)
    def rhs_loop(n, x, u, P, tire_model, tire_p, tables, road, mode, work, xdot):
        acc = 0.0
        for i in range(n):
            rhs(i * 1e-6, x, u, P, tire_model, tire_p, tables, road, mode, work, xdot)
            acc += xdot[0]
        return acc

    return rhs_loop


def time_budget(repeats: int) -> list[tuple[str, str, str]]:
    """Where one default run's wall time goes: the Python set-up of simulate() (prepare_run), the step
    check, the compiled loop split into the tire kernel (the vehicle's four-tire call timed alone over as many
    evaluations as the run makes), the rest of the rhs and the integrator with the loop's own work (inputs,
    driver, discrete states, recording, stop checks), and the Result."""
    import numpy as np

    from bench_tires import lane_loop
    from vdlab.model.derivatives import new_work
    from vdlab.model.pack import P_TIRE_PRESSURE
    from vdlab.sim import stability
    from vdlab.sim.loop import simulate_arrays
    from vdlab.sim.simulate import prepare_run

    vehicle = _vehicle()
    total = _best(lambda: _run(), repeats)[0]
    t_setup, setup = _best(lambda: prepare_run(vehicle, MANEUVER, dt=DT, output_rate=RATE), repeats)
    ex = setup.ex
    table = np.ascontiguousarray(setup.table)
    t_check = _best(lambda: stability.check_step(setup.model, setup.x0, table[:, 0], DT, ex["method"]), repeats)[0]
    t_arrays = _best(lambda: simulate_arrays(setup.model, setup.x0, table, setup.input_dt, DT, ex["duration"],
                                             RATE, method=ex["method"]), repeats)[0]
    t_loop = t_arrays - t_check
    n = int(round(ex["duration"] / DT))  # AB3: about one rhs evaluation a step (Heun's two around discrete changes)
    model = setup.model
    rhs_loop = _rhs_loop_kernel()
    work, xdot, mode = new_work(model.tire_p), np.zeros_like(setup.x0), np.zeros(4, dtype=np.int64)
    args = (setup.x0, table[:, 0].copy(), model.P, model.tire_model, model.tire_p, model.tables, model.road, mode,
            work, xdot)
    rhs_loop(10, *args)
    t_rhs = _best(lambda: rhs_loop(n, *args), repeats)[0]
    pressure = float(model.P[P_TIRE_PRESSURE])  # the run's own (0: the tire file's)
    lane_loop(model.tire_model, model.tire_p, 10, pressure)
    t_tire = _best(lambda: lane_loop(model.tire_model, model.tire_p, n, pressure), repeats)[0]
    rest = total - t_setup - t_arrays

    def share(t):
        return f"{t / total * 100:.0f} % of the run"

    return [
        (f"(h) where the time of the default run goes ({total * 1e3:.0f} ms, best of {repeats} each part)", "", ""),
        ("    Python set-up of simulate(): checks, packing, input table, equilibrium", f"{t_setup * 1e3:.1f} ms",
         share(t_setup)),
        ("    the step's stability check (Python, before the loop)", f"{t_check * 1e3:.1f} ms", share(t_check)),
        (f"    tire kernel: the vehicle's four-tire call alone, {n} evaluations", f"{t_tire * 1e3:.1f} ms",
         share(t_tire)),
        (f"    rest of the right-hand side ({n} evaluations less their tires)", f"{(t_rhs - t_tire) * 1e3:.1f} ms",
         share(t_rhs - t_tire)),
        ("    integrator and the loop's own work (inputs, driver, discrete states, rows, stop checks)",
         f"{(t_loop - t_rhs) * 1e3:.1f} ms", share(t_loop - t_rhs)),
        ("    the Result, range warnings and the rest", f"{rest * 1e3:.1f} ms", share(rest)),
    ]


# -- children: one measurement each, printed as JSON on the last line ----------

def child(mode: str) -> None:
    t0 = time.perf_counter()
    if mode == "compile":  # import + pack + compile (or load from cache) + a 10 ms run
        _run(duration=0.01)
        print(json.dumps({"seconds": time.perf_counter() - t0}))
    elif mode == "nojit":
        _run(duration=0.01)  # the Python set-up, outside the timed part
        t1 = time.perf_counter()
        _run(duration=NOJIT_DURATION)
        print(json.dumps({"seconds": time.perf_counter() - t1}))
    elif mode == "memory":
        _run(duration=0.01)  # libraries and compiled code loaded
        before = _status_kb()
        result = _run(duration=MEMORY_DURATION)
        after = _status_kb()
        print(json.dumps({"before": before, "after": after, "rows": len(result), "stop": result.stop_reason}))
    elif mode == "numba-only":  # the floor of any numba process: import numba, one trivial cached function
        import numba

        cache = tempfile.mkdtemp(prefix="vdlab-numba-floor-")
        numba.config.CACHE_DIR = cache

        @numba.njit(cache=True)
        def twice(x):
            return 2.0 * x

        twice(1.0)
        print(json.dumps({"after": _status_kb()}))
        shutil.rmtree(cache, ignore_errors=True)
    else:
        raise SystemExit(f"unknown child mode {mode!r}")


def _child(mode: str, env_extra: dict | None = None, timeout: float = 900) -> dict:
    env = {**os.environ, **(env_extra or {})}
    proc = subprocess.run([sys.executable, __file__, "--child", mode], capture_output=True, text=True, env=env,
                          timeout=timeout, cwd=ROOT)
    if proc.returncode != 0:
        raise RuntimeError(f"child {mode} failed:\n{proc.stderr[-3000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


# -- the CommonRoad multi-body model on a comparable maneuver -------------------

def commonroad_seconds(duration: float = 10.0, repeats: int = 1) -> tuple[float, str] | None:
    """Time of CommonRoad's multi-body model (``vehicle_dynamics_mb`` with scipy ``odeint``, as its
    examples do) through 10 s of sine steering at 80 km/h: road-wheel angle 25°/15 (the steering-wheel
    amplitude over a typical ratio) at 0.5 Hz from 1 s, zero longitudinal acceleration, output every
    10 ms. Returns None when the package is missing."""
    try:
        from scipy.integrate import odeint
        from vehiclemodels.init_mb import init_mb
        from vehiclemodels.parameters_vehicle2 import parameters_vehicle2
        from vehiclemodels.vehicle_dynamics_mb import vehicle_dynamics_mb
    except ImportError:
        return None
    import math

    import numpy as np

    p = parameters_vehicle2()
    amplitude, freq, start = math.radians(25.0) / 15.0, 0.5, 1.0
    w = 2 * math.pi * freq

    def rhs(x, t):
        steer_rate = amplitude * w * math.cos(w * (t - start)) if t >= start else 0.0  # d/dt of A sin(w(t - t0))
        return vehicle_dynamics_mb(x, [steer_rate, 0.0], p)

    x0 = init_mb([0.0, 0.0, 0.0, 80 / 3.6, 0.0, 0.0, 0.0], p)
    t = np.arange(0.0, duration + 1e-9, 0.01)
    seconds, x = _best(lambda: odeint(rhs, x0, t), repeats)
    return seconds, f"final speed {math.hypot(x[-1, 3], x[-1, 10]) * 3.6:.1f} km/h"


# -- the report ----------------------------------------------------------------

def _cli_command() -> list[str]:
    vdlab_exe = Path(sys.executable).with_name("vdlab")
    if vdlab_exe.exists():
        probe = subprocess.run([str(vdlab_exe), "run", "--help"], capture_output=True, text=True)
        if probe.returncode == 0:
            return [str(vdlab_exe), "run"]
    return [sys.executable, "-m", "vdlab.cli", "run"]


def _wait_for_idle_cpus(timeout: float = 10.0, busy: float = 0.1) -> bool:
    """Wait until the CPUs were less than ``busy`` busy over half a second (Linux ``/proc/stat``), at most
    ``timeout`` s; returns whether they were. The whole command is a wall time over two processes: on a
    shared two-core machine, one other busy job lengthens it by up to half."""
    def ticks():
        with open("/proc/stat") as f:
            values = [int(v) for v in f.readline().split()[1:]]
        return sum(values), values[3] + values[4]  # all, idle + iowait

    if not os.path.exists("/proc/stat"):
        return False
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        total0, idle0 = ticks()
        time.sleep(0.5)
        total1, idle1 = ticks()
        if 1.0 - (idle1 - idle0) / max(1, total1 - total0) < busy:
            return True
    return False


def _cli_seconds(command: list[str], plots: str, repeats: int) -> tuple[float, float, int, str]:
    """Best and median wall time of the whole command with a warm cache (one run before warms it), each run
    started once the CPUs are idle where they become so within 10 s; and how many runs were started so."""
    with tempfile.TemporaryDirectory() as out:
        args = [*command, MANEUVER, "--vehicle", VEHICLE if VEHICLE in _library() else "compact_hatchback",
                "--out", out, "--plots", plots]
        subprocess.run(args, capture_output=True, text=True, cwd=ROOT)  # warms the numba and vehicle caches
        times, idle = [], 0
        for _ in range(repeats):
            idle += _wait_for_idle_cpus()
            t0 = time.perf_counter()
            proc = subprocess.run(args, capture_output=True, text=True, cwd=ROOT)
            times.append(time.perf_counter() - t0)
    status = "" if proc.returncode == 0 else f" (exit {proc.returncode}: {proc.stderr.strip()[-200:]})"
    return min(times), sorted(times)[len(times) // 2], idle, status


def main(quick: bool = False) -> None:
    from rich.console import Console
    from rich.table import Table

    console = Console()
    repeats = 3 if quick else 7
    rows: list[tuple[str, str, str]] = []
    mb = 1024.0

    console.print(f"vdlab core benchmark: {MANEUVER} on {_vehicle().name}, the default method (AB3) at "
                  f"dt = {DT * 1e3:g} ms, RK4 at {DT * 1e3:g} and {DT_COARSE * 1e3:g} ms, output {RATE:g} Hz")
    t0 = time.perf_counter()
    result = _run()  # compiles (or loads the cache) on the first call
    first = time.perf_counter() - t0
    sim_time = float(result.stop_time)
    default_method = result.settings["method"]
    # (a) the benchmark run after compilation: the defaults, and RK4 at 1 ms and 5 ms
    cases = ((None, DT), ("rk4", DT), ("rk4", DT_COARSE))
    walls = {}
    for method, dt in cases:
        _run(dt=dt, method=method)
    for _ in range(repeats):  # the cases in turn, round after round: the shared machine drifts
        for method, dt in cases:
            wall, res = _best(lambda: _run(dt=dt, method=method), 1)
            assert res.stop_reason == "end", res.stop_reason
            walls[method, dt] = min(walls.get((method, dt), math.inf), wall)
    for method, dt in cases:
        wall = walls[method, dt]
        err = accuracy(dt, method)
        verdict = "meets" if wall <= RUN_TARGET_S else "misses"
        goal = "meets" if wall <= RUN_GOAL_S else "misses"
        name = f"the default, {default_method}" if method is None else method
        rows.append((f"(a) {sim_time:g}-s run after compilation, {name} at dt = {dt * 1e3:g} ms (best of "
                     f"{repeats}), simulate() end to end", f"{wall * 1e3:.0f} ms",
                     f"{sim_time / wall:.0f}x real time; {verdict} the {RUN_TARGET_S * 1e3:g} ms target, {goal} "
                     f"the {RUN_GOAL_S * 1e3:g} ms goal; max error {err * 100:.4f} % of peak vs RK4 at 0.1 ms "
                     "(yaw rate, ay, roll, sideslip)"))
    wall = walls[None, DT]
    rows.append(("    first call in this process", f"{first:.2f} s", "includes compiling or loading the cache"))

    rows += time_budget(repeats)
    rows.append(kc_cost(repeats))

    # (b) uncompiled
    nojit = _child("nojit", {"NUMBA_DISABLE_JIT": "1"})["seconds"]
    scaled = nojit * sim_time / NOJIT_DURATION
    rows.append((f"(b) uncompiled (NUMBA_DISABLE_JIT=1), {NOJIT_DURATION:g} s at 1 ms scaled to {sim_time:g} s",
                 f"{scaled:.0f} s", f"compiled is {scaled / wall:.0f}x faster (at 1 ms)"))

    # (c) compile time
    cache = tempfile.mkdtemp(prefix="vdlab-numba-")
    try:
        cold = _child("compile", {"NUMBA_CACHE_DIR": cache})["seconds"]
        cached = min(_child("compile", {"NUMBA_CACHE_DIR": cache})["seconds"] for _ in range(2))
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    rows.append(("(c) start-up, cold cache (import, compile, 10 ms run)", f"{cold:.1f} s", "fresh NUMBA_CACHE_DIR"))
    rows.append(("    start-up, cached (import, load, 10 ms run)", f"{cached:.2f} s", f"{cold / cached:.0f}x less"))

    # (d) CommonRoad
    cr = commonroad_seconds(sim_time, repeats=2 if quick else 3)
    if cr is None:
        rows.append(("(d) CommonRoad multi-body model (odeint)", "skipped",
                     "install it: pip install 'vdlab[bench]' (commonroad-vehicle-models)"))
    else:
        seconds, note = cr
        ratios = ", ".join(f"{seconds / walls[m, dt]:.1f}x with {m or default_method} at {dt * 1e3:g} ms"
                           for m, dt in cases)
        verdict = "meets" if seconds / walls[None, DT] >= COMMONROAD_TARGET else "misses"
        rows.append((f"(d) CommonRoad vehicle_dynamics_mb + odeint, the same sine steer over {sim_time:g} s",
                     f"{seconds * 1e3:.0f} ms", f"vdlab {ratios} faster ({verdict} the {COMMONROAD_TARGET:g}x "
                     f"target); {note}"))

    # (e) closed loop vs open loop, per simulated second, same vehicle and step
    from vdlab.sim.simulate import simulate

    man = closed_loop_maneuver()
    closed = simulate(_vehicle(), man, dt=DT, output_rate=RATE)
    cl_wall = ol_wall = math.inf
    for _ in range(repeats):  # closed and open loop in turn: the ratio of two runs far apart drifts with the machine
        wall_c, closed = _best(lambda: simulate(_vehicle(), man, dt=DT, output_rate=RATE), 1)
        cl_wall = min(cl_wall, wall_c)
        ol_wall = min(ol_wall, _best(lambda: _run(dt=DT), 1)[0])
    cl_time = float(closed.stop_time)
    ratio = (cl_wall / cl_time) / (ol_wall / sim_time)
    verdict = "meets" if ratio <= CLOSED_LOOP_TARGET else "misses"
    rows.append((f"(e) closed loop: ISO 3888-1 at 80 km/h, {cl_time:.1f} s (stop: {closed.stop_reason}), dt = 1 ms",
                 f"{cl_wall * 1e3:.0f} ms", f"{ratio:.2f}x the open loop's cost per simulated second ({verdict} "
                 f"the ≤ {CLOSED_LOOP_TARGET:g} target)"))

    rows.append(esc_cost(man, repeats))
    rows.append(traction_cost(man, repeats))

    # (f) the whole command
    command = _cli_command()
    shown = " ".join(Path(command[0]).name if i == 0 else a for i, a in enumerate(command))
    repeats = 5 if quick else 9
    for plots in ("main", "none"):
        cli, median, idle, status = _cli_seconds(command, plots, repeats)
        verdict = "meets" if cli <= CLI_TARGET_S else "misses"
        rows.append((f"(f) whole process: {shown} {MANEUVER} --vehicle {VEHICLE} --plots {plots}, warm cache",
                     f"{cli:.2f} s", f"{verdict} the {CLI_TARGET_S:g} s target (best of {repeats}, median "
                     f"{median:.2f} s; {idle} of the runs started on idle CPUs){status}"))

    # (g) memory
    mem = _child("memory")
    floor = _child("numba-only")["after"]
    after, before = mem["after"], mem["before"]
    increment = (after["VmRSS"] - floor["VmRSS"]) / mb
    verdict = "meets" if increment <= MEMORY_INCREMENT_TARGET_MB else "misses"
    rows.append((f"(g) memory after a {MEMORY_DURATION:g}-s run at {RATE:g} Hz ({mem['rows']} rows): VmRSS / "
                 "RssAnon / RssFile", f"{after['VmRSS'] / mb:.0f} / {after['RssAnon'] / mb:.0f} / "
                 f"{after['RssFile'] / mb:.0f} MB",
                 f"peak VmHWM {after['VmHWM'] / mb:.0f} MB; the run itself adds "
                 f"{(after['VmRSS'] - before['VmRSS']) / mb:.0f} MB to the loaded process"))
    rows.append(("    a process that only imports numba and calls one cached function", f"{floor['VmRSS'] / mb:.0f} / "
                 f"{floor['RssAnon'] / mb:.0f} / {floor['RssFile'] / mb:.0f} MB",
                 f"vdlab adds {increment:.0f} MB VmRSS ({(after['RssAnon'] - floor['RssAnon']) / mb:.0f} MB "
                 f"anonymous) to this floor: {verdict} the ≤ {MEMORY_INCREMENT_TARGET_MB:g} MB target"))

    table = Table(title="vdlab core benchmark")
    for col in ("measurement", "value", "comparison"):
        table.add_column(col)
    for row in rows:
        table.add_row(*row)
    console.print(table)


def _library() -> list[str]:
    import vdlab

    return vdlab.list_vehicles()


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "--child":
        child(sys.argv[2])
    else:
        main(quick="--quick" in sys.argv)
