"""Records as acquisition systems write them (issue: records as labs write them).

The records here are written by the tests themselves in each style a DAQ or MATLAB produces
(time stamps at 9 or 6 significant digits, ``%.6f``, Gaussian clock jitter of 1% of a step, no
header, semicolons, tabs, whitespace, the lab's channel names in mm and kN, .mat v5 and v7.3,
TDMS); the reference is the same data kept at full precision. The signals come from the
physical actuator model (not from the reader's own code).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.io
from hypothesis import given, settings
from hypothesis import strategies as st
from needs import import_or_fail

from rths_design.cli import main
from rths_design.exceptions import FileFormatError, InputError
from rths_design.identify import band_limited_noise, estimate_frf
from rths_design.io import RecordMap, describe, read_record, read_record_map, write_record
from rths_design.plants import TABLE_4_1, NonlinearOptions, simulate_actuator

FS = 1024.0
MM = 25.4
KN = 4.4482216152605e-3


def _signals(duration=60.0, seed=0):
    t = np.arange(int(duration * FS)) / FS
    x_c = band_limited_noise(FS, duration, (0.5, 40.0), 0.05, seed=seed)
    model = TABLE_4_1.with_parameters(nonlinear=NonlinearOptions(input_delay=2e-3))
    r = simulate_actuator(model, t, x_c)
    x_m = r.x_m + 2e-5 * np.random.default_rng(seed + 1).standard_normal(t.size)
    return t, x_c, x_m, r.f_p


@pytest.fixture(scope="module")
def base():
    return _signals()


def _write(path, header, rows, fmt_t, t, cols, sep=","):
    lines = [sep.join(header)] if header else []
    lines += [sep.join([fmt_t(t[i])] + [repr(float(c[i])) for c in cols]) for i in range(t.size)]
    path.write_text("\n".join(lines) + "\n")


def _frf(rec):
    return estimate_frf(rec.columns["x_c"], rec.columns["x_m"][None, :], rec.fs)


STYLES = {
    "9 significant digits": (lambda x: f"{x:.9g}", None),
    "6 significant digits": (lambda x: f"{x:.6g}", None),
    "%.6f": (lambda x: f"{x:.6f}", None),
}


@pytest.mark.parametrize("style", list(STYLES) + ["clock jitter 1%", "no header (--fs)", "lab names in mm",
                                                    "semicolons", "tabs", "whitespace"])
def test_every_daq_style_gives_the_full_precision_frf(tmp_path, base, style):
    """Issue figure: each style gives the same FRF as the full-precision record (to 1e-9 relative
    in the command's band, where the FRF means something; the rate is recovered exactly and the
    data columns are the same numbers, or, converted from mm and kN, the same to rounding), and
    the reader says what it read."""
    t, x_c, x_m, f = base
    ref_path = tmp_path / "ref.csv"
    write_record(ref_path, t, {"x_c": x_c, "x_m": x_m, "f_m": f})
    ref = read_record(ref_path)
    p = tmp_path / "rec.csv"
    mapping = None
    if style in STYLES:
        _write(p, ["t", "x_c", "x_m", "f_m"], None, STYLES[style][0], t, (x_c, x_m, f))
    elif style == "clock jitter 1%":
        tj = t + 0.01 / FS * np.random.default_rng(7).standard_normal(t.size)
        _write(p, ["t", "x_c", "x_m", "f_m"], None, lambda x: repr(float(x)), tj, (x_c, x_m, f))
    elif style == "no header (--fs)":
        _write(p, None, None, lambda x: repr(float(x)), t, (x_c, x_m, f))
        mapping = RecordMap.parse(columns="x_c=2,x_m=3,f_m=4", fs="1024")
    elif style == "lab names in mm":
        _write(p, ["Time", "Command", "LVDT1", "Load cell"], None, lambda x: f"{x:.6f}", t,
               (x_c * MM, x_m * MM, f * KN))
        mapping = RecordMap.parse(columns="x_c=Command,x_m=LVDT1,f_m=Load cell",
                                  units="x_c=mm,x_m=mm,f_m=kN")
    else:
        sep = {"semicolons": ";", "tabs": "\t", "whitespace": "   "}[style]
        _write(p, ["t", "x_c", "x_m", "f_m"], None, lambda x: f"{x:.9g}", t, (x_c, x_m, f), sep=sep)
    rec = read_record(p, mapping)
    assert rec.fs == 1024.0 and rec.t.size == t.size and rec.meta["rows"] == t.size
    for k in ("x_c", "x_m", "f_m"):
        assert np.max(np.abs(rec.columns[k] - ref.columns[k])) <= 1e-12 * np.max(np.abs(ref.columns[k]))
    H, H0 = _frf(rec), _frf(ref)
    assert np.array_equal(H.f_hz, H0.f_hz)
    band = (H0.f_hz >= 0.5) & (H0.f_hz <= 40.0)            # where the command has energy
    assert np.max(np.abs(H.H[..., band] / H0.H[..., band] - 1)) <= 1e-9
    text = describe(rec)
    assert "61440 rows at 1024 Hz" in text
    if style == "lab names in mm":
        assert "x_m <- LVDT1 (mm)" in text and "f_m <- Load cell (kN)" in text


def test_coarse_stamps_are_refused_and_fs_reads_them(tmp_path, base):
    """Issue figure: at 5 significant digits a 60 s record at 1024 Hz has stamps coarser than its
    step: a clear error that says so and suggests --fs; with --fs 1024 the full-precision result."""
    t, x_c, x_m, f = base
    p = tmp_path / "csvwrite.csv"
    _write(p, ["t", "x_c", "x_m"], None, lambda x: f"{x:.5g}", t, (x_c, x_m))
    with pytest.raises(FileFormatError, match=r"more coarsely than the sample step.*--fs"):
        read_record(p)
    rec = read_record(p, fs=1024.0)
    assert rec.fs == 1024.0 and np.array_equal(rec.columns["x_m"], x_m) and rec.meta["rate"].startswith("declared")


@pytest.mark.parametrize("fault, where, what", [
    ("dropped", 30001, "dropped"),
    ("repeated", 30001, "repeats the time stamp"),
    ("rate change", None, "rate changes|dropped|extra"),
    ("backwards", 30001, "backwards"),
])
def test_broken_time_columns_are_refused_with_the_row(tmp_path, base, fault, where, what):
    """Issue figure: one dropped sample, one repeated sample, a rate change halfway, time running
    backwards: each refused, naming the first offending row (the header is row 1)."""
    t, x_c, x_m, _ = base
    t, x_c, x_m = t.copy(), x_c.copy(), x_m.copy()
    i = 30000                                                          # 0-based sample index
    if fault == "dropped":
        t, x_c, x_m = np.delete(t, i), np.delete(x_c, i), np.delete(x_m, i)
    elif fault == "repeated":
        t = np.insert(t, i, t[i - 1])
        x_c, x_m = np.insert(x_c, i, x_c[i - 1]), np.insert(x_m, i, x_m[i - 1])
    elif fault == "rate change":
        t = np.concatenate([t[:i], t[i - 1] + np.arange(1, t.size - i + 1) / 1000.0])
    else:
        t[i] = t[i - 2]
    p = tmp_path / "bad.csv"
    _write(p, ["t", "x_c", "x_m"], None, lambda x: repr(float(x)), t, (x_c, x_m))
    with pytest.raises(FileFormatError, match=what) as err:
        read_record(p)
    if where is not None:
        assert f"[row {where + 1}, t]" in str(err.value)
    else:
        row = int(str(err.value).split("[row ")[1].split(",")[0])
        assert 20000 < row < 40000


def test_mat_and_tdms_twins_read_identically(tmp_path, base):
    """Issue figure: .mat v5 (scipy), .mat v7.3 (h5py, the layout MATLAB writes: column-major)
    and TDMS (npTDMS, rate from wf_increment) records read identically to their CSV twin; a
    Simulink "Structure With Time" and one data matrix with --columns by number too."""
    h5py = import_or_fail("h5py", "a dependency: pip install .")
    nptdms = import_or_fail("nptdms", "pip install '.[test]'")
    t, x_c, x_m, f = base
    n = 8192
    t, x_c, x_m = t[:n], x_c[:n], x_m[:n]
    write_record(tmp_path / "twin.csv", t, {"x_c": x_c, "x_m": x_m})
    ref = read_record(tmp_path / "twin.csv")
    scipy.io.savemat(tmp_path / "v5.mat", {"t": t, "x_c": x_c, "x_m": x_m})
    with h5py.File(tmp_path / "v73.mat", "w", userblock_size=512) as h:
        for k, v in (("t", t), ("x_c", x_c), ("x_m", x_m)):
            h.create_dataset(k, data=v[None, :])                     # MATLAB's 1 x N, stored transposed
    with open(tmp_path / "v73.mat", "r+b") as fh:
        fh.write(b"MATLAB 7.3 MAT-file, written by the tests".ljust(116, b" "))
    chans = [nptdms.ChannelObject("run", name, data, properties={"wf_increment": 1 / FS})
             for name, data in (("Command", x_c), ("LVDT1", x_m))]
    with nptdms.TdmsWriter(tmp_path / "run.tdms") as w:
        w.write_segment(chans)
    sim = {"rec": {"time": t, "signals": np.array([(x_c, "Command"), (x_m, "LVDT1")],
                                                   dtype=[("values", object), ("label", object)])}}
    scipy.io.savemat(tmp_path / "simulink.mat", sim)
    scipy.io.savemat(tmp_path / "matrix.mat", {"data": np.column_stack([t, x_c, x_m])})
    lab = RecordMap.parse(columns="x_c=Command,x_m=LVDT1")
    cases = [("v5.mat", None), ("v73.mat", None), ("run.tdms", lab),
             ("simulink.mat", RecordMap.parse(columns="t=rec.time,x_c=Command,x_m=LVDT1")),
             ("matrix.mat", RecordMap.parse(columns="t=1,x_c=2,x_m=3"))]
    for name, mapping in cases:
        rec = read_record(tmp_path / name, mapping)
        assert rec.fs == ref.fs and np.array_equal(rec.t, ref.t), name
        for k in ("x_c", "x_m"):
            assert np.array_equal(rec.columns[k], ref.columns[k]), (name, k)


def test_channel_map_file_and_errors(tmp_path, base):
    """A lab's map as a TOML file, reused; a missing mapped channel names it and lists what the
    file has; x_c beside x_c1 is refused; a unit that is not one is refused."""
    t, x_c, x_m, _ = base
    p = tmp_path / "lab.csv"
    _write(p, ["Time", "Command", "LVDT 1"], None, lambda x: f"{x:.9g}", t[:4096], (x_c[:4096] * MM, x_m[:4096] * MM))
    lab = tmp_path / "lab.toml"
    lab.write_text('[columns]\nx_c = "Command"\nx_m = "LVDT 1"\n[units]\nx_c = "mm"\nx_m = "mm"\n')
    rec = read_record(p, read_record_map(lab))
    assert np.allclose(rec.columns["x_m"], x_m[:4096], rtol=1e-12, atol=0)
    with pytest.raises(FileFormatError, match=r"\[x_m\] maps to 'LVDT1', which the file does not have "
                                              r"\(it has: Time, Command, LVDT 1\)"):
        read_record(p, RecordMap.parse(columns="x_c=Command,x_m=LVDT1"))
    q = tmp_path / "both.csv"
    write_record(q, t[:64], {"x_c": x_c[:64], "x_m": x_m[:64], "x_c1": x_c[:64], "x_m1": x_m[:64]})
    with pytest.raises(FileFormatError, match="not both"):
        read_record(q)
    with pytest.raises(InputError, match="unit 'inch' of x_m"):
        RecordMap.parse(units="x_m=inch")
    with pytest.raises(FileFormatError, match=r"\[t\] missing.*--fs"):
        read_record(_headerless(tmp_path, x_c, x_m), RecordMap.parse(columns="x_c=1,x_m=2"))


def _headerless(tmp_path, x_c, x_m):
    p = tmp_path / "two.csv"
    p.write_text("\n".join(f"{float(a)!r},{float(b)!r}" for a, b in zip(x_c[:256], x_m[:256])) + "\n")
    return p


def test_cli_reads_the_labs_records(tmp_path, base, capsys):
    """identify and diagnose go through the one reader with --columns/--units/--map/--fs and say
    what they read; the result is that of the full-precision record."""
    t, x_c, x_m, _ = base
    n = 16384
    ref = tmp_path / "ref.csv"
    write_record(ref, t[:n], {"x_c": x_c[:n], "x_m": x_m[:n]})
    lab = tmp_path / "daq.txt"
    _write(lab, ["Time", "Command", "LVDT1"], None, lambda x: f"{x:.6g}", t[:n], (x_c[:n] * MM, x_m[:n] * MM),
           sep="\t")
    assert main(["identify", str(ref), "--poles", "4", "--band", "1:40", "--delay", "5"]) == 0
    want = capsys.readouterr().out.splitlines()[2:]
    assert main(["identify", str(lab), "--poles", "4", "--band", "1:40", "--delay", "5",
                 "--columns", "x_c=Command,x_m=LVDT1", "--units", "x_c=mm,x_m=mm"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith(f"read {lab}: {n} rows at 1024 Hz") and "x_m <- LVDT1 (mm)" in out[0]
    assert out[2:] == want
    assert main(["identify", str(lab), "--poles", "4", "--columns", "x_c=Command,x_m=LVDT2"]) == 2
    err = capsys.readouterr().err
    assert "LVDT2" in err and "it has: Time, Command, LVDT1" in err and "\n" not in err.strip()


@settings(max_examples=150, deadline=None, database=None)
@given(st.binary(max_size=400) | st.text(alphabet="t,x_cm0123456789.-e\n;\tnaNI ", max_size=400))
def test_malformed_record_files_give_clean_errors(tmp_path_factory, data):
    """Fuzz: any bytes or text in a record file is a clean project error or a correct read."""
    p = tmp_path_factory.mktemp("fuzz") / "r.csv"
    p.write_bytes(data if isinstance(data, bytes) else data.encode())
    try:
        rec = read_record(p)
    except InputError:
        return
    assert rec.t.size >= 16 and np.all(np.isfinite(rec.columns["x_c"]))


def test_diagnosis_is_the_same_from_the_labs_files(tmp_path, capsys):
    """Issue figure: the diagnosis of records written the lab's way (semicolons, names in mm,
    stamps at 6 significant digits with 1% clock jitter; a headerless file with --fs) equals the
    diagnosis of the full-precision records: the same verdict, parameters and gaps (to 1e-9)."""
    import json
    model = TABLE_4_1.with_parameters(nonlinear=NonlinearOptions(input_delay=3e-3))
    runs = []
    for k, rms in enumerate((0.01, 0.05)):
        t = np.arange(3072) / FS
        x_c = band_limited_noise(FS, 3.0, (0.5, 30.0), rms, seed=11 + k)
        x_m = simulate_actuator(model, t, x_c).x_m + 2e-5 * np.random.default_rng(31 + k).standard_normal(t.size)
        runs.append((t, x_c, x_m))
    nominal = tmp_path / "act.toml"
    nominal.write_text("[actuator]\n" + "\n".join(f"{k} = {getattr(TABLE_4_1, k)!r}" for k in
                                                  ("Kp", "tau_v", "Kq", "Kc", "A", "Cl", "Vt", "beta_e"))
                       + "\n[specimen]\n" + "\n".join(f"{k} = {getattr(TABLE_4_1, k)!r}" for k in ("m", "c", "k")))
    styles = {"ref": [], "lab": ["--columns", "x_c=Command,x_m=LVDT1", "--units", "x_c=mm,x_m=mm"],
              "bare": ["--columns", "x_c=1,x_m=2", "--fs", "1024"]}
    results = {}
    for style, extra in styles.items():
        paths = []
        for k, (t, x_c, x_m) in enumerate(runs):
            p = tmp_path / f"{style}{k}.csv"
            if style == "ref":
                write_record(p, t, {"x_c": x_c, "x_m": x_m})
            elif style == "lab":
                tj = t + 0.01 / FS * np.random.default_rng(k).standard_normal(t.size)
                _write(p, ["Time", "Command", "LVDT1"], None, lambda x: f"{x:.6g}", tj, (x_c * MM, x_m * MM), sep=";")
            else:
                p.write_text("\n".join(f"{float(a)!r} {float(b)!r}" for a, b in zip(x_c, x_m)) + "\n")
            paths.append(str(p))
        js = tmp_path / f"{style}.json"
        assert main(["diagnose", "--model", str(nominal), "--data", *paths, "--json", str(js), *extra]) == 0
        results[style] = json.loads(js.read_text())
    capsys.readouterr()
    ref = results["ref"]
    assert ref["effect"] == "time_delay"
    for style in ("lab", "bare"):
        r = results[style]
        assert r["effect"] == ref["effect"] and [e["effect"] for e in r["effects"]] == \
            [e["effect"] for e in ref["effects"]]
        for k, v in ref["parameters"].items():
            assert r["parameters"][k] == pytest.approx(v, rel=1e-9)
        assert r["gap_before"] == pytest.approx(ref["gap_before"], rel=1e-9)
        assert r["gap_after"] == pytest.approx(ref["gap_after"], rel=1e-9)


@pytest.mark.parametrize("where", ["comment", "header"])
def test_a_line_of_64_kib_or_more_before_the_data_is_read(tmp_path, base, where):
    """The hostile-input campaign: a header or comment line of 64 KiB or more made the record
    "empty" (the first 64 KiB were all the reader looked at). The reader now reads on until it
    has the first data rows; the data are the numbers written."""
    t, x_c, x_m, _ = base
    n = 2048
    long = "y" * (100 * 1024)
    head = (f"#{long}\n" if where == "comment" else "") + "t,x_c,x_m" + (f",{long}" if where == "header" else "")
    rows = [f"{float(t[i])!r},{float(x_c[i])!r},{float(x_m[i])!r}" + (",0.0" if where == "header" else "")
            for i in range(n)]
    p = tmp_path / "long.csv"
    p.write_text(head + "\n" + "\n".join(rows) + "\n")
    rec = read_record(p)
    assert rec.t.size == n and rec.fs == FS
    assert np.array_equal(rec.columns["x_c"], x_c[:n]) and np.array_equal(rec.columns["x_m"], x_m[:n])


def test_a_hash_in_a_column_name_is_kept_and_comment_lines_still_read(tmp_path, base):
    """A ``#`` inside a data row is refused (pandas would drop the rest of the row), but a header
    name may hold one (``LVDT #1``) and whole-line comments stay comments, also mid-file."""
    t, x_c, x_m, _ = base
    n = 256
    rows = [f"{float(t[i])!r},{float(x_c[i])!r},{float(x_m[i])!r}" for i in range(n)]
    rows.insert(100, "# operator note: valve #2 swapped")
    p = tmp_path / "hash.csv"
    p.write_text("# run #7\nt,Command #1,LVDT #1\n" + "\n".join(rows) + "\n")
    rec = read_record(p, RecordMap.parse(columns="x_c=Command #1,x_m=LVDT #1"))
    assert np.array_equal(rec.columns["x_m"], x_m[:n])
