"""docs/model.md section 9: public reference values."""

import math

import gtmr_core
import numpy as np
import pytest
from conftest import gtmr


def test_force_zonotope_volume_reference():
    p = gtmr(6, 35, 10)
    assert gtmr_core.zonotope_volume(gtmr_core.force_matrix(p)) == pytest.approx(7.885639253311726, abs=1e-12)


def test_planar_hexarotor_is_degenerate_not_an_error():
    r = gtmr_core.analyze(gtmr(6, 0, 0))
    assert r.rank_F == 1
    assert r.force_volume == 0.0
    assert r.z0_volume == 0.0


def test_z0_share_alpha34_beta10():
    r = gtmr_core.analyze(gtmr(6, 34, 10), failures=0)
    assert round(r.z0_volume / r.force_volume, 4) == 0.6916
    # The thesis reported 66 % for its inner approximation; ours never exceeds the exact value.
    assert r.z0_volume_thesis <= r.z0_volume * (1 + 1e-12)


def test_static_reference_metrics_alpha35_beta10():
    p = gtmr(6, 35, 10)  # l = 1, kappa = 0, c_f = u_max = 1, TWR = 2
    assert p.hover_force == pytest.approx(3.0, rel=1e-15)
    r = gtmr_core.analyze(p)
    assert r.z0_volume == pytest.approx(5.516206, abs=5e-7)
    assert r.max_force == pytest.approx(4.840244, abs=5e-7)
    assert r.hover_volume == pytest.approx(1.356533, abs=5e-7)
    assert r.cap_volume == pytest.approx(1.5013, abs=5e-5)
    assert math.degrees(r.tilt_max) == pytest.approx(20.1349, abs=5e-5)
    assert math.degrees(r.tilt_omni) == pytest.approx(13.1431, abs=5e-5)
    assert math.degrees(r.roll_max) == pytest.approx(13.1431, abs=5e-5)
    assert math.degrees(r.roll_min) == pytest.approx(-19.5705, abs=5e-5)


@pytest.mark.parametrize("alpha", [5.0, 20.0, 35.0, 54.7356103172453, 70.0, 89.0])
def test_star_hexarotor_volume_formula(alpha):
    a = math.radians(alpha)
    vol = gtmr_core.zonotope_volume(gtmr_core.force_matrix(gtmr(6, alpha, 0)))
    assert vol == pytest.approx(12 * math.sqrt(3) * math.cos(a) * math.sin(a) ** 2, rel=1e-12)


def test_star_hexarotor_volume_maximum_is_8():
    alphas = np.radians(np.linspace(0.0, 90.0, 9001))
    vols = [
        gtmr_core.zonotope_volume(gtmr_core.force_matrix(gtmr_core.make_gtmr(6, a, 0.0)))
        for a in alphas[::10]
    ]
    best = math.atan(math.sqrt(2.0))
    assert max(vols) <= 8.0 + 1e-12
    assert gtmr_core.zonotope_volume(
        gtmr_core.force_matrix(gtmr_core.make_gtmr(6, best, 0.0))
    ) == pytest.approx(8.0, rel=1e-13)
