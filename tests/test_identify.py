"""Identification (seed Secs. 4.2, 6.3, 8.1, 8.2, 9.1): FRF, rational fits, ERA, updating, Bouc-Wen.

Synthetic records are exact: band-limited periodic noise through the
continuous plant (rths_design.identify.excitation), 2% white output noise,
seeded, so a fit error is the fitter's, not a discretization artefact.
"""

import re

import control
import numpy as np
import pytest
import scipy.linalg

from rths_design.cli import main
from rths_design.exceptions import FileFormatError, InputError
from rths_design.identify import (
    condense_static,
    era,
    estimate_frf,
    fit_bouc_wen,
    fit_frf,
    fit_rational,
    frf_from_experiments,
    mac,
    markov_from_frf,
    modal_frequencies,
    sine_tests,
    update_stiffness,
    white_noise_test,
)
from rths_design.io import load_system, read_system_file
from rths_design.io.records import read_record, write_record
from rths_design.lti import frequency_response
from rths_design.plants import TABLE_9_1
from rths_design.rths.partition import EQ_8_9_LB_PER_IN, rayleigh

BAND = np.linspace(1.0, 50.0, 200)


@pytest.fixture(scope="module")
def spring(examples):
    return load_system(examples / "spring_eq6_14.toml")


def _frf_error(fit, G, f, delay=0.0):
    true = frequency_response(G, f) * np.exp(-2j * np.pi * f * delay)
    return np.max(np.abs(fit.response(f) / true - 1), axis=2)


@pytest.mark.parametrize("delay", [0.0, 2e-3])
def test_white_noise_fit_eq_6_14(spring, delay):
    """Issue figure: 60 s at 1024 Hz, 0-100 Hz, 2% noise: poles within 1%, FRF error < 1% over
    1-50 Hz; a hidden 2 ms input delay recovered within 0.1 ms."""
    rec = white_noise_test(spring, duration=60.0, delay_s=delay, seed=3)
    frf = estimate_frf(rec.commands()[0], rec.measured(), rec.fs)
    fit = fit_frf(frf, 4, band_hz=(1.0, 50.0), delay_max_s=5e-3 if delay else 0.0)
    true = np.sort_complex(spring.poles())
    got = np.sort_complex(fit.G.poles())
    assert np.max(np.abs(got - true) / np.abs(true)) < 0.01
    assert _frf_error(fit, spring, BAND, delay).max() < 0.01
    assert abs(fit.delay_s - delay) < 1e-4
    assert 0.3 < fit.chi2_dof < 3.0                   # residuals at the noise level


def test_eq_8_4_from_two_single_input_experiments(examples):
    """Issue figure: every entry within 3% over 1-40 Hz (5% for G21, which has the zero)."""
    G = load_system(examples / "two_floor_eq8_4.toml")
    recs = [white_noise_test(G, actuator=j, seed=10 + j) for j in range(2)]
    frf = frf_from_experiments(recs)
    fit = fit_frf(frf, 4, np.array([[0, 0], [1, 0]]), band_hz=(1.0, 40.0))
    err = _frf_error(fit, G, np.linspace(1.0, 40.0, 200))
    assert err[0, 0] < 0.03 and err[0, 1] < 0.03 and err[1, 1] < 0.03 and err[1, 0] < 0.05
    common = fit_frf(frf, 8, 5, band_hz=(1.0, 40.0), common_denominator=True)
    assert common.G.ninputs == 2 and np.all(common.G.poles().real < 0)


def test_simultaneous_inputs_and_correlation_check(examples):
    G = load_system(examples / "two_floor_eq8_4.toml")
    from rths_design.identify import band_limited_noise, periodic_response
    u = np.vstack([band_limited_noise(1024.0, 40.0, (0, 100), 0.05, seed=s) for s in (1, 2)])
    y = periodic_response(G, u, 1024.0)
    frf = estimate_frf(u, y, 1024.0)
    k = (frf.f_hz > 1) & (frf.f_hz < 40)
    true = frequency_response(G, frf.f_hz[k])
    assert np.max(np.abs(frf.H[..., k] - true) / np.abs(true)) < 0.05
    with pytest.raises(InputError, match="correlated"):
        estimate_frf(np.vstack([u[0], 2 * u[0]]), y, 1024.0)


def test_era_two_floor_frame():
    """Issue figure: ERA on free vibration of the frame (eq. 8.9, frame masses of Sec. 8.3):
    frequencies within 0.5%, MAC > 0.99 against the true modes."""
    K = np.asarray(EQ_8_9_LB_PER_IN)
    M = np.diag([0.18, 0.16])
    C = rayleigh(M, K, (0.01, 0.01))
    f_true, V = modal_frequencies(M, K)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    dt = 1 / 2048
    Ad = scipy.linalg.expm(A * dt)
    x = np.array([0.01, 0.02, 0.0, 0.0])
    Y = []
    rng = np.random.default_rng(0)
    for _ in range(800):
        Y.append(x[:2].copy())
        x = Ad @ x
    Y = np.array(Y)
    Y = Y + 0.001 * np.std(Y) * rng.standard_normal(Y.shape)
    r = era(Y, dt, order=4)
    assert np.allclose(r.frequencies_hz, f_true, rtol=0.005)
    assert all(mac(r.shapes[:, i], V[:, i]) > 0.99 for i in range(2))
    assert np.allclose(r.damping_ratios, 0.01, atol=0.002)


def test_eq_8_8_reproduces_eq_8_9():
    Ks = condense_static(10.64, 4.75)
    assert np.allclose(Ks, [[79.9, -49.7], [-49.7, 35.7]], rtol=0.01)


def test_eq_8_6_updating_recovers_the_stiffness():
    M = np.diag([0.18, 0.16])
    K = np.asarray(EQ_8_9_LB_PER_IN)
    f, V = modal_frequencies(M, K)
    Ku, obj = update_stiffness(M, f, V, 1.1 * K)
    assert obj < 1e-6 and np.allclose(Ku, K, rtol=1e-3)


def test_bouc_wen_table_9_1_recovered():
    """Issue figure: Table 9.1 simulates the 2.5 Hz, 0.2 in tests at 0-3 V; fitted from a start
    25% off (A held: it fixes the scale of z), force NRMSE < 2% at every voltage."""
    rng = np.random.default_rng(0)
    tests = sine_tests(TABLE_9_1, rng)
    start = TABLE_9_1.from_array(TABLE_9_1.as_array() * (1 + 0.25 * rng.uniform(-1, 1, 14)))
    start = start.with_(n=2.0, x0=0.0, A=TABLE_9_1.A)
    fit = fit_bouc_wen(tests, start)
    assert np.all(fit.nrmse < 0.02)
    for name in ("alpha_a", "alpha_b", "c0a", "c0b", "c1a", "c1b", "gamma", "beta", "eta"):
        assert getattr(fit.params, name) == pytest.approx(getattr(TABLE_9_1, name), rel=0.03)


def test_bad_data_gives_clear_errors(tmp_path, spring):
    rec = white_noise_test(spring, duration=4.0)
    p = tmp_path / "r.csv"
    write_record(p, rec.t, rec.columns)
    assert read_record(p).fs == 1024.0
    text = p.read_text().splitlines()
    for bad, match in [(text[:5], "at least 16"),
                       ([text[0]] + [text[1].replace(text[1].split(",")[1], "nan", 1)] + text[2:], "finite"),
                       ([text[0], text[2], text[1]] + text[3:], r"row 3, t\] time runs backwards"),
                       ([text[0]] + text[1:10] + text[11:], r"row 11, t\] .* 1 sample\(s\) dropped"),
                       (["t,x_c"] + [",".join(r.split(",")[:2]) for r in text[1:]], "x_m")]:
        p.write_text("\n".join(bad) + "\n")
        with pytest.raises(FileFormatError, match=match):
            read_record(p)
    with pytest.raises(InputError, match="constant"):
        estimate_frf(np.ones(4096), rec.measured()[0][:4096], 1024.0)
    frf = estimate_frf(rec.commands()[0], rec.measured(), 1024.0)
    with pytest.raises(InputError, match="too few|fewer than 3"):
        fit_frf(frf, 8, band_hz=(10.0, 12.0))


def test_identify_command(tmp_path, spring, capsys):
    """white_noise_test's records are exact periodic responses (no D/A hold): --hold none."""
    rec = white_noise_test(spring, duration=30.0, delay_s=1e-3, seed=5)
    data = tmp_path / "wn.csv"
    write_record(data, rec.t, rec.columns)
    out = tmp_path / "fit.toml"
    assert main(["identify", str(data), "--poles", "4", "--band", "1:50", "--delay", "4", "--hold", "none",
                 "--out", str(out), "--plot", str(tmp_path / "fit.png")]) == 0
    text = capsys.readouterr().out
    delay_ms = float(re.search(r"input delay ([0-9.]+) ms", text).group(1))
    assert abs(delay_ms - 1.0) < 0.1 and "chi-square" in text
    model = read_system_file(out).model
    assert model.delays[0] == pytest.approx(delay_ms * 1e-3, abs=1e-6)
    G = model.G
    assert np.max(np.abs(np.sort_complex(G.poles()) / np.sort_complex(spring.poles()) - 1)) < 0.02
    assert (tmp_path / "fit.png").stat().st_size > 10000
    assert main(["identify", str(data), "--poles", "40"]) == 2


def test_the_da_hold_is_divided_out_not_fitted(tmp_path, spring, capsys):
    """A record of a D/A-held command (scipy's lsim with the input held between samples, not the
    toolbox's discretization): by default identify divides the hold out and fits no delay (under
    0.05 ms of the 4 ms allowed) and eq. (6.14)'s poles to 1%; told there is no hold it finds the
    hold's half sample (0.49 ms at 1024 Hz, to 0.05 ms) instead. Every later stage puts the hold
    back, so the default keeps it from being counted twice."""
    import control
    import scipy.signal

    from rths_design.identify import band_limited_noise
    fs = 1024.0
    u = band_limited_noise(fs, 30.0, (0.0, 100.0), 0.05, seed=3)
    S = control.ss(spring)
    _, y, _ = scipy.signal.lsim((S.A, S.B, S.C, S.D), u, np.arange(u.size) / fs, interp=False)
    data = tmp_path / "held.csv"
    noise = 1e-6 * np.random.default_rng(4).standard_normal(u.size)
    write_record(data, np.arange(u.size) / fs, {"x_c": u, "x_m": y + noise})
    found = {}
    for hold in ("zoh", "none"):
        out = tmp_path / f"{hold}.toml"
        assert main(["identify", str(data), "--poles", "4", "--band", "1:50", "--delay", "4", "--hold", hold,
                     "--out", str(out)]) == 0
        found[hold] = float(re.search(r"input delay ([0-9.]+) ms", capsys.readouterr().out).group(1))
        if hold == "zoh":
            G = load_system(out)
            assert np.max(np.abs(np.sort_complex(G.poles()) / np.sort_complex(spring.poles()) - 1)) < 0.01
    assert found["zoh"] < 0.05 and abs(found["none"] - 0.5e3 / fs) < 0.05


def test_era_from_an_frf_by_inverse_fft(examples):
    """ERA from FRF-derived Markov parameters recovers eq. 6.17's poles (within 0.5%)."""
    import control

    from rths_design.lti import modal_summary
    G = load_system(examples / "frame_eq6_17.toml")
    f = np.arange(1, 1025) * 0.5
    Y, dt = markov_from_frf(f, frequency_response(G, f))
    r = era(Y[:400], dt, order=4)
    true = modal_summary(control.ss(G)).natural_frequencies_hz
    assert np.allclose(r.frequencies_hz, np.unique(np.round(true, 9)), rtol=0.005)


def test_fixed_dc_gain_and_band(spring):
    """A DC gain fixed by the user holds exactly (eq. 6.17's 0.917 is the seed's worry, Fig. 7.10)."""
    f = np.geomspace(1.0, 80.0, 150)
    H = frequency_response(spring, f)[0, 0]
    fit = fit_rational(f, H, 4, dc_gain=1.0, band_hz=(2.0, 60.0))
    assert abs(complex(fit.G(0)) - 1.0) < 1e-12
    assert fit.f_hz[0] >= 2.0 and fit.f_hz[-1] <= 60.0


@pytest.mark.parametrize("kind", ["delay", "dc", "two_entries_delay_dc", "two_entries"])
def test_refinement_jacobian_matches_finite_differences(monkeypatch, kind):
    """The nonlinear refinement's analytic Jacobian against scipy's central differences of its own residual.

    The reference is ``scipy.optimize._numdiff.approx_derivative`` (3-point),
    not code of ours; its truncation error is ``(w h)^2 / 6`` on the delay
    column (``w`` up to 628 rad/s, ``h`` about 6e-6 s: 3e-6 relative) and
    rounding about 1e-10 elsewhere, so 1e-5 of the largest entry is the bound.
    Checked at perturbed parameters (off the start, with an odd pole count).
    """
    import scipy.optimize
    from scipy.optimize._numdiff import approx_derivative

    checked = []
    real = scipy.optimize.least_squares

    def spy(fun, x0, jac=None, **kw):
        rng = np.random.default_rng(3)
        lb, ub = kw["bounds"]
        for _ in range(3):
            p = np.clip(x0 + 0.2 * rng.standard_normal(x0.size), lb, ub)
            Jn = approx_derivative(fun, p, method="3-point")
            checked.append(float(np.max(np.abs(jac(p) - Jn)) / np.max(np.abs(Jn))))
        return real(fun, x0, jac=jac, **kw)

    monkeypatch.setattr(scipy.optimize, "least_squares", spy)
    G = control.tf([2.59e9, 1e3], [1, 6.12e2, 2.82e5, 4.59e7, 2.60e9, 1e9])   # 5 poles: a first-order section
    f = np.geomspace(1.0, 100.0, 200)
    H = frequency_response(G, f)[0, 0] * np.exp(-2j * np.pi * f * 1e-3)
    two = np.vstack([H, 2 * H])
    args = {"delay": (H, 5, 1, {"delay_max_s": 2e-3}),
            "dc": (H, 5, 1, {"dc_gain": float(G.dcgain())}),
            "two_entries_delay_dc": (two, 4, 2, {"delay_max_s": 2e-3, "dc_gain": [1.0, 2.0]}),
            "two_entries": (two, 4, 2, {})}[kind]
    fit_rational(f, args[0], args[1], args[2], **args[3])
    assert len(checked) == 3 and max(checked) < 1e-5, checked
