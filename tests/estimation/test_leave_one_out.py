"""Leave-one-out: each library car's brochure subset (leave_one_out.brochure), estimated, against the full car.

The compared outputs come from the theory calculators (static axle loads, roll gradient, understeer
gradient, power-limited top speed, stopping distance from 100 km/h on μ = 1 without ABS); the goal is
10 % on each. Where a car misses it for a reason no brochure can fix, the miss is listed in MISSES with
that reason, and the test checks the direction the reason predicts instead of a wider tolerance.
"""

import pytest

from leave_one_out import OUTPUTS, comparison, table

GOAL = 0.10
# The understeer gradient is the difference of the two axles' cornering compliances (each about 3-4 deg/g in
# a passenger car), so near-neutral cars (0.1 deg/g) cannot be held to 10 % of it: 0.25 deg/g, about 7 % of
# one axle's compliance (inside the ±20 % the estimated tire states), is the floor of the goal.
UNDERSTEER_FLOOR = 0.25  # deg/g

MISSES = {
    # The light van's file is laden (400 kg payload 0.2 m ahead of the rear axle, 49 % front), a brochure's
    # kerb state is 60 % front: the layout's front share cannot know the payload. Its front load comes out
    # high, and so the understeer.
    ("light_van", "front axle load"): "laden file",
    ("light_van", "rear axle load"): "laden file",
    ("light_van", "understeer gradient"): "laden file",
    # The city car's file rolls 6.2 deg/g, softer than the class's 5.5 deg/g (no brochure gives roll data);
    # and its Dugoff tires carry per-axle cornering stiffnesses chosen for a near-neutral car, where the
    # estimate's load-scaled Pacejka tire gives the usual understeer of a 61 %-front car.
    ("city_car", "roll gradient"): "softer than its class",
    ("city_car", "understeer gradient"): "file's own tire stiffnesses",
}
DIRECTION = {  # the sign of (estimated - full) each reason predicts
    ("light_van", "front axle load"): +1, ("light_van", "rear axle load"): -1,
    ("light_van", "understeer gradient"): +1, ("city_car", "roll gradient"): -1,
    ("city_car", "understeer gradient"): +1,
}


@pytest.fixture(scope="module")
def rows():
    rows = comparison()
    print("\nleave-one-out: full -> estimated, error in %\n" + table(rows))
    return rows


def _within(output, full, est):
    if output == "understeer gradient":
        return abs(est - full) <= max(GOAL * abs(full), UNDERSTEER_FLOOR)
    return abs(est - full) <= GOAL * abs(full)


def test_every_library_car_is_compared(rows):
    assert len(rows) >= 6 and all(set(r) == set(OUTPUTS) for r in rows.values())


@pytest.mark.parametrize("output", OUTPUTS)
def test_estimates_meet_the_goal(rows, output):
    failures = []
    for car, r in rows.items():
        full, est = r[output]
        if (car, output) in MISSES:
            assert (est - full) * DIRECTION[(car, output)] > 0, f"{car} {output}: {MISSES[(car, output)]} predicts " \
                "the other direction"
        elif not _within(output, full, est):
            failures.append(f"{car}: {full:.4g} -> {est:.4g} ({100 * (est - full) / full:+.1f} %)")
    assert not failures, f"{output} misses the goal:\n" + "\n".join(failures) + "\n" + table(rows)


def test_listed_misses_still_miss(rows):
    """A listed miss that meets the goal again is no miss: the list must shrink with the estimates' progress."""
    for (car, output), why in MISSES.items():
        full, est = rows[car][output]
        assert not _within(output, full, est), f"{car} {output} now meets the goal: remove it from MISSES"
