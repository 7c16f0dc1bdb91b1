"""One compiled entry point for every tire model, selected by model id.

``tire_forces`` keeps the common kernel contract (see ``common.py``) with the
model id in front; ``tire_evaluate`` runs it over 1-D input arrays.

``tire_forces_lanes_xy`` is the vehicle loop's call: the four wheels at once
through a lane block (``common.LANES``; coefficients loaded once per run by
``load_tire_lanes``). It fills the outputs the loop reads at every stage,
``XY_OUTPUTS`` = Fx, Fy, Mz, Mx, mux, muy and Re (the loop needs Re for the
slip speed, mux and muy for the low-speed damping and Mx for the moment on the
body), equal bit for bit to ``tire_forces``: the Magic Formula tires in one
vector evaluation (with their slip stiffnesses, trail and residual moment),
four Pacejka '89 tires in one vector evaluation too, and the others (and
Pacejka '89 tires beside another model) tire by tire through their
forces-only kernels. The relaxation
lengths at the static load come from ``tire_forces`` once, when the vehicle is
packed.

The Magic Formula kernel lives in ``mf61.py``. Numba's on-disk cache does not
track changes in called kernels of other modules: after editing a model
kernel, clear the ``__pycache__`` index files of its callers.
"""

from __future__ import annotations

import numpy as np

from vdlab.jit import jit
from vdlab.model.tires.common import (
    LANE_ALPHA, LANE_FZ, LANE_GAMMA, LANE_KAPPA, LANE_MU, LANE_OMEGA, LANE_OUT, LANE_PRESSURE, LANE_VX, LANES,
    OUT_FX, OUT_FY, OUT_MUX, OUT_MUY, OUT_MX, OUT_MZ, OUT_RE, TIRE_DUGOFF, TIRE_MF, TIRE_NOUT, TIRE_PACEJKA89,
    coefficients, load_lane,
)
from vdlab.model.tires.dugoff import dugoff_forces, dugoff_forces_xy
from vdlab.model.tires.pacejka89 import pacejka89_forces, pacejka89_forces_lanes_xy, pacejka89_forces_xy

__all__ = ["tire_forces", "tire_point", "tire_forces_lanes_xy", "load_tire_lanes", "tire_evaluate", "XY_OUTPUTS"]

from vdlab.model.tires.mf61 import mf_evaluate_into, mf_forces, mf_forces_lanes_xy

# the outputs the vehicle loop reads from tire_forces_lanes_xy (equal bit for bit to tire_forces)
XY_OUTPUTS = (OUT_FX, OUT_FY, OUT_MZ, OUT_MX, OUT_MUX, OUT_MUY, OUT_RE)


@jit(nrt=True)
def tire_forces(model_id, p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out):
    """Forces of the model ``model_id`` into ``out`` (SI, ISO-W; see common.py)."""
    if model_id == TIRE_MF:
        mf_forces(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out)
    else:
        _closed_form_forces(model_id, p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out, False)


def tire_point(model_id, p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road) -> np.ndarray:
    """``tire_forces`` at one point, called from Python: a new float64[TIRE_NOUT] of the outputs.

    The arguments are converted (the coefficients to a read-only copy, as the vehicle loop holds them, the
    rest to int and float), so that every caller shares one compiled signature, whatever array it holds.
    """
    out = np.zeros(TIRE_NOUT)
    tire_forces(int(model_id), coefficients(p), float(fz), float(kappa), float(alpha), float(gamma),
                float(vx), float(omega), float(pressure), float(mu_road), out)
    return out


@jit
def _closed_form_forces(model_id, p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out, xy):
    """Dugoff or Pacejka '89 (``xy``: their forces-only path) into ``out``; NaN for an unknown id.

    The dispatchers send Magic Formula tires to their kernel themselves, the
    one-tire one or the lane kernel, so that a compiled caller of the lane
    kernels carries no second copy of that large kernel.
    """
    if model_id == TIRE_DUGOFF:
        if xy:
            dugoff_forces_xy(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out)
        else:
            dugoff_forces(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out)
    elif model_id == TIRE_PACEJKA89:
        if xy:
            pacejka89_forces_xy(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out)
        else:
            pacejka89_forces(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, out)
    else:
        for i in range(out.shape[0]):
            out[i] = np.nan  # unknown id: the run loop's finiteness check stops the run


@jit
def load_tire_lanes(tire_p, lanes):
    """Wheel w's coefficients ``tire_p[w]`` into lane w of the lane block ``lanes`` (once per run)."""
    for w in range(LANES):
        load_lane(lanes, w, tire_p[w])


@jit
def tire_forces_lanes_xy(tire_model, tire_p, lanes, out):
    """The vehicle loop's tire forces (``XY_OUTPUTS``) of the four wheels, inputs and outputs in the lane block
    ``lanes``.

    The Magic Formula wheels come from one vector evaluation of the four lanes
    (:func:`vdlab.model.tires.mf61.mf_forces_lanes_xy`, the coefficients
    loaded by :func:`load_tire_lanes`), and so do four Pacejka '89 wheels
    (:func:`vdlab.model.tires.pacejka89.pacejka89_forces_lanes_xy`); the lanes of
    any other model are then overwritten wheel by wheel, with ``out``
    (float64[TIRE_NOUT]) as scratch. Equal bit for bit to ``tire_forces`` on
    ``XY_OUTPUTS``.
    """
    if tire_model[0] == TIRE_MF or tire_model[1] == TIRE_MF or tire_model[2] == TIRE_MF \
            or tire_model[3] == TIRE_MF:
        mf_forces_lanes_xy(lanes)  # the lanes of other models hold what their coefficients make of it
    elif tire_model[0] == TIRE_PACEJKA89 and tire_model[1] == TIRE_PACEJKA89 and tire_model[2] == TIRE_PACEJKA89 \
            and tire_model[3] == TIRE_PACEJKA89:
        pacejka89_forces_lanes_xy(lanes)
        return
    for w in range(LANES):
        model_id = tire_model[w]
        if model_id == TIRE_MF:
            continue
        _closed_form_forces(model_id, tire_p[w], lanes[LANE_FZ * LANES + w], lanes[LANE_KAPPA * LANES + w],
                            lanes[LANE_ALPHA * LANES + w], lanes[LANE_GAMMA * LANES + w],
                            lanes[LANE_VX * LANES + w], lanes[LANE_OMEGA * LANES + w],
                            lanes[LANE_PRESSURE * LANES + w], lanes[LANE_MU * LANES + w], out, True)
        for k in range(TIRE_NOUT):
            lanes[(LANE_OUT + k) * LANES + w] = out[k]  # (lane_output's slot)


@jit(nrt=True)
def tire_evaluate(model_id, p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road):
    """Evaluate over 1-D arrays of equal length N; returns an (N, TIRE_NOUT) array.

    The Magic Formula runs four points at a time through its lane kernel.
    """
    n = fz.shape[0]
    res = np.zeros((n, TIRE_NOUT))
    if model_id == TIRE_MF:
        mf_evaluate_into(p, fz, kappa, alpha, gamma, vx, omega, pressure, mu_road, res)
        return res
    buf = np.zeros(TIRE_NOUT)
    for i in range(n):
        _closed_form_forces(model_id, p, fz[i], kappa[i], alpha[i], gamma[i], vx[i], omega[i],
                            pressure[i], mu_road[i], buf, False)
        res[i, :] = buf
    return res
