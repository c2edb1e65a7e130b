"""The strict unit parser (rotordrop.units): one number, one unit expression, nothing multiplied."""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rotordrop.errors import InputError
from rotordrop.units import to_si

# (written unit, SI unit of the field, factor to SI)
UNITS = [
    ("kg", "kg", 1.0),
    ("g", "kg", 1e-3),
    ("mm", "m", 1e-3),
    ("µm", "m", 1e-6),
    ("rpm", "rad/s", math.pi / 30),
    ("rev/s", "rad/s", 2 * math.pi),
    ("r/min", "rad/s", math.pi / 30),  # as every output writes a speed
    ("rev/min", "rad/s", math.pi / 30),
    ("deg", "rad", math.pi / 180),
    ("N/mm**1.5", "N/m**1.5", 1e3**1.5),
    ("N/m^(10/9)", "N/m**1.1111111111111112", 1.0),
    ("N*s/mm", "N*s/m", 1e3),
    ("kg m**2", "kg*m**2", 1.0),
    ("1/s", "1/s", 1.0),
    ("Hz", "1/s", 1.0),
    ("%", "", 1e-2),
    ("", "", 1.0),
]

ACCEPTED = [
    ("45 kg", "kg", 45.0),
    ("45kg", "kg", 45.0),
    ("+45 kg", "kg", 45.0),
    ("-0.2 mm", "m", -2e-4),
    ("4.5e1 kg", "kg", 45.0),
    (".5 mm", "m", 5e-4),
    ("20000 rpm", "rad/s", 2000 * math.pi / 3),
    ("1e5 N/mm**1.5", "N/m**1.5", 1e5 * 1e3**1.5),
    ("70 N*s/mm", "N*s/m", 7e4),
    ("0.3", "", 0.3),
    ("20/s", "1/s", 20.0),
    (45, "kg", 45.0),
    (2.5e-3, "m/s", 2.5e-3),
]

REJECTED = [
    ("20 000 rpm", "rad/s", "second number"),  # pint alone: 20 * 000 = 0 r/min
    ("45 55 kg", "kg", "second number"),  # pint alone: 2475 kg
    ("1,5 kg", "kg", "second number"),
    ("45 1 kg", "kg", "second number"),
    ("45 kg/2", "kg", "second number"),
    ("2**3 kg", "kg", "cannot parse"),
    ("kg", "kg", "cannot parse"),
    ("", "kg", "cannot parse"),
    ("45 blorbs", "kg", "unknown unit 'blorbs'"),
    ("45 m", "kg", "wrong dimension"),
    ("333 Hz", "rad/s", "angle per time"),  # pint alone: 333 rad/s, not 333 rev/s
    ("0.05", "rad", "angle needs its unit"),
    ("1e5 N/mm", "N/m**1.5", "wrong dimension"),
    ("nan rpm", "rad/s", "finite"),
    ("inf kg", "kg", "finite"),
    (float("nan"), "kg", "finite"),
    (True, "kg", "expected a number"),
    ([45], "kg", "expected a number"),
]


@pytest.mark.parametrize("text, unit, si", ACCEPTED)
def test_accepted_values(text, unit, si):
    assert to_si(text, unit, "f") == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("text, unit, allowed", REJECTED)
def test_rejected_values_name_the_field_and_say_why(text, unit, allowed):
    with pytest.raises(InputError) as exc:
        to_si(text, unit, "rotor.mass")
    msg = str(exc.value)
    assert exc.value.field == "rotor.mass" and msg.startswith("rotor.mass = ")
    assert allowed in msg and "\n" not in msg


finite = st.floats(min_value=-1e200, max_value=1e200, allow_nan=False, allow_infinity=False)
number_text = st.one_of(finite.map(repr), st.integers(-10**12, 10**12).map(str))
unit = st.sampled_from(UNITS)


@settings(max_examples=300, deadline=None)
@given(x=finite, u=unit, spacing=st.sampled_from(["{x} {u}", "{x}{u}", "  {x}   {u}  "]))
def test_round_trip(x, u, spacing):
    written, si_unit, factor = u
    if spacing == "{x}{u}" and written[:1].isdigit():  # "5.01/s" would read as 5.01 per second
        spacing = "{x} {u}"
    text = spacing.format(x=repr(x), u=written)
    assert to_si(text, si_unit, "f") == pytest.approx(x * factor, rel=1e-12, abs=1e-300)


@settings(max_examples=300, deadline=None)
@given(a=number_text, b=number_text, sep=st.sampled_from([" ", "  ", ",", ", ", "\t"]), u=unit)
def test_juxtaposed_numbers_are_rejected(a, b, sep, u):
    written, si_unit, _ = u
    with pytest.raises(InputError, match="second number"):
        to_si(f"{a}{sep}{b} {written}".rstrip(), si_unit, "f")


@settings(max_examples=400, deadline=None)
@given(text=st.text(max_size=30), u=unit)
def test_any_text_is_a_finite_number_or_one_input_error(text, u):
    try:
        x = to_si(text, u[1], "f")
    except InputError as exc:
        assert "\n" not in str(exc).replace(text, "")
    else:
        assert math.isfinite(x)
