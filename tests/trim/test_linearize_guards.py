"""linearize's guards and names: a non-finite Jacobian is refused with the matrices named
(the bundled vehicles' ranges cannot produce one, so the Jacobians are replaced here), and
the discrete model's name carries its sample time in milliseconds."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import linearization as lin
from petrel_ctrl import trim
from petrel_ctrl.errors import InputError


@pytest.fixture(scope="module")
def cruise(r1):
    return trim.trim_cruise(r1, n=13.3)


@pytest.mark.parametrize("which", ["A", "B"])
def test_a_non_finite_jacobian_is_refused_by_name(monkeypatch, cruise, which):
    A, B, Cy, Dy = lin.jacobians(cruise)
    A, B = A.copy(), B.copy()
    (A if which == "A" else B)[0, 0] = np.inf
    monkeypatch.setattr(lin, "jacobians", lambda tp, actuators=False: (A, B, Cy, Dy))
    with pytest.raises(InputError, match=rf"non-finite entries in \['{which}'\].*actuators=False, dt=None"):
        lin.linearize(cruise)


@pytest.mark.parametrize("dt, tag", [(0.1, "_zoh100ms"), (1.0, "_zoh1000ms"), (2.0, "_zoh2000ms"), (0.001, "_zoh1ms")])
def test_the_discrete_model_is_named_by_its_sample_time(cruise, dt, tag):
    sysd = lin.linearize(cruise, dt=dt)
    assert sysd.name == "petrel_cruise" + tag and sysd.dt == dt
    assert lin.linearize(cruise, dt=dt, name="mine").name == "mine" + tag
