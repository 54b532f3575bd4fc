"""Plant facts the commands report (seed-numbers.md, identified plants)."""

import control
import numpy as np
import pytest

from rths_design.exceptions import InputError
from rths_design.io import load_system
from rths_design.lti import equivalent_delay, frequency_response, modal_summary


def test_equivalent_delay_of_eq_6_14(examples):
    """seed-numbers.md: eq. (6.14) is about 17.5 ms at 1-5 Hz ("about": +/- 0.5 ms)."""
    G = load_system(examples / "spring_eq6_14.toml")
    assert equivalent_delay(G, (1, 5)) == pytest.approx(17.5e-3, abs=0.5e-3)


def test_equivalent_delay_of_eq_6_17(examples):
    """Seed Sec. 7.1: the frame actuator delay is "about 12-13 ms" in the band (1-10 Hz)."""
    G = load_system(examples / "frame_eq6_17.toml")
    assert 12e-3 <= equivalent_delay(G, (1, 10)) <= 13e-3


def test_equivalent_delay_of_a_pure_delay_pade_is_the_delay():
    num, den = control.pade(0.01, 8)
    assert equivalent_delay(control.tf(num, den), (1, 10)) == pytest.approx(0.01, rel=1e-6)


def test_frequency_response_matches_python_control(examples):
    G = load_system(examples / "two_floor_eq8_4.toml")
    f = np.logspace(-1, 2, 30)
    H = frequency_response(G, f)
    ref = G(2j * np.pi * f)
    np.testing.assert_allclose(H, ref, rtol=1e-12)
    S = control.ss(control.tf([1.0], [1.0, 2.0, 5.0]))
    np.testing.assert_allclose(frequency_response(S, f)[0, 0], 1 / ((2j * np.pi * f) ** 2 + 4j * np.pi * f + 5),
                               rtol=1e-10)


def test_state_space_response_matches_python_control_on_random_systems():
    """The Schur back-substitution of lti._ss_response against python-control's SLICOT (one call a
    point), on seeded random stable systems of 1-30 states, continuous and discrete. Tolerance:
    1e-9 of each system's largest response (the method's own worst is 4e-11, LU's 3e-10)."""
    rng = np.random.default_rng(24)
    f = np.geomspace(0.05, 500.0, 120)
    for n in (1, 2, 5, 12, 13, 30):
        A = rng.standard_normal((n, n)) * 20.0
        A -= (np.max(np.linalg.eigvals(A).real) + 1.0) * np.eye(n)
        S = control.ss(A, rng.standard_normal((n, 2)), rng.standard_normal((3, n)), rng.standard_normal((3, 2)))
        for sys_ in (S, control.c2d(S, 1 / 1024)):
            s = 2j * np.pi * f if sys_.dt in (0, None) else np.exp(2j * np.pi * f * sys_.dt)
            ref = np.asarray(sys_(s)).reshape(3, 2, -1)
            H = frequency_response(sys_, f)
            assert np.max(np.abs(H - ref)) <= 1e-9 * np.max(np.abs(ref)), (n, sys_.dt)


def test_modal_summary(examples):
    s = modal_summary(load_system(examples / "frame_eq6_17.toml"))
    assert s.stable and s.order == 4
    assert s.dc_gain[0, 0] == pytest.approx(4.52e9 / 4.93e9, rel=1e-12)
    integ = modal_summary(control.tf([1.0], [1.0, 0.0]))
    assert not integ.stable and np.isinf(integ.dc_gain[0, 0])


def test_bad_band():
    with pytest.raises(InputError, match="band"):
        equivalent_delay(control.tf([1], [1, 1]), (5, 1))
