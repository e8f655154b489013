"""A gains file whose settings are not an object is refused with the key and what it needs."""

from __future__ import annotations

import json
import re

import pytest

from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.errors import GainsError


@pytest.fixture(scope="module")
def glide_gains(glide_design_r1, tmp_path_factory):
    path = tmp_path_factory.mktemp("gains") / "glide.json"
    ap.save_gains(glide_design_r1.autopilot_gains(), str(path))
    return json.loads(path.read_text())


@pytest.mark.parametrize("settings", [[1, 2], "pid", 3])
def test_settings_must_be_an_object(glide_gains, tmp_path, settings):
    d = dict(glide_gains, settings=settings)
    path = tmp_path / "g.json"
    path.write_text(json.dumps(d))
    with pytest.raises(GainsError, match=re.escape(f"settings = {settings!r}: expected an object") + "$"):
        ap.load_gains(str(path))
