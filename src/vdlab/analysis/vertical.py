"""Vertical dynamics: quarter car, pitch and bounce, ISO 8608 roads, ISO 2631-1 comfort, predesign.

Sources: Gillespie, *Fundamentals of Vehicle Dynamics*, ch. 5 (quarter-car
model, isolation, wheel hop, pitch-bounce frequencies and oscillation
centres, Eqs. 5-32 to 5-36); Wong, *Theory of Ground Vehicles*, 4th ed.,
§7.2 (random road response, ∫|H|²G df); ISO 8608 road classes and the
ISO 2631-1 frequency weighting and comfort reactions as summarised in
shared/docs/standards.md §8 and §9.

Symbols inside: ms sprung corner mass, mu unsprung mass, k spring rate at the
wheel, c linear damping, kt tire stiffness, ct tire damping; M sprung mass,
Iy pitch inertia (k_y² = Iy/M), b, c_r CG to front/rear axle, Kf, Kr the
axle ride rates; n spatial frequency [cycles/m], f = v n [Hz].

Damping ratio: one definition throughout, the *modal* damping ratio
ζ = −Re λ/|λ| of a mode's eigenvalue λ (its decay per radian of oscillation:
an oscillation decays as e^(−ζ ω_n t)). :func:`quarter_car_modes` reports it
for the body and wheel-hop modes of the 2-DOF quarter car, and
:func:`suspension_predesign` chooses the damping that gives the body mode
the ζ asked for. For the sprung mass alone on its spring (no unsprung mass)
it is Gillespie's ζ = c/√(4 k M); with the wheel and tire the body mode's ζ
is lower for the same c (0.259 instead of 0.30 for the compact car's front
corner), because part of the damper's stroke goes into the tire.

Values tagged [R] in standards.md (the ISO 2631-1 comfort ranges) are exposed
as an overridable default, :data:`COMFORT_REACTIONS`; the ISO 8608 class table
and the Wk/Wd parameters are [C] (corroborated in open-source code).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vdlab.analysis import check_array, check_choice, check_nonnegative, check_positive
from vdlab.errors import InputError, Problem
from vdlab.params.derived import G, tire_values

__all__ = [
    "QuarterCar", "QuarterCarModes", "Transmissibility", "PitchBounce", "RideComfort", "SuspensionDesign",
    "ROAD_CLASSES", "REFERENCE_SPATIAL_FREQUENCY", "ROAD_BAND", "WEIGHTINGS", "COMFORT_REACTIONS",
    "linear_damping", "quarter_car", "quarter_car_modes", "transmissibility", "pitch_bounce",
    "sprung_radius_of_gyration_sq", "dynamic_index",
    "road_class_psd", "road_psd", "classify_road", "road_rms", "iso2631_weighting", "comfort_reactions",
    "ride_comfort", "suspension_predesign", "predesign_for",
]

AXLES = ("front", "rear")
REFERENCE_SPATIAL_FREQUENCY = 0.1  # n0 [cycles/m], ISO 8608 (standards.md §8)
ROAD_BAND = (0.011, 2.83)  # classification band [cycles/m], ISO 8608 [R] (standards.md §8)
# ISO 8608 classes: G_d(n0) lower limit, geometric mean, upper limit [m³] (standards.md §8, [C])
ROAD_CLASSES = {
    "A": (0.0, 16e-6, 32e-6), "B": (32e-6, 64e-6, 128e-6), "C": (128e-6, 256e-6, 512e-6),
    "D": (512e-6, 1024e-6, 2048e-6), "E": (2048e-6, 4096e-6, 8192e-6), "F": (8192e-6, 16384e-6, 32768e-6),
    "G": (32768e-6, 65536e-6, 131072e-6), "H": (131072e-6, 262144e-6, float("inf")),
}
# ISO 2631-1 weighting parameters f1, f2, f3, f4, Q4, f5, Q5, f6, Q6 [Hz] (standards.md §9, [C]);
# None means infinity (that factor is 1)
WEIGHTINGS = {
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None),
}
# ISO 2631-1 Annex C comfort reactions [R]: (lower, upper) a_w [m/s²], overlapping by design
COMFORT_REACTIONS = (
    ("not uncomfortable", 0.0, 0.315), ("a little uncomfortable", 0.315, 0.63),
    ("fairly uncomfortable", 0.5, 1.0), ("uncomfortable", 0.8, 1.6),
    ("very uncomfortable", 1.25, 2.5), ("extremely uncomfortable", 2.0, float("inf")),
)


@dataclass(frozen=True)
class QuarterCar:
    """Quarter-car parameters (SI): sprung_mass, unsprung_mass [kg], spring_rate, tire_stiffness [N/m],
    damping, tire_damping [N s/m]."""

    sprung_mass: float
    unsprung_mass: float
    spring_rate: float
    damping: float
    tire_stiffness: float
    tire_damping: float = 0.0

    def __post_init__(self):
        for name in ("sprung_mass", "unsprung_mass", "spring_rate", "tire_stiffness"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        for name in ("damping", "tire_damping"):
            object.__setattr__(self, name, check_nonnegative(name, getattr(self, name)))

    def matrices(self):
        """Mass, damping and stiffness matrices for [z_s, z_u] (z up)."""
        ms, mu, k, c, kt, ct = (self.sprung_mass, self.unsprung_mass, self.spring_rate, self.damping,
                                self.tire_stiffness, self.tire_damping)
        M = np.diag([ms, mu])
        C = np.array([[c, -c], [-c, c + ct]])
        K = np.array([[k, -k], [-k, k + kt]])
        return M, C, K


@dataclass(frozen=True)
class QuarterCarModes:
    """body_frequency, wheel_hop_frequency [Hz]: undamped, from det(K − ω² M) = 0;
    body_damping_ratio, wheel_hop_damping_ratio [-]: ζ = −Re λ/|λ| of the damped modes."""

    body_frequency: float
    wheel_hop_frequency: float
    body_damping_ratio: float
    wheel_hop_damping_ratio: float


@dataclass(frozen=True)
class Transmissibility:
    """Quarter-car response to a road displacement z_r, per metre of z_r, at frequency [Hz].

    body |z_s/z_r| [-]; body_acceleration |z̈_s/z_r| [1/s²]; suspension_travel |z_s − z_u|/|z_r| [-];
    dynamic_tire_load |F_z,dyn/z_r| [N/m].
    """

    frequency: np.ndarray
    body: np.ndarray
    body_acceleration: np.ndarray
    suspension_travel: np.ndarray
    dynamic_tire_load: np.ndarray


@dataclass(frozen=True)
class PitchBounce:
    """Pitch-bounce modes (Gillespie ch. 5): frequencies [Hz] and oscillation centres [m]
    (node ahead of the CG positive). 'bounce' is the mode whose centre lies farther from the CG."""

    bounce_frequency: float
    pitch_frequency: float
    bounce_node: float
    pitch_node: float


@dataclass(frozen=True)
class RideComfort:
    """Response to an ISO 8608 road at speed [m/s].

    road_class (or 'custom'), psd_reference G_d(n0) [m³], waviness w [-];
    rms_body_acceleration [m/s²] unweighted; weighted_rms_acceleration a_w [m/s²] (ISO 2631-1 Wk);
    rms_dynamic_tire_load [N]; rms_suspension_travel [m]; comfort: every matching reaction.
    """

    speed: float
    road_class: str
    psd_reference: float
    waviness: float
    rms_body_acceleration: float
    weighted_rms_acceleration: float
    rms_dynamic_tire_load: float
    rms_suspension_travel: float
    comfort: tuple[str, ...]


@dataclass(frozen=True)
class SuspensionDesign:
    """Predesign for a target body frequency [Hz] and modal damping ratio [-]: ride_rate, spring_rate
    [N/m], damping [N s/m]."""

    target_frequency: float
    damping_ratio: float
    ride_rate: float
    spring_rate: float
    damping: float


def linear_damping(velocity, force) -> float:
    """Linearised damping [N s/m]: the mean of the bump and rebound slopes of the curve at 0 m/s
    (each the slope of the piecewise-linear curve just beside 0)."""
    v = check_array("damper_velocity", velocity)
    f = check_array("damper_force", force)
    eps = 1e-6 * max(float(np.max(np.abs(v))), 1e-3)
    f0 = np.interp(0.0, v, f)
    bump = (np.interp(eps, v, f) - f0) / eps
    rebound = (f0 - np.interp(-eps, v, f)) / eps
    return float((bump + rebound) / 2)


def quarter_car(vehicle, axle: str = "front") -> QuarterCar:
    """The quarter car of one corner of ``axle``: sprung mass = static wheel load / g − unsprung mass."""
    check_choice("axle", axle, AXLES)
    d = vehicle.derived
    wheel = "fl" if axle == "front" else "rl"
    susp = vehicle.data.suspension.corner(wheel)
    tire = vehicle.data.tire.corner(wheel)
    g = vehicle.data.general
    mu = g.unsprung_mass_front if axle == "front" else g.unsprung_mass_rear
    load = d.static_wheel_loads[0 if axle == "front" else 2]
    return QuarterCar(sprung_mass=load / G - mu, unsprung_mass=mu, spring_rate=susp.spring_rate,
                      damping=linear_damping(susp.damper_velocity, susp.damper_force),
                      tire_stiffness=tire_values(vehicle, wheel)["vertical_stiffness"],
                      tire_damping=tire.vertical_damping)


def quarter_car_modes(qc: QuarterCar) -> QuarterCarModes:
    """Body and wheel-hop natural frequencies (roots of det(K − ω² M) = 0) and damping ratios."""
    M, C, K = qc.matrices()
    ms, mu, k, kt = qc.sprung_mass, qc.unsprung_mass, qc.spring_rate, qc.tire_stiffness
    # det(K − ω² M) = 0: ms mu ω⁴ − (ms (k + kt) + mu k) ω² + k kt = 0 (Gillespie ch. 5, 2-DOF quarter car);
    # the small root in the cancellation-free form, so a very light wheel or stiff tire stays exact
    a, b, c = ms * mu, ms * (k + kt) + mu * k, k * kt
    low = 2 * c / (b + np.sqrt(b * b - 4 * a * c))
    w2 = (low, c / (a * low))
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ C]])
    lam = np.linalg.eigvals(A)
    lam = lam[np.argsort(np.abs(lam))]
    zeta = -lam.real / np.abs(lam)  # ζ = −Re λ / |λ|
    # the two slowest eigenvalues belong to the body mode (overdamped roots: the pair closest to it)
    return QuarterCarModes(body_frequency=float(np.sqrt(w2[0]) / (2 * np.pi)),
                           wheel_hop_frequency=float(np.sqrt(w2[1]) / (2 * np.pi)),
                           body_damping_ratio=float(zeta[0]), wheel_hop_damping_ratio=float(zeta[-1]))


def _responses(qc: QuarterCar, f: np.ndarray):
    """Complex Z_s, Z_u per unit Z_r at frequencies f [Hz]."""
    w = 2 * np.pi * f
    s = 1j * w
    ms, mu, k, c, kt, ct = (qc.sprung_mass, qc.unsprung_mass, qc.spring_rate, qc.damping, qc.tire_stiffness,
                            qc.tire_damping)
    a11 = ms * s ** 2 + c * s + k  # ms z̈s = −k(zs − zu) − c(żs − żu)
    a12 = -(c * s + k)
    a22 = mu * s ** 2 + (c + ct) * s + k + kt  # mu z̈u = k(zs − zu) + c(żs − żu) − kt(zu − zr) − ct(żu − żr)
    rhs = kt + ct * s
    det = a11 * a22 - a12 * a12
    zs = -a12 * rhs / det
    zu = a11 * rhs / det
    return zs, zu, s


def transmissibility(qc: QuarterCar, frequencies) -> Transmissibility:
    """|z_s/z_r|, body acceleration, suspension travel and dynamic tire load per unit road input."""
    f = check_array("frequencies", frequencies, minimum=0.0)
    zs, zu, s = _responses(qc, f)
    tire = (qc.tire_stiffness + qc.tire_damping * s) * (1 - zu)  # F_dyn = kt (zr − zu) + ct (żr − żu)
    return Transmissibility(frequency=f, body=np.abs(zs), body_acceleration=np.abs(s ** 2 * zs),
                            suspension_travel=np.abs(zs - zu), dynamic_tire_load=np.abs(tire))


def pitch_bounce(vehicle) -> PitchBounce:
    """Pitch and bounce frequencies and oscillation centres of the sprung mass (Gillespie ch. 5).

    Uses the sprung mass and its CG, the axle ride rates (spring and tire in series, both
    wheels) and the sprung body's own pitch inertia about its CG: the vehicle's, less the
    wheels carried at the axles and the shift of the CG (parallel-axis theorem,
    :func:`vdlab.params.derived.sprung_inertia`, as the model packs it).
    """
    d = vehicle.derived
    M = d.sprung_mass
    b = d.sprung_cg_to_front_axle
    c = vehicle.data.general.wheelbase - b
    Kf, Kr = 2 * d.ride_rate_front, 2 * d.ride_rate_rear
    return pitch_bounce_modes(M, sprung_radius_of_gyration_sq(vehicle), b, c, Kf, Kr)


def sprung_radius_of_gyration_sq(vehicle) -> float:
    """k_y² [m²] of the sprung body: its pitch inertia about its own CG over the sprung mass."""
    from vdlab.params.derived import sprung_inertia

    return float(sprung_inertia(vehicle)[1, 1] / vehicle.derived.sprung_mass)


def dynamic_index(vehicle) -> float:
    """Gillespie's dynamic index k_y²/(b c) of the sprung body (b, c: its CG to the axles) [-]: at 1 the front
    and rear ride as two independent quarter cars, away from 1 the axles couple through pitch."""
    b = vehicle.derived.sprung_cg_to_front_axle
    return sprung_radius_of_gyration_sq(vehicle) / (b * (vehicle.data.general.wheelbase - b))


def pitch_bounce_modes(mass, radius_of_gyration_sq, cg_to_front_axle, cg_to_rear_axle, ride_rate_front,
                       ride_rate_rear) -> PitchBounce:
    """Gillespie's pitch-bounce solution for M [kg], k² [m²], b, c [m], Kf, Kr [N/m] (axle rates)."""
    M, k2, b, c = mass, radius_of_gyration_sq, cg_to_front_axle, cg_to_rear_axle
    Kf, Kr = ride_rate_front, ride_rate_rear
    alpha = (Kf + Kr) / M  # Gillespie Eq. 5-32
    beta = (Kr * c - Kf * b) / M  # Gillespie Eq. 5-33
    gamma = (Kf * b ** 2 + Kr * c ** 2) / (M * k2)  # Gillespie Eq. 5-34
    root = np.sqrt((alpha - gamma) ** 2 / 4 + beta ** 2 / k2)
    w1 = np.sqrt((alpha + gamma) / 2 - root)  # Gillespie Eq. 5-35, lower frequency
    w2 = np.sqrt((alpha + gamma) / 2 + root)  # upper frequency
    if beta == 0:  # uncoupled: pure bounce (node at infinity) and pure pitch (node at the CG)
        bounce_first = abs(w1 ** 2 - alpha) <= abs(w2 ** 2 - alpha)
        x1, x2 = (np.inf, 0.0) if bounce_first else (0.0, np.inf)
    else:
        x1 = beta / (w1 ** 2 - alpha)  # Gillespie Eq. 5-36, oscillation centre Z/θ
        x2 = beta / (w2 ** 2 - alpha)
    modes = sorted([(w1, x1), (w2, x2)], key=lambda m: abs(m[1]), reverse=True)
    (wb, xb), (wp, xp) = modes
    return PitchBounce(bounce_frequency=float(wb / (2 * np.pi)), pitch_frequency=float(wp / (2 * np.pi)),
                       bounce_node=float(xb), pitch_node=float(xp))


def road_class_psd(road_class: str) -> float:
    """G_d(n0) [m³] of an ISO 8608 class 'A'..'H': the class's geometric mean (standards.md §8)."""
    check_choice("road_class", road_class, tuple(ROAD_CLASSES))
    return ROAD_CLASSES[road_class][1]


def road_psd(spatial_frequency, psd_reference: float, waviness: float = 2.0) -> np.ndarray:
    """Road displacement PSD G_d(n) = G_d(n0)(n/n0)^−w [m³] at n [cycles/m] (ISO 8608)."""
    n = check_array("spatial_frequency", spatial_frequency, minimum=0.0, strict=True)
    gd0 = check_positive("psd_reference", psd_reference)
    return gd0 * (n / REFERENCE_SPATIAL_FREQUENCY) ** (-float(waviness))  # ISO 8608, G_d(n)


def classify_road(psd_reference: float) -> str:
    """The ISO 8608 class of G_d(n0) [m³]: lower limit inclusive, upper exclusive."""
    gd0 = check_positive("psd_reference", psd_reference)
    for name, (lo, _, hi) in ROAD_CLASSES.items():
        if lo <= gd0 < hi:
            return name
    raise AssertionError("unreachable: the classes cover (0, inf)")


def road_rms(psd_reference: float, band=ROAD_BAND, waviness: float = 2.0) -> float:
    """RMS road height [m] over ``band`` [cycles/m]: √∫G_d(n) dn (closed form)."""
    gd0 = check_positive("psd_reference", psd_reference)
    n1, n2 = band
    n0, w = REFERENCE_SPATIAL_FREQUENCY, float(waviness)
    if w == 1.0:
        return float(np.sqrt(gd0 * n0 * np.log(n2 / n1)))
    return float(np.sqrt(gd0 * n0 ** w * (n2 ** (1 - w) - n1 ** (1 - w)) / (1 - w)))  # ∫ n^−w dn


def iso2631_weighting(frequency, weighting: str = "Wk", complex_output: bool = False) -> np.ndarray:
    """ISO 2631-1 frequency weighting |W(f)| at ``frequency`` [Hz]: the product H_h H_l H_t H_s of
    the standard's band-limiting and weighting transfer functions (standards.md §9, s = jω)."""
    check_choice("weighting", weighting, tuple(WEIGHTINGS))
    f = check_array("frequency", frequency, minimum=0.0, strict=True)
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = WEIGHTINGS[weighting]
    s = 2j * np.pi * f
    w1, w2, w3, w4 = (2 * np.pi * x for x in (f1, f2, f3, f4))
    hh = 1 / (1 + np.sqrt(2) * w1 / s + (w1 / s) ** 2)  # ISO 2631-1 high-pass, f1
    hl = 1 / (1 + np.sqrt(2) * s / w2 + (s / w2) ** 2)  # ISO 2631-1 low-pass, f2
    ht = (1 + s / w3) / (1 + s / (q4 * w4) + (s / w4) ** 2)  # ISO 2631-1 acceleration-velocity transition
    hs = 1.0
    if f5 is not None:
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        hs = (w5 / w6) ** 2 * (1 + s / (q5 * w5) + (s / w5) ** 2) / (1 + s / (q6 * w6) + (s / w6) ** 2)  # upward step
    h = hh * hl * ht * hs
    return h if complex_output else np.abs(h)


def comfort_reactions(weighted_rms: float, reactions=COMFORT_REACTIONS) -> tuple[str, ...]:
    """Every ISO 2631-1 Annex C reaction whose range holds a_w [m/s²] (the ranges overlap; [R])."""
    a = check_nonnegative("weighted_rms", weighted_rms)
    return tuple(name for name, lo, hi in reactions if lo <= a < hi)


def ride_comfort(qc: QuarterCar, speed: float, road_class: str | None = "C", psd_reference: float | None = None,
                 waviness: float = 2.0, band=ROAD_BAND, points: int = 4000, weighting: str = "Wk",
                 reactions=COMFORT_REACTIONS) -> RideComfort:
    """RMS responses of a quarter car driven at ``speed`` [m/s] over an ISO 8608 road.

    G_z(f) = G_d(f/v)/v (standards.md §8); each RMS is √∫|H(f)|² G_z(f) df over the road band
    mapped to time frequency (Wong §7.2); the weighted RMS multiplies by |W(f)|² (ISO 2631-1).
    Give ``road_class`` or ``psd_reference`` G_d(n0) [m³] (then road_class=None).
    """
    v = check_positive("speed", speed)
    if psd_reference is None:
        if road_class is None:
            raise InputError([Problem("road_class", "got None, expected a class 'A'..'H' or a psd_reference")])
        gd0, label = road_class_psd(road_class), road_class
    else:
        gd0, label = check_positive("psd_reference", psd_reference), "custom"
    n1, n2 = band
    f = np.geomspace(v * n1, v * n2, int(points))
    gz = road_psd(f / v, gd0, waviness) / v  # standards.md §8, G_z(f) = G_d(n)/v
    zs, zu, s = _responses(qc, f)
    acc2 = np.abs(s ** 2 * zs) ** 2 * gz
    wk2 = iso2631_weighting(f, weighting) ** 2
    tire2 = np.abs((qc.tire_stiffness + qc.tire_damping * s) * (1 - zu)) ** 2 * gz
    travel2 = np.abs(zs - zu) ** 2 * gz
    rms = lambda g: float(np.sqrt(np.trapezoid(g, f)))  # Wong §7.2, σ² = ∫|H|² G df
    aw = rms(acc2 * wk2)
    return RideComfort(speed=v, road_class=label, psd_reference=gd0, waviness=float(waviness),
                       rms_body_acceleration=rms(acc2), weighted_rms_acceleration=aw,
                       rms_dynamic_tire_load=rms(tire2), rms_suspension_travel=rms(travel2),
                       comfort=comfort_reactions(aw, reactions))


def suspension_predesign(sprung_mass: float, target_frequency: float, damping_ratio: float,
                         tire_stiffness: float | None = None, unsprung_mass: float | None = None,
                         tire_damping: float = 0.0) -> SuspensionDesign:
    """Spring rate and damping for a body frequency [Hz] and a modal damping ratio ζ [-] (Gillespie ch. 5).

    Ride rate K = (2π f)² m_s; with a tire stiffness kt in series the spring is k = K kt/(kt − K).
    The damping c gives the body mode the modal damping ratio ζ = −Re λ/|λ| (the definition of
    :func:`quarter_car_modes`): without ``unsprung_mass``, of the sprung mass on k and c,
    c = 2 ζ √(k m_s) (Gillespie's ζ = c/√(4 k M)); with it (and the tire), of the quarter car's body
    mode, found by root finding on c (the smallest c that reaches ζ).
    """
    ms = check_positive("sprung_mass", sprung_mass)
    fn = check_positive("target_frequency", target_frequency)
    zeta = check_nonnegative("damping_ratio", damping_ratio)
    K = (2 * np.pi * fn) ** 2 * ms  # ω² = K / m_s
    k = K
    if tire_stiffness is not None:
        kt = check_positive("tire_stiffness", tire_stiffness)
        if kt <= K:
            raise InputError([Problem("tire_stiffness", f"got {kt:g} N/m, expected more than the ride rate "
                                      f"{K:g} N/m that the target frequency needs", kt)])
        k = K * kt / (kt - K)  # springs in series: 1/K = 1/k + 1/kt
    c = 2 * zeta * np.sqrt(k * ms)  # Gillespie ch. 5, ζ = c / √(4 k M): the 1-DOF modal ratio
    if unsprung_mass is not None:
        if tire_stiffness is None:
            raise InputError([Problem("tire_stiffness", "an unsprung mass needs the tire stiffness under it, "
                                      "got None", None)])
        c = _damping_for_body_mode(ms, check_positive("unsprung_mass", unsprung_mass), k, kt,
                                   check_nonnegative("tire_damping", tire_damping), zeta)
    return SuspensionDesign(target_frequency=fn, damping_ratio=zeta, ride_rate=float(K), spring_rate=float(k),
                            damping=float(c))


def _damping_for_body_mode(ms, mu, k, kt, ct, zeta) -> float:
    """The smallest damping c [N s/m] whose quarter car has the body-mode modal damping ratio ``zeta``
    (ζ(c) rises from ~0, peaks, then falls as a stiff damper locks the wheel to the body)."""
    from scipy.optimize import brentq

    def excess(c):
        return quarter_car_modes(QuarterCar(ms, mu, k, c, kt, ct)).body_damping_ratio - zeta

    grid = 2 * np.sqrt(k * ms) * np.linspace(0.0, 4.0, 81)  # 0 .. 4 × the 1-DOF critical damping
    values = [excess(c) for c in grid]
    for j in range(len(grid) - 1):
        if values[j] <= 0.0 <= values[j + 1]:
            return float(brentq(excess, grid[j], grid[j + 1], xtol=1e-9, rtol=1e-12))
    best = max(values) + zeta
    raise InputError([Problem("damping_ratio", f"got {zeta:g}: this quarter car's body mode reaches at most "
                              f"ζ = {best:.3f}", zeta)])


def predesign_for(vehicle, axle: str, target_frequency: float, damping_ratio: float) -> SuspensionDesign:
    """:func:`suspension_predesign` for one corner of ``vehicle``'s ``axle``: its sprung mass, tire and wheel,
    so that :func:`quarter_car_modes` of the designed corner reports the asked ζ."""
    qc = quarter_car(vehicle, axle)
    return suspension_predesign(qc.sprung_mass, target_frequency, damping_ratio, qc.tire_stiffness,
                                qc.unsprung_mass, qc.tire_damping)
