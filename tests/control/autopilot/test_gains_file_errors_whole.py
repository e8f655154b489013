"""A gains file that cannot be read is refused in one plain sentence: the file and the
system's reason, not Python's exception text."""

from __future__ import annotations

import pytest

from petrel_ctrl.control.autopilot.settings import load_gains
from petrel_ctrl.errors import GainsError


def test_a_missing_gains_file_says_so_plainly(tmp_path):
    p = str(tmp_path / "nope.json")
    with pytest.raises(GainsError) as err:
        load_gains(p)
    assert str(err.value) == f"gains file {p!r} cannot be read: No such file or directory"


def test_a_folder_as_the_gains_file_says_so_plainly(tmp_path):
    with pytest.raises(GainsError) as err:
        load_gains(str(tmp_path))
    assert str(err.value) == f"gains file {str(tmp_path)!r} cannot be read: Is a directory"
