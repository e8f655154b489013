"""A gains file from numpy scalars (a trim speed taken from a float32 log, a sample time from
an array): written as plain JSON numbers and read back as the same values."""

from __future__ import annotations

import json

import numpy as np

from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.control.pid import PIDGains


def test_numpy_scalars_are_written_as_numbers(tmp_path):
    gains = {k: PIDGains(kp=0.5 + i, ki=0.01 * i) for i, k in enumerate(("pitch", "depth", "heading", "speed"))}
    g = ap.AutopilotGains("cruise", np.float32(0.25), {"cruise": {"speed": np.float32(1.5)}}, gains)
    path = tmp_path / "cruise.json"
    ap.save_gains(g, str(path))
    data = json.loads(path.read_text())
    assert data["trims"]["cruise"]["speed"] == 1.5 and data["h"] == 0.25
    back = ap.load_gains(str(path))
    assert back.trims == {"cruise": {"speed": 1.5}} and back.h == 0.25
    assert back.gains == gains
