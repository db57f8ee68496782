"""The Cole law against values computed by hand (model-spec.md, "Ground force")."""

import numpy as np
import pytest

from grf_mujoco.ground import cole_force
from grf_mujoco.params import SOLES

SOFT = SOLES["andrade2015"]["soft"]  # Ac=2, a=0.6e6, b=1.56, c=2e4, d=0.73, e=1

# by hand: 0.01**1.56 = 10**-3.12 = 7.585776e-4 ; 0.01**0.73 = 10**-1.46 = 3.467369e-2
SPRING = 0.6e6 * 7.585776e-4  # 455.1466 N (before Ac)
DAMP_PER_V = 2.0e4 * 3.467369e-2  # 693.4738 N per m/s (before Ac)


def test_compression_by_hand():
    assert cole_force(-0.01, -1.0, *SOFT) == pytest.approx(2 * (SPRING + DAMP_PER_V), rel=1e-6)
    assert cole_force(-0.01, -1.0, *SOFT) == pytest.approx(2297.241, rel=1e-6)


def test_rebound_with_non_integer_e_is_sign_preserving():
    Ac, a, b, c, d, _ = SOFT
    # rebound: xdot1 = +0.25 m/s, e = 0.5 -> s(-0.25) = -sqrt(0.25) = -0.5
    f = cole_force(-0.01, 0.25, Ac, a, b, c, d, 0.5)
    assert f == pytest.approx(2 * (SPRING - 0.5 * DAMP_PER_V), rel=1e-6)
    assert f == pytest.approx(216.8194, rel=1e-6)
    assert np.isfinite(cole_force(np.array([-0.01]), np.array([0.25]), Ac, a, b, c, d, 0.5)).all()


def test_clamp_and_raw_law():
    # fast rebound: the damping term exceeds the spring term
    raw = cole_force(-0.01, 1.0, *SOFT, clamp=False)
    assert raw == pytest.approx(2 * (SPRING - DAMP_PER_V), rel=1e-6)  # -476.65 N
    assert raw < 0
    assert cole_force(-0.01, 1.0, *SOFT) == 0.0


def test_no_force_off_the_ground():
    for x1, v in ((0.0, -1.0), (0.003, -2.0), (0.01, 1.0)):
        assert cole_force(x1, v, *SOFT) == 0.0
        assert cole_force(x1, v, *SOFT, clamp=False) == 0.0


def test_scalar_and_array_paths_agree():
    rng = np.random.default_rng(0)
    x1 = rng.uniform(-0.03, 0.005, 200)
    v = rng.uniform(-2, 2, 200)
    for e in (1.0, 0.7, 1.3):
        for clamp in (True, False):
            coeffs = (*SOFT[:5], e)
            vec = cole_force(x1, v, *coeffs, clamp=clamp)
            scal = [cole_force(float(a), float(b), *coeffs, clamp=clamp) for a, b in zip(x1, v)]
            np.testing.assert_allclose(vec, scal, rtol=1e-13, atol=1e-12)
