"""The cruise MPC's speed schedule: the nearest trim speed, with a hysteresis of a fifth of
the spacing past the midpoint, one neighbour at a time."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from petrel_ctrl.control.mpc.supervisor import MPCAutopilot

SCHEDULE = ((1.0, "cruise@1"), (1.5, "cruise@1.5"), (2.0, "cruise@2"), (2.5, "cruise@2.5"))


def _pick(phase: str, speed: float) -> str:
    # _scheduled reads only the schedule and the current phase
    return MPCAutopilot._scheduled(SimpleNamespace(schedule=SCHEDULE, phase=phase), speed)


@pytest.mark.parametrize("phase, speed, expected", [
    ("cruise@2", 2.0, "cruise@2"),
    # from 2.0 down: the switch point is 2.0 - 0.7 * 0.5 = 1.65 m/s
    ("cruise@2", 1.70, "cruise@2"),
    ("cruise@2", 1.60, "cruise@1.5"),
    # a far lower speed still moves one neighbour only
    ("cruise@2", 0.9, "cruise@1.5"),
    # up: 2.0 + 0.35 = 2.35 m/s
    ("cruise@2", 2.30, "cruise@2"),
    ("cruise@2", 2.40, "cruise@2.5"),
    # at the ends there is no neighbour on the outer side
    ("cruise@1", 0.5, "cruise@1"),
    ("cruise@2.5", 3.0, "cruise@2.5"),
    ("cruise@1", 1.40, "cruise@1.5"),
    ("cruise@2.5", 2.10, "cruise@2"),
    # from the second entry down to the first: 1.5 - 0.35 = 1.15 m/s
    ("cruise@1.5", 1.16, "cruise@1.5"),
    ("cruise@1.5", 1.14, "cruise@1"),
    ("cruise@1.5", 1.84, "cruise@1.5"),
    ("cruise@1.5", 1.86, "cruise@2"),
])
def test_the_neighbour_is_taken_past_the_hysteresis_point(phase, speed, expected):
    assert _pick(phase, speed) == expected
