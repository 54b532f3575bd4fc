"""RTHS-aware robust design (rths_design.design, uncertainty.plant_set, design --optimize)."""

import json
import math

import control
import numpy as np
import pytest

from rths_design.cli import main
from rths_design.design import (
    KNOBS,
    SEED_SETTINGS,
    DesignConstraints,
    Knob,
    RobustDesignProblem,
    Scenario,
    chirp_tracking_error,
    evaluate,
    hf_command_gain,
    optimize_design,
    rths_problem,
)
from rths_design.exceptions import FileFormatError, ParameterError
from rths_design.io import load_controller, load_system, read_uncertainty
from rths_design.plants import KpFamily
from rths_design.rths import (
    Partition,
    PartitionFamily,
    SampledLoop,
    sampled_rths_loop,
    spectral_radius,
    stability_limit,
    stability_sweep,
)
from rths_design.synthesis import butterworth, loopshape, lowpass2, target_loop
from rths_design.uncertainty.plant_set import kp_set

FREQS = np.arange(1.0, 51.0, 1.0)


@pytest.fixture(scope="module")
def G(examples):
    return load_system(examples / "frame_eq6_17.toml")


def test_sampled_loop_builder_is_the_loop(G):
    """The prepared builder gives the same matrix as the one-shot loop, for SDOF and MIMO partitions
    and with a delay line (it is the same code path; a refactoring slip would change rho)."""
    K = loopshape(G).discrete
    for f, d in ((3.0, 0), (20.0, 2)):
        p = Partition.table_7_1(f)
        a = SampledLoop(G, K, 1024.0, delay_samples=d).radius(p)
        b = spectral_radius(sampled_rths_loop(p, G, K, 1024.0, delay_samples=d))
        assert a == pytest.approx(b, abs=1e-14)


def test_stability_limit_is_the_sweeps_limit(G):
    """``stability_limit`` stops at the first unstable member: the same limit as the full sweep."""
    K = loopshape(G).discrete
    for d in (0, 1):
        full = stability_sweep(G, K, FREQS, delay_samples=d)
        assert stability_limit(G, K, FREQS, delay_samples=d) == (full.limit, full.first_unstable)


def test_lowpass2_at_butterworth_damping_is_the_butterworth():
    f = np.array([5.0, 50.0, 300.0])
    s = 2j * np.pi * f
    a = np.array([complex(lowpass2(50.0, 2 ** -0.5)(x)) for x in s])
    b = np.array([complex(butterworth(50.0)(x)) for x in s])
    assert np.max(np.abs(a - b)) < 1e-12
    with pytest.raises(ParameterError, match="filter_damping"):
        lowpass2(50.0, -1.0)


def test_target_loop_knobs_move_the_corners():
    Gd = target_loop(100.0, 2.0, 200.0)
    poles = sorted(np.abs(Gd.poles()) / (2 * np.pi))
    assert poles == pytest.approx([2.0, 200.0], rel=1e-12)
    # unit-gain frequency of the integrator part: |num / ((w_l + w_r) s)| = 1 at f_b
    num = Gd.num[0][0][-1]
    assert num / (2 * np.pi * (2.0 + 200.0) * 2 * np.pi * 100.0) == pytest.approx(1.0, rel=1e-12)


def test_evaluate_seed_settings_matches_the_independent_sweep(G):
    """The seed's hand design in the knob form (target_loop(60.51, 1.0101, 98.99) ~ eq. 6.16) has
    the sampled limit the prediction study reports for eq. 6.16 (16.4 Hz; reports/ch7_prediction),
    and evaluate() agrees with stability_sweep on the controller it designed."""
    prob = rths_problem(G, Partition.table_7_1, FREQS, constraints=DesignConstraints(max_tracking_error_pct=4.5))
    ev = evaluate(prob, SEED_SETTINGS, tolerance=1 / 64)
    d = loopshape(G, target_loop(60.51, 1.0101, 98.99))
    ref = stability_sweep(G, d.discrete, FREQS, tolerance=1 / 64).limit
    assert ev.limits[0] == pytest.approx(ref, abs=1e-12)
    assert 16.0 < ev.limits[0] < 17.0
    assert ev.score == pytest.approx((ev.limits[0] - 1.0) / 49.0)
    assert 2.0 < ev.constraints["tracking_error_pct"] < 3.0 and ev.feasible


def test_constraints_penalize_and_failures_score_low(G):
    prob = rths_problem(G, Partition.table_7_1, FREQS,
                        constraints=DesignConstraints(max_tracking_error_pct=1.0, max_hf_gain=1.0))
    ev = evaluate(prob, SEED_SETTINGS)
    assert set(ev.violations) == {"tracking_error_pct", "hf_command_gain"}
    assert ev.objective < ev.score and not ev.feasible
    bad = evaluate(prob, {**SEED_SETTINGS, "bandwidth_hz": 200.0, "filter_cutoff_hz": 50.0})
    assert bad.failure is not None and "unstable" in bad.failure and bad.score == -10.0


def test_chirp_error_and_command_gain_helpers(G):
    """The E_T of the assembled loop equals the tick loop stepping the controller (eq. 6.15); an
    unstable tracking loop scores inf; the command gain at high frequency is the controller's
    |x_c/x_m| evaluated at one frequency by hand."""
    from rths_design.plants import kp_family
    from rths_design.signals import chirp
    from rths_design.simulate import simulate_tracking
    K = loopshape(G).discrete
    t, xd = chirp(duration=5.0)
    assert chirp_tracking_error(G, K, xd) == pytest.approx(simulate_tracking(G, K, t, xd, backend="tick").e_t,
                                                           rel=1e-9)
    assert chirp_tracking_error(kp_family(G, 1.2, 1.0), K, xd) == math.inf     # Kp +20%: unstable loop
    Km = control.ss(K.A, K.B[:, 1:], K.C, K.D[:, 1:], K.dt)
    f = np.linspace(400.0, 0.499 * 1024, 200)
    by_hand = max(abs(complex(Km(np.exp(2j * np.pi * x / 1024)))) for x in f)
    assert hf_command_gain(K, 400.0) == pytest.approx(by_hand, rel=1e-12)


def test_problem_validation(G):
    sc = (Scenario("nominal", G),)
    with pytest.raises(ParameterError, match="knob"):
        RobustDesignProblem(G, Partition.table_7_1, FREQS, sc, knobs={"nonsense": Knob(1, 2)})
    with pytest.raises(ParameterError, match="design_point"):
        RobustDesignProblem(G, Partition.table_7_1, FREQS, sc, knobs={"design_point": Knob(0.9, 1.1)})
    with pytest.raises(ParameterError, match="past the first"):
        RobustDesignProblem(G, Partition.table_7_1, FREQS, (Scenario("nominal", G, required=0.5),))
    with pytest.raises(ParameterError, match="scenario"):
        RobustDesignProblem(G, Partition.table_7_1, FREQS, ())
    with pytest.raises(ParameterError, match="empty range"):
        RobustDesignProblem(G, Partition.table_7_1, FREQS, sc, knobs={"bandwidth_hz": Knob(100, 50)})


def test_optimization_is_seeded_and_never_worse_than_the_hand_design(G):
    """Two knobs, a small budget: the same seed gives the same design; the hand design is in the
    first population, so the result is at least as good (scores at the same tolerance)."""
    knobs = {"bandwidth_hz": KNOBS["bandwidth_hz"], "filter_cutoff_hz": KNOBS["filter_cutoff_hz"]}
    prob = rths_problem(G, Partition.table_7_1, np.arange(1.0, 31.0, 1.0), knobs=knobs,
                        constraints=DesignConstraints(max_tracking_error_pct=4.5))
    seen = []
    a = optimize_design(prob, budget=40, seed=3, progress=lambda g, n, b: seen.append((g, n)))
    b = optimize_design(prob, budget=40, seed=3)
    assert a.evaluation.settings == b.evaluation.settings and a.evaluation.limits == b.evaluation.limits
    assert a.evaluation.score >= a.baseline.score - 1e-9
    assert seen and seen[-1][0] == seen[-1][1]
    assert (a.binding == "nominal") != (a.evaluation.limits[0] == 30.0) and "sampled: CR" in a.timing
    assert a.design.discrete_spectral_radius < 1


def test_issue_figures_eq6_17(G):
    """The issue's must-show on eq. 6.17 with Table 7.1, fs 1024 Hz, Kp 0.83-1.17 (Table 7.2's
    range, five plants) and one extra sample: measured (budget 200, seed 0) nominal 44 Hz,
    worst plant 22.1 Hz, +1 sample 16.9 Hz, chirp E_T 2.29% against 35 / 20 / 15 / 4.5 required."""
    pset = kp_set(G, 0.83, 1.17, 5)
    from rths_design.uncertainty.plant_set import PlantSet
    pset = PlantSet(labels=pset.labels, plants=pset.plants, design_family=pset.design_family,
                    design_range=pset.design_range, extra_delay_samples=(1,))
    prob = rths_problem(G, Partition.table_7_1, FREQS, plant_set=pset,
                        requirements={"nominal": 35.0, "set": 20.0, "delay": 15.0},
                        constraints=DesignConstraints(max_tracking_error_pct=4.5))
    r = optimize_design(prob, budget=200, seed=0)
    lim = dict(zip(r.labels, r.evaluation.limits))
    assert lim["nominal"] >= 35.0
    assert min(lim[k] for k in lim if k.startswith("Kp")) >= 20.0
    assert lim["nominal, +1 sample"] >= 15.0
    assert r.evaluation.constraints["tracking_error_pct"] <= 4.5
    assert r.evaluation.score >= 1.0 and r.baseline.score < 0      # the seed design is unstable with +1


def test_kp_family_and_uncertainty_file(G, tmp_path, examples):
    fam = KpFamily(G)
    assert float(fam(1.0).dcgain()) == pytest.approx(float(G.dcgain()), rel=1e-12)
    u = tmp_path / "u.toml"
    u.write_text('[uncertainty]\nkind = "kp_family"\nkp_ratio = [0.9, 1.1]\npoints = 3\n'
                 'extra_delay_samples = [1, 2]\n[requirements]\nnominal = 30.0\n'
                 '[constraints]\nmax_tracking_error_pct = 4.5\n')
    s = read_uncertainty(u, G)
    assert s.labels == ("Kp x 0.900", "Kp x 1.100") and s.extra_delay_samples == (1, 2)
    assert s.design_range == (0.9, 1.1) and s.constraints == {"max_tracking_error_pct": 4.5}
    p = rths_problem(G, Partition.table_7_1, FREQS, plant_set=s)
    assert [sc.label for sc in p.scenarios][-2:] == ["nominal, +1 sample", "nominal, +2 samples"]
    assert p.scenarios[0].required == 30.0 and p.constraints.max_tracking_error_pct == 4.5
    u2 = tmp_path / "u2.toml"
    (tmp_path / "on.toml").write_text((examples / "mr_damper_on_eq9_5.toml").read_text())
    u2.write_text('[uncertainty]\nkind = "plants"\nfiles = ["on.toml"]\n')
    assert read_uncertainty(u2, G).labels == ("on.toml",)
    u3 = tmp_path / "u3.toml"
    (tmp_path / "act.toml").write_text((examples / "actuator_table4_1.toml").read_text())
    u3.write_text('[uncertainty]\nkind = "parametric"\nmodel = "act.toml"\nparams = ["Kp"]\n'
                  'bound = 0.17\nsamples = 4\nseed = 2\n')
    a, b = read_uncertainty(u3, G), read_uncertainty(u3, G)
    assert len(a.plants) == 4
    assert all(np.allclose(x.num[0][0], y.num[0][0]) for x, y in zip(a.plants, b.plants))   # seeded


@pytest.mark.parametrize("text, key", [
    ('[uncertainty]\nkind = "nope"\n', "uncertainty.kind"),
    ('[uncertainty]\nkind = "kp_family"\nkp_ratio = [1.2, 0.8]\n', "uncertainty"),
    ('[uncertainty]\nkind = "kp_family"\nbogus = 1\n', "uncertainty.bogus"),
    ('[uncertainty]\nkind = "plants"\nfiles = ["missing.toml"]\n', "uncertainty.files[0]"),
    ('[uncertainty]\nkind = "kp_family"\nextra_delay_samples = [0]\n', "uncertainty.extra_delay_samples"),
    ('[uncertainty]\nkind = "kp_family"\n[constraints]\nmin_margin = -1\n', "constraints.min_margin"),
    ('[uncertainty]\nkind = "kp_family"\n[requirements]\nfloor = 3\n', "requirements.floor"),
    ('[partition]\n', "partition"),
])
def test_uncertainty_file_errors_name_the_key(G, tmp_path, text, key):
    u = tmp_path / "bad.toml"
    u.write_text(text)
    with pytest.raises(FileFormatError) as exc:
        read_uncertainty(u, G)
    assert str(u) in str(exc.value) and key in str(exc.value)


def test_partition_family_is_picklable():
    import pickle
    fam = PartitionFamily("table_7_1", {"damping_ratio": 0.03})
    again = pickle.loads(pickle.dumps(fam))
    assert again(5.0).damping_ratios[0] == pytest.approx(0.03)


def test_cli_optimize(tmp_path, examples, capsys):
    u = tmp_path / "u.toml"
    u.write_text('[uncertainty]\nkind = "kp_family"\nkp_ratio = [0.9, 1.1]\npoints = 3\n'
                 '[requirements]\nnominal = 20.0\nset = 15.0\n')
    part = tmp_path / "p.toml"
    part.write_text('[partition]\nfamily = "table_7_1"\nsweep = {start = 1.0, stop = 30.0, step = 1.0}\n')
    out, js, fig = tmp_path / "k.json", tmp_path / "s.json", tmp_path / "knobs.png"
    rc = main(["design", str(examples / "frame_eq6_17.toml"), "--partition", str(part), "--uncertainty", str(u),
               "--optimize", "--budget", "24", "--fix", "gamma_factor=1.5", "--fix", "low_hz=1.0",
               "--max-tracking-error", "4.5", "--out", str(out), "--json", str(js), "--knob-plot", str(fig),
               "--no-time-check"])                                 # the check in time: tests/test_twodof.py
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "limited by:" in text and "Kp x 0.900" in text and "[15]" in text
    rec = json.loads(js.read_text())
    assert rec["settings"]["gamma_factor"] == 1.5 and "gamma_factor" not in rec["knob_sensitivity"]
    assert set(rec["limits"]) == {"nominal", "Kp x 0.900", "Kp x 1.100"}
    K = load_controller(out)
    assert K.dt == pytest.approx(1 / 1024)
    assert fig.stat().st_size > 1000


@pytest.mark.parametrize("extra, msg", [
    (["--optimize"], "needs --partition"),
    (["--optimize", "--partition", "P", "--fix", "wobble=3"], "unknown knob"),
    (["--optimize", "--partition", "P", "--fix", "low_hz=abc"], "must be a number"),
    (["--max-hf-gain", "10"], "needs --optimize"),
    (["--method", "inverse", "--alpha", "15", "--optimize"], "go with --method hinf"),
    (["--optimize", "--partition", "P", "--budget", "0"], "--budget"),
])
def test_cli_optimize_errors(tmp_path, examples, capsys, extra, msg):
    part = tmp_path / "p.toml"
    part.write_text('[partition]\nfamily = "table_7_1"\nsweep = {start = 1.0, stop = 5.0, step = 1.0}\n')
    args = [str(part) if a == "P" else a for a in extra]
    rc = main(["design", str(examples / "frame_eq6_17.toml"), "--out", str(tmp_path / "k.json"), *args])
    err = capsys.readouterr().err
    assert rc == 2 and msg in err and "Traceback" not in err
    assert not (tmp_path / "k.json").exists()


def test_cli_design_with_partition_predicts_the_limit(tmp_path, examples, capsys):
    part = tmp_path / "p.toml"
    part.write_text('[partition]\nfamily = "table_7_1"\nsweep = {start = 1.0, stop = 30.0, step = 1.0}\n')
    js = tmp_path / "s.json"
    rc = main(["design", str(examples / "frame_eq6_17.toml"), "--partition", str(part), "--seed-settings",
               "--out", str(tmp_path / "k.json"), "--json", str(js)])
    assert rc == 0
    assert "predicted RTHS limit" in capsys.readouterr().out
    lim = json.loads(js.read_text())["prediction"]["limit"]
    assert 16.0 < lim < 17.0 and math.isfinite(lim)
