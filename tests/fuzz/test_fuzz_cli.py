"""Fuzzing every ``vdlab`` command: hypothesis-generated arguments and option values.

Each example picks a command of the live command line (walked from the
Typer app, so a new command or option is fuzzed without a change here) and
fills its arguments and a random subset of its options with values drawn
from hostile strings (rich markup, escape sequences, control characters,
path traversal, very long text), unit strings with numbers out of any range
(``"1e400 km/h"``, ``"-5 s"``, ``"nan Hz"``), paths (missing, a folder, an
empty or garbage file, a valid maneuver file with a hostile name) and plain
numbers.

Property: the command ends with status 0 (or 1 for a sweep with failed
cases, as documented), or 2 for an input error whose message fits on a
screen; never a traceback, never a hang (an alarm fails an example that
takes more than :data:`HANG_SECONDS`).

Budget: ``VDLAB_FUZZ_SECONDS`` (default 15 s) for the whole campaign,
shared by the tests below; the examples tried and their outcomes are
printed at the end (``pytest -s`` shows them). The full model's compiled
loop is replaced by a fake one that returns a few rows (the model is
tested elsewhere; here the command line around it is), and every file goes
to a temporary folder, which is also the working directory.
"""

from __future__ import annotations

import collections
import os
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import typer.main
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from vdlab.cli import app

BUDGET = float(os.environ.get("VDLAB_FUZZ_SECONDS", "15"))
HANG_SECONDS = 60  # a command that runs longer than this on fuzzed input counts as a hang
SCREEN_LINES, SCREEN_CHARS = 40, 6000  # an input error's message fits on one screen
OUTCOMES: collections.Counter = collections.Counter()
runner = CliRunner()

HOSTILE = ["[/]", "[bold red]x", "[/red]\\", "\x1b[2J\x1b[H", "a\x07b\x00c", "\u202eevil", ":warning:", "",
           " ", "-", "--", "=", "x=1", "../../x", "/", ".", "..", "é", "nan", "inf", "-inf", "-1", "0", "1e400",
           "1e-400", "true", "[1, 2]", "'", '"', "%s%n", "{}", "A" * 3000, "1.25x", "-1x", "0x", "1e9x"]
UNITS = ["", "s", "ms", "km/h", "m/s", "deg", "rad", "Hz", "kg", "N/m", "kN/m", "rpm", "m/s^2", "x", "parsec",
         "degC", "%"]
REAL_PATHS = ["general.mass", "suspension.front.spring_rate", "suspension.rear.spring_rate", "tire.front.model",
              "brakes.abs_enabled", "info.name", "steering.ratio", "engine.torque_curve_speed", "nope.nothing"]
MANEUVERS = ["step_steer", "sine_steer_80", "coast_down", "straight_braking", "double_lane_chang"]
MODELS = ["kinematic", "linear_single_track", "single_track", "full"]
METRICS = ["max_yaw_rate", "max_ay", "final_speed", "max_roll_rate", "mean_ax", "min_", "max_nothing",
           "understeer_gradient"]

numbers = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                    st.integers(-10 ** 30, 10 ** 30).map(str))
unit_strings = st.builds(lambda n, u: f"{n} {u}".strip(), numbers, st.sampled_from(UNITS))
text = st.one_of(st.sampled_from(HOSTILE), st.text(max_size=30),
                 st.text(alphabet=st.characters(min_codepoint=0, max_codepoint=0x2fff), max_size=8))
values = st.one_of(text, unit_strings, numbers)


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A temporary working folder with the files the paths are drawn from; the full model's loop faked."""
    from vdlab.sim import simulate as sim_module

    root = tmp_path_factory.mktemp("fuzz")
    (root / "empty.toml").write_text("")
    (root / "garbage.toml").write_bytes(b"\xff\xfe[[[ = \x00")
    (root / "garbage.tir").write_text("[MODEL]\nFITTYP = 'x'\n")
    (root / "folder.toml").mkdir()
    (root / "hostile_maneuver.toml").write_text(
        '[maneuver]\nname = "../../[/]\\u001b[2J"\ndescription = "[bold]"\nduration = "0.5 s"\n'
        'initial_speed = "40 km/h"\n[steering_wheel]\ntype = "step"\nto = "5 deg"\ntime = "0.1 s"\n')
    from vdlab.params import load_vehicle

    load_vehicle("compact_hatchback").with_changes({"info.name": "[/]\x1b[2J" + "n" * 500}).save(
        root / "hostile_car.toml")
    real_backend = sim_module._backend
    sim_module._backend = _fake_backend
    before = Path.cwd()
    os.chdir(root)
    try:
        yield root
    finally:
        os.chdir(before)
        sim_module._backend = real_backend
        print(f"\nCLI fuzz: {sum(OUTCOMES.values())} commands tried in {BUDGET:g} s of budget; outcomes "
              f"(command, exit status): {dict(sorted(OUTCOMES.items()))}", file=sys.stderr)


def _fake_backend():
    """The compiled loop replaced: a few rows of the steering signal, at the requested rate."""
    from vdlab.sim import inputs as layout
    from vdlab.sim.channels import CHANNELS, channel_index

    def run(model, x0, table, input_dt, dt, duration, output_rate, stop_on_standstill=False, progress=None,
            method=None):
        rows = 20
        out = np.zeros((rows, len(CHANNELS)))
        out[:, channel_index("time")] = np.linspace(0.0, duration, rows)
        column = np.linspace(0, table.shape[1] - 1, rows).astype(int)
        out[:, channel_index("steering_wheel_angle")] = table[layout.IN_STEERING_WHEEL, column]
        if progress:
            progress(duration, duration)
        return out, "end", duration

    return (lambda vehicle: vehicle), (lambda model, v, g, inputs=None: np.zeros(2)), run


def _leaves(command, path=()):
    if getattr(command, "commands", None):
        for name, sub in command.commands.items():
            yield from _leaves(sub, (*path, name))
    else:
        yield path, command


LEAVES = dict(_leaves(typer.main.get_command(app)))
# `compile` takes no input and runs the real model, which the faked loop cannot stand in for (it is tested in
# tests/test_cli_compile.py)
CHEAP = [p for p in LEAVES if p[0] not in ("run", "sweep", "compare", "theory", "compile")]


def _paths(root: Path):
    names = ["empty.toml", "garbage.toml", "garbage.tir", "folder.toml", "hostile_maneuver.toml",
             "hostile_car.toml", "missing.toml", "missing/dir/x.toml"]
    return st.one_of(st.sampled_from([str(root / n) for n in names]), st.sampled_from(names), text)


def _value_for(option: str, root: Path):
    """What to draw for an option or argument, from its name."""
    vehicles = st.one_of(st.sampled_from(["compact_hatchback", "suv", "compact_hatchbak"]), _paths(root))
    return {
        "vehicle": vehicles, "--vehicle": vehicles, "--from": vehicles, "file": _paths(root), "tire": st.one_of(
            st.sampled_from(["dugoff", "pacejka89", "mf", "pacejka"]), _paths(root)),
        "maneuver": st.one_of(st.sampled_from(MANEUVERS), _paths(root)), "name": st.one_of(
            st.sampled_from(MANEUVERS + ["constant_radius"]), text),
        "--set": st.builds(lambda p, v: f"{p}={v}", st.sampled_from(REAL_PATHS), values),
        "--param": st.builds(lambda p, vs: f"{p}={','.join(vs)}", st.sampled_from(REAL_PATHS),
                             st.lists(values, min_size=0, max_size=3)),
        "--metric": st.one_of(st.sampled_from(METRICS), text),
        "--model": st.one_of(st.sampled_from(MODELS[:3]), text),
        "--models": st.lists(st.one_of(st.sampled_from(MODELS), text), min_size=0, max_size=3).map(",".join),
        "--plots": st.one_of(st.just("none"), text.filter(lambda t: t not in ("main", "all"))),
        "--workers": st.sampled_from(["1", "0", "-1", "x", "3.5", "1e9"]) if option == "--workers" else values,
        "--scheduler": text.filter(lambda t: "://" not in t),  # a reachable-looking address waits 10 s
        "--format": st.one_of(st.sampled_from(["csv", "csv,mat", "xls", "", "csv,,parquet"]), text),
        "--loads": st.one_of(st.lists(numbers, max_size=4).map(",".join), text),
        "--port": st.sampled_from(["0", "-1", "65536", "99999999999", "x", "8050"]),
    }.get(option, values)


def _args(leaf: tuple, root: Path):
    """A strategy for the argv of one command: its arguments, then a subset of its options."""
    command = LEAVES[leaf]
    parts = []
    for param in command.params:
        name = param.opts[0] if param.opts else param.name
        if param.param_type_name == "argument":
            parts.append(_value_for(param.name, root).map(lambda v: [v]))
        elif name in ("--help", "--out"):
            continue
        elif getattr(param, "is_flag", False):
            parts.append(st.sampled_from([[], [name]]))
        else:
            repeat = 3 if getattr(param, "multiple", False) else 1
            parts.append(st.lists(_value_for(name, root).map(lambda v, n=name: [n, v]), max_size=repeat)
                         .map(lambda pairs: [x for pair in pairs for x in pair]))
    out_option = [["--out", str(root / "out" / f"{'_'.join(leaf)}")]] if any(
        p.opts and p.opts[0] == "--out" for p in command.params) else []
    extra = []
    if leaf == ("run",):  # options vdlab run does not know: characteristic values of the maneuver
        extra = [st.lists(st.sampled_from(["--ay-step", "--side", "--radius", "--x"]).flatmap(
            lambda o: values.map(lambda v: [o, v])), max_size=2).map(lambda ps: [x for p in ps for x in p])]
    if leaf[0] == "sweep":  # a sweep always quiet and in this process (worker pools are tested elsewhere)
        out_option.append(["--quiet"])
    return st.tuples(*parts, *extra).map(lambda groups: [*leaf, *[x for g in groups for x in g],
                                                         *[x for o in out_option for x in o]])


class Hang(Exception):
    pass


def _alarm(_signum, _frame):
    raise Hang(f"no end after {HANG_SECONDS} s")


def check(argv: list, allowed=(0, 2)) -> None:
    """Run one command line and hold the property."""
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_SECONDS)
    try:
        res = runner.invoke(app, argv, catch_exceptions=True)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    shown = f"{argv!r}\n{res.output[-3000:]}"
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        import traceback

        raise AssertionError(f"{type(res.exception).__name__} for {shown}\n"
                             + "".join(traceback.format_exception(res.exception)))
    OUTCOMES[(argv[0], res.exit_code)] += 1
    assert res.exit_code in allowed, shown
    assert "Traceback" not in res.output, shown
    if res.exit_code == 2:
        assert len(res.output.splitlines()) <= SCREEN_LINES and len(res.output) <= SCREEN_CHARS, shown
    assert "\x1b[2J" not in res.output and "\x07" not in res.output, shown  # no control character got through


def _campaign(share: float, leaves, root: Path, allowed_for) -> None:
    """Draw command lines for ``share`` of the budget (hypothesis draws; no shrinking: each failure prints
    its command line)."""
    end = time.monotonic() + share * BUDGET

    @settings(max_examples=max(10, int(40 * share * BUDGET)), deadline=None, database=None,
              phases=[Phase.generate], suppress_health_check=list(HealthCheck))
    @given(st.sampled_from(leaves).flatmap(lambda leaf: _args(leaf, root)))
    def one(argv):
        if time.monotonic() < end:  # past the budget the remaining examples pass at once
            check(argv, allowed_for(argv))

    one()


def test_fuzz_vehicle_catalogue_tire_and_app_commands(workdir, monkeypatch):
    import vdlab.app.main

    monkeypatch.setattr(vdlab.app.main, "serve", lambda **kw: None)  # `vdlab app` with valid options: no server
    _campaign(0.25, CHEAP, workdir, lambda argv: (0, 2))


def test_fuzz_theory_commands(workdir):
    _campaign(0.2, [p for p in LEAVES if p[0] == "theory"], workdir, lambda argv: (0, 2))


def test_fuzz_run_sweep_and_compare(workdir):
    # a sweep whose cases fail exits 1 (documented): each failed case is one line of the message
    _campaign(0.45, [("run",), ("sweep",), ("compare",)], workdir,
              lambda argv: (0, 1, 2) if argv[0] == "sweep" else (0, 2))


def test_console_entry_never_shows_a_traceback(workdir):
    """Through the real console entry (a subprocess): an input error of a subcommand and a hostile name."""
    import subprocess

    import vdlab

    src = str(Path(vdlab.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": src}
    for argv in (["show", str(workdir / "never-written" / "missing.toml")], ["maneuvers", "show", "[/]\x1b[2J"]):
        done = subprocess.run([sys.executable, "-m", "vdlab.cli", *argv], capture_output=True, text=True,
                              env=env, timeout=HANG_SECONDS, cwd=workdir)
        OUTCOMES[(argv[0] + " (console)", done.returncode)] += 1
        assert done.returncode == 2, done.stderr
        assert "Traceback" not in done.stderr + done.stdout and "\x1b[2J" not in done.stderr


@pytest.mark.parametrize("argv", [  # once tracebacks: pint's TokenError, '[1, 2]' read as 2, non-UTF-8, a long name
    ["sweep", "step_steer", "--param", "general.mass=*", "--model", "kinematic", "--quiet"],
    ["run", "step_steer", "--speed", "[1, 2]", "--plots", "none"],
    ["show", "garbage.toml"],
    ["show", "A" * 3000],
])
def test_what_the_campaign_found_in_units_and_loaders(workdir, argv):
    # the garbage file afresh: a fuzzed command before this test may have saved a vehicle over it
    (workdir / "garbage.toml").write_bytes(b"\xff\xfe[[[ = \x00")
    res = runner.invoke(app, argv, catch_exceptions=True)
    assert res.exit_code == 2 and (res.exception is None or isinstance(res.exception, SystemExit)), res.output

