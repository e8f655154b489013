"""Bad input gets a project error naming what is wrong (issue 10).

Hypothesis edits one leaf of the bundled parameter (and scenario) tree at a time with
adversarial values; loading must then give a validated set or a ParameterError (a
ScenarioError) naming the key, never another exception.  The physically impossible values
a corpus of bad files found accepted are each checked by name.
"""

from __future__ import annotations

import copy
import math
import tomllib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from petrel_ctrl import params, trim
from petrel_ctrl.errors import ParameterError, PetrelError, ScenarioError
from petrel_ctrl.scenario import bundled_scenario_text, load_scenario, loads_scenario

BASE = tomllib.loads(params.bundled_text("petrel"))
SCENARIO = tomllib.loads(bundled_scenario_text("cruise_depth_step"))


def _leaves(d, prefix=()):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, prefix + (k,))
        elif k not in ("source", "unit", "description", "name", "targets", "identified"):
            yield prefix + (k,)


LEAVES = sorted(_leaves(BASE))
SCENARIO_LEAVES = sorted(_leaves(SCENARIO))


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v == math.inf else "-inf" if v == -math.inf else repr(v))
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + " }"
    return str(v)


def _dumps(d, prefix="") -> str:
    """A minimal TOML writer for these trees (tables of scalars, inline tables, lists)."""
    lines, tables = [], []
    for k, v in d.items():
        if isinstance(v, dict) and any(isinstance(x, dict) for x in v.values()):
            tables.append((k, v))
        elif isinstance(v, dict) and prefix == "" and k not in ("value",):
            tables.append((k, v))
        else:
            lines.append(f"{k} = {_toml_value(v)}")
    out = "\n".join(lines) + "\n"
    for k, v in tables:
        name = f"{prefix}{k}"
        inner = [f"{kk} = {_toml_value(vv)}" for kk, vv in v.items()]
        out += f"\n[{name}]\n" + "\n".join(inner) + "\n"
    return out


def _set(tree, path, value):
    d = copy.deepcopy(tree)
    node = d
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return d


BAD_VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5e-324, -5e-324, 1e300, -1e300, 1e6, -1e6, 1e-9]),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([10**400, -(10**400)]),
    st.booleans(), st.text(st.characters(min_codepoint=32, max_codepoint=126), max_size=5),
    st.lists(st.floats(allow_nan=False), max_size=4),
    st.dictionaries(st.sampled_from(["value", "x"]), st.integers(), max_size=2),
)


def test_the_writer_round_trips_the_bundled_file():
    assert params.loads(_dumps(BASE)) == params.load()


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(path=st.sampled_from(LEAVES), value=BAD_VALUES)
def test_any_one_bad_leaf_is_a_parameter_error_naming_it(path, value):
    text = _dumps(_set(BASE, path, value))
    try:
        v = params.loads(text)
    except ParameterError as exc:
        msg = str(exc)
        named = [p for p in path if p not in ("value",)]
        assert any(n in msg for n in named), (path, value, msg)
        return
    assert isinstance(v, params.Vehicle)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(path=st.sampled_from([p for p in LEAVES if p[0] in ("mass", "inertia", "added_mass", "viscous",
                                                                "propeller", "geometry")]),
       factor=st.sampled_from([0.0, 0.5, 0.9, 1.1, 2.0, 10.0, -1.0]))
def test_an_accepted_variant_trims_or_says_why(path, factor):
    """A scaled coefficient that passes validation is a vehicle the solvers handle: a trim or
    a TrimError, never a traceback or a NaN."""
    leaf = BASE
    for k in path:
        leaf = leaf[k]
    if not isinstance(leaf, (int, float)) or isinstance(leaf, bool):
        return
    try:
        v = params.loads(_dumps(_set(BASE, path, leaf * factor)))
    except ParameterError:
        return
    try:
        tp = trim.trim_cruise(v, 1.5)
    except PetrelError:
        return
    assert all(math.isfinite(x) for x in tp.x) and all(math.isfinite(x) for x in tp.eigenvalues.real)


@pytest.mark.parametrize("path, value, words", [
    (("mass", "l_b", "value"), 1e6, "mass.l_b"),                       # a lever arm of 10^6 m
    (("mass", "l_rr", "value"), 100.0, "mass.l_rr"),                   # a 100 m roll arm
    (("inertia", "J_h", "value"), [1e300, 1e300, 1e300], "inertia.J_h"),
    (("inertia", "J_h", "value"), [0.9782, 72.77, 1.0], "triangle inequality"),
    (("added_mass", "l22", "value"), 1e300, "added_mass.l22"),
    (("viscous", "K_p", "value"), 1e300, "viscous.K_p"),
    (("viscous", "X0", "value"), 0.34, "viscous.X0"),                  # drag that pushes forward
    (("viscous", "X0", "value"), 0.0, "viscous.X0"),                   # no drag
    (("limits", "m0", "min"), -1e6, "limits.m0"),                      # a ballast of 10^6 kg
    (("mass", "m_displaced", "value"), 130000.0, "mass"),              # a 130 t vehicle of PETREL's size
    (("actuators", "m0", "tau"), 5e-324, "actuators.m0.tau"),          # 1 / tau overflows
    (("geometry", "A", "value"), 5e-324, "geometry.A"),
    (("mass", "m_w", "value"), 5e-324, "mass"),
    (("mass", "z_w", "value"), 10**400, "mass.z_w"),                   # too large for a float
    (("added_mass", "l26", "value"), 200.0, "positive-definite"),
])
def test_physically_impossible_values_are_rejected(path, value, words):
    with pytest.raises(ParameterError, match=words.replace(".", r"\.")):
        params.loads(_dumps(_set(BASE, path, value)))


def test_a_sign_written_as_a_float_is_the_same_reading():
    v = params.loads(_dumps(_set(BASE, ("model", "y_sign"), -1.0)))
    assert v.model.y_sign == -1 and type(v.model.y_sign) is int and v == params.load()


@pytest.mark.parametrize("encode, ok", [
    (lambda t: b"\xef\xbb\xbf" + t.encode("utf-8"), True),     # a byte-order mark, as some editors save
    (lambda t: t.encode("utf-16"), False),
    (lambda t: t.replace("Wang", "Wäng").encode("latin-1"), False),
    (lambda t: bytes(range(256)) * 4, False),
])
def test_file_encodings(tmp_path, encode, ok):
    p = tmp_path / "p.toml"
    p.write_bytes(encode(params.bundled_text("petrel")))
    if ok:
        assert params.load(p) == params.load()
    else:
        with pytest.raises(ParameterError, match=r"not UTF-8|not valid TOML"):
            params.load(p)


def test_deeply_nested_and_folder_files(tmp_path):
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 5000 + "]" * 5000)
    with pytest.raises(ParameterError, match="nested too deeply|not valid TOML"):
        params.load(deep)
    with pytest.raises(ParameterError, match="is a folder"):
        params.load(tmp_path)
    with pytest.raises(ScenarioError, match="nested too deeply|not valid TOML"):
        load_scenario(deep)


@settings(max_examples=200, deadline=None)
@given(path=st.sampled_from(SCENARIO_LEAVES), value=BAD_VALUES)
def test_any_one_bad_scenario_leaf_is_a_scenario_error(path, value):
    try:
        sc = loads_scenario(_dumps(_set(SCENARIO, path, value)))
    except ScenarioError as exc:
        assert any(p in str(exc) for p in path), (path, value, str(exc))
        return
    assert sc.duration > 0


@pytest.mark.parametrize("section", ["initial", "noise", "spec", "mpc", "reference", "current"])
def test_a_scenario_table_given_as_a_number(section):
    text = _dumps({**{k: v for k, v in SCENARIO.items() if k != section}, section: 5})
    with pytest.raises(ScenarioError, match=rf"\[{section}\] = 5: expected a table"):
        loads_scenario(text)


def test_zero_gravity_trims_or_says_why(r1):
    """g = 0 is allowed (the model's energy checks).  Without gravity nothing balances the
    propeller torque's roll, nor drives a glide: neither has an equilibrium, and each says
    so with a finite residual (before, the residual was scaled by 1 / g: a NaN)."""
    import dataclasses

    v = dataclasses.replace(r1, environment=dataclasses.replace(r1.environment, g=0.0))
    with pytest.raises(PetrelError, match=r"best scaled residual \d") as err:
        trim.trim_cruise(v, 1.5)
    assert "nan" not in str(err.value)
    for glide in (lambda: trim.trim_glide(v, -math.radians(30.0), m0=0.5),
                  lambda: trim.trim_spiral(v, m0=0.5, lp=0.01, gamma_r=0.35)):
        with pytest.raises(PetrelError, match="needs gravity"):
            glide()


def test_scenario_tables_validate_on_replace_like_parameter_sets():
    """One mechanism for every TOML table: the scenario's tables are ranged dataclasses,
    checked when varied in Python as when loaded."""
    import dataclasses

    sc = load_scenario("glide_sawtooth")
    with pytest.raises(ScenarioError, match=r"current\.down = 2\.0 m/s: expected a value in \[-0\.5, 0\.5\]"):
        dataclasses.replace(sc.current, down=2.0)
    with pytest.raises(ScenarioError, match=r"glide\.path_angle_deg = 10\.0 deg"):
        dataclasses.replace(sc.glide, path_angle_deg=10.0)
    with pytest.raises(ScenarioError, match="depth_top = 100.0 must be < depth_bottom"):
        dataclasses.replace(sc.glide, depth_top=100.0, depth_bottom=50.0)
    with pytest.raises(ScenarioError, match=r"glide\.yos = 2\.5: expected an integer"):
        dataclasses.replace(sc.glide, yos=2.5)
