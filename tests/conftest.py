import pytest

from rotordrop.scenario import load_scenario


@pytest.fixture
def quiet_drop():
    """A centric drop with no unbalance and no spin: a clean vertical fall."""

    def make(**overrides):
        base = {"eccentric.angle": 0.0, "rotor.unbalance.balance_grade": 0.0, "drop.speed": 0.0}
        base.update(overrides)
        return load_scenario("Pang2023", base)

    return make
