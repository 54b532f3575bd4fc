"""From the design to the real-time target: C code, Simulink parameters and controller import
(docs/interfaces.md section 2b).

The compiled code is checked against the toolbox's own step, not against itself: the designs come
from ``rths-design design`` (the eq. (6.17) SISO default design, the eq. (8.4) MIMO design with 32
states, and a robust-design search: two degrees of freedom, 22 states), the C pair from ``rths-design export``, and the system C
compiler builds it with the driver of :func:`rths_design.io.harness_source`. Each design is driven
10^5 steps by two input sequences (seeded white noise on every input, and a chirp with ``x_m`` =
0.9 ``x_d`` three samples late, as in a tracking loop) and compared with the Python step of the
controller file's own matrices (:func:`rths_design.lti.dlsim`; the first 500 steps also against
:class:`~rths_design.compensators.LinearController`, whose numpy products sum in another order):

- double: within 1e-12 of the largest command of the Python step of the header's own matrices
  (issue figure), and the exported realization off the designed matrices by no more than ten
  times their own predicted double-precision rounding (:mod:`rths_design.synthesis.realization`:
  the designed matrices are no exact reference below that level; measured 2.2e-12 of the
  largest command for eq. (8.4) on the chirp);
- float: within the rounding error that :func:`rths_design.synthesis.rounding_error` predicts for
  the exported realization, and not below a twentieth of it (the prediction is not vacuous).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess

import control
import numpy as np
import pytest
import scipy.io
from cli_in_process import run_main
from needs import missing, needs

from rths_design.compensators import AdaptiveInverseCompensator, LinearController
from rths_design.exceptions import FileFormatError, InputError, ParameterError
from rths_design.io import harness_source, read_c, read_controller, save_controller, write_c
from rths_design.lti import dlsim
from rths_design.synthesis import realize, rounding_error

STEPS = 100_000
CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
needs_cc = needs("a C compiler (cc, gcc or clang; or $CC)", CC is not None, "apt-get install gcc")
CFLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror"]


def _design(tmp_path_factory, examples, name, *extra):
    d = tmp_path_factory.mktemp(name)
    rc, out, err = run_main(["design", str(examples / extra[0]), *extra[1:], "--out", f"{name}.json"], d)
    assert rc == 0, err
    return d / f"{name}.json"


@pytest.fixture(scope="module")
def designs(tmp_path_factory, examples):
    """The three controllers of the issue, designed by the CLI."""
    return {
        "siso": _design(tmp_path_factory, examples, "siso", "frame_eq6_17.toml"),
        "mimo": _design(tmp_path_factory, examples, "mimo", "two_floor_eq8_4.toml"),
        "robust": _design(tmp_path_factory, examples, "robust", "frame_eq6_17.toml", "--optimize", "--partition",
                          str(examples / "partition_table7_1.toml"), "--uncertainty",
                          str(examples / "uncertainty_kp_table7_2.toml"), "--budget", "100", "--seed", "0",
                          "--no-time-check"),                  # the check in time: tests/test_twodof.py
    }


def _inputs(p: int, kind: str) -> np.ndarray:
    if kind == "random":
        return 0.1 * np.random.default_rng(7).standard_normal((2 * p, STEPS))
    t = np.arange(STEPS) / 1024.0
    chirp = 0.1 * np.sin(2 * np.pi * (0.1 * t + (20.0 - 0.1) / (2 * t[-1]) * t ** 2))
    u = np.zeros((2 * p, STEPS))
    for i in range(p):
        u[i] = chirp / (i + 1)
        u[p + i, 3:] = 0.9 * u[i, :-3]
    return u


def _compile(directory, name):
    (directory / "harness.c").write_text(harness_source(name))
    exe = directory / "harness"
    r = subprocess.run([CC, *CFLAGS, "harness.c", f"{name}.c", "-o", str(exe)], cwd=directory,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return exe


def _run(exe, u: np.ndarray) -> np.ndarray:
    r = subprocess.run([str(exe)], input=np.ascontiguousarray(u.T).tobytes(), capture_output=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return np.frombuffer(r.stdout, dtype=np.float64).reshape(u.shape[1], -1).T


@needs_cc
@pytest.mark.parametrize("case", ["siso", "mimo", "robust"])
def test_compiled_code_repeats_the_python_step(designs, tmp_path, case):
    """The issue's figures: C double to 1e-12 of the Python step, C float within the prediction."""
    ctrl = read_controller(designs[case])
    K = ctrl.system
    assert (K.nstates, K.noutputs) == {"siso": (10, 1), "mimo": (32, 2), "robust": (22, 1)}[case]
    p = K.noutputs
    py = LinearController(K)                  # the simulator's step is the reference's arithmetic
    u = {kind: _inputs(p, kind) for kind in ("random", "chirp")}
    ref = {kind: dlsim(K.A, K.B, K.C, K.D, v) for kind, v in u.items()}
    first = np.array([np.atleast_1d(py.step(u["chirp"][:p, k], u["chirp"][p:, k])) for k in range(500)]).T
    assert np.max(np.abs(first - ref["chirp"][:, :500])) <= 1e-12 * np.max(np.abs(first))   # numpy sums in its order
    for precision in ("double", "float"):
        d = tmp_path / precision
        rc, out, err = run_main(["export", str(designs[case]), "--c", str(d), "--name", case,
                                 *(["--float"] if precision == "float" else [])], tmp_path)
        assert rc == 0, err
        assert "realization" in out and f"wrote {d / case}.h" in out
        exe = _compile(d, case)
        exported = read_c(d / f"{case}.h").system
        for kind, v in u.items():
            y = _run(exe, v)
            if precision == "double":
                # the C arithmetic: the Python step of the header's own matrices (issue figure)
                own = dlsim(exported.A, exported.B, exported.C, exported.D, v)
                worst = float(np.max(np.abs(y - own)) / np.max(np.abs(ref[kind])))
                assert worst <= 1e-12, (case, kind, worst)
                # the realization: off the designed matrices by no more than their own rounding
                # (realization module docstring: the designed matrices are no exact reference
                # below it; eq. (8.4) on the chirp: 2.2e-12 of the largest command)
                moved = float(np.max(np.abs(own - ref[kind])) / np.max(np.abs(ref[kind])))
                assert moved <= 10 * rounding_error(K, v, "double"), (case, kind, moved)
            else:
                measured = float(np.sqrt(np.sum((y - ref[kind]) ** 2) / np.sum(ref[kind] ** 2)))
                predicted = rounding_error(exported, v, "float")
                assert predicted / 20 <= measured <= predicted, (case, kind, measured, predicted)


def test_realization_is_balanced_where_it_should_be(designs):
    """The balanced form's Gramians (scipy's Lyapunov solver, not the balancing code) are equal
    and diagonal; it is chosen for the eq. (6.17) design because its predicted float error is the
    least. The eq. (8.4) default design's balancing transformation is conditioned at 3.6e8, over
    MAX_CONDITION: there the form is refused by name and auto takes the least of the others."""
    import scipy.linalg

    for case in ("siso", "mimo"):
        K = read_controller(designs[case]).system
        r = realize(K)
        if case == "mimo" and r.candidates["balanced"] is None:
            assert "conditioned at" in r.notes["balanced"]
            assert r.candidates[r.form] == min(v for v in r.candidates.values() if v is not None)
            continue
        assert r.form == "balanced", r.candidates
        assert r.candidates["balanced"] == min(v for v in r.candidates.values() if v is not None)
        S = r.system
        Wc = scipy.linalg.solve_discrete_lyapunov(S.A, S.B @ S.B.T)
        Wo = scipy.linalg.solve_discrete_lyapunov(S.A.T, S.C.T @ S.C)
        scale = np.max(np.abs(Wc))
        assert np.max(np.abs(Wc - Wo)) < 1e-8 * scale
        assert np.max(np.abs(Wc - np.diag(np.diag(Wc)))) < 1e-8 * scale
        assert r.response_error < 1e-12


def test_unstable_controller_gets_the_schur_form():
    """An integrator has no Gramians: balanced is refused by name, auto takes another form."""
    K = control.ss([[1.0, 0.0], [0.1, 0.5]], [[1.0, -1.0], [0.0, 0.3]], [[0.2, 1.0]], [[0.5, -0.5]], 1 / 1024)
    r = realize(K)
    assert r.form in ("schur", "as-designed") and r.candidates["balanced"] is None
    assert "not stable" in r.notes["balanced"]
    with pytest.raises(ParameterError, match="balanced"):
        realize(K, "balanced")


@needs_cc
def test_static_controller_compiles(tmp_path):
    """A controller without state (``--method none`` or a gain) has only D."""
    K = control.ss([], [], [], [[2.0, 0.0, -2.0, 0.0], [0.0, 1.5, 0.0, -1.5]], 1 / 512)
    out = write_c(K, tmp_path, "gain2", precision="double")
    assert "gain2_A" not in out.source.read_text()
    exe = _compile(tmp_path, "gain2")
    u = np.random.default_rng(1).standard_normal((4, 50))
    assert np.max(np.abs(_run(exe, u) - dlsim(K.A, K.B, K.C, K.D, u))) <= 1e-15 * np.max(np.abs(u))
    back = read_c(out.header)
    assert back.fs == 512.0 and back.system.nstates == 0 and np.array_equal(back.system.D, K.D)


def test_simulink_file_reloads_and_analyzes_like_the_json(designs, examples, tmp_path):
    """The .mat reloads through scipy into the controller file's matrices, and ``analyze`` on it,
    and on the C header, gives the JSON's limit."""
    src = designs["siso"]
    rc, out, err = run_main(["export", str(src), "--simulink", "k_simulink.mat"], tmp_path)
    assert rc == 0, err
    v = scipy.io.loadmat(tmp_path / "k_simulink.mat")
    K = read_controller(src).system
    for part in "ABCD":
        assert np.array_equal(v[part], getattr(K, part)), part
    assert v["Ts"].item() == K.dt and not np.any(v["x0"]) and v["x0"].shape == (K.nstates, 1)
    assert [str(x[0]) for x in v["inputs"].ravel()] == ["x_d", "x_m"]
    run_main(["export", str(src), "--c", "cdir", "--name", "k"], tmp_path)
    limits = {}
    for name, ctrl in (("json", str(src)), ("mat", "k_simulink.mat"), ("c", "cdir/k.h")):
        rc, out, err = run_main(["analyze", str(examples / "frame_eq6_17.toml"), "--controller", ctrl,
                                 "--partition", str(examples / "partition_table7_1.toml"), "--method", "sampled",
                                 "--json", f"{name}.json"], tmp_path)
        assert rc == 0, err
        sweep = json.loads((tmp_path / f"{name}.json").read_text())["sweeps"]["sampled"]
        limits[name] = (sweep["limit"], sweep["first_unstable"], sweep["measure"])
    assert limits["mat"] == limits["json"]                  # the same matrices: bit for bit
    assert limits["c"][:2] == limits["json"][:2]             # the balanced form: the same limit,
    assert np.allclose(limits["c"][2], limits["json"][2], rtol=1e-9, atol=0)   # radii to rounding


def test_a_labs_own_mat_with_its_variable_names(tmp_path):
    """``--vars`` maps a lab's names; the order x_d, x_m is the file's, and is checked where named."""
    K = control.ss([[0.9, 0.1], [0.0, 0.7]], [[1.0, -1.0], [0.2, 0.1]], [[0.5, 0.25]], [[2.0, -2.0]], 1 / 2048)
    scipy.io.savemat(tmp_path / "lab.mat", {"Ak": K.A, "Bk": K.B, "Ck": K.C, "Dk": K.D, "dt": 1 / 2048})
    f = read_controller(tmp_path / "lab.mat", {"A": "Ak", "B": "Bk", "C": "Ck", "D": "Dk", "Ts": "dt"})
    assert f.fs == 2048.0 and f.kind == "imported"
    assert all(np.array_equal(getattr(f.system, p), getattr(K, p)) for p in "ABCD")
    rc, out, err = run_main(["export", "lab.mat", "--vars", "A=Ak,B=Bk,C=Ck,D=Dk,Ts=dt", "--simulink", "s.mat"],
                            tmp_path)
    assert rc == 0, err
    cases = [
        (["export", "lab.mat", "--simulink", "x.mat"], "lacks the state-space variables"),
        (["export", "lab.mat", "--vars", "A=Ak,B=Bk,C=Ck,D=Dk,Q=dt", "--simulink", "x.mat"], "'Q' is not one of"),
        (["export", "lab.mat", "--vars", "A=Ak,B", "--simulink", "x.mat"], "KEY=NAME"),
    ]
    scipy.io.savemat(tmp_path / "err.mat", {"A": K.A, "B": K.B[:, :1], "C": K.C, "D": K.D[:, :1], "Ts": 1e-3})
    cases.append((["export", "err.mat", "--simulink", "x.mat"], "error-feedback controller"))
    scipy.io.savemat(tmp_path / "x0.mat", {"A": K.A, "B": K.B, "C": K.C, "D": K.D, "Ts": 1e-3, "x0": [[1.0], [0.0]]})
    cases.append((["export", "x0.mat", "--simulink", "x.mat"], "x0"))
    save_controller(tmp_path / "ours.json", K, kind="linear", fs=2048)
    cases.append((["export", "ours.json", "--vars", "A=Ak", "--simulink", "x.mat"], "lab's .mat"))
    scipy.io.savemat(tmp_path / "swap.mat", {"A": K.A, "B": K.B, "C": K.C, "D": K.D, "Ts": 1e-3,
                                             "inputs": np.array(["x_m", "x_d"], dtype=object)[None, :]})
    cases.append((["export", "swap.mat", "--simulink", "x.mat"], "swapped"))
    for argv, words in cases:
        rc, out, err = run_main(argv, tmp_path)
        assert rc == 2 and words in err and len(err.strip().splitlines()) == 1, (argv, err)
        assert not (tmp_path / "x.mat").exists()


def test_python_only_compensators_are_refused(tmp_path):
    with pytest.raises(InputError, match="exists only as Python code"):
        write_c(AdaptiveInverseCompensator(15.0), tmp_path, "adaptive")
    assert not list(tmp_path.iterdir())
    c = LinearController(control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024), kind="inverse")
    assert write_c(c, tmp_path, "lin").realization.system.nstates == 1


def test_export_arguments_are_checked(designs, tmp_path):
    src = str(designs["siso"])
    for argv, words in [
        (["export", src], "give --c DIR and/or --simulink"),
        (["export", src, "--c", "d", "--name", "int"], "C identifier"),
        (["export", src, "--c", "d", "--name", "9lives"], "C identifier"),
        (["export", src, "--simulink", "k.mat", "--float"], "--float is for --c"),
        (["export", src, "--simulink", "k.json"], ".mat"),
    ]:
        rc, out, err = run_main(argv, tmp_path)
        assert rc == 2 and words in err and len(err.strip().splitlines()) == 1, (argv, err)
    assert not (tmp_path / "d").exists() or not list((tmp_path / "d").iterdir())


def test_a_tampered_c_pair_is_refused_not_compiled(tmp_path):
    """The reader parses numbers with one grammar; anything else names the file and the matrix."""
    K = control.ss([[0.5, 0.1], [0.0, 0.2]], [[1.0, -1.0], [0.5, 0.5]], [[0.2, 0.1]], [[1.0, -1.0]], 1 / 1024)
    out = write_c(K, tmp_path, "k")
    text = out.source.read_text()
    first = text.split("k_A[2][2] = {\n    {")[1].split(",")[0]
    bad = {
        "a call": text.replace(first, 'system("rm -rf /")', 1),
        "a dimension": text.replace("k_B[2][2]", "k_B[3][2]"),
        "a lost number": text.replace(first + ", ", "", 1),
        "a lost matrix": text.replace("static const k_real k_C", "static const k_real k_Q"),
    }
    for what, t in bad.items():
        out.source.write_text(t)
        with pytest.raises(FileFormatError) as exc:
            read_c(out.header)
        assert "k.c" in str(exc.value), what
    out.source.unlink()
    with pytest.raises(FileFormatError, match="is missing"):
        read_c(out.header)


def test_names_from_files_cannot_reach_the_code(tmp_path):
    """A controller file's name or kind with ``*/``, ``/*``, ``??/`` (a trigraph under ``-std=c99``),
    a quote or a backslash, and a source name with a line break, stay inside the comment and the
    string: the pair compiles with ``-Werror`` (``-Wcomment`` included) and reads back the kind."""
    K = control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024)
    kind = 'evil" #error kind */ x /* ??/ \\'
    out = write_c(K, tmp_path, "k", kind=kind, source="x.json\n#error injected */ int y; /* ??/")
    for f in (out.header, out.source):
        lines = f.read_text().splitlines()
        assert not any(line.startswith("#error") or line.startswith(" int y") for line in lines), f
    assert read_c(out.header).kind == 'evil_ #error kind */ x /* ??/ _'
    if CC is None:
        missing("a C compiler (cc, gcc or clang; or $CC)", "apt-get install gcc")
    r = subprocess.run([CC, *CFLAGS, "-fsyntax-only", "k.c"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


# --- the hostile-input campaign: the reader is a strict tokenizer, the writer safe by construction ----

def compiled_matrices(directory, name: str, parts: str = "ABCD", must_compile: bool = True) -> dict | None:
    """The matrices ``<name>_<part>`` as the C compiler builds them from ``<name>.c`` (a probe that
    includes the source and prints every element with 17 digits): the reference of the reader.
    None when the probe does not compile and ``must_compile`` is false (shared with the fuzz
    campaign of tests/test_fuzz.py)."""
    prints = []
    for part in parts:
        m = f"{name}_{part}"
        prints += [f'    printf("%u %u\\n", (unsigned)(sizeof {m} / sizeof {m}[0]), '
                   f'(unsigned)(sizeof {m}[0] / sizeof {m}[0][0]));',
                   f'    for (i = 0; i < sizeof {m} / sizeof {m}[0][0]; i++) printf("%.17g\\n", '
                   f'(double)((const {name}_real *){m})[i]);']
    (directory / "probe.c").write_text("\n".join([f'#include <stdio.h>\n#include "{name}.c"', "int main(void)", "{",
                                                  "    size_t i;", *prints, "    return 0;", "}", ""]))
    r = subprocess.run([CC, "-std=c99", "-w", "probe.c", "-o", "probe"], cwd=directory, capture_output=True, text=True,
                       timeout=120)
    if r.returncode != 0 and not must_compile:
        return None
    assert r.returncode == 0, r.stderr
    out = iter(subprocess.run([str(directory / "probe")], capture_output=True, text=True, timeout=60).stdout.split())
    found = {}
    for part in parts:
        rows, cols = int(next(out)), int(next(out))
        found[part] = np.array([float(next(out)) for _ in range(rows * cols)]).reshape(rows, cols)
    return found


def _gain_pair(tmp_path, name="kh"):
    K = control.ss([], [], [], [[85.697, -1.4506]], 1 / 1024)
    out = write_c(K, tmp_path, name)
    return out, out.source.read_text(), out.header.read_text()


ROW = "{85.697, -1.4506}"


@pytest.mark.parametrize("where, edit, words", [
    ("c", lambda s: s.replace("{\n    " + ROW + "\n}", "{ 1.0, " + ROW + " }"), "'1.0' where '{' belongs"),
    ("c", lambda s: s.replace(ROW + "\n}", ROW + ", 7.0\n}"), "'7.0' where '{' belongs"),
    ("c", lambda s: s.replace(ROW, "{85.697, garbage + -1.4506}"), "'garbage' where a number belongs"),
    ("c", lambda s: s.replace(ROW, "{85.697 /* }, { */ -1.4506}"), "'-' where ',' belongs"),
    ("c", lambda s: s.replace(ROW, "{85.697, 1_0.5}"), "'1_0.5', which is not a floating constant"),
    ("c", lambda s: s.replace(ROW, "{85, -1.4506}"), "'85', which is not a floating constant"),   # an int
    ("c", lambda s: s.replace(ROW, "{85.697f, -1.4506}"), "a float constant in a double file"),
    ("c", lambda s: s.replace(ROW, "{1e-320, -1.4506}"), "below the smallest normal number"),
    ("c", lambda s: s.replace(ROW, "{1e999, -1.4506}"), "must be a finite number"),
    ("c", lambda s: s.replace('#include "kh.h"', '#include "kh.h"\n#define kh_D kh_E'), "directive"),
    ("c", lambda s: s.replace(ROW, ROW + " /* never closed"), "[kh_D]"),
    ("h", lambda s: s.replace("KH_NSTATES 0", "KH_NSTATES 600"), "is 600 (at most 512)"),
    ("h", lambda s: s.replace("KH_NSTATES 0", "KH_NSTATES 1_0"), "must be a whole number in decimal digits"),
    ("h", lambda s: s.replace("KH_FS 1024.0", "KH_FS 1e300"), "outside 1e-06 - 1e+09 Hz"),
    ("h", lambda s: s.replace("typedef double", "typedef float"), "KH_PRECISION says double"),
    ("h", lambda s: s.replace('KH_KIND "linear"', 'KH_KIND "hinf.v2"'), "[KH_KIND] must be a name"),
    ("h", lambda s: s.replace("#define KH_NACT 1", "#define KH_NACT 1\n#define KH_NACT 2"), "defined twice"),
    ("h", lambda s: s.replace('KH_KIND "linear"', 'KH_KIND "??/"'), "trigraph"),
])
def test_hand_edited_c_pairs_are_refused_in_one_line(tmp_path, where, edit, words):
    """The campaign's cases: text outside the row braces, a number the compiler reads otherwise
    (an int, an ``f`` suffix, ``1_0``), a subnormal, 600 states, a rate of 1e300 Hz, a retyped
    matrix, a dotted kind, a redefinition, a trigraph: one line naming the file, nothing written."""
    out, src, hdr = _gain_pair(tmp_path)
    f, text = (out.source, src) if where == "c" else (out.header, hdr)
    edited = edit(text)
    assert edited != text
    f.write_text(edited)
    rc, _, err = run_main(["export", "kh.h", "--simulink", "s.mat"], tmp_path)
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert words in err and f"kh.{where}" in err and "Traceback" not in err
    assert not (tmp_path / "s.mat").exists()


@needs_cc
@pytest.mark.parametrize("edit", [
    lambda s: s.replace(ROW, "{85.697 /* }, { */, -1.4506}"),       # a comment is one space
    lambda s: s.replace(ROW, "{85.697, // }, {\n -1.4506,}"),         # a line comment, a trailing comma
    lambda s: s.replace(ROW, "{ 0085.6970e0 , -.14506E+1 }"),         # other spellings of the numbers
])
def test_the_c_reader_reads_what_the_compiler_builds(tmp_path, edit):
    """What the reader accepts it reads as the compiler does: D from a probe compiled against the
    edited source equals the reader's, digit for digit."""
    out, src, _ = _gain_pair(tmp_path)
    out.source.write_text(edit(src))
    D = read_c(out.header).system.D
    assert np.array_equal(D, [[85.697, -1.4506]])
    assert np.array_equal(compiled_matrices(tmp_path, "kh", "D")["D"], D)


@pytest.mark.parametrize("blocker", ["directory", "fifo"])
def test_a_blocked_c_output_writes_neither_file(tmp_path, blocker):
    """``out/k.c`` a directory or a FIFO: exit 2 in one line, and ``out/k.h`` is neither made nor
    changed (both outputs are checked before either is written)."""
    save_controller(tmp_path / "k.json", control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024),
                    kind="inverse", fs=1024)
    for earlier in (None, "/* the earlier header */\n"):
        out = tmp_path / f"out_{earlier is None}"
        out.mkdir()
        if earlier is not None:
            (out / "k.h").write_text(earlier)
        (out / "k.c").mkdir() if blocker == "directory" else os.mkfifo(out / "k.c")
        rc, _, err = run_main(["export", "k.json", "--c", out.name, "--name", "k"], tmp_path)
        assert rc == 2 and len(err.strip().splitlines()) == 1 and f"{out.name}/k.c" in err, err
        assert (not (out / "k.h").exists()) if earlier is None else (out / "k.h").read_text() == earlier
        assert sorted(os.listdir(out)) == (["k.c"] if earlier is None else ["k.c", "k.h"])


def test_a_failed_second_write_restores_the_first(tmp_path, monkeypatch):
    """The pair is written file by file, atomically each; when the source cannot be written the
    header gets its earlier content back (or is removed): a failure leaves the earlier pair."""
    import rths_design.io.ccode as ccode

    K = control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024)
    real_write = ccode.atomic_write

    def failing(path, data):
        if str(path).endswith(".c"):
            raise InputError(f"{path}: cannot be written: No space left on device")
        real_write(path, data)
    monkeypatch.setattr(ccode, "atomic_write", failing)
    with pytest.raises(InputError, match="No space left"):
        write_c(K, tmp_path / "new", "k")
    assert not list((tmp_path / "new").iterdir())
    (tmp_path / "old").mkdir()
    (tmp_path / "old" / "k.h").write_text("earlier")
    with pytest.raises(InputError, match="No space left"):
        write_c(K, tmp_path / "old", "k")
    assert (tmp_path / "old" / "k.h").read_text() == "earlier" and not (tmp_path / "old" / "k.c").exists()


@pytest.mark.parametrize("argv, words", [
    (["--name", "_"], "must be a C identifier"),            # the type would be __real, a GCC keyword
    (["--name", "_K"], "must be a C identifier"),           # _K_NSTATES: reserved
    (["--name", "__k"], "must be a C identifier"),
    (["--name", "memo"], "str, mem or wcs"),                 # memo_init: reserved for <string.h>
])
def test_reserved_c_names_are_refused(tmp_path, argv, words):
    save_controller(tmp_path / "k.json", control.ss([], [], [], [[1.0, -1.0]], 1 / 1024), kind="none", fs=1024)
    rc, _, err = run_main(["export", "k.json", "--c", "out", *argv], tmp_path)
    assert rc == 2 and words in err and "name must be" in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "out").exists()


@needs_cc
@pytest.mark.parametrize("stem, kind, name", [
    ("\u00e9", "none", None),                  # no ASCII letter or digit: refused, give --name
    ("_x", "*/ x /*", "x"),                   # a kind that would close the comment
    ("9lives", "??/", "k_9lives"),            # a trigraph under -std=c99
    ("strain", 'a "quoted" ??= kind \\', "k_strain"),
])
def test_c_identifiers_and_comments_are_safe_by_construction(tmp_path, stem, kind, name):
    """The default name is the file stem made an identifier (or refused); hostile kinds compile
    with -std=c99 -Wall -Wextra -pedantic -Werror and the compiled step is the controller's."""
    K = control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024)
    save_controller(tmp_path / f"{stem}.json", K, kind=kind, fs=1024)
    rc, out, err = run_main(["export", f"{stem}.json", "--c", "out"], tmp_path)
    if name is None:
        assert rc == 2 and "give --name" in err and len(err.strip().splitlines()) == 1, err
        return
    assert rc == 0, err
    exe = _compile(tmp_path / "out", name)
    u = np.random.default_rng(2).standard_normal((2, 64))
    assert np.allclose(_run(exe, u), dlsim(K.A, K.B, K.C, K.D, u), rtol=0, atol=1e-12)
    back = read_c(tmp_path / "out" / f"{name}.h")
    assert back.kind == kind.replace('"', "_").replace("\\", "_")


@pytest.mark.parametrize("directory, words", [
    ("x" * 300, "cannot be the output directory (File name too long)"),      # found by the fuzz campaign
    ("k.json/sub", "cannot be the output directory (Not a directory)"),
    ("k.json", "is not a directory"),
])
def test_an_unusable_c_directory_is_one_line(tmp_path, directory, words):
    save_controller(tmp_path / "k.json", control.ss([], [], [], [[1.0, -1.0]], 1 / 1024), kind="none", fs=1024)
    rc, _, err = run_main(["export", "k.json", "--c", directory, "--name", "k"], tmp_path)
    assert rc == 2 and words in err and len(err.strip().splitlines()) == 1, err
