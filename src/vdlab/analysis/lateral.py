"""Lateral dynamics: curve speed limits and the linear bicycle model.

Sources: Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 6 (steady-state
cornering: understeer gradient, characteristic and critical speed, yaw and
lateral-acceleration gains) and ch. 9 (rollover threshold of a rigid vehicle,
static stability factor); Wong, *Theory of Ground Vehicles*, 4th ed., §5.2
(skid and overturning speeds on a banked curve); Genta, *Motor Vehicle
Dynamics*, §5.5 (the 2-DOF state-space model); ISO 4138 (U in deg/g)
as summarised in shared/docs/standards.md §4.

The bicycle model of a vehicle carries, by default, the effects the plain
model leaves out (aligning moments, static and roll camber, lateral load
transfer with load-sensitive tires, tire compliance in roll:
:mod:`vdlab.analysis.understeer`) as *effective* axle cornering stiffnesses,
C_eff = (m l2/L)/A_f and (m l1/L)/A_r with A the axle slip per lateral
acceleration that those terms give: its steady state is the extended theory's,
and ``terms=("cornering",)`` gives the textbook model.

Symbols inside: m mass, Iz yaw inertia, l1, l2 CG to axles, L wheelbase,
Cf, Cr the cornering stiffness of each axle (both tires) [N/rad], u the
forward speed, δ the road-wheel steer angle, i_s the steering ratio,
R the curve radius, β the bank angle, μ the friction, SSF = t/(2h).

.. math::

    U = \\frac{m}{L}\\left(\\frac{l_2}{C_f} - \\frac{l_1}{C_r}\\right),\\qquad
    \\frac{r}{\\delta} = \\frac{u}{L + U u^2},\\qquad
    v_{skid} = \\sqrt{gR\\frac{\\mu + \\tan\\beta}{1 - \\mu\\tan\\beta}}
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vdlab.analysis import check_array, check_choice, check_positive
from vdlab.analysis.understeer import DEFAULT_TERMS, axle_slips, check_terms
from vdlab.cache import remembered
from vdlab.errors import InputError, Problem
from vdlab.params.derived import G

__all__ = [
    "CurveLimits", "CorneringStiffness", "BicycleModel", "CharacteristicSpeed", "SteadyStateGains",
    "FrequencyResponse", "UndersteerSweep", "skid_speed", "rollover_speed", "static_stability_factor",
    "curve_limits", "cornering_stiffness", "bicycle_model", "understeer_gradient", "understeer_deg_per_g",
    "characteristic_speed", "steady_state_gains", "state_space", "frequency_response", "understeer_sweep",
]

INPUTS = ("steering_wheel", "road_wheel")


@dataclass(frozen=True)
class CurveLimits:
    """Speed limits on a curve of radius [m], bank angle [rad] and friction [-].

    skid_speed, rollover_speed [m/s] (inf when the bank holds the vehicle at any speed);
    static_stability_factor t/(2h) [-]; limited_by: 'skid' or 'rollover' (the lower speed).
    """

    radius: float
    bank_angle: float
    friction: float
    skid_speed: float
    rollover_speed: float
    static_stability_factor: float
    limited_by: str


@dataclass(frozen=True)
class CorneringStiffness:
    """Cornering stiffness of each axle (both tires) at the static loads [N/rad].

    source: 'tire model' (vdlab.tires at the static wheel loads) or 'parameter'
    (``tire.<axle>.cornering_stiffness``).
    """

    front: float
    rear: float
    source: str


@dataclass(frozen=True)
class BicycleModel:
    """The linear single-track model: mass [kg], yaw_inertia [kg m²], cg_to_front_axle,
    cg_to_rear_axle [m], cornering_stiffness_front/rear per axle [N/rad] (effective ones when
    ``terms`` holds more than 'cornering'), steering_ratio [-], terms: the understeer terms included
    (:data:`vdlab.analysis.understeer.TERMS`)."""

    mass: float
    yaw_inertia: float
    cg_to_front_axle: float
    cg_to_rear_axle: float
    cornering_stiffness_front: float
    cornering_stiffness_rear: float
    steering_ratio: float
    terms: tuple = ("cornering",)

    @property
    def wheelbase(self) -> float:
        return self.cg_to_front_axle + self.cg_to_rear_axle


@dataclass(frozen=True)
class CharacteristicSpeed:
    """speed [m/s]: characteristic speed √(L/U) (kind 'characteristic', U > 0), critical speed
    √(−L/U) (kind 'critical', U < 0), or inf (kind 'neutral', U = 0)."""

    speed: float
    kind: str


@dataclass(frozen=True)
class SteadyStateGains:
    """Steady-state gains versus speed [m/s], per radian of the chosen input.

    yaw_rate [1/s], lateral_acceleration [m/s²/rad], sideslip [-], curvature [1/m per rad];
    input: 'steering_wheel' (δ_H) or 'road_wheel' (δ).
    """

    speed: np.ndarray
    yaw_rate: np.ndarray
    lateral_acceleration: np.ndarray
    sideslip: np.ndarray
    curvature: np.ndarray
    input: str


@dataclass(frozen=True)
class FrequencyResponse:
    """Frequency response of the bicycle model at one speed [m/s].

    frequency [Hz]; yaw_rate_gain [1/s], lateral_acceleration_gain [m/s² per rad]; phases [rad]
    relative to the input ('steering_wheel' or 'road_wheel'); natural_frequency [Hz] and
    damping_ratio [-] of the yaw mode (undamped natural frequency of the 2-DOF system).
    """

    speed: float
    frequency: np.ndarray
    yaw_rate_gain: np.ndarray
    yaw_rate_phase: np.ndarray
    lateral_acceleration_gain: np.ndarray
    lateral_acceleration_phase: np.ndarray
    natural_frequency: float
    damping_ratio: float
    input: str


@dataclass(frozen=True)
class UndersteerSweep:
    """Understeer gradient for each value of the parameter at ``path``.

    values as given (SI numbers or unit strings); understeer_gradient [rad/(m/s²)]; deg_per_g [deg/g].
    """

    path: str
    values: tuple
    understeer_gradient: np.ndarray
    deg_per_g: np.ndarray


def _banked(radius, coefficient, bank_angle) -> float:
    R = check_positive("radius", radius)
    b = float(check_array("bank_angle", bank_angle))
    if not -np.pi / 2 < b < np.pi / 2:
        raise InputError([Problem("bank_angle", f"got {b} rad, expected an angle between -90 and 90 deg", b)])
    den = 1 - coefficient * np.tan(b)
    num = coefficient + np.tan(b)
    if den <= 0:
        return float("inf")
    if num <= 0:
        return 0.0
    return float(np.sqrt(G * R * num / den))  # Wong §5.2, v = √(g R (μ + tan β)/(1 − μ tan β))


def skid_speed(radius: float, friction: float, bank_angle: float = 0.0) -> float:
    """Speed [m/s] at which a vehicle slides outwards on a curve of ``radius`` [m], ``bank_angle``
    [rad] (positive: banked towards the centre) and ``friction`` μ [-]; √(μ g R) when flat."""
    return _banked(radius, check_positive("friction", friction), bank_angle)


def rollover_speed(radius: float, static_stability_factor: float, bank_angle: float = 0.0) -> float:
    """Speed [m/s] at which a rigid vehicle of SSF t/(2h) [-] tips over on a curve (Gillespie ch. 9)."""
    return _banked(radius, check_positive("static_stability_factor", static_stability_factor), bank_angle)


def static_stability_factor(vehicle) -> float:
    """Static stability factor t/(2h) [-], t the mean of the two tracks (Gillespie ch. 9)."""
    g = vehicle.data.general
    return (g.track_front + g.track_rear) / 2 / (2 * g.cg_height)  # Gillespie ch. 9, ay/g = t/2h


def curve_limits(vehicle, radius: float, friction: float, bank_angle: float = 0.0) -> CurveLimits:
    """Skid and rollover speeds of ``vehicle`` on a curve; which one comes first."""
    ssf = static_stability_factor(vehicle)
    vs = skid_speed(radius, friction, bank_angle)
    vr = rollover_speed(radius, ssf, bank_angle)
    return CurveLimits(radius=float(radius), bank_angle=float(bank_angle), friction=float(friction),
                       skid_speed=vs, rollover_speed=vr, static_stability_factor=ssf,
                       limited_by="skid" if vs <= vr else "rollover")


_STIFFNESS: dict = {}  # (tire key, load) -> cornering stiffness [N/rad] (see cornering_stiffness)


def cornering_stiffness(vehicle) -> CorneringStiffness:
    """Cf, Cr [N/rad] per axle: the two tires' dFy/dα at their static loads, from :mod:`vdlab.tires`;
    falls back to 2 × ``tire.<axle>.cornering_stiffness`` when the tire model cannot be evaluated."""
    loads = vehicle.derived.static_wheel_loads
    try:
        from vdlab import tires

        values = []
        for wheel, fz in zip(("fl", "fr", "rl", "rr"), loads):
            tire = tires.from_params(vehicle.data.tire.corner(wheel), vehicle.base_dir)
            # kept across vehicles: a sweep of a suspension or ESC parameter asks for the same tire and load
            values.append(remembered(_STIFFNESS, (tire.key, float(fz)),
                                     lambda: float(tires.cornering_stiffness(tire, [fz])[0]), 256))
        return CorneringStiffness(values[0] + values[1], values[2] + values[3], "tire model")
    except (ImportError, AttributeError, InputError) as exc:
        given = [vehicle.data.tire.corner(w).cornering_stiffness for w in ("fl", "fr", "rl", "rr")]
        if any(c is None for c in given):
            raise InputError([Problem("tire.cornering_stiffness", "the tire model could not be evaluated "
                                      f"({exc}) and no cornering_stiffness is given")]) from None
        return CorneringStiffness(given[0] + given[1], given[2] + given[3], "parameter")


def bicycle_model(vehicle, stiffness: CorneringStiffness | None = None, terms=DEFAULT_TERMS,
                  speed: float | None = None) -> BicycleModel:
    """The linear bicycle model of ``vehicle`` with the understeer ``terms``
    (:mod:`vdlab.analysis.understeer`; ``speed`` [m/s] for its speed terms).

    The axle cornering stiffnesses are ``stiffness`` (default :func:`cornering_stiffness`) for the
    'cornering' term; each further term adds its axle slip per lateral acceleration ΔA (the axle
    compliances add, Gillespie ch. 6), and the model carries the effective stiffnesses
    C_f = (m l2/L)/A_f, C_r = (m l1/L)/A_r.
    """
    on = check_terms(terms, speed)
    c = stiffness or cornering_stiffness(vehicle)
    g = vehicle.data.general
    m, L = g.mass, g.wheelbase
    cf, cr = c.front, c.rear
    if on != ("cornering",):
        ext = axle_slips(vehicle, on, speed)
        base = axle_slips(vehicle, ("cornering",), speed)
        a_f = m * g.cg_to_rear_axle / (L * cf) + ext[0] - base[0]  # axle slip per a_y, Gillespie ch. 6
        a_r = m * g.cg_to_front_axle / (L * cr) + ext[1] - base[1]
        if a_f <= 0.0 or a_r <= 0.0:
            raise InputError([Problem("terms", f"with {on!r} an axle of {vehicle.name} needs no slip to turn: "
                                      "the linear model does not hold", on)])
        cf, cr = m * g.cg_to_rear_axle / (L * a_f), m * g.cg_to_front_axle / (L * a_r)
    return BicycleModel(mass=m, yaw_inertia=g.yaw_inertia, cg_to_front_axle=g.cg_to_front_axle,
                        cg_to_rear_axle=g.cg_to_rear_axle, cornering_stiffness_front=cf,
                        cornering_stiffness_rear=cr, steering_ratio=vehicle.data.steering.ratio, terms=on)


def understeer_gradient(model: BicycleModel) -> float:
    """Understeer gradient U = m/L (l2/Cf − l1/Cr) [rad/(m/s²)], positive = understeer (Gillespie ch. 6)."""
    m, L = model.mass, model.wheelbase
    return m / L * (model.cg_to_rear_axle / model.cornering_stiffness_front
                    - model.cg_to_front_axle / model.cornering_stiffness_rear)  # Gillespie ch. 6, K = Wf/Cαf − Wr/Cαr


def understeer_deg_per_g(gradient: float) -> float:
    """U in deg/g from rad/(m/s²): U · 180/π · g (ISO 4138, standards.md §4)."""
    return float(gradient) * 180 / np.pi * G


def characteristic_speed(model: BicycleModel) -> CharacteristicSpeed:
    """Characteristic speed √(L/U) (understeer) or critical speed √(−L/U) (oversteer) [m/s]."""
    U, L = understeer_gradient(model), model.wheelbase
    if U > 0:
        return CharacteristicSpeed(float(np.sqrt(L / U)), "characteristic")  # Gillespie ch. 6, V_char
    if U < 0:
        return CharacteristicSpeed(float(np.sqrt(-L / U)), "critical")  # Gillespie ch. 6, V_crit
    return CharacteristicSpeed(float("inf"), "neutral")


def steady_state_gains(model: BicycleModel, speeds, input: str = "steering_wheel") -> SteadyStateGains:
    """Steady-state yaw-rate, lateral-acceleration, sideslip and curvature gains at ``speeds`` [m/s]."""
    check_choice("input", input, INPUTS)
    u = check_array("speeds", speeds, minimum=0.0)
    U, L = understeer_gradient(model), model.wheelbase
    k = 1 / model.steering_ratio if input == "steering_wheel" else 1.0
    den = L + U * u ** 2
    with np.errstate(divide="ignore", invalid="ignore"):
        r = u / den  # Gillespie ch. 6, yaw velocity gain r/δ = V/(L + K V²)
        ay = u ** 2 / den  # Gillespie ch. 6, lateral acceleration gain
        beta = (model.cg_to_rear_axle - model.mass * model.cg_to_front_axle * u ** 2
                / (L * model.cornering_stiffness_rear)) / den  # Gillespie ch. 6, β = l2/R − m l1 V²/(L Cr R)
        curv = 1 / den  # curvature gain 1/R per δ
    return SteadyStateGains(speed=u, yaw_rate=k * r, lateral_acceleration=k * ay, sideslip=k * beta,
                            curvature=k * curv, input=input)


def state_space(model: BicycleModel, speed: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of the bicycle model at ``speed`` [m/s]: states [v_y, r], input δ (road wheel),
    outputs [r, a_y] (Genta §5.5; slip α_f = δ − (v_y + l1 r)/u, α_r = −(v_y − l2 r)/u)."""
    u = check_positive("speed", speed)
    m, Iz = model.mass, model.yaw_inertia
    a, b = model.cg_to_front_axle, model.cg_to_rear_axle
    cf, cr = model.cornering_stiffness_front, model.cornering_stiffness_rear
    A = np.array([[-(cf + cr) / (m * u), -(cf * a - cr * b) / (m * u) - u],  # m (v̇y + u r) = Fyf + Fyr
                  [-(cf * a - cr * b) / (Iz * u), -(cf * a ** 2 + cr * b ** 2) / (Iz * u)]])  # Iz ṙ = a Fyf − b Fyr
    B = np.array([[cf / m], [cf * a / Iz]])
    C = np.array([[0.0, 1.0], A[0] + np.array([0.0, u])])  # a_y = v̇y + u r
    D = np.array([[0.0], [cf / m]])
    return A, B, C, D


def frequency_response(model: BicycleModel, speed: float, frequencies,
                       input: str = "steering_wheel") -> FrequencyResponse:
    """Gain and phase of yaw rate and lateral acceleration per input angle at ``frequencies`` [Hz]:
    H(jω) = C (jωI − A)⁻¹ B + D of :func:`state_space`."""
    check_choice("input", input, INPUTS)
    f = check_array("frequencies", frequencies, minimum=0.0)
    A, B, C, D = state_space(model, speed)
    k = 1 / model.steering_ratio if input == "steering_wheel" else 1.0
    H = np.array([(C @ np.linalg.solve(2j * np.pi * x * np.eye(2) - A, B) + D)[:, 0] for x in f.ravel()]) * k
    lam = np.linalg.eigvals(A)
    wn = float(np.sqrt(np.prod(lam).real))  # det A = ωn²
    zeta = float(-np.sum(lam).real / (2 * wn))  # trace A = −2 ζ ωn
    return FrequencyResponse(speed=float(speed), frequency=f, yaw_rate_gain=np.abs(H[:, 0]),
                             yaw_rate_phase=np.angle(H[:, 0]), lateral_acceleration_gain=np.abs(H[:, 1]),
                             lateral_acceleration_phase=np.angle(H[:, 1]), natural_frequency=wn / (2 * np.pi),
                             damping_ratio=zeta, input=input)


def understeer_sweep(vehicle, path: str, values, terms=DEFAULT_TERMS) -> UndersteerSweep:
    """U for each value of the vehicle parameter at dotted ``path`` (changed with ``with_changes``;
    the cornering stiffnesses are recomputed at the new static loads), with the understeer ``terms``."""
    values = tuple(values)
    if not values:
        raise InputError([Problem("values", "got no values, expected at least one", values)])
    out = [understeer_gradient(bicycle_model(vehicle.with_changes({path: x}), terms=terms)) for x in values]
    u = np.array(out)
    return UndersteerSweep(path=path, values=values, understeer_gradient=u,
                           deg_per_g=np.array([understeer_deg_per_g(x) for x in u]))
