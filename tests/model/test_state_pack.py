"""State map, channel registry and the packed vehicle model."""

import numpy as np
import pytest

from vdlab.model import state
from vdlab.model.pack import mass_matrix, p_index
from vdlab.params.derived import G
from vdlab.sim import channels


def test_state_names_match_indices():
    assert len(state.STATE_NAMES) == state.N_STATE == len(set(state.STATE_NAMES))
    assert state.state_index("roll") == state.X_ROLL
    assert state.state_index("omega_rr") == state.X_OMEGA + state.RR
    assert state.state_index("abs_fl") == state.X_ABS
    with pytest.raises(KeyError, match="valid names"):
        state.state_index("rol")


def test_channel_registry_declares_the_required_channels():
    required = ("time x y z roll pitch yaw vx vy vz speed ax ay az roll_rate pitch_rate yaw_rate sideslip "
                "steering_wheel_angle throttle brake_pedal gear engine_speed engine_torque").split()
    per_wheel = ("fx fy fz mz slip_ratio slip_angle wheel_speed steer_angle suspension_deflection "
                 "suspension_force unsprung_z brake_torque drive_torque spring_force damper_force stop_force "
                 "rolling_resistance_force rolling_radius brake_pressure").split()
    names = set(channels.CHANNEL_NAMES)
    for n in required:
        assert n in names
    for n in per_wheel:
        base = channels.channel_index(n + "_fl")
        # per-wheel channels are contiguous FL, FR, RL, RR and CH_<BASE> points at FL
        assert [channels.channel_index(f"{n}_{w}") for w in state.WHEELS] == list(range(base, base + 4))
        assert getattr(channels, "CH_" + n.upper()) == base
    assert channels.N_CHANNELS == len(channels.CHANNELS) >= 150  # every one documented: unit and description
    for c in channels.CHANNELS:
        assert c.unit and c.description and c.stage in channels.STAGES


def test_packed_arrays(model):
    assert model.P.dtype == np.float64 and np.isfinite(model.P).all()
    assert model.tire_p.shape[0] == 4 and model.tire_model.dtype == np.int64
    with pytest.raises(ValueError):
        model.P[0] = 1.0  # the model is constant


def test_static_loads_and_preloads(car, model):
    g = car.data.general
    fz0 = model.param("static_load")
    # moment balance about each axle: front axle load m g l2 / L (hand calculation)
    assert fz0[0] + fz0[1] == pytest.approx(g.mass * G * g.cg_to_rear_axle / g.wheelbase, rel=1e-12)
    # springs carry the sprung corner loads: preloads sum to m_s g
    assert model.param("spring_preload").sum() == pytest.approx(model.param("sprung_mass") * G, rel=1e-12)


def test_inertia_split_restores_the_vehicle_inertia(car, model):
    """Sprung inertia + unsprung point masses, moved to the vehicle CG, give the file's inertia back."""
    g = car.data.general
    ms = model.param("sprung_mass")
    mu = model.param("unsprung_mass")
    J_s = model.param("inertia_sprung").reshape(3, 3)
    r = np.stack([model.param("wheel_x"), model.param("wheel_y"), model.param("wheel_z0")], axis=1)
    # vehicle CG relative to the sprung CG
    c = (mu[:, None] * r).sum(axis=0) / (ms + mu.sum())

    def pa(m, d):
        return m * (d @ d * np.eye(3) - np.outer(d, d))

    J = J_s + pa(ms, -c) + sum(pa(mu[i], r[i] - c) for i in range(4))
    # tolerance 0.2 %: derived.py places the unsprung masses at the file's loaded radius, the model at
    # the static deflection R0 - Fz0/kt (a few mm apart), which moves the CG and the axes by mm
    np.testing.assert_allclose(np.diag(J), [g.roll_inertia, g.pitch_inertia, g.yaw_inertia], rtol=2e-3)
    M = mass_matrix(ms, mu, J_s, r)
    assert np.allclose(M, M.T) and np.linalg.eigvalsh(M).min() > 0
    Minv = model.param("mass_matrix_inv").reshape(10, 10)
    np.testing.assert_allclose(Minv @ M, np.eye(10), atol=1e-9)


def test_p_index_rejects_unknown_names():
    with pytest.raises(KeyError, match="valid names"):
        p_index("spring")
