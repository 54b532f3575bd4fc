"""The time-domain RTHS simulator (rths_design.simulate): faithful to the sampled model, honest
when a test diverges, and in agreement with the prediction."""

import json

import control
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from rths_design.cli import main
from rths_design.compensators import InverseCompensator
from rths_design.exceptions import FileFormatError, ParameterError, SimulationDiverged
from rths_design.io import el_centro, load_system, read_at2, read_ground_csv
from rths_design.plants import TABLE_9_1
from rths_design.rths import Partition, sampled_rths_loop, stability_sweep
from rths_design.simulate import G_IN_S2, ring_down, simulate_rths
from rths_design.synthesis import loopshape
from rths_design.synthesis.compensators import inverse_compensator, model_based_compensator, no_compensation


@pytest.fixture(scope="module")
def frame(examples):
    return load_system(examples / "frame_eq6_17.toml")


@pytest.fixture(scope="module")
def hinf(frame):
    return loopshape(frame).discrete


def test_el_centro_record():
    gm = el_centro()
    assert abs(gm.pga / G_IN_S2 - 0.319) < 0.001 and gm.dt == pytest.approx(0.02)
    r = gm.resample(1024.0)
    assert r.dt == pytest.approx(1 / 1024) and abs(r.pga - gm.pga) / gm.pga < 0.02
    assert gm.scaled(0.5).pga == pytest.approx(0.5 * gm.pga)


def test_ground_motion_files(tmp_path):
    at2 = tmp_path / "r.AT2"
    at2.write_text("PEER NGA\nRECORD\nACCELERATION IN UNITS OF G\nNPTS=   4, DT=  .0100 SEC\n"
                   "0.0 0.1 -0.2 0.05\n")
    gm = read_at2(at2)
    assert gm.t.tolist() == [0.0, 0.01, 0.02, 0.03] and gm.a_g[1] == pytest.approx(0.1 * G_IN_S2)
    bad = tmp_path / "b.csv"
    bad.write_text("t,a_g\n0,0\n0.01,1\n0.03,2\n")
    with pytest.raises(FileFormatError, match="uniformly"):
        read_ground_csv(bad)


def test_linear_loop_equals_python_control_forced_response(frame, hinf):
    """Issue figure: with an LTI plant and no noise the simulator's x_m equals python-control's
    forced response of the same closed loop to 1e-9 (tick and linear back ends both)."""
    p = Partition.table_7_1(5.0)
    gm = el_centro().scaled(0.1).resample(1024.0, 10.0)
    ref = control.forced_response(sampled_rths_loop(p, frame, hinf), gm.t, gm.a_g).outputs[1]
    for backend in ("linear", "tick"):
        x_m = simulate_rths(p, frame, hinf, gm, backend=backend).frame.x_m.to_numpy()
        assert np.max(np.abs(x_m - ref)) <= 1e-9 * np.max(np.abs(ref))


def test_divergence_stops_with_when_and_why(frame, hinf):
    with pytest.raises(SimulationDiverged, match=r"unstable at t = .* response exceeded"):
        simulate_rths(Partition.table_7_1(20.0), frame, hinf, el_centro().scaled(0.1))


@pytest.mark.parametrize("name", ["none", "inverse 15", "model-based 17", "H-inf"])
def test_time_domain_verdict_matches_the_prediction(frame, name):
    """Issue figure: across Table 7.1, El Centro diverges or decays exactly where the sampled
    prediction says, except within 1 Hz of its limit. Measured on 1-24 Hz at 1 Hz steps (linear
    back end): no mismatch for any of the four controllers; the tick back end is checked 1.5 Hz
    on either side of each limit."""
    K = {"none": no_compensation(), "inverse 15": inverse_compensator(15),
         "model-based 17": model_based_compensator(frame, 17), "H-inf": loopshape(frame).discrete}[name]
    f = np.arange(1.0, 25.0, 1.0)
    pred = stability_sweep(frame, K, f)
    gm = el_centro().scaled(0.1)
    for fi, ok in zip(f, pred.stable):
        if pred.limit is not None and abs(fi - pred.limit) < 1.0:
            continue
        assert ring_down(Partition.table_7_1(fi), frame, K, gm)[0] == bool(ok)
    if pred.limit is not None:
        short = el_centro().scaled(0.1)
        for fi, ok in ((pred.limit - 1.5, True), (pred.limit + 1.5, False)):
            if fi >= 1.0:
                assert ring_down(Partition.table_7_1(fi), frame, K, short, tail_s=10.0, backend="tick")[0] == ok


def test_tick_back_end_options(frame):
    """Noise is seeded (same seed, same numbers); an adaptive controller runs; the MR damper adds force."""
    p = Partition.table_7_1(3.0)
    gm = el_centro().scaled(0.05).resample(1024.0, 5.0)
    K = InverseCompensator(15)
    a = simulate_rths(p, frame, K, gm, noise_xm=1e-4, seed=3)
    b = simulate_rths(p, frame, K, gm, noise_xm=1e-4, seed=3)
    c = simulate_rths(p, frame, K, gm, noise_xm=1e-4, seed=4)
    assert a.backend == "tick" and a.frame.equals(b.frame) and not a.frame.equals(c.frame)
    plain = simulate_rths(p, frame, K, gm)
    damped = simulate_rths(p, frame, K, gm, damper=TABLE_9_1, damper_volts=3.0)
    assert np.std(damped.frame.x_d) < np.std(plain.frame.x_d)
    sat = simulate_rths(p, frame, K, gm, saturation=0.001, quantization=1e-5)
    assert np.max(np.abs(sat.frame.x_c)) <= 0.001 + 1e-12


def test_two_floor_configurations(examples):
    """Ch. 8 with the MIMO H-inf controller: configs 1-4 run with E_RTHS per floor; at 1500 kg per
    floor the loop grows (the seed: unstable at 1500 kg; prediction: below 1914 kg)."""
    G = load_system(examples / "two_floor_eq8_4.toml")
    K = loopshape(G, load_system(examples / "target_eq8_5.toml", "target")).discrete
    gm = el_centro().scaled(0.07)
    for c in (1, 4):
        r = simulate_rths(Partition.table_8_3(c), G, K, gm)
        assert all(np.isfinite(m["E_RTHS"]) for m in r.metrics.values()) and len(r.metrics) == 2
    assert not ring_down(Partition.two_floor(1500.0, 1500.0), G, K, gm)[0]
    assert ring_down(Partition.table_8_3(4), G, K, gm)[0]


def test_simulate_command_writes_json_csv_and_plot(examples, tmp_path, capsys):
    ctrl = tmp_path / "k.json"
    assert main(["design", str(examples / "frame_eq6_17.toml"), "--out", str(ctrl)]) == 0
    out = tmp_path / "m.json"
    csv = tmp_path / "h.csv"
    assert main(["simulate", str(examples / "frame_eq6_17.toml"), "--controller", str(ctrl), "--partition",
                 str(examples / "partition_table7_1.toml"), "--member", "5", "--scale", "0.1",
                 "--json", str(out), "--csv", str(csv), "--plot", str(tmp_path / "s.png")]) == 0
    rec = json.loads(out.read_text())
    assert rec["diverged"] is False and set(rec["metrics"]["dof1"]) >= {"E_T", "E_RTHS", "J1", "J9"}
    assert rec["reference"]["method"] == "zoh-exact" and rec["reference"]["error_estimate"]["by"] == "exact"
    comment, head = csv.read_text().splitlines()[:2]
    assert comment.startswith("# reference: zoh-exact, exact ZOH solution") and head == "t,a_g,x_d,x_c,x_m,f_m,x_ref"
    # the CSV reads back bit for bit: the toolbox's reader (and pandas') against the same run in this process
    from rths_design.io import read_controller, read_ground_motion, read_partition, read_plant_file
    from rths_design.io._tables import load_table
    res = simulate_rths(read_partition(examples / "partition_table7_1.toml").member(5.0),
                        read_plant_file(examples / "frame_eq6_17.toml").model, read_controller(ctrl).system,
                        read_ground_motion("el-centro").scaled(0.1))
    names, data, _, _ = load_table(str(csv), 1 << 30)
    assert names == list(res.frame.columns) and data.shape == res.frame.shape
    for j, name in enumerate(names):
        want = res.frame[name].to_numpy()
        assert np.array_equal(data[:, j].view(np.int64), want.view(np.int64)), name
    import pandas as pd
    back = pd.read_csv(csv, comment="#")
    assert all(np.array_equal(back[c].to_numpy().view(np.int64), res.frame[c].to_numpy().view(np.int64))
               for c in names)
    assert main(["simulate", str(examples / "frame_eq6_17.toml"), "--controller", str(ctrl), "--partition",
                 str(examples / "partition_table7_1.toml"), "--member", "20", "--json", str(out)]) == 0
    diverged = json.loads(out.read_text())
    assert "unstable at t =" in capsys.readouterr().out and diverged["diverged"] is True
    assert diverged["reference"]["method"] == "zoh-exact"


@given(st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=32, max_size=64))
def test_written_csvs_read_back_bit_for_bit(values):
    """Every CSV the CLI writes (``simulate --csv``: ``write_frame``; ``excite --out``:
    ``write_record``) holds each double exactly: the record reader returns the same bits, signed
    zeros, subnormals and 17-digit values included."""
    import os
    import tempfile

    import pandas as pd

    from rths_design.io import write_frame, write_record
    from rths_design.io._tables import load_table

    v = np.array(values)
    with tempfile.TemporaryDirectory() as d:
        for path in (os.path.join(d, "f.csv"), os.path.join(d, "r.csv")):
            if path.endswith("f.csv"):
                write_frame(path, pd.DataFrame({"t": np.arange(v.size) / 1024.0, "x_d": v, "x_m": v[::-1]}),
                            ["a comment line"])
            else:
                write_record(path, np.arange(v.size) / 1024.0, {"x_c": v, "x_m": v[::-1]})
            _, data, _, _ = load_table(path, 1 << 20)
            assert np.array_equal(data[:, 1].view(np.int64), v.view(np.int64))
            assert np.array_equal(data[:, 2].view(np.int64), v[::-1].view(np.int64))


def test_physical_actuator_in_the_loop():
    """The Table 4.1 model drives the specimen it contains: with every nonlinear option off, the
    tick loop on the physical model equals the loop on its eq. 4.6 transfer function (1e-6)."""
    from rths_design.plants import TABLE_4_1
    a = TABLE_4_1
    p = Partition.sdof(0.9, 2.0, 0.01 * a.k, a.m, a.c, a.k)
    gm = el_centro().scaled(0.05).resample(1024.0, 5.0)
    K = inverse_compensator(10)
    phys = simulate_rths(p, a, K, gm)
    lin = simulate_rths(p, a.transfer_function(), K, gm, backend="tick")
    assert phys.backend == "tick"
    scale = np.max(np.abs(lin.frame.x_m))
    assert np.max(np.abs(phys.frame.x_m - lin.frame.x_m)) < 1e-6 * scale
    assert np.max(np.abs(phys.frame.f_m - lin.frame.f_m)) < 1e-4 * np.max(np.abs(lin.frame.f_m))


def test_clipped_optimal_phase_one_table_9_4():
    """Seed Table 9.4, Phase I (everything numerical): RMS floor displacement with the MR damper
    under the clipped-optimal LQG, in % of the uncontrolled response. Seed: 38.3 / 38.3 / 39.2
    in configs 2-4 ("more than 60% reduction"). Measured: 42.9 / 36.4 / 39.5 (config 2 is
    2.9 points short of 60%); config 1: 42.7 (seed 69.9)."""
    from rths_design.simulate import semi_active_phase_one
    out = {}
    for c, scale in ((2, 0.1), (3, 0.15), (4, 0.15)):
        p = Partition.table_8_3(c)
        r = semi_active_phase_one(p.Mt, p.Ct, p.Kt, TABLE_9_1, el_centro().scaled(scale))
        out[c] = 100 * r.rms_ratio()
        assert np.all(r.volts[(r.volts != 0)] == 3.0) and 0 < np.mean(r.volts > 0) < 1
    assert out[3].max() < 40.0 and out[4].max() < 40.0 and out[2].max() < 45.0


def test_phases_two_and_three_against_phase_one(examples):
    """Seed Sec. 9.3 / Tables 9.3-9.4, config 2 (El Centro x 0.1, 8 s). Phase II (only the damper
    physical, one actuator on floor 1, G_off of eq. 9.5 with its H-inf design) must reproduce
    Phase I: measured E_RTHS 1.6% against Phase I (seed, in the lab with noise: 9.35 / 9.09);
    bound 3% so a timing or sign error in the partial actuation (which moves it to tens of
    percent) fails. Phase III (frame and damper physical, eq. 8.4 and its design) stays
    close to Phase I too (measured 8.4%; bound 15%), and only the actuated DOF has x_c."""
    from rths_design.simulate import semi_active_rths
    G_off = load_system(examples / "mr_damper_off_eq9_5.toml")
    G2 = load_system(examples / "two_floor_eq8_4.toml")
    K2 = loopshape(G2, load_system(examples / "target_eq8_5.toml", "target")).discrete
    pc = Partition.table_8_3(2)
    gm = el_centro().scaled(0.1).resample(1024.0, 8.0)
    two = semi_active_rths(pc, 2, G_off, loopshape(G_off).discrete, TABLE_9_1, gm)
    assert np.isnan(two.rths.frame.x_c2).all() and np.isfinite(two.rths.frame.x_c1).all()
    assert np.all(two.e_rths() < 3.0) and two.e_tracking().shape == (1,)
    assert np.all(two.rms_ratio() < 0.6)
    three = semi_active_rths(pc, 3, G2, K2, TABLE_9_1, gm)
    assert np.all(three.e_rths() < 15.0) and np.all(three.e_tracking() < 10.0)
    with pytest.raises(ParameterError, match="phase"):
        semi_active_rths(pc, 1, G2, K2, TABLE_9_1, gm)


def test_hysteretic_story_springs(frame):
    """A bilinear spring that never yields reproduces the linear specimen; one that yields
    dissipates energy (the x_m - f_m loop encloses area) and lowers the peak force."""
    from rths_design.plants import HystereticSpring
    p = Partition.table_7_1(3.0)
    ke = float(p.Ke[0, 0])
    gm = el_centro().scaled(0.05).resample(1024.0, 6.0)
    K = inverse_compensator(15)
    lin = simulate_rths(p, frame, K, gm, backend="tick")
    big = simulate_rths(p, frame, K, gm, springs=[HystereticSpring.bilinear(ke, 1e9, 0.02)])
    assert np.max(np.abs(big.frame.x_m - lin.frame.x_m)) < 1e-9 * np.max(np.abs(lin.frame.x_m))
    fy = 0.3 * ke * np.max(np.abs(lin.frame.x_m))
    soft = simulate_rths(p, frame, K, gm, springs=[HystereticSpring.trilinear(ke, 0.5 * fy, fy, 0.5, 0.02)])
    assert np.all(np.isfinite(soft.frame.f_m)) and np.max(np.abs(soft.frame.f_m)) < np.max(np.abs(lin.frame.f_m))
    # one cycle to +/-2 x_y: an elastic-perfectly-plastic element dissipates 4 F_y x_y (1 - a)
    s = HystereticSpring.bilinear(100.0, 10.0, 0.1)
    xs = np.concatenate([np.linspace(0, 0.2, 201), np.linspace(0.2, -0.2, 401), np.linspace(-0.2, 0.2, 401)])
    fs = np.array([s.force(v) for v in xs])
    loop = slice(201, None)
    area = abs(np.trapezoid(fs[loop], xs[loop]))
    assert area == pytest.approx(4 * 9.0 * (0.2 - 0.1), rel=0.01)


def test_chirp_tracking_through_the_tick_loop(frame, examples):
    """Issue figure: the compensators' chirp tracking numbers (seed Table 6.3 on eq. 6.17: PID
    44.9, inverse alpha 15 7.47, model-based alpha 17 9.39, H-inf 2.54 %) produced by the RTHS
    tick loop's actuator path equal the assembled tracking loop (the linear back end) to 1e-9
    (same timing); with one sample of extra delay the H-inf loop's own slow instability
    (spectral radius 1.0007) grows the error past 1000%."""
    from rths_design.signals import chirp
    from rths_design.simulate import simulate_tracking
    t, xd = chirp()
    ctrls = {"PID": no_compensation(), "inverse": inverse_compensator(15),
             "model-based": model_based_compensator(frame, 17), "H-inf": loopshape(frame).discrete}
    got = {}
    for name, K in ctrls.items():
        r = simulate_tracking(frame, K, t, xd, backend="tick")
        ref = simulate_tracking(frame, K, t, xd, backend="linear")
        assert np.max(np.abs(r.frame.x_m.to_numpy() - ref.x_m)) < 1e-9 * np.max(np.abs(ref.x_m))
        got[name] = r.metrics["dof1"]["E_T"]
    assert got["PID"] == pytest.approx(44.9, abs=0.1) and got["inverse"] == pytest.approx(7.47, abs=0.02)
    assert got["model-based"] == pytest.approx(9.39, abs=0.02) and got["H-inf"] == pytest.approx(2.54, abs=0.02)
    noisy = simulate_tracking(frame, ctrls["H-inf"], t, xd, noise_xm=1e-3, quantization=1e-4, seed=4)
    assert got["H-inf"] < noisy.metrics["dof1"]["E_T"] < 3 * got["H-inf"]
    late = simulate_tracking(frame, ctrls["H-inf"], t, xd, delay_samples=1)
    assert late.metrics["dof1"]["E_T"] > 1000
    with pytest.raises(SimulationDiverged):
        simulate_tracking(frame, ctrls["H-inf"], t, xd, delay_samples=1, divergence_factor=10.0)
    G2 = load_system(examples / "two_floor_eq8_4.toml")
    K2 = loopshape(G2, load_system(examples / "target_eq8_5.toml", "target")).discrete
    two = simulate_tracking(G2, K2, t, np.vstack([xd, xd]))
    assert set(two.metrics) == {"dof1", "dof2"} and max(m["E_T"] for m in two.metrics.values()) < 5


def test_damper_fast_path_equals_the_tick_loop(examples):
    """The assembled loop with the Bouc-Wen damper stepped beside it (back end "linear+damper")
    is the tick loop rearranged: every column equal to 1e-9 relative, for constant voltage and
    for the clipped-optimal LQG, with CR and Newmark (measured: 5e-13 to 1e-11)."""
    from rths_design.simulate import ClippedOptimalLQG
    G2 = load_system(examples / "two_floor_eq8_4.toml")
    K2 = loopshape(G2, load_system(examples / "target_eq8_5.toml", "target")).discrete
    gm = el_centro().scaled(0.1).resample(1024.0, 4.0)
    p = Partition.table_8_3(2)
    for kw in ({"damper_volts": 3.0}, {"semi_active": ClippedOptimalLQG(p.Mt, p.Ct, p.Kt)}):
        for integrator in ("cr", "newmark"):
            a = simulate_rths(p, G2, K2, gm, damper=TABLE_9_1, integrator=integrator, **kw)
            b = simulate_rths(p, G2, K2, gm, damper=TABLE_9_1, integrator=integrator, backend="tick", **kw)
            assert a.backend == "linear+damper" and b.backend == "tick"
            for c in b.frame.columns:
                scale = max(np.max(np.abs(b.frame[c])), 1e-30)
                assert np.max(np.abs(a.frame[c] - b.frame[c])) < 1e-9 * scale, c
