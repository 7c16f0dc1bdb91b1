"""The contract every tire kernel keeps.

Each tire model is a compiled kernel with one signature::

    model_forces(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out)

- ``p``: float64 array of length ``TIRE_NPAR`` holding the model's packed
  coefficients (each model defines its own index constants into ``p``).
- ``fz`` vertical load [N] (>= 0; zero load gives zero forces), ``kappa``
  longitudinal slip [-], ``alpha`` slip angle [rad], ``gamma`` inclination
  (camber) angle [rad], ``vx`` longitudinal speed of the wheel centre [m/s],
  ``omega`` wheel spin speed [rad/s], ``pressure`` inflation pressure [Pa]
  (models without pressure effects ignore it), ``mu_road`` road friction
  scaling [-] (1 = the surface the tire was measured on).
- ``out``: float64 array of length ``TIRE_NOUT``, written in place with the
  quantities indexed below (SI, ISO-W / ISO 8855 signs).

Models are selected in compiled code by an integer id.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.jit import jit

# model ids
TIRE_DUGOFF = 0
TIRE_PACEJKA89 = 1
TIRE_MF = 2

TIRE_MODEL_NAMES = {TIRE_DUGOFF: "dugoff", TIRE_PACEJKA89: "pacejka89", TIRE_MF: "mf"}

# length of the packed coefficient vector shared by all models (the largest
# model, Magic Formula 6.1, needs a little over 200 entries)
TIRE_NPAR = 320

# indices into the output vector ``out``
OUT_FX = 0  # longitudinal force [N]
OUT_FY = 1  # lateral force [N]
OUT_MZ = 2  # aligning moment [N m]
OUT_MX = 3  # overturning moment [N m]
OUT_MY = 4  # rolling-resistance moment [N m]
OUT_KXK = 5  # longitudinal slip stiffness dFx/dkappa at kappa = 0 [N]
OUT_KYA = 6  # cornering stiffness dFy/dalpha at alpha = 0 [N/rad]
OUT_MUX = 7  # longitudinal friction coefficient at this load [-]
OUT_MUY = 8  # lateral friction coefficient at this load [-]
OUT_TRAIL = 9  # pneumatic trail [m]
OUT_MZR = 10  # residual aligning moment [N m]
OUT_SIGMA_X = 11  # longitudinal relaxation length [m]
OUT_SIGMA_Y = 12  # lateral relaxation length [m]
OUT_RE = 13  # effective rolling radius [m]
OUT_CONTACT_LENGTH = 14  # contact patch length 2a [m] (Magic Formula only, else 0)
OUT_LOADED_RADIUS = 15  # loaded radius from the load [m] (Magic Formula only, else 0)
TIRE_NOUT = 16

# The lane block: four tires side by side in one float64 array of LANE_SIZE,
# row r of lane w at index r * LANES + w. Rows 0 .. TIRE_NPAR-1 hold each
# lane's coefficients (p), then one row per input, then the TIRE_NOUT outputs.
# Coefficients, inputs and outputs share one array so that a compiled loop
# over the lanes has no possible aliasing and can run as one vector loop.
LANES = 4
LANE_FZ = TIRE_NPAR
LANE_KAPPA = TIRE_NPAR + 1
LANE_ALPHA = TIRE_NPAR + 2
LANE_GAMMA = TIRE_NPAR + 3
LANE_VX = TIRE_NPAR + 4
LANE_OMEGA = TIRE_NPAR + 5
LANE_PRESSURE = TIRE_NPAR + 6
LANE_MU = TIRE_NPAR + 7
LANE_OUT = TIRE_NPAR + 8  # first output row (OUT_* follow in order)
LANE_ROWS = LANE_OUT + TIRE_NOUT
LANE_SIZE = LANE_ROWS * LANES


def coefficients(p) -> np.ndarray:
    """A read-only float64 copy of a coefficient vector, as the kernels get it from Python.

    The vehicle loop holds its tires' coefficients read-only; handing the kernels read-only coefficients from
    every Python caller too keeps one compiled signature of each (numba compiles a writeable and a read-only
    array argument separately).
    """
    out = np.array(p, dtype=np.float64)
    out.setflags(write=False)
    return out


@jit
def load_lane(lanes, w, p):
    """The coefficients ``p`` (float64[TIRE_NPAR]) into lane w of the lane block ``lanes``."""
    for k in range(TIRE_NPAR):
        lanes[k * LANES + w] = p[k]


@jit
def set_lane_inputs(lanes, w, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road):
    """Lane w's kernel inputs (the arguments of the common contract, SI) into the lane block."""
    lanes[LANE_FZ * LANES + w] = fz
    lanes[LANE_KAPPA * LANES + w] = kappa
    lanes[LANE_ALPHA * LANES + w] = alpha
    lanes[LANE_GAMMA * LANES + w] = gamma
    lanes[LANE_VX * LANES + w] = vx
    lanes[LANE_OMEGA * LANES + w] = omega
    lanes[LANE_PRESSURE * LANES + w] = pressure
    lanes[LANE_MU * LANES + w] = mu_road


@jit
def lane_output(lanes, w, k):
    """Output k (an OUT_* index) of lane w."""
    return lanes[(LANE_OUT + k) * LANES + w]


@jit(forceinline=True)
def approximate_rolling_radius(r0, kz, fz):
    """Effective rolling radius Re = R0 - deflection/3 [m] (Pacejka TVD §9.2), for the models
    without a radius formula of their own; R0 without load or without a vertical stiffness.
    A select, inlined, so that a lane kernel calling it still vectorizes."""
    return r0 if (fz <= 0.0) | (kz <= 0.0) else r0 - fz / (3.0 * kz)


RESIDUAL_FADE_SPEED = 1.0  # m/s: below it the residual (camber) forces of the models without VXLOW fade out


@jit
def residual_fade(vx_abs, v_low):
    """Low-speed reduction of residual forces: 1 - (1 + cos(pi |vx| / v_low)) / 2 below ``v_low``, else 1.

    MF-Tyre's reductionSmooth (MFeval): a tire at rest makes no camber, ply-steer or conicity force;
    the slip forces are not reduced (the transient tire carries the forces at standstill).
    """
    if vx_abs >= v_low:
        return 1.0
    return 0.5 - 0.5 * math.cos(math.pi * vx_abs / v_low)
