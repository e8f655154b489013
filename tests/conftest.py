"""Shared fixtures: the bundled parameter sets and figure clean-up."""

from __future__ import annotations

import os
import sys
import tomllib
from pathlib import Path

import matplotlib
import pytest

matplotlib.use("Agg")
# the tests design everything afresh and never write the user's cache folder
# (tests/closed_loop/test_diskcache.py points it at a temporary one)
os.environ["PETREL_CTRL_CACHE"] = "off"

from petrel_ctrl import params  # noqa: E402

REFERENCE = Path(__file__).parent / "reference"

if os.environ.get("MUTANT_UNDER_TEST") == "stats":
    # mutmut's stats run records which functions each test reaches; a module- or
    # session-scoped fixture is built in its first test only, so mutmut would run only that
    # test against the mutants of what the fixture builds (the MPC model's scaling test, a
    # module's second, went unrun).  There, every fixture is built per test; a no-op otherwise.
    from hypothesis import HealthCheck, settings as _hypothesis_settings

    _fixture = pytest.fixture

    def _per_test_fixture(*args, **kwargs):
        kwargs.pop("scope", None)
        return _fixture(*args, **kwargs)

    pytest.fixture = _per_test_fixture
    _hypothesis_settings.register_profile(
        "mutmut-stats", suppress_health_check=[HealthCheck.function_scoped_fixture])
    _hypothesis_settings.load_profile("mutmut-stats")


@pytest.fixture(autouse=True)
def _uncached_for_mutmut_stats():
    """In mutmut's stats run only (it records which functions each test reaches), empty
    the package's function caches before every test.  The compiled CasADi functions and
    designs are cached (functools.lru_cache): through a cache only the first test to build
    one reaches the builder, so mutmut would run only that test against the builder's
    mutants and miss every later test that would have caught them.  A no-op otherwise."""
    if os.environ.get("MUTANT_UNDER_TEST") == "stats":
        for name, mod in list(sys.modules.items()):
            if name.startswith("petrel_ctrl"):
                for obj in list(vars(mod).values()):
                    clear = getattr(obj, "cache_clear", None)
                    if callable(clear):
                        clear()
    yield


class _CountingCalls:
    """A solver wrapper that records each call as (name, CasADi's iter_count for it), and
    passes ``stats()`` through."""

    def __init__(self, f, calls, name):
        self.f, self.calls, self.name = f, calls, name

    def __call__(self, *a, **k):
        try:
            return self.f(*a, **k)
        finally:
            self.calls.append((self.name, int(self.f.stats().get("iter_count", 0))))

    def stats(self):
        return self.f.stats()


def _spy_on_trim_solvers(monkeypatch, names: tuple[str, ...]) -> list:
    """Wrap the trim solver's solvers named in ``names`` ('ipopt', 'newton'); their calls
    land in the list returned, in order."""
    from petrel_ctrl.trim import solver

    make, calls = solver._solvers, []

    def spying(*args):
        ipopt, newton, resid = make(*args)
        wrap = {n: _CountingCalls(f, calls, n) if n in names else f for n, f in (("ipopt", ipopt), ("newton", newton))}
        return wrap["ipopt"], wrap["newton"], resid

    monkeypatch.setattr(solver, "_solvers", spying)
    return calls


@pytest.fixture
def ipopt_calls(monkeypatch) -> list:
    """The trim solver's IPOPT calls during the test (one entry each): Newton alone from a
    good guess leaves it empty."""
    return _spy_on_trim_solvers(monkeypatch, ("ipopt",))


@pytest.fixture
def solver_calls(monkeypatch) -> list:
    """Every call of the trim solver's Newton and IPOPT during the test, as (name, iterations)."""
    return _spy_on_trim_solvers(monkeypatch, ("ipopt", "newton"))


@pytest.fixture(scope="session")
def r1() -> params.Vehicle:
    """Bundled reading R1 (the default set)."""
    return params.load()


@pytest.fixture(scope="session")
def reading_b() -> params.Vehicle:
    """Bundled turn-calibrated reading B."""
    return params.bundled("petrel_turn_calibrated")


@pytest.fixture(scope="session")
def with_control_range():
    """A function ``(vehicle, control name, lo, hi)`` -> the vehicle with that control's
    limits replaced by [lo, hi] (in the control's units), validated as any vehicle is."""
    import dataclasses

    from petrel_ctrl.signals import CONTROL_NAMES

    def _replace(v: params.Vehicle, name: str, lo: float, hi: float) -> params.Vehicle:
        i = CONTROL_NAMES.index(name)
        lower, upper = list(v.limits.lower), list(v.limits.upper)
        lower[i], upper[i] = lo, hi
        return dataclasses.replace(v, limits=dataclasses.replace(v.limits, lower=tuple(lower), upper=tuple(upper)))

    return _replace


@pytest.fixture(scope="session")
def at_trim(r1):
    """A function ``(scenario name, seed)`` -> (the scenario, its initial trim on R1, its
    references at t = 0, one noisy measurement of that trim): what a controller test
    starts an autopilot from."""
    import numpy as np

    from petrel_ctrl import closed_loop as cl
    from petrel_ctrl.scenario import load_scenario

    def _at(name: str, seed: int = 0):
        sc = load_scenario(name)
        tp = cl.initial_trim(r1, sc)
        meas = cl.measure(np.r_[tp.x, tp.u].astype(float), sc.noise, np.random.default_rng(seed))
        return sc, tp, cl._refs(sc, 0.0), meas

    return _at


@pytest.fixture(scope="session")
def reference():
    """Load a reference TOML from tests/reference by file name."""

    def _load(name: str) -> dict:
        return tomllib.loads((REFERENCE / name).read_text("utf-8"))

    return _load


@pytest.fixture(autouse=True)
def mplcleanup():
    """Close every figure a test leaves open and restore rcParams."""
    import matplotlib.pyplot as plt

    with matplotlib.rc_context():
        yield
    plt.close("all")


@pytest.fixture(scope="session")
def glide_design_r1(r1):
    """The bundled glide design on R1 (30 deg, m0 0.5 kg, h 0.5 s), built once: several
    gains-file and PID tests read it, and each design takes seconds."""
    from petrel_ctrl.control import autopilot as ap

    return ap.design_glide(r1, 30.0, 0.5, 0.5)
