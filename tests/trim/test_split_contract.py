"""linearization.split on a designed linear model: the model's Jacobians replaced by
matrices built here, with fast (|lambda| > 1) coupled modes and lateral inputs that move the
longitudinal states, so that the coupling and the eigenvalue shift are checked against
their definitions where the bundled vehicle's trims cannot tell a wrong formula (its
fastest modes are nearly uncoupled; its lateral inputs barely move the longitudinal
states)."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import linearization as lin
from petrel_ctrl import trim
from petrel_ctrl.errors import InputError
from petrel_ctrl.signals import CONTROL_NAMES, STATE_NAMES

LON, LAT = ("u", "w", "q", "theta"), ("v", "p", "r", "phi")


def _designed(z_feeds_back=False):
    """(A, B, Cy, Dy) in the model's state and input order: diagonal fast modes, a strong
    longitudinal <-> lateral coupling, lateral inputs on the longitudinal states."""
    rng = np.random.default_rng(5)
    n, m = len(STATE_NAMES), len(CONTROL_NAMES)
    A, B = np.zeros((n, n)), np.zeros((n, m))
    ix = {s: STATE_NAMES.index(s) for s in STATE_NAMES}
    for k, s in enumerate(LON + LAT):
        A[ix[s], ix[s]] = -(1.5 + 2.0 * k)  # every mode faster than 1 rad/s
    for a in LON:
        for b in LAT:
            A[ix[a], ix[b]] = rng.uniform(-2, 2)
            A[ix[b], ix[a]] = rng.uniform(-2, 2)
    B[[ix[s] for s in LON + LAT]] = rng.uniform(-1, 1, (8, m))
    A[ix["z"], ix["w"]] = 1.0  # z integrates the heave velocity (no feedback)
    A[ix["psi"], ix["r"]] = 1.0
    if z_feeds_back:
        A[ix["q"], ix["z"]] = 0.3
    return A, B, rng.uniform(-1, 1, (len(lin.EXTRA_OUTPUTS), n)), np.zeros((len(lin.EXTRA_OUTPUTS), m))


@pytest.fixture
def designed(monkeypatch, r1):
    A, B, Cy, Dy = _designed()
    monkeypatch.setattr(lin, "jacobians", lambda tp, actuators=False: (A, B, Cy, Dy))
    return trim.trim_cruise(r1, n=13.3), A, B


def test_coupling_and_shift_against_their_definitions(designed):
    tp, A, B = designed
    s = lin.split(tp)
    il = [STATE_NAMES.index(n) for n in LON]
    ia = [STATE_NAMES.index(n) for n in LAT]
    ul = [CONTROL_NAMES.index(n) for n in lin.LONGITUDINAL_INPUTS]
    ua = [CONTROL_NAMES.index(n) for n in lin.LATERAL_INPUTS]
    fro2 = lambda M: float(np.sum(M ** 2))  # noqa: E731
    diag = fro2(A[np.ix_(il, il)]) + fro2(B[np.ix_(il, ul)]) + fro2(A[np.ix_(ia, ia)]) + fro2(B[np.ix_(ia, ua)])
    off = fro2(A[np.ix_(il, ia)]) + fro2(B[np.ix_(il, ua)]) + fro2(A[np.ix_(ia, il)]) + fro2(B[np.ix_(ia, ul)])
    assert s.coupling == pytest.approx(np.sqrt(off / diag), rel=1e-12)
    ev = np.linalg.eigvals(A[np.ix_(il + ia, il + ia)])
    parts = np.r_[np.linalg.eigvals(A[np.ix_(il, il)]), np.linalg.eigvals(A[np.ix_(ia, ia)])]
    # relative to |lambda| for the fast modes (all of them here)
    expected = max(min(abs(p - lam) for p in parts) / max(1.0, abs(lam)) for lam in ev)
    assert min(abs(lam) for lam in ev) > 1.0 and expected > 0.01
    assert s.eigenvalue_shift == pytest.approx(expected, rel=1e-9)


def test_the_sub_models_are_named_and_have_only_their_states_as_outputs(designed):
    tp, A, B = designed
    s = lin.split(tp)
    assert s.longitudinal.state_labels == list(LON) and s.longitudinal.output_labels == list(LON)
    assert s.lateral.state_labels == list(LAT) and s.lateral.output_labels == list(LAT)
    assert s.longitudinal.input_labels == list(lin.LONGITUDINAL_INPUTS)
    assert s.lateral.input_labels == list(lin.LATERAL_INPUTS)
    assert s.longitudinal.name == f"petrel_{tp.kind}_lon" and s.lateral.name == f"petrel_{tp.kind}_lat"
    np.testing.assert_array_equal(s.longitudinal.C, np.eye(4))
    il = [STATE_NAMES.index(n) for n in LON]
    ua = [CONTROL_NAMES.index(n) for n in lin.LATERAL_INPUTS]
    assert np.abs(B[np.ix_(il, ua)]).max() > 0.1  # what the coupling above counted


def test_split_refuses_a_depth_that_feeds_back(monkeypatch, r1):
    """Dropping z and psi is only right when they do not feed back; a model whose z does
    is refused by name, not split as if it did not."""
    A, B, Cy, Dy = _designed(z_feeds_back=True)
    monkeypatch.setattr(lin, "jacobians", lambda tp, actuators=False: (A, B, Cy, Dy))
    with pytest.raises(InputError, match="drop: state 'z' feeds back"):
        lin.split(trim.trim_cruise(r1, n=13.3))
    k = lin.split(trim.trim_cruise(r1, n=13.3), drop_heading=False)  # kept, it is fine
    assert "z" in k.longitudinal.state_labels
