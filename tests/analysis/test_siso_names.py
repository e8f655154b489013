"""A design channel's transfer function is named after its input and output, and carries
them as its signal names, so that an interconnection of channels connects by name."""

from __future__ import annotations

import pytest

from petrel_ctrl import trim
from petrel_ctrl.analysis.channels import siso
from petrel_ctrl.linearization import linearize


@pytest.mark.parametrize("inp, out", [("delta_h", "theta"), ("n", "u"), ("delta_v", "psi")])
def test_the_channel_is_named_input_to_output(r1, inp, out):
    sys = linearize(trim.trim_cruise(r1, speed=1.5), drop=("x", "y"))
    tf = siso(sys, inp, out)
    assert tf.name == f"{inp}_to_{out}"
    assert list(tf.input_labels) == [inp] and list(tf.output_labels) == [out]
