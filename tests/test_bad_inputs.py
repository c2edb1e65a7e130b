"""Bad input, generated from the schema: every leaf field of the scenario × every kind of bad
value gives one InputError line naming the field, the value and what is allowed (CLI: exit 2).

The matrix runs in-process through the loader; a handful of cells go through the real CLI.
"""

import math
from pathlib import Path

import pytest
from typer.testing import CliRunner

from rotordrop.cli import app
from rotordrop.errors import InputError
from rotordrop.scenario import load_scenario
from rotordrop.scenario.checks import RULES
from rotordrop.scenario.fields import leaf_fields

BASE = "Pang2023"
FIELDS = leaf_fields()
NAN = float("nan")

# kind -> the value tried in every field
VALUES = {
    "negative": -1.0,
    "zero": 0,
    "nan": NAN,
    "inf": float("inf"),
    "huge": 1e300,
    "wrong_dimension": "1 K",
    "wrong_type": [1, 2],
    "junk": "twenty thousand",
}
KINDS = [*VALUES, "unknown_key"]


def _accepts(spec, kind) -> bool:
    """Whether the field's declared range/type lets VALUES[kind] through."""
    value = VALUES[kind]
    if spec.kind == "number":
        return isinstance(value, (int, float)) and spec.allows(float(value))
    if spec.kind == "count":
        return isinstance(value, int) and spec.lo <= value <= spec.hi
    if spec.kind == "bool":
        return value == 0 and kind == "zero"
    if spec.kind == "text":
        return isinstance(value, str) and not spec.path.endswith(".bearing")
    return False


def _cells():
    for path, spec in FIELDS.items():
        for kind in KINDS:
            if kind == "unknown_key" or not _accepts(spec, kind):
                yield pytest.param(path, kind, id=f"{path}-{kind}")


def _typo(path: str) -> str:
    head, _, key = path.rpartition(".")
    return f"{head}.{key}{key[-1]}" if head else f"{key}{key[-1]}"


def _assert_one_line(exc: InputError, field: str, value=None):
    msg = str(exc)
    assert "\n" not in msg, msg
    assert exc.field.split("[")[0] == field, msg
    assert msg.startswith(f"{exc.field} = ")
    assert exc.allowed.strip(), msg
    if value is not None:
        assert repr(value) in msg, msg


@pytest.mark.parametrize("path, kind", list(_cells()))
def test_every_field_rejects_every_bad_kind_in_one_line(path, kind):
    if kind == "unknown_key":
        wrong = _typo(path)
        with pytest.raises(InputError) as exc:
            load_scenario(BASE, {wrong: 1.0})
        assert f"did you mean '{path}'?" in str(exc.value)
        _assert_one_line(exc.value, wrong)
        return
    value = VALUES[kind]
    with pytest.raises(InputError) as exc:
        load_scenario(BASE, {path: value})
    _assert_one_line(exc.value, path, value if kind != "nan" or FIELDS[path].kind != "vector" else None)


def _rule_fields(path):
    return {f for r in RULES if path in r.fields for f in r.fields}


@pytest.mark.parametrize("path, kind", [(p, k) for p, s in FIELDS.items() for k in VALUES if _accepts(s, k)])
def test_values_inside_the_declared_range_load(path, kind):
    try:
        sc = load_scenario(BASE, {path: VALUES[kind]})
    except InputError as exc:  # only a cross-field rule on this field may object
        assert exc.field in _rule_fields(path), str(exc)
        return
    node = sc
    for key in path.split("."):
        node = getattr(node, key)
    assert node == VALUES[kind]


def test_every_numeric_field_declares_its_unit_and_range():
    for path, spec in FIELDS.items():
        if spec.kind in ("number", "count"):
            assert spec.lo is not None and spec.hi is not None and spec.lo < spec.hi, path
            assert spec.kind == "count" or spec.unit is not None, path


@pytest.mark.parametrize("path", [p for p in FIELDS if "." in p][::7])
def test_unknown_keys_in_a_file_suggest_the_field(path):
    head, _, key = path.rpartition(".")
    data = node = {"base": BASE}
    for part in head.split("."):
        node = node.setdefault(part, {})
    node[key + key[-1]] = 1
    with pytest.raises(InputError) as exc:
        load_scenario(data)
    assert f"did you mean '{path}'?" in str(exc.value)


def test_vector_elements_are_checked():
    for bad, word in (([NAN, 0, -1], "finite"), ([0, 0, 0], "non-zero"), ([0, 0], "3 numbers"),
                      ([0, 0, 1, 1], "3 numbers"), ("down", "3 numbers")):
        with pytest.raises(InputError) as exc:
            load_scenario(BASE, {"environment.gravity_direction": bad})
        assert exc.value.field.startswith("environment.gravity_direction") and word in str(exc.value)


# -------------------------------------------------------------------- cross-field checks

CROSS = [
    ({"drop.stop_speed": "25000 rpm"}, "drop.stop_speed", "below drop.speed"),
    ({"rotor.polar_inertia": 2.0}, "rotor.polar_inertia", "Jp < 2 Jt"),
    ({"amb.upper_position": -0.06}, "amb.upper_position", "must differ"),
    ({"solver.max_step": "1e-9 s"}, "solver.max_step", "could never finish"),
    ({"solver.output_rate": "1e7 Hz", "drop.duration": "100 s"}, "solver.output_rate", "GiB"),
]


@pytest.mark.parametrize("overrides, field, allowed", CROSS)
def test_cross_field_checks(overrides, field, allowed):
    with pytest.raises(InputError) as exc:
        load_scenario(BASE, overrides)
    _assert_one_line(exc.value, field)
    assert allowed in str(exc.value)


def test_absurd_magnitudes_of_the_issue_are_rejected():
    for overrides, word in (({"rotor.mass": "1e300 kg"}, "plausible range"),
                            ({"rotor.mass": "1e-6 kg"}, "plausible range"),
                            ({"solver.max_step": 1e-12}, "plausible range"),
                            ({"solver.output_rate": "1e9 Hz"}, "plausible range")):
        with pytest.raises(InputError, match=word):
            load_scenario(BASE, overrides)


def test_stream_bounds_the_memory_check():
    ok = load_scenario(BASE, {"solver.output_rate": "1e6 Hz", "drop.duration": "60 s", "solver.stream": True})
    assert ok.solver.stream
    with pytest.raises(InputError, match="solver.stream = true"):
        load_scenario(BASE, {"solver.output_rate": "1e6 Hz", "drop.duration": "60 s"})


# -------------------------------------------------------------------- through the real CLI

runner = CliRunner()

ZIP_STUDY = Path(__file__).parents[1] / "examples" / "study_speed_zip.toml"
CLI_CELLS = [
    (["show", "--set", "drop.speed=20 000 rpm"], "drop.speed = '20 000 rpm'"),
    (["show", "--set", "rotor.mass=45 55 kg"], "rotor.mass = '45 55 kg'"),
    (["show", "--set", "rotor.mass=1e300"], "plausible range"),
    (["show", "--set", "environment.gravity=nan"], "environment.gravity = nan"),
    (["show", "--set", "environment.gravity_direction=[nan, 0, -1]"], "environment.gravity_direction[0] = nan"),
    (["show", "--set", "upper.bearing=NOPE"], "upper.bearing = 'NOPE'"),
    (["show", "--set", "lower.support=rigd"], "did you mean 'rigid'?"),
    (["show", "--set", "rotor.mas=45"], "did you mean 'rotor.mass'?"),
    (["show", "--set", "drop.stop_speed=30000 rpm"], "below drop.speed"),
    (["run", "--set", "solver.max_step=1e-12"], "solver.max_step = 1e-12"),
    (["run", "--set", "rotor.mass=1e-6"], "rotor.mass = 1e-06"),
    (["bearing", "71913C", "--axial=-441"], "--axial = -441.0: expected a finite load >= 0 N"),
    (["bearing", "61809", "--axial", "441"], "--axial = 441.0: 61809 is modelled as radial-only"),
    (["bearing", "61809", "--pair"], "--pair = 'pair': 61809 is a deep-groove bearing"),
    (["sweep", str(ZIP_STUDY), "--workers", "0"], "--workers = 0: a positive integer"),
    (["sweep", str(ZIP_STUDY), "--executor", "foo"], "--executor = 'foo': one of serial"),
    (["assess", "--executor", "foo"], "--executor = 'foo': one of serial"),
    (["show", "--set", "rotor.mass=45 kg", "--set", "rotor.mass = 50 kg"],
     "--set = 'rotor.mass': given twice ('rotor.mass=45 kg' and 'rotor.mass = 50 kg')"),
    (["show", "--set", "=45 kg"], "--set = '=45 kg': no field path before '='"),
    (["show", "--set", "rotor..mass=45"], "rotor..mass = 45: an empty name in the dotted path"),
]


@pytest.mark.parametrize("args, text", CLI_CELLS)
def test_cli_one_line_exit_2(args, text, tmp_path):
    if args[0] in ("run", "sweep", "assess"):  # nothing written outside tmp_path
        args = [*args, "--out", str(tmp_path / "out")] + (["--no-figures"] if args[0] == "run" else [])
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    assert text in lines[0]


def test_cli_message_keeps_brackets_and_stays_one_line_when_long(tmp_path):
    study = tmp_path / "s.toml"
    study.write_text('[study]\nname = "s"\n[study.set]\n"rotor.mass" = "40 kg"\n'
                     '[[axis]]\npath = "rotor.mass"\nvalues = ["45 kg", "50 kg"]\n')
    res = runner.invoke(app, ["sweep", str(study), "--out", str(tmp_path / "o"), "--executor", "serial"])
    assert res.exit_code == 2
    assert "already fixed in [study.set]" in res.output and len(res.output.strip().splitlines()) == 1


def test_show_validates_exactly_as_run():
    # the model-level checks (initial contact, bearing data) are run's, and now show's too
    res = runner.invoke(app, ["show", "--set", "eccentric.angle=0.5 deg"])
    assert res.exit_code == 2 and "already touches" in res.output
    res = runner.invoke(app, ["show", "--set", "upper.contact.axial.stiffness=1e5 N/mm"])
    assert res.exit_code == 2 and "upper.contact.axial.stiffness" in res.output


def test_contact_stiffness_unit_follows_the_exponent():
    sc = load_scenario(BASE, {"upper.contact.axial.stiffness": "1e5 N/mm**1.5"})
    assert sc.upper.contact.axial.stiffness == pytest.approx(1e5 * 1e3**1.5)
    sc = load_scenario(BASE, {"upper.contact.axial.exponent": 2.2, "upper.contact.axial.stiffness": "1e5 N/mm**2.2"})
    assert sc.upper.contact.axial.stiffness == pytest.approx(1e5 * 1e3**2.2)
    sc = load_scenario(BASE, {"upper.contact.axial.law": "kelvin", "upper.contact.axial.stiffness": "1e5 N/mm"})
    assert sc.upper.contact.axial.stiffness == pytest.approx(1e8)
    assert math.isclose(load_scenario(BASE).upper.contact.radial.stiffness, 3.378e8)


def test_fields_command_lists_every_field_with_unit_and_range():
    res = runner.invoke(app, ["fields"], env={"COLUMNS": "200"})
    assert res.exit_code == 0
    for path in FIELDS:
        assert path in res.output
    assert "0.01 to 100000 kg" in res.output


def test_every_field_says_what_it_means():
    assert [p for p, spec in FIELDS.items() if not spec.description] == []


def test_fields_command_keeps_paths_whole_and_says_what_each_means_in_80_columns():
    res = runner.invoke(app, ["fields", "upper.friction"], env={"COLUMNS": "80"})
    lines = res.output.splitlines()
    assert res.exit_code == 0 and max(map(len, lines)) <= 80
    i = lines.index("upper.friction.radial.regularisation_speed = 0.01")
    assert lines[i + 1].strip() == FIELDS["upper.friction.radial.regularisation_speed"].description
    assert lines[i + 2].strip() == "takes > 0; 1e-06 to 10 m/s"


@pytest.mark.parametrize(("prefix", "hint"), [("uper", "did you mean 'upper'?"),
                                              ("upper.frction", "did you mean 'upper.friction'?"),
                                              ("housing", "did you mean 'lower.housing' or 'upper.housing'?"),
                                              ("mass", "did you mean 'lower.housing.mass', 'rotor.mass' or 'upper.housing.mass'?"),
                                              ("slices", "did you mean 'lower.slices' or 'upper.slices'?"),
                                              ("zzz", "the fields start with name | description")])
def test_fields_with_a_prefix_that_matches_nothing_is_an_input_error(prefix, hint):
    res = runner.invoke(app, ["fields", prefix], env={"COLUMNS": "300"})
    assert res.exit_code == 2 and f"prefix = {prefix!r}: no scenario field starts with it" in res.output
    assert hint in res.output and len(res.output.strip().splitlines()) == 1


@pytest.mark.parametrize("load", ["1e300", "nan", "-1", "inf"])
def test_bearing_calculator_loads(load):
    res = runner.invoke(app, ["bearing", "71913C", "--axial", load])
    assert res.exit_code == 2 and "--axial = " in res.output and len(res.output.strip().splitlines()) == 1
