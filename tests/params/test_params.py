"""Parameter loading and validation (issue 2)."""

from __future__ import annotations

import dataclasses
import re

import pytest

from petrel_ctrl import params
from petrel_ctrl.errors import ParameterError


def _text() -> str:
    return params.bundled_text("petrel")


def _replace_line(text: str, key: str, new_line: str) -> str:
    pattern = re.compile(rf"^{re.escape(key)} = .*$", re.M)
    assert pattern.search(text), key
    return pattern.sub(new_line, text, count=1)


def test_bundled_sets_load_with_sources(r1, reading_b):
    assert r1.reading == "R1" and reading_b.reading == "B"
    assert r1.mass.m_fixed == pytest.approx(130.0)  # A8: 9 + 3 + 18 + 100
    assert r1.source_of("mass.z_w").identified
    assert "4.3 zigzag/pitch" in r1.calibration_targets()
    # B differs from R1 exactly in its four documented readings.
    assert reading_b.model.am_coriolis == "no_munk" and reading_b.model.roll_unit == "p+r"
    assert reading_b.viscous.N_dv == pytest.approx(0.126)
    assert reading_b.mass.z_w == pytest.approx(0.119)
    assert "4.4 spiral/turning diameter" in reading_b.calibration_targets()
    # every value carries a unit and a source
    assert all(s.unit and s.source for s in r1.sources)


def test_load_from_file_round_trip(tmp_path, r1):
    path = tmp_path / "p.toml"
    path.write_text(_text())
    assert params.load(path) == r1


@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda t: t.replace("[geometry]", "[geometry]\nspan = { value = 1.8, unit = \"m\", source = \"x\" }"),
         r"geometry: unknown key\(s\) \['span'\]"),
        (lambda t: _replace_line(t, "D", ""), r"geometry: missing key\(s\) \['D'\]"),
        (lambda t: _replace_line(t, "m_p", 'm_p = { value = nan, unit = "kg", source = "x" }'),
         r"mass\.m_p\.value = nan: expected a finite number"),
        (lambda t: _replace_line(t, "m_w", 'm_w = { value = inf, unit = "kg", source = "x" }'),
         r"mass\.m_w\.value = inf"),
        (lambda t: _replace_line(t, "m_h", 'm_h = { value = 0.0, unit = "kg", source = "x" }'),
         r"mass\.m_h = 0\.0 kg: expected a value in \(0, 5000\] kg"),
        (lambda t: _replace_line(t, "A", 'A = { value = -0.06, unit = "m^2", source = "x" }'),
         r"geometry\.A = -0\.06 m\^2: expected a value in \[0\.0001, 100\] m\^2"),
        (lambda t: _replace_line(t, "J_w", 'J_w = { value = [0.1956, -1.0, 14.442], unit = "kg m^2", source = "x" }'),
         r"inertia\.J_w = \(0\.1956, -1\.0, 14\.442\) kg m\^2: expected each value in \(0, 100000\]"),
        (lambda t: _replace_line(t, "l33", 'l33 = { value = -125.0, unit = "kg", source = "x" }'),
         r"added_mass\.l33 = -125\.0"),
        (lambda t: _replace_line(t, "lp", 'lp = { min = 0.2, max = -0.2, unit = "m", source = "x" }'),
         r"limits\.lp: min = 0\.2 > max = -0\.2"),
        (lambda t: t.replace('am_coriolis = "none"', 'am_coriolis = "kirchhoff"'),
         r"model\.am_coriolis = 'kirchhoff': unknown model reading; expected one of \['none', 'no_munk', 'full'\]"),
        (lambda t: t.replace("rate_nd = 0.5", "rate_nd = 0.7"), r"model\.rate_nd = 0\.7: unknown model reading"),
        (lambda t: t.replace("y_sign = -1", "y_sign = true"), r"model\.y_sign = True: unknown model reading"),
        (lambda t: t.replace("rudder_factor = 1.0", "rudder_factor = 5.0"), r"model\.rudder_factor = 5\.0: expected a number in \[0, 2\]"),
        (lambda t: _replace_line(t, "l", 'l = { value = 3.19, unit = "cm", source = "x" }'),
         r"geometry\.l\.unit = 'cm': expected 'm'"),
        (lambda t: _replace_line(t, "g", 'g = { value = "9.81", unit = "m/s^2", source = "x" }'),
         r"environment\.g\.value = '9\.81': expected a number"),
        (lambda t: t.replace("tau = 5.0", "tau = 0.0"), r"actuators\.m0\.tau = 0\.0 s: expected a value in \[0\.001, 10000\] s"),
        (lambda t: t + "\n[extra]\n", r"unknown key\(s\) \['extra'\]"),
        (lambda t: t + "\nthis is not toml", r"not valid TOML"),
    ],
)
def test_bad_files_are_rejected_with_the_key(tmp_path, edit, match):
    path = tmp_path / "bad.toml"
    path.write_text(edit(_text()))
    with pytest.raises(ParameterError, match=match) as info:
        params.load(path)
    assert str(path) in str(info.value)


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(ParameterError, match="cannot be read"):
        params.load(tmp_path / "nope.toml")


def test_replace_revalidates(r1):
    with pytest.raises(ParameterError, match="model.am_coriolis"):
        dataclasses.replace(r1.model, am_coriolis="munk")
    with pytest.raises(ParameterError, match=r"mass\.m_r = -3\.0"):
        dataclasses.replace(r1.mass, m_r=-3.0)
    ok = dataclasses.replace(r1, model=dataclasses.replace(r1.model, am_coriolis="full"))
    assert ok.model.am_coriolis == "full" and ok != r1
