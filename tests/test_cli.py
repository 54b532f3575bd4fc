"""The command line (docs/interfaces.md section 4): exit codes and one-line messages."""

import json
import subprocess
import sys

import pytest
from hypothesis import given
from hypothesis import strategies as st

from rths_design import __version__
from rths_design.cli import main


def test_help_and_version(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in ("info", "convert", "design", "identify", "pdc", "analyze", "simulate", "diagnose"):
        assert command in out
    assert main(["--version"]) == 0
    assert __version__ in capsys.readouterr().out


def test_no_command_prints_help_and_exits_2(capsys):
    assert main([]) == 2


def test_info_on_the_table_4_1_actuator(examples, tmp_path, capsys):
    out_json = tmp_path / "info.json"
    assert main(["info", str(examples / "actuator_table4_1.toml"), "--json", str(out_json)]) == 0
    text = capsys.readouterr().out
    assert "30.75" in text and "54.49" in text and "stable" in text
    rec = json.loads(out_json.read_text())
    assert rec["order"] == 4 and abs(rec["dc_gain"][0][0] - 1) < 1e-5


def test_info_reports_the_eq_6_17_delay(examples, capsys):
    assert main(["info", str(examples / "frame_eq6_17.toml")]) == 0
    assert "12.5 ms" in capsys.readouterr().out


def test_convert_round_trip(examples, tmp_path, capsys):
    assert main(["convert", str(examples / "two_floor_eq8_4.toml"), str(tmp_path / "g.mat")]) == 0
    assert main(["convert", str(tmp_path / "g.mat"), str(tmp_path / "g.json")]) == 0
    doc = json.loads((tmp_path / "g.json").read_text())
    assert doc["plant"]["G11"]["num"] == [2.83e9]


@pytest.mark.parametrize("argv", [
    ["design", "examples/frame_eq6_17.toml"],
    ["identify", "data.csv", "--poles", "4"],
    ["pdc", "examples/actuator_table4_1.toml", "--param", "Kp"],
    ["analyze", "x"], ["simulate", "x"],
    ["diagnose", "--model", "m.toml", "--data", "d.csv"],
])
def test_planned_commands_exit_2_with_a_message(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "not available" in err and "Traceback" not in err and err.count("\n") == 1


def test_bad_file_exits_2_with_one_line_naming_file_and_key(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[plant]\nnum = [1]\nden = [1, nan]\n")
    assert main(["info", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "plant.den[1]" in err and err.count("\n") == 1


def test_usage_error_exits_2(capsys):
    assert main(["info"]) == 2
    assert main(["info", "x.toml", "--band", "10:1"]) == 2
    assert main(["frobnicate"]) == 2


@given(st.binary(max_size=120))
def test_cli_exits_2_on_any_malformed_bytes(tmp_path_factory, data):
    path = tmp_path_factory.mktemp("cli") / "plant.toml"
    path.write_bytes(data)
    code = main(["info", str(path)])
    assert code in (0, 2)


def test_console_script_runs_as_a_process(examples):
    """The installed entry point, as a lab engineer runs it (no traceback on bad input)."""
    ok = subprocess.run([sys.executable, "-m", "rths_design", "info", str(examples / "spring_eq6_14.toml")],
                        capture_output=True, text=True, timeout=120)
    assert ok.returncode == 0 and "17.3 ms" in ok.stdout
    bad = subprocess.run([sys.executable, "-m", "rths_design", "info", "does-not-exist.toml"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "does-not-exist.toml" in bad.stderr and "Traceback" not in bad.stderr
