"""Designs on disk (petrel_ctrl.diskcache): a second process reuses a design only when
nothing it reads has changed, a lost or corrupt entry is designed again, and "off" stores
nothing."""

from __future__ import annotations

import pytest

from petrel_ctrl import autopilots, diskcache
from petrel_ctrl.control import autopilot
from petrel_ctrl.scenario import load_scenario

CALLS: list[tuple] = []


@diskcache.persistent
def _square(x):
    CALLS.append((x,))
    return x * x


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv(diskcache.ENV, str(tmp_path / "cache"))
    CALLS.clear()
    return tmp_path / "cache"


def _entries(folder):
    return sorted(folder.rglob("output.pkl"))


def test_a_result_is_computed_once_per_argument(cache):
    assert [_square(3), _square(3), _square(4)] == [9, 9, 16]
    assert CALLS == [(3,), (4,)]
    assert len(_entries(cache)) == 2


def test_a_new_code_version_is_a_new_entry(cache, monkeypatch):
    _square(5)
    monkeypatch.setattr(diskcache, "code_version", lambda: "another build")
    _square(5)
    assert CALLS == [(5,), (5,)]


def test_a_deleted_or_corrupt_entry_is_computed_again(cache):
    _square(6)
    (entry,) = _entries(cache)
    entry.write_bytes(b"not a pickle")
    assert _square(6) == 36  # joblib logs the unreadable entry and computes it again
    import shutil

    shutil.rmtree(cache)
    assert _square(6) == 36
    assert CALLS == [(6,)] * 3


@pytest.mark.parametrize("off", ["off", "0", ""])
def test_off_stores_nothing(tmp_path, monkeypatch, off):
    monkeypatch.setenv(diskcache.ENV, off)
    monkeypatch.chdir(tmp_path)
    CALLS.clear()
    _square(2), _square(2)
    assert CALLS == [(2,), (2,)] and diskcache.cache_dir() is None
    assert not list(tmp_path.iterdir())


def test_a_folder_that_cannot_be_made_is_a_warning_and_no_cache(tmp_path, monkeypatch):
    blocker = tmp_path / "a file"
    blocker.write_text("")
    monkeypatch.setenv(diskcache.ENV, str(blocker / "cache"))
    CALLS.clear()
    with pytest.warns(UserWarning, match="a file/cache.*designing without it"):
        assert _square(7) == 49
    assert _square(7) == 49 and CALLS == [(7,), (7,)]


def test_the_code_version_is_a_hash_of_the_sources_and_libraries():
    v = diskcache.code_version()
    assert len(v) == 20 and int(v, 16) >= 0
    diskcache.code_version.cache_clear()
    assert diskcache.code_version() == v


def test_a_pid_design_from_disk_is_the_design(cache, monkeypatch, r1):
    sc = load_scenario("cruise_depth_step")
    autopilots._cruise_design.cache_clear()
    fresh = autopilots.pid_design(r1, sc)
    # a new process: nothing in memory, and no tuning allowed (it must come from disk)
    autopilots._cruise_design.cache_clear()
    monkeypatch.setattr(autopilot, "design_cruise", lambda *a: pytest.fail("designed again"))
    loaded = autopilots.pid_design(r1, sc)
    assert loaded is not fresh and loaded.autopilot_gains() == fresh.autopilot_gains()
    # another parameter set is another design (the set is in the key, field by field)
    import dataclasses

    other = dataclasses.replace(r1, viscous=dataclasses.replace(r1.viscous, X0=r1.viscous.X0 * 1.01))
    with pytest.raises(pytest.fail.Exception, match="designed again"):
        autopilots.pid_design(other, sc)
    autopilots._cruise_design.cache_clear()
