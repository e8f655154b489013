"""The near-neutral condition |m_fixed - m_displaced| <= 0.1 m_displaced at its boundary
exactly (a vehicle 10 % heavy or light is accepted; one hull-mass ulp past it is refused),
and an inertia of the wrong length named by its field."""

from __future__ import annotations

import dataclasses
import re

import numpy as np
import pytest

from petrel_ctrl.errors import ParameterError


@pytest.mark.parametrize("m_displaced, m_fixed", [(100.0, 110.0), (200.0, 180.0), (200.0, 220.0)])
def test_exactly_ten_percent_off_neutral_is_accepted(r1, m_displaced, m_fixed):
    m = r1.mass
    rest = m.m_w + m.m_p + m.m_r
    edge = dataclasses.replace(m, m_h=m_fixed - rest, m_displaced=m_displaced)
    assert edge.m_fixed == m_fixed and abs(edge.m_fixed - m_displaced) == 0.1 * m_displaced
    assert dataclasses.replace(r1, mass=edge).mass.m_fixed == m_fixed
    away = np.inf if m_fixed > m_displaced else -np.inf
    past = dataclasses.replace(edge, m_h=float(np.nextafter(edge.m_h, away)))
    with pytest.raises(ParameterError, match=re.escape("expected within 10 %")):
        dataclasses.replace(r1, mass=past)


@pytest.mark.parametrize("name", ["J_h", "J_w", "J_p", "J_r"])
def test_an_inertia_without_three_moments_is_named(r1, name):
    with pytest.raises(ParameterError, match=re.escape(f"inertia.{name} = (1.0, 1.0): expected 3 principal moments")):
        dataclasses.replace(r1.mass, **{name: (1.0, 1.0)})
