"""close_loop_on refuses, by name, an input or measurement the model does not have and a
measurement with direct feedthrough, listing what the model offers."""

from __future__ import annotations

import control
import pytest

from petrel_ctrl.control.tuning import close_loop_on
from petrel_ctrl.errors import InputError


def _plant(D: float = 0.0) -> control.StateSpace:
    # two states, inputs a and b, outputs y and v (1 / (s + 1) from a to y, feedthrough D on v)
    return control.ss([[-1.0, 0.0], [0.0, -2.0]], [[1.0, 0.0], [0.0, 1.0]], [[1.0, 0.0], [0.0, 1.0]],
                      [[0.0, 0.0], [D, 0.0]], inputs=["a", "b"], outputs=["y", "v"], states=["x1", "x2"])


@pytest.mark.parametrize("inp, meas", [("c", "y"), ("a", "w"), ("y", "a")])
def test_an_unknown_input_or_measurement_lists_the_models(inp, meas):
    with pytest.raises(InputError) as err:
        close_loop_on(_plant(), inp, meas, control.tf([1.0], [1.0]), "r")
    assert str(err.value) == (f"close_loop_on: {inp!r} must be an input and {meas!r} an output of the model "
                              "(inputs ['a', 'b'], outputs ['y', 'v'])")


def test_a_measurement_with_feedthrough_is_refused():
    with pytest.raises(InputError, match=r"^close_loop_on: output 'v' has direct feedthrough; not supported$"):
        close_loop_on(_plant(D=0.5), "a", "v", control.tf([1.0], [1.0]), "r")


def test_the_closed_loop_keeps_the_other_input_and_every_output():
    # 1 / (s + 1) under unit feedback with C = 3: y / r = 3 / (s + 4), DC 0.75 (a closed form)
    T = close_loop_on(_plant(), "a", "y", control.tf([3.0], [1.0]), "r")
    assert list(T.input_labels) == ["r", "b"] and list(T.output_labels) == ["y", "v"]
    assert control.dcgain(T[0, 0]) == pytest.approx(0.75, rel=1e-12)
    # the loop moves a's pole from -1 to -4; b's state, outside the loop, keeps its -2
    assert sorted(T.poles().real) == pytest.approx([-4.0, -2.0], rel=1e-12)
