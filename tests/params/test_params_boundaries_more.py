"""Parameter checks at their edges, and the table names in the loader's messages: an added
mass of exactly 10 m_displaced is allowed (the bound is inclusive, as its message says),
just above it is not; an unknown control in [actuators] is named with its table; and a
cruise trim with no depth given is at the surface (z = 0)."""

from __future__ import annotations

import dataclasses
import re

import pytest

from petrel_ctrl import params, trim
from petrel_ctrl.errors import ParameterError


@pytest.mark.parametrize("key", ["l11", "l22", "l33"])
def test_added_mass_may_be_ten_displaced_masses_but_not_more(r1, key):
    cap = 10 * r1.mass.m_displaced
    ok = dataclasses.replace(r1, added_mass=dataclasses.replace(r1.added_mass, **{key: cap}))
    assert getattr(ok.added_mass, key) == cap
    with pytest.raises(ParameterError, match=re.escape(f"added_mass.{key} = ")):
        dataclasses.replace(r1, added_mass=dataclasses.replace(r1.added_mass, **{key: cap * (1 + 1e-9)}))


def test_an_unknown_actuator_is_named_with_its_table():
    text = params.bundled_text("petrel").replace("[actuators]", "[actuators]\nwinch = { tau = 1.0 }", 1)
    with pytest.raises(ParameterError, match=re.escape("<string>: actuators: unknown key(s) ['winch']")):
        params.loads(text)


def test_a_cruise_trim_without_a_depth_is_at_the_surface(r1):
    assert trim.trim_cruise(r1, 1.5).x_named["z"] == 0.0
