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
               "--optimize", "--budget", "16", "--out", str(tmp_path / "k.json"), "--json", str(js), *extra])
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
