"""The paper's section-4 cases against the reconstruction and the paper (issue 2)."""

from __future__ import annotations

import pytest

from petrel_ctrl import paper


@pytest.fixture(scope="module")
def rows_r1(r1):
    return {f"{r.case}/{r.quantity}": r for r in paper.validation_table(r1, paper.run_all(r1))}


@pytest.fixture(scope="module")
def rows_b(reading_b):
    return {f"{r.case}/{r.quantity}": r
            for r in paper.validation_table(reading_b, paper.run_all(reading_b))}


@pytest.mark.parametrize("reading", ["R1", "B"])
def test_agrees_with_the_independent_reconstruction(reading, rows_r1, rows_b, reference):
    ref = reference("reconstruction_sec14.toml")[reading]
    rows = rows_r1 if reading == "R1" else rows_b
    assert set(ref) == set(rows)
    for key, value in ref.items():
        # docs/model.md sec. 14: "to about 1 %"; the reference is rounded to 3-4 digits.
        assert rows[key].model == pytest.approx(value, rel=0.011), key


@pytest.mark.parametrize("key, tol", [
    ("4.1 surge/max forward speed", 0.03),
    ("4.3 zigzag/glide path angle", 0.05),
    ("4.3 zigzag/speed", 0.05),
    ("4.3 zigzag/depth at 200 s", 0.05),
    ("4.4 spiral/speed", 0.10),
    ("4.4 spiral/vertical speed", 0.10),
    ("4.4 spiral/pitch", 0.10),
    ("4.2 helix/resultant speed", 0.10),
    ("4.1 swerve/speed", 0.10),
])
def test_r1_against_the_paper(rows_r1, key, tol):
    r = rows_r1[key]
    assert r.kind == "prediction"
    assert abs(r.rel_error) <= tol, (key, r.model, r.paper)


@pytest.mark.parametrize("key", ["4.1 swerve/turning diameter", "4.2 helix/helix diameter",
                                 "4.4 spiral/turning diameter"])
def test_b_diameters_against_the_paper(rows_b, key):
    assert abs(rows_b[key].rel_error) <= 0.15


def test_calibration_targets_are_marked(rows_r1, rows_b):
    assert rows_r1["4.3 zigzag/pitch"].kind == "calibration target"
    assert abs(rows_r1["4.3 zigzag/pitch"].rel_error) < 0.01  # z_w was identified from it
    assert {k for k, r in rows_b.items() if r.kind == "calibration target"} == {
        "4.3 zigzag/pitch", "4.1 dive/pitch", "4.1 swerve/turning diameter",
        "4.2 helix/helix diameter", "4.4 spiral/turning diameter"}


def test_every_large_error_is_explained(rows_r1, rows_b):
    for rows in (rows_r1, rows_b):
        for key, r in rows.items():
            if abs(r.rel_error) > 0.10:
                assert r.reason and r.reason != "no explanation recorded", key
            else:
                assert r.reason == "", key


def test_circle_fit_recovers_a_circle():
    import numpy as np

    t = np.linspace(0, 1.5 * np.pi, 200)
    xc, yc, R, rms = paper.circle_fit(3 + 7 * np.cos(t), -2 + 7 * np.sin(t))
    assert (xc, yc, R) == pytest.approx((3, -2, 7), abs=1e-9) and rms < 1e-9
