"""Every study script runs on reduced settings, so none can rot (style.md)."""

import pytest

from studies import STUDIES


@pytest.mark.parametrize("name", sorted(STUDIES))
def test_study_runs_quick(tmp_path, name):
    result = STUDIES[name].run(tmp_path, quick=True)
    page = (tmp_path / name / "README.md").read_text()
    assert "| quantity | seed | ours | note |" in page
    for line in page.splitlines():
        if line.startswith("!["):
            assert (tmp_path / name / line.split("(")[1].rstrip(")")).stat().st_size > 1000
    assert result["report"].endswith("README.md")


def test_ch4_numbers_are_the_seeds(tmp_path):
    """seed-numbers.md figures, as the study reports them."""
    r = STUDIES["ch4_actuator"].run(tmp_path, quick=True)
    assert abs(r["dc_gain"] - 1) < 1e-5 and r["stable"]
    assert 12 <= r["delay_eq6_17_ms"] <= 13
    assert r["peak_by_kp"][4.5] > r["peak_by_kp"][3.0] > r["peak_by_kp"][1.5]
    assert r["friction_gap_pct"][0.01] > r["friction_gap_pct"][0.1]


def test_ch6_numbers(tmp_path):
    """The loop-shaping study reports the figures the tests check (reduced sweep)."""
    r = STUDIES["ch6_hinf"].run(tmp_path, quick=True)
    assert abs(r["sp93_gamma_min"] - 2.34) < 0.01 and abs(r["eq616_gamma_min"] - 1.657) < 0.005
    assert r["band_lag_deg"] < 3 and r["mimo_coupling"] < 0.1 and r["g_on_rho"] < 1
    limits = r["rths_limit_hz"]
    assert limits["no outer loop"] is None
    assert limits["retuned (Fs 90 Hz, f_b = 100 Hz)"] >= 25
