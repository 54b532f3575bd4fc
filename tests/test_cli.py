"""The command line (docs/interfaces.md section 4): exit codes and one-line messages."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from cli_in_process import run_main

from rths_design import __version__
from rths_design.cli import main
from rths_design.io import load_controller, load_system
from rths_design.synthesis import loopshape


def test_help_and_version(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for command in ("info", "convert", "design", "identify", "pdc", "analyze", "simulate", "diagnose", "export"):
        assert command in out
    assert main(["--version"]) == 0
    assert __version__ in capsys.readouterr().out


def test_top_level_help_imports_no_numerical_library():
    """``rths-design --help`` and ``--version`` build the parser before any command module: in a fresh
    interpreter they load none of numpy, scipy, python-control, matplotlib or numba (they took 3.5 s
    when the parser's module imported the file readers)."""
    code = ("import sys, contextlib, io\n"
            "from rths_design.cli.main import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    assert main(['--help']) == 0\n"
            "print(sorted(m for m in ('numpy', 'scipy', 'control', 'matplotlib', 'numba') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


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
    ["diagnose", "--model", "m.toml", "--data", "d.csv"],
])
def test_missing_files_exit_2_with_a_message(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "m.toml" in err and "Traceback" not in err and err.count("\n") == 1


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


def test_design_writes_a_verified_controller_that_loads_back(examples, tmp_path, capsys):
    out, summ, fig = tmp_path / "k.json", tmp_path / "s.json", tmp_path / "f.png"
    argv = ["design", str(examples / "frame_eq6_17.toml"), "--out", str(out), "--json", str(summ),
            "--plot", str(fig), "--seed-settings"]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "gamma_min" in text and "10 states" in text and "x_c, x_m in inches" in text
    doc = json.loads(out.read_text())
    assert doc["kind"] == "hinf-loopshaping" and doc["fs"] == 1024.0
    assert doc["inputs"] == ["x_d", "x_m"] and doc["outputs"] == ["x_c"]
    assert doc["design"]["gamma"] > doc["design"]["gamma_min"]
    rec = json.loads(summ.read_text())
    assert [row["f_hz"] for row in rec["closed_loop"]] == [1.0, 5.0, 10.0, 20.0, 25.0]
    assert fig.stat().st_size > 10000
    K = load_controller(out)
    d = loopshape(load_system(examples / "frame_eq6_17.toml"))
    assert np.array_equal(K.A, d.discrete.A) and np.array_equal(K.D, d.discrete.D)


def test_design_mimo_and_physical_plants(examples, tmp_path, capsys):
    out = tmp_path / "k2.mat"
    assert main(["design", str(examples / "two_floor_eq8_4.toml"), "--target",
                 str(examples / "target_eq8_5.toml"), "--out", str(out)]) == 0
    assert "largest coupling" in capsys.readouterr().out
    K = load_controller(out)
    assert K.ninputs == 4 and K.noutputs == 2
    assert main(["design", str(examples / "actuator_table4_1.toml"), "--out",
                 str(tmp_path / "a.json"), "--filter-cutoff", "none"]) == 0


@pytest.mark.parametrize("extra, needle", [
    (["--fs", "-5"], "fs"),
    (["--rolloff", "900"], "Nyquist"),
    (["--gamma", "1.0"], "gamma"),
    (["--filter-cutoff", "fast"], "filter-cutoff"),
    (["--target", "examples/frame_eq6_17.toml"], "target"),
    (["--bandwidth", "nan"], "bandwidth"),
    (["--unit-dc-gain", "--method", "inverse", "--alpha", "15"], "unit-dc-gain"),
])
def test_design_bad_arguments_exit_2(extra, needle, examples, tmp_path, capsys):
    extra = [str(examples.parent / x) if x.startswith("examples/") else x for x in extra]
    assert main(["design", str(examples / "frame_eq6_17.toml"), "--out", str(tmp_path / "k.json"),
                 *extra]) == 2
    err = capsys.readouterr().err
    assert needle in err and "Traceback" not in err and err.count("\n") == 1
    assert not (tmp_path / "k.json").exists()


def test_design_failed_verification_exits_1_with_the_reason(examples, tmp_path, capsys):
    """The seed's settings reduced to 2 states fail their own verification (the default design
    instead retunes until a 2-state controller verifies, or exits naming the margin)."""
    assert main(["design", str(examples / "frame_eq6_17.toml"), "--order", "2", "--seed-settings",
                 "--out", str(tmp_path / "k.json")]) == 1
    err = capsys.readouterr().err
    assert "numerical failure" in err and "after reduction to 2 states" in err
    assert not (tmp_path / "k.json").exists()


def test_design_refuses_an_unknown_figure_type_before_writing(examples, tmp_path, capsys):
    out = tmp_path / "k.json"
    assert main(["design", str(examples / "frame_eq6_17.toml"), "--out", str(out),
                 "--plot", str(tmp_path / "f.gif")]) == 2
    assert "unsupported figure type '.gif'" in capsys.readouterr().err and not out.exists()


def test_identify_missing_file_exits_2(capsys):
    assert main(["identify", "does-not-exist.csv", "--poles", "4"]) == 2
    err = capsys.readouterr().err
    assert "does-not-exist.csv" in err and err.count("\n") == 1


# -- the hostile-input campaign's findings: one rule each, checked where the input enters ------------

#: A one-actuator controller with no state (x_c = x_d), written by hand: enough for analyze to start.
PASS_THROUGH = {"format": "rths-design.controller", "version": 1, "kind": "none", "fs": 1024.0,
                "inputs": ["x_d", "x_m"], "outputs": ["x_c"], "A": [], "B": [], "C": [], "D": [[1.0, 0.0]]}


def _refused(result, *needles) -> str:
    """Exit 2, one line on standard error naming each of ``needles``, nothing on standard output."""
    rc, out, err = result
    assert rc == 2, err
    assert out == "" and err.count("\n") == 1 and "\r" not in err, err
    assert "Traceback" not in err and "internal error" not in err
    for needle in needles:
        assert needle in err, err
    return err


def test_analyze_refuses_a_delay_past_the_limit_before_any_work(examples, tmp_path):
    """``--delay 1000000`` on a partition with only a shown member printed "sampled: n/a
    (delay_samples: must be an integer 0-1000 ...)" and exited 0."""
    (tmp_path / "shown.toml").write_text('[partition]\nfamily = "table_7_1"\nshow = [5.0]\n')
    (tmp_path / "k.json").write_text(json.dumps(PASS_THROUGH))
    argv = ["analyze", str(examples / "frame_eq6_17.toml"), "--controller", "k.json", "--partition", "shown.toml",
            "--json", "out.json"]
    for bad in ("1000000", "1001", "-1"):
        _refused(run_main(argv + ["--delay", bad], tmp_path), "--delay", "0-1000", repr(bad))
    _refused(run_main(argv + ["--delay", "\u0663"], tmp_path), "--delay", "ASCII")
    assert not (tmp_path / "out.json").exists()


def test_the_library_analysis_refuses_a_bad_delay_instead_of_reporting_n_a():
    import control

    from rths_design.exceptions import ParameterError
    from rths_design.rths import Partition, PartitionFamily, PartitionSpec, analyze

    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])           # seed eq. (6.17)
    K = control.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[1.0, 0.0]], 1 / 1024)
    spec = PartitionSpec(path="", family="table_7_1", parameter="reference frequency (Hz)",
                         member=PartitionFamily("table_7_1"), sweep=np.zeros(0),
                         shown=(("Table 7.1 at 5 Hz", Partition.table_7_1(5.0)),))
    for kw, name in (({"delay_samples": 10**6}, "delay_samples"), ({"delay_samples": 1.5}, "delay_samples"),
                     ({"integrator": "euler"}, "integrator")):
        with pytest.raises(ParameterError, match=name):
            analyze(G, K, spec, methods=("sampled",), **kw)


ACTUATOR = (Path(__file__).resolve().parents[1] / "examples" / "actuator_table4_1.toml").read_text()


@pytest.mark.parametrize("extra, needles", [
    ("[nonlinear]\ninput_delay = 5.0\n", ["[nonlinear.input_delay]", "between 0 and 1 s", "got 5"]),
    ("[nonlinear]\ninput_delay = 1.0\n[effects]\ntime_delay = {tau_s = 0.01}\n", ["add up to 1.01 s", "at most 1 s"]),
])
def test_a_physical_model_with_a_delay_past_the_limit_is_refused_by_the_reader(tmp_path, extra, needles):
    """A 5 s ``[nonlinear] input_delay`` was shown by info, analysed as n/a and run by excite; the
    limit is that of every input delay (rths_design.delays.MAX_DELAY_S), the delays of a model summed."""
    (tmp_path / "slow.toml").write_text(ACTUATOR + "\n" + extra)
    _refused(run_main(["info", "slow.toml"], tmp_path), "slow.toml", *needles)
    _refused(run_main(["excite", "slow.toml", "--out", "rec.csv"], tmp_path), "slow.toml", *needles)
    assert not (tmp_path / "rec.csv").exists()
    (tmp_path / "ok.toml").write_text(ACTUATOR + "\n[nonlinear]\ninput_delay = 1.0\n")       # the limit itself
    rc, out, err = run_main(["info", "ok.toml"], tmp_path)
    assert rc == 0 and "1000 ms" in out, err


def test_two_outputs_naming_one_file_are_refused_before_any_work(examples, tmp_path):
    """``design --out same.json --json same.json`` printed "wrote same.json" twice, one file over the
    other (tests/test_fuzz_paths.py varies the spelling, the command and the flags)."""
    plant = str(examples / "frame_eq6_17.toml")
    for second in ("same.json", "./same.json", str(tmp_path / "same.json")):
        _refused(run_main(["design", plant, "--method", "none", "--out", "same.json", "--json", second], tmp_path),
                 "is named by both --out and --json")
    _refused(run_main(["design", plant, "--method", "none", "--json", "frame_eq6_17_controller.json"], tmp_path),
             "frame_eq6_17_controller.json", "--out (default)")
    assert sorted(p.name for p in tmp_path.iterdir()) == []


def test_an_output_naming_an_input_is_refused(examples, tmp_path):
    plant = tmp_path / "plant.toml"
    plant.write_text((examples / "frame_eq6_17.toml").read_text())
    before = plant.read_bytes()
    _refused(run_main(["convert", "plant.toml", "./plant.toml"], tmp_path), "is both the input IN and the output OUT")
    _refused(run_main(["design", "plant.toml", "--method", "none", "--out", "plant.toml"], tmp_path),
             "is both the input PLANT and the output --out")
    assert plant.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["plant.toml"]


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs Linux /proc")
def test_an_output_the_write_would_fail_on_is_refused_up_front(examples, tmp_path):
    """``/proc`` passed the up-front check (its directory looks writable to root): ``design`` wrote
    the controller before failing on ``--json /proc/x.json``, ``diagnose`` drew its progress bar first.
    The check now creates (and removes) a file in the target's directory, as the write does first."""
    from rths_design.io import check_writable

    result = run_main(["design", str(examples / "frame_eq6_17.toml"), "--method", "none", "--out", "k.json",
                       "--json", "/proc/x.json"], tmp_path)
    assert not (tmp_path / "k.json").exists(), result
    _refused(result, "/proc/x.json", "no file can be created in /proc")
    (tmp_path / "r.csv").write_text("t,x_c,x_m\n")
    _refused(run_main(["diagnose", "--model", str(examples / "actuator_table4_1.toml"), "--data", "r.csv",
                       "--json", "/proc/x.json"], tmp_path), "/proc/x.json")
    _refused(run_main(["info", str(examples / "frame_eq6_17.toml"), "--json", "x" * 250 + ".json"], tmp_path),
             "File name too long")                   # 254 characters, but not with the temporary suffix
    check_writable(tmp_path / "fine.json")           # the probe leaves nothing behind
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv"]


def test_non_ascii_worker_counts_are_refused(examples, tmp_path):
    argv = ["pdc", str(examples / "actuator_table4_1.toml"), "--param", "Kp", "--steps", "2", "--samples", "10"]
    _refused(run_main(argv + ["--workers", "\u0663"], tmp_path), "--workers", "ASCII")


def test_a_non_ascii_local_scheduler_is_refused(examples, tmp_path, monkeypatch):
    """``--scheduler local:\u0663`` (Arabic-Indic three) started a LocalCluster of 3 workers."""
    import rths_design.parallel

    def no_cluster():
        raise AssertionError("a cluster was started for a non-ASCII worker count")

    monkeypatch.setattr(rths_design.parallel, "_dask", no_cluster)
    argv = ["pdc", str(examples / "actuator_table4_1.toml"), "--param", "Kp", "--steps", "2", "--samples", "10"]
    _refused(run_main(argv + ["--scheduler", "local:\u0663"], tmp_path), "--scheduler", "local:")
