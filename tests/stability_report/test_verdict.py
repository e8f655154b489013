"""The stability verdict is computed from what was analysed (issue 10).

An unstable analysed point makes it UNSTABLE, a family of the envelope that could not be
trimmed or analysed makes it INCOMPLETE (never green), and the families that did trim are
still reported.
"""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np
import pytest

from petrel_ctrl import analysis, envelope, stability_report, trim
from petrel_ctrl.linearization import linearize

_DROP = ("x", "y", "z", "psi")


@pytest.fixture(scope="module")
def cruise_family(r1):
    return trim.family(r1, "cruise", "speed", np.linspace(1.0, 2.0, 3))


def _modes(fam):
    return [analysis.modes(linearize(p, drop=_DROP)) for p in fam.points]


def _with_pole(mm, lam):
    """The modes of a point plus one extra real mode at lam [1/s]."""
    sys = control.ss([[lam]], [[1.0]], [[1.0]], [[0.0]], states=["u"])
    return list(mm) + analysis.modes(sys)


def test_a_complete_stable_envelope_is_stable(cruise_family):
    v = stability_report.verdict({"cruise": cruise_family}, {"cruise": _modes(cruise_family)})
    assert v["status"] == "stable" and v["stable_everywhere"] is True
    assert v["points"] == 3 and not v["unstable"] and not v["not_analysed"]


@pytest.mark.parametrize("lam", [1e-4, 0.05])
@pytest.mark.parametrize("where", [0, 2])
def test_one_unstable_point_makes_it_unstable(cruise_family, lam, where):
    mm = _modes(cruise_family)
    mm[where] = _with_pole(mm[where], lam)
    v = stability_report.verdict({"cruise": cruise_family}, {"cruise": mm})
    assert v["status"] == "unstable" and v["stable_everywhere"] is False
    assert v["unstable_points"] == 1 and v["text"].startswith("UNSTABLE")
    assert v["unstable"][0]["re"] == pytest.approx(lam)


def test_a_failed_family_makes_it_incomplete_not_stable(cruise_family):
    v = stability_report.verdict({"cruise": cruise_family}, {"cruise": _modes(cruise_family)},
                                 {"spiral": "no trim point: no equilibrium"})
    assert v["status"] == "incomplete" and v["stable_everywhere"] is False
    assert v["points"] == 3 and "spiral" in v["text"] and v["text"].startswith("INCOMPLETE")


def test_unstable_wins_over_incomplete(cruise_family):
    mm = _modes(cruise_family)
    mm[1] = _with_pole(mm[1], 0.07)
    v = stability_report.verdict({"cruise": cruise_family}, {"cruise": mm}, {"spiral": "no trim point"})
    assert v["status"] == "unstable" and "spiral" in v["text"]


def test_nothing_analysed_is_incomplete(cruise_family):
    assert stability_report.verdict({}, {})["status"] == "incomplete"
    # a family whose modes are missing (its analysis failed) is not counted as stable
    v = stability_report.verdict({"cruise": cruise_family}, {})
    assert v["status"] == "incomplete" and v["points"] == 0


def test_ballast_above_the_cb_is_unstable_and_the_other_families_are_kept(r1):
    """z_w = -0.02 m (bottom-heavy mass above the CB): the cruise pitch diverges.

    The spiral family cannot be trimmed at all; before, that one failure discarded every
    family and the report said 'stable at every one of the 0 trim points' in green.
    """
    v = dataclasses.replace(r1, mass=dataclasses.replace(r1.mass, z_w=-0.02))
    env = envelope.trim_envelope(v, quick=True)
    assert "spiral" in env.failed and not env.complete
    assert {"cruise", "glide down", "turn"} <= set(env.families)
    modes = {n: _modes(f) for n, f in env.families.items()}
    cruise_real = [m.eigenvalue.real for mm in modes["cruise"] for m in mm]
    assert max(cruise_real) > 0.01  # the right-half-plane pitch mode itself
    verdict = stability_report.verdict(env.families, modes,
                                       {n: f"no trim point: {f.reason}" for n, f in env.failed.items()})
    assert verdict["status"] == "unstable"
    assert verdict["points"] == env.n_points > 0
    assert [f["family"] for f in verdict["not_analysed"]] == ["spiral"]


def test_the_envelope_definition_is_the_report_families():
    names = [s.name for s in envelope.ENVELOPE]
    assert names == ["cruise", "cruise heavy", "glide down", "glide up", "turn", "spiral"]
    for s in envelope.ENVELOPE:
        full, quick = s.values(False), s.values(True)
        assert len(quick) < len(full) and np.all(np.isfinite(full))
    glide = next(s for s in envelope.ENVELOPE if s.name == "glide down")
    assert math.degrees(glide.values(False)[0]) == pytest.approx(-10.0)


def _system(eigs):
    """A diagonal (real) or 2x2-block (complex) system with exactly these eigenvalues [1/s]."""
    blocks = []
    for lam in eigs:
        lam = complex(lam)
        if lam.imag == 0:
            blocks.append(np.array([[lam.real]]))
        else:
            blocks.append(np.array([[lam.real, lam.imag], [-lam.imag, lam.real]]))
    n = sum(len(b) for b in blocks)
    A = np.zeros((n, n))
    i = 0
    for b in blocks:
        A[i:i + len(b), i:i + len(b)] = b
        i += len(b)
    return control.ss(A, np.ones((n, 1)), np.eye(n), np.zeros((n, 1)), states=[f"s{k}" for k in range(n)])


def _known(eigs_per_point):
    return [analysis.modes(_system(e)) for e in eigs_per_point]


def test_verdict_known_answers_on_synthetic_modes(cruise_family):
    """Least damped mode, its point and period, per-family stability, computed by hand."""
    mm = _known([[-0.1 + 0.5j, -1.0], [-0.05 + 0.5j, -2.0], [-0.3 + 2.0j, -0.5]])
    v = stability_report.verdict({"cruise": cruise_family}, {"cruise": mm})
    zeta = 0.05 / abs(-0.05 + 0.5j)
    assert v["status"] == "stable" and v["least_damped_zeta"] == pytest.approx(zeta)
    assert v["least_damped_label"] == mm[1][0].label
    assert v["least_damped_at"] == f"cruise, V = {cruise_family.points[1].outputs['speed']:.4g} m/s"
    fam = v["per_family"]["cruise"]
    assert fam == {"stable": True, "unstable_modes": 0, "points": 3, "least_damped_zeta": pytest.approx(zeta),
                   "least_damped_label": mm[1][0].label, "least_damped_at": v["least_damped_at"],
                   "least_damped_period_s": pytest.approx(2 * math.pi / 0.5)}
    assert v["text"] == (f"Open-loop stable at every one of the 3 trim points of the envelope. Least damped: the "
                         f"{mm[1][0].label} mode, zeta = {zeta:.3g} (period {2 * math.pi / 0.5:.3g} s) at "
                         f"{v['least_damped_at']}.")
    # a tie goes to the first point of the family
    tie = _known([[-0.1 + 0.5j], [-0.1 + 0.5j], [-1.0]])
    v = stability_report.verdict({"cruise": cruise_family}, {"cruise": tie})
    assert v["least_damped_at"].endswith(f"{cruise_family.points[0].outputs['speed']:.4g} m/s")


def test_an_integrator_listed_first_does_not_hide_an_unstable_mode(cruise_family):
    mm = _known([[0.0, 0.02, -1.0], [-1.0], [-1.0]])
    v = stability_report.verdict({"cruise": cruise_family}, {"cruise": mm})
    assert v["status"] == "unstable" and v["per_family"]["cruise"]["stable"] is False
    assert v["per_family"]["cruise"]["unstable_modes"] == 1
    (u,) = v["unstable"]
    assert u["re"] == pytest.approx(0.02) and u["im"] == 0.0 and u["label"].startswith("UNSTABLE")
    assert u["point"].startswith("cruise, V = ")


def test_a_family_without_modes_is_not_analysed_and_the_rest_still_count(cruise_family):
    """Two families, the first with no modes: the verdict is incomplete (never stable), says
    which, and still finds the instability of the second."""
    fams = {"turn": cruise_family, "cruise": cruise_family}
    ok = _known([[-1.0]] * 3)
    v = stability_report.verdict(fams, {"cruise": ok})
    assert v["status"] == "incomplete" and v["not_analysed"] == [{"family": "turn", "reason": "not analysed"}]
    assert v["points"] == 3 and "Not analysed: turn (not analysed)." in v["text"]
    bad = _known([[-1.0], [0.3], [-1.0]])
    v = stability_report.verdict(fams, {"cruise": bad})
    assert v["status"] == "unstable" and v["unstable_points"] == 1
    assert v["per_family"]["cruise"]["stable"] is False and "turn" not in v["per_family"]


def test_verdict_texts_of_each_status(cruise_family):
    """The sentence the report prints, written out for each branch."""
    fams = {"cruise": cruise_family}
    v = stability_report.verdict(fams, {"cruise": _known([[-1.0], [0.3], [-1.0]])})
    assert v["text"] == "UNSTABLE: open-loop unstable at 1 of the 3 analysed trim points (listed below)."
    assert v["stable_everywhere"] is False and v["least_damped_zeta"] is None
    v = stability_report.verdict(fams, {"cruise": _known([[-1.0]] * 3)}, {"spiral": "no trim point: singular"})
    assert v["text"] == ("INCOMPLETE: open-loop stable at the 3 trim points analysed, but part of the envelope "
                         "was not analysed, so there is no verdict for the envelope. Not analysed: spiral "
                         "(no trim point).")
    v = stability_report.verdict(fams, {"cruise": _known([[-1.0]] * 3)},
                                 {"spiral": "no trim point", "turn": "trim failed: singular"})
    assert v["text"].endswith("Not analysed: spiral (no trim point), turn (trim failed).")
    v = stability_report.verdict(fams, {}, {"cruise": "linearisation failed (singular)"})
    assert v["text"] == ("INCOMPLETE: no trim point could be analysed, so there is no stability verdict. "
                         "Not analysed: cruise (linearisation failed).")
    assert v["not_analysed"] == [{"family": "cruise", "reason": "linearisation failed (singular)"}]
    assert v["least_damped_label"] is None and v["least_damped_at"] is None and v["per_family"] == {}


def test_least_damped_across_families(cruise_family):
    """The least damped mode over families: a family with no oscillatory mode after one that
    has, and a tie between families going to the first."""
    osc = _known([[-0.1 + 0.5j], [-1.0], [-1.0]])
    real = _known([[-1.0], [-2.0, -3.0], [-1.0]])
    v = stability_report.verdict({"cruise": cruise_family, "cruise heavy": cruise_family},
                                 {"cruise": osc, "cruise heavy": real})
    assert v["least_damped_at"].startswith("cruise, V = ") and v["per_family"]["cruise heavy"]["least_damped_zeta"] is None
    assert v["per_family"]["cruise heavy"]["unstable_modes"] == 0
    v = stability_report.verdict({"cruise": cruise_family, "cruise heavy": cruise_family},
                                 {"cruise": osc, "cruise heavy": osc})
    assert v["least_damped_at"].startswith("cruise, V = ")
    two = _known([[0.1, 0.2], [-1.0], [0.3]])
    v = stability_report.verdict({"cruise": cruise_family}, {"cruise": two})
    assert v["per_family"]["cruise"]["unstable_modes"] == 3 and v["unstable_points"] == 2


# --- the headline: the open-loop verdict and every controller's design review -------------------


def _review(ctrl, mode, status, fails=()):
    issues = [{"name": n, "phase": "dive", "status": "fail", "value": 1.96, "limit": "<= 1"} for n in fails]
    issues.append({"name": "a warning", "phase": "dive", "status": "warn", "value": 0.29, "limit": ">= 0.3"})
    return {"mode": mode, "controller": ctrl, "status": status, "issues": issues}


_OPEN = {"stable": {"status": "stable", "text": "Open-loop stable."},
         "unstable": {"status": "unstable", "text": "UNSTABLE."},
         "incomplete": {"status": "incomplete", "text": "INCOMPLETE."}}


@pytest.mark.parametrize("open_loop, statuses, want", [
    ("stable", ("pass", "pass"), "pass"),
    ("stable", ("pass", "warn"), "warn"),
    ("stable", ("warn", "fail"), "fail"),
    ("unstable", ("pass", "pass"), "fail"),
    ("incomplete", ("pass", "warn"), "incomplete"),
    ("incomplete", ("fail", "pass"), "fail"),
])
def test_the_headline_is_the_worst_of_the_open_loop_verdict_and_the_reviews(open_loop, statuses, want):
    from petrel_ctrl.stability_report.verdict import headline
    reviews = [_review("pid", "cruise", statuses[0], ["noise to m0"] if statuses[0] == "fail" else ()),
               _review("mpc", "glide", statuses[1], ["noise to m0", "target"] if statuses[1] == "fail" else ())]
    h = headline(_OPEN[open_loop], reviews)
    assert h["status"] == want and h["open_loop"] == open_loop
    n_failed = sum(2 if st == "fail" and i else 1 if st == "fail" else 0 for i, st in enumerate(statuses))
    assert len(h["failed"]) == n_failed  # every failed check, none of the warnings
    assert h["text"].startswith(_OPEN[open_loop]["text"])
    for st, ctrl in zip(statuses, ("pid cruise", "mpc glide")):
        assert ctrl in h["reviews"][st] and f"{st.upper()} " in h["text"]


def test_a_headline_without_reviews_is_incomplete_never_pass():
    from petrel_ctrl.stability_report.verdict import headline
    for reviews in (None, []):
        h = headline(_OPEN["stable"], reviews)
        assert h["status"] == "incomplete" and "not run" in h["text"] and h["failed"] == []
