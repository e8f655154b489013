"""The turn trim's radius range is the one its error message states."""

from __future__ import annotations

import pytest

from petrel_ctrl import trim
from petrel_ctrl.errors import TrimError


@pytest.mark.parametrize("radius", [1.9, -1.9, 0.0, 2e5])
def test_a_radius_outside_2_m_to_100_km_is_refused_with_the_range(r1, radius):
    with pytest.raises(TrimError, match=r"turn trim: radius = .* m is outside \[2, 100000\] m"):
        trim.trim_turn(r1, n=13.3, radius=radius)


def test_a_radius_of_2_5_m_passes_the_range_check_and_fails_on_the_rudder(r1):
    # inside the range: the solver runs, and stops on the rudder's limit, not on the range
    with pytest.raises(TrimError) as err:
        trim.trim_turn(r1, n=13.3, radius=2.5)
    assert "outside [" not in str(err.value) and "turn trim" in str(err.value)
