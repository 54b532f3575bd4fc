"""Issue 21's list of hostile inputs, one regression test each: every one ends in a correct load
or a one-line error (exit 2: the input's fault; exit 1 "numerical failure": ours), never an
internal error, a traceback, a printed warning, a hang or an unsafe output file.

The cases are the ones the issue reports (generated malformed files, records, controllers and
output paths); the fuzz campaign of ``tests/test_fuzz.py`` covers the space around them.
"""

import json
import math
import os
import signal
import stat
import subprocess
import sys
import time

import numpy as np
import pytest

from rths_design.cli import main
from rths_design.exceptions import InputError
from rths_design.io import read_system_file
from rths_design.io._files import TEMP_PATTERN, atomic_write

ACTUATOR = """
[actuator]
Kp = 3.0
tau_v = 4.52e-3
Kq = 38.97
Kc = 2.53e-6
A = 0.86
Cl = 1e-6
Vt = 32.33
beta_e = {beta}

[specimen]
m = 0.06
c = 17.45
k = 200.32
"""


def _one_error_line(capsys, code_expected, argv) -> str:
    code = main(argv)
    cap = capsys.readouterr()
    assert code == code_expected, cap.err
    # as a terminal shows it: a progress bar rewrites its line with "\r" and clears it at the end
    lines = [seg for ln in cap.err.split("\n") if (seg := ln.split("\r")[-1].strip())]
    assert len(lines) == 1, cap.err
    assert "internal error" not in cap.err and "Traceback" not in cap.err and "Warning" not in cap.err
    return lines[0]


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


# --- bullet 1: the validation layer -------------------------------------------------------

@pytest.mark.parametrize("text, reason", [
    ("[plant]\nnum = [" + "9" * 4301 + "]\nden = [1, 2]\n", "4301 digits"),        # int limit
    ("[plant]\n[plant.G" + "9" * 4301 + "_1]\nnum = [1]\nden = [1, 1]\n", "4301 digits"),
    ("[plant]\n[plant.G999_1]\nnum = [1]\nden = [1, 1]\n", "at most 64"),
    ("[plant]\nnum = [1]\nden = [" + ", ".join(["1"] * 10001) + "]\n", "degree 10000"),
    ("[plant]\nnum = [1]\nden = [1e-308, 1e308]\n", "smallest normal"),
    ("[plant]\nnum = [1]\nden = [1e-300, 1e300]\n", "span 600 decades"),
    ("[plant]\nnum = [1e200]\nden = [1e-150, 1]\n", "overflow"),
    (ACTUATOR.format(beta="1e308"), "overflow"),
    (ACTUATOR.format(beta="1e-320"), "smallest normal"),
    ('[plant]\nexpr = "\u0663/(s+1)"\n', "unexpected character"),           # Arabic-Indic three
    ('[plant]\nexpr = "\uff11/(s+1)"\n', "unexpected character"),           # full-width one
    ('[plant]\nexpr = "' + "9" * 150 + '/(s+1)"\n', "digits"),
])
def test_malformed_system_files_get_one_line(tmp_path, capsys, text, reason):
    path = _write(tmp_path, "p.toml", text)
    t0 = time.perf_counter()
    line = _one_error_line(capsys, 2, ["info", path])
    assert time.perf_counter() - t0 < 10
    assert reason in line and "p.toml" in line


def test_json_big_integer_is_refused(tmp_path):
    path = _write(tmp_path, "p.json", '{"plant": {"num": [' + "1" * 5000 + '], "den": [1, 1]}}')
    with pytest.raises(InputError, match="5000 digits"):
        read_system_file(path)


def test_a_legal_hard_plant_is_realized_or_refused_with_its_reason(tmp_path, capsys):
    """1/(s+1)^64 is proper and stable: info describes it; design refuses it by its relative
    degree (the inverse pre-compensator's stated limit), never an internal error."""
    path = _write(tmp_path, "p64.toml", '[plant]\nexpr = "1/(s+1)^64"\n')
    assert main(["info", path]) == 0
    assert "order 64, stable" in capsys.readouterr().out
    line = _one_error_line(capsys, 2, ["design", path, "--out", str(tmp_path / "k.json")])
    assert "relative degree 64" in line
    assert not (tmp_path / "k.json").exists()


def test_info_json_with_an_undefined_delay(tmp_path, capsys):
    """An integrator has no equivalent delay: JSON null, and the summary says why."""
    path = _write(tmp_path, "i.toml", "[plant]\nnum = [1]\nden = [1, 0]\n")
    out = tmp_path / "i.json"
    assert main(["info", path, "--json", str(out)]) == 0
    cap = capsys.readouterr()
    assert "undefined" in cap.out and cap.err == ""
    rec = json.loads(out.read_text())
    assert rec["equivalent_delay_s"] is None and rec["dc_gain"] == [[None]]


# --- bullet 2: records, diagnose, controllers ----------------------------------------------

def _record(tmp_path, name, t, x_c, x_m, sep=","):
    rows = [sep.join(("t", "x_c", "x_m"))] + [sep.join(f"{v:.9g}" for v in r) for r in zip(t, x_c, x_m)]
    return _write(tmp_path, name, "\n".join(rows) + "\n")


@pytest.fixture
def noise():
    t = np.arange(4096) / 1024.0
    return t, 0.02 * np.random.default_rng(0).standard_normal(t.size)


@pytest.mark.parametrize("case, reason", [
    ("zero", "zero throughout"),
    ("huge", "at most 1e+100"),
    ("slow", "outside 1 Hz"),
])
def test_diagnose_refuses_broken_records(examples, tmp_path, capsys, noise, case, reason):
    t, x_c = noise
    x_m = {"zero": 0 * t, "huge": 1e308 + 0 * t, "slow": x_c}[case]
    tt = t * 1e6 * 1024 if case == "slow" else t                   # a 1e6 s time step
    path = _record(tmp_path, f"{case}.csv", tt, x_c, x_m)
    line = _one_error_line(capsys, 2, ["diagnose", "--model", str(examples / "spring_eq6_14.toml"),
                                       "--data", path])
    assert reason in line


@pytest.mark.parametrize("sep", [";", "\t"])
def test_semicolon_and_tab_records_are_read(examples, tmp_path, capsys, noise, sep):
    t, x_c = noise
    path = _record(tmp_path, "r.csv", t, x_c, 0.9 * x_c, sep=sep)
    assert main(["identify", path, "--poles", "1", "--zeros", "0"]) == 0, capsys.readouterr().err


def test_ambiguous_and_short_records(examples, tmp_path, capsys, noise):
    """Both x_c and x_c1: refused, not silently one of them. Too short for the command that
    reads it: the reader says how many rows that command needs."""
    t, x_c = noise
    both = _write(tmp_path, "both.csv", "t,x_c,x_c1,x_m\n" + "\n".join(
        f"{a:.9g},{b:.9g},{b:.9g},{b:.9g}" for a, b in zip(t, x_c)) + "\n")
    assert "not both" in _one_error_line(capsys, 2, ["identify", both, "--poles", "2"])
    short = _record(tmp_path, "short.csv", t[:16], x_c[:16], x_c[:16])
    assert "at least" in _one_error_line(capsys, 2, ["identify", short, "--poles", "2"])
    line = _one_error_line(capsys, 2, ["diagnose", "--model", str(examples / "spring_eq6_14.toml"), "--data", short])
    assert "16 data rows (at least" in line


def test_controller_with_an_absurd_rate(examples, tmp_path, capsys):
    k = tmp_path / "k.json"
    assert main(["design", str(examples / "spring_eq6_14.toml"), "--seed-settings", "--out", str(k)]) == 0
    capsys.readouterr()
    doc = json.loads(k.read_text())
    doc["fs"] = 1e-300
    bad = tmp_path / "k300.json"
    bad.write_text(json.dumps(doc))
    line = _one_error_line(capsys, 2, ["analyze", str(examples / "spring_eq6_14.toml"), "--controller", str(bad),
                                       "--partition", str(examples / "partition_table7_1.toml")])
    assert "[fs]" in line


# --- bullet 2: interrupts and pipes (real processes) ---------------------------------------

def test_ctrl_c_exits_130_with_one_line(examples, tmp_path):
    """A search of 10^5 candidates (minutes) is interrupted once its progress bar shows."""
    p = subprocess.Popen([sys.executable, "-m", "rths_design", "design", str(examples / "spring_eq6_14.toml"),
                          "--optimize", "--partition", str(examples / "partition_table7_1.toml"), "--budget",
                          "100000", "--out", str(tmp_path / "k.json")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    first = p.stderr.read(1)                   # blocks until the command has started its work
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, rest = p.communicate(timeout=120)
    err = (first + rest).decode()
    assert p.returncode == 130, err
    lines = [ln for ln in err.replace("\r", "\n").splitlines() if ln.strip()]
    assert lines[-1].endswith("interrupted") and "Traceback" not in err
    assert not (tmp_path / "k.json").exists()
    assert not [f for f in os.listdir(tmp_path) if TEMP_PATTERN.match(f)]


def test_closed_pipe_exits_quietly(examples):
    p = subprocess.Popen([sys.executable, "-m", "rths_design", "info", str(examples / "two_floor_eq8_4.toml")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()
    err = p.stderr.read()
    assert p.wait(timeout=60) == 141 and err == b""


# --- bullet 3: output files ----------------------------------------------------------------

def test_output_honours_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        atomic_write(tmp_path / "a.json", "{}")
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "a.json").st_mode) == 0o640


def test_existing_file_keeps_its_mode_and_a_symlink_is_written_through(tmp_path):
    real = tmp_path / "real.json"
    real.write_text("old")
    os.chmod(real, 0o600)
    link = tmp_path / "link.json"
    link.symlink_to(real)
    atomic_write(link, "new")
    assert link.is_symlink() and real.read_text() == "new"
    assert stat.S_IMODE(os.stat(real).st_mode) == 0o600


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this platform")
def test_special_files_are_refused_and_dash_is_stdout(tmp_path, capsys, examples):
    fifo = tmp_path / "f.json"
    os.mkfifo(fifo)
    line = _one_error_line(capsys, 2, ["info", str(examples / "frame_eq6_17.toml"), "--json", str(fifo)])
    assert "FIFO" in line
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert "device" in _one_error_line(capsys, 2, ["info", str(examples / "frame_eq6_17.toml"), "--json",
                                                   os.devnull])
    assert main(["info", str(examples / "frame_eq6_17.toml"), "--json", "-"]) == 0
    cap = capsys.readouterr()
    assert json.loads(cap.out)["order"] == 4 and "stable" in cap.err     # the summary moved to stderr


def test_a_killed_write_is_cleaned_up_by_the_next(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".out.json.rths-{dead.pid}-abc123.tmp"
    stale.write_text("half")
    other = tmp_path / f".other.json.rths-{dead.pid}-abc123.tmp"
    other.write_text("half")
    atomic_write(tmp_path / "out.json", "{}")
    assert not stale.exists() and other.exists()          # only the target's own leftovers
    assert (tmp_path / "out.json").read_text() == "{}"


def test_a_failed_write_leaves_nothing(tmp_path, monkeypatch):
    target = tmp_path / "k.json"
    target.write_text("earlier")

    def boom(fd):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "fsync", boom)
    with pytest.raises(InputError, match="No space left"):
        atomic_write(target, "new")
    assert target.read_text() == "earlier"
    assert sorted(os.listdir(tmp_path)) == ["k.json"]


# --- what the fuzz campaign found (tests/test_fuzz.py), one regression each ----------------

@pytest.mark.parametrize("argv, reason", [
    (["identify", "{rec}", "--poles", "\u0663"], "ASCII"),                     # an Arabic-Indic three
    (["excite", "{spring}", "--out", "{tmp}/r.csv", "--fs", "\u0661\u0660\u0662\u0664"], "ASCII"),
    (["excite", "{spring}", "--out", "{tmp}/r.csv", "--duration", "1e308"], "at most 5e+07"),
    (["excite", "{spring}", "--out", "{tmp}/r.csv", "--duration", "1e6", "--fs", "1e6"], "at most 5e+07"),
    (["convert", "{target}", "{tmp}/" + "x" * 300 + ".json"], "cannot be written"),
    (["simulate", "{spring}", "--controller", "{ctrl}", "--partition", "{part}", "--member", "5e-324"],
     "smallest normal"),
    (["simulate", "{spring}", "--controller", "{ctrl}", "--partition", "{part}", "--member", "1e-300"],
     "1e-06 - 1e+09 Hz"),
    (["simulate", "{spring}", "--controller", "{ctrl}", "--partition", "{part}", "--scale", "1e308"], "at most 1e6"),
    (["design", "{spring}", "--fs", "1e9", "--out", "{tmp}/k.json"], "at most 2e+07"),
    (["design", "{spring}", "--gamma", "1e308", "--out", "{tmp}/k.json"], "at most 1e6 gamma_min"),
    # an output in a directory that does not exist is refused before the work (and its progress bar)
    (["pdc", "{actuator}", "--param", "Kp", "--samples", "5", "--json", "{tmp}/no/dir/o.json"], "no directory"),
    (["design", "{spring}", "--out", "{tmp}/k.json", "--plot", "{tmp}/no/f.png"], "no directory"),
])
def test_cli_values_found_by_the_fuzz_campaign(examples, tmp_path, capsys, noise, argv, reason):
    t, x_c = noise
    ctrl = tmp_path / "k0.json"
    assert main(["design", str(examples / "spring_eq6_14.toml"), "--seed-settings", "--out", str(ctrl)]) == 0
    capsys.readouterr()
    fill = {"rec": _record(tmp_path, "r0.csv", t, x_c, 0.9 * x_c), "spring": str(examples / "spring_eq6_14.toml"),
            "target": str(examples / "target_eq6_16.toml"), "part": str(examples / "partition_table7_1.toml"),
            "ctrl": str(ctrl), "tmp": str(tmp_path), "actuator": str(examples / "actuator_table4_1.toml")}
    line = _one_error_line(capsys, 2, [a.format(**fill) for a in argv])
    assert reason in line


@pytest.mark.parametrize("name, text, reason", [
    ("p.toml", '[plant]\nexpr = "1e+308/0.5"\n', "overflow"),
    ("p.toml", '[plant]\nexpr = "1e-300^-3"\n', "overflow"),
    ("part.toml", "[partition]\nfamily = \"table_7_1\"\nsweep = {start = -1e308, stop = 1e308, step = 1e-300}\n",
     "more than 2000 points"),
    ("part.toml", '[partition]\nfamily = "table_7_1"\nsweep = [5e-324]\n', "smallest normal"),
    ("part.toml", '[partition]\nfamily = "two_floor"\nstiffness_ratio = 1e308\n', "cannot be computed"),
    ("part.toml", '[partition]\nfamily = "explicit"\nnumerical = {M = 1e308, C = 1e308, K = 1e308}\n'
                  'experimental = {M = 1e308, C = 1e308, K = 1e308}\n', "cannot be computed"),
])
def test_files_found_by_the_fuzz_campaign(tmp_path, name, text, reason):
    from rths_design.io import read_partition
    path = _write(tmp_path, name, text)
    with pytest.raises(InputError, match=reason):
        read_partition(path) if name.startswith("part") else read_system_file(path)


def test_an_overflowing_family_parameter_is_named_as_the_partitions(tmp_path):
    """The fuzz campaign's report: a two-floor stiffness_ratio that overflows was blamed on
    configurations_kg (tried first). The family's parameters are now checked on a seed member."""
    from rths_design.io import read_partition
    path = _write(tmp_path, "part.toml", '[partition]\nfamily = "two_floor"\nstiffness_ratio = 1e307\n'
                                         'configurations_kg = [[8000, 8000]]\n')
    with pytest.raises(InputError) as info:
        read_partition(path)
    assert "[partition]" in str(info.value) and "configurations_kg" not in str(info.value)


def test_uncertainty_files_found_by_the_fuzz_campaign(examples, tmp_path):
    from rths_design.io import load_system, read_uncertainty
    G = load_system(examples / "spring_eq6_14.toml")
    kp = _write(tmp_path, "u.toml", '[uncertainty]\nkind = "kp_family"\nkp_ratio = [0.5, 1e308]\n')
    with pytest.raises(InputError, match="0.01 - 100"):
        read_uncertainty(kp, G)
    many = _write(tmp_path, "u2.toml", f'[uncertainty]\nkind = "parametric"\nmodel = '
                                       f'"{examples / "actuator_table4_1.toml"}"\nparams = ["Kp"]\nsamples = 100000\n')
    t0 = time.perf_counter()
    with pytest.raises(InputError, match="at most 5000"):
        read_uncertainty(many, G)
    assert time.perf_counter() - t0 < 10


@pytest.mark.parametrize("rows, reason", [
    ("-1e308,0,0\n", "beyond +/-1e+12 s"),                 # a corrupt first stamp
    (None, "zero throughout"),                              # subnormal x_m: squares underflow to 0
])
def test_records_found_by_the_fuzz_campaign(examples, tmp_path, capsys, rows, reason):
    i = range(256)
    body = "".join(f"{k / 1024!r},{math.sin(k / 7)!r},{'1e-320' if rows is None else repr(math.sin(k / 7))}\n"
                   for k in i[1:])
    first = rows if rows is not None else "0.0,0.0,1e-320\n"
    path = _write(tmp_path, "r.csv", "t,x_c,x_m\n" + first + body)
    line = _one_error_line(capsys, 2, ["diagnose", "--model", str(examples / "spring_eq6_14.toml"), "--data", path])
    assert reason in line


def test_a_pole_at_1e159_rad_s_is_refused_before_slycot_sees_it(tmp_path):
    """Found by the local campaign: SLICOT's td04ad did not return in 45 minutes on this target
    (poles at 1.8e159 rad/s); it is refused at once by the poles' stated limit."""
    path = _write(tmp_path, "t.json", '{"target": {"num": [-462.54, -461.44, -4.03e-157, -462.54], '
                                      '"den": [-4.03e-157, -741.18, -741.18, -395.79]}}')
    t0 = time.perf_counter()
    with pytest.raises(InputError, match="beyond 6.28e"):
        read_system_file(path)
    assert time.perf_counter() - t0 < 10


def _warn_and_report():
    import warnings as w
    with w.catch_warnings(record=True) as seen:
        w.warn("a worker's warning", RuntimeWarning)      # recorded only if the filter lets it through
        np.log(np.zeros(1))                                # a numpy divide warning
    return len(seen), np.geterr()["divide"]


@pytest.mark.parametrize("debug, expected", [(False, (0, "ignore")), (True, (2, "warn"))])
def test_optimize_workers_hide_warnings_like_the_main_process(debug, expected):
    """``design --optimize --workers N`` processes start with the CLI's warning policy (the fuzz
    campaign saw warnings printed by workers). A spawned worker inherits nothing, so this holds
    whatever the start method."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from rths_design.parallel import worker_setup as _worker_setup
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"),
                             initializer=_worker_setup, initargs=(debug,)) as pool:
        assert pool.submit(_warn_and_report).result() == expected


# --- the independent hostile-input campaign: one reader rule each, through the command line ----

def _sine_rows(n=600):
    k = np.arange(n)
    return k / 1024.0, np.sin(k / 7.0), 0.9 * np.sin((k - 2) / 7.0)


def _lab_controller(tmp_path, name, **variables):
    import scipy.io
    p = tmp_path / name
    scipy.io.savemat(p, variables)
    return str(p)


def _controller_json(tmp_path, name, **change):
    doc = {"format": "rths-design.controller", "version": 1, "kind": "none", "fs": 1024.0,
           "inputs": ["x_d", "x_m"], "outputs": ["x_c"], "A": [], "B": [], "C": [], "D": [[1.0, -1.0]], **change}
    return _write(tmp_path, name, json.dumps(doc))


def test_an_empty_a_with_full_b_and_c_is_refused_in_mat_and_json_alike(tmp_path, capsys, examples):
    """Campaign item 1: a lab .mat with A = [] but full B and C was read as a D-only controller
    (spectral radius 1.191 instead of 1.016, exit 0). Both forms now give the same line, naming
    the shapes; a static gain as MATLAB saves it (B 0x2, C 1x0) still reads."""
    B, C = np.ones((3, 2)), np.ones((1, 3))
    mat = _lab_controller(tmp_path, "lab.mat", A=np.zeros((0, 0)), B=B, C=C, D=[[1.0, -1.0]], Ts=1 / 1024)
    js = _controller_json(tmp_path, "k.json", B=B.tolist(), C=C.tolist())
    lines = []
    for ctrl in (mat, js):
        for argv in (["export", ctrl, "--simulink", str(tmp_path / "s.mat")],
                     ["analyze", str(examples / "spring_eq6_14.toml"), "--controller", ctrl, "--partition",
                      str(examples / "partition_table7_1.toml"), "--method", "sampled"]):
            line = _one_error_line(capsys, 2, argv)
            assert "[B] A is empty (no states), so B and C must be empty too; got B 3x2 and C 1x3" in line
            lines.append(line.split(": ", 2)[-1].split(" ", 1)[1])
    assert len(set(lines)) == 1 and not (tmp_path / "s.mat").exists()
    static = _lab_controller(tmp_path, "gain.mat", A=np.zeros((0, 0)), B=np.zeros((0, 2)), C=np.zeros((1, 0)),
                             D=[[1.0, -1.0]], Ts=1 / 1024)
    assert main(["export", static, "--simulink", str(tmp_path / "s.mat")]) == 0
    assert "0 states" in capsys.readouterr().out


@pytest.mark.parametrize("make, key", [
    (lambda p: _controller_json(p, "dot.json", kind="hinf.v2"), "[kind] must be a name"),
    (lambda p: _controller_json(p, "nl.json", kind="hinf\n"), "[kind] must be a name"),
    (lambda p: _lab_controller(p, "num.mat", format="rths-design.controller", version=1.0, kind=3.0, fs=1024.0,
                               inputs=np.array(["x_d", "x_m"], dtype=object)[None, :],
                               outputs=np.array(["x_c"], dtype=object)[None, :], A=np.zeros((0, 0)),
                               B=np.zeros((0, 2)), C=np.zeros((1, 0)), D=[[1.0, -1.0]]), "[kind] must be text"),
    (lambda p: _lab_controller(p, "labnum.mat", A=np.zeros((0, 0)), B=np.zeros((0, 2)), C=np.zeros((1, 0)),
                               D=[[1.0, -1.0]], Ts=1 / 1024, kind=7.0), "[kind] must be text"),
])
def test_a_controller_kind_that_cannot_name_a_system_is_refused_at_the_reader(examples, tmp_path, capsys, make,
                                                                              key):
    """Campaign item 3: python-control rejects '.' in system names, so a kind "hinf.v2" (or a
    numeric kind in a .mat, read as "3.0") ended in "internal error: invalid system name" in
    analyze and export. Decision: the kind follows the signal names' rule and is refused where it
    is read (and written: save_controller refuses it too)."""
    ctrl = make(tmp_path)
    for argv in (["export", ctrl, "--simulink", str(tmp_path / "s.mat")],
                 ["analyze", str(examples / "spring_eq6_14.toml"), "--controller", ctrl, "--partition",
                  str(examples / "partition_table7_1.toml"), "--method", "sampled"]):
        assert key in _one_error_line(capsys, 2, argv)


def _simulink(tmp_path, name, signals, time=None):
    import scipy.io
    t, x_c, x_m = _sine_rows()
    rec = {"time": t if time is None else time, "signals": signals(x_c, x_m)}
    scipy.io.savemat(tmp_path / name, {"rec": rec})
    return str(tmp_path / name)


def _signals(*fields):
    """A struct array of two signals whose fields are given as functions of (x_c, x_m, i)."""
    def make(x_c, x_m):
        dtype = [(f, object) for f, _ in fields]
        return np.array([tuple(fn(x, i) for _, fn in fields) for i, x in enumerate((x_c, x_m))], dtype=dtype)
    return make


@pytest.mark.parametrize("signals, time, key", [
    (_signals(("label", lambda x, i: f"s{i}")), None, "[rec.signals(1)] has no field values"),
    (_signals(("values", lambda x, i: "abc"), ("label", lambda x, i: f"s{i}")), None,
     "[rec.signals(1).values] must be real numbers, not text"),
    (_signals(("values", lambda x, i: {"q": 1.0}), ("label", lambda x, i: f"s{i}")), None,
     "[rec.signals(1).values] must be real numbers, not a struct"),
    (_signals(("values", lambda x, i: np.array([1.0, "a"], dtype=object)), ("label", lambda x, i: "s")), None,
     "must be real numbers, not a cell array"),
    (_signals(("values", lambda x, i: np.ones((600, 2, 2))), ("label", lambda x, i: f"s{i}")), None,
     "is a 600x2x2 array"),
    (_signals(("values", lambda x, i: x), ("label", lambda x, i: 3.0)), None,
     "[rec.signals(1).label] must be text (a MATLAB char array), not a number"),
    (_signals(("values", lambda x, i: x), ("label", lambda x, i: np.array(["a", "b"], dtype=object))), None,
     "[rec.signals(1).label] must be text (a MATLAB char array), not a cell array"),
    (_signals(("values", lambda x, i: x), ("label", lambda x, i: "same")), None, "[same] is the name of two columns"),
    (lambda x_c, x_m: "abc", None, "[rec.signals] must be a struct array with fields values and label, not text"),
    (lambda x_c, x_m: 3.0, None, "[rec.signals] must be a struct array with fields values and label, not a number"),
    (_signals(("values", lambda x, i: x), ("label", lambda x, i: f"s{i}")), "abc",
     "[rec.time] must be real numbers, not text"),
])
def test_malformed_simulink_records_get_one_line(tmp_path, capsys, signals, time, key):
    """Campaign item 3: ten variants of a Simulink "Structure With Time" crashed the reader."""
    path = _simulink(tmp_path, "sim.mat", signals, time)
    line = _one_error_line(capsys, 2, ["identify", path, "--poles", "2", "--columns", "x_c=s0,x_m=s1"])
    assert key in line and "sim.mat" in line


def test_a_simulink_signal_with_an_empty_label_is_read_by_its_number(tmp_path):
    """``label = ''`` (MATLAB's default) raised "truth value of an empty array"; such a signal
    is named ``signal<i>`` (or its blockName) and its values are read as written."""
    from rths_design.io import RecordMap, read_record
    t, x_c, x_m = _sine_rows()
    path = _simulink(tmp_path, "sim.mat", _signals(("values", lambda x, i: x), ("label", lambda x, i: "" if i == 0
                                                                                 else "LVDT")))
    rec = read_record(path, RecordMap.parse(columns="t=rec.time,x_c=signal1,x_m=LVDT"))
    assert np.array_equal(rec.columns["x_c"], x_c) and np.array_equal(rec.columns["x_m"], x_m)
    assert rec.fs == 1024.0


def _tdms(tmp_path, name, props):
    from needs import import_or_fail
    nptdms = import_or_fail("nptdms", "pip install '.[test]'")
    _, x_c, x_m = _sine_rows()
    chans = [nptdms.ChannelObject("run", k, v, properties=props) for k, v in (("x_c", x_c), ("x_m", x_m))]
    with nptdms.TdmsWriter(tmp_path / name) as w:
        w.write_segment(chans)
    return tmp_path / name


@pytest.mark.parametrize("props, key", [
    ({"wf_increment": "abc"}, "[x_c.wf_increment] must be a positive number of seconds, got 'abc'"),
    ({"wf_increment": -1.0}, "[x_c.wf_increment] must be a positive number of seconds"),
    ({"wf_increment": 0.0}, "[x_c.wf_increment] must be a positive number of seconds"),
])
def test_a_tdms_rate_that_is_not_a_rate_is_refused(tmp_path, capsys, props, key):
    path = _tdms(tmp_path, "r.tdms", props)
    assert key in _one_error_line(capsys, 2, ["identify", str(path), "--poles", "1"])


def test_damaged_tdms_files_give_one_line_not_nptdms_warnings(tmp_path):
    """Campaign item 3: junk or truncated TDMS files printed npTDMS's WARNING lines (its loggers
    have their own console handler): now they are kept off standard error and the file is refused
    in one line (a file npTDMS reads only in part would lose data). A real process: the handler
    writes to the standard error the process started with."""
    good = _tdms(tmp_path, "good.tdms", {"wf_increment": 1 / 1024}).read_bytes()
    (tmp_path / "cut.tdms").write_bytes(good[:len(good) - 1000])
    (tmp_path / "junk.tdms").write_bytes(b"TDSm" + bytes(range(256)) * 3)
    for name in ("cut.tdms", "junk.tdms"):
        r = subprocess.run([sys.executable, "-m", "rths_design", "identify", str(tmp_path / name), "--poles", "1"],
                           capture_output=True, text=True, timeout=120)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1, r.stderr
        assert name in lines[0] and "WARNING" not in r.stderr and "TDMS" in lines[0]


@pytest.mark.parametrize("cell, key", [
    (" ", "[row 12, x_m] is empty"),
    ("\t", "[row 12, x_m] is empty"),
    ("\u00a0", "[row 12, x_m] is not a number: '\\xa0'"),
    ("1_0", "[row 12, x_m] is not a number: '1_0'"),
    ("1#2", "[row 12, x_m] holds '#' inside the row"),
    ("0x1", "[row 12, x_m] is not a number: '0x1'"),
])
def test_a_bad_cell_is_named_by_its_row_and_column(tmp_path, capsys, cell, key):
    """Campaign item 5: a cell of a space, a tab, a non-breaking space or 1_0 was refused without
    its row; 1#2 was read as 1 (pandas' comment character): each now names row and column."""
    t, x_c, x_m = _sine_rows()
    rows = [[repr(float(a)), repr(float(b)), repr(float(c))] for a, b, c in zip(t, x_c, x_m)]
    rows[10][2] = cell
    path = _write(tmp_path, "r.csv", "t,x_c,x_m\n" + "\n".join(",".join(r) for r in rows) + "\n")
    assert key in _one_error_line(capsys, 2, ["identify", path, "--poles", "2"])


@pytest.mark.parametrize("argv, key", [
    (["--columns", "x_c=\u0662,x_m=3", "--fs", "1024"], "x_c=\u0662: a column number is written in ASCII digits"),
    (["--columns", "x_c=2,x_m=3,x_c=3", "--fs", "1024"], "--columns: x_c is given twice ('2' and '3')"),
    (["--columns", "x_c=2,x_m=3", "--units", "x_c=mm,x_c=m", "--fs", "1024"],
     "--units: x_c is given twice ('mm' and 'm')"),
])
def test_channel_maps_with_foreign_digits_or_repeated_keys_are_refused(tmp_path, capsys, argv, key):
    """Campaign item 5: ``--columns x_c=٢`` was read as column 2 and a repeated key silently took
    the last value (RecordMap.parse, behind every command that reads records)."""
    t, x_c, x_m = _sine_rows()
    path = _write(tmp_path, "r.csv", "\n".join(f"{a!r},{b!r},{c!r}" for a, b, c in zip(t, x_c, x_m)) + "\n")
    assert key in _one_error_line(capsys, 2, ["identify", path, "--poles", "2", *argv])


def test_ctrl_c_stops_the_command_even_when_a_library_swallows_it():
    """A bare ``except:`` in a library the command runs drops the KeyboardInterrupt; the console
    script's grace timer still ends it with the one line and exit 130 (the fault this guards
    against made the Ctrl-C test above fail once in six runs: the search ran on)."""
    # the interrupt can only land inside the try: the test sends it after "ready", which is printed
    # inside it (an event, not a time); then the swallowed interrupt leaves a command running on
    code = ("import time, rths_design.cli._interrupt as i\n"
            "i.GRACE_S = 0.5\n"
            "i.install('design')\n"
            "try:\n"
            "    print('ready', flush=True)\n"
            "    time.sleep(600)\n"
            "except KeyboardInterrupt:\n"       # what a careless library does
            "    pass\n"
            "time.sleep(600)\n")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline() == "ready\n"          # the handler is installed
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 130 and err == "rths-design design: interrupted\n"
