"""A gains file's trim spec with a key it does not have is named with the keys it expects."""

from __future__ import annotations

import json
import re

import pytest

from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.errors import GainsError


def test_an_unknown_trim_key_is_named_with_the_expected_ones(tmp_path, glide_design_r1):
    path = tmp_path / "glide.json"
    ap.save_gains(glide_design_r1.autopilot_gains(), str(path))
    d = json.loads(path.read_text())
    d["trims"]["dive"]["speed"] = 1.0
    path.write_text(json.dumps(d))
    expected = (f"gains file {str(path)!r}: trims.dive has unknown key(s) ['speed']; "
                "expected ['path_angle', 'm0']")
    with pytest.raises(GainsError, match="^" + re.escape(expected) + "$"):
        ap.load_gains(str(path))
