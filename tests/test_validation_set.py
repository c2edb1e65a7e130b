"""The fast tier against a tight reference on the validation set (slow: ~15 min).

Every non-chaotic metric must stay within 2 % of the reference and the energy audit within
1e-3 of the dissipated energy — except the misses measured and listed in docs/solver.md §5,
which are named here one by one: a new miss fails, and a listed miss that starts to pass
fails too (so the list can only shrink)."""

import pytest

from rotordrop.validation import SCENARIOS, compare, failures

#: scenario → the criteria the shipped tier misses today (docs/solver.md §5); "energy" is the
#: energy residual, the rest are metric names
KNOWN_MISSES: dict[str, set[str]] = {
    "tilted, static start": {"orbit_max_radius_upper_m", "ring_spinup_time_upper_s"},
}


@pytest.mark.slow
@pytest.mark.parametrize("name", SCENARIOS)
def test_fast_tier_keeps_its_accuracy_claim(name):
    assert set(failures(compare(name))) == KNOWN_MISSES.get(name, set())
