"""The hull's cross-section fits its length: A <= l^2 and D <= l, both inclusive (an area
between 2 l and l^2 is a hull, and is accepted); and an integer too large for a float is
refused as not finite, in a parameter file as well as by the field check itself."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from petrel_ctrl import params
from petrel_ctrl.errors import ParameterError
from petrel_ctrl.params.fields import check_number


@pytest.fixture(scope="module")
def heavy(r1):
    """R1 with 400 kg displaced (and as heavy), so that a large section still displaces
    within the 0.01-10 times rho l A the mass check allows."""
    m = r1.mass
    return dataclasses.replace(m, m_displaced=400.0, m_h=m.m_h + (400.0 - m.m_fixed))


@pytest.mark.parametrize("A", [8.0, 3.19**2])  # 8 m^2 lies between 2 l = 6.38 and l^2 = 10.18
def test_an_area_up_to_l_squared_is_accepted(r1, heavy, A):
    g = dataclasses.replace(r1.geometry, A=A)
    assert dataclasses.replace(r1, geometry=g, mass=heavy).geometry.A == A


def test_an_area_past_l_squared_or_a_diameter_past_l_is_refused(r1, heavy):
    g = r1.geometry
    past = float(np.nextafter(g.l**2, np.inf))
    with pytest.raises(ParameterError, match=re.escape(f"geometry: A = {past:g} m^2 and D = {g.D:g} m against "
                                                       f"l = {g.l:g} m; expected A <= l^2 and D <= l")):
        dataclasses.replace(r1, geometry=dataclasses.replace(g, A=past), mass=heavy)
    assert dataclasses.replace(r1, geometry=dataclasses.replace(g, D=g.l)).geometry.D == g.l
    with pytest.raises(ParameterError, match=re.escape("expected A <= l^2 and D <= l")):
        dataclasses.replace(r1, geometry=dataclasses.replace(g, D=float(np.nextafter(g.l, np.inf))))


def test_an_integer_too_large_for_a_float_is_not_finite(tmp_path):
    huge = 10**400
    with pytest.raises(ParameterError, match=f"^geometry.l = {huge}: expected a finite number$"):
        check_number("geometry.l", huge, "m", (0.0, 100.0, True, False))
    text = re.sub(r"^l = \{ value = 3.19,", f"l = {{ value = {huge},", params.bundled_text("petrel"), count=1,
                  flags=re.M)
    assert f"value = {huge}," in text
    path = tmp_path / "p.toml"
    path.write_text(text)
    # the file's message shortens the value to 20 digits
    with pytest.raises(ParameterError, match=re.escape(f"p.toml: geometry.l.value = {str(huge)[:20]}...: "
                                                       "expected a finite number")):
        params.load(path)
