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

from rths_design.compensators import AdaptiveInverseCompensator, LinearController
from rths_design.exceptions import FileFormatError, InputError, ParameterError
from rths_design.io import harness_source, read_c, read_controller, save_controller, write_c
from rths_design.lti import dlsim
from rths_design.synthesis import realize, rounding_error

STEPS = 100_000
CC = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
needs_cc = pytest.mark.skipif(CC is None, reason="no system C compiler (cc, gcc or clang; or $CC) on this machine")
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
                          str(examples / "uncertainty_kp_table7_2.toml"), "--budget", "100", "--seed", "0"),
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
    """A controller file's name or kind with a line break or ``*/`` stays inside the comment."""
    K = control.ss([[0.5]], [[1.0, -1.0]], [[0.2]], [[1.0, -1.0]], 1 / 1024)
    out = write_c(K, tmp_path, "k", kind='evil"\n#error kind */', source="x.json\n#error injected */ int y;")
    for f in (out.header, out.source):
        lines = f.read_text().splitlines()
        assert not any(line.startswith("#error") or line.startswith(" int y") for line in lines), f
    assert read_c(out.header).kind == "evil__#error kind */"
    if CC is not None:
        r = subprocess.run([CC, *CFLAGS, "-fsyntax-only", "k.c"], cwd=tmp_path, capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
