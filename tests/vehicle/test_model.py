"""Vehicle model (Supplementary eq. 2): steady state, sign of a2, Jacobians, discretisation."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.signal import cont2discrete

from takeover.vehicle.model import (
    coefficients,
    discretize_euler,
    discretize_zoh,
    dynamics,
    error_model,
    linearize,
)
from takeover.vehicle.params import VehicleParams
from takeover.vehicle.steady_state import single_track_sw_angle, steady_state

P = VehicleParams()
V = 10.0
R = 190.0

# Supplementary Table 3, typed in by hand (C = -K, positive cornering stiffnesses)
M_KG, LF, LR, CF, CR, I_SW = 2040.0, 1.18, 1.72, 1.396e5, 1.401e5, 16.0
L = LF + LR
K_US = M_KG / L * (LR / CF - LF / CR)  # understeer gradient [rad/(m/s^2)]

#: body/column states (vy, r, theta, theta_dot) in the full state and in the error state
FULL_BODY = [2, 4, 5, 6]
ERR_BODY = [1, 3, 4, 5]


def _literal_steady(kappa: float) -> tuple[float, float]:
    """Steady (vy, theta) of eq. 2 with the a2 sign as printed in the paper."""
    c = coefficients(P, V, paper_literal_a2=True)
    r = V * kappa
    M = np.array([[c.a1, c.a3], [c.a4, c.a6]])
    vy, th = np.linalg.solve(M, -np.array([c.a2, c.a5]) * r)
    return float(vy), float(th)


def _tyre_force_N(vy: float, r: float, theta: float) -> float:
    """Total lateral tyre force of the single-track model, paper sign convention (K < 0)."""
    alpha_f = (vy + LF * r) / V - theta / I_SW
    alpha_r = (vy - LR * r) / V
    return -CF * alpha_f - CR * alpha_r


def test_understeer_gradient_is_positive():
    # the SUV understeers; the hand calculation is the reference for everything below
    assert K_US == pytest.approx(2.742e-3, rel=1e-3)


def test_steady_state_matches_single_track_hand_calculation():
    ss = steady_state(P, V, 1.0 / R)
    hand = I_SW * (L / R + K_US * V**2 / R)
    assert ss.sw_angle_rad == pytest.approx(hand, rel=1e-9)
    assert single_track_sw_angle(P, V, R) == pytest.approx(hand, rel=1e-12)
    assert ss.yaw_rate_rad_s == pytest.approx(V / R, rel=1e-12)
    assert np.degrees(ss.sw_angle_rad) == pytest.approx(15.32, abs=0.005)
    # kinematic (Ackermann) part alone; the paper measured 13.9 +- 1.7 deg on Task A
    assert np.degrees(I_SW * L / R) == pytest.approx(13.99, abs=0.005)


def test_steady_tyre_forces_supply_centripetal_force():
    ss = steady_state(P, V, 1.0 / R)
    assert _tyre_force_N(ss.vy_m_s, ss.yaw_rate_rad_s, ss.sw_angle_rad) == pytest.approx(
        M_KG * V**2 / R, rel=1e-9)


def test_dynamics_converge_to_steady_state_under_steady_torque():
    ss = steady_state(P, V, 1.0 / R)
    sol = solve_ivp(dynamics, (0.0, 12.0), np.zeros(7), args=(ss.torque_Nm, P, V),
                    method="LSODA", rtol=1e-10, atol=1e-12)
    assert sol.success
    x = sol.y[:, -1]
    expected = np.array([ss.vy_m_s, ss.yaw_rate_rad_s, ss.sw_angle_rad, 0.0])
    np.testing.assert_allclose(x[FULL_BODY], expected, rtol=1e-6, atol=1e-9)
    assert x[3] == pytest.approx(ss.yaw_rate_rad_s * 12.0, rel=0.05)  # yaw keeps turning


def test_paper_literal_a2_does_not_reproduce_cornering():
    """Why D1 flips the sign: with '+ v_x' the tyres push the car out of the curve."""
    vy, th = _literal_steady(1.0 / R)
    ss = steady_state(P, V, 1.0 / R)
    # the understeer term enters with the wrong sign: i_sw (L/R - K_us v^2/R) = 12.67 deg
    assert th == pytest.approx(I_SW * (L / R - K_US * V**2 / R), rel=1e-9)
    assert np.degrees(th) == pytest.approx(12.67, abs=0.005)
    assert np.degrees(ss.sw_angle_rad - th) > 2.5
    # less steering than the kinematic angle for an understeering car, and twice the sideslip
    assert th < I_SW * L / R
    assert vy > 2.0 * ss.vy_m_s
    # tyre forces equal -m v^2/R: outward, instead of the centripetal m v^2/R
    assert _tyre_force_N(vy, V / R, th) == pytest.approx(-M_KG * V**2 / R, rel=1e-9)


def test_paper_literal_flag_only_changes_a2():
    a = coefficients(P, V)
    b = coefficients(P, V, paper_literal_a2=True)
    assert b.a2 - a.a2 == pytest.approx(2.0 * V, rel=1e-12)
    assert a._replace(a2=0.0) == b._replace(a2=0.0)


def test_coefficients_reject_non_positive_speed():
    with pytest.raises(ValueError, match="vx"):
        coefficients(P, 0.0)


_state = st.tuples(
    st.floats(-50, 50), st.floats(-50, 50), st.floats(-3, 3), st.floats(-np.pi, np.pi),
    st.floats(-1, 1), st.floats(-4, 4), st.floats(-20, 20),
).map(np.array)


@settings(deadline=None, max_examples=150)
@given(x0=_state, vx=st.floats(2.0, 40.0), u=st.floats(-20, 20))
def test_linearize_matches_central_differences(x0, vx, u):
    A, B = linearize(x0, P, vx)
    h = 1e-6
    J = np.empty((7, 7))
    for j in range(7):
        e = np.zeros(7)
        e[j] = h
        J[:, j] = (dynamics(0.0, x0 + e, u, P, vx) - dynamics(0.0, x0 - e, u, P, vx)) / (2 * h)
    Ju = (dynamics(0.0, x0, u + h, P, vx) - dynamics(0.0, x0, u - h, P, vx)) / (2 * h)
    assert np.all(np.abs(J - A) <= 1e-6 * (1.0 + np.abs(A)))
    assert np.all(np.abs(Ju - B[:, 0]) <= 1e-6 * (1.0 + np.abs(B[:, 0])))


@pytest.mark.parametrize("vx", [2.0, 5.0, 10.0, 20.0, 30.0, 40.0])
def test_body_and_column_modes_are_stable(vx):
    A, _ = linearize(np.zeros(7), P, vx)
    Ae, _, _ = error_model(P, vx)
    body = np.linalg.eigvals(A[np.ix_(FULL_BODY, FULL_BODY)])
    assert np.all(body.real < -1.0)
    # the remaining modes are pure integrators: Y, y, psi / e_y, e_psi
    ev = np.linalg.eigvals(A)
    assert np.sum(np.abs(ev) < 1e-9) == 3
    ev_e = np.linalg.eigvals(Ae)
    assert np.sum(np.abs(ev_e) < 1e-9) == 2
    assert np.all(ev_e[np.abs(ev_e) >= 1e-9].real < -1.0)
    np.testing.assert_allclose(np.sort_complex(ev_e[np.abs(ev_e) >= 1e-9]), np.sort_complex(body),
                               rtol=1e-9)


@settings(deadline=None, max_examples=40)
@given(vx=st.floats(2.0, 40.0), dt=st.floats(1e-3, 0.5))
def test_zoh_matches_scipy_cont2discrete(vx, dt):
    A, B, E = error_model(P, vx)
    BE = np.hstack([B, E])
    Ad, Bd = discretize_zoh(A, BE, dt)
    Ad_ref, Bd_ref, *_ = cont2discrete((A, BE, np.eye(6), np.zeros((6, 2))), dt, method="zoh")
    np.testing.assert_allclose(Ad, Ad_ref, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(Bd, Bd_ref, rtol=1e-9, atol=1e-12)


def test_euler_is_first_order_taylor():
    A, B = linearize(np.zeros(7), P, V)
    Ad, Bd = discretize_euler(A, B, 0.05)
    assert np.array_equal(Ad, np.eye(7) + A * 0.05)
    assert np.array_equal(Bd, B * 0.05)


def test_zoh_converges_to_euler_quadratically():
    A, B, _ = error_model(P, V)
    errs = []
    for dt in (4e-3, 2e-3, 1e-3):
        Az, Bz = discretize_zoh(A, B, dt)
        Ae, Be = discretize_euler(A, B, dt)
        errs.append(max(np.max(np.abs(Az - Ae)), np.max(np.abs(Bz - Be))))
    ratios = np.array(errs[1:]) / np.array(errs[:-1])
    assert np.all((ratios > 0.22) & (ratios < 0.28))  # O(dt^2): halving dt quarters the gap
    assert errs[-1] < 1e-3


@pytest.mark.parametrize("vx", [3.0, 10.0, 35.0])
def test_error_model_consistent_with_linearize(vx):
    A, B = linearize(np.zeros(7), P, vx)
    Ae, Be, Ee = error_model(P, vx)
    np.testing.assert_array_equal(Ae[np.ix_(ERR_BODY, ERR_BODY)], A[np.ix_(FULL_BODY, FULL_BODY)])
    # body rows do not depend on the pose (e_y, e_psi / Y, y, psi)
    assert not np.any(Ae[np.ix_(ERR_BODY, [0, 2])])
    assert not np.any(A[np.ix_(FULL_BODY, [0, 1, 3])])
    np.testing.assert_array_equal(Be[ERR_BODY, 0], B[FULL_BODY, 0])
    # on a straight road the e_y row is the linearised global Y row
    np.testing.assert_array_equal(Ae[0, [1, 2]], A[0, [2, 3]])
    # curvature only drives the heading error: e_psi_dot = r - vx kappa
    np.testing.assert_array_equal(Ee[:, 0], [0, 0, -vx, 0, 0, 0])
    assert Ae[2, 3] == 1.0 and np.count_nonzero(Ae[2]) == 1
