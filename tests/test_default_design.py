"""The default design: plant-aware settings, a margin floor, robustness it proves (issue: safe
defaults on plants that are not the seed's).

The loop margins are checked against what they predict, found independently: the plant gain
and the extra pure delay at which the sampled tracking loop's spectral radius reaches 1
(bisection on the loop's eigenvalues, not on the frequency response the margins read). The
perturbation set is checked against its definition. The seed's three plants carry the issue's
figures; the family of plants not the seed's is in ``studies/default_design.py`` (quick in
tests/test_studies.py, whole in the slow test there).
"""

from __future__ import annotations

import json
import math

import control
import numpy as np
import pytest

from rths_design.cli import main
from rths_design.delays import delayed_discrete
from rths_design.design import MIN_MARGIN, chirp_tracking_error, default_design, loop_margins
from rths_design.io import load_controller, load_system
from rths_design.lti import tracking_loop
from rths_design.signals import chirp
from rths_design.synthesis import loopshape, zoh
from rths_design.uncertainty import perturbation_set

EQ_6_17 = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])


def _rho(P, K, delays=None):
    Pd = delayed_discrete(P, delays, 1 / K.dt) if delays is not None else zoh(P, 1 / K.dt)
    return float(np.max(np.abs(np.linalg.eigvals(tracking_loop(Pd, K).A))))


def _critical(f, lo, hi, n=50):
    """Bisection for the parameter at which ``f`` (spectral radius) crosses 1 (lo stable)."""
    for _ in range(n):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 1 else (lo, mid)
    return 0.5 * (lo + hi)


def test_loop_margins_are_the_gain_and_delay_that_destabilize_the_loop():
    """Seed design on eq. (6.17): the gain margin is the plant gain at which the sampled loop
    goes unstable (to 0.02 dB: the 6000-point grid's interpolation), the phase margin over
    360 f_c the extra delay that does (to 2%: the delay also moves the gain crossover's phase
    elsewhere). Measured: 1.31 dB (gain x 1.163) and 10.4 deg at 31.7 Hz (0.91 ms)."""
    K = loopshape(EQ_6_17).discrete
    d = loop_margins(EQ_6_17, K)[0]
    g = _critical(lambda x: _rho(x * EQ_6_17, K), 1.0, 3.0)
    assert abs(20 * math.log10(g) - d["gain_margin_db"]) < 0.02
    tau = _critical(lambda t: _rho(EQ_6_17, K, [t]), 0.0, 0.005)
    assert d["phase_margin_deg"] / (360 * d["crossover_hz"]) == pytest.approx(tau, rel=0.02)


def test_loop_at_a_time_margins_of_a_coupled_plant():
    """Eq. (8.4) with the eq. (8.5) target: loop 1's gain margin is the gain on input 1 alone
    (input 2 unchanged, its loop closed) at which the loop goes unstable."""
    G = load_system("examples/two_floor_eq8_4.toml")
    K = loopshape(G, load_system("examples/target_eq8_5.toml", "target")).discrete
    d = loop_margins(G, K)
    S = control.ss(G)

    def one(g):
        return _rho(control.ss(S.A, S.B @ np.diag([g, 1.0]), S.C, S.D), K)
    g = _critical(one, 1.0, 3.0)
    assert abs(20 * math.log10(g) - d[0]["gain_margin_db"]) < 0.02


def test_perturbation_set_is_what_it_says():
    """Corners: DC gain x 0.85 / 1.15 exactly, every pole and zero frequency x 0.95 / 1.05 with
    its damping; draws inside the ranges; seeded; MIMO: modes scaled, each input's DC column
    scaled by its gain."""
    G = EQ_6_17 * control.tf([1 / (2 * np.pi * 2.0), 1], [1 / (2 * np.pi * 2.2), 1])
    s = perturbation_set(G, draws=20, seed=3)
    assert len(s.plants) == 8 + 20
    p0, z0 = np.sort_complex(G.poles()), np.sort_complex(G.zeros())
    for label, P in zip(s.labels[:8], s.plants[:8]):
        g = 0.85 if "x 0.850" in label else 1.15
        kp = 0.95 if "poles -5%" in label else 1.05
        kz = 0.95 if "zeros -5%" in label else 1.05
        assert float(P.dcgain() / G.dcgain()) == pytest.approx(g, rel=1e-9)
        assert np.allclose(np.sort_complex(P.poles()), kp * p0, rtol=1e-7)
        assert np.allclose(np.sort_complex(P.zeros()), kz * z0, rtol=1e-7)
    for P in s.plants[8:]:
        r = np.abs(np.sort(np.abs(P.poles())) / np.sort(np.abs(p0)))
        assert np.all((r > 0.95 - 1e-9) & (r < 1.05 + 1e-9))
        assert 0.85 - 1e-9 < float(P.dcgain() / G.dcgain()) < 1.15 + 1e-9
    again = perturbation_set(G, draws=20, seed=3)
    assert all(np.allclose(a.dcgain(), b.dcgain()) for a, b in zip(s.plants, again.plants))
    other = perturbation_set(G, draws=20, seed=4)
    assert not np.allclose(other.plants[10].dcgain(), s.plants[10].dcgain())
    G2 = load_system("examples/two_floor_eq8_4.toml")
    m = perturbation_set(G2, draws=2)
    lam = np.sort(np.abs(control.ss(G2).poles()))
    corner = m.plants[0]                                         # gain x 0.85, poles -5%
    assert np.allclose(np.sort(np.abs(corner.poles())), 0.95 * lam, rtol=1e-6)


@pytest.fixture(scope="module")
def seed_plants():
    return {"eq. (6.14)": (load_system("examples/spring_eq6_14.toml"), None),
            "eq. (6.17)": (load_system("examples/frame_eq6_17.toml"), None),
            "eq. (8.4)": (load_system("examples/two_floor_eq8_4.toml"),
                          load_system("examples/target_eq8_5.toml", "target"))}


def test_default_tracks_like_the_seed_on_its_plants_with_the_margin_the_seed_lacks(seed_plants):
    """Issue figure: on eqs. (6.14), (6.17), (8.4) the default design's chirp E_T is within 1 pp
    of the seed's settings', with an NCF margin of at least 0.05 and a sampled loop stable over
    the default set (the seed's designs: margins 0.049 / 0.073 / 0.040, unstable at +15% gain).
    Measured: 2.51 / 2.06 / 3.03% against 2.54 / 2.54 / 2.72%."""
    _, x_d = chirp()
    for name, (G, Gd) in seed_plants.items():
        seed = chirp_tracking_error(G, loopshape(G, Gd).discrete, x_d)
        d = default_design(G)
        assert d.robustness.margin >= MIN_MARGIN and d.robustness.worst_spectral_radius < 1, name
        assert d.e_t <= seed + 1.0, (name, d.e_t, seed)


def test_seed_settings_reproduce_todays_controllers(tmp_path, seed_plants, capsys):
    """Issue figure: ``--seed-settings`` writes the controller the seed's settings give, to the
    bit, and reports the margin floor without enforcing it."""
    files = {"eq. (6.14)": ["examples/spring_eq6_14.toml"], "eq. (6.17)": ["examples/frame_eq6_17.toml"],
             "eq. (8.4)": ["examples/two_floor_eq8_4.toml", "--target", "examples/target_eq8_5.toml"]}
    for name, argv in files.items():
        out = tmp_path / "k.json"
        assert main(["design", *argv, "--seed-settings", "--out", str(out)]) == 0
        G, Gd = seed_plants[name]
        ref = loopshape(G, Gd).discrete
        K = load_controller(out)
        for a in "ABCD":
            assert np.array_equal(getattr(K, a), getattr(ref, a)), (name, a)
    text = capsys.readouterr().out
    assert "below the floor 0.05: exported because the seed's settings were asked for" in text


def test_default_prints_and_records_its_robustness(tmp_path, capsys):
    """Every design prints and records the margin, the worst spectral radius over the set and
    each loop's gain and phase margins."""
    out, summ = tmp_path / "k.json", tmp_path / "s.json"
    assert main(["design", "examples/frame_eq6_17.toml", "--out", str(out), "--json", str(summ)]) == 0
    text = capsys.readouterr().out
    assert "rule: target bandwidth at most" in text and "robustness: NCF margin b(G, H Fs)" in text
    assert "loop 1: gain margin" in text and "stable on all" in text
    rec = json.loads(summ.read_text())["robustness"]
    assert rec["ncf_margin"] >= MIN_MARGIN and rec["set_worst_spectral_radius"] < 1 and rec["set_members"] == 60
    from rths_design.io import read_controller
    assert read_controller(out).design["robustness"]["loop_margins"][0]["gain_margin_db"] > 0


def test_a_safe_loop_that_hardly_tracks_says_so(tmp_path, capsys):
    """16 ms of pure delay on eq. (6.17): the default keeps its margin, and the output warns
    that its chirp E_T (above POOR_TRACKING_PCT) is poor; without the delay, no warning."""
    from rths_design.design.defaults import POOR_TRACKING_PCT
    p = tmp_path / "d16.toml"
    p.write_text("[plant]\nnum = [4.52e9]\nden = [1, 577, 2.68e5, 6.28e7, 4.93e9]\ninput_delay = 0.016\n")
    assert main(["design", str(p), "--out", str(tmp_path / "k.json")]) == 0
    text = capsys.readouterr().out
    e_t = float(text.split("chirp E_T ")[1].split("%")[0])
    assert e_t >= POOR_TRACKING_PCT and "warning: chirp E_T" in text
    assert main(["design", "examples/frame_eq6_17.toml", "--out", str(tmp_path / "k0.json")]) == 0
    assert "warning" not in capsys.readouterr().out


def test_no_setting_reaching_the_floor_exits_1_and_writes_nothing(tmp_path, capsys):
    """A floor no setting reaches: exit 1, 'numerical failure: margin ... below 0.9', the best
    setting named, no controller file."""
    out = tmp_path / "k.json"
    assert main(["design", "examples/frame_eq6_17.toml", "--min-margin", "0.9", "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "numerical failure: margin" in err and "below 0.9" in err and "the best: f_b" in err
    assert not out.exists()


def test_a_given_uncertainty_set_is_the_set_checked(tmp_path, capsys):
    """``--uncertainty`` without ``--optimize``: its members are the set the loop must hold on."""
    assert main(["design", "examples/frame_eq6_17.toml", "--uncertainty", "examples/uncertainty_kp_table7_2.toml",
                 "--out", str(tmp_path / "k.json")]) == 0
    assert "over examples/uncertainty_kp_table7_2.toml (" in capsys.readouterr().out
