"""The virtual rig (rths_design.simulate.rig), checked against physics assembled independently.

- clean: eq. (4.6) sampled by python-control's ZOH;
- the inner-loop lead and notch and a second specimen mode (all linear): the closed loop built
  here from transfer functions (valve, flow, impedance of the specimen with its attached mass),
  sampled by python-control;
- the nonlinear options it shares with the older NonlinearActuator (square-root flow, spool
  limit, Coulomb friction, fractional delay): the two implementations agree to rounding with the
  same Runge-Kutta steps (this comparison found the older model's sign error in the square-root
  law: it took ``sgn(x_v) |p_L|`` for ``sgn(x_v) p_L``);
- the sensor chain: exact relations between the true and the recorded displacement.
"""

import control
import numpy as np
import pytest

from rths_design.exceptions import ParameterError, SimulationDiverged
from rths_design.identify.excitation import band_limited_noise
from rths_design.plants import TABLE_4_1
from rths_design.plants.actuator import NonlinearOptions
from rths_design.plants.actuator_nonlinear import simulate_actuator
from rths_design.simulate.rig import RigOptions, rig_response

FS = 1024.0


@pytest.fixture(scope="module")
def command():
    return band_limited_noise(FS, 3.0, (0.5, 30.0), 0.05, seed=1)


def _zoh(G, u):
    return control.forced_response(control.sample_system(G, 1 / FS, method="zoh"), np.arange(u.size) / FS, u).y[0]


def test_clean_rig_is_eq_4_6(command):
    r = rig_response(command, FS)
    ref = _zoh(TABLE_4_1.transfer_function(), command)
    assert np.max(np.abs(r["x_m"] - ref)) < 1e-8 * np.max(np.abs(ref))
    assert np.array_equal(r["x_m"], r["x"])


def test_inner_loop_filters_and_a_second_mode_match_the_closed_loop(command):
    """Lead 4/5 Hz and notch 40 Hz in the inner loop, a 0.02 lb-s^2/in mass on a 300 lb/in spring."""
    a = TABLE_4_1
    m2, k2, c2 = 0.02, 300.0, 0.5
    o = RigOptions(lead=(4.0, 5.0), notch=(40.0, 0.08, 0.05), second_mode=(m2, k2, c2), dm=0.01, dc=3.0)
    s = control.tf("s")
    wz, wp, wn = 2 * np.pi * 4.0, 2 * np.pi * 5.0, 2 * np.pi * 40.0
    F = (1 + s / wz) / (1 + s / wp) * (s ** 2 + 2 * 0.08 * wn * s + wn ** 2) / (s ** 2 + 2 * 0.05 * wn * s + wn ** 2)
    Z2 = (c2 * s + k2) * m2 * s ** 2 / (m2 * s ** 2 + c2 * s + k2)       # the attached mass, seen at the piston
    piston = (a.m + 0.01) * s ** 2 + (a.c + 3.0) * s + a.k + Z2           # force / displacement
    # valve: x_v = Kp w / (tau s + 1); pressure: (comp s + Kc + Cl) p_L = Kq x_v - A s x; A p_L = piston x
    open_loop = a.Kp / (a.tau_v * s + 1) * a.Kq * a.A / ((a.compliance * s + a.Kc + a.Cl) * piston + a.A ** 2 * s)
    # assembled in state space: the transfer function of the loop, formed by polynomial products
    # and minreal, is itself off by 1.3e-6 (minreal or not) and its error moves with the BLAS
    G = control.feedback(control.ss(F) * control.ss(open_loop), 1)
    r = rig_response(command, FS, o)
    ref = _zoh(G, command)
    # measured 1.3e-8: the rig's Runge-Kutta truncation (64 substeps move it by as much)
    assert np.max(np.abs(r["x"] - ref)) < 1e-7 * np.max(np.abs(ref))


def test_shared_nonlinear_options_agree_with_the_older_model(command):
    opts = dict(supply_pressure=3000.0, spool_limit=0.3, coulomb_force=5.0, input_delay=1.3e-3)
    ra = simulate_actuator(TABLE_4_1.with_parameters(nonlinear=NonlinearOptions(**opts)), np.arange(command.size) / FS,
                           command)
    rr = rig_response(command, FS, RigOptions(**opts), substeps=ra.substeps)
    assert np.max(np.abs(rr["x"] - ra.x_m)) < 1e-12 * np.max(np.abs(ra.x_m))
    # and the square-root law bites: 1000 psi of supply for this command loses gain
    low = rig_response(command, FS, RigOptions(supply_pressure=300.0))["x"]
    assert np.std(low) < 0.9 * np.std(rr["x"])


def test_sensor_chain(command):
    o = RigOptions(sensor_gain=0.03, sensor_offset=1e-3, sensor_drift=2e-4, sensor_quadratic=0.5)
    r = rig_response(command, FS, o)
    t = np.arange(command.size) / FS
    assert np.allclose(r["x_m"], 1.03 * (r["x"] + 0.5 * r["x"] ** 2) + 1e-3 + 2e-4 * t, rtol=0, atol=1e-15)
    q = rig_response(command, FS, RigOptions(lsb=1e-4, noise_rms=2e-5), seed=3)
    assert np.allclose(q["x_m"] / 1e-4, np.round(q["x_m"] / 1e-4), atol=1e-9)
    assert 1.5e-5 < np.std(q["x_m"] - q["x"]) < 5e-5
    again = rig_response(command, FS, RigOptions(lsb=1e-4, noise_rms=2e-5), seed=3)
    assert np.array_equal(again["x_m"], q["x_m"])


def test_divergence_and_bad_options(command):
    with pytest.raises(SimulationDiverged) as exc:
        rig_response(command, FS, RigOptions(lead=(1.0, 60.0)), actuator=TABLE_4_1.with_parameters(Kp=20.0))
    assert exc.value.t > 0
    for bad in (dict(noise_rms=-1.0), dict(second_mode=(1.0, 2.0)), dict(valve_time_scale=0.0),
                dict(input_delay=float("nan")), dict(sensor_gain=-1.0)):
        with pytest.raises(ParameterError):
            RigOptions(**bad)


def test_command_filters_are_in_series_with_the_closed_loop(command):
    o = RigOptions(command_lead=(3.0, 5.0), command_notch=(40.0, 0.05, 0.2), input_delay=1.5e-3)
    s = control.tf("s")
    wz, wp, wn = 2 * np.pi * 3.0, 2 * np.pi * 5.0, 2 * np.pi * 40.0
    F = (1 + s / wz) / (1 + s / wp) * (s ** 2 + 2 * 0.05 * wn * s + wn ** 2) / (s ** 2 + 2 * 0.2 * wn * s + wn ** 2)
    ref = _zoh(control.minreal(F * TABLE_4_1.transfer_function(), verbose=False), command)
    r = rig_response(command, FS, o)["x"]
    # 1.5 samples of delay: close to the mean of the reference one and two samples late
    late1, late2 = np.concatenate([[0.0], ref[:-1]]), np.concatenate([[0.0, 0.0], ref[:-2]])
    exact = rig_response(command, FS, RigOptions(command_lead=(3.0, 5.0), command_notch=(40.0, 0.05, 0.2)))["x"]
    assert np.max(np.abs(exact - ref)) < 1e-6 * np.max(np.abs(ref))
    assert np.max(np.abs(r[2:] - 0.5 * (late1[2:] + late2[2:]))) < 0.02 * np.max(np.abs(ref))
