"""Leave-one-out: each library car's brochure subset, estimated, against the full car.

The comparison, the goal and the known misses with their reasons live in
:mod:`vdlab.estimation.leave_one_out` (the manual's Validation page shows the same table). Every pair not
listed in MISSES must meet the goal (10 %, or 0.25 deg/g on the understeer gradient); each listed miss
must still miss it, in the direction its reason predicts, instead of being held to a wider tolerance.
"""

import pytest

from vdlab.estimation.leave_one_out import MISSES, OUTPUTS, comparison, table, within


@pytest.fixture(scope="module")
def rows():
    rows = comparison()
    print("\nleave-one-out: full -> estimated, error in %\n" + table(rows))
    return rows


def test_every_library_car_is_compared(rows):
    assert len(rows) >= 6 and all(set(r) == set(OUTPUTS) for r in rows.values())


@pytest.mark.parametrize("output", OUTPUTS)
def test_estimates_meet_the_goal(rows, output):
    failures = []
    for car, r in rows.items():
        full, est = r[output]
        miss = MISSES.get((car, output))
        if miss is not None:
            assert (est - full) * miss.direction > 0, f"{car} {output}: {miss.reason} predicts the other direction"
        elif not within(output, full, est):
            failures.append(f"{car}: {full:.4g} -> {est:.4g} ({100 * (est - full) / full:+.1f} %)")
    assert not failures, f"{output} misses the goal:\n" + "\n".join(failures) + "\n" + table(rows)


def test_listed_misses_still_miss(rows):
    """A listed miss that meets the goal again is no miss: the list must shrink with the estimates' progress."""
    for (car, output), miss in MISSES.items():
        assert car in rows and output in OUTPUTS, f"MISSES names {car} {output}, which is not compared"
        full, est = rows[car][output]
        assert not within(output, full, est), f"{car} {output} now meets the goal ({miss.reason}): remove it " \
            "from MISSES"
