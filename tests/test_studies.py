"""Every study script runs on reduced settings, so none can rot (style.md)."""

import pytest

from studies import STUDIES


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    """Run each study once (reduced settings) and hand out ``(result, out_dir)``."""
    cache = {}

    def get(name):
        if name not in cache:
            out = tmp_path_factory.mktemp(name)
            cache[name] = (STUDIES[name].run(out, quick=True), out / name)
        return cache[name]
    return get


@pytest.mark.parametrize("name", sorted(STUDIES))
def test_study_runs_quick(quick, name):
    result, out = quick(name)
    page = (out / "README.md").read_text()
    assert "| quantity | seed | ours | note |" in page
    for line in page.splitlines():
        if line.startswith("!["):
            assert (out / line.split("(")[1].rstrip(")")).stat().st_size > 1000
    assert result["report"].endswith("README.md")


def test_ch4_numbers_are_the_seeds(quick):
    """seed-numbers.md figures, as the study reports them."""
    r, _ = quick("ch4_actuator")
    assert abs(r["dc_gain"] - 1) < 1e-5 and r["stable"]
    assert 12 <= r["delay_eq6_17_ms"] <= 13
    assert r["peak_by_kp"][4.5] > r["peak_by_kp"][3.0] > r["peak_by_kp"][1.5]
    assert r["friction_gap_pct"][0.01] > r["friction_gap_pct"][0.1]


def test_ch6_numbers(quick):
    """The loop-shaping study reports the figures the tests check (reduced sweep)."""
    r, _ = quick("ch6_hinf")
    assert abs(r["sp93_gamma_min"] - 2.34) < 0.01 and abs(r["eq616_gamma_min"] - 1.657) < 0.005
    assert r["band_lag_deg"] < 3 and r["mimo_coupling"] < 0.1 and r["g_on_rho"] < 1
    limits = r["rths_limit_hz"]
    assert limits["no outer loop"] is None
    assert limits["retuned (Fs 90 Hz, f_b = 100 Hz)"] >= 25


def test_ch7_numbers(quick):
    """The prediction study reproduces the seed's Fig. 7.5 verdicts on its reduced sweep."""
    r, _ = quick("ch7_prediction")
    cont, samp = r["limits"]["none (PID only)"]
    assert cont is None and samp is None
    assert 8.0 <= r["limits"]["inverse, alpha 15"][0] < 9.0
    assert 8.0 <= r["limits"]["model-based, alpha 17"][0] < 9.0
    assert 1500 < r["mass_limit_kg"][0] < 2000


def test_ch4_uncertainty_numbers(quick):
    r, _ = quick("ch4_uncertainty")
    assert 1.0 < r["pdc"]["Kp"]["unstable_from"] <= 1.5
    assert r["pdc"]["k"]["unstable_from"] is None
    assert r["cover_excess_db"] < 3.0


def test_ch6_tracking_ranking(quick):
    r, _ = quick("ch6_tracking")
    s = r["spring"]
    assert s["PID"] > 2.5 * max(s["MRAC"], s["inverse"]) and min(s["MRAC"], s["inverse"]) > s["H-inf"]
    assert 15 <= r["alpha_inv"]["spring"] <= 20 and 12 <= r["alpha_inv"]["frame"] <= 17


def test_ch7_simulation_agrees_with_the_prediction(quick):
    r, _ = quick("ch7_simulation")
    assert all(not m for m in r["mismatches"].values())
    assert r["first_growing_mass_kg"] is not None and 1500 <= r["first_growing_mass_kg"] < 2000
    # Sec. 9.3: Phase II follows Phase I closely; the damper linearized into the config-4 split
    # takes the sampled loop past its limit (seed Table 9.5: config 4 unstable), config 1 not
    assert max(r["hybrid"][(2, 2)][0]) < 3.0
    assert r["damper_radius"]["4@3V"] > 1.0 > r["damper_radius"]["1@3V"]
