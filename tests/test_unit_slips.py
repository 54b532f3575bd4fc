"""Unit slips refused, and margins that do not exist said in words (rths_design.validation, module
docstring: "far").

A rate in the wrong unit is a valid positive number: ``design --fs 1.024`` used to exit 0 with
"plant: bandwidth 0.512 Hz" (the Nyquist rate, not eq. (6.17)'s 20.9 Hz), a closed loop of zeros
and "phase margin inf deg at nan Hz", and write a controller. Every command with a plant and a
rate now refuses a rate below twice the plant's bandwidth (a record's rate also at 1e4 times it
or more) with exit status 2, one line on stderr naming the flag and the reason, and no output.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
from cli_in_process import run_main

from rths_design.design.robustness import Robustness, loop_margins, margin_text
from rths_design.exceptions import ParameterError
from rths_design.io import write_record
from rths_design.validation import RECORD_RATE_RATIO_MAX, check_plant_rate, plant_bandwidth_hz

#: Seed eq. (6.17): 4.52e9 / (s^4 + 577 s^3 + 2.68e5 s^2 + 6.28e7 s + 4.93e9).
EQ6_17_DEN = [1, 577, 2.68e5, 6.28e7, 4.93e9]
G = control.tf([4.52e9], EQ6_17_DEN)


def _eq6_17_bandwidth_hz() -> float:
    """The -3 dB frequency of eq. (6.17) from its polynomial, not from a frequency grid: with a
    constant numerator ``|G(jw)|^2 = |G(0)|^2 / 2`` is ``|D(jw)|^2 = 2 D(0)^2``, a polynomial in
    ``w`` whose smallest positive real root is the bandwidth."""
    d = np.poly1d(EQ6_17_DEN)
    jw = np.poly1d([1j, 0])
    mag2 = d(jw) * np.poly1d(np.conj(d.coeffs))(np.poly1d([-1j, 0]))     # D(jw) conj(D(jw)), real coefficients
    roots = (np.poly1d(mag2.coeffs.real) - 2 * EQ6_17_DEN[-1] ** 2).roots
    w = min(r.real for r in roots if abs(r.imag) < 1e-6 * abs(r) and r.real > 0)
    return w / (2 * math.pi)


def _refused(rc, err, *needles):
    assert rc == 2, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    for n in needles:
        assert n in err, err


# -- the library check ---------------------------------------------------------------------------

def test_bandwidth_is_the_plants_whatever_the_rate():
    """Against exact references: eq. (6.17)'s -3 dB point from its polynomial (to 1e-6: the
    bisection stops at 1e-9 in log f); a first-order lag's corner; a 2nd-order Butterworth's
    cutoff (-3 dB exactly there); the widest diagonal entry of a diagonal MIMO plant; none for an
    integrator, infinite for a static gain."""
    ref = _eq6_17_bandwidth_hz()
    assert 20.8 < ref < 21.0                                  # seed Sec. 6.3 reads about 21 Hz off Fig. 6.9
    assert plant_bandwidth_hz(G) == pytest.approx(ref, rel=1e-6)
    assert plant_bandwidth_hz(control.tf([1.0], [1 / (2 * math.pi * 7.0), 1.0])) == pytest.approx(7.0, rel=1e-6)
    wc = 2 * math.pi * 50.0
    assert plant_bandwidth_hz(control.tf([wc ** 2], [1.0, math.sqrt(2) * wc, wc ** 2])) == pytest.approx(50.0, rel=1e-6)
    mimo = control.tf([[[1.0], [0.0]], [[0.0], [1.0]]],
                      [[[1 / (2 * math.pi * 3.0), 1.0], [1.0]], [[1.0], [1 / (2 * math.pi * 30.0), 1.0]]])
    assert plant_bandwidth_hz(mimo) == pytest.approx(30.0, rel=1e-6)
    assert plant_bandwidth_hz(control.tf([1.0], [1.0, 0.0])) is None
    assert plant_bandwidth_hz(control.tf([2.0], [1.0])) == math.inf


def test_the_bounds_are_twice_the_bandwidth_and_1e4_times_it_for_a_record():
    bw = plant_bandwidth_hz(G)
    assert check_plant_rate(2 * bw, G) == 2 * bw                                     # the boundary itself
    with pytest.raises(ParameterError, match=r"below twice the plant's 20.9 Hz bandwidth"):
        check_plant_rate(2 * bw * (1 - 1e-6), G)
    assert check_plant_rate(1e9, G) == 1e9                                           # a loop rate: no ceiling here
    for daq in (1024.0, 2048.0, 10240.0, 51200.0):                                   # a DAQ faster than the loop
        assert check_plant_rate(daq, G, "r.csv", record=True) == daq
    with pytest.raises(ParameterError, match=r"^r\.csv: a sample rate of .* times the model's"):
        check_plant_rate(RECORD_RATE_RATIO_MAX * bw, G, "r.csv", record=True, source="the model")
    assert check_plant_rate(0.01, control.tf([1.0], [1.0, 0.0])) == 0.01             # no bandwidth: no bound
    with pytest.raises(ParameterError, match="positive sampling rate"):
        check_plant_rate(-1024.0, G, "--fs")


# -- the commands ----------------------------------------------------------------------------------

SLIP = "--fs: 1.024 Hz is below twice the plant's 20.9 Hz bandwidth (41.9 Hz); the rate is in Hz"


@pytest.mark.parametrize("extra", [
    [],                                                        # the default loop-shaping design
    ["--seed-settings"],
    ["--method", "inverse", "--alpha", "15"],
    ["--optimize", "--partition", "{examples}/partition_table7_1.toml", "--budget", "8"],
], ids=["default", "seed-settings", "inverse", "optimize"])
def test_design_refuses_a_rate_in_khz(extra, examples, tmp_path):
    extra = [x.format(examples=examples) for x in extra]
    rc, out, err = run_main(["design", str(examples / "frame_eq6_17.toml"), "--fs", "1.024", "--out", "k.json",
                             "--json", "s.json", *extra], tmp_path)
    _refused(rc, err, SLIP, "1.024 kHz would be 1024")
    assert not list(tmp_path.iterdir())                        # no controller, no summary
    assert "bandwidth 0.512" not in out


def test_excite_refuses_a_rate_below_the_plants_band(examples, tmp_path):
    rc, _, err = run_main(["excite", str(examples / "frame_eq6_17.toml"), "--out", "r.csv", "--fs", "10.24",
                           "--band", "0.5:4", "--duration", "60"], tmp_path)
    _refused(rc, err, "--fs: 10.24 Hz is below twice the plant's 20.9 Hz bandwidth", "10.24 kHz would be 10240")
    assert not (tmp_path / "r.csv").exists()


@pytest.fixture()
def record(tmp_path):
    """A 1024 Hz white-noise record of eq. (6.17) (exact ZOH response), time column in seconds."""
    fs, n = 1024.0, 2048
    t = np.arange(n) / fs
    x_c = 0.05 * np.random.default_rng(0).standard_normal(n)
    x_m = control.forced_response(control.c2d(control.ss(G), 1 / fs, "zoh"), T=t, U=x_c).outputs
    write_record(tmp_path / "r.csv", t, {"x_c": x_c, "x_m": np.ravel(x_m)})
    return tmp_path / "r.csv"


@pytest.mark.parametrize("extra, needles", [
    (["--fs", "1.024"], ["r.csv: --fs: a sample rate of 1.024 Hz is below twice the model's 20.9 Hz bandwidth",
                         "(1.024 kHz would be 1024, or a time column in ms read as seconds?)"]),
    (["--units", "t=ms"], ["r.csv: its time column: a sample rate of 1.024e+06 Hz is 48,921 times the model's "
                           "20.9 Hz bandwidth (at most 10,000 for a record)", "a time column in seconds read as ms?"]),
], ids=["1.024 Hz", "1.024 MHz"])
def test_diagnose_refuses_a_record_at_an_implausible_rate(record, extra, needles, examples, tmp_path):
    rc, _, err = run_main(["diagnose", "--model", str(examples / "frame_eq6_17.toml"), "--data", str(record),
                           "--out", "m.toml", "--json", "d.json", *extra], tmp_path)
    _refused(rc, err, *needles)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


# -- margins in words ------------------------------------------------------------------------------

def test_an_integrator_free_loop_without_gain_crossover_says_so():
    """eq. (6.17) (no integrator, |G| <= 0.917) with the static controller x_c = 0.5 (x_d - x_m): the
    loop gain 0.5 |G_zoh| never reaches 1 and its phase crosses -180 deg, so there is a gain
    margin, no phase margin and no crossover."""
    K = control.ss([], [], [], [[0.5, -0.5]], 1 / 1024)
    d = loop_margins(G, K)[0]
    assert d["phase_margin_deg"] == math.inf and math.isnan(d["crossover_hz"])
    # the gain margin, independently: python-control's ZOH of eq. (6.17), where its phase crosses -180 deg
    f = np.linspace(1.0, 511.0, 200001)
    gz = np.ravel(control.c2d(control.ss(G), 1 / 1024, "zoh")(np.exp(2j * np.pi * f / 1024)))
    k = int(np.flatnonzero(np.diff(np.unwrap(np.angle(gz)) < -np.pi))[0])
    assert d["gain_margin_db"] == pytest.approx(-20 * math.log10(0.5 * abs(gz[k])), abs=0.01)
    text = margin_text(d)
    assert text.endswith("phase margin none (no gain crossover: |loop| never crosses 1)")
    r = Robustness(margin=0.5, set_label="s", members=1, worst_spectral_radius=0.9, worst_member="m", loops=(d,))
    line = r.lines()[1]
    assert "no gain crossover" in line and "inf" not in line and "nan" not in line


def test_a_design_whose_loop_never_crosses_0_db_prints_no_inf_or_nan(examples, tmp_path):
    """A target of DC gain 0.5 (50 Hz first-order): G H follows it, so the loop never crosses 0 dB;
    the design is written (it is safe) and its margin line says so in words."""
    (tmp_path / "low.toml").write_text("[target]\nnum = [0.5]\nden = [0.0031831, 1.0]\n")
    rc, out, err = run_main(["design", str(examples / "frame_eq6_17.toml"), "--target", "low.toml",
                             "--out", "k.json"], tmp_path)
    assert rc == 0, err
    assert "loop 1: gain margin" in out and "phase margin none (no gain crossover" in out
    words = out.replace(",", " ").replace(";", " ").replace("(", " ").replace(")", " ").split()
    assert "inf" not in words and "nan" not in words
    assert (tmp_path / "k.json").exists()
