"""The stability report (issue 4), built on the quick families into a temporary folder."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser

import pytest

from petrel_ctrl import kinds, stability_report
from petrel_ctrl.errors import InputError

SECTIONS = ("verdict", "trim", "modes", "channels", "reach", "validity", "pid", "mpc", "loops", "paper")
VOID = {"meta", "img", "br", "hr", "link", "input"}
NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e[+-]?\d+)?(?![\w.])")


class _Page(HTMLParser):
    """Collects ids, image sources and visible text, and checks that tags nest."""

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.ids: set[str] = set()
        self.images: list[str] = []
        self.text: list[str] = []
        self._skip = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "img":
            self.images.append(a["src"])
        if tag in ("style", "title"):
            self._skip += 1
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        assert self.stack and self.stack[-1] == tag, f"</{tag}> closes <{self.stack[-1:]}>"
        self.stack.pop()
        if tag in ("style", "title"):
            self._skip -= 1

    def handle_data(self, data):
        if not self._skip:
            self.text.append(data)


@pytest.fixture(scope="module")
def built(r1, tmp_path_factory):
    out = tmp_path_factory.mktemp("stability")
    return stability_report.build(r1, out, quick=True, progress=False)


def _json_numbers(obj, out: set[str]) -> set[str]:
    if isinstance(obj, dict):
        for k, v in obj.items():
            out.update(NUMBER.findall(k))  # keys are part of summary.json too
            _json_numbers(v, out)
    elif isinstance(obj, list):
        for v in obj:
            _json_numbers(v, out)
    elif isinstance(obj, str):
        out.update(NUMBER.findall(obj))
    elif isinstance(obj, (int, float)) and not isinstance(obj, bool):
        out.add(stability_report.format_number(obj))
    return out


@pytest.mark.slow
def test_report_has_every_section_and_parses(built):
    assert not built.failures
    page = _Page()
    page.feed((built.out_dir / "index.html").read_text())
    page.close()
    assert page.stack == []
    assert set(SECTIONS) <= page.ids
    assert len(page.images) >= 10
    for src in page.images:
        assert (built.out_dir / src).stat().st_size > 5_000, src


@pytest.mark.slow
def test_every_number_in_the_html_comes_from_summary_json(built):
    summary = json.loads((built.out_dir / "summary.json").read_text())
    allowed = _json_numbers(summary, set())
    page = _Page()
    page.feed((built.out_dir / "index.html").read_text())
    shown = NUMBER.findall(" ".join(page.text))
    assert len(shown) > 500
    missing = sorted({n for n in shown if n not in allowed})
    assert not missing, missing[:20]


@pytest.mark.slow
def test_summary_content(built):
    s = json.loads((built.out_dir / "summary.json").read_text())
    assert s["verdict"]["stable_everywhere"] is True  # docs/model.md sec. 13: all R1 trims stable
    assert s["verdict"]["status"] == "stable" and not s["verdict"]["not_analysed"]
    assert s["verdict"]["points"] == sum(len(f["rows"]) for f in s["families"].values())
    # the least-damped mode of the glide is the ~20 s pitch oscillation (docs/model.md sec. 13)
    g = s["verdict"]["per_family"]["glide down"]
    assert 18 < g["least_damped_period_s"] < 23 and g["least_damped_zeta"] < 0.15
    assert len(s["paper_validation"]) == 17
    assert {r["input"] for r in s["validity"]["cruise"]["rows"]} == {"n", "delta_h", "delta_v"}
    # the headline is the worst of the open-loop verdict and every kind's review, each fail listed
    reviews = s["loops"]["reviews"]
    assert {(r["controller"], r["mode"]) for r in reviews} == {(k, m) for k in kinds.NAMES for m in ("cruise", "glide")}
    statuses = {r["status"] for r in reviews}
    h = s["headline"]
    assert h["status"] == ("fail" if "fail" in statuses else "warn" if "warn" in statuses else "pass")
    assert len(h["failed"]) == sum(r["fail"] for r in reviews)
    html = (built.out_dir / "index.html").read_text()
    assert html.index(h["text"][:60]) < html.index('id="verdict"')  # at the top, before the sections


@pytest.mark.slow
def test_a_failing_section_is_reported_and_the_rest_kept(r1, tmp_path):
    def broken(ctx):
        raise RuntimeError("synthetic failure in channels")

    # the sections up to the linear validity (the verdict needs the first two), one broken:
    # what a failure does to the rest is the same whatever follows
    kept = stability_report.sections_named(["trim families", "modes", "design channels",
                                            "validity of the linearisation"])
    sections = tuple((n, broken if n == "design channels" else f) for n, f in kept)
    res = stability_report.build(r1, tmp_path, quick=True, progress=False, sections=sections)
    assert [f["section"] for f in res.failures] == ["design channels"]
    html = (tmp_path / "index.html").read_text()
    assert "synthetic failure in channels" in html
    s = json.loads((tmp_path / "summary.json").read_text())
    assert "verdict" in s and "validity" in s and "channels" not in s
    # each section's time is recorded, the failed one's too, and they add up to the build's
    t = s["section_times_s"]
    assert list(t) == [n for n, _ in kept] and all(v >= 0 for v in t.values())
    assert sum(t.values()) <= s["build_time_s"]


def test_sections_are_chosen_by_name_in_the_reports_order():
    names = [n for n, _ in stability_report.SECTIONS]
    got = stability_report.sections_named(["modes", "trim families"])
    assert [n for n, _ in got] == ["trim families", "modes"]  # the report's order, not the caller's
    with pytest.raises(InputError, match=r"^sections = \['modes', 'nope'\]: expected one or more of "):
        stability_report.sections_named(["modes", "nope"])
    with pytest.raises(InputError):
        stability_report.sections_named([])
    assert len(names) == 10


@pytest.mark.slow  # two sections: about 45 s
def test_a_gains_file_is_shown_beside_the_nominal_design(tmp_path, r1):
    """report --gains: the robust PID's gains in the PID section and its loops among the
    closed loops, analysed on this vehicle at the bundled cruise trim."""
    from pathlib import Path

    from petrel_ctrl.control.autopilot import load_gains
    from petrel_ctrl.loops import analyse_loop, pid_controller, sampled_plant
    from petrel_ctrl.kinds.pid import design_with_gains
    from petrel_ctrl.request import DesignRequest
    from petrel_ctrl.scenario import load_scenario
    from petrel_ctrl.signals import CONTROL_NAMES
    from petrel_ctrl.trim import trim_cruise

    path = Path(__file__).resolve().parents[2] / "reports" / "robust" / "robust_cruise_pid.json"
    g = load_gains(str(path))
    res = stability_report.build(r1, tmp_path, quick=True, progress=False, gains={"robust": g},
                                 sections=stability_report.sections_named(["PID autopilots", "closed loops"]))
    s = res.summary
    assert [r["loop"] for r in s["pid_gains"]["robust"]["loops"]] == list(g.gains)
    assert s["pid_gains"]["robust"]["loops"][0]["kp"] == g.gains["pitch"].kp
    [row] = [r for r in s["loops"]["loops"] if r["controller"] == "pid (robust)"]
    [nominal] = [r for r in s["loops"]["loops"] if r["controller"] == "pid" and r["mode"] == "cruise"]
    # the same loop built by hand: the gains on the scenario's design, closed on the sampled plant
    req = DesignRequest.of(load_scenario("cruise_depth_heading"))
    K = pid_controller(design_with_gains(r1, req, g))
    P = sampled_plant(trim_cruise(r1, req.speed, depth=req.depth), K.h, CONTROL_NAMES, list(K.measured))
    a = analyse_loop(P, K)
    assert row["multiloop_input"] == pytest.approx(a.multiloop_input.alpha, rel=1e-9)
    assert row["input_disk_margin"] == pytest.approx(min(c.disk.alpha for c in a.inputs), rel=1e-9)
    assert row["input_disk_margin"] != pytest.approx(nominal["input_disk_margin"], rel=1e-3)  # another design
    page = (tmp_path / "index.html").read_text()
    assert "Beside it: robust (cruise, a gains file" in page and "pid (robust)" in page
