"""Gains files: written, read back exactly, and every mistake named (issue 10)."""

from __future__ import annotations

import copy
import dataclasses
import json

import pytest

from petrel_ctrl.control import autopilot as ap
from petrel_ctrl.errors import GainsError


@pytest.fixture(scope="module")
def glide_file(tmp_path_factory, glide_design_r1):
    path = tmp_path_factory.mktemp("gains") / "glide.json"
    ap.save_gains(glide_design_r1.autopilot_gains(), str(path))
    return path


def _paths(d, prefix=()):
    for k, v in d.items():
        yield prefix + (k,)
        if isinstance(v, dict) and k != "settings":
            yield from _paths(v, prefix + (k,))


def test_round_trip_is_exact(glide_file, glide_design_r1):
    g = ap.load_gains(str(glide_file))
    again = glide_design_r1.autopilot_gains()
    assert g.gains == again.gains and g.trims == again.trims and g.h == again.h
    assert any(x.t_y > 0 for x in g.gains.values())  # the heading low-pass survives the file


def test_settings_off_their_defaults_survive_the_file(glide_design_r1, tmp_path):
    """Every setting moved off its default (the bundled designs use the defaults, so a
    loader that dropped the settings would still read them back 'right')."""
    base = glide_design_r1.autopilot_gains()
    settings = ap.AutopilotSettings(theta_max_deg=12.5, gamma_r_max_deg=35.0, anti_windup="conditional")
    assert all(getattr(settings, f.name) != getattr(ap.AutopilotSettings(), f.name)
               for f in dataclasses.fields(settings))
    g = dataclasses.replace(base, settings=settings)
    path = tmp_path / "g.json"
    ap.save_gains(g, str(path))
    assert ap.load_gains(str(path)) == g


def test_every_missing_key_is_named(glide_file, tmp_path):
    data = json.loads(glide_file.read_text())
    paths = [p for p in _paths(data) if p[-1] != "t_y"]  # t_y may be left out (older files)
    assert len(paths) > 25
    for p in paths:
        d = copy.deepcopy(data)
        node = d
        for k in p[:-1]:
            node = node[k]
        del node[p[-1]]
        f = tmp_path / "g.json"
        f.write_text(json.dumps(d))
        with pytest.raises(GainsError) as err:
            ap.load_gains(str(f))
        assert repr(p[-1]) in str(err.value) or p[-1] in str(err.value), (p, str(err.value))


@pytest.mark.parametrize("edit, match", [
    (lambda d: d["gains"]["pitch dive"].update(kp="fast"), r"gains\.pitch dive\.kp = 'fast': expected a number"),
    (lambda d: d["gains"]["pitch dive"].update(kp=True), r"kp = True: expected a number"),
    (lambda d: d["gains"]["pitch dive"].update(t_f=-1.0), r"t_f = -1.0 s: expected a value >= 0 s"),
    (lambda d: d["gains"].update(extra={}), r"unknown loop\(s\) \['extra'\]"),
    (lambda d: d.update(mode="hover"), r"mode = 'hover'"),
    (lambda d: d.update(h=0), r"h = 0.0: expected the sample time"),
    (lambda d: d.update(gains=[1, 2]), r"gains = \[1, 2\]: expected an object"),
    (lambda d: d["settings"].update(gamma_r_max=60), r"settings has unknown key\(s\) \['gamma_r_max'\]"),
    (lambda d: d["settings"].update(gamma_r_max_deg=400.0), r"gamma_r_max_deg = 400.0 deg: expected a value in \[1, 90\] deg"),
    (lambda d: d["settings"].update(anti_windup="clamp"), r"anti_windup = 'clamp'"),
])
def test_bad_values_are_named(glide_file, tmp_path, edit, match):
    d = json.loads(glide_file.read_text())
    edit(d)
    f = tmp_path / "g.json"
    f.write_text(json.dumps(d))
    with pytest.raises(GainsError, match=match):
        ap.load_gains(str(f))


def test_unreadable_files(tmp_path, glide_file):
    with pytest.raises(GainsError, match="cannot be read"):
        ap.load_gains(str(tmp_path / "missing.json"))
    bad = tmp_path / "bad.json"
    bad.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(GainsError, match="not JSON"):
        ap.load_gains(str(bad))
    bom = tmp_path / "bom.json"  # as some editors save: accepted
    bom.write_bytes(b"\xef\xbb\xbf" + glide_file.read_bytes())
    assert ap.load_gains(str(bom)).mode == "glide"
