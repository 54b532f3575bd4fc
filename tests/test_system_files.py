"""System files (docs/interfaces.md section 1): the seed's plants, round trips, strictness."""

import json

import control
import numpy as np
import pytest
import scipy.io
from hypothesis import given
from hypothesis import strategies as st

from rths_design.exceptions import FileFormatError
from rths_design.io import load_system, read_system_file, save_system
from rths_design.io.systems import parse_system_document
from rths_design.plants import TABLE_4_1, ActuatorModel, NonlinearOptions

ALL_EXAMPLES = ["spring_eq6_14.toml", "spring_eq6_14_expr.toml", "frame_eq6_17.toml",
                "mrac_plant_eq5_25.toml", "two_floor_eq8_4.toml", "mr_damper_off_eq9_5.toml",
                "mr_damper_on_eq9_5.toml", "actuator_table4_1.toml", "target_eq6_16.toml",
                "target_eq8_5.toml"]


def coeffs(G, r=0, c=0):
    return np.asarray(G.num[r][c], float).tolist(), np.asarray(G.den[r][c], float).tolist()


@pytest.mark.parametrize("name", ALL_EXAMPLES)
def test_every_bundled_example_loads(examples, name):
    f = read_system_file(examples / name)
    G = f.system if (f.plant is not None or f.actuator is not None) else f.target
    assert isinstance(G, control.TransferFunction)
    assert f.description and "seed" in f.description


def test_eq_6_14_expression_and_coefficient_forms_are_the_same_system(examples):
    a = load_system(examples / "spring_eq6_14.toml")
    b = load_system(examples / "spring_eq6_14_expr.toml")
    assert coeffs(a) == coeffs(b) == ([2.59e9], [1.0, 6.12e2, 2.82e5, 4.59e7, 2.60e9])


def test_eq_8_4_loads_as_the_2x2_plant_of_the_seed(examples):
    G = load_system(examples / "two_floor_eq8_4.toml")
    assert (G.noutputs, G.ninputs) == (2, 2)
    assert list(G.input_labels) == ["x_c1", "x_c2"] and list(G.output_labels) == ["x_m1", "x_m2"]
    # seed eq. (8.4), entry by entry (row = measured, column = command)
    assert coeffs(G, 0, 0) == ([2.83e9], [1, 5.77e2, 2.73e5, 6.05e7, 4.1e9])
    assert coeffs(G, 0, 1) == ([3.55e8], [1, 2.75e2, 1.57e5, 2.37e7, 2.6e9])
    assert coeffs(G, 1, 0) == ([1.33e6, 5.35e6], [1, 2.77e2, 7.7e4, 4.95e6, 7.15e7])
    assert coeffs(G, 1, 1) == ([3.55e9], [1, 6.57e2, 2.73e5, 6.62e7, 4.54e9])


def test_eq_6_17_dc_gain_is_the_seeds_0_917(examples):
    """seed-numbers.md: eq. (6.17) has DC gain 0.917 (4.52e9 / 4.93e9)."""
    G = load_system(examples / "frame_eq6_17.toml")
    assert control.dcgain(G) == pytest.approx(0.917, abs=5e-4)


def test_table_4_1_file_gives_the_physical_model(examples):
    f = read_system_file(examples / "actuator_table4_1.toml")
    assert f.actuator == TABLE_4_1
    assert coeffs(f.system) == coeffs(TABLE_4_1.transfer_function())


def test_target_eq_8_5_is_diagonal(examples):
    Gd = load_system(examples / "target_eq8_5.toml", which="target")
    assert coeffs(Gd, 0, 1) == ([0.0], [1.0]) and coeffs(Gd, 1, 0) == ([0.0], [1.0])
    assert coeffs(Gd, 0, 0) == ([2.37e5], [1.0, 628.3, 3948.0])


# -- round trips ------------------------------------------------------------------------

def _same(a, b):
    assert type(a) is type(b)
    assert list(a.input_labels) == list(b.input_labels)
    assert list(a.output_labels) == list(b.output_labels)
    if isinstance(a, control.StateSpace):
        for part in "ABCD":
            assert np.array_equal(getattr(a, part), getattr(b, part))
    else:
        for r in range(a.noutputs):
            for c in range(a.ninputs):
                assert coeffs(a, r, c) == coeffs(b, r, c)


@pytest.mark.parametrize("suffix", [".toml", ".json", ".mat"])
@pytest.mark.parametrize("name", ["spring_eq6_14.toml", "two_floor_eq8_4.toml"])
def test_examples_round_trip(examples, tmp_path, name, suffix):
    G = load_system(examples / name)
    out = tmp_path / f"g{suffix}"
    save_system(out, G)
    _same(G, load_system(out))


def test_state_space_round_trips(tmp_path):
    S = control.ss([[-1.0, 2.0], [0.0, -3.0]], [[1.0], [0.5]], [[1.0, 0.0]], [[0.0]],
                   inputs=["x_c"], outputs=["x_m"])
    for suffix in (".toml", ".json", ".mat"):
        save_system(tmp_path / f"s{suffix}", S)
        _same(S, load_system(tmp_path / f"s{suffix}"))


def test_static_gain_state_space_round_trips(tmp_path):
    S = control.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[1.0, -1.0]],
                   inputs=["a", "b"], outputs=["y"])
    save_system(tmp_path / "s.toml", S)
    back = load_system(tmp_path / "s.toml")
    assert back.nstates == 0 and back.D.tolist() == [[1.0, -1.0]]


def test_physical_model_with_options_round_trips(tmp_path):
    model = TABLE_4_1.with_parameters(nonlinear=NonlinearOptions(supply_pressure=3000.0, input_delay=1e-3))
    target = control.tf([2.39e5], [1, 628.32, 3.95e3])
    for suffix in (".toml", ".json"):
        save_system(tmp_path / f"a{suffix}", model, target=target, description="Table 4.1 + options")
        f = read_system_file(tmp_path / f"a{suffix}")
        assert f.actuator == model and f.description == "Table 4.1 + options"
        assert coeffs(f.target) == coeffs(target)


# 0 or at least 1e-100 in magnitude, and poles within the Cauchy bound 1 + 1e7 / 1e-2 < 2 pi 1e9:
# subnormals, coefficient spans above 1e200 and poles beyond 1 GHz are refused by the stated
# limits (docs/interfaces.md section 4b; tests/test_hostile_input.py)
finite = st.floats(min_value=-1e7, max_value=1e7, allow_nan=False, allow_infinity=False,
                   allow_subnormal=False).filter(lambda x: x == 0 or abs(x) >= 1e-100)
nonzero = finite.filter(lambda x: abs(x) > 1e-2)
names = st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=0x2FFF,
                                       blacklist_characters="\x7f."), min_size=1, max_size=12)


@st.composite
def siso_entry(draw):
    nd = draw(st.integers(0, 5))
    den = [draw(nonzero)] + draw(st.lists(finite, min_size=nd, max_size=nd))
    nn = draw(st.integers(0, nd))
    num = draw(st.lists(finite, min_size=nn + 1, max_size=nn + 1))
    if num[0] == 0.0 and any(num):
        num[0] = 1.0
    return num if any(num) else [0.0], den


@st.composite
def transfer_functions(draw):
    p, m = draw(st.integers(1, 3)), draw(st.integers(1, 3))
    entries = [[draw(siso_entry()) for _ in range(m)] for _ in range(p)]
    inputs = draw(st.lists(names, min_size=m, max_size=m, unique=True))
    outputs = draw(st.lists(names, min_size=p, max_size=p, unique=True))
    return control.tf([[e[0] for e in row] for row in entries], [[e[1] for e in row] for row in entries],
                      inputs=inputs, outputs=outputs)


@given(transfer_functions(), st.sampled_from([".toml", ".json"]))
def test_random_systems_round_trip_exactly(tmp_path_factory, G, suffix):
    path = tmp_path_factory.mktemp("rt") / f"g{suffix}"
    save_system(path, G)
    _same(G, load_system(path))


# -- strictness ------------------------------------------------------------------------

def write(tmp_path, text, name="bad.toml"):
    p = tmp_path / name
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    return p


@pytest.mark.parametrize("text,key,fragment", [
    ("[plant]\nnum=[1]\n", "plant.den", "missing"),
    ("[plant]\nnum=[1]\nden=[0, 0]\n", "plant.den", "zero"),
    ("[plant]\nnum=[1, 2, 3]\nden=[1, 1]\n", "plant", "improper"),
    ("[plant]\nnum=[1]\nden=[1, nan]\n", "plant.den[1]", "finite"),
    ("[plant]\nnum=[inf]\nden=[1]\n", "plant.num[0]", "finite"),
    ("[plant]\nnum=[true]\nden=[1]\n", "plant.num[0]", "number"),
    ("[plant]\nnum=['1']\nden=[1]\n", "plant.num[0]", "number"),
    ("[plant]\nnum=[]\nden=[1]\n", "plant.num", "empty"),
    ("[plant]\nnum=1\nden=[1]\n", "plant.num", "list"),
    ("[plant]\nnum=[[1]]\nden=[1]\n", "plant.num[0]", "number"),
    ("[plant]\nnum=[1]\nden=[1]\ngain=2\n", "plant.gain", "not a known key"),
    ("[plant]\nexpr='1/(s+1)'\nnum=[1]\n", "plant", "not both"),
    ("[plant]\nexpr='1/(2s'\n", "plant.expr", "missing ')'"),
    ("[plant]\nexpr='s^2/(s+1)'\n", "plant", "improper"),
    ("[plant]\nexpr=3\n", "plant.expr", "string"),
    ("[plant]\nexpr='s^100000'\n", "plant.expr", "out of range"),
    ("plant = 3\n", "plant", "table"),
    ("[plantt]\nnum=[1]\nden=[1]\n", "plantt", "top-level"),
    ("[plant.G11]\nnum=[1]\nden=[1, 1]\n[plant.G22]\nnum=[1]\nden=[1, 1]\n", "plant.G12", "missing"),
    ("[plant]\ninputs=['a']\n[plant.G11]\nnum=[1]\nden=[1]\n[plant.G12]\nnum=[1]\nden=[1]\n",
     "plant.inputs", "2"),
    ("[plant]\ninputs=['a', 'a']\n[plant.G11]\nnum=[1]\nden=[1]\n[plant.G12]\nnum=[1]\nden=[1]\n",
     "plant.inputs", "distinct"),
    ("[plant]\ninputs=['x.c']\nnum=[1]\nden=[1]\n", "plant.inputs[0]", "'.'"),
    ("[plant.G11]\nnum=[1]\nden=[1]\nfoo=1\n", "plant.G11.foo", "not a known key"),
    ("[plant.G01]\nnum=[1]\nden=[1]\n", "plant.G01", "start at 1"),
    ("[plant]\nA=[[1, 0]]\nB=[[1]]\nC=[[1]]\nD=[[0]]\n", "plant.A", "square"),
    ("[plant]\nA=[[1]]\nB=[[1], [2]]\nC=[[1]]\nD=[[0]]\n", "plant.B", "1x1"),
    ("[plant]\nA=[[1]]\nB=[[1]]\nC=[[1]]\n", "plant.D", "missing"),
    ("[plant]\nA=[[1], [1, 2]]\nB=[[1]]\nC=[[1]]\nD=[[0]]\n", "plant.A", "different lengths"),
    ("[plant]\nnum=[1]\nden=[1]\nA=[[1]]\n", "plant", "mixes"),
    ("[actuator]\nKp=3\n", "specimen", "missing"),
    ("[actuator]\nKp=3\ntau_v=4.52e-3\nKq=38.97\nKc=2.53e-6\nA=0.86\nCl=1e-6\nVt=32.33\n"
     "[specimen]\nm=0.06\nc=17.45\nk=200.32\n", "actuator.beta_e", "missing"),
    ("[actuator]\nKp=3\ntau_v=-1\nKq=38.97\nKc=2.53e-6\nA=0.86\nCl=1e-6\nVt=32.33\nbeta_e=1\n"
     "[specimen]\nm=0.06\nc=17.45\nk=200.32\n", "actuator.tau_v", "positive"),
    ("[actuator]\nKp=3\ntau_v=1\nKq=38.97\nKc=2.53e-6\nA=0.86\nCl=1e-6\nVt=32.33\nbeta_e=1\n"
     "[specimen]\nm=0.06\nc=17.45\nk=200.32\nmass=2\n", "specimen.mass", "not a known key"),
    ("[actuator]\nKp=3\ntau_v=1\nKq=38.97\nKc=2.53e-6\nA=0.86\nCl=1e-6\nVt=32.33\nbeta_e=1\n"
     "[specimen]\nm=0.06\nc=17.45\nk=200.32\n[nonlinear]\ninput_delay=-1\n", "nonlinear.input_delay",
     "non-negative"),
    ("[nonlinear]\ninput_delay=0.001\n", "nonlinear", "needs an [actuator]"),
    ("[plant]\nnum=[1]\nden=[1]\n[actuator]\nKp=1\n", None, "both"),
    ("description = 5\n[plant]\nnum=[1]\nden=[1]\n", "description", "string"),
    ("[plant]\nnum=[1e400]\nden=[1]\n", "plant.num[0]", "finite"),
    ("[plant]\nnum=[1]\nden=[1]\n[target]\nnum=[1,2]\nden=[1]\n", "target", "improper"),
    ("x = 1\n", "x", "top-level"),
    ("", None, "holds no"),
    ("[plant\nnum=[1]\n", None, "not valid TOML"),
    (b"[plant]\nnum=[1]\nden=[1]\n# \xff\xfe\n", None, "UTF-8"),
])
def test_malformed_files_name_the_file_key_and_reason(tmp_path, text, key, fragment):
    path = write(tmp_path, text)
    with pytest.raises(FileFormatError) as info:
        load_system(path)
    err = info.value
    assert err.path == str(path)
    assert err.key == key
    assert fragment in err.reason
    assert "\n" not in str(err)


@pytest.mark.parametrize("text,fragment", [
    ('{"plant": {"num": [NaN], "den": [1]}}', "non-finite"),
    ('{"plant": {"num": [Infinity], "den": [1]}}', "non-finite"),
    ('{"plant": {"num": [1], "num": [2], "den": [1]}}', "twice"),
    ('[1, 2]', "object"),
    ('{"plant": ', "not valid JSON"),
    ('{"plant": {"num": [1], "den": [1e999]}}', "finite"),
    ("[" * 100000, "nested"),
])
def test_malformed_json(tmp_path, text, fragment):
    with pytest.raises(FileFormatError) as info:
        load_system(write(tmp_path, text, "bad.json"))
    assert fragment in str(info.value)


def test_deeply_nested_toml_is_refused_not_crashed(tmp_path):
    path = write(tmp_path, "a = " + "[" * 100000 + "]" * 100000 + "\n")
    with pytest.raises(FileFormatError, match="nested too deeply"):
        load_system(path)


def test_unreadable_and_unsupported_files(tmp_path):
    with pytest.raises(FileFormatError, match="cannot be read"):
        load_system(tmp_path / "missing.toml")
    (tmp_path / "dir.toml").mkdir()
    with pytest.raises(FileFormatError, match="directory"):
        load_system(tmp_path / "dir.toml")
    with pytest.raises(FileFormatError, match="unsupported type"):
        load_system(write(tmp_path, "[plant]\n", "plant.txt"))
    with pytest.raises(FileFormatError, match="target"):
        load_system(write(tmp_path, "[plant]\nnum=[1]\nden=[1]\n"), which="target")


# -- MATLAB files --------------------------------------------------------------------------

def test_mat_num_den_cell_arrays_as_tfdata_gives_them(tmp_path):
    num = np.empty((2, 2), dtype=object)
    den = np.empty((2, 2), dtype=object)
    for r in range(2):
        for c in range(2):
            num[r, c] = np.array([[0.0, float(r + 1)]])       # MATLAB pads with a leading zero
            den[r, c] = np.array([[1.0, float(c + 2)]])
    scipy.io.savemat(tmp_path / "g.mat", {"num": num, "den": den, "other": np.eye(3)})
    G = load_system(tmp_path / "g.mat")
    assert (G.noutputs, G.ninputs) == (2, 2)
    assert coeffs(G, 1, 0) == ([2.0], [1.0, 2.0])


def test_mat_state_space(tmp_path):
    scipy.io.savemat(tmp_path / "s.mat", {"A": [[-2.0]], "B": [[1.0]], "C": [[3.0]], "D": [[0.0]]})
    S = load_system(tmp_path / "s.mat")
    assert isinstance(S, control.StateSpace) and S.A.tolist() == [[-2.0]]


@pytest.mark.parametrize("variables,fragment", [
    ({"x": np.eye(2)}, "no num/den"),
    ({"num": [[1.0]], "den": [[1.0, 1.0]], "A": [[1.0]]}, "both"),
    ({"num": [[1.0 + 1j]], "den": [[1.0, 1.0]]}, "complex"),
    ({"num": [[1.0]]}, "den"),
    ({"A": [[1.0]], "B": [[1.0]], "C": [[1.0]]}, "D"),
    ({"num": np.array(["abc"]), "den": [[1.0]]}, "numeric"),
])
def test_bad_mat_files(tmp_path, variables, fragment):
    scipy.io.savemat(tmp_path / "bad.mat", variables)
    with pytest.raises(FileFormatError) as info:
        load_system(tmp_path / "bad.mat")
    assert fragment in str(info.value)


def test_mat_v73_and_garbage_are_named(tmp_path):
    with pytest.raises(FileFormatError, match="v7.3"):
        load_system(write(tmp_path, b"MATLAB 7.3 MAT-file, Platform: GLNXA64" + b"\0" * 200, "h.mat"))
    with pytest.raises(FileFormatError, match="MATLAB"):
        load_system(write(tmp_path, b"not a mat file at all" * 10, "g.mat"))


# -- property: whatever the bytes, the reader raises its own error or succeeds ------------------

VALID = (b"[plant]\ninputs = [\"x_c1\", \"x_c2\"]\noutputs = [\"x_m1\"]\n[plant.G11]\nnum = [2.83e9]\n"
         b"den = [1, 5.77e2, 2.73e5]\n[plant.G12]\nexpr = \"1/(s^2 + 2 s + 1)\"\n")


@given(st.binary(max_size=200))
def test_random_bytes_never_escape_as_another_exception(tmp_path_factory, data):
    d = tmp_path_factory.mktemp("bytes")
    for name in ("f.toml", "f.json", "f.mat"):
        (d / name).write_bytes(data)
        try:
            load_system(d / name)
        except FileFormatError as exc:
            assert str(exc).startswith(str(d / name))


@given(st.integers(0, len(VALID) - 1), st.integers(1, 8), st.binary(max_size=8))
def test_mutated_valid_files_fail_cleanly(tmp_path_factory, at, cut, insert):
    data = VALID[:at] + insert + VALID[at + cut:]
    path = tmp_path_factory.mktemp("mut") / "f.toml"
    path.write_bytes(data)
    try:
        load_system(path)
    except FileFormatError as exc:
        assert exc.path == str(path) and exc.reason


json_values = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10**30, 10**30), st.floats(), st.text(max_size=5)),
    lambda children: st.one_of(st.lists(children, max_size=4),
                               st.dictionaries(st.sampled_from(["num", "den", "expr", "G11", "A", "B",
                                                                "C", "D", "inputs", "plant", "x"]),
                                               children, max_size=4)),
    max_leaves=12)


@given(st.dictionaries(st.sampled_from(["plant", "target", "actuator", "specimen", "nonlinear",
                                        "description", "other"]), json_values, max_size=3))
def test_random_documents_are_accepted_or_refused_with_file_format_error(doc):
    try:
        parse_system_document(doc, "doc.json")
    except FileFormatError as exc:
        assert exc.path == "doc.json"


def test_json_and_toml_give_the_same_system(examples, tmp_path):
    G = load_system(examples / "two_floor_eq8_4.toml")
    save_system(tmp_path / "g.json", G)
    doc = json.loads((tmp_path / "g.json").read_text())
    assert doc["plant"]["G21"] == {"num": [1.33e6, 5.35e6], "den": [1.0, 2.77e2, 7.7e4, 4.95e6, 7.15e7]}


def test_failed_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "g.toml"
    target.write_text("old")
    with pytest.raises(Exception):
        save_system(target, control.tf([float("nan")], [1.0]))
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["g.toml"]


def test_actuator_model_equality_covers_options():
    assert TABLE_4_1 != TABLE_4_1.with_parameters(nonlinear=NonlinearOptions(coulomb_force=1.0))
    assert isinstance(TABLE_4_1, ActuatorModel)


def test_convert_round_trips_the_effects_table(examples, tmp_path, capsys):
    """Issue figure: ``rths-design convert`` keeps a model's [effects] (it used to drop them), in
    .toml and .json, for a physical model and a transfer function; .mat cannot hold them and is
    refused with exit 2 and nothing written."""
    from rths_design.cli import main
    phys = tmp_path / "fixed.toml"
    phys.write_text((examples / "actuator_table4_1.toml").read_text()
                    + "\n[effects]\ntime_delay = {tau_s = 0.003}\ncoulomb_friction = {force_lbf = 9.6}\n"
                      "sensor_noise = {sigma_in = 2e-5}\n")
    tf = tmp_path / "tf.toml"
    tf.write_text((examples / "frame_eq6_17.toml").read_text()
                  + "\n[effects]\nunmodeled_zero = {f_zero_hz = 2.0, f_pole_hz = 2.2}\ndeadband = {width_in = 0.0015}\n")
    for src in (phys, tf):
        want = read_system_file(src).effects
        assert want and len(want) >= 2
        assert main(["convert", str(src), str(tmp_path / "a.json")]) == 0
        assert main(["convert", str(tmp_path / "a.json"), str(tmp_path / "b.toml")]) == 0
        assert read_system_file(tmp_path / "a.json").effects == want
        assert read_system_file(tmp_path / "b.toml").effects == want
        assert main(["convert", str(src), str(tmp_path / "c.mat")]) == 2
        assert not (tmp_path / "c.mat").exists() and "[effects]" in capsys.readouterr().err
