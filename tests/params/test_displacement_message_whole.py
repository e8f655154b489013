"""The displacement-against-hull refusal, read whole on both sides of its band: the ratio it
quotes and the band it states are the ones a user needs to mend the file."""

from __future__ import annotations

import dataclasses

import pytest

from petrel_ctrl.errors import ParameterError


@pytest.mark.parametrize("A", [0.00406, 10.0])
def test_a_displacement_that_does_not_fit_the_hull_says_by_how_much(r1, A):
    m, rho, l = r1.mass.m_displaced, r1.environment.rho, r1.geometry.l
    with pytest.raises(ParameterError) as err:
        dataclasses.replace(r1, geometry=dataclasses.replace(r1.geometry, A=A))
    assert str(err.value) == (
        f"mass.m_displaced = {m:g} kg: {m / (rho * l * A):.3g} times rho l A = {rho * l * A:.4g} kg; "
        "expected 0.01 to 10 times (a displacement that fits the hull's length and area)")
