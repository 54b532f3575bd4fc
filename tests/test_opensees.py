"""Numerical substructures in OpenSees (issue 22): rths_design.rths.opensees and the simulator.

Checked against what the module did not compute: the built-in two-floor partition (the toolbox's
own matrices and loop, which the OpenSees model file rebuilds from the seed's numbers with its own
arithmetic), textbook stiffness (a cantilever's 3 E I / L^3 after OpenSees condenses its
rotation), the toolbox's own bilinear spring (a separate implementation of kinematic
hardening) against OpenSees' Steel01, the CR step and Steel01's return map written in the tests
(the yielding frame in the loop, the reference structure) and scipy's exact first-order-hold
response (the reference's stated accuracy).
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_in_process import run_main

from rths_design.exceptions import InputError, ParameterError, SimulationDiverged
from rths_design.io import el_centro, load_system, read_partition
from rths_design.plants.hysteretic import HystereticSpring
from rths_design.rths import Partition
from rths_design.rths.opensees import OpenSeesFailure, OpenSeesModel, load_builder, opensees_partition
from rths_design.rths.sampled import cr_parameters
from rths_design.simulate import GroundMotion, simulate_rths
from rths_design.synthesis import loopshape


def _nrms(a, b):
    return float(np.sqrt(np.mean((a - b) ** 2)) / np.sqrt(np.mean(b ** 2)))


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


STEEL = '''
def build(ops):
    ops.model("basic", "-ndm", 1, "-ndf", 1)
    ops.node(0, 0.0); ops.node(1, 0.0)
    ops.fix(0, 1)
    ops.mass(1, 0.5)
    ops.uniaxialMaterial("Steel01", 1, 10.0, 100.0, 0.1)      # fy 10 lbf, k0 100 lb/in, b 0.1
    ops.element("zeroLength", 1, 0, 1, "-mat", 1, "-dir", 1)
    return {"dofs": [[1, 1]], "interface": [[1, 1]], "damping": {"rayleigh": [0.0, 0.001]}}
'''

#: A chain ground (node 0) - massless node 1 - node 2 (0.5 lb-s^2/in, the mass DOF): the opening
#: of a builder; a test appends its materials, elements and returned dict.
CHAIN = '''
def build(ops):
    ops.model("basic", "-ndm", 1, "-ndf", 1)
    for tag in (0, 1, 2):
        ops.node(tag, 0.0)
    ops.fix(0, 1)
    ops.mass(2, 0.5)'''


@pytest.fixture(scope="module")
def two_floor(examples):
    spec = read_partition(examples / "partition_opensees_two_floor.toml", trust_code=True)
    G2 = load_system(examples / "two_floor_eq8_4.toml")
    K = loopshape(G2, load_system(examples / "target_eq8_5.toml", "target")).discrete
    return spec, G2, K


def test_two_floor_model_is_the_built_in_partition(two_floor):
    """The model file's matrices (probed from OpenSees) are Table 8.3 configuration 1's."""
    spec, _, _ = two_floor
    p, b = spec.shown[0][1], Partition.table_8_3(1)
    for name in ("Mn", "Cn", "Kn", "Me", "Ce", "Ke"):
        A, B = getattr(p, name), getattr(b, name)
        assert np.max(np.abs(A - B)) <= 1e-12 * np.max(np.abs(B)), name


def _cr_total(p, a_g, T):
    """The reference structure ``M_t a + C_t v + K_t x = -M_t 1 a_g`` by the CR step written here
    (eq. (2.7): ``alpha = 4 (4 M + 2 T C + T^2 K)^-1 M``; ``x_{k+1} = x_k + T v_k + T^2 alpha a_k``,
    ``v_{k+1} = v_k + T alpha a_k``), not the toolbox's."""
    M, C, K = p.Mt, p.Ct, p.Kt
    alpha = 4.0 * np.linalg.solve(4.0 * M + 2.0 * T * C + T * T * K, M)
    Mi = np.linalg.inv(M)
    x, v = np.zeros(p.dofs), np.zeros(p.dofs)
    out = np.empty((p.dofs, a_g.size))
    for k, ag in enumerate(a_g):
        a = Mi @ (-M @ np.ones(p.dofs) * ag - C @ v - K @ x)
        out[:, k] = x
        x, v = x + T * v + T * T * alpha @ a, v + T * alpha @ a
    return out


def _foh_total(p, gm):
    """The exact response of the reference structure to ``a_g`` linear between its samples
    (scipy's first-order-hold ``lsim``): what the CR reference's step-halving estimate measures
    against."""
    import scipy.signal

    n = p.dofs
    Mi = np.linalg.inv(p.Mt)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ p.Kt, -Mi @ p.Ct]])
    B = np.vstack([np.zeros((n, 1)), -np.ones((n, 1))])
    return scipy.signal.lsim((A, B, np.eye(2 * n), np.zeros((2 * n, 1))), gm.a_g, gm.t, interp=True)[1].T[:n]


def test_two_floor_in_the_loop_reproduces_the_built_in_partition(two_floor):
    """Issue 22's figure: the same x_d and x_m as the built-in two-floor partition to 1e-6 NRMS,
    same integrator (CR) and controller, with OpenSees stepping the numerical substructure (tick
    back end), and with the linear back end on the model's matrices.

    The reference is not the built-in one, by decision (``rths_design.simulate.indices``): the
    built-in partition's is the exact ZOH solution, an OpenSees model's the CR step at the loop's
    step. So x_ref is checked against the CR of the built-in matrices written in this test (1e-9
    of peak, round-off), and its stated accuracy against the exact first-order-hold solution
    (scipy): the step-halving estimate within 10% of the true error (measured 0.0185% / 0.0164% of
    peak both). E_RTHS is the built-in run's x_d against that reference (1e-6). The built-in
    partition's E_RTHS differs by the two references' difference (measured 29.05% / 29.31%)."""
    from rths_design.simulate import metrics

    spec, G2, K = two_floor
    gm = el_centro().scaled(0.07).resample(1024.0, 12.0)
    b = Partition.table_8_3(1)
    built_in = simulate_rths(b, G2, K, gm, backend="tick")
    stepped = simulate_rths(spec.shown[0][1], G2, K, gm, backend="tick")
    linear = simulate_rths(spec.shown[0][1], G2, K, gm)
    assert linear.backend == "linear" and stepped.backend == "tick+opensees"
    assert built_in.reference.method == "zoh-exact"
    cr, foh = _cr_total(b, gm.a_g, gm.dt), _foh_total(b, gm)
    true = np.max(np.abs(cr - foh), axis=1) / np.max(np.abs(foh), axis=1)
    for r in (stepped, linear):
        assert r.reference.method == "cr"
        for col in ("x_d1", "x_d2", "x_m1", "x_m2"):
            assert _nrms(r.frame[col].to_numpy(), built_in.frame[col].to_numpy()) < 1e-6, col
        for i, dof in enumerate(("dof1", "dof2")):
            x_ref = r.frame[f"x_ref{i + 1}"].to_numpy()
            assert np.max(np.abs(x_ref - cr[i])) < 1e-9 * np.max(np.abs(cr[i])), dof
            assert abs(r.reference.error_peak[i] - true[i]) < 0.1 * true[i], dof
            xd = built_in.frame[f"x_d{i + 1}"].to_numpy()
            want = metrics(xd, xd, cr[i], xd, xd, gm.dt)["E_RTHS"]
            assert r.metrics[dof]["E_RTHS"] == pytest.approx(want, rel=1e-6)


def _two_floor_declared(examples, linear: bool):
    """The linear two-floor model of examples/opensees_two_floor.py, declared linear or not (a
    builder variant), with Table 8.3 configuration 1's specimen."""
    build = load_builder(examples / "opensees_two_floor.py")

    def variant(ops):
        info = build(ops)
        info["linear"] = linear
        return info
    e = Partition.table_8_3(1)
    return opensees_partition(OpenSeesModel(variant, f"two floors, linear {linear}"), e.Me, e.Ce, e.Ke)


def test_declared_and_undeclared_linear_model_give_one_reference(two_floor, examples):
    """Problem: the same linear model gave x_ref 0.4% of peak apart and E_RTHS a quarter point
    apart depending on its ``linear`` flag (the exact ZOH reference or CR in OpenSees). Now the
    flag is a speed path only: the declared model runs the linear back end and its reference on
    its matrices, the undeclared one steps OpenSees in the loop and in the reference, and x_ref,
    x_d, E_RTHS and the reference's error estimate agree to 1e-9 (measured 4e-14: round-off)."""
    _, G2, K = two_floor
    gm = el_centro().scaled(0.07).resample(1024.0, 6.0)
    runs = {}
    for linear in (True, False):
        runs[linear] = simulate_rths(_two_floor_declared(examples, linear), G2, K, gm)
    a, b = runs[True], runs[False]
    assert a.backend == "linear" and b.backend == "tick+opensees"
    assert a.reference.method == b.reference.method == "cr"
    for col in ("x_ref1", "x_ref2", "x_d1", "x_d2", "x_m1", "x_m2"):
        ref = a.frame[col].to_numpy()
        assert np.max(np.abs(b.frame[col].to_numpy() - ref)) < 1e-9 * np.max(np.abs(ref)), col
    for i, dof in enumerate(("dof1", "dof2")):
        assert b.metrics[dof]["E_RTHS"] == pytest.approx(a.metrics[dof]["E_RTHS"], rel=1e-9, abs=0)
        assert b.reference.error_peak[i] == pytest.approx(a.reference.error_peak[i], rel=1e-6)


def test_condensation_of_a_massless_rotation(tmp_path):
    """A 2D cantilever column with its tip rotation free and massless: OpenSees condenses it, and
    the lateral stiffness is 3 E I / L^3 (the axial E A / L)."""
    E, A, Iz, L = 29000.0, 10.0, 100.0, 120.0
    p = _write(tmp_path, "col.py", f'''
def build(ops):
    ops.model("basic", "-ndm", 2, "-ndf", 3)
    ops.node(1, 0.0, 0.0); ops.node(2, 0.0, {L})
    ops.fix(1, 1, 1, 1)
    ops.geomTransf("Linear", 1)
    ops.element("elasticBeamColumn", 1, 1, 2, {A}, {E}, {Iz}, 1)
    return {{"dofs": [[2, 1], [2, 2]], "interface": [[2, 1]], "mass": [0.5, 0.5]}}
''')
    m = OpenSeesModel(load_builder(p), str(p))
    assert m.K0[0, 0] == pytest.approx(3 * E * Iz / L ** 3, rel=1e-9)
    assert m.K0[1, 1] == pytest.approx(E * A / L, rel=1e-9)
    assert m.interface_index == (0,)


def test_state_determination_advances_the_hysteresis(tmp_path):
    """Steel01 stepped through a growing cyclic path gives the toolbox's own bilinear kinematic
    hardening spring's forces (a separate implementation) to round-off: the committed state
    advances once per call."""
    m = OpenSeesModel(load_builder(_write(tmp_path, "steel.py", STEEL)), "steel.py")
    s = HystereticSpring.bilinear(k0=100.0, fy=10.0, ratio=0.1)
    x = 0.4 * np.sin(np.linspace(0, 6 * np.pi, 300)) * np.linspace(0.2, 1.0, 300)
    got = np.array([m.restoring([xi])[0] for xi in x])
    want = np.array([s.force(xi) for xi in x])
    assert np.max(np.abs(got - want)) < 1e-10 * np.max(np.abs(want))
    m.reset()
    assert m.restoring([0.05])[0] == pytest.approx(5.0, rel=1e-12)     # rebuilt: elastic again


def test_nonlinear_substructure_in_the_loop(tmp_path):
    """A yielding numerical substructure: the reference runs in OpenSees too (checked here against
    a CR integration written in the test with the toolbox's bilinear spring); the RTHS loop runs
    with CR and refuses Newmark and the linear back end."""
    m = OpenSeesModel(load_builder(_write(tmp_path, "steel.py", STEEL)), "steel.py")
    p = opensees_partition(m, 0.0855, 5.42, 50.0)
    gm = GroundMotion(*(lambda t: (t, 400.0 * np.sin(2 * np.pi * 2.0 * t) * (t < 2.0)))(np.arange(0, 4, 1 / 1024)),
                      "2 Hz pulse")
    from rths_design.simulate.reference import reference_structure

    ref = reference_structure(p, gm, error_estimate=False)
    xr = ref.x
    assert ref.method == "cr" and ref.error_peak is None
    s = HystereticSpring.bilinear(k0=100.0, fy=10.0, ratio=0.1)
    Mt, Ct, Ke = p.Mt[0, 0], p.Ct[0, 0], p.Ke[0, 0]
    alpha = cr_parameters(p.Mt, p.Ct, p.Kt, gm.dt)[0, 0]
    x = v = 0.0
    want = np.empty(gm.t.size)
    for k in range(gm.t.size):
        a = (-Mt * gm.a_g[k] - Ct * v - s.force(x) - Ke * x) / Mt
        want[k] = x
        x, v = x + gm.dt * v + gm.dt ** 2 * alpha * a, v + gm.dt * alpha * a
    assert np.max(np.abs(want)) > 0.2                                   # it yields (x_y = 0.1 in)
    assert np.max(np.abs(xr[0] - want)) < 1e-9 * np.max(np.abs(want))
    import control
    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])          # seed eq. (6.17)
    K = loopshape(G).discrete
    r = simulate_rths(p, G, K, gm)
    assert r.backend == "tick+opensees" and np.isfinite(r.metrics["dof1"]["E_RTHS"])
    with pytest.raises(ParameterError, match="CR"):
        simulate_rths(p, G, K, gm, integrator="newmark")
    with pytest.raises(ParameterError, match="linear"):
        simulate_rths(p, G, K, gm, backend="linear")


#: A two-storey shear frame on Steel01 springs (bilinear kinematic hardening, isotropic hardening
#: off: Steel01's defaults a1 = a3 = 0): node 0 the ground, floors 1 and 2 the mass DOFs.
FRAME_MASS, FRAME_C = (0.5, 0.4), [[1.2, -0.4], [-0.4, 0.6]]                # lb-s^2/in, lb-s/in
FRAME_STEEL = ((40.0, 400.0, 0.05), (25.0, 250.0, 0.1))                     # (fy lbf, E0 lb/in, b) per storey
FRAME = f'''
def build(ops):
    ops.model("basic", "-ndm", 1, "-ndf", 1)
    for tag in (0, 1, 2):
        ops.node(tag, 0.0)
    ops.fix(0, 1)
    ops.mass(1, {FRAME_MASS[0]!r}); ops.mass(2, {FRAME_MASS[1]!r})
    ops.uniaxialMaterial("Steel01", 1, *{FRAME_STEEL[0]!r})
    ops.uniaxialMaterial("Steel01", 2, *{FRAME_STEEL[1]!r})
    ops.element("zeroLength", 1, 0, 1, "-mat", 1, "-dir", 1)
    ops.element("zeroLength", 2, 1, 2, "-mat", 2, "-dir", 1)
    return {{"dofs": [[1, 1], [2, 1]], "interface": [[1, 1]], "damping": {{"matrix": {FRAME_C!r}}}}}
'''


def _steel01(eps, committed, fy, E0, b):
    """Steel01 without isotropic hardening, written here: the elastic predictor from the committed
    state, returned onto the bounding lines ``b E0 eps +- (1 - b) fy`` (bilinear kinematic
    hardening). ``committed`` is ``(strain, stress)``; returns the stress."""
    eps_c, sig_c = committed
    trial = sig_c + E0 * (eps - eps_c)
    return min(max(trial, b * E0 * eps - (1 - b) * fy), b * E0 * eps + (1 - b) * fy)


def test_yielding_frame_in_the_loop_is_the_discrete_cr_step(tmp_path):
    """The yielding OpenSees frame in the RTHS loop (the SISO frame eq. (6.17) and its H-inf design
    driving floor 1, the specimen M, C, K = 0.0855, 5.42, 50) against the same discrete equations
    written here: the storeys' Steel01 by its return map, the loop's CR step (the toolbox's
    ``cr_parameters`` docstring: ``alpha = 4 (4 M_n + 2 T C_n + T^2 K_0)^-1 M_n``; the step
    ``M_n a_k = -M_t 1 a_g[k] - f_m[k] - C_n v_k - R(x_k)``, ``R`` committed at ``x_k``, then
    ``x_{k+1} = x_k + T v_k + T^2 alpha a_k``, ``v_{k+1} = v_k + T alpha a_k``; ``x_d[k] = x_k``),
    driven by the run's own f_m and a_g. Both evaluate the same discrete equations, so x_d agrees
    to round-off (measured: bit for bit, 0, over 3072 ticks; OpenSees' zeroLength strain and
    Steel01 may order their operations otherwise elsewhere): the bound, 1e-9 of peak, allows
    round-off (1e-16) grown ten-million-fold by the stable loop and is far under what a stale force, an
    uncommitted state or a wrong alpha moves (1e-3 of peak and up). Both storeys yield: peak
    drifts 6.8 and 11.9 times the yield drift."""
    import control

    m = OpenSeesModel(load_builder(_write(tmp_path, "frame.py", FRAME)), "frame.py")
    p = opensees_partition(m, 0.0855, 5.42, 50.0)
    T = 1 / 1024
    t = np.arange(0, 3.0, T)
    gm = GroundMotion(t, 120.0 * np.sin(2 * np.pi * 2.0 * t) * (t < 1.5), "2 Hz pulse")
    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])          # seed eq. (6.17)
    r = simulate_rths(p, G, loopshape(G).discrete, gm, reference_error=False)
    assert r.backend == "tick+opensees"
    xd = r.frame[["x_d1", "x_d2"]].to_numpy().T
    f_m, a_g = r.frame["f_m1"].to_numpy(), r.frame["a_g"].to_numpy()
    assert np.isnan(r.frame["f_m2"]).all() and np.array_equal(a_g, gm.a_g)

    Mn, Cn = np.diag(FRAME_MASS), np.array(FRAME_C)
    (fy1, k1, b1), (fy2, k2, b2) = FRAME_STEEL
    K0 = np.array([[k1 + k2, -k2], [-k2, k2]])
    Mt1 = (Mn + np.diag([0.0855, 0.0])) @ np.ones(2)
    alpha = 4.0 * np.linalg.solve(4.0 * Mn + 2.0 * T * Cn + T * T * K0, Mn)
    Mi = np.linalg.inv(Mn)
    x, v = np.zeros(2), np.zeros(2)
    state = [(0.0, 0.0), (0.0, 0.0)]                                     # committed (strain, stress)
    want, drift = np.empty((2, t.size)), np.empty((2, t.size))
    for k in range(t.size):
        eps = (x[0], x[1] - x[0])
        sig = [_steel01(e, c, *mat) for e, c, mat in zip(eps, state, FRAME_STEEL)]
        state = list(zip(eps, sig))                                      # committed: the hysteresis advances
        R = np.array([sig[0] - sig[1], sig[1]])
        a = Mi @ (-Mt1 * a_g[k] - np.array([f_m[k], 0.0]) - Cn @ v - R)
        want[:, k], drift[:, k] = x, eps
        x, v = x + T * v + T * T * alpha @ a, v + T * alpha @ a
    yield_drift = np.array([fy1 / k1, fy2 / k2])
    assert np.all(np.max(np.abs(drift), axis=1) > 5 * yield_drift)        # both storeys yield
    assert np.max(np.abs(xd - want)) < 1e-9 * np.max(np.abs(want))


@pytest.mark.parametrize("source, message", [
    ("def build(ops)\n    pass\n", "line 1: syntax error"),
    ("def make(ops):\n    return {}\n", r"has no function build\(ops\)"),
    ("import not_a_module_here\n", "running the model file failed: ModuleNotFoundError"),
])
def test_bad_model_files(tmp_path, source, message):
    with pytest.raises(InputError, match=message):
        load_builder(_write(tmp_path, "m.py", source))


@pytest.mark.parametrize("body, message", [
    ('    ops.model("basic", "-ndm", 1, "-ndf", 1)\n    ops.element("bogus", 1, 0, 1)\n    return {}',
     "line 3: building the model failed"),
    ('    return [1, 2]', "must return a dict"),
    ('    return {"dofs": [[1, 1]], "interface": [[1, 1]], "stiffness": 3}', "unknown key 'stiffness'"),
    ('    ops.model("basic", "-ndm", 1, "-ndf", 1)\n    ops.node(1, 0.0)\n    ops.mass(1, 1.0)\n'
     '    return {"dofs": [[1, 1]], "interface": [[1, 1]], "system": "Mumps"}', "system must be one of"),
    ('    ops.model("basic", "-ndm", 1, "-ndf", 1)\n    ops.node(1, 0.0)\n    ops.mass(1, 1.0)\n'
     '    return {"dofs": [[1, 1]], "interface": [[2, 1]]}', "interface DOF \\[2, 1\\] is not among"),
    ('    ops.model("basic", "-ndm", 1, "-ndf", 1)\n    ops.node(1, 0.0)\n'
     '    return {"dofs": [[1, 1]], "interface": [[1, 1]]}', "has no positive mass"),
    ('    ops.model("basic", "-ndm", 1, "-ndf", 1)\n    ops.node(1, 0.0)\n    ops.node(2, 0.0)\n'
     '    ops.mass(1, 1.0)\n    ops.mass(2, 1.0)\n    ops.uniaxialMaterial("Elastic", 1, 10.0)\n'
     '    ops.element("zeroLength", 1, 1, 2, "-mat", 1, "-dir", 1)\n'
     '    return {"dofs": [[1, 1], [2, 1]], "interface": [[1, 1]]}', "not positive definite"),   # no support
    ('    ops.model("basic", "-ndm", 2, "-ndf", 3)\n    ops.node(1, 0.0, 0.0)\n    ops.node(2, 0.0, 10.0)\n'
     '    ops.node(3, 0.0, 10.0)\n    ops.fix(1, 1, 1, 1)\n    ops.geomTransf("Linear", 1)\n'
     '    ops.element("elasticBeamColumn", 1, 1, 3, 1.0, 1.0e3, 1.0, 1)\n    ops.rigidLink("beam", 2, 3)\n'
     '    ops.mass(2, 1.0, 0.0, 0.0)\n'
     '    return {"dofs": [[2, 1]], "interface": [[2, 1]]}', "not positive definite"),   # retained node
])
def test_bad_builders(tmp_path, body, message):
    with pytest.raises(InputError, match=message):
        OpenSeesModel(load_builder(_write(tmp_path, "m.py", "def build(ops):\n" + body + "\n")), "m.py")


def test_cli_trust_interface_count_and_experimental_size(tmp_path, examples):
    part = examples / "partition_opensees_two_floor.toml"
    two, one = examples / "two_floor_eq8_4.toml", examples / "frame_eq6_17.toml"
    hinf = ["--method", "hinf", "--target", str(examples / "target_eq8_5.toml")]
    for plant, out_name, extra in ((two, "k2.json", hinf), (one, "k1.json", [])):
        rc, _, err = run_main(["design", str(plant), *extra, "--out", out_name], tmp_path)
        assert rc == 0, err
    base = ["simulate", str(two), "--controller", "k2.json", "--partition", str(part), "--scale", "0.07"]
    rc, out, err = run_main(base, tmp_path)
    assert rc == 2 and "--trust-model-code" in err and len(err.strip().splitlines()) == 1
    rc, out, err = run_main([*base, "--trust-model-code", "--json", "r.json", "--csv", "r.csv"], tmp_path)
    assert rc == 0, err
    r = json.loads((tmp_path / "r.json").read_text())
    assert not r["diverged"] and "OpenSees model opensees_two_floor.py" in out
    assert "(initial tangent)" not in out and "(initial tangent)" not in r["partition"]    # it is not what ran
    ref = r["reference"]                                    # the method, in the JSON and the CSV's first line
    assert ref["method"] == "cr" and ref["error_estimate"]["by"] == "step halving"
    assert 0 < ref["error_estimate"]["peak_pct"]["dof1"] < 0.1
    first = (tmp_path / "r.csv").read_text().splitlines()[0]
    assert first.startswith("# reference: cr, CR step at T = 0.000976562 s") and "step halving" in first
    assert f"reference: cr, {ref['description']}" in out and "E_RTHS moves with it by at most about" in out
    rc, out, err = run_main(["analyze", str(two), "--controller", "k2.json", "--partition", str(part),
                             "--trust-model-code"], tmp_path)
    assert rc == 0, err
    rc, out, err = run_main(["simulate", str(one), "--controller", "k1.json", "--partition", str(part),
                             "--trust-model-code"], tmp_path)
    assert rc == 2 and "2 interface DOF(s)" in err and len(err.strip().splitlines()) == 1
    bad = tmp_path / "bad.toml"
    bad.write_text(part.read_text().replace('model = "opensees_two_floor.py"',
                                            f'model = "{(examples / "opensees_two_floor.py").as_posix()}"')
                   .replace("M = [[0.18, 0.0], [0.0, 0.16]]", "M = 0.18"))
    rc, out, err = run_main([*base[:5], str(bad), "--trust-model-code"], tmp_path)
    assert rc == 2 and "partition.experimental" in err and len(err.strip().splitlines()) == 1


def test_a_failing_state_determination_is_the_divergence_verdict(tmp_path):
    """Two equal elastic-perfectly-plastic springs in series through a massless node: once both
    yield, the node's tangent is zero and the static condensation cannot converge; the run stops
    with the time and the reason, the CLI prints the verdict."""
    src = CHAIN + '''
    ops.uniaxialMaterial("ElasticPP", 1, 100.0, 0.01)
    ops.element("zeroLength", 1, 0, 1, "-mat", 1, "-dir", 1)
    ops.element("zeroLength", 2, 1, 2, "-mat", 1, "-dir", 1)
    return {"dofs": [[2, 1]], "interface": [[2, 1]]}
'''
    m = OpenSeesModel(load_builder(_write(tmp_path, "epp.py", src)), "epp.py")
    p = opensees_partition(m, 0.0855, 5.42, 50.0)
    gm = GroundMotion(np.arange(0, 2, 1 / 1024), 2000.0 * np.sin(2 * np.pi * np.arange(0, 2, 1 / 1024)), "1 Hz")
    import control
    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])
    with pytest.raises(SimulationDiverged, match="static condensation"):
        simulate_rths(p, G, loopshape(G).discrete, gm)


def test_opensees_phase_one_agrees_with_the_exact_linear_phase_one(examples):
    """Seed Sec. 9.3 Phase I on the linear frame: stepped in OpenSees by CR, against the toolbox's
    exact (ZOH) Phase I of the same matrices; CR's own error at 1024 Hz is well under 1%."""
    from rths_design.plants.mr_damper import TABLE_9_1
    from rths_design.simulate import semi_active_phase_one
    from rths_design.simulate.phases import opensees_phase_one

    m = OpenSeesModel(load_builder(examples / "opensees_mrf_sec9_3.py", "build_linear"), "frame")
    p = opensees_partition(m, 0.0, 0.0, 0.0)
    assert np.max(np.abs(m.K0 / 1e3 - [[79.9, -49.7], [-49.7, 35.7]])) < 0.013 * 79.9    # eq. 8.9, 1.3%
    gm = el_centro().scaled(0.7).resample(1024.0, 3.0)
    exact = semi_active_phase_one(p.Mn, p.Cn, p.Kn, TABLE_9_1, gm)
    stepped, records = opensees_phase_one(p, TABLE_9_1, gm)
    for name in ("x_controlled", "x_uncontrolled"):
        assert _nrms(getattr(stepped, name), getattr(exact, name)) < 0.01, name
    assert set(records) == {"phase I", "uncontrolled"} and records["phase I"][
        "floor 1 beam, left end moment (lb-in)"].size == gm.t.size


def test_phase_two_with_a_yielding_frame(examples):
    """Phase II of the bilinear frame: the beams yield (peak end moment past F_y S), the loop runs
    with the damper physical and the OpenSees frame numerical, and Phase II follows Phase I."""
    import control

    from rths_design.plants.mr_damper import TABLE_9_1
    from rths_design.simulate import semi_active_rths

    builder = load_builder(examples / "opensees_mrf_sec9_3.py", "build_bilinear")
    p = opensees_partition(OpenSeesModel(builder, "frame"), 0.0, 0.0, 0.0)
    G_off = control.tf([2.81e9], [1.0, 6.16e2, 2.67e5, 3.88e7, 2.80e9])    # seed eq. (9.5), 0 V
    gm = el_centro().scaled(0.7).resample(1024.0, 3.0)
    r = semi_active_rths(p, 2, G_off, loopshape(G_off).discrete, TABLE_9_1, gm)
    assert r.rths.backend == "tick+opensees" and np.all(r.e_rths() < 5.0)
    my = builder.__globals__["FY"] * builder.__globals__["BEAM_S"]
    assert np.max(np.abs(r.records["phase II"]["floor 1 beam, left end moment (lb-in)"])) > my


def test_prediction_bracket_initial_and_post_yield_tangent(tmp_path, examples):
    """Item 3: a yielding SDOF numerical substructure (Steel01, b = 0.1) with a post-yield state:
    the post-yield tangent is b k0 (the material's hardening stiffness), and analyze prints the
    limit of each linearization, labelled."""
    src = STEEL.replace('"damping": {"rayleigh": [0.0, 0.001]}}',
                        '"damping": {"rayleigh": [0.0, 0.001]}, "post_yield": [0.5]}')
    m = OpenSeesModel(load_builder(_write(tmp_path, "steel.py", src)), "steel.py")
    assert m.K0[0, 0] == pytest.approx(100.0, rel=1e-9) and m.K_post[0, 0] == pytest.approx(10.0, rel=1e-6)
    assert m.restoring([0.05])[0] == pytest.approx(5.0, rel=1e-12)          # rebuilt after the push
    part = tmp_path / "p.toml"
    part.write_text('[partition]\nfamily = "opensees"\nmodel = "steel.py"\n'
                    '[partition.experimental]\nM = 0.0855\nC = 5.42\nK = 8600.0\n')
    rc, _, err = run_main(["design", str(examples / "frame_eq6_17.toml"), "--out", "k.json"], tmp_path)
    assert rc == 0, err
    rc, out, err = run_main(["analyze", str(examples / "frame_eq6_17.toml"), "--controller", "k.json",
                             "--partition", str(part), "--trust-model-code"], tmp_path)
    assert rc == 0, err
    assert "steel.py (initial tangent)" in out and "post-yield tangent at [0.5] in" in out


def test_condensation_of_a_yielding_massless_node(tmp_path):
    """Steel01 behind an elastic spring, their junction massless: the condensed force follows the
    chain's equilibrium solved here by bisection with the toolbox's own bilinear spring (a
    separate implementation), through yielding cycles, to round-off (a displacement set with
    setNodeDisp would lag the massless node a tick behind: 5% off on this path)."""
    import copy

    src = CHAIN + '''
    ops.uniaxialMaterial("Elastic", 1, 100.0)
    ops.uniaxialMaterial("Steel01", 2, 5.0, 50.0, 0.1)
    ops.element("zeroLength", 1, 0, 1, "-mat", 1, "-dir", 1)
    ops.element("zeroLength", 2, 1, 2, "-mat", 2, "-dir", 1)
    return {"dofs": [[2, 1]], "interface": [[2, 1]]}
'''
    m = OpenSeesModel(load_builder(_write(tmp_path, "chain.py", src)), "chain.py")
    xs = 0.4 * np.sin(np.linspace(0, 6 * np.pi, 400)) * np.linspace(0.2, 1.0, 400)
    s = HystereticSpring.bilinear(k0=50.0, fy=5.0, ratio=0.1)
    want = []
    for x in xs:                                    # 100 u = f_B(x - u) at the massless node
        lo, hi = -1.0, 1.0
        for _ in range(80):
            u = 0.5 * (lo + hi)
            if 100 * u - copy.deepcopy(s).force(x - u) > 0:
                hi = u
            else:
                lo = u
        s.force(x - u)
        want.append(100 * u)
    got = np.array([m.restoring([x])[0] for x in xs])
    assert m.K0[0, 0] == pytest.approx(100 * 50 / 150, rel=1e-9)
    assert np.max(np.abs(got - np.array(want))) < 1e-9 * np.max(np.abs(want))


@pytest.mark.parametrize("beams", ["linear", "bilinear"])
def test_run_convergence_test_keeps_the_strict_answer(examples, beams):
    """A run ends a tick's Newton iterations on the unbalance (FORCE_TOL) as well as on the
    increment (a declared-linear model: one solve a tick on a tangent factored once); along a path
    that yields the bilinear Sec. 9.3 frame's beams, R(x) stays within 1e-6 of its peak of the
    increment-only Newton's (the 1e-6 NRMS the issue asks of an OpenSees model against the
    built-in one)."""
    m = OpenSeesModel(load_builder(examples / "opensees_mrf_sec9_3.py", f"build_{beams}"), "frame")
    k = np.arange(600)
    X = np.c_[0.5 * np.sin(k / 40.0) * k / 600, 1.0 * np.sin(k / 40.0) * k / 600]
    fast = np.array([m.restoring(x) for x in X])
    m._tol_force = None                                     # the probes' test: the increment alone
    m.reset()
    strict = np.array([m.restoring(x) for x in X])
    lin = X @ m.K0.T
    if beams == "bilinear":
        assert np.max(np.abs(strict - lin)) > 0.01 * np.max(np.abs(lin))      # it yields
    assert np.max(np.abs(fast - strict)) < 1e-6 * np.max(np.abs(strict))


def test_a_declared_cholesky_system_fails_on_a_softening_tangent(tmp_path):
    """A model that declares ``system = "BandSPD"`` but softens (the massless node's stiffness
    5 + 40 lb/in turns 5 - 10 after yield): the tick after yield fails with the reason named, where
    the default LU system steps on (the same chain's static solution)."""
    src = CHAIN + '''
    ops.uniaxialMaterial("Elastic", 1, 5.0)
    ops.uniaxialMaterial("ElasticPP", 3, 50.0, 0.1)
    ops.uniaxialMaterial("Elastic", 4, -10.0)
    ops.uniaxialMaterial("Parallel", 2, 3, 4)
    ops.element("zeroLength", 1, 0, 1, "-mat", 1, "-dir", 1)
    ops.element("zeroLength", 2, 1, 2, "-mat", 2, "-dir", 1)
    return {"dofs": [[2, 1]], "interface": [[2, 1]], "system": SYSTEM}
'''
    lu = OpenSeesModel(load_builder(_write(tmp_path, "lu.py", src.replace("SYSTEM", '"BandGeneral"'))), "lu.py")
    assert lu.restoring([0.05])[0] == pytest.approx(5 * 40 / 45 * 0.05, rel=1e-9)
    lu.restoring([0.2])
    spd = OpenSeesModel(load_builder(_write(tmp_path, "spd.py", src.replace("SYSTEM", '"BandSPD"'))), "spd.py")
    assert spd.restoring([0.05])[0] == pytest.approx(5 * 40 / 45 * 0.05, rel=1e-9)
    with pytest.raises(OpenSeesFailure, match="system BandSPD needs a symmetric positive definite tangent"):
        spd.restoring([0.2])


def test_records_with_tcl_braces_and_percent(tmp_path):
    """A record is any Tcl expression, braces and ``%`` included (the tick's script is not a
    Python format string)."""
    src = STEEL.replace('"damping": {"rayleigh": [0.0, 0.001]}}',
                        '"record": {"twice": "expr {2.0 * [nodeDisp 1 1]}", "mod": "expr {7 % 4}"}}')
    m = OpenSeesModel(load_builder(_write(tmp_path, "rec.py", src)), "rec.py")
    m.record()
    for x in (0.01, 0.02):
        m.restoring([x])
    got = m.recorded()
    assert got["twice"].tolist() == [0.02, 0.04] and got["mod"].tolist() == [3.0, 3.0]


def test_a_diverging_actuator_loop_without_a_specimen_is_the_divergence_verdict(tmp_path):
    """With no specimen and no damper nothing carries x_m back to the structure: an actuator loop
    driven unstable (x_c = 21 x_d - 20 x_m) still stops the run with the time and the reason."""
    import control

    m = OpenSeesModel(load_builder(_write(tmp_path, "steel.py", STEEL)), "steel.py")
    p = opensees_partition(m, 0.0, 0.0, 0.0)
    t = np.arange(0, 2, 1 / 1024)
    gm = GroundMotion(t, 50.0 * np.sin(2 * np.pi * t), "1 Hz")
    G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])
    K = control.ss([], [], [], [[21.0, -20.0]], 1 / 1024)
    with pytest.raises(SimulationDiverged, match="x_m exceeded"):
        simulate_rths(p, G, K, gm, backend="tick")
