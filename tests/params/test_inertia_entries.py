"""A principal moment that is not a number is refused naming the parameter's value key."""

from __future__ import annotations

import pytest

from petrel_ctrl import params
from petrel_ctrl.errors import ParameterError

GOOD = "J_h = { value = [0.9782, 72.770, 72.212]"


@pytest.mark.parametrize("entry, shown", [("[0.9782, \"x\", 72.212]", "'x'"), ("[0.9782, true, 72.212]", "True"),
                                          ("[0.9782, inf, 72.212]", "inf")])
def test_a_bad_moment_names_its_key(entry, shown):
    text = params.bundled_text()
    assert GOOD in text
    bad = text.replace(GOOD, f"J_h = {{ value = {entry}")
    with pytest.raises(ParameterError, match=rf"^<string>: inertia\.J_h\.value = {shown}: expected a (finite )?number$"):
        params.loads(bad)
