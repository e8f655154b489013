"""A glide MPC's depth deviations are taken from a reference that moves with the dive (it
starts where the glide engages), so the QP's depth bounds, fixed in the model's trim depth,
must be moved by how far that reference is from the trim depth: the supervisor hands the
QP exactly that shift at every step (a cruise, whose reference is its trim depth, none)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from petrel_ctrl import autopilots


def _recording(mpc, calls):
    solve = mpc.solve

    def recorded(*args):
        calls.append(None if len(args) < 5 or args[4] is None else np.array(args[4]))
        return solve(*args)

    return recorded


def test_the_glide_qp_gets_the_depth_references_distance_from_the_trim(r1, at_trim, monkeypatch):
    sc, tp, refs, meas = at_trim("glide_sawtooth", 1)
    a = autopilots.mpc_autopilot(r1, sc)
    meas = dataclasses.replace(meas, z=60.0)  # engaged 50 m below the trim's depth
    a.start(meas, refs, tp.u)
    dive = a.mpcs["dive"]
    model = dive.model
    calls: list = []
    monkeypatch.setattr(dive, "solve", _recording(dive, calls))
    for k in range(1, 4):
        a.step(k * sc.dt, meas, refs)
    j = model.constrained.index("z")
    z_trim = model.trim.x_named["z"]
    assert z_trim == pytest.approx(sc.initial_depth)
    for k, shift in enumerate(calls):  # the reference moves z_rate h [m] a step
        expected = np.zeros(len(model.constrained))
        expected[j] = 60.0 - z_trim + k * model.z_rate * model.h
        assert shift == pytest.approx(expected, abs=1e-9)
    assert len(calls) == 3


def test_a_cruise_qp_gets_no_shift(r1, at_trim, monkeypatch):
    sc, tp, refs, meas = at_trim("cruise_depth_step", 1)
    a = autopilots.mpc_autopilot(r1, sc)
    a.start(meas, refs, tp.u)
    mpc = a.mpcs[a.phase]
    calls: list = []
    monkeypatch.setattr(mpc, "solve", _recording(mpc, calls))
    a.step(sc.dt, meas, refs)
    assert calls == [None]
