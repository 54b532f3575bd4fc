"""Uncertainty sets (seed Sec. 4.2, eqs. 4.7-4.8): Monte Carlo, PDC, weights, covering, robustness."""

import json
from concurrent.futures import ProcessPoolExecutor

import control
import numpy as np
import pytest

from rths_design.cli import main
from rths_design.design import controller_over_set
from rths_design.exceptions import ParameterError
from rths_design.lti import frequency_response, tracking_loop
from rths_design.plants import TABLE_4_1
from rths_design.synthesis import loopshape, zoh
from rths_design.uncertainty import (
    cover,
    makeweight,
    multiplicative_bounds,
    performance_degradation_curve,
    random_realizations,
    realize,
    relative_deviation,
    sample_factors,
    step_responses,
)

BOUNDS = np.round(np.arange(0.0, 2.01, 0.1), 2)


@pytest.fixture(scope="module")
def pdcs():
    return {p: performance_degradation_curve(TABLE_4_1, p, BOUNDS, samples=500, seed=3)
            for p in ("Kp", "m", "k")}


def test_pdc_seed_sec_4_2(pdcs):
    """seed-numbers.md: Kp unstable between 1.0 and 1.5; mass stable at 1.5 (peak near 30) and
    unstable by 2.0; stiffness within 10% of the nominal peak (about 1.37) up to b = 2."""
    kp, m, k = pdcs["Kp"], pdcs["m"], pdcs["k"]
    assert 1.0 < kp.unstable_from <= 1.5
    at = dict(zip(BOUNDS.tolist(), m.msg))
    assert np.isfinite(at[1.5]) and 20 < at[1.5] < 45 and m.unstable_from <= 2.0
    assert k.unstable_from is None and np.max(k.msg) < 1.1 * k.nominal_peak
    assert abs(k.nominal_peak - 1.37) < 0.01
    for r in pdcs.values():                        # nested sets: never decreasing
        finite = r.msg[np.isfinite(r.msg)]
        assert np.all(np.diff(finite) >= 0) and r.msg[0] == pytest.approx(r.nominal_peak)


def test_pdc_is_deterministic_and_executor_independent():
    a = performance_degradation_curve(TABLE_4_1, ("m", "Kp"), [0.2, 0.6], samples=3000, seed=11, chunk=700)
    b = performance_degradation_curve(TABLE_4_1, ("m", "Kp"), [0.2, 0.6], samples=3000, seed=11, chunk=700)
    with ProcessPoolExecutor(max_workers=2) as ex:
        c = performance_degradation_curve(TABLE_4_1, ("m", "Kp"), [0.2, 0.6], samples=3000, seed=11,
                                          chunk=700, executor=ex)
    assert np.array_equal(a.msg, b.msg) and np.array_equal(a.msg, c.msg)
    assert np.array_equal(a.worst_factors, c.worst_factors)
    d = performance_degradation_curve(TABLE_4_1, ("m", "Kp"), [0.2, 0.6], samples=3000, seed=12, chunk=700)
    assert not np.array_equal(a.worst_factors, d.worst_factors)


def test_vectorized_realizations_match_python_control():
    rng = np.random.default_rng(5)
    r = realize(TABLE_4_1, ("m", "k", "Kp"), sample_factors(rng, 6, 3, 0.9))
    f = np.geomspace(0.5, 300, 50)
    H = r.frequency_response(f)
    for i in range(len(r)):
        p = TABLE_4_1.parameters()
        for j, n in enumerate(r.names):
            p[n] *= r.factors[i, j]
        G = TABLE_4_1.with_parameters(**p).transfer_function()
        assert np.allclose(H[i], frequency_response(G, f)[0, 0], rtol=1e-12)
        assert r.stable()[i] == bool(np.all(G.poles().real < 0))
    assert np.allclose(r.magnitude(f), np.abs(H), rtol=1e-12)
    t = np.arange(0, 0.1, 1 / 2048)
    y = step_responses(r, t)
    for i in (0, 3):
        ref = control.step_response(r.system(i), T=t).outputs
        assert np.allclose(y[i], ref, atol=1e-9)


def test_makeweight_seed_example():
    """Seed Sec. 4.2: |B(0)| = 0.01, |B(j 2 pi 100)| = 1, |B(inf)| = 1.5."""
    for order in (1, 2, 3):
        B = makeweight(0.01, 100.0, 1.5, order)
        mags = [abs(complex(B(x))) for x in (0.0, 2j * np.pi * 100, 1e12j)]
        assert mags[0] == pytest.approx(0.01, rel=1e-9)
        assert mags[1] == pytest.approx(1.0, rel=0.01)
        assert mags[2] == pytest.approx(1.5, rel=1e-6)
        assert np.all(B.poles().real < 0) and np.all(B.zeros().real < 0)
    with pytest.raises(ParameterError, match="cross 1"):
        makeweight(0.5, 100.0, 0.8)


def test_multiplicative_bounds_and_realizations():
    G = TABLE_4_1.transfer_function()
    B = makeweight(0.01, 100.0, 1.5)
    f = np.geomspace(0.5, 500, 80)
    g, up, low = multiplicative_bounds(G, B, f)
    b = np.abs(frequency_response(B, f)[0, 0])
    assert np.allclose(np.abs(up - low), 2 * np.abs(g) * b)
    reals = random_realizations(G, B, 20, seed=4)
    assert reals[0].num[0][0].tolist() == random_realizations(G, B, 20, seed=4)[0].num[0][0].tolist()
    for R in reals:
        assert np.all(control.ss(R).poles().real < 0)
        mag = np.abs(frequency_response(R, f)[0, 0])
        assert np.all(mag <= np.abs(g) * (1 + b) * (1 + 1e-9))
        assert np.all(mag >= np.abs(g) * np.maximum(1 - b, 0) * (1 - 1e-9) - 1e-12)


def test_covering_weight_for_200_kp_realizations():
    """Issue figure: covers every sample at every grid frequency, within 3 dB of the envelope
    (the tightest possible bound) over the band. Measured: 1.7 dB with order 3."""
    rng = np.random.default_rng(0)
    r = realize(TABLE_4_1, "Kp", sample_factors(rng, 200, 1, 0.5))
    f = np.geomspace(0.1, 200, 200)
    nominal = realize(TABLE_4_1, "Kp", np.ones((1, 1))).frequency_response(f)[0]
    samples = r.frequency_response(f)
    env = relative_deviation(nominal, samples)
    cw = cover(f, env, order=3)
    W = np.abs(frequency_response(cw.W, f)[0, 0])
    dev = np.abs(samples / nominal[None, :] - 1)
    assert np.all(W[None, :] >= dev * (1 - 1e-12))
    assert cw.excess_db < 3.0
    assert np.all(cw.W.poles().real < 0) and np.all(cw.W.zeros().real < 0)


def test_controller_over_a_kp_set_matches_one_by_one():
    K = loopshape(TABLE_4_1.transfer_function()).discrete
    rng = np.random.default_rng(2)
    r = realize(TABLE_4_1, "Kp", sample_factors(rng, 8, 1, 0.3))
    s = controller_over_set(r, K)
    for i in range(len(r)):
        rho = np.max(np.abs(tracking_loop(zoh(r.system(i), 1024), K).poles()))
        assert s.spectral_radius[i] == pytest.approx(rho, rel=1e-8)
    assert s.fraction_stable == pytest.approx(np.mean(s.spectral_radius < 1))


def test_pdc_command(examples, tmp_path, capsys):
    out = tmp_path / "p.json"
    assert main(["pdc", str(examples / "actuator_table4_1.toml"), "--param", "Kp", "--max-bound", "1.5",
                 "--steps", "3", "--samples", "200", "--json", str(out), "--plot", str(tmp_path / "p.png")]) == 0
    rec = json.loads(out.read_text())
    assert set(rec) == {"param", "bounds", "msg", "unstable", "unstable_from"}
    assert rec["param"] == "Kp" and rec["bounds"] == [0.0, 0.5, 1.0, 1.5]
    assert rec["unstable"] == [False, False, False, True] and rec["msg"][-1] is None
    assert rec["unstable_from"] == 1.5
    assert main(["pdc", str(examples / "frame_eq6_17.toml"), "--param", "Kp"]) == 2
    assert "[actuator]" in capsys.readouterr().err
    assert main(["pdc", str(examples / "actuator_table4_1.toml"), "--param", "mass"]) == 2


def test_worst_case_rths_limit_over_a_set():
    """The prediction over a set: each realization's sampled RTHS limit equals a direct sweep."""
    from rths_design.design import rths_limits_over_set
    from rths_design.rths import stability_sweep
    K = loopshape(TABLE_4_1.transfer_function(), filter_cutoff_hz=90.0, bandwidth_hz=100.0).discrete
    r = realize(TABLE_4_1, "Kp", np.array([[0.9], [1.0]]))
    sweep = np.arange(1.0, 30.0, 2.0)
    limits = rths_limits_over_set(r, K, sweep)
    direct = [stability_sweep(r.system(i), K, sweep).limit for i in range(len(r))]
    assert limits.tolist() == direct == [25.0, 29.0]       # Kp -10% lowers the limit
