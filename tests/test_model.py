"""One model through every stage (issue: delays and diagnosed effects reach info, design, analyze
and simulate).

The delayed plant's discretization is checked against an independent integration (a fine RK4
of the continuous plant with the delayed held command); the stages are then checked on the
model a file holds: its delay in the info, the design, the prediction and the simulation, and
its nonlinear effects linearized or refused, by name.
"""

from __future__ import annotations

import json

import control
import numpy as np
import pytest
import scipy.io

from rths_design.cli import main
from rths_design.delays import delayed_zoh
from rths_design.exceptions import InputError
from rths_design.io import load_system, read_system_file, save_system
from rths_design.plants import TABLE_4_1, Model, predict
from rths_design.rths import Partition, stability_sweep
from rths_design.signals import chirp
from rths_design.simulate import ring_down, simulate_tracking
from rths_design.simulate.ground_motion import GroundMotion

EQ_6_17 = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])


def _rk4_delayed(S, u, fs, tau, sub=250):
    """The continuous plant integrated finely (RK4, ``sub`` steps a tick) with the held command
    delayed by ``tau``: an independent reference for the modified z-transform. ``sub`` is chosen
    so every tested delay switches the held input on a substep boundary; the input over a substep
    is the sample held at its midpoint."""
    A, B, C = S.A, S.B[:, 0], S.C[0]
    h = 1.0 / fs / sub
    x = np.zeros(A.shape[0])
    y = np.empty(u.size)
    for k in range(u.size):
        y[k] = C @ x
        for j in range(sub):
            i = int(np.floor(((k + (j + 0.5) / sub) / fs - tau) * fs))
            v = B * (u[i] if 0 <= i < u.size else 0.0)
            k1 = A @ x + v
            k2 = A @ (x + 0.5 * h * k1) + v
            k3 = A @ (x + 0.5 * h * k2) + v
            k4 = A @ (x + h * k3) + v
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


@pytest.mark.parametrize("samples", [0.0, 0.4, 2.0, 3.072])
def test_delayed_zoh_equals_a_fine_integration(samples):
    """The modified z-transform against RK4 at 250 substeps a tick: any fraction of a tick, to
    1e-12 of the peak (measured 5e-15: RK4's own error at a 4-microsecond step on poles below
    70 Hz is at rounding, so the tolerance only leaves room for other BLAS builds)."""
    fs = 1024.0
    S = control.ss(EQ_6_17)
    u = np.sin(2 * np.pi * 7.0 * np.arange(200) / fs) + (np.arange(200) > 50)
    dz = delayed_zoh(S.A, S.B, samples / fs, fs)
    s, y = np.zeros(dz.Ad.shape[0]), np.empty(u.size)
    for k in range(u.size):
        y[k] = dz.output(S.C)[0] @ s
        s = dz.Ad @ s + dz.Bd[:, 0] * u[k]
    ref = _rk4_delayed(S, u, fs, samples / fs)
    assert np.max(np.abs(y - ref)) < 1e-12 * np.max(np.abs(ref))


def test_delays_in_files_expressions_and_mat(tmp_path, capsys):
    """input_delay, exp(-tau s) in an expression and MATLAB's InputDelay give the same model; a
    delay in one term of a sum is refused; load_system refuses what a plain LTI cannot carry;
    convert keeps the delay."""
    a = tmp_path / "a.toml"
    a.write_text("[plant]\nnum = [4.52e9]\nden = [1, 577, 2.68e5, 6.28e7, 4.93e9]\ninput_delay = 0.003\n")
    b = tmp_path / "b.toml"
    b.write_text('[plant]\nexpr = "4.52e9 exp(-0.003 s) / (s^4 + 577 s^3 + 2.68e5 s^2 + 6.28e7 s + 4.93e9)"\n')
    c = tmp_path / "c.mat"
    scipy.io.savemat(c, {"num": [[4.52e9]], "den": [[1, 577, 2.68e5, 6.28e7, 4.93e9]], "InputDelay": 0.003})
    for p in (a, b, c):
        assert read_system_file(p).model.delays.tolist() == [0.003], p
        with pytest.raises(InputError, match="input delay"):
            load_system(p)
    assert main(["convert", str(b), str(tmp_path / "d.mat")]) == 0
    assert scipy.io.loadmat(tmp_path / "d.mat")["InputDelay"].ravel().tolist() == [0.003]
    bad = tmp_path / "bad.toml"
    bad.write_text('[plant]\nexpr = "exp(-0.003 s)/(s + 1) + 1/(s + 2)"\n')
    assert main(["info", str(bad)]) == 2
    assert "multiply the whole expression" in capsys.readouterr().err


@pytest.fixture(scope="module")
def delayed(tmp_path_factory):
    d = tmp_path_factory.mktemp("delay")
    fixed = d / "fixed.toml"
    save_system(fixed, EQ_6_17, effects={"time_delay": (0.003,), "sensor_noise": (2e-5,)})
    return fixed


def test_info_reports_the_model_with_its_effects(delayed, capsys):
    """Issue figure: info on a model with [effects] time_delay = 3 ms reports the delay, and the
    equivalent delay with it (the nominal eq. (6.17) 12.5 ms plus 3)."""
    assert main(["info", str(delayed), "--json", str(delayed.with_suffix(".json"))]) == 0
    out = capsys.readouterr().out
    assert "input delay 3 ms ([effects] time_delay)" in out and "15.5 ms" in out
    rec = json.loads(delayed.with_suffix(".json").read_text())
    assert rec["input_delay_s"] == [0.003] and rec["equivalent_delay_s"] == pytest.approx(0.0155, abs=5e-5)


def test_design_on_the_delayed_model_beats_the_nominal_and_the_simulator_agrees(delayed, tmp_path, capsys):
    """Issue figure: the design on the fixed model (3 ms delay) has a sampled Table 7.1 limit on the
    delayed plant at least the nominal design's there (measured: 4.52 Hz against unstable at
    1 Hz), and the time-domain run (tick back end, its own stepping of the delayed plant) agrees
    within one sweep step: a decaying ring-down one step below the predicted limit, a growing
    one a step above."""
    k_fixed, k_nom = tmp_path / "fixed.json", tmp_path / "nominal.json"
    nominal = tmp_path / "nominal.toml"
    save_system(nominal, EQ_6_17)
    assert main(["design", str(delayed), "--out", str(k_fixed)]) == 0
    assert main(["design", str(nominal), "--out", str(k_nom)]) == 0
    capsys.readouterr()
    model = read_system_file(delayed).model
    from rths_design.io import load_controller
    sweep = np.arange(1.0, 40.01, 0.5)
    lim = {name: stability_sweep(model, load_controller(k), sweep, Partition.table_7_1).limit
           for name, k in (("fixed", k_fixed), ("nominal", k_nom))}
    assert lim["fixed"] is not None and (lim["nominal"] is None or lim["fixed"] >= lim["nominal"])
    K = load_controller(k_fixed)
    t = np.arange(int(2.0 * 1024)) / 1024
    kick = GroundMotion(t, 50.0 * np.sin(2 * np.pi * 3.0 * t) * (t < 1.0), "kick")
    below = ring_down(Partition.table_7_1(lim["fixed"] - 0.5), model, K, kick, tail_s=30.0, backend="tick")
    above = ring_down(Partition.table_7_1(lim["fixed"] + 0.5), model, K, kick, tail_s=30.0, backend="tick")
    assert below[0] and not above[0]


def test_swapped_controller_inputs_are_refused(tmp_path, capsys):
    """Issue figure: a controller file whose inputs are x_m, x_d (swapped) exits 2 naming them."""
    k = tmp_path / "k.json"
    assert main(["design", "examples/frame_eq6_17.toml", "--out", str(k)]) == 0
    doc = json.loads(k.read_text())
    doc["inputs"] = ["x_m", "x_d"]
    doc["B"] = [row[::-1] for row in doc["B"]]
    doc["D"] = [row[::-1] for row in doc["D"]]
    k.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["analyze", "examples/frame_eq6_17.toml", "--controller", str(k), "--partition",
                 "examples/partition_table7_1.toml"]) == 2
    err = capsys.readouterr().err
    assert "['x_m', 'x_d']" in err and "['x_d', 'x_m']" in err and "swapped" in err


def test_nonlinear_effects_are_linearized_at_a_stated_point_or_refused(tmp_path, capsys):
    """A linear stage refuses a nonlinear effect by name, or takes it linearized at the operating
    point the user states, and says so; the simulator runs it in its form."""
    m = tmp_path / "db.toml"
    save_system(m, EQ_6_17, effects={"deadband": (0.002,)})
    k = tmp_path / "k.json"
    assert main(["design", str(m), "--out", str(k)]) == 2
    assert "deadband" in capsys.readouterr().err
    assert main(["design", str(m), "--out", str(k), "--amplitude", "0.05"]) == 0
    out = capsys.readouterr().out
    assert "deadband linearized at 0.05 in (describing function N = " in out
    assert main(["analyze", str(m), "--controller", str(k), "--partition", "examples/partition_table7_1.toml",
                 "--amplitude", "0.05", "--method", "sampled"]) == 0
    assert "deadband linearized" in capsys.readouterr().out
    assert main(["simulate", str(m), "--controller", str(k), "--partition", "examples/partition_table7_1.toml",
                 "--member", "3", "--scale", "0.1"]) == 0
    assert "back end: tick" in capsys.readouterr().out


def test_tick_plant_runs_the_effect_forms_of_the_diagnosis():
    """The tick loop's plant (delays, the command path) equals the diagnosis's forms (predict) to
    rounding on a transfer-function model, and the nonlinear actuator model (RK4) the diagnosis's
    physical form (backward-Euler friction, 32 substeps) to 1e-4: two implementations of the
    same physics."""
    t, xd = chirp(duration=4.0)
    K = control.ss([], [], [], [[1.0, 0.0]], 1 / 1024)
    tf_model = Model(EQ_6_17, effects={"deadband": (0.002,), "time_delay": (0.0025,), "flow_saturation": (8.0,)})
    phys = Model(TABLE_4_1.transfer_function(), TABLE_4_1, effects={"time_delay": (0.003,),
                                                                    "coulomb_friction": (5.0,)})
    for model, tol in ((tf_model, 1e-12), (phys, 1e-4)):
        r = simulate_tracking(model, K, t, xd, backend="tick")
        ref = predict(model, xd, 1024.0)
        assert np.max(np.abs(r.x_m - ref)) <= tol * np.max(np.abs(ref))


def test_partition_rate_disagreeing_with_the_controller_is_refused(tmp_path, capsys):
    """A partition file stating fs = 2048 Hz against a 1024 Hz controller: analyze, simulate and
    design --partition exit 2 naming both rates (and the design file is not written)."""
    p = tmp_path / "p.toml"
    p.write_text('[partition]\nfamily = "table_7_1"\nfs = 2048\nsweep = {start = 1, stop = 3, step = 1}\n')
    k = tmp_path / "k.json"
    assert main(["design", "examples/frame_eq6_17.toml", "--out", str(k)]) == 0
    capsys.readouterr()
    assert main(["analyze", "examples/frame_eq6_17.toml", "--controller", str(k), "--partition", str(p)]) == 2
    assert "2048 Hz" in capsys.readouterr().err
    assert main(["simulate", "examples/frame_eq6_17.toml", "--controller", str(k), "--partition", str(p)]) == 2
    assert "2048 Hz" in capsys.readouterr().err
    k.unlink()
    assert main(["design", "examples/frame_eq6_17.toml", "--partition", str(p), "--out", str(k)]) == 2
    assert not k.exists()
    err = capsys.readouterr().err
    assert "2048 Hz" in err and "the design (--fs) at 1024 Hz" in err
