"""The execution screen's switches of the control systems (ABS, ESC, TCS): they show the vehicle's settings, a
switch gives the vehicle with that system on or off, and what is not a list of the systems is refused."""

import pytest

pytest.importorskip("dash", reason="dash is not installed")

import vdlab
from vdlab.app import execution
from vdlab.errors import InputError


def _ids(component, found):
    if getattr(component, "id", None) is not None:
        found.append(component.id)
    children = getattr(component, "children", None)
    for child in children if isinstance(children, (list, tuple)) else [children]:
        if hasattr(child, "to_plotly_json"):
            _ids(child, found)
    return found


def test_switches_show_the_vehicle_and_set_its_systems():
    car = vdlab.load_vehicle("midsize_sedan")
    on = ["brakes.abs_enabled", "brakes.esc_enabled", "brakes.tcs_enabled"]
    assert execution.systems_on(car) == on  # the library car has all three
    unchanged = execution.systems_from_form(on, car)
    assert unchanged is car  # nothing switched: the tab's vehicle stays as it is (no edit recorded)
    no_esc = execution.systems_from_form(["brakes.abs_enabled", "brakes.tcs_enabled"], car)
    assert no_esc.data.brakes.esc_enabled is False and no_esc.data.brakes.abs_enabled is True
    no_tcs = execution.systems_from_form(["brakes.abs_enabled", "brakes.esc_enabled"], car)
    assert no_tcs.data.brakes.tcs_enabled is False and no_tcs.data.brakes.esc_enabled is True
    assert execution.systems_on(execution.systems_from_form([], car)) == []
    assert "exec-systems" in _ids(execution.layout(), [])


@pytest.mark.parametrize("bad", [None, "brakes.esc_enabled", ["brakes.traction_enabled"], [3]])
def test_a_bad_switch_value_is_a_problem_not_a_traceback(bad):
    with pytest.raises(InputError) as err:
        execution.systems_from_form(bad, vdlab.load_vehicle("midsize_sedan"))
    assert err.value.problems[0].path == "systems"
