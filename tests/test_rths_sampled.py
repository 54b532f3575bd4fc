"""The sampled-data RTHS loop (rths_design.rths.sampled) and the loop-shaping issue's RTHS figure.

Partition: the seed's worst case, Table 7.1 (Me = 8.55e-2 lb-s^2/in, Ke = 8.6e3
lb/in, Ce = 5.42 lb-s/in, Kn = 0.01 Ke, 2% total damping); timing convention in
the module docstring.
"""

import control
import numpy as np
import pytest

from rths_design.exceptions import ParameterError
from rths_design.io import load_system
from rths_design.rths import Partition, cr_parameters, sampled_rths_loop, sampled_stability
from rths_design.synthesis import loopshape, zoh

SWEEP = np.arange(1.0, 45.0, 0.5)


@pytest.fixture(scope="module")
def frame(examples):
    return load_system(examples / "frame_eq6_17.toml")


def test_table_7_1_partition():
    p = Partition.table_7_1(25.0)
    v = {k: float(getattr(p, k)[0, 0]) for k in ("Mn", "Cn", "Kn", "Mt", "Ct", "Kt")}
    assert v["Kn"] == pytest.approx(86.0) and v["Kt"] == pytest.approx(8686.0)
    assert v["Mt"] == pytest.approx(8686.0 / (2 * np.pi * 25) ** 2)
    assert v["Mn"] == pytest.approx(v["Mt"] - 8.55e-2) and v["Cn"] == pytest.approx(v["Ct"] - 5.42)
    assert p.damping_ratios[0] == pytest.approx(0.02) and p.frequencies_hz[0] == pytest.approx(25.0)
    with pytest.raises(ParameterError, match="below the specimen mass"):
        Partition.table_7_1(60.0)


def test_cr_constant_eq_2_7():
    assert cr_parameters(1.0, 0.0, 0.0, 0.01)[0, 0] == 1.0
    assert cr_parameters(2.0, 3.0, 400.0, 0.01)[0, 0] == pytest.approx(8.0 / (8.0 + 0.06 + 0.04))
    M, C, K = np.diag([1.0, 2.0]), np.eye(2), np.array([[300.0, -100.0], [-100.0, 200.0]])
    a = cr_parameters(M, C, K, 0.01)
    assert np.allclose((4 * M + 0.02 * C + 1e-4 * K) @ a, 4 * M)


def _step_by_step(p, G, K, ag, fs):
    """An independent, literal implementation of the module docstring's steps (SDOF, CR)."""
    T = 1 / fs
    P = control.ss(G)
    Pz = zoh(G, fs)
    p = type("P", (), {k: float(getattr(p, k)[0, 0]) for k in ("Mn", "Cn", "Kn", "Me", "Ce", "Ke", "Mt")})
    alpha = cr_parameters(p.Mn, p.Cn, p.Kn, T)[0, 0]
    xp = np.zeros(P.nstates)
    xk = np.zeros(K.nstates)
    u_prev = x = v = 0.0
    out = []
    for a_g in ag:
        xm = (P.C @ xp).item()
        dxp = P.A @ xp + P.B[:, 0] * u_prev
        fm = p.Ke * xm + p.Ce * (P.C @ dxp).item() + p.Me * (P.C @ P.A @ dxp).item()
        a = (-p.Mt * a_g - fm - p.Cn * v - p.Kn * x) / p.Mn
        xn, vn = x + T * v + alpha * T * T * a, v + alpha * T * a
        xc = (K.C @ xk).item() + K.D[0, 0] * xn + K.D[0, 1] * xm
        xk = K.A @ xk + K.B[:, 0] * xn + K.B[:, 1] * xm
        xp = Pz.A @ xp + Pz.B[:, 0] * xc
        u_prev = xc
        out.append((xn, xm, xc, fm))
        x, v = xn, vn
    return np.array(out).T


def test_loop_matrix_matches_a_literal_time_stepping(frame):
    d = loopshape(frame, filter_cutoff_hz=90.0, bandwidth_hz=100.0)
    p = Partition.table_7_1(5.0)
    rng = np.random.default_rng(3)
    ag = rng.standard_normal(400) * 10.0
    loop = sampled_rths_loop(p, frame, d.discrete, 1024.0)
    y = control.forced_response(loop, np.arange(400) / 1024, ag[None, :]).outputs
    ref = _step_by_step(p, frame, d.discrete, ag, 1024.0)
    assert np.max(np.abs(y - ref)) <= 1e-9 * np.max(np.abs(ref))


def test_no_outer_loop_is_unstable_at_1_hz(frame):
    """Seed Sec. 7.1: with the inner loop alone (12.5 ms delay) RTHS fails already at 1 Hz."""
    K = control.ss([], [], [], [[1.0, 0.0]], 1 / 1024)
    assert not sampled_stability(frame, K, [1.0]).stable[0]


def test_rths_stability_25_hz_with_the_retuned_loop_shape(frame):
    """Issue figure: the exported controller keeps the sampled loop stable 1-25 Hz.

    Measured: with Fs at 90 Hz and the eq. (6.16) family at f_b = 100 Hz the
    whole Table 7.1 range this partition allows (to 44.5 Hz; M_t > M_e needs
    f < 50.7 Hz) is stable, while tracking stays within 0.98-1.02 and 2.1 deg
    of lag to 10 Hz.
    """
    d = loopshape(frame, filter_cutoff_hz=90.0, bandwidth_hz=100.0)
    res = sampled_stability(frame, d.discrete, SWEEP)
    assert res.stable.all() and res.limit == SWEEP[-1]
    T = d.closed_loop(np.linspace(0.01, 10, 200))[0, 0]
    assert 0.95 <= np.abs(T).min() and np.abs(T).max() <= 1.05
    assert -np.degrees(np.angle(T)).min() < 3.0


def test_rths_stability_limit_of_the_seed_configuration(frame):
    """The seed's own settings (eq. 6.16, Fs at 50 Hz) reach 16 Hz, not the lab's 25 Hz.

    What limits it: the 50 Hz filter in the feedback path leaves an artificial
    mode near 35 Hz (seed Figs. 7.4, 8.4) that raises |x_m/x_d| to 1.45 at
    20 Hz and 2.06 at 25 Hz; the specimen stiffness then looks 1.5-2 times
    stiffer, the hybrid mode moves up toward 35 Hz where the loop lags, and
    the Ke-term of eq. (3.4) becomes negative damping. This is a regression
    bound on that finding (the sweep step is 0.5 Hz).
    """
    res = sampled_stability(frame, loopshape(frame).discrete, SWEEP)
    assert 15.0 <= res.limit <= 17.0 and res.first_unstable - res.limit < 0.01
    assert not res.stable[SWEEP >= 18.0].any()


def test_bad_arguments(frame):
    p = Partition.table_7_1(5.0)
    Kc = control.ss([], [], [], [[1.0, 0.0]])
    with pytest.raises(ParameterError, match="discrete"):
        sampled_rths_loop(p, frame, Kc)
    with pytest.raises(ParameterError, match="512"):
        sampled_rths_loop(p, frame, control.ss([], [], [], [[1.0, 0.0]], 1 / 512))
    with pytest.raises(ParameterError, match="strictly proper"):
        sampled_rths_loop(p, control.tf([1, 1], [1, 2]), control.ss([], [], [], [[1.0, 0.0]], 1 / 1024))
