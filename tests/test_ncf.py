"""McFarlane-Glover normalized coprime factor synthesis (rths_design.synthesis.ncf).

Reference values: Skogestad & Postlethwaite (2005), Example 9.3 (gamma_min =
2.34, reproduced by MATLAB's ncfsyn and RobustAndOptimalControl.jl); the
seed's eq. (6.16) shaped plant (gamma_min = 1.657, epsilon_max = 0.604,
seed-numbers.md). Tolerances: the references print 3 significant digits, so
we allow half a unit in the last printed digit.
"""

import control
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rths_design.exceptions import InputError, ParameterError
from rths_design.lti import frequency_response
from rths_design.synthesis import four_block, ncf_factors, ncf_margin, ncfsyn

s = control.tf("s")


def test_skogestad_postlethwaite_example_9_3():
    G = 200 / ((10 * s + 1) * (0.05 * s + 1) ** 2)
    res = ncfsyn(G, W1=(s + 2) / s)
    assert abs(res.gamma_min - 2.34) < 0.01
    assert res.gamma == pytest.approx(1.1 * res.gamma_min)
    # the controller contains the integrating weight and stabilizes G (negative feedback)
    assert np.all(control.feedback(G, res.K).poles().real < 0)
    assert 1 / res.gamma <= res.margin <= res.epsilon_max + 1e-9


def test_seed_eq_6_16_alone_as_shaped_plant():
    f = ncf_factors(control.tf([2.39e5], [1, 628.32, 3.95e3]))
    assert abs(f.gamma_min - 1.657) < 0.005
    assert abs(f.epsilon_max - 0.604) < 0.0005
    assert f.residual_X < 1e-10 and f.residual_Z < 1e-10


def test_factorization_is_normalized_and_hankel_norm_is_independent():
    """[N~ M~] of eq. (6.3) is co-inner (eq. 6.2) and its Hankel norm matches python-control's."""
    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])
    f = ncf_factors(G)
    w = np.logspace(-1, 4, 200)
    NM = frequency_response(f.NM, w)[0]          # (2, N): [N~, M~]
    assert np.max(np.abs(np.sum(np.abs(NM) ** 2, axis=0) - 1)) < 1e-9
    assert f.hankel_norm == pytest.approx(float(np.max(control.hsvd(f.NM))), rel=1e-8)
    assert f.gamma_min == pytest.approx(1 / np.sqrt(1 - f.hankel_norm ** 2), rel=1e-9)


def test_gamma_min_is_realization_independent_and_margin_approaches_epsilon_max():
    G = control.ss(control.tf([2.39e5], [1, 628.32, 3.95e3]))
    T = np.array([[2.0, 1.0], [0.5, -3.0]])
    G2 = control.ss(T @ G.A @ np.linalg.inv(T), T @ G.B, G.C @ np.linalg.inv(T), G.D)
    r1, r2 = ncfsyn(G), ncfsyn(G2)
    assert r1.gamma_min == pytest.approx(r2.gamma_min, rel=1e-10)
    assert np.allclose(np.sort_complex(r1.closed_loop_poles), np.sort_complex(r2.closed_loop_poles))
    near = ncfsyn(G, gamma=1.0005 * r1.gamma_min)
    assert near.margin == pytest.approx(near.epsilon_max, rel=2e-3)


def test_general_D_and_mimo():
    """A biproper 2x2 plant: verification holds and the loop is internally stable."""
    G = control.ss([[-1.0, 0.5], [0.0, -3.0]], [[1.0, 0.0], [0.3, 1.0]],
                   [[1.0, 0.0], [0.2, 1.0]], [[0.5, 0.1], [0.0, 0.2]])
    res = ncfsyn(G)
    assert np.all(np.linalg.eigvals(four_block(G, res.K).A).real < 0)
    assert ncf_margin(G, res.K) == pytest.approx(res.margin, rel=1e-6)
    assert res.margin >= 1 / res.gamma * (1 - 1e-9)


def test_static_gain_plant():
    res = ncfsyn(control.ss([], [], [], [[2.0]]))
    assert res.gamma_min == 1.0 and res.margin == pytest.approx(1.0)


def test_failed_assumptions_are_named():
    with pytest.raises(InputError, match=r"not stabilizable.*s = 1"):
        ncfsyn(1 / (s - 1), W1=(s - 1) / (s + 1))
    hidden = control.ss([[0, 1], [-1, 0]], [[0], [0]], [[1, 0]], [[0]]) + control.ss(-1, 1, 1, 0)
    with pytest.raises(InputError, match="imaginary axis"):
        ncfsyn(hidden)


def test_bad_arguments():
    G = control.tf([1], [1, 1])
    with pytest.raises(ParameterError, match="gamma"):
        ncfsyn(G, gamma=1.0)
    with pytest.raises(ParameterError, match="W1"):
        ncfsyn(G, W1=control.tf([[[1], [1]]], [[[1], [1]]]))
    with pytest.raises(ParameterError, match="continuous"):
        ncfsyn(control.tf([1], [1, 0.5], 0.01))
    with pytest.raises(ParameterError, match="TransferFunction or StateSpace"):
        ncfsyn("1/(s+1)")


def test_unstable_plant_with_integrator_weight():
    """An open-loop unstable plant: the controller stabilizes it."""
    G = 1 / ((s - 2) * (0.1 * s + 1))
    res = ncfsyn(G, W1=(s + 1) / s)
    assert np.all(control.feedback(G, res.K).poles().real < 0)


@st.composite
def _stable_plants(draw):
    """Random stable SISO/2x2 plants with real and complex poles between 0.5 and 500 rad/s."""
    m = draw(st.sampled_from([1, 2]))
    n = draw(st.integers(1, 4))
    rates = draw(st.lists(st.floats(0.5, 500.0), min_size=n, max_size=n))
    A = np.diag([-r for r in rates])
    if n >= 2 and draw(st.booleans()):
        A[0, 1], A[1, 0] = rates[0], -rates[0]      # a lightly damped pair
    B = np.array(draw(st.lists(st.floats(-2, 2), min_size=n * m, max_size=n * m))).reshape(n, m)
    C = np.array(draw(st.lists(st.floats(-2, 2), min_size=n * m, max_size=n * m))).reshape(m, n)
    D = np.array(draw(st.lists(st.floats(-1, 1), min_size=m * m, max_size=m * m))).reshape(m, m)
    return control.ss(A, B + 0.1 * np.eye(n, m), C + 0.1 * np.eye(m, n), D)


@settings(max_examples=40)
@given(_stable_plants(), st.floats(1.01, 3.0))
def test_property_every_returned_controller_is_verified(G, factor):
    """Whatever the plant, a returned controller stabilizes it with margin >= 1/gamma,
    and the margin never exceeds epsilon_max (the optimum of eq. 6.6)."""
    try:
        res = ncfsyn(G, gamma_factor=factor)
    except InputError:
        return                                    # named failed assumption: acceptable
    assert np.all(np.linalg.eigvals(four_block(G, res.K).A).real < 0)
    assert 1 / res.gamma * (1 - 1e-6) <= res.margin <= res.epsilon_max * (1 + 1e-6)
