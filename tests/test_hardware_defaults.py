"""Hardware constraints by default in ``design --optimize`` (issue 20, item 2): the NCF margin
floor, the command-gain bound above 100 Hz and a stable controller unless told otherwise; the
stroke and velocity of the chirp's command when given; each changed in the uncertainty file or
on the command line, and the output saying what was imposed and what binds."""

from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from rths_design.cli import main
from rths_design.design import HARDWARE_DEFAULTS, DesignConstraints, evaluate, rths_problem
from rths_design.design.problem import SEED_SETTINGS
from rths_design.io import load_system, read_uncertainty
from rths_design.rths import Partition


def _files(tmp_path, constraints=""):
    u = tmp_path / "u.toml"
    u.write_text('[uncertainty]\nkind = "kp_family"\nkp_ratio = [0.9, 1.1]\npoints = 3\n'
                 '[requirements]\nnominal = 20.0\nset = 15.0\n' + constraints)
    part = tmp_path / "p.toml"
    part.write_text('[partition]\nfamily = "table_7_1"\nsweep = {start = 1.0, stop = 30.0, step = 1.0}\n')
    return u, part


def _optimize(tmp_path, examples, capsys, *extra, constraints=""):
    u, part = _files(tmp_path, constraints)
    js = tmp_path / "s.json"
    rc = main(["design", str(examples / "frame_eq6_17.toml"), "--partition", str(part), "--uncertainty", str(u),
               "--optimize", "--budget", "16", "--out", str(tmp_path / "k.json"), "--json", str(js), "--no-time-check",
               *extra])                     # the constraints are the point here; the check in time: test_twodof.py
    text = capsys.readouterr()
    assert rc == 0, text.err
    return text.out, json.loads(js.read_text())


def test_hardware_defaults_are_the_issues():
    c = DesignConstraints.hardware()
    assert (c.min_margin, c.max_hf_gain, c.hf_band_hz, c.stable_controller) == (0.05, 10.0, 100.0, True)
    assert c.max_stroke_in is None and c.max_velocity_in_s is None      # a plant file does not know them
    assert DesignConstraints().min_margin is None                        # the library imposes what it is given
    assert set(HARDWARE_DEFAULTS) == {"min_margin", "max_hf_gain", "stable_controller"}


def test_optimize_imposes_them_and_says_so(tmp_path, examples, capsys):
    out, rec = _optimize(tmp_path, examples, capsys)
    assert "constraints: NCF margin >= 0.05, |x_c/x_m| above 100 Hz <= 10, stable controller" in out
    assert rec["imposed_constraints"]["min_margin"] == 0.05 and rec["imposed_constraints"]["max_hf_gain"] == 10.0
    assert rec["constraints"]["ncf_margin"] >= 0.05 and rec["constraints"]["hf_command_gain"] <= 10.0
    assert not rec["violations"]
    assert rec["constraints"]["command_stroke_in"] > 0.3                 # the chirp is 0.3 in
    assert "chirp command: largest |x_c|" in out


def test_the_command_line_and_the_file_change_them(tmp_path, examples, capsys):
    _, rec = _optimize(tmp_path, examples, capsys, "--min-margin", "0", "--max-hf-gain", "20")
    assert rec["imposed_constraints"]["min_margin"] is None and rec["imposed_constraints"]["max_hf_gain"] == 20.0
    _, rec = _optimize(tmp_path, examples, capsys, "--no-hardware-defaults")
    assert rec["imposed_constraints"]["min_margin"] is None and rec["imposed_constraints"]["max_hf_gain"] is None
    _, rec = _optimize(tmp_path, examples, capsys,
                       constraints="[constraints]\nhardware_defaults = false\nmax_velocity_in_s = 50.0\n")
    assert rec["imposed_constraints"]["max_hf_gain"] is None and rec["imposed_constraints"]["max_velocity_in_s"] == 50.0
    _, rec = _optimize(tmp_path, examples, capsys, "--min-margin", "0.06",
                       constraints="[constraints]\nmin_margin = 0.08\nmax_hf_gain = 0\n")
    assert rec["imposed_constraints"]["min_margin"] == 0.06 and rec["imposed_constraints"]["max_hf_gain"] is None


def test_a_stroke_the_chirp_cannot_keep_is_reported_not_hidden(tmp_path, examples, capsys):
    """The chirp's x_d is 0.3 in: no controller keeps x_c within 0.2 in, and the output says so."""
    out, rec = _optimize(tmp_path, examples, capsys, "--max-stroke", "0.2")
    assert "command_stroke_in" in rec["violations"] and "WARNING: constraints not met: command_stroke_in" in out


def test_stroke_and_velocity_are_measured_on_the_chirps_command():
    """Independent check: the chirp's own amplitude bounds x_c from below (a loop that tracks it
    commands at least its 0.3 in), and its rate exceeds the chirp's largest rate 2 pi 10 Hz x 0.3 in
    only by what the controller adds."""
    import control

    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])          # seed eq. (6.17)
    p = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0],
                     constraints=DesignConstraints(max_stroke_in=1.0, max_velocity_in_s=100.0))
    ev = evaluate(p, SEED_SETTINGS)
    assert 0.3 <= ev.constraints["command_stroke_in"] < 0.5
    assert 0.8 * 2 * 3.141592653589793 * 10 * 0.3 < ev.constraints["command_velocity_in_s"] < 100.0
    assert not ev.violations
    tight = rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0],
                         constraints=DesignConstraints(max_velocity_in_s=5.0))
    assert "command_velocity_in_s" in evaluate(tight, SEED_SETTINGS).violations


@pytest.mark.parametrize("text, key", [
    ("[constraints]\nmin_margin = 1.5\n", "constraints.min_margin"),
    ("[constraints]\nhardware_defaults = 3\n", "constraints.hardware_defaults"),
    ("[constraints]\nmax_stroke_in = 0\n", "constraints.max_stroke_in"),
    ("[constraints]\nmax_velocity_in_s = -2\n", "constraints.max_velocity_in_s"),
])
def test_bad_constraint_values_name_the_key(tmp_path, text, key):
    import control

    from rths_design.exceptions import FileFormatError

    u, _ = _files(tmp_path, text)

    with pytest.raises(FileFormatError, match=key.replace(".", r"\.")):
        read_uncertainty(u, control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9]))


@pytest.mark.parametrize("flag, value", [("--max-stroke", "0"), ("--max-velocity", "-1"), ("--min-margin", "-0.1")])
def test_bad_constraint_flags_exit_2_in_one_line(tmp_path, examples, capsys, flag, value):
    u, part = _files(tmp_path)
    rc = main(["design", str(examples / "frame_eq6_17.toml"), "--partition", str(part), "--uncertainty", str(u),
               "--optimize", "--budget", "8", "--out", str(tmp_path / "k.json"), flag, value])
    err = capsys.readouterr().err
    assert rc == 2 and flag in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "k.json").exists()


#: Seed eq. (6.17), the frame's identified actuator (num, den in s).
EQ6_17 = ([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])


def _response(A, B, C, D, s):
    """``C (s I - A)^-1 B + D`` at each complex ``s``, numpy only: shape ``(len(s), p, m)``."""
    n = A.shape[0]
    X = np.linalg.solve(np.asarray(s)[:, None, None] * np.eye(n) - A, np.broadcast_to(B, (len(s), *B.shape)))
    return C @ X + D


def _ncf_margin_numpy(num, den, K, points=20000):
    """``b(G, K) = 1 / sup_w || [I; K] (I - G K)^-1 [I, G] ||`` of a SISO ``G = num / den`` and the
    feedback column ``K`` (x_m -> x_c) of a continuous two-input controller, on a dense grid with the
    peak refined, and whether the continuous loop is internally stable: numpy only.

    **Convention** (rths_design.synthesis.ncf, "Feedback convention"): the toolbox's ``H Fs`` is for
    negative feedback, and its controller realizes ``x_c = H x_d - H Fs x_m``, so the x_m column *is*
    the positive-feedback controller ``C = -H Fs`` of Vinnicombe's ``b(P, C)`` as written above. For
    a SISO loop the four-block matrix is rank one: its norm is
    ``sqrt(1 + |G|^2) sqrt(1 + |K|^2) / |1 - G K|``.

    The grid gives an upper bound on ``b`` (the sampled sup is at most the sup); the peak is refined
    on a 1e-5-relative local grid, so the bound is tight to about 1e-8 relative.
    """
    Ak, Bk, Ck, Dk = (np.asarray(M, dtype=float) for M in (K.A, K.B, K.C, K.D))
    n = len(den) - 1
    A = np.zeros((n, n))                              # controllable canonical form of num / den
    A[0, :] = -np.asarray(den[1:], dtype=float) / den[0]
    A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    B[0, 0] = 1.0
    c = np.zeros(n)
    c[n - len(num):] = np.asarray(num, dtype=float) / den[0]
    C = c[None, :]
    # x' = A x + B u, u = Ck xk + Dk y, xk' = Ak xk + Bk y, y = C x (positive feedback, x_m -> x_c)
    Acl = np.block([[A + B @ Dk @ C, B @ Ck], [Bk @ C, Ak]])
    stable = bool(np.max(np.linalg.eigvals(Acl).real) < 0)

    def four_block(w):
        g = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
        k = _response(Ak, Bk, Ck, Dk, 1j * w)[:, 0, 0]
        return np.sqrt(1 + abs(g) ** 2) * np.sqrt(1 + abs(k) ** 2) / abs(1 - g * k)

    w = 2 * np.pi * np.geomspace(1e-3, 1e5, points)
    f = four_block(w)
    i = int(np.argmax(f))
    fine = np.linspace(w[max(i - 1, 0)], w[min(i + 1, w.size - 1)], 2001)
    return 1.0 / max(float(f[i]), float(np.max(four_block(fine)))), stable


def _search_pair(problem, lifted, budget=10, popsize=5):
    from rths_design.design import optimize_design

    return (optimize_design(problem, budget=budget, popsize=popsize, seed=0),
            optimize_design(lifted, budget=budget, popsize=popsize, seed=0))


def test_the_margin_floor_binds_and_the_returned_design_meets_it():
    """A small search (tests/test_parallel.py ``_small_search``: eq. (6.17), two knobs) under the
    hardware defaults with the floor raised to 0.1: with the floor lifted the best is the seed-like
    f_b 57 Hz at b = 0.086, so the floor binds; held to it, the design returned has b >= 0.1 by the
    numpy four-block computation (and that computation agrees with the toolbox's to 1e-4)."""
    import control

    from rths_design.design import KNOBS

    G = control.tf(*EQ6_17)
    floor = 0.1

    def problem(**given):
        return rths_problem(G, Partition.table_7_1, [1.0, 10.0, 20.0], requirements={"nominal": 20.0},
                            constraints=DesignConstraints.hardware(chirp_s=2.0, **given),
                            knobs={k: KNOBS[k] for k in ("bandwidth_hz", "gamma_factor")})

    held, free = _search_pair(problem(min_margin=floor), problem(min_margin=None))
    b_free, stable_free = _ncf_margin_numpy(*EQ6_17, free.design.controller[:, 1:])
    assert stable_free and b_free < floor, "the floor must bind: the unconstrained best violates it"
    b, stable = _ncf_margin_numpy(*EQ6_17, held.design.controller[:, 1:])
    assert stable and b >= floor
    assert abs(b - held.evaluation.constraints["ncf_margin"]) < 1e-4 * b
    assert held.evaluation.limits[0] < free.evaluation.limits[0]         # what the floor costs


def test_the_stable_controller_requirement_binds_and_the_returned_controller_is_stable():
    """The only structure whose controller can be unstable is the feedforward-LQG's (a
    loop-shaping controller's poles are its stable pre-compensator's, K_inf's and the filter's):
    eq. (6.17) behind a lightly damped 164.7 Hz mode (damping 0.0114), at 4096 Hz, with a slow
    plant (Kp x 0.7) that rewards an aggressive feedback. Without the requirement the best LQG
    (q ~ 5e4, r ~ 1e-5) is unstable by itself; held to the hardware defaults' stable controller
    (their margin floor and noise bound lifted: no candidate of this range meets them) the
    exported discrete controller's spectral radius, from numpy's eigenvalues, is below 1. A range
    where every candidate's controller is unstable is refused, not exported."""
    import control

    from rths_design.design import Knob, RobustDesignProblem, Scenario
    from rths_design.plants import KpFamily

    w = 2 * np.pi * 164.7
    G = control.tf(*EQ6_17) * control.tf([1.0], [1 / w ** 2, 2 * 0.0114 / w, 1.0])

    def problem(r_range=(1e-5, 1e-2), **given):
        return RobustDesignProblem(
            plant=G, family=Partition.table_7_1, values=np.arange(1.0, 20.0, 3.0),
            scenarios=(Scenario("nominal", G), Scenario("Kp x 0.7", KpFamily(G)(0.7))),
            constraints=DesignConstraints.hardware(min_margin=None, max_hf_gain=None, chirp_s=2.0, **given),
            knobs={"lqg_q": Knob(1e3, 1e5, True), "lqg_r": Knob(*r_range, True)},
            fixed={"ff_rolloff_hz": 340.0, "ff_lead_ms": 3.65}, structure="ff-lqg", fs=4096.0)

    held, free = _search_pair(problem(), problem(stable_controller=False))
    rho = lambda d: float(np.max(np.abs(np.linalg.eigvals(np.asarray(d.discrete.A)))))  # noqa: E731
    assert rho(free.design) > 1.0, "the requirement must bind: the unconstrained best is unstable"
    assert rho(held.design) < 1.0
    assert held.evaluation.score < free.evaluation.score                 # what the requirement costs
    from rths_design.design import optimize_design
    from rths_design.exceptions import NumericalError

    with pytest.raises(NumericalError, match="the best of 10 candidates has an unstable controller"):
        optimize_design(problem(r_range=(3e-5, 3e-4)), budget=10, popsize=5, seed=0)   # all unstable here


def _default_optimize(examples, requirements=None):
    """The problem and the design of ``design --optimize`` on eq. 6.17 with the Table 7.2 set: the
    two-degree-of-freedom structure, the hardware defaults under the file's [constraints]."""
    from rths_design.design import optimize_design

    G = load_system(examples / "frame_eq6_17.toml")
    pset = read_uncertainty(examples / "uncertainty_kp_table7_2.toml", G)
    cons = DesignConstraints.from_table(pset.constraints, hardware=True)
    p = rths_problem(G, Partition.table_7_1, np.arange(1.0, 51.0), plant_set=pset, constraints=cons,
                     requirements=requirements, structure="2dof")
    with ProcessPoolExecutor(2) as pool:
        r = optimize_design(p, budget=600, seed=0, executor=pool)
    return p, r, dict(zip((s.label for s in p.scenarios), r.evaluation.limits))


@pytest.mark.slow
def test_issue_20_figures_under_the_hardware_defaults(examples):
    """Issue 20's figure: the default --optimize design on eq. 6.17 with the Table 7.2 set keeps
    the loop stable to >= 35 Hz nominal, >= 20 Hz for every Kp member, >= 15 Hz with one extra
    sample, with chirp E_T <= 3%, margin >= 0.05 and noise gain <= 10 (the README's run: the
    file's E_T <= 4.5%, which the design meets at 1.7%)."""
    p, r, lim = _default_optimize(examples)
    c = r.evaluation.constraints
    assert c["ncf_margin"] >= 0.05 and c["hf_command_gain"] <= 10 and c["tracking_error_pct"] <= 3.0
    assert lim["nominal"] >= 35 and lim["nominal, +1 sample"] >= 15
    assert all((lim[k] or 0) >= 20 for k in lim if k.startswith("Kp"))


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="needs 40 / 25 / 20 Hz, gets 37.4 / 24.7 / 22.9 Hz (nominal / worst Kp / "
                   "+1 sample; nominal binds) with no constraint active (noise gain 6.3, margin 0.16): what stops "
                   "it is the model-following structure and the 600-candidate search, not the hardware bounds")
def test_issue_20_aim_higher(examples):
    """Issue 20's 'aim higher': 40 / 25 / 20 Hz (nominal / worst Kp / +1 sample) under the same
    defaults, with the requirements raised to them."""
    _, _, lim = _default_optimize(examples, {"nominal": 40.0, "set": 25.0, "delay": 20.0})
    assert lim["nominal"] >= 40 and lim["nominal, +1 sample"] >= 20
    assert all((lim[k] or 0) >= 25 for k in lim if k.startswith("Kp"))
