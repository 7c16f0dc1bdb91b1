"""Property tests of the nonlinear single-track model with the library cars' K&C data (model.ladder).

Over generated speeds, steering amplitudes and directions: a right-hand steer mirrors the left-hand one (the
camber and toe curves and the compliances act per side with the side's sign, so the axle's two wheels must
give mirror-image forces), and the compliance passes leave every channel finite, also for a car whose K&C
data are switched off and for a steer beyond the tires' limit.
"""

import numpy as np
from hypothesis import given, strategies as st

import vdlab
import vdlab.maneuvers as m
from property_settings import examples
from vdlab.params.schema import kc_off
from vdlab.sim.ladder import simulate_model

CARS = ("city_car", "compact_hatchback", "midsize_sedan", "sports_car", "suv")  # Dugoff, Pacejka '89, MF; engines
MIRRORED = ("yaw_rate", "ay", "vy", "roll")


@examples(12)
@given(name=st.sampled_from(CARS), speed=st.floats(30.0, 130.0), amplitude=st.floats(2.0, 200.0),
       switched_off=st.booleans())
def test_a_right_steer_mirrors_the_left_one_and_stays_finite(name, speed, amplitude, switched_off):
    car = vdlab.load_vehicle(name)
    if switched_off:
        car = car.with_changes(kc_off())
    runs = [simulate_model("single_track", car, m.get("step_steer", steering_wheel={"to": f"{sign * amplitude} deg"},
                                                      duration="3 s", initial_speed=f"{speed} km/h"),
                           output_rate=20).df for sign in (1.0, -1.0)]
    for df in runs:
        assert np.isfinite(df.to_numpy(dtype=float)).all()
    left, right = runs
    for name_ in MIRRORED:
        scale = max(np.abs(left[name_]).max(), 1e-9)
        # 1e-9 of the peak: the two sides' arithmetic rounds in a different order, nothing more
        np.testing.assert_allclose(right[name_], -left[name_], rtol=0, atol=1e-9 * scale, err_msg=name_)
    for a, b in (("fl", "fr"), ("rl", "rr")):
        scale = max(np.abs(left[f"fy_{a}"]).max(), 1e-9)
        np.testing.assert_allclose(right[f"fy_{b}"], -left[f"fy_{a}"], rtol=0, atol=1e-9 * scale)
