"""The library cars' K&C data (estimated, switched on as shipped): what they mean.

Each car's file carries camber, toe and caster curves and compliances typical of its suspension types,
used by the model (``kinematics_and_compliance`` is true by default). The virtual rig gives the file's figures back
(within 1 %, as tests/analysis/test_kc_rig.py explains), and the signs the files' comments give them are
the ones Gillespie's understeer terms read (ch. 6): toe-out in bump at the front and toe-in at the rear are
roll understeer, ΔU = (ε_f − ε_r) φ' > 0; the compliances, front steering out of the turn, are compliance
understeer on balance.
"""

import pytest

import vdlab
from vdlab.analysis import understeer as us
from vdlab.analysis.kc_rig import kc_rig
from vdlab.params.schema import kc_off

CARS = vdlab.list_vehicles()
CHECKED = ("camber_gain", "bump_steer", "caster_gain", "lateral_force_compliance_steer",
           "longitudinal_force_compliance_steer", "lateral_compliance", "longitudinal_compliance")
TYPICAL = {"camber_gain": 1.0, "bump_steer": 0.2, "caster_gain": 0.5, "lateral_force_compliance_steer": 5e-6,
           "longitudinal_force_compliance_steer": 5e-6, "lateral_compliance": 1.5e-6,
           "longitudinal_compliance": 5e-6}  # the schema's typical magnitudes (for the zero ones)


@pytest.mark.parametrize("name", CARS)
def test_a_library_car_ships_kc_data_switched_on_and_the_rig_reads_them(name):
    car = vdlab.load_vehicle(name)
    sp = car.data.suspension
    assert sp.front.kinematics_and_compliance and sp.rear.kinematics_and_compliance
    assert sp.front.lateral_force_compliance_steer < 0.0  # data are there: the fronts steer out of the turn
    rig = kc_rig(car)
    for field in CHECKED:
        for w, wheel in enumerate(("fl", "fr", "rl", "rr")):
            given = getattr(car.data.suspension.corner(wheel), field)
            tol = 0.01 * (abs(given) if given else TYPICAL[field])
            assert getattr(rig, field)[w] == pytest.approx(given, abs=tol), (field, wheel)
    b = us.understeer_breakdown(car, us.TERMS, speed=60 / 3.6)
    assert b.contributions["roll_steer"] > 0.0  # roll understeer, as the files say
    assert b.contributions["force_compliance"] > 0.0  # compliance understeer on balance
    off = us.understeer_breakdown(car.with_changes(kc_off()), us.TERMS, speed=60 / 3.6)
    # switched off: no K&C term (1e-12: the breakdown's differences of two solutions, round-off of U ~ 3e-3)
    assert all(abs(off.contributions[t]) < 1e-12 for t in us.KC_TERMS)
