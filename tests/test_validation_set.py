"""The fast tier against a tight reference on the validation set (slow: ~9 min).

Every non-chaotic metric of every scenario must stay within 2 % of the reference and the
energy audit within 1e-3 of the dissipated energy (docs/solver.md §5). The shipped tier meets
it on all eleven; a scenario that starts to miss fails here, with what missed and by how much."""

import pytest

from rotordrop.validation import SCENARIOS, compare, failures


@pytest.mark.slow
@pytest.mark.parametrize("name", SCENARIOS)
def test_fast_tier_keeps_its_accuracy_claim(name):
    assert failures(compare(name)) == {}
