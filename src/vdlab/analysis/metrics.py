"""Metrics of the standard maneuvers, computed from result channels.

Every function takes a pandas DataFrame (or a dict of arrays) with the
result's channel names, in SI units: ``time`` [s], ``x``, ``y`` [m] (earth),
``yaw`` [rad], ``yaw_rate`` [rad/s], ``ay``, ``ax`` [m/s²], ``sideslip``,
``roll`` [rad], ``roll_rate`` [rad/s], ``speed``, ``vx`` [m/s],
``steering_wheel_angle`` [rad], ``brake_pedal``, ``throttle`` [0..1], and
returns a dict of named floats; each docstring lists the keys and units.
The facts come from ``shared/docs/standards.md`` (tags [V], [C], [R] there);
values tagged [R] are overridable arguments, marked so below.
"""

from __future__ import annotations

import math

import numpy as np

from vdlab.errors import InputError, Problem

__all__ = ["step_response", "frequency_response", "steady_state_circular", "sis_amplitude", "swd_profile",
           "swd_amplitudes", "sine_with_dwell", "fishhook_profile", "two_wheel_lift", "braking",
           "turn_response", "split_mu", "split_mu_launch", "acceleration", "butter_zero_phase"]

G = 9.81
DEG = math.pi / 180.0
KMH = 1 / 3.6


def _get(data, *names):
    missing = [n for n in names if n not in data]
    if missing:
        have = list(data.keys()) if hasattr(data, "keys") else []
        raise InputError([Problem(n, f"channel missing; available: {', '.join(map(str, have))}") for n in missing])
    out = [np.asarray(data[n], dtype=float) for n in names]
    if any(a.shape != out[0].shape or a.ndim != 1 for a in out):
        raise InputError([Problem(",".join(names), "channels must be 1-D arrays of one length")])
    if out[0].size < 3:
        raise InputError([Problem(names[0], f"needs at least 3 samples, got {out[0].size}")])
    return out


def _at(t, x, when):
    """x at time ``when`` (linear interpolation); InputError outside the record."""
    if not t[0] <= when <= t[-1]:
        raise InputError([Problem("time", f"{when:.3f} s lies outside the record [{t[0]:.3f}, {t[-1]:.3f}] s",
                                  when)])
    return float(np.interp(when, t, x))


def _crossing(t, x, level, start=0):
    """First time from index ``start`` at which x reaches ``level`` (either direction), interpolated; nan if never."""
    d = x[start:] - level
    hit = np.nonzero(d == 0.0)[0]
    sign = np.nonzero(d[:-1] * d[1:] < 0.0)[0]
    cands = []
    if hit.size:
        cands.append((hit[0], t[start + hit[0]]))
    if sign.size:
        k = sign[0]
        cands.append((k + 0.5, t[start + k] + (t[start + k + 1] - t[start + k]) * d[k] / (d[k] - d[k + 1])))
    return min(cands)[1] if cands else math.nan


def _first_peak(t, x, start):
    """(time, value) of the first local maximum of x from index ``start``, refined by a parabola; (nan, nan) if none."""
    k = np.nonzero((x[start + 1:-1] >= x[start:-2]) & (x[start + 1:-1] > x[start + 2:]))[0]
    if not k.size:
        return math.nan, math.nan
    i = start + 1 + k[0]
    a, b, c = x[i - 1], x[i], x[i + 1]
    den = a - 2 * b + c
    off = 0.5 * (a - c) / den if den != 0 else 0.0  # vertex of the parabola through three samples
    return float(t[i] + off * (t[i + 1] - t[i])), float(b - 0.25 * (a - c) * off)


def _mean_last(t, x, span):
    return float(np.mean(x[t >= t[-1] - span]))


def butter_zero_phase(x, fs, cutoff):
    """Zero-phase low-pass: a 6th-order Butterworth run forwards and backwards (``sosfiltfilt``).

    The forward-backward pass squares the magnitude, which is the "12-pole
    phaseless Butterworth" of FMVSS 126 / GTR 8 (standards.md §7).
    """
    from scipy.signal import butter, sosfiltfilt

    if cutoff >= fs / 2:
        raise InputError([Problem("time", f"sampling rate {fs:.1f} Hz too low for a {cutoff} Hz filter", fs)])
    return sosfiltfilt(butter(6, cutoff, fs=fs, output="sos"), x)


# --- ISO 7401 ----------------------------------------------------------------------------------

def step_response(data, settle_time: float = 1.0) -> dict:
    """ISO 7401 step steer: time-domain characteristic values (standards.md §5, definitions [R]).

    t0 = time the steering reaches 50 % of its final value; steady states are
    means over the last ``settle_time`` s (≥ 1 s). Keys: ``t0`` [s],
    ``steering_final`` [rad], ``yaw_rate_ss`` [rad/s], ``ay_ss`` [m/s²],
    ``sideslip_ss`` [rad], ``yaw_rate_response_time``, ``ay_response_time``
    (to 90 % of steady state, from t0) [s], ``yaw_rate_peak_time``,
    ``ay_peak_time`` (first peak above steady state, from t0; nan without
    overshoot) [s], ``yaw_rate_overshoot``, ``ay_overshoot`` [-],
    ``yaw_rate_gain`` [1/s], ``ay_gain`` [m/s² per rad], ``tb_factor``
    = T_ψ̇,max·β_ss [s·deg] (β in degrees, as customary).
    """
    t, d, r, ay, beta = _get(data, "time", "steering_wheel_angle", "yaw_rate", "ay", "sideslip")
    d_f = _mean_last(t, d, settle_time)
    t0 = _crossing(t, d, 0.5 * d_f)
    i0 = int(np.searchsorted(t, t0))
    out = {"t0": t0, "steering_final": d_f, "sideslip_ss": _mean_last(t, beta, settle_time)}
    for name, x in (("yaw_rate", r), ("ay", ay)):
        ss = _mean_last(t, x, settle_time)
        s = math.copysign(1.0, ss)
        out[f"{name}_ss"] = ss
        out[f"{name}_response_time"] = _crossing(t, s * x, 0.9 * abs(ss), i0) - t0  # first reach of 90 % of ss
        tp, xp = _first_peak(t, s * x, i0)
        above = xp > abs(ss)
        out[f"{name}_peak_time"] = tp - t0 if above else math.nan
        out[f"{name}_overshoot"] = (xp - abs(ss)) / abs(ss) if above else 0.0  # U = (x_max - x_ss)/x_ss
        out[f"{name}_gain"] = ss / d_f
    out["tb_factor"] = out["yaw_rate_peak_time"] * out["sideslip_ss"] / DEG  # TB = T_max β_ss
    return out


def frequency_response(data, segment_time: float = 10.0) -> dict:
    """ISO 7401 random/pulse input: H(f) = S_δx / S_δδ with coherence (Welch, Hann, 50 % overlap).

    Keys (arrays over ``frequency`` [Hz]): ``yaw_rate_gain`` [1/s],
    ``yaw_rate_phase`` [rad], ``yaw_rate_coherence`` [-], ``ay_gain``
    [m/s² per rad], ``ay_phase``, ``ay_coherence``; floats:
    ``yaw_rate_static_gain`` (lowest non-zero bin) [1/s],
    ``resonance_frequency`` [Hz], ``peak_ratio`` |H|max/|H|0 [-],
    ``yaw_rate_phase_1hz``, ``ay_phase_1hz`` [rad].
    """
    from scipy.signal import coherence, csd, welch

    t, d, r, ay = _get(data, "time", "steering_wheel_angle", "yaw_rate", "ay")
    dt = np.diff(t)
    if np.ptp(dt) > 1e-6 * dt.mean():
        raise InputError([Problem("time", "frequency response needs uniformly sampled channels")])
    fs = 1.0 / dt.mean()
    n = min(d.size, int(round(segment_time * fs)))
    f, pdd = welch(d - d.mean(), fs=fs, nperseg=n)
    out = {"frequency": f}
    for name, x in (("yaw_rate", r), ("ay", ay)):
        _, pdx = csd(d - d.mean(), x - x.mean(), fs=fs, nperseg=n)  # conj(D)·X: H1 estimator
        h = pdx / np.where(pdd > 0, pdd, np.nan)
        out[f"{name}_gain"] = np.abs(h)
        out[f"{name}_phase"] = np.angle(h)
        out[f"{name}_coherence"] = coherence(d, x, fs=fs, nperseg=n)[1]
        out[f"{name}_phase_1hz"] = float(np.interp(1.0, f, np.unwrap(np.nan_to_num(np.angle(h)))))
    g = out["yaw_rate_gain"]
    out["yaw_rate_static_gain"] = float(g[1])
    k = int(np.nanargmax(g[1:])) + 1
    out["resonance_frequency"] = float(f[k])
    out["peak_ratio"] = float(g[k] / g[1])
    return out


# --- ISO 4138 ----------------------------------------------------------------------------------

def steady_state_circular(data, steering_ratio: float, wheelbase: float, ay_fit_max: float = 4.0) -> dict:
    """ISO 4138 steady-state circular driving: gradients by a linear fit below ``ay_fit_max`` [R] (4 m/s²).

    Path curvature κ = ψ̇/v (steady state). Keys: ``understeer_gradient``
    U = d(δ_H/i_s − l κ)/da_y [rad/(m/s²)], ``understeer_gradient_deg_per_g``
    [deg/g], ``steering_gradient`` dδ_H/da_y [rad/(m/s²)],
    ``sideslip_gradient``, ``roll_gradient`` [rad/(m/s²)], ``max_ay`` [m/s²],
    ``characteristic_speed`` √(l/U) (U > 0) or ``critical_speed`` √(−l/U)
    (U < 0) [m/s] (nan otherwise).
    """
    t, d, r, v, ay, beta, roll = _get(data, "time", "steering_wheel_angle", "yaw_rate", "speed", "ay",
                                      "sideslip", "roll")
    sel = (np.abs(ay) <= ay_fit_max) & (v > 0.5)
    if sel.sum() < 3:
        raise InputError([Problem("ay", f"fewer than 3 samples with |a_y| ≤ {ay_fit_max} m/s²")])
    x = ay[sel]
    slope = lambda y: float(np.polyfit(x, y[sel], 1)[0])  # noqa: E731 - linear least-squares gradient
    u = slope(d / steering_ratio - wheelbase * r / v)  # U = (1/i_s) dδ_H/da_y - d(l/R)/da_y
    out = {"understeer_gradient": u, "understeer_gradient_deg_per_g": u * G / DEG, "steering_gradient": slope(d),
           "sideslip_gradient": slope(beta), "roll_gradient": slope(roll), "max_ay": float(np.max(np.abs(ay)))}
    out["characteristic_speed"] = math.sqrt(wheelbase / u) if u > 0 else math.nan  # v_ch = √(l/U)
    out["critical_speed"] = math.sqrt(-wheelbase / u) if u < 0 else math.nan  # v_crit = √(-l/U)
    return out


# --- FMVSS 126 / UN R140 -----------------------------------------------------------------------

def sis_amplitude(runs, ay_level: float = 0.3 * G, fit_range=(0.1 * G, 0.375 * G)) -> dict:
    """SIS: A = δ_H at a_y = 0.3 g by linear regression per run, mean of |A| (standards.md §7).

    ``fit_range`` (|a_y| window of the regression, 0.1-0.375 g) is [R], overridable.
    Keys: ``A`` [rad] (mean of the per-run values rounded to 0.1°, rounded to
    0.1°), ``A_deg`` [deg], ``runs_deg`` (list, per run, rounded) [deg].
    """
    if isinstance(runs, dict) or hasattr(runs, "columns"):
        runs = [runs]
    per = []
    for k, run in enumerate(runs):
        _, d, ay = _get(run, "time", "steering_wheel_angle", "ay")
        sel = (np.abs(ay) >= fit_range[0]) & (np.abs(ay) <= fit_range[1])
        if sel.sum() < 3:
            raise InputError([Problem(f"runs[{k}]", "fewer than 3 samples inside the a_y fit range")])
        c1, c0 = np.polyfit(np.abs(ay[sel]), np.abs(d[sel]), 1)  # linear regression δ_H(a_y)
        per.append(round((c0 + c1 * ay_level) / DEG, 1))
    a_deg = round(float(np.mean(per)), 1)
    return {"A": a_deg * DEG, "A_deg": a_deg, "runs_deg": per}


def swd_profile(time, amplitude: float, frequency: float = 0.7, dwell: float = 0.5, start: float = 0.0):
    """Sine-with-dwell steering δ_H(t) [rad] (standards.md §7; amplitude δ_0 [rad], + = left first)."""
    t = np.asarray(time, dtype=float) - start
    w = 2 * math.pi * frequency
    t1, t2, t3 = 0.75 / frequency, 0.75 / frequency + dwell, 1.0 / frequency + dwell
    return np.select([(t >= 0) & (t < t1), (t >= t1) & (t < t2), (t >= t2) & (t <= t3)],
                     [amplitude * np.sin(w * t), -amplitude * np.ones_like(t), amplitude * np.sin(w * (t - dwell))],
                     0.0)


def swd_amplitudes(a: float) -> list:
    """Amplitude series 1.5A, 2.0A, … [rad]: last run max(6.5A, 270°) if 6.5A ≤ 300°, else capped at 300°."""
    steps = [k * 0.5 * a for k in range(3, 13)]
    if 6.5 * a > 300 * DEG:
        return [x for x in steps if x < 300 * DEG] + [300 * DEG]
    return steps + [max(6.5 * a, 270 * DEG)]


def sine_with_dwell(data, a: float, amplitude: float, mass: float, lateral_limit=None) -> dict:
    """SWD evaluation (FMVSS 126 / UN R140 via GTR 8, standards.md §7).

    Filters: zero-phase 6th-order Butterworth forwards-backwards (= 12-pole
    phaseless), 10 Hz steering, 6 Hz yaw rate and a_y. Zeroing: mean over the
    1 s before the 0.1 s-averaged steering rate first exceeds 75 °/s for
    ≥ 200 ms. BOS: zeroed δ_H reaches ±5°; COS: δ_H back to 0 after its
    second peak; ψ̇_peak: first yaw-rate peak after the steering reversal.
    ``a`` is the SIS amplitude A [rad], ``amplitude`` this run's δ_0 [rad],
    ``mass`` [kg]. The ``ay`` channel is the CG acceleration in horizontal
    axes, so no roll or sensor-position correction is needed.
    Keys: ``bos``, ``cos``, ``yaw_rate_peak_time`` [s], ``yaw_rate_peak``
    [rad/s], ``ratio_1_00``, ``ratio_1_75`` [-], ``lateral_displacement`` [m]
    (at BOS + 1.07 s), ``stability_1``, ``stability_2``, ``responsiveness``
    (1.0 pass, 0.0 fail, nan if δ_0 < 5A), ``passed`` (1.0/0.0).
    """
    t, d, r, ay = _get(data, "time", "steering_wheel_angle", "yaw_rate", "ay")
    fs = 1.0 / np.mean(np.diff(t))
    d, r, ay = butter_zero_phase(d, fs, 10.0), butter_zero_phase(r, fs, 6.0), butter_zero_phase(ay, fs, 6.0)
    n_avg = max(1, int(round(0.1 * fs)))
    rate = np.convolve(np.gradient(d, t), np.ones(n_avg) / n_avg, mode="same")  # 0.1 s moving average
    fast = np.abs(rate) > 75 * DEG
    n_hold = int(math.ceil(0.2 * fs))
    trig = next((k for k in range(fast.size - n_hold) if fast[k:k + n_hold].all()), None)
    if trig is None:
        raise InputError([Problem("steering_wheel_angle", "the steering rate never exceeds 75 °/s for 200 ms")])
    # the steering starts at the first instant past 75 °/s; where that first stretch is shorter than 200 ms
    # (a small δ_0: 0.7 Hz at 25° stays above 75 °/s for 190 ms) the trigger falls on a later stretch, and
    # the zeroing range, the 1 s before it, ends where the steering started (its motion is no zero offset)
    start = int(np.argmax(fast))
    zero = (t >= t[trig] - 1.0) & (t < t[min(trig, start)])
    if not zero.any():
        raise InputError([Problem("time", "no data in the 1 s zeroing range before the steering starts")])
    d, r, ay = d - d[zero].mean(), r - r[zero].mean(), ay - ay[zero].mean()
    s0 = math.copysign(1.0, d[np.argmax(np.abs(d) > 5 * DEG)])  # direction of the first half-cycle
    bos = _crossing(t, s0 * d, 5 * DEG, min(trig, start))
    rev = _crossing(t, s0 * d, 0.0, int(np.searchsorted(t, bos)))  # steering reversal
    if not (math.isfinite(bos) and math.isfinite(rev)):
        raise InputError([Problem("steering_wheel_angle", "the zeroed steering does not reach ±5 ° and reverse "
                                  "after the steering starts (no beginning of steer)")])
    i_rev = int(np.searchsorted(t, rev))
    i_pk2 = i_rev + int(np.argmax(-s0 * d[i_rev:]))  # second (dwell) peak
    k_end = np.nonzero(-s0 * d[i_pk2:] <= 0.0)[0]
    cos_ = rev if not k_end.size else t[i_pk2 + k_end[0] - 1] + (t[i_pk2 + k_end[0]] - t[i_pk2 + k_end[0] - 1]) * \
        d[i_pk2 + k_end[0] - 1] / (d[i_pk2 + k_end[0] - 1] - d[i_pk2 + k_end[0]])
    tp, rp = _first_peak(t, -s0 * r, i_rev)
    rp = -s0 * rp
    r1, r2 = _at(t, r, cos_ + 1.0) / rp, _at(t, r, cos_ + 1.75) / rp
    # lateral displacement Y = ∫∫ a_y dt with v_y = Y = 0 at BOS (trapezoidal rule)
    tt = np.concatenate(([bos], t[(t > bos) & (t < bos + 1.07)], [bos + 1.07]))
    aa = np.interp(tt, t, ay)
    vy = np.concatenate(([0.0], np.cumsum(0.5 * (aa[1:] + aa[:-1]) * np.diff(tt))))
    y_lat = float(s0 * np.sum(0.5 * (vy[1:] + vy[:-1]) * np.diff(tt)))
    limit = lateral_limit if lateral_limit is not None else (1.83 if mass <= 3500 else 1.52)
    out = {"bos": bos, "cos": cos_, "yaw_rate_peak_time": tp, "yaw_rate_peak": rp, "ratio_1_00": r1,
           "ratio_1_75": r2, "lateral_displacement": y_lat, "stability_1": float(r1 <= 0.35),
           "stability_2": float(r2 <= 0.20),
           "responsiveness": float(y_lat >= limit) if amplitude >= 5 * a - 1e-12 else math.nan}
    out["passed"] = float(out["stability_1"] == 1.0 and out["stability_2"] == 1.0 and out["responsiveness"] != 0.0)
    return out


# --- NHTSA fishhook ----------------------------------------------------------------------------

def fishhook_profile(time, roll_rate, amplitude: float, steer_rate: float = 720 * DEG,
                     roll_rate_threshold: float = 1.5 * DEG, hold: float = 3.0, return_time: float = 3.0,
                     start: float = 0.0):
    """Roll-rate-feedback fishhook steering δ_H(t) [rad] from a roll-rate signal (standards.md §7).

    Ramp at ``steer_rate`` to +δ_FH (``amplitude``, sign = direction), hold
    until the roll rate in the turn's direction falls to ``roll_rate_threshold``
    ([R], 1.5 °/s), countersteer at ``steer_rate`` to −δ_FH, hold ``hold`` s
    ([C] 3 s), return to 0 over ``return_time`` s ([R] 3 s, as Simscape).
    Returns (δ_H array, reversal time [s]).
    """
    t = np.asarray(time, dtype=float)
    p = np.asarray(roll_rate, dtype=float)
    s, a = math.copysign(1.0, amplitude), abs(amplitude)
    out = np.zeros_like(t)
    t_up = a / steer_rate
    t_rev = math.nan
    for k, tk in enumerate(t):
        u = tk - start
        if u < 0:
            continue
        if math.isnan(t_rev):
            if u >= t_up and s * p[k] <= roll_rate_threshold:
                t_rev = tk  # the roll rate has fallen: countersteer from here
            else:
                out[k] = s * min(u * steer_rate, a)
                continue
        v = tk - t_rev
        t_cs = 2 * a / steer_rate
        if v < t_cs:
            out[k] = s * (a - v * steer_rate)
        elif v < t_cs + hold:
            out[k] = -s * a
        else:
            out[k] = -s * a * max(0.0, 1.0 - (v - t_cs - hold) / return_time)
    return out, t_rev


def two_wheel_lift(time, lift_front_inside, lift_rear_inside, threshold: float = 0.0508) -> dict:
    """Fishhook failure: both inside wheels lifted ≥ ``threshold`` (2 in = 50.8 mm) at the same time.

    Lifts are the tire–ground clearances [m]. Keys: ``lift`` (1.0/0.0),
    ``lift_time`` (first simultaneous lift, nan if none) [s],
    ``max_simultaneous_lift`` max over time of the smaller lift [m].
    """
    t = np.asarray(time, dtype=float)
    both = np.minimum(np.asarray(lift_front_inside, float), np.asarray(lift_rear_inside, float))
    hit = np.nonzero(both >= threshold)[0]
    return {"lift": float(hit.size > 0), "lift_time": float(t[hit[0]]) if hit.size else math.nan,
            "max_simultaneous_lift": float(max(both.max(), 0.0))}


# --- braking and power-off ---------------------------------------------------------------------

def _distance(t, v):
    return np.concatenate(([0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))))


def braking(data, nominal_speed=None, brake_threshold: float = 0.01) -> dict:
    """ISO 21994 straight-line stop: distance from t0 (brake pedal > ``brake_threshold`` [R]) to v = 0.

    Keys: ``t0`` [s], ``initial_speed`` v_i [m/s], ``stopping_time`` [s],
    ``stopping_distance`` [m], ``corrected_distance`` s·(v_nom/v_i)² [m]
    (v_nom = ``nominal_speed``, default v_i), ``mfdd`` d_m = (v_b² − v_e²) /
    (25.92 (s_e − s_b)), v_b = 0.8 v_i, v_e = 0.1 v_i (km/h, m) [m/s²].
    """
    t, v, pedal = _get(data, "time", "speed", "brake_pedal")
    on = np.nonzero(pedal > brake_threshold)[0]
    if not on.size:
        raise InputError([Problem("brake_pedal", f"never exceeds {brake_threshold}")])
    t0 = _crossing(t, pedal, brake_threshold, max(on[0] - 1, 0))
    vi = _at(t, v, t0)
    s = _distance(t, v) - _at(t, _distance(t, v), t0)
    i0 = int(np.searchsorted(t, t0))
    t_stop = _crossing(t, v, 0.0, i0) if v[-1] > 0 or np.any(v[i0:] <= 0) else math.nan
    if math.isnan(t_stop):
        raise InputError([Problem("speed", "the vehicle does not stop within the record")])
    s_stop = _at(t, s, t_stop)
    vn = vi if nominal_speed is None else nominal_speed
    sb, se = _at(t, s, _crossing(t, v, 0.8 * vi, i0)), _at(t, s, _crossing(t, v, 0.1 * vi, i0))
    vb, ve = 0.8 * vi / KMH, 0.1 * vi / KMH
    return {"t0": t0, "initial_speed": vi, "stopping_time": t_stop - t0, "stopping_distance": s_stop,
            "corrected_distance": s_stop * (vn / vi) ** 2,  # ISO 21994 speed correction
            "mfdd": (vb ** 2 - ve ** 2) / (25.92 * (se - sb))}  # UN R13-H mean fully developed deceleration


def turn_response(data, t0: float, after: float = 1.0) -> dict:
    """ISO 7975 braking / ISO 9816 power-off in a turn: values at t_n = t0 + ``after`` ([R] 1 s).

    The reference circle is the steady state at t0: radius R0 = v²/a_y,
    centre on the left normal of the course angle ν = ψ + β. Keys:
    ``yaw_rate_ratio``, ``ay_ratio``, ``radius_ratio`` (R(t_n)/R0, R = v²/a_y)
    [-], ``sideslip_change`` β(t_n) − β(t0) [rad], ``yaw_deviation``
    Δψ = ψ(t_n) − ψ(t0) − ψ̇(t0)·after [rad], ``path_deviation`` distance from
    the reference circle, + outwards [m], ``speed_loss`` [m/s], ``mean_ax`` [m/s²].
    """
    t, x, y, yaw, r, ay, beta, v, ax = _get(data, "time", "x", "y", "yaw", "yaw_rate", "ay", "sideslip", "speed",
                                            "ax")
    tn = t0 + after
    a = lambda ch, when: _at(t, ch, when)  # noqa: E731
    r0, ay0, v0 = a(r, t0), a(ay, t0), a(v, t0)
    R0 = v0 ** 2 / ay0  # steady-state radius κ = a_y/v² (signed, + left)
    nu = a(yaw, t0) + a(beta, t0)
    cx, cy = a(x, t0) - R0 * math.sin(nu), a(y, t0) + R0 * math.cos(nu)
    sel = (t >= t0) & (t <= tn)
    return {"yaw_rate_ratio": a(r, tn) / r0, "ay_ratio": a(ay, tn) / ay0,
            "radius_ratio": (a(v, tn) ** 2 / a(ay, tn)) / R0, "sideslip_change": a(beta, tn) - a(beta, t0),
            "yaw_deviation": a(yaw, tn) - a(yaw, t0) - r0 * after,
            "path_deviation": math.hypot(a(x, tn) - cx, a(y, tn) - cy) - abs(R0),
            "speed_loss": v0 - a(v, tn), "mean_ax": float(np.mean(ax[sel]))}


def split_mu(data, t0: float, first_limit: float = 120 * DEG, total_limit: float = 240 * DEG) -> dict:
    """Split-μ braking: yaw and lateral deviation at t0 + 1 s and + 2 s, steering correction.

    Lateral deviation is measured from the straight line through the position
    at t0 along the heading ψ(t0), + left. Limits (UN R13-H, [R]): correction
    ≤ 120° in the first 2 s and ≤ 240° overall. Keys: ``yaw_1s``, ``yaw_2s``
    [rad], ``lateral_deviation_1s``, ``lateral_deviation_2s`` [m],
    ``steering_correction_2s``, ``steering_correction`` [rad],
    ``correction_within_limits`` (1.0/0.0).
    """
    t, x, y, yaw, d = _get(data, "time", "x", "y", "yaw", "steering_wheel_angle")
    x0, y0, p0, d0 = _at(t, x, t0), _at(t, y, t0), _at(t, yaw, t0), _at(t, d, t0)
    out = {}
    for n in (1, 2):
        tn = t0 + n
        out[f"yaw_{n}s"] = _at(t, yaw, tn) - p0
        out[f"lateral_deviation_{n}s"] = -(_at(t, x, tn) - x0) * math.sin(p0) + (_at(t, y, tn) - y0) * math.cos(p0)
    after = t >= t0
    out["steering_correction_2s"] = float(np.max(np.abs(d[after & (t <= t0 + 2)] - d0)))
    out["steering_correction"] = float(np.max(np.abs(d[after] - d0)))
    out["correction_within_limits"] = float(out["steering_correction_2s"] <= first_limit
                                            and out["steering_correction"] <= total_limit)
    return out


def split_mu_launch(data, t0: float, after: float) -> dict:
    """Split-μ acceleration: deviations, steering correction and speed gained from t0 to t0 + ``after``.

    Lateral deviation is measured as in :func:`split_mu`, from the straight
    line through the position at t0 along ψ(t0), + left. Keys:
    ``heading_deviation`` ψ(t0 + after) − ψ(t0) [rad], ``lateral_deviation``
    [m], ``steering_correction`` max |δ_H − δ_H(t0)| over the window [rad],
    ``speed_gained`` v(t0 + after) − v(t0) [m/s].
    """
    t, x, y, yaw, d, v = _get(data, "time", "x", "y", "yaw", "steering_wheel_angle", "speed")
    tn = t0 + after
    x0, y0, p0, d0 = _at(t, x, t0), _at(t, y, t0), _at(t, yaw, t0), _at(t, d, t0)
    window = (t >= t0) & (t <= tn)
    return {"heading_deviation": _at(t, yaw, tn) - p0,
            "lateral_deviation": -(_at(t, x, tn) - x0) * math.sin(p0) + (_at(t, y, tn) - y0) * math.cos(p0),
            "steering_correction": float(np.max(np.abs(d[window] - d0))),
            "speed_gained": _at(t, v, tn) - _at(t, v, t0)}


# --- longitudinal performance ------------------------------------------------------------------

def acceleration(data) -> dict:
    """0-100 km/h time (from the last standstill sample, or the record start) and elasticity 80-120 km/h.

    Keys: ``time_0_100``, ``time_80_120`` [s] (nan when a speed is not reached).
    """
    t, v = _get(data, "time", "speed")
    still = np.nonzero(v <= 1e-3)[0]
    i_start = still[still < np.argmax(v)][-1] if still.size and np.any(still < np.argmax(v)) else 0
    t100 = _crossing(t, v, 100 * KMH, i_start)
    t80 = _crossing(t, v, 80 * KMH)
    t120 = _crossing(t, v, 120 * KMH, int(np.searchsorted(t, t80)) if not math.isnan(t80) else 0)
    return {"time_0_100": t100 - t[i_start], "time_80_120": t120 - t80}
