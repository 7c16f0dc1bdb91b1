"""vdlab: an open vehicle dynamics laboratory.

>>> import vdlab
>>> car = vdlab.load_vehicle("compact_hatchback")
>>> round(car.derived.static_axle_load_front)  # N
8258

Everything but the error classes is imported on first use, so that ``import
vdlab`` stays light: no compiler and no pandas for scripts that only read
vehicles, and not even pydantic for a process that only draws plots (the
plot worker of ``vdlab run``).
"""

import os as _os

# numba formats a message for every overload it tries and rejects while it types a call (tens of thousands while
# it compiles the model), and with colorama installed each one sets up and tears down colour on the terminal:
# plain messages compile the kernels about 2 % faster. Read when numba is first imported; a user's own setting wins.
_os.environ.setdefault("NUMBA_DISABLE_ERROR_MESSAGE_HIGHLIGHTING", "1")

from vdlab.errors import InputError, VdlabError  # noqa: E402

__version__ = "0.1.0"

__all__ = ["simulate", "Simulator", "estimate", "simulate_model", "sweep", "monte_carlo", "read_channels",
           "load_vehicle", "loads_vehicle", "list_vehicles", "Vehicle",
           "DEFAULT_VEHICLE", "InputError", "VdlabError", "__version__"]

_LAZY = {
    **{name: ("vdlab.params", name) for name in ("DEFAULT_VEHICLE", "Vehicle", "list_vehicles", "load_vehicle",
                                                 "loads_vehicle")},
    "simulate": ("vdlab.sim.simulate", "simulate"),
    "Simulator": ("vdlab.sim.stepper", "Simulator"),
    "simulate_model": ("vdlab.sim.ladder", "simulate_model"),
    "sweep": ("vdlab.sim.sweep", "sweep"),
    "monte_carlo": ("vdlab.estimation.monte_carlo", "monte_carlo"),
    "read_channels": ("vdlab.io.channel_files", "read_channels"),
    "estimate": ("vdlab.estimation", "estimate"),
}


_SUBPACKAGES = ("params", "maneuvers", "tires", "analysis", "road", "driver", "plots", "sim", "model", "io")


def __getattr__(name):
    if name in _SUBPACKAGES:  # vdlab.maneuvers.get(...) works after a plain `import vdlab`
        import importlib

        return importlib.import_module(f"vdlab.{name}")
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'vdlab' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | set(_SUBPACKAGES))
