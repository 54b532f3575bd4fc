"""RTHS prediction (seed Ch. 3, 7.2, 8.3): sensitivity, continuous analysis, MDOF, files, CLI."""

import json

import control
import numpy as np
import pytest

from rths_design.cli import main
from rths_design.exceptions import FileFormatError, InputError
from rths_design.io import load_system, read_partition
from rths_design.rths import (
    Partition,
    continuous_unstable_poles,
    linearized_hybrid,
    max_allowable_delay,
    ratios,
    sampled_rths_loop,
    spectral_radius,
    stability_sweep,
    system_error,
)
from rths_design.synthesis import loopshape
from rths_design.synthesis.compensators import inverse_compensator, model_based_compensator, no_compensation


@pytest.fixture(scope="module")
def frame(examples):
    return load_system(examples / "frame_eq6_17.toml")


@pytest.fixture(scope="module")
def two_floor(examples):
    G = load_system(examples / "two_floor_eq8_4.toml")
    return G, loopshape(G, load_system(examples / "target_eq8_5.toml", "target"))


def test_max_allowable_delay_fig_7_3():
    """Seed Sec. 7.1: about 6.4 ms at 1 Hz and 1/3 ms at 25 Hz (seed-numbers.md: +/- 3%)."""
    assert max_allowable_delay(Partition.table_7_1(1.0)) == pytest.approx(6.4e-3, rel=0.03)
    assert max_allowable_delay(Partition.table_7_1(25.0)) == pytest.approx(0.34e-3, rel=0.03)


def test_eq_3_4_and_3_5_are_consistent():
    p = Partition.table_7_1(5.0)
    dt = max_allowable_delay(p)
    assert linearized_hybrid(p, 1.0, dt).damping == pytest.approx(0.0, abs=1e-9)
    assert linearized_hybrid(p, 1.0, 0.9 * dt).stable and not linearized_hybrid(p, 1.0, 1.1 * dt).stable
    alpha, beta, term = ratios(p)
    w2 = float(p.Kt[0, 0] / p.Mt[0, 0])
    assert term == pytest.approx(float(p.Me[0, 0]) * w2 - float(p.Ke[0, 0]), rel=1e-12)   # eq. 3.5
    h = linearized_hybrid(p)                     # perfect tracking is the reference structure
    assert h.frequency_hz == pytest.approx(5.0) and h.damping_ratio == pytest.approx(0.02)


@pytest.mark.parametrize("name, stable_at_8, stable_at_9", [
    ("inverse alpha 15", True, False),
    ("model-based alpha 17 (Tustin)", True, False),
    ("model-based alpha 17 (continuous)", True, False),
])
def test_continuous_analysis_fig_7_5(frame, name, stable_at_8, stable_at_9):
    """Seed Fig. 7.5 (confirmed in the lab): both compensators stable at 8 Hz, unstable at 9 Hz."""
    K = {"inverse alpha 15": inverse_compensator(15),
         "model-based alpha 17 (Tustin)": model_based_compensator(frame, 17),
         "model-based alpha 17 (continuous)": model_based_compensator(frame, 17, continuous=True)}[name]
    assert (continuous_unstable_poles(Partition.table_7_1(8.0), frame, K) == 0) == stable_at_8
    assert (continuous_unstable_poles(Partition.table_7_1(9.0), frame, K) == 0) == stable_at_9


def test_pid_alone_is_unstable_at_1_hz_in_both_analyses(frame):
    K = no_compensation()
    assert continuous_unstable_poles(Partition.table_7_1(1.0), frame, K) > 0
    assert spectral_radius(sampled_rths_loop(Partition.table_7_1(1.0), frame, K)) > 1


def _continuous_loop_poles(p, G, K):
    """Independent: eigenvalues of the assembled continuous loop (plant of relative degree >= 3)."""
    P, C = control.ss(G), control.ss(K)
    A, B, Cp = P.A, P.B, P.C
    assert np.allclose(Cp @ B, 0) and np.allclose(Cp @ A @ B, 0)
    Mn, Cn, Kn, Me, Ce, Ke = (float(getattr(p, k)[0, 0]) for k in ("Mn", "Cn", "Kn", "Me", "Ce", "Ke"))
    n, nk = P.nstates, C.nstates
    N = 2 + n + nk                               # [x, v, x_p, x_k]
    Bd, Bm, Dd, Dm = C.B[:, :1], C.B[:, 1:], C.D[0, 0], C.D[0, 1]
    xc = np.zeros((1, N))                        # x_c = Ck xk + Dd x + Dm C xp
    xc[0, 0] = Dd
    xc[0, 2:2 + n] = Dm * Cp
    xc[0, 2 + n:] = C.C
    M = np.zeros((N, N))
    M[0, 1] = 1.0
    fm = Ke * Cp + Ce * Cp @ A + Me * Cp @ A @ A
    M[1, 0], M[1, 1] = -Kn / Mn, -Cn / Mn
    M[1, 2:2 + n] = -fm / Mn
    M[2:2 + n] = np.hstack([np.zeros((n, 2)), A, np.zeros((n, nk))]) + B @ xc
    M[2 + n:, 0] = Bd[:, 0]
    M[2 + n:, 2:2 + n] = Bm @ Cp
    M[2 + n:, 2 + n:] += C.A
    return np.linalg.eigvals(M)


@pytest.mark.parametrize("f_hz", [1.0, 8.0, 9.0, 12.0, 20.0, 30.0])
def test_argument_principle_matches_eigenvalues(frame, f_hz):
    """The winding count equals the right half-plane eigenvalues of the assembled loop."""
    p = Partition.table_7_1(f_hz)
    for K in (model_based_compensator(frame, 17, continuous=True), loopshape(frame).controller):
        expected = int(np.sum(_continuous_loop_poles(p, frame, K).real > 0))
        assert continuous_unstable_poles(p, frame, K) == expected


def test_system_error_vanishes_for_an_ideal_actuator():
    """A 4.8 us actuator (three poles at 100 kHz) is 0.4% of delta_t_max at 5 Hz: E_SS ~ 0."""
    s = control.tf("s")
    ideal = 1 / (1 + s / (2 * np.pi * 1e5)) ** 3
    e = system_error(Partition.table_7_1(5.0), ideal, no_compensation())
    assert e.e_ss < 0.01 and e.f_rths_hz == pytest.approx(5.0, rel=0.01)
    # the same plant 20 times slower (96 us, 7% of delta_t_max): the damping loss shows in E_SS
    slow = 1 / (1 + s / (2 * np.pi * 5000)) ** 3
    assert system_error(Partition.table_7_1(5.0), slow, no_compensation()).e_ss > 0.05


def test_table_8_4_reference_modes():
    """Seed Table 8.4 from eq. 8.9 and Table 8.3 (within 1%)."""
    seed = {1: (1.38, 7.92), 2: (1.95, 11.21), 3: (2.41, 12.79), 4: (2.75, 15.85)}
    for c, modes in seed.items():
        p = Partition.table_8_3(c)
        assert np.allclose(p.frequencies_hz, modes, rtol=0.01)
        assert np.allclose(p.damping_ratios, 0.02, rtol=1e-9)
        assert np.all(np.linalg.eigvalsh(p.Mn) > 0)


def test_two_floor_hinf_loop(two_floor):
    """Configs 1-4 stable by both analyses and both integrators; the seed: unstable at 1500 kg."""
    G, d = two_floor
    for c in (1, 2, 3, 4):
        p = Partition.table_8_3(c)
        for integrator in ("cr", "newmark"):
            assert spectral_radius(sampled_rths_loop(p, G, d.discrete, integrator=integrator)) < 1
        assert continuous_unstable_poles(p, G, d.discrete) == 0
    fam = lambda m: Partition.two_floor(m, m)  # noqa: E731
    r = stability_sweep(G, d.discrete, np.arange(8000.0, 999.0, -500.0), fam,
                        parameter="mass per floor (kg)")
    assert 1500 < r.first_unstable <= r.limit < 2000


def test_extra_loop_delay_lowers_the_limit(frame):
    """Inverse compensation, alpha 15: sampled limit 9.4 Hz, and each sample of latency costs."""
    sweep = np.arange(1.0, 20.0, 0.5)
    limits = [stability_sweep(frame, inverse_compensator(15), sweep, delay_samples=k).limit
              for k in (0, 1, 2)]
    assert 9.0 < limits[0] < 10.0 and limits[0] > limits[1] > limits[2]


def test_one_sample_of_latency_destabilizes_the_hinf_tracking_loop(frame):
    """A finding, not a seed number: the Fs-in-feedback loop has no delay margin left.

    The tracking loop alone (no RTHS) of the seed-configuration design has
    spectral radius 0.989; one extra sample of loop delay makes it 1.0007, so
    the RTHS loop fails already at 1 Hz. A lab loop must run x_d -> x_c in
    the same tick.
    """
    d = loopshape(frame)
    r = stability_sweep(frame, d.discrete, [1.0], delay_samples=1)
    assert r.limit is None and 1.0 < r.measure[0] < 1.01


def test_newmark_loop_matches_a_literal_time_stepping(frame):
    """Average-acceleration Newmark with the force of the last measurement, stepped by hand."""
    p = Partition.table_7_1(5.0)
    K = loopshape(frame).discrete
    T = 1 / 1024
    loop = sampled_rths_loop(p, frame, K, integrator="newmark")
    rng = np.random.default_rng(7)
    ag = rng.standard_normal(300)
    y = control.forced_response(loop, np.arange(300) * T, ag[None, :]).outputs[0]
    P = control.ss(frame)
    Pz = control.sample_system(P, T, method="zoh")
    Mn, Cn, Kn, Me, Ce, Ke, Mt = (float(getattr(p, k)[0, 0]) for k in ("Mn", "Cn", "Kn", "Me", "Ce", "Ke", "Mt"))
    xp, xk = np.zeros(P.nstates), np.zeros(K.nstates)
    u = x = v = a = 0.0
    ref = []
    for g in ag:
        xm = (P.C @ xp).item()
        dx = P.A @ xp + P.B[:, 0] * u
        fm = Ke * xm + Ce * (P.C @ dx).item() + Me * (P.C @ P.A @ dx).item()
        F = -Mt * g - fm
        Kh = Kn + 2 * Cn / T + 4 * Mn / T ** 2
        Fh = F + Mn * (4 * x / T ** 2 + 4 * v / T + a) + Cn * (2 * x / T + v)
        xn = Fh / Kh
        an = 4 * (xn - x) / T ** 2 - 4 * v / T - a
        vn = v + T / 2 * (a + an)
        xc = (K.C @ xk).item() + K.D[0, 0] * xn + K.D[0, 1] * xm
        xk = K.A @ xk + K.B[:, 0] * xn + K.B[:, 1] * xm
        xp = Pz.A @ xp + Pz.B[:, 0] * xc
        u = xc
        ref.append(xn)
        x, v, a = xn, vn, an
    assert np.max(np.abs(y - np.array(ref))) <= 1e-9 * np.max(np.abs(ref))


def test_partition_files(tmp_path, examples):
    spec = read_partition(examples / "partition_table7_1.toml")
    assert spec.sweep[0] == 1.0 and spec.sweep[-1] == 40.0 and len(spec.shown) == 3
    spec2 = read_partition(examples / "partition_two_floor.toml")
    assert [round(f, 2) for f in spec2.shown[0][1].frequencies_hz] == [1.38, 7.93]
    f = tmp_path / "e.toml"
    f.write_text('[partition]\nfamily = "explicit"\n[partition.numerical]\nM = 1.0\nC = 0.1\nK = 10.0\n'
                 '[partition.experimental]\nM = 0.0\nC = 0.0\nK = 100.0\n')
    assert read_partition(f).shown[0][1].frequencies_hz[0] == pytest.approx(np.sqrt(110) / (2 * np.pi))
    for text, key in [('[partition]\nfamily = "x"\n', "partition.family"),
                      ('[partition]\nfamily = "table_7_1"\nsweep = {start = 1, stop = 60, step = 1}\n',
                       "partition.sweep"),
                      ('[partition]\nfamily = "table_7_1"\nsweep = {start = 1, stop = 5, step = -1}\n',
                       "partition.sweep.step"),
                      ('[partition]\nfamily = "table_7_1"\nMe = "heavy"\n', "partition.Me"),
                      ('[partition]\nfamily = "two_floor"\nKs = [[1.0]]\n', "partition.Ks"),
                      ('[partition]\nfamily = "table_7_1"\nbogus = 1\n', "partition.bogus"),
                      ('[other]\n', "other")]:
        f.write_text(text)
        with pytest.raises(FileFormatError, match=rf"\[{key}\]"):
            read_partition(f)


def test_analyze_command(examples, tmp_path, capsys):
    ctrl = tmp_path / "k.json"
    assert main(["design", str(examples / "frame_eq6_17.toml"), "--out", str(ctrl),
                 "--filter-cutoff", "90", "--bandwidth", "100", "--seed-settings"]) == 0
    part = tmp_path / "p.toml"
    part.write_text('[partition]\nfamily = "table_7_1"\nsweep = [1.0, 10.0, 25.0]\nshow = [25.0]\n')
    out = tmp_path / "a.json"
    assert main(["analyze", str(examples / "frame_eq6_17.toml"), "--controller", str(ctrl),
                 "--partition", str(part), "--json", str(out), "--plot", str(tmp_path / "a.png")]) == 0
    text = capsys.readouterr().out
    assert "stable over the whole sweep" in text and "CR next-step" in text
    rec = json.loads(out.read_text())
    assert rec["shown"][0]["sampled"]["stable"] is True
    assert rec["sweeps"]["sampled"]["limit"] == 25.0
    assert (tmp_path / "a.png").stat().st_size > 10000
    # a two-actuator partition with a one-actuator plant is refused, in one line
    assert main(["analyze", str(examples / "frame_eq6_17.toml"), "--controller", str(ctrl),
                 "--partition", str(examples / "partition_two_floor.toml")]) == 2
    err = capsys.readouterr().err
    assert "degree(s) of freedom" in err and err.count("\n") == 1


def test_continuous_analysis_refuses_an_unstable_controller(frame):
    K = control.ss([[1.5]], [[1.0, 0.0]], [[1.0]], [[1.0, 0.0]], 1 / 1024)
    with pytest.raises(InputError, match="stable controller"):
        continuous_unstable_poles(Partition.table_7_1(1.0), frame, K)
