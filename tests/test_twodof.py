"""Two-degree-of-freedom tracking (issue 20, item 1): rths_design.synthesis.twodof.

Checked against what the module did not compute: the closed loop is formed here by
python-control's own interconnection of the plant and the exported controller (not the module's
formula), and the reference model ``M = L R^k`` is written out here from its definition; the
time-domain tracking runs through the simulator's step-by-step controller.
"""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest
from cli_in_process import run_main

from rths_design.compensators import LinearController
from rths_design.design import DesignConstraints, evaluate, rths_problem
from rths_design.design.verification import verify_in_time
from rths_design.exceptions import ParameterError
from rths_design.io import el_centro, load_system
from rths_design.rths import Partition
from rths_design.signals import chirp
from rths_design.simulate import simulate_tracking
from rths_design.synthesis import feedforward_gain, loopshape, two_degree_of_freedom

G617 = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])      # seed eq. (6.17)


def _closed_loop(G, K, f):
    """x_m / x_d of the continuous loop by python-control: x_m = G x_c, x_c = K [x_d; x_m]."""
    m = G.ninputs
    Kd = control.ss(K.A, K.B[:, :m], K.C, K.D[:, :m])
    Km = control.ss(K.A, K.B[:, m:], K.C, K.D[:, m:])
    T = control.feedback(control.ss(G), Km, sign=+1) * Kd       # x_m = (I - G Km)^-1 G Kd x_d
    return np.asarray(T(2j * np.pi * np.asarray(f))).reshape(m, m, -1)


def _model(f, rolloff_hz, lead_ms, k):
    s = 2j * np.pi * np.asarray(f)
    wr = 2 * math.pi * rolloff_hz
    return (lead_ms * 1e-3 * s + 1) / (s / wr + 1) * (wr / (s + wr)) ** k


@pytest.mark.parametrize("beta", [1.0, 0.6])
def test_closed_loop_is_the_blend_of_the_model_and_the_feedback(beta):
    d = loopshape(G617)
    d2 = two_degree_of_freedom(d, rolloff_hz=300.0, lead_ms=1.5, weight=beta)
    f = np.array([0.5, 5.0, 20.0, 60.0, 200.0])
    T2 = _closed_loop(G617, d2.controller, f)[0, 0]
    T1 = _closed_loop(G617, d.controller, f)[0, 0]
    want = (1 - beta) * T1 + beta * _model(f, 300.0, 1.5, 4)
    assert np.max(np.abs(T2 - want)) < 1e-7 * np.max(np.abs(want))
    # the feedback is untouched: its margin and its noise gain
    assert d2.plant_margin == d.plant_margin
    f_hf = np.linspace(100.0, 511.0, 50)
    Kz1, Kz2 = d.discrete, d2.discrete
    H1 = control.ss(Kz1.A, Kz1.B[:, 1:], Kz1.C, Kz1.D[:, 1:], Kz1.dt)(np.exp(2j * np.pi * f_hf / 1024))
    H2 = control.ss(Kz2.A, Kz2.B[:, 1:], Kz2.C, Kz2.D[:, 1:], Kz2.dt)(np.exp(2j * np.pi * f_hf / 1024))
    assert np.max(np.abs(H2 - H1)) < 1e-9 * np.max(np.abs(H1))


def test_feedforward_tracks_the_chirp_better_in_the_step_loop():
    """The simulator's step-by-step controller (not the design's frequency responses): E_T of the
    chirp (eq. 6.15) drops with the feedforward; its lead answers the roll-off and the ZOH's half sample
    (1 ms leaves 3.7%, above the feedback alone)."""
    t, x_d = chirp()
    d = loopshape(G617)
    e1 = simulate_tracking(G617, LinearController(d.discrete), t, x_d, backend="tick").e_t
    e2 = simulate_tracking(G617, LinearController(two_degree_of_freedom(d, rolloff_hz=450.0, lead_ms=2.0).discrete),
                           t, x_d, backend="tick").e_t
    assert e2 < 0.5 * e1, (e1, e2)


def test_mimo_two_floor_tracks_the_model_decoupled(examples):
    G = load_system(examples / "two_floor_eq8_4.toml")
    d = loopshape(G)
    d2 = two_degree_of_freedom(d, rolloff_hz=300.0, lead_ms=1.0)
    f = np.array([1.0, 10.0, 20.0])
    T = _closed_loop(G, d2.controller, f)
    # the plant's right half-plane transmission zero (near 3.3 kHz) stays in M as an all-pass
    z = [q for q in control.ss(G).zeros() if np.isfinite(q) and q.real > 0]
    s = 2j * np.pi * f
    B = np.prod([(1 - s / q) / (1 + s / np.conj(q)) for q in z], axis=0) if z else 1.0
    M = _model(f, 300.0, 1.0, d2.settings["ff_rolloff_order"]) * B
    for i in range(2):
        assert np.max(np.abs(T[i, i] - M)) < 1e-6
    assert np.max(np.abs(T[0, 1])) < 1e-6 and np.max(np.abs(T[1, 0])) < 1e-6
    assert d2.plant_margin == d.plant_margin and d2.discrete.ninputs == 4


def test_weight_zero_is_the_feedback_and_bad_settings_are_refused():
    d = loopshape(G617)
    assert two_degree_of_freedom(d, weight=0.0) is d
    for kw, name in (({"weight": 1.5}, "weight"), ({"lead_ms": -1.0}, "lead_ms"), ({"rolloff_hz": 600.0}, "rolloff_hz"),
                     ({"rolloff_hz": float("nan")}, "rolloff_hz"), ({"lead_ms": 50.0}, "lead_ms")):
        with pytest.raises(ParameterError, match=name):
            two_degree_of_freedom(d, **kw)
    with pytest.raises(ParameterError, match="already"):
        two_degree_of_freedom(two_degree_of_freedom(d), rolloff_hz=300.0)
    assert feedforward_gain(two_degree_of_freedom(d, rolloff_hz=150.0).discrete, 100.0) < \
        feedforward_gain(two_degree_of_freedom(d, rolloff_hz=400.0).discrete, 100.0)


def test_search_knobs_and_the_seed_baseline_stay_one_degree_of_freedom():
    p = rths_problem(G617, Partition.table_7_1, [1.0, 10.0, 20.0], structure="2dof",
                     constraints=DesignConstraints(max_ff_gain=1e3, chirp_s=2.0))
    assert {"ff_rolloff_hz", "ff_lead_ms", "ff_weight"} <= set(p.names)
    base = evaluate(p, {})                                         # the seed's hand design: no feedforward
    assert base.constraints["order"] == 10 and "ff_command_gain" in base.constraints
    ev = evaluate(p, {"ff_weight": 1.0, "ff_rolloff_hz": 400.0, "ff_lead_ms": 1.0})
    assert ev.constraints["order"] == 22 and ev.violations["ff_command_gain"] > 0
    with pytest.raises(ParameterError, match="structure"):
        rths_problem(G617, Partition.table_7_1, [1.0, 10.0], structure="3dof")
    with pytest.raises(ParameterError, match="ff_weight"):
        rths_problem(G617, Partition.table_7_1, [1.0, 10.0], knobs={"ff_weight": None})


def test_time_domain_verdicts_bracket_the_predicted_limit():
    """The simulator on both sides of the predicted limit, with the seed's LVDT noise and the
    force it gives through the specimen."""
    p = rths_problem(G617, Partition.table_7_1, np.arange(1.0, 31.0))
    d = two_degree_of_freedom(loopshape(G617), rolloff_hz=400.0, lead_ms=1.0)
    from rths_design.design import scenario_limits

    lims = scenario_limits(p, d.discrete, tolerance=1 / 16)
    checks = verify_in_time(p, d.discrete, lims, el_centro(), record_s=5.0, tail_s=8.0)
    assert [c.predicted_stable for c in checks] == [True, False]
    assert all(c.agrees for c in checks), [c.text() for c in checks]
    with pytest.raises(ParameterError, match="below"):
        verify_in_time(p, d.discrete, lims, el_centro(), below=0.0)
    # a family not swept in Hz: one and two of its sweep steps
    q = rths_problem(G617, Partition.table_7_1, np.arange(1.0, 31.0, 2.0), parameter="member (index)")
    lq = scenario_limits(q, d.discrete, tolerance=1 / 16)
    got = [c.value for c in verify_in_time(q, d.discrete, lq, el_centro(), record_s=2.0, tail_s=2.0)]
    assert got == [lq[0] - 2.0, lq[0] + 4.0]


def test_cli_structure_flag_and_feedforward_bound(tmp_path, examples):
    part, unc = examples / "partition_table7_1.toml", examples / "uncertainty_kp_table7_2.toml"
    base = ["design", str(examples / "frame_eq6_17.toml"), "--partition", str(part), "--uncertainty", str(unc),
            "--optimize", "--budget", "24"]
    rc, out, err = run_main([*base, "--structure", "1dof", "--out", "k1.json", "--json", "r1.json"], tmp_path)
    assert rc == 0, err
    r1 = json.loads((tmp_path / "r1.json").read_text())
    assert r1["structure"] == "1dof" and r1["design"]["order"] == 10 and "ff_weight" not in r1["settings"]
    rc, out, err = run_main([*base, "--max-ff-gain", "50", "--pareto", "par.png", "--out", "k2.json",
                             "--json", "r2.json"], tmp_path)
    assert rc == 0, err
    r2 = json.loads((tmp_path / "r2.json").read_text())
    assert "Pareto front:" in out and (tmp_path / "par.png").stat().st_size > 0 and r2["pareto"]
    assert {"worst_limit", "noise_gain", "ncf_margin", "tracking_error_pct", "feasible"} <= set(r2["pareto"][0])
    assert all(c["agrees"] in (True, False) for c in r2["time_checks"]) and len(r2["time_checks"]) == 4
    assert r2["structure"] == "2dof" and r2["imposed_constraints"]["max_ff_gain"] == 50.0
    assert "structure 2dof" in out and "|x_c/x_d| above 100 Hz <= 50" in out
    assert "verified in time" in out
    rc, out, err = run_main([*base, "--structure", "1dof", "--fix", "ff_weight=1"], tmp_path)
    assert rc == 2 and "ff_weight" in err and len(err.strip().splitlines()) == 1
    rc, out, err = run_main([*base, "--max-ff-gain", "-1"], tmp_path)
    assert rc == 2 and "--max-ff-gain" in err


def test_pareto_front_is_the_non_dominated_set():
    """Against a brute-force oracle written here: a row is on the front when no other row is at
    least as good in all four figures and better in one."""
    from rths_design.design import Evaluation, optimize_design, pareto_front

    p = rths_problem(G617, Partition.table_7_1, [1.0, 10.0, 20.0, 30.0])
    rng = np.random.default_rng(3)
    evs = []
    for _ in range(80):
        lims = tuple(None if rng.random() < 0.1 else float(rng.choice([5.0, 10.0, 15.0, 20.0])) for _ in range(2))
        c = {"hf_command_gain": float(rng.choice([2.0, 5.0, 10.0])), "ncf_margin": float(rng.choice([0.03, 0.06])),
             "tracking_error_pct": float(rng.choice([1.0, 3.0]))}
        evs.append(Evaluation(settings={}, limits=lims, scores=(0.0, 0.0), score=0.0, objective=0.0, constraints=c,
                              violations={}))
    evs.append(Evaluation(settings={}, limits=(), scores=(), score=-10.0, objective=-10.0, constraints={},
                          violations={}, failure="could not be designed"))
    figs = []
    for ev in evs[:-1]:
        worst = min(1.0 if x is None else x for x in ev.limits)
        c = ev.constraints
        figs.append((worst, -c["hf_command_gain"], c["ncf_margin"], -c["tracking_error_pct"]))
    oracle = set()
    for i, a in enumerate(figs):
        if not any(all(b[k] >= a[k] for k in range(4)) and any(b[k] > a[k] for k in range(4)) for b in figs):
            oracle.add(a)
    front = pareto_front(p, evs)
    got = {(r["worst_limit"], -r["noise_gain"], r["ncf_margin"], -r["tracking_error_pct"]) for r in front}
    assert got == oracle and len(front) == len(oracle)
    assert [r["worst_limit"] for r in front] == sorted((r["worst_limit"] for r in front), reverse=True)
    # keeping the candidates changes nothing in the search
    q = rths_problem(G617, Partition.table_7_1, [1.0, 10.0, 20.0], structure="2dof",
                     constraints=DesignConstraints(chirp_s=2.0, max_hf_gain=10.0))
    a = optimize_design(q, budget=10, popsize=5)
    b = optimize_design(q, budget=10, popsize=5, pareto=True)
    assert a.evaluation.settings == b.evaluation.settings and a.pareto == () and len(b.pareto) >= 1


def test_a_delayed_plant_keeps_its_delay_in_the_loop():
    """The feedforward inverts the rational part; the 3 ms input delay stays in the loop (the
    exported loop, sampled with the delay, is stable and the lead knob is what answers it)."""
    from rths_design.plants import Model

    G = Model(G617, input_delay=(0.003,))
    d = loopshape(G)
    d2 = two_degree_of_freedom(d, rolloff_hz=400.0, lead_ms=3.0)
    f = np.array([5.0, 10.0])
    T = d2.closed_loop(f)[0, 0]                              # sampled, with the delay
    assert d2.discrete_spectral_radius < 1 and abs(abs(T[0]) - 1) < 0.03            # 1.027 at 5 Hz
    lag = np.degrees(np.angle(d.closed_loop(f)[0, 0]))
    # the lead takes back most of the delay's lag (measured 1.5 / 2.8 deg against 4.4 / 9.1 deg)
    assert np.all(np.abs(np.degrees(np.angle(T))) < 0.5 * np.abs(lag))
