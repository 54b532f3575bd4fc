"""Controller files (docs/interfaces.md section 2)."""

import json

import control
import numpy as np
import pytest

from rths_design.exceptions import FileFormatError, InputError
from rths_design.io import load_controller, read_controller, save_controller


def _dynamic_controller(n=1, fs=1024.0):
    rng = np.random.default_rng(3)
    A = np.diag(rng.uniform(-0.9, 0.9, 3))
    return control.ss(A, rng.normal(size=(3, 2 * n)), rng.normal(size=(n, 3)),
                      rng.normal(size=(n, 2 * n)), 1 / fs)


@pytest.mark.parametrize("suffix", [".json", ".mat"])
@pytest.mark.parametrize("n", [1, 2])
def test_round_trip(tmp_path, suffix, n):
    K = _dynamic_controller(n)
    path = tmp_path / f"k{suffix}"
    save_controller(path, K, kind="hinf-loopshaping", fs=1024.0, design={"gamma": 1.8, "epsilon_max": 0.6})
    back = read_controller(path)
    for part in "ABCD":
        assert np.array_equal(getattr(back.system, part), getattr(K, part))
    assert back.system.dt == 1 / 1024 and back.fs == 1024.0 and back.kind == "hinf-loopshaping"
    names = ["x_d", "x_m"] if n == 1 else ["x_d1", "x_d2", "x_m1", "x_m2"]
    assert list(back.system.input_labels) == names
    if suffix == ".json":
        assert back.design == {"gamma": 1.8, "epsilon_max": 0.6}


def test_static_controller_has_empty_matrices(tmp_path):
    K = control.ss([], [], [], [[1.0, -1.0]], 1 / 1024)
    save_controller(tmp_path / "k.json", K, kind="none", fs=1024)
    doc = json.loads((tmp_path / "k.json").read_text())
    assert doc["A"] == [] and doc["B"] == [] and doc["C"] == [] and doc["D"] == [[1.0, -1.0]]
    assert doc["format"] == "rths-design.controller" and doc["version"] == 1
    assert load_controller(tmp_path / "k.json").nstates == 0


def test_save_refuses_wrong_sample_time_and_shapes():
    with pytest.raises(InputError, match="dt"):
        save_controller("/tmp/never.json", _dynamic_controller(fs=512.0), kind="x", fs=1024.0)
    K = control.ss([], [], [], [[1.0, -1.0, 0.0]], 1 / 1024)
    with pytest.raises(InputError, match="inputs"):
        save_controller("/tmp/never.json", K, kind="x", fs=1024.0)
    with pytest.raises(InputError, match="StateSpace"):
        save_controller("/tmp/never.json", control.tf([1], [1, 1]), kind="x", fs=1024.0)


GOOD = {"format": "rths-design.controller", "version": 1, "kind": "none", "fs": 1024.0,
        "inputs": ["x_d", "x_m"], "outputs": ["x_c"], "A": [], "B": [], "C": [], "D": [[1.0, -1.0]]}


@pytest.mark.parametrize("change,key", [
    ({"format": "other"}, "format"), ({"version": 2}, "version"), ({"fs": 0}, "fs"),
    ({"fs": True}, "fs"), ({"D": [[1.0]]}, "D"), ({"inputs": ["x_d"]}, "inputs"),
    ({"A": [[1.0]]}, "B"), ({"extra": 1}, "extra"), ({"D": [[1.0, "a"]]}, "D[0][1]"),
    ({"design": {"gamma": 1e999}}, None),  # json writes Infinity: refused while parsing
    ({"kind": ""}, "kind"),
])
def test_malformed_controller_files(tmp_path, change, key):
    doc = dict(GOOD, **change)
    path = tmp_path / "k.json"
    path.write_text(json.dumps(doc))
    with pytest.raises(FileFormatError) as info:
        load_controller(path)
    assert info.value.key == key


def test_overflowing_number_in_design_is_named(tmp_path):
    text = json.dumps(GOOD)[:-1] + ', "design": {"gamma": 1e999}}'
    (tmp_path / "k.json").write_text(text)
    with pytest.raises(FileFormatError) as info:
        load_controller(tmp_path / "k.json")
    assert info.value.key == "design.gamma"


def test_missing_key(tmp_path):
    doc = dict(GOOD)
    del doc["fs"]
    (tmp_path / "k.json").write_text(json.dumps(doc))
    with pytest.raises(FileFormatError, match=r"\[fs\] is missing"):
        load_controller(tmp_path / "k.json")


@pytest.mark.parametrize("kind", ["hinf.v2", "a\nb", "", "x" * 201])
def test_a_kind_that_cannot_name_a_system_is_refused_when_written_too(tmp_path, kind):
    """The kind names the python-control system (no '.', no control characters, 1-200 characters:
    the signal names' rule): save_controller refuses what read_controller would refuse."""
    K = control.ss([], [], [], [[1.0, -1.0]], 1 / 1024)
    with pytest.raises(InputError, match="kind must be a name"):
        save_controller(tmp_path / "k.json", K, kind=kind, fs=1024)
    assert not list(tmp_path.iterdir())


def test_mat_and_json_refuse_the_same_inconsistent_static_controller(tmp_path):
    """A ``.mat`` with ``A = []`` and a full B (here 3x2) was read as the D-only controller; it
    and its JSON twin now give the same error, naming both shapes."""
    import scipy.io
    doc = dict(GOOD, B=[[1.0, 2.0]] * 3, C=[[1.0, 1.0, 1.0]])
    (tmp_path / "k.json").write_text(json.dumps(doc))
    scipy.io.savemat(tmp_path / "k.mat", {"A": np.zeros((0, 0)), "B": np.array(doc["B"]), "C": np.array(doc["C"]),
                                          "D": np.array(doc["D"]), "Ts": 1 / 1024})
    messages = set()
    for name in ("k.json", "k.mat"):
        with pytest.raises(FileFormatError) as info:
            read_controller(tmp_path / name)
        assert info.value.key == "B"
        messages.add(str(info.value).split(": ", 1)[1])
    assert messages == {"[B] A is empty (no states), so B and C must be empty too; got B 3x2 and C 1x3"}
