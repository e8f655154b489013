"""The design set: what it holds, that it is reproducible and drawn apart from the
campaign's own samples, the plant at any point of the box, and bad arguments named."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import campaign as cp
from petrel_ctrl import robust
from petrel_ctrl.campaign.spec import load_vehicle, parameter_value
from petrel_ctrl.errors import InputError
from petrel_ctrl.robust.designset import box_parameters


def test_members_are_the_nominals_samples_and_corners_of_every_alternative():
    c = cp.load_campaign("robust_cruise")
    ds = robust.design_set(c, samples=3, corners=2, seed=5)
    assert len(ds.members) == len(c.alternatives) * (1 + 3 + 2)
    d = len(c.uncertain)
    for alt in c.alternatives:
        mine = [m for m in ds.members if m.alternative == alt]
        nominal, samples, corners = mine[0], mine[1:4], mine[4:]
        assert nominal.label == alt and nominal.q == (0.5,) * d
        v = load_vehicle(alt)
        for (key, value), u in zip(nominal.parameters, c.uncertain):
            # the box's centre: a factor 1, an offset 0 (robust_cruise's boxes are symmetric)
            assert value == pytest.approx(parameter_value(v, key), rel=1e-12, abs=1e-12)
        for m in samples:
            assert all(0.0 <= q < 1.0 for q in m.q)
            for (key, value), u in zip(m.parameters, c.uncertain):
                assert parameter_value(m.vehicle, key) == value
        for m in corners:
            assert set(m.q) <= {0.0, 1.0}
    # reproducible from the seed; another seed, other samples
    again = robust.design_set(c, samples=3, corners=2, seed=5)
    assert [m.q for m in again.members] == [m.q for m in ds.members]
    other = robust.design_set(c, samples=3, corners=2, seed=6)
    assert [m.q for m in other.members][1] != [m.q for m in ds.members][1]


def test_the_samples_are_not_the_campaigns():
    """Tuned on the design set, flown on the campaign: no sample of the one is a case of the other."""
    c = cp.load_campaign("robust_cruise")
    ds = robust.design_set(c, samples=20, seed=c.seed)  # even with the campaign's own seed
    nominal = {a: load_vehicle(a) for a in c.alternatives}
    cases = cp.sample_cases(c, nominal)
    case_values = {tuple(round(v, 12) for _, v in case.parameters) for case in cases}
    for m in ds.members[1:21]:
        assert tuple(round(v, 12) for _, v in m.parameters) not in case_values


def test_the_box_extends_linearly_and_its_plant_is_a_vehicle():
    c = cp.load_campaign("robust_cruise")
    ds = robust.design_set(c, samples=0)
    d = len(c.uncertain)
    v = load_vehicle("petrel")
    p = box_parameters(ds.uncertain, v, np.full(d, 1.5))  # the box scaled 2x about its centre
    for (key, value), u in zip(p, c.uncertain):
        nominal = parameter_value(v, key)
        expected = nominal * (u.lo + 1.5 * (u.hi - u.lo)) if u.dist == "uniform_factor" else \
            nominal + u.lo + 1.5 * (u.hi - u.lo)
        assert value == pytest.approx(expected, rel=1e-12, abs=1e-15)
    plant = robust.box_plant(ds, "petrel", np.full(d, 0.25))
    assert parameter_value(plant, "viscous.Z_alpha") == pytest.approx(0.85 * parameter_value(v, "viscous.Z_alpha"))


@pytest.mark.parametrize(("call", "match"), [
    (lambda: robust.design_set("robust_cruise", samples=-1), r"samples = -1"),
    (lambda: robust.design_set("robust_cruise", corners=1.5), r"corners = 1\.5"),
    (lambda: robust.box_plant(robust.design_set("robust_cruise", samples=0), "nope", np.zeros(20)),
     r"alternative = 'nope': the design set's are \['petrel', 'petrel_turn_calibrated'\]"),
    (lambda: robust.box_plant(robust.design_set("robust_cruise", samples=0), "petrel", np.zeros(3)),
     r"expected 20 finite unit coordinates"),
])
def test_bad_arguments_are_named(call, match):
    with pytest.raises(InputError, match=match):
        call()


def test_a_normal_distribution_has_no_point_outside_the_unit_interval():
    u = (cp.Uncertain(key="mass.z_w", dist="normal_factor", sigma=0.1),)
    with pytest.raises(InputError, match=r"q\[mass.z_w\] = 1: a normal_factor has no point outside \[0, 1\)"):
        box_parameters(u, load_vehicle("petrel"), np.array([1.0]))
