"""Trusted OpenSees model files that misbehave: each ends in one line naming the file, exit 2,
never a traceback, a silent exit 0 or a hang (a model file that never returns is stopped by the
build time limit of :mod:`rths_design.rths.opensees`)."""

import json
import time

import pytest

from cli_in_process import run_main

#: A two-actuator controller with no state (x_c = x_d): enough to reach the partition reader.
PASS_THROUGH = {"format": "rths-design.controller", "version": 1, "kind": "none", "fs": 1024.0,
                "inputs": ["x_d1", "x_d2", "x_m1", "x_m2"], "outputs": ["x_c1", "x_c2"],
                "A": [], "B": [], "C": [], "D": [[1, 0, 0, 0], [0, 1, 0, 0]]}


def _analyze(tmp_path, examples, name, source):
    (tmp_path / name).write_text(source)
    part = (examples / "partition_opensees_two_floor.toml").read_text().replace("opensees_two_floor.py", name)
    (tmp_path / "part.toml").write_text(part)
    (tmp_path / "k.json").write_text(json.dumps(PASS_THROUGH))
    return run_main(["analyze", str(examples / "two_floor_eq8_4.toml"), "--controller", "k.json",
                     "--partition", "part.toml", "--trust-model-code"], tmp_path)


@pytest.mark.parametrize("name, source, reason", [
    ("model.toml", '[plant]\nexpr = "1/(s+1)"\n', "a model file is Python code (.py), not .toml"),
    ("m.py", "def build(ops):\n    raise GeneratorExit\n", "m.py line 2: building the model failed: GeneratorExit"),
    ("m.py", "import sys\ndef build(ops):\n    sys.exit(0)\n", "m.py line 3: building the model failed: it called sys.exit(0)"),
    ("m.py", "import sys\nsys.exit(3)\n", "m.py line 2: running the model file failed: it called sys.exit(3)"),
])
def test_a_trusted_model_file_that_misbehaves_is_one_line(tmp_path, examples, name, source, reason):
    rc, out, err = _analyze(tmp_path, examples, name, source)
    assert rc == 2 and err.count("\n") == 1 and reason in err, err
    assert "Traceback" not in err and "internal error" not in err


@pytest.mark.parametrize("source, what", [
    ("def build(ops):\n    while True:\n        pass\n", "building the model"),
    ("while True:\n    try:\n        pass\n    except Exception:\n        pass\n", "running the model file"),
    ("import time\ndef build(ops):\n    time.sleep(1000)\n", "building the model"),
])
def test_a_trusted_model_file_that_never_returns_is_stopped(tmp_path, examples, monkeypatch, source, what):
    monkeypatch.setenv("RTHS_DESIGN_BUILD_TIME_LIMIT", "2")
    start = time.monotonic()
    rc, out, err = _analyze(tmp_path, examples, "m.py", source)
    assert time.monotonic() - start < 60
    assert rc == 2 and err.count("\n") == 1 and f"m.py: {what} did not end within 2 s" in err, err


def test_the_build_time_limit_must_be_a_number(tmp_path, examples, monkeypatch):
    monkeypatch.setenv("RTHS_DESIGN_BUILD_TIME_LIMIT", "soon")
    rc, out, err = _analyze(tmp_path, examples, "m.py", "def build(ops):\n    return {}\n")
    assert rc == 2 and err.count("\n") == 1 and "RTHS_DESIGN_BUILD_TIME_LIMIT must be a number" in err, err
