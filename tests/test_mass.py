"""Mass distribution (eq. 9, 37-39) against docs/model.md sec. 3 and physical invariants."""

from __future__ import annotations

import numpy as np
import pytest

from petrel_ctrl import mass


def test_neutral_mass_properties_match_model_md(r1):
    m_v, r_G, J = mass.mass_properties(r1, 0.0, 0.0, 0.0)
    assert m_v == pytest.approx(130.0)
    # docs/model.md sec. 3: r_G = [0, 0, 0.0181] m; J_B ~ [[1.49, 0, 0.70], [0, 93.36, 0], [0.70, 0, 92.42]]
    np.testing.assert_allclose(r_G, [0.0, 0.0, 0.0181], atol=5e-5)
    np.testing.assert_allclose(J, [[1.49, 0, 0.70], [0, 93.36, 0], [0.70, 0, 92.42]], atol=6e-3)


def test_x_w_puts_the_cg_under_the_cb(r1, reading_b):
    for v in (r1, reading_b):
        assert mass.r_cg_b(v, 0.0, 0.0, 0.0)[0] == pytest.approx(0.0, abs=1e-15)
        assert mass.r_cg_b(v, 0.0, 0.0, 0.0)[1] == pytest.approx(0.0, abs=1e-15)


def test_controls_move_the_cg_the_documented_way(r1, reading_b):
    # + ballast and + l_p move G forward (nose down); + gamma_r moves it to starboard.
    base = mass.r_cg_b(r1, 0.0, 0.0, 0.0)
    assert mass.r_cg_b(r1, 0.5, 0.0, 0.0)[0] > base[0]
    assert mass.r_cg_b(r1, 0.0, 0.05, 0.0)[0] == pytest.approx(9 * 0.05 / 130)
    y_r1 = mass.r_cg_b(r1, 0.0, 0.0, 0.35)[1]
    y_b = mass.r_cg_b(reading_b, 0.0, 0.0, 0.35)[1]
    assert y_r1 == pytest.approx(3 * 0.045 * np.sin(0.35) / 130)
    assert y_b == pytest.approx(12 * 0.045 * np.sin(0.35) / 130)  # A14 'p+r': 12 kg swing


@pytest.mark.parametrize("u", [(0, 0, 0), (0.7, 0.2, 1.5), (-0.7, -0.2, -1.5)])
def test_mass_matrix_is_symmetric_positive_definite(r1, u):
    m_v, r_G, J = mass.mass_properties(r1, *u)
    M = mass.M_RB(m_v, r_G, J)
    np.testing.assert_allclose(M, M.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    # The parallel-axis tensor equals sum m (|r|^2 I - r r^T) + J_G (eq. 39)
    total = sum(
        np.array(Jg) + m * (np.dot(np.ravel(r), np.ravel(r)) * np.eye(3) - np.outer(np.ravel(r), np.ravel(r)))
        for m, r, Jg in ((float(m), np.array(r, dtype=float), np.array(Jg, dtype=float))
                         for m, r, Jg in mass.bodies(r1, *u))
    )
    np.testing.assert_allclose(J, total, atol=1e-12)
