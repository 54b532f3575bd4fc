"""Compensators and MRAC on one step interface (seed Ch. 1, 5, 6; Tables 6.1-6.3).

Tracking: the seed's chirp (0.3 in, 0-10 Hz; 20 s here), the identified plant
driven through a zero-order hold at the loop rate (seed-numbers.md), E_T of
eq. (6.15).
"""

import itertools

import control
import numpy as np
import pytest

from rths_design.cli import main
from rths_design.compensators import (
    AdaptiveInverseCompensator,
    AhmadizadehDelayEstimation,
    DarbyDelayEstimation,
    DiscreteFeedforward,
    FirstOrderMRAC,
    GeneralizedMRAC,
    HoriuchiKonno,
    InverseCompensator,
    LinearController,
    MinimalControlSynthesis,
    PolynomialExtrapolation,
    ideal_parameters,
)
from rths_design.design import tune
from rths_design.exceptions import SimulationDiverged
from rths_design.io import load_controller, load_system
from rths_design.lti import tracking_loop
from rths_design.plants import kp_family
from rths_design.signals import chirp
from rths_design.simulate import simulate_tracking
from rths_design.synthesis import loopshape, zoh
from rths_design.synthesis.compensators import model_based_compensator, no_compensation


@pytest.fixture(scope="module")
def plants(examples):
    return load_system(examples / "spring_eq6_14.toml"), load_system(examples / "frame_eq6_17.toml")


@pytest.fixture(scope="module")
def chirp1024():
    return chirp(fs=1024.0)


def test_mrac_initial_parameters_eqs_5_24_5_25():
    """Seed Sec. 5.3: k(0) = 171.85, theta1(0) = -2.13e3, theta2(0) = 1.97e3, theta0(0) = -138.58.

    From the printed (rounded) coefficients we get 171.53, -2138, 1976.9, -138.31. The printed
    values lie inside the range the formulas take over the rounding intervals of the printed
    coefficients (half a unit in their last digit), which is the tolerance we can justify.
    """
    got = ideal_parameters()
    assert np.allclose(got, [171.53, -2138.0, 1976.91, -138.31], atol=0.01)
    seed = np.array([171.85, -2.13e3, 1.97e3, -138.58])
    halves = [(1.44e4, 50), (2.22e2, 0.5), (1.44e4, 50), (2.47e6, 5e3), (2.36e3, 5), (2.47e6, 5e3)]
    corners = np.array([ideal_parameters(v[:3], v[3:], 5.0) for v in
                        itertools.product(*[(c - h, c + h) for c, h in halves])])
    seed_rounded = np.array([171.85, -2.13e3, 1.97e3, -138.58])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    # the printed thetas carry 3 digits: compare them at that precision
    assert np.all(seed_rounded >= lo - np.abs(seed) * 5e-3) and np.all(seed_rounded <= hi + np.abs(seed) * 5e-3)


def test_chirp_tracking_errors_tables_6_1_6_3(plants, chirp1024):
    """seed-numbers.md: PID 58.0 +/- 1.5 (eq. 6.14, 5120 Hz), 44.3 +/- 1.5 (eq. 6.17, 1024 Hz);
    inverse alpha 18 on eq. 6.14 about 19.2, alpha 15 on eq. 6.17 about 7.9 (lab 7.70).
    Measured: 58.9, 44.9, 19.4 and 7.47 (below both the seed's simulation and its lab)."""
    spring, frame = plants
    t5, x5 = chirp(fs=5120.0)
    assert abs(simulate_tracking(spring, LinearController(no_compensation(5120.0)), t5, x5).e_t - 58.0) < 1.5
    t, xd = chirp1024
    assert abs(simulate_tracking(frame, LinearController(no_compensation()), t, xd).e_t - 44.3) < 1.5
    assert abs(simulate_tracking(spring, InverseCompensator(18), t, xd).e_t - 19.2) < 0.5
    assert 7.0 < simulate_tracking(frame, InverseCompensator(15), t, xd).e_t < 7.9


def test_step_interface_matches_the_linear_loop(plants, chirp1024):
    """Both back ends of simulate_tracking (the assembled loop and the tick loop stepping the
    controller) equal python-control's forced response of the same closed loop (ZOH plant,
    discrete controller) to 1e-9."""
    _, frame = plants
    t, xd = chirp1024
    K = model_based_compensator(frame, 17)
    ref = control.forced_response(tracking_loop(zoh(frame, 1024.0), K), t, xd).outputs
    for backend in ("linear", "tick"):
        r = simulate_tracking(frame, LinearController(K), t, xd, backend=backend)
        assert r.backend == backend
        assert np.max(np.abs(r.x_m - ref)) <= 1e-9 * np.max(np.abs(xd))
    assert np.allclose(InverseCompensator(15).linear.D, [[15.0, 0.0]])


def test_ranking_table_6_1(plants):
    """Seed Table 6.1's ranking in simulation: PID >> MRAC and inverse > model-based and H-inf.
    Measured on eq. 6.14: PID 58.9, MRAC 20.8 (lab 20.26), inverse 19.4, MB 5.8, H-inf 2.5."""
    spring, _ = plants
    t5, x5 = chirp(fs=5120.0)
    pid = simulate_tracking(spring, LinearController(no_compensation(5120.0)), t5, x5).e_t
    mrac = GeneralizedMRAC(5120.0, gamma=100.0)
    e_mrac = simulate_tracking(spring, mrac, t5, x5).e_t
    t, xd = chirp(fs=1024.0)
    inv = simulate_tracking(spring, InverseCompensator(18), t, xd).e_t
    mb = simulate_tracking(spring, LinearController(model_based_compensator(spring, 16)), t, xd).e_t
    hinf = simulate_tracking(spring, LinearController(loopshape(spring).discrete), t, xd).e_t
    assert pid > 2.5 * max(e_mrac, inv)
    assert min(e_mrac, inv) > max(mb, hinf)
    assert abs(e_mrac - 20.26) < 1.5
    # bounded, with its parameters moving slowly (not converged: 171.5 -> 176 in 20 s)
    assert np.all(np.isfinite(mrac.history["k"])) and abs(mrac.history["k"][-1] / 171.53 - 1) < 0.05


@pytest.mark.slow          # 24 s of tick-loop tuning; the ch6_tracking study runs the tuning by default
def test_chirp_optimal_alphas_figs_6_4_6_8(plants, chirp1024):
    """Inverse: optimum 19 on the spring (15-20) and 15 on the frame (12-17). Model-based: E_T
    falls monotonically over 10-25 (no interior optimum in a noise-free simulation: the
    seed's optima 16/17 come from effects the identified model lacks)."""
    spring, frame = plants
    t, xd = chirp1024
    c = tune(spring, lambda a: InverseCompensator(a), range(10, 26), t, xd)
    assert 15 <= c.best <= 20
    c = tune(frame, lambda a: InverseCompensator(a), range(8, 22), t, xd)
    assert 12 <= c.best <= 17
    mb = tune(frame, lambda a: LinearController(model_based_compensator(frame, a)), [10, 15, 20, 25], t, xd)
    assert np.all(np.diff(mb.e_t) < 0)


def test_inner_loop_gain_sweep_table_6_2(plants, chirp1024):
    """Kp 5..9 around 7 without redesign (the eq. 4.6 structure gives the family).

    Model-based grows by 4.2x at Kp 5 (needed > 3x). The seed-setting H-inf grows by 3.06x at
    Kp 5 (needed < 2.5x) and is unstable at Kp 8: it has little margin (b(G, H Fs) = 0.049 on
    eq. 6.14). The same design with Fs at 70 Hz grows by 1.82x and is stable to Kp 9."""
    spring, _ = plants
    t, xd = chirp1024

    def et(K, kp):
        return simulate_tracking(kp_family(spring, kp, 7.0), LinearController(K), t, xd).e_t

    mb = model_based_compensator(spring, 16)
    assert et(mb, 5.0) / et(mb, 7.0) > 3.0
    def rho(K, kp):
        return np.max(np.abs(tracking_loop(zoh(kp_family(spring, kp, 7.0), 1024.0), K).poles()))

    seed = loopshape(spring).discrete
    assert et(seed, 5.0) / et(seed, 7.0) > 2.5
    assert rho(seed, 8.0) > 1.0 and et(seed, 8.0) > 1000.0          # growing: E_T 1.5e4 %
    robust = loopshape(spring, filter_cutoff_hz=70.0).discrete
    assert et(robust, 5.0) / et(robust, 7.0) < 2.5
    assert rho(robust, 9.0) < 1.0


def test_first_order_mrac_converges_eq_5_13():
    """First-order plant 60/(s+30), reference 100/(s+100): the parameters reach eq. 5.13's
    ideal a_r* = 5/3 and a_y* = -7/6 within 2% (measured 0.9% and 1.2% in 30 s at 4096 Hz)."""
    fs = 4096.0
    t = np.arange(int(30 * fs)) / fs
    r = np.sin(2 * np.pi * 0.5 * t) + 0.5 * np.sin(2 * np.pi * 2.3 * t)
    c = FirstOrderMRAC(100.0, 100.0, 2000.0, fs)
    simulate_tracking(control.tf([60.0], [1.0, 30.0]), c, t, r)
    assert abs(c.history["a_r"][-1] / (100 / 60) - 1) < 0.02
    assert abs(c.history["a_y"][-1] / (-70 / 60) - 1) < 0.02


@pytest.mark.parametrize("make, limit", [
    (lambda: PolynomialExtrapolation(0.0125, 2), 12.0),
    (lambda: HoriuchiKonno(0.0125), 12.0),
    (lambda: DiscreteFeedforward(0.5), 30.0),
    (lambda: DarbyDelayEstimation(), 12.0),
    (lambda: AhmadizadehDelayEstimation(), 13.0),
    (lambda: AdaptiveInverseCompensator(5), 10.0),
    (lambda: MinimalControlSynthesis(), 30.0),
])
def test_classic_compensators_beat_the_inner_loop_alone(plants, chirp1024, make, limit):
    """Each Sec. 1.2 compensator improves on PID's 44.9% on eq. 6.17 (measured: poly 10.5,
    Horiuchi-Konno 9.9, DFC 27.3, Darby 10.2, Ahmadizadeh 11.8, adaptive inverse 9.2, MCS 26.4)."""
    _, frame = plants
    t, xd = chirp1024
    c = make()
    assert simulate_tracking(frame, c, t, xd).e_t < limit


def test_delay_estimators_find_the_plant_delay(plants, chirp1024):
    """Darby (eq. 1.3) and Ahmadizadeh (eq. 1.4) settle near eq. 6.17's 12.5 ms equivalent delay."""
    _, frame = plants
    t, xd = chirp1024
    for c in (DarbyDelayEstimation(), AhmadizadehDelayEstimation()):
        simulate_tracking(frame, c, t, xd)
        assert 0.010 < np.mean(c.history["delay_s"][-2000:]) < 0.014


def test_diverging_tracking_says_when(plants, chirp1024):
    _, frame = plants
    t, xd = chirp1024
    with pytest.raises(SimulationDiverged, match="unstable at t ="):
        simulate_tracking(frame, DiscreteFeedforward(1.0), t, xd)


def test_design_exports_the_linear_compensators(examples, tmp_path, capsys):
    for method, extra in (("inverse", ["--alpha", "15"]), ("model-based", ["--alpha", "17"]), ("none", [])):
        out = tmp_path / f"{method}.json"
        assert main(["design", str(examples / "frame_eq6_17.toml"), "--method", method, "--out", str(out),
                     *extra]) == 0
        K = load_controller(out)
        assert K.dt == 1 / 1024 and K.ninputs == 2
    assert "E_T 7.47%" in capsys.readouterr().out.split("model-based")[0]
    assert main(["design", str(examples / "frame_eq6_17.toml"), "--method", "inverse",
                 "--out", str(tmp_path / "x.json")]) == 2


def test_polynomial_extrapolation_linear_form_and_exactness():
    """Eq. 1.1's weights extrapolate a cubic exactly; its FIR form runs identically."""
    c = PolynomialExtrapolation(0.01, 3, 1024.0)
    t = np.arange(50) / 1024.0
    x = 2 + 3 * t - 5 * t ** 2 + 7 * t ** 3
    out = [c.step(v, 0.0) for v in x]
    tp = t + 0.01
    assert np.allclose(out[3:], (2 + 3 * tp - 5 * tp ** 2 + 7 * tp ** 3)[3:], atol=1e-9)
    lin = LinearController(c.linear)
    assert np.allclose([lin.step(v, 0.0) for v in x], out, atol=1e-12)


def test_noise_on_an_x_m_the_controller_ignores_takes_the_linear_back_end():
    """An open-loop command (``excite``'s pass-through) never reads x_m: the linear back end adds
    the tick loop's seeded noise, so both back ends give the same record to rounding, and the
    fast one is taken (a 250 s excite of the two-floor frame took over 10 s in the tick loop)."""
    from pathlib import Path

    G = load_system(Path(__file__).resolve().parents[1] / "examples" / "two_floor_eq8_4.toml")
    t = np.arange(4096) / 1024.0
    xd = np.vstack([0.05 * np.sin(2 * np.pi * 3 * t), 0.02 * np.sin(2 * np.pi * 5 * t)])
    open_loop = control.ss([], [], [], np.hstack([np.eye(2), np.zeros((2, 2))]), 1 / 1024.0)
    fast = simulate_tracking(G, open_loop, t, xd, noise_xm=2e-5, seed=4)
    slow = simulate_tracking(G, open_loop, t, xd, noise_xm=2e-5, seed=4, backend="tick")
    assert fast.backend == "linear" and slow.backend == "tick"
    assert np.max(np.abs(fast.x_m - slow.x_m)) < 1e-9 * np.max(np.abs(slow.x_m))
    closed = control.ss([], [], [], np.hstack([np.eye(2), -0.1 * np.eye(2)]), 1 / 1024.0)
    assert simulate_tracking(G, closed, t, xd, noise_xm=2e-5, seed=4).backend == "tick"
