"""The MPC design cache of loops.design_loops is keyed on what the design reads: a case
that varies only the references reuses the design, one that changes what the design reads
(noise, trim depth, options) gets its own."""

from __future__ import annotations

import dataclasses

import numpy as np

from petrel_ctrl.loops import design_loops
from petrel_ctrl.scenario import load_scenario


def _K(v, sc):
    ((loop,),) = [design_loops(v, sc, "mpc")]
    return loop.controller


def test_the_mpc_design_is_shared_only_by_scenarios_it_cannot_tell_apart(r1):
    sc = load_scenario("cruise_depth_step")
    K = _K(r1, sc)
    varied = dataclasses.replace(sc, depth_ref=((0.0, 10.0), (5.0, 60.0)), heading_ref_deg=((0.0, 40.0),), seed=9,
                                 name="another")
    assert _K(r1, varied) is K
    noisier = dataclasses.replace(sc, noise=dataclasses.replace(sc.noise, depth=0.5))
    deeper = dataclasses.replace(sc, initial_depth=40.0)
    bounded = dataclasses.replace(sc, limits=dataclasses.replace(sc.limits, pitch_max_deg=30.0))
    for other in (noisier, deeper, bounded):
        K2 = _K(r1, other)
        assert K2 is not K
    # the Kalman gain follows the depth noise; the trim follows the initial depth
    assert not np.allclose(np.asarray(_K(r1, noisier).sys.B), np.asarray(K.sys.B))
    assert _K(r1, deeper).trim.x[11] == 40.0 and K.trim.x[11] == sc.initial_depth
