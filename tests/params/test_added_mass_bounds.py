"""The added-mass plausibility bounds, with the bound the message states computed here from
the set's displaced mass and hull length."""

from __future__ import annotations

import dataclasses
import re

import pytest

from petrel_ctrl.errors import ParameterError


@pytest.mark.parametrize("key, rotational", [("l11", False), ("l33", False), ("l44", True), ("l55", True),
                                             ("l66", True)])
def test_an_added_mass_past_ten_times_the_body_is_refused(r1, key, rotational):
    m, l = r1.mass.m_displaced, r1.geometry.l
    bound = 10 * m * l**2 if rotational else 10 * m
    ok = dataclasses.replace(r1, added_mass=dataclasses.replace(r1.added_mass, **{key: 0.999 * bound}))
    assert getattr(ok.added_mass, key) == 0.999 * bound
    with pytest.raises(ParameterError) as err:
        dataclasses.replace(r1, added_mass=dataclasses.replace(r1.added_mass, **{key: 1.001 * bound}))
    msg = str(err.value)
    assert msg.startswith(f"added_mass.{key} = ")
    stated = float(re.search(r"= ([0-9.e+]+) kg( m\^2)?$", msg).group(1))
    assert stated == pytest.approx(bound, rel=1e-3)
