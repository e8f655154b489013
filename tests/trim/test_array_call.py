"""simulate.array_call: CasADi's function buffer gives F's own numbers, bit for bit, in
new arrays; a wrong call is refused by name."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from petrel_ctrl.errors import InputError
from petrel_ctrl.simulate import array_call, zoh_step


def test_the_closed_loop_step_is_f_itself_bit_for_bit(r1):
    F = zoh_step(r1, 0.1, actuators=True, substeps=4, current=True)
    f = array_call(F)
    rng = np.random.default_rng(4)
    outs = []
    for _ in range(20):
        x = np.r_[rng.uniform(0.5, 2.0), rng.normal(0, 0.1, 17)]
        u = rng.normal(0, 0.2, 6)
        c = rng.uniform(0, 0.3, F.size1_in(2))
        got = f(x, u, c)
        assert np.array_equal(got, np.array(F(x, u, c)).ravel())
        outs.append(got)
    # each call's result is its own array (the buffer is not handed out)
    assert not any(np.shares_memory(outs[0], o) for o in outs[1:])
    assert not np.array_equal(outs[0], outs[1])


def test_a_wrong_call_is_refused_by_name():
    x = ca.SX.sym("x", 3)
    f = array_call(ca.Function("G", [x, ca.SX.sym("p")], [2 * x]))
    np.testing.assert_array_equal(f([1.0, 2.0, 3.0], 0.0), [2.0, 4.0, 6.0])
    with pytest.raises(InputError, match=r"G: 1 argument\(s\) given, expected 2"):
        f([1.0, 2.0, 3.0])
    with pytest.raises(InputError, match=r"G: argument 0 \(i0\) has 2 values, expected 3"):
        f([1.0, 2.0], 0.0)
    s = ca.SX.sym("s", ca.Sparsity.diag(3))
    with pytest.raises(InputError, match="H has a sparse input or output"):
        array_call(ca.Function("H", [s], [s]))
