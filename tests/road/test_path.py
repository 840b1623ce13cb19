"""Reference paths: projection, curvature and heading of the built roads."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from takeover.road.library import load_scenario
from takeover.road.path import ReferencePath, Segment, build_centerline, wrap_angle

R = 190.0


@pytest.fixture(scope="module")
def straight():
    s, k = build_centerline([Segment(300.0, 0.0, 0.0)])
    return ReferencePath(s, k, x0=5.0, y0=-2.0, psi0=0.4)


@pytest.fixture(scope="module")
def circle():
    s, k = build_centerline([Segment(400.0, 1.0 / R, 1.0 / R)])
    return ReferencePath(s, k)


_station = st.floats(5.0, 295.0)
_offset = st.floats(-4.99, 4.99)
_dpsi = st.floats(-0.3, 0.3)


@settings(deadline=None, max_examples=150)
@given(s0=_station, d=_offset, dpsi=_dpsi)
def test_projection_on_straight(straight, s0, d, dpsi):
    psi0 = 0.4
    x = 5.0 + s0 * np.cos(psi0) - d * np.sin(psi0)
    y = -2.0 + s0 * np.sin(psi0) + d * np.cos(psi0)
    pr = straight.project(x, y, psi0 + dpsi)
    assert pr.lateral_error_m == pytest.approx(d, abs=1e-9)
    assert pr.station_m == pytest.approx(s0, abs=1e-9)
    assert pr.heading_error_rad == pytest.approx(dpsi, abs=1e-9)
    assert pr.curvature_1_m == pytest.approx(0.0, abs=1e-12)


@settings(deadline=None, max_examples=150)
@given(s0=_station, d=_offset, dpsi=_dpsi)
def test_projection_on_circle(circle, s0, d, dpsi):
    # exact circle through the origin, heading 0, centre (0, R); left offset shrinks the radius
    phi = s0 / R
    x = (R - d) * np.sin(phi)
    y = R - (R - d) * np.cos(phi)
    pr = circle.project(x, y, phi + dpsi)
    # 0.1 m chords on R = 190 m: sagitta 7e-6 m. A chord is turned by up to ds/R from the
    # tangent at either end, so an offset d moves the foot point along it by at most |d| ds/R
    assert pr.lateral_error_m == pytest.approx(d, abs=2e-5)
    assert pr.station_m == pytest.approx(s0, abs=abs(d) / R * 0.1 + 1e-5)
    assert pr.heading_error_rad == pytest.approx(dpsi, abs=1e-5)
    assert pr.curvature_1_m == pytest.approx(1.0 / R, rel=1e-4)


def test_projection_follows_a_moving_vehicle_and_resets(circle):
    circle.reset()
    errs = [circle.project(*_on_circle(s, 0.3), s / R).lateral_error_m for s in np.arange(0.0, 390.0, 0.2)]
    assert np.allclose(errs, 0.3, atol=2e-5)
    circle.reset()
    assert circle.project(*_on_circle(3.0, -1.0), 3.0 / R).station_m == pytest.approx(3.0, abs=1e-4)


def _on_circle(s, d):
    return (R - d) * np.sin(s / R), R - (R - d) * np.cos(s / R)


def test_task_a_curvature_and_heading():
    path = load_scenario("A").path
    k_curve = 1.0 / R
    in_curve = path.s > 71.0
    np.testing.assert_allclose(path.kappa[in_curve & (path.s < path.length_m - 1)], k_curve, rtol=1e-4)
    assert np.all(np.abs(path.kappa[path.s < 49.0]) < 1e-12)
    ramp = (path.s > 51.0) & (path.s < 69.0)
    np.testing.assert_allclose(path.kappa[ramp], k_curve * (path.s[ramp] - 50.0) / 20.0, atol=1e-6)
    # heading = integral of curvature: 20 m clothoid gives 10/R, then s/R
    s = np.array([40.0, 60.0, 70.0, 100.0, 300.0, 460.0])
    expected = np.where(s <= 50, 0.0, np.where(s <= 70, k_curve * (s - 50) ** 2 / 40.0, 10.0 / R + (s - 70) / R))
    np.testing.assert_allclose(path.heading_at(s), expected, atol=1e-5)


def test_wrap_angle_range():
    a = np.linspace(-20, 20, 4001)
    w = np.array([wrap_angle(v) for v in a])
    assert np.all((w >= -np.pi) & (w < np.pi))
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
