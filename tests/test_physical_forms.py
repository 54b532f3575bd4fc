"""The physical forms of the effects a servo-hydraulic rig has (rths_design.plants.physical_forms and
the physical loop of rths_design.plants.effect_forms), checked against what they did not write:

- the virtual rig (rths_design.simulate.rig: the Table 4.1 ODE written out again, classical
  Runge-Kutta at many steps per sample), noise-free, for every effect and a combination;
- the closed loop assembled here from transfer functions (a second mode's impedance);
- the nonlinear actuator model of the tick loop (its own RK4), for the effects it carries.

Tolerances: the forms are exact ZOH (linear) or second order in a 1/32-sample substep
(nonlinear; the friction force first order, backward Euler); the rig's RK4 keeps
``h |lambda| <= 0.1`` (local error ~1e-7). Measured RMS errors (in): 4.0e-8 and 8.1e-8 (supply
pressure 1500 / 400 psi), 2-3e-10 (the linear effects), 6.9e-9 (cubic spring), 2.7e-6 (the
combination with friction). The bounds are those times 3 (the linear ones 1e-9: rounding of two
different integrations), each below the 2e-5 in sensor noise of the diagnosis' records, the
level the forms must resolve.
"""

import control
import numpy as np
import pytest

from rths_design.exceptions import InputError
from rths_design.identify.excitation import band_limited_noise
from rths_design.plants import TABLE_4_1, Model, predict
from rths_design.plants.physical_forms import second_mode_coefficients
from rths_design.simulate.rig import RigOptions, rig_response
from rths_design.simulate.tick_plants import tick_plant

FS = 1024.0


@pytest.fixture(scope="module")
def command():
    return band_limited_noise(FS, 3.0, (0.5, 30.0), 0.05, seed=1)


def _nominal():
    return Model(TABLE_4_1.transfer_function(), TABLE_4_1, {}, None)


def _rms(a):
    return float(np.sqrt(np.mean(a ** 2)))


M2, K2, C2 = 0.005, 600.0, 0.3          # the diagnosis campaign's medium second mode
W2 = np.sqrt(K2 / M2)
CASES = [   # (rig options, the model's effects, error bound in RMS, in)
    (dict(supply_pressure=1500.0), {"supply_pressure": (1500.0,)}, 1.2e-7),
    (dict(supply_pressure=400.0), {"supply_pressure": (400.0,)}, 2.4e-7),
    (dict(second_mode=(M2, K2, C2)), {"second_mode": (W2 / (2 * np.pi), M2, C2 / (2 * M2 * W2))}, 1e-9),
    (dict(valve_time_scale=1.6), {"valve_bandwidth": (1.6,)}, 1e-9),
    (dict(sensor_gain=0.02), {"sensor_gain": (0.02,)}, 1e-9),
    (dict(sensor_offset=5e-4, sensor_drift=5e-5), {"sensor_offset": (5e-4, 5e-5)}, 1e-9),
    (dict(kappa=20.0), {"stiffness_nonlinearity": (20.0,)}, 2.1e-8),
    (dict(supply_pressure=800.0, coulomb_force=6.0, input_delay=1.3e-3, valve_time_scale=1.3, sensor_gain=-0.01,
          dm=0.02), {"supply_pressure": (800.0,), "coulomb_friction": (6.0,), "time_delay": (1.3e-3,),
                     "valve_bandwidth": (1.3,), "sensor_gain": (-0.01,), "specimen_mass": (0.02,)}, 8e-6),
]


@pytest.mark.parametrize("opts, effects, bound", CASES, ids=[" + ".join(c[1]) for c in CASES])
def test_forms_reproduce_the_virtual_rig(command, opts, effects, bound):
    rig = rig_response(command, FS, RigOptions(**opts))["x_m"]
    nominal_gap = _rms(rig - predict(_nominal(), command, FS))
    err = _rms(rig - predict(Model(TABLE_4_1.transfer_function(), TABLE_4_1, effects, None), command, FS))
    assert err < bound, (err, nominal_gap)
    assert nominal_gap > 50 * bound                    # the effect is there to be reproduced


def test_second_mode_linear_plant_is_the_impedance_closed_loop():
    """The closed loop of Table 4.1 with the attached mass's impedance at the piston (assembled here)."""
    a = TABLE_4_1
    f, m2, zeta = 55.0, 0.005, 0.09
    _, k2, c2 = second_mode_coefficients((f, m2, zeta))
    s = control.tf("s")
    piston = a.m * s ** 2 + a.c * s + a.k + (c2 * s + k2) * m2 * s ** 2 / (m2 * s ** 2 + c2 * s + k2)
    open_loop = a.Kp / (a.tau_v * s + 1) * a.Kq * a.A / ((a.compliance * s + a.Kc + a.Cl) * piston + a.A ** 2 * s)
    ref = control.feedback(open_loop, 1)
    G = Model(a.transfer_function(), a, {"second_mode": (f, m2, zeta), "sensor_gain": (0.03,)}).linear_plant()
    w = 2 * np.pi * np.logspace(-1, 2.5, 200)
    assert np.max(np.abs(G(1j * w) - 1.03 * ref(1j * w))) < 1e-9


def test_tick_loop_carries_the_sensor_and_valve_effects(command):
    """The tick loop's nonlinear actuator model (its own RK4) with a slower valve, supply pressure,
    a calibration error and an offset with drift, against predict."""
    eff = {"valve_bandwidth": (1.4,), "supply_pressure": (900.0,), "sensor_gain": (0.02,),
           "sensor_offset": (3e-4, 1e-4)}
    def ticked(model):
        p = tick_plant(model, 1, FS)
        y = np.empty(command.size)
        for k, u in enumerate(command):
            y[k] = p.measure()[0][0]
            p.step(np.array([u]))
        return y

    m = Model(TABLE_4_1.transfer_function(), TABLE_4_1, eff, None)
    assert _rms(ticked(m) - predict(m, command, FS)) < 1e-6
    tf_model = Model(TABLE_4_1.transfer_function(), None, {"sensor_offset": (3e-4, 1e-4), "sensor_gain": (0.02,)})
    assert np.max(np.abs(ticked(tf_model) - predict(tf_model, command, FS))) < 1e-12


def test_stages_say_what_they_do_with_the_new_effects():
    a = TABLE_4_1
    with pytest.raises(InputError, match="second_mode"):
        tick_plant(Model(a.transfer_function(), a, {"second_mode": (55.0, 0.005, 0.09)}), 1, FS)
    with pytest.raises(InputError, match="cubic spring"):
        tick_plant(Model(a.transfer_function(), a, {"stiffness_nonlinearity": (10.0,)}), 1, FS)
    m = Model(a.transfer_function(), a, {"stiffness_nonlinearity": (20.0,)})
    lin, said = m.linearized(amplitude=0.1)
    assert "specimen stiffness" in said
    # the describing function of the spring: k (1 + 3/4 kappa A^2)
    stiffer = a.with_parameters(k=a.k * (1 + 0.75 * 20.0 * 0.01))
    ref = Model(a.transfer_function(), stiffer, {"specimen_damping": (0.0,)})
    assert abs(complex(lin.linear_plant()(2j * np.pi * 10)) - complex(ref.linear_plant()(2j * np.pi * 10))) < 1e-9
    off = Model(a.transfer_function(), None, {"sensor_offset": (1e-3, 0.0)})
    assert any("sensor offset" in line for line in off.describe())
    assert complex(off.linear_plant()(1j)) == complex(a.transfer_function()(1j))
    with pytest.raises(Exception, match="physical model"):
        Model(a.transfer_function(), None, {"valve_bandwidth": (1.5,)})
