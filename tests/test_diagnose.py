"""The diagnosis workflow on records with a hidden effect (tests/diagnosis_generator.py)."""

import json

import control
import numpy as np
import pytest
from diagnosis_generator import FS, NOISE, SIZES, make_records, nominal_model

from rths_design.cli import main
from rths_design.diagnose import Measured, diagnose
from rths_design.exceptions import FileFormatError, InputError, ParameterError
from rths_design.identify import band_limited_noise
from rths_design.io import read_system_file
from rths_design.io.records import write_record
from rths_design.plants import EFFECTS, TABLE_4_1, Model, predict


def test_predict_without_effects_is_the_zoh_plant():
    """The model's x_m for a held command equals python-control's ZOH response to 1e-9."""
    G = TABLE_4_1.transfer_function()
    u = np.random.default_rng(0).standard_normal(500) * 0.01
    ref = control.forced_response(control.sample_system(G, 1 / FS, method="zoh"), np.arange(500) / FS, u).y[0]
    got = predict(Model(G, TABLE_4_1), u, FS)
    assert np.max(np.abs(got - ref)) < 1e-9 * np.max(np.abs(ref))
    # a whole-sample delay is an exact shift
    d = predict(Model(G, TABLE_4_1, {"time_delay": (3 / FS,)}), u, FS)
    assert np.max(np.abs(d[3:] - got[:-3])) < 1e-12
    # the step loop of a transfer function (a deadband of zero width) equals the linear path
    z = predict(Model(G, None, {"stiffness_nonlinearity": (0.0,), "deadband": (1e-300,)}), u, FS)
    assert np.max(np.abs(z - got)) < 1e-9 * np.max(np.abs(got))
    # and so does the physical loop (a spring of zero cubic stiffness, 32 substeps a sample)
    z = predict(Model(G, TABLE_4_1, {"stiffness_nonlinearity": (0.0,)}), u, FS)
    assert np.max(np.abs(z - got)) < 1e-9 * np.max(np.abs(got))


def test_model_validation():
    G = TABLE_4_1.transfer_function()
    with pytest.raises(ParameterError, match="unknown effect"):
        Model(G, None, {"gremlins": (1.0,)})
    with pytest.raises(ParameterError, match="parameter"):
        Model(G, None, {"time_delay": (1.0, 2.0)})
    with pytest.raises(ParameterError, match="physical"):
        Model(G, None, {"specimen_mass": (0.01,)})


@pytest.mark.parametrize("seed", [100, 101, 102])
def test_null_records_give_none(seed):
    m, recs = make_records(None, seed=seed)
    d = diagnose(m, recs)
    assert d.effect == "none" and d.effects == ()
    assert d.gap_before == pytest.approx(d.gap_after)


#: Kept in the default run: the three injected through the nonlinear actuator model and one linear
#: effect. The others run with ``-m slow`` (the default run's quick campaign, tests/test_studies.py,
#: names every one of the 15 kinds at its large size with the rig as the generator).
DEFAULT_RUN = ("coulomb_friction", "flow_saturation", "time_delay", "unmodeled_mode")


@pytest.mark.parametrize("effect", [e if e in DEFAULT_RUN else pytest.param(e, marks=pytest.mark.slow)
                                    for e in sorted(SIZES)])
def test_every_effect_is_named_at_the_larger_size(effect):
    """Issue figure: each effect named correctly at the larger size, the held-out gap after the
    fix below half the gap before. Delay, friction and flow saturation are injected with the
    nonlinear actuator model (tests/diagnosis_generator.py)."""
    m, recs = make_records(effect, SIZES[effect][1], seed=11)
    d = diagnose(m, recs)
    assert d.effect == effect, [e["effect"] for e in d.effects]
    if effect != "sensor_noise":
        assert d.gap_after < 0.5 * d.gap_before
    json.dumps(d.as_dict())


@pytest.mark.slow          # the default run's quick campaign (tests/test_studies.py) names a pair
def test_two_hidden_effects_are_both_found():
    m, recs = make_records("time_delay", 2e-3, seed=7, extra=("coulomb_friction", 10.0))
    d = diagnose(m, recs)
    names = [e["effect"] for e in d.effects]
    assert names[:2] in (["time_delay", "coulomb_friction"], ["coulomb_friction", "time_delay"])
    assert d.gap_after < 0.1 * d.gap_before


@pytest.mark.slow          # the default run's quick campaign has the three outside kinds
def test_an_effect_outside_the_library_is_unexplained():
    """An even (quadratic) sensor distortion is in no candidate's family."""
    m, recs = make_records("quadratic_sensor", 2.0, seed=8)
    d = diagnose(m, recs)
    assert d.effect == "unexplained" or d.effects[-1]["effect"] == "unexplained"


@pytest.mark.slow
def test_confusion_matrix_over_the_library():
    """Every effect at both sizes and 20 null records: the larger size always named, at most one
    false positive among the nulls (the issue's figures; the small sizes are reported)."""
    wrong_large, fp = [], 0
    for effect, (small, large) in SIZES.items():
        for i, size in enumerate((small, large)):
            m, recs = make_records(effect, size, seed=20 + i)
            d = diagnose(m, recs)
            if i == 1 and d.effect != effect:
                wrong_large.append((effect, d.effect))
    for s in range(20):
        m, recs = make_records(None, seed=200 + s)
        fp += diagnose(m, recs).effect != "none"
    assert not wrong_large and fp <= 1


def test_cli_diagnose_writes_json_model_and_plot(tmp_path, capsys, examples):
    _, recs = make_records("time_delay", 3e-3, seed=3)
    paths = []
    for k, r in enumerate(recs):
        p = tmp_path / f"wn{k}.csv"
        write_record(p, np.arange(r.x_c.size) / r.fs, {"x_c": r.x_c, "x_m": r.x_m})
        paths.append(str(p))
    model = tmp_path / "act.toml"
    model.write_text((examples / "actuator_table4_1.toml").read_text())
    out, js, fig = tmp_path / "fixed.toml", tmp_path / "d.json", tmp_path / "d.png"
    rc = main(["diagnose", "--model", str(model), "--data", *paths, "--noise-rms", str(NOISE),
               "--json", str(js), "--out", str(out), "--plot", str(fig)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    rec = json.loads(js.read_text())
    assert rec["effect"] == "time_delay" and abs(rec["parameters"]["tau_s"] - 3e-3) < 1e-4
    assert set(rec) >= {"effect", "parameters", "ranking", "gap_before", "gap_after", "where", "effects"}
    assert rec["gap_after"] < 0.5 * rec["gap_before"] and fig.stat().st_size > 1000
    f = read_system_file(out)
    assert set(f.effects) == {"time_delay", "sensor_noise"}
    rc = main(["diagnose", "--model", str(out), "--data", *paths])         # the fixed model: nothing left
    assert rc == 0 and "verdict: none" in capsys.readouterr().out


def test_cli_estimated_floor_written_model_gives_none(tmp_path, capsys, examples):
    """Without --noise-rms the floor is estimated; the written model carries the final residual
    as its sensor noise, so diagnosing it again on the same records finds nothing."""
    _, recs = make_records("time_delay", 1.5e-3, seed=4)
    paths = []
    for k, r in enumerate(recs):
        p = tmp_path / f"r{k}.csv"
        write_record(p, np.arange(r.x_c.size) / r.fs, {"x_c": r.x_c, "x_m": r.x_m})
        paths.append(str(p))
    model = tmp_path / "act.toml"
    model.write_text((examples / "actuator_table4_1.toml").read_text())
    out = tmp_path / "fixed.toml"
    assert main(["diagnose", "--model", str(model), "--data", *paths, "--out", str(out)]) == 0
    assert "verdict: time_delay\n" in capsys.readouterr().out
    assert main(["diagnose", "--model", str(out), "--data", *paths]) == 0
    assert "verdict: none" in capsys.readouterr().out


@pytest.mark.parametrize("table, key", [
    ('[effects]\ngremlin = {x = 1}\n', "effects.gremlin"),
    ('[effects]\ntime_delay = {tau = 1}\n', "effects.time_delay"),
    ('[effects]\ntime_delay = {tau_s = 5.0}\n', "effects.time_delay.tau_s"),
])
def test_effects_table_errors_name_the_key(tmp_path, examples, table, key):
    p = tmp_path / "m.toml"
    p.write_text((examples / "frame_eq6_17.toml").read_text() + "\n" + table)
    with pytest.raises(FileFormatError) as exc:
        read_system_file(p)
    assert key in str(exc.value) and str(p) in str(exc.value)


def test_physical_forms_refuse_effects_they_cannot_carry():
    """The physical friction / spool forms step the actuator's own states; a deadband or cubic
    load on top has no place there, so the combination is refused, not silently dropped."""
    m = nominal_model().with_effect("coulomb_friction", (5.0,)).with_effect("deadband", (1e-3,))
    with pytest.raises(InputError, match="deadband: diagnose them in turn"):
        predict(m, np.zeros(64), FS)


def test_library_names_are_the_interface_names():
    """docs/interfaces.md section 4 (the diagnose contract) lists exactly the library's effect names."""
    import re
    from pathlib import Path

    text = (Path(__file__).parent.parent / "docs" / "interfaces.md").read_text()
    listed = text[text.index("NAME is one of"):text.index("(`none`: model and data agree")]
    names = set(re.findall(r"[a-z_]+", listed.split("of", 1)[1].replace("`", " ")))
    assert names - {"none", "unexplained"} == set(EFFECTS) and {"none", "unexplained"} <= names
    assert nominal_model().noise_rms == NOISE


def test_localize_compares_like_with_like(examples, tmp_path):
    """The README's hidden-delay records (``excite`` on the physical actuator, 3 ms of delay, an
    independent simulation): against the nominal model the FRF is flagged from the low end of
    the 0.5-30 Hz excitation (the delay's phase), against the model with the delay nowhere.
    Before the fix the comparison left the delay and the command's hold out and took the FRF's
    relative standard error as absolute; the fixed model was flagged from 4 Hz like the nominal
    one, and a continuous-time comparison with the delay still flagged 28-56 Hz, where the
    Welch estimate leaks at the excitation's edge. The model's FRF is now estimated from its own
    response to the same command, so the hold, the delays and the leakage are in both."""
    from rths_design.diagnose import Measured
    from rths_design.diagnose.workflow import localize
    from rths_design.io import read_record
    records = []
    for rms, seed in ((0.01, 1), (0.05, 2)):
        out = tmp_path / f"wn{seed}.csv"
        assert main(["excite", str(examples / "actuator_hidden_delay.toml"), "--rms", str(rms), "--band", "0.5:30",
                     "--duration", "3", "--seed", str(seed), "--out", str(out)]) == 0
        r = read_record(out)
        records.append(Measured(r.columns["x_c"], r.columns["x_m"], r.fs, out.name))
    nominal = read_system_file(examples / "actuator_table4_1.toml").model
    fixed = nominal.with_effect("time_delay", (0.003,))
    before = localize(nominal, records)["band_hz"]
    after = localize(fixed, records)["band_hz"]
    assert all(b is not None and b[0] < 10.0 for b in before)
    assert after == [None, None]


def test_candidates_fitted_in_parallel_give_the_same_diagnosis():
    """``executor=``: the round's candidates fitted by a 2-process pool, bit for bit the serial result."""
    from concurrent.futures import ProcessPoolExecutor

    m, recs = make_records("time_delay", 2e-3, seed=7, extra=("coulomb_friction", 10.0))
    serial = diagnose(m, recs)
    with ProcessPoolExecutor(2) as pool:
        parallel = diagnose(m, recs, executor=pool)
    assert json.dumps(parallel.as_dict()) == json.dumps(serial.as_dict())


@pytest.mark.parametrize("noise", [2e-5, None, 0.0])
def test_noise_free_records_are_diagnosed_not_crashed(noise):
    """Records a model reproduces exactly (a simulation, no sensor noise) gave a math domain error
    (the log of a zero residual); they are `none`, and a hidden delay in such records is named."""
    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])
    x_c = band_limited_noise(256.0, 1.0, (0.5, 30.0), 0.05, seed=0)
    m = Model(G, noise_rms=noise)
    exact = [Measured(x_c, predict(m, x_c, 256.0), 256.0, "exact")]
    d = diagnose(m, exact, candidates=["time_delay", "unmodeled_zero", "sensor_noise"])
    assert d.effect == "none" and d.gap_after == 0.0
    late = [Measured(x_c, predict(Model(G, effects={"time_delay": (4e-3,)}), x_c, 256.0), 256.0, "exact, late")]
    d = diagnose(m, late, candidates=["time_delay", "unmodeled_zero", "sensor_noise"])
    assert d.effect == "time_delay" and abs(d.parameters["tau_s"] - 4e-3) < 1e-6
