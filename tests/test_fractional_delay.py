"""A fraction of a tick of input delay, in every stage that uses it, against an RTHS loop
integrated here.

:func:`rths_design.delays.delayed_zoh` discretizes a delayed plant exactly (the modified
z-transform). The sampled prediction (:class:`rths_design.rths.SampledLoop`), the assembled
and the tick-by-tick simulator (:func:`rths_design.simulate.simulate_rths`), the model's
discretization (:meth:`rths_design.plants.Model.discrete`) and the diagnosis's forms
(:func:`rths_design.plants.effect_forms.predict`) all take it, so comparing them with each
other compares the function with itself. Here the reference is written in this file and uses
none of the toolbox's numerics:

- the plant ``x' = A x + B u(t - tau)`` is integrated by classical Runge-Kutta (RK4) on
  ``SUB`` substeps a tick; the held command ``u(t) = x_c[floor((t - tau) / T)]`` switches on a
  substep boundary (the delays are chosen so), so RK4 sees a constant input on every substep;
  for a linear system with a constant input one RK4 step is the matrix polynomial
  ``x <- R x + S u`` (``R = sum_{j<=4} (hA)^j / j!``), applied substep by substep;
- the numerical substructure by the CR algorithm (Chen & Ricles 2008; seed eqs. (2.6)-(2.8)),
  written out below; the specimen force ``f_m = K_e x_m + C_e x_m' + M_e x_m''`` from the
  plant's state at ``kT-``;
- the controller's discrete state update, written out.

Tolerance: RK4's global error at ``SUB = 200`` substeps (h = 4.9 us) on the plant's poles
(below 90 Hz, ``|h lambda| < 3e-3``) is below 1e-10 of the peak; the comparisons allow 1e-8
of the peak. Swapping ``phi`` and ``1 - phi`` moves the delay by 0.2 or 0.5 of a tick (0.2 or
0.5 ms), an error of order 1e-3 of the peak at the loop's 3-5 Hz: the tests see it.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

from rths_design.plants import Model
from rths_design.plants.effect_forms import predict as form_predict
from rths_design.rths import Partition, SampledLoop
from rths_design.simulate import GroundMotion, simulate_rths
from rths_design.synthesis import loopshape

FS = 1024.0
T = 1.0 / FS
SUB = 200                       # RK4 substeps a tick; every delay below switches on a boundary
EQ_6_17 = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])       # seed eq. (6.17)
#: Delays in ticks with phi not 1/2 (so phi <-> 1 - phi moves the delay), phi * SUB an integer,
#: and the controller they run with: the eq. (6.17) H-infinity design (12.9 deg of phase margin:
#: its loop goes unstable past about one tick of delay) below a tick, a plain ``x_c = x_d``
#: beyond (whole ticks plus a fraction exercise the delay line).
CASES = [(0.4, "hinf"), (0.75, "hinf"), (1.75, "direct"), (3.2, "direct")]


def _rk4_maps(A, B, h):
    """One RK4 step of ``x' = A x + B u`` with ``u`` constant over the step, as ``(R, S)``."""
    n = A.shape[0]
    hA = h * A
    I = np.eye(n)
    R = I + hA + hA @ hA / 2 + hA @ hA @ hA / 6 + hA @ hA @ hA @ hA / 24
    S = h * (I + hA / 2 + hA @ hA / 6 + hA @ hA @ hA / 24) @ B
    return R, S


class _DelayedPlant:
    """The continuous plant behind a hold and a delay of ``ticks`` ticks, integrated by RK4."""

    def __init__(self, G, ticks):
        S = control.ss(G)
        self.A, self.B, self.C = np.asarray(S.A), np.asarray(S.B)[:, 0], np.asarray(S.C)[0]
        self.R, self.S = _rk4_maps(self.A, self.B[:, None], T / SUB)
        self.S = self.S[:, 0]
        self.i = int(np.floor(ticks + 1e-12))
        self.switch = round((ticks - self.i) * SUB)          # substeps before the new command
        assert abs((ticks - self.i) * SUB - self.switch) < 1e-9
        self.x = np.zeros(self.A.shape[0])
        self.u = []                                          # commands x_c[0..k]

    def held(self, k, s):
        """The command the plant sees in tick ``k`` on substep ``s``."""
        j = k - self.i - (1 if s < self.switch else 0)
        return self.u[j] if j >= 0 else 0.0

    def measure(self, k):
        """``x_m, x_m', x_m''`` at ``kT-`` (the input held over the previous substep)."""
        u = self.held(k - 1, SUB - 1) if k > 0 else 0.0
        xdot = self.A @ self.x + self.B * u
        # x'' = A x' + B u' with u' = 0 inside a hold
        return self.C @ self.x, self.C @ xdot, self.C @ (self.A @ xdot)

    def advance(self, k, x_c):
        self.u.append(x_c)
        for s in range(SUB):
            self.x = self.R @ self.x + self.S * self.held(k, s)


def _loop_here(p: Partition, G, K: control.StateSpace, a_g: np.ndarray, ticks: float):
    """The SDOF RTHS loop of the module docstring, from nothing but numpy: rows x_d, x_m, x_c, f_m."""
    Mn, Cn, Kn = (float(np.asarray(v)[0, 0]) for v in (p.Mn, p.Cn, p.Kn))
    Me, Ce, Ke, Mt = (float(np.asarray(v)[0, 0]) for v in (p.Me, p.Ce, p.Ke, p.Mt))
    alpha = 4 * Mn / (4 * Mn + 2 * T * Cn + T * T * Kn)               # CR, eq. (2.7)
    Ak, Bk, Ck, Dk = (np.asarray(M) for M in (K.A, K.B, K.C, K.D))
    plant = _DelayedPlant(G, ticks)
    x = v = 0.0
    xk = np.zeros(Ak.shape[0])
    out = np.zeros((4, a_g.size))
    for k in range(a_g.size):
        xm, xm1, xm2 = plant.measure(k)
        fm = Ke * xm + Ce * xm1 + Me * xm2
        acc = (-Mt * a_g[k] - fm - Cn * v - Kn * x) / Mn
        x, v = x + T * v + T * T * alpha * acc, v + T * alpha * acc    # CR, eqs. (2.6), (2.8)
        xd = x                                                         # the next step's x_d
        e = np.array([xd, xm])
        xc = float(Ck[0] @ xk + Dk[0] @ e)
        xk = Ak @ xk + Bk @ e
        plant.advance(k, xc)
        out[:, k] = xd, xm, xc, fm
    return out


@pytest.fixture(scope="module")
def case():
    n = 1536                                                           # 1.5 s
    t = np.arange(n) * T
    a_g = 40.0 * np.sin(2 * np.pi * 3.0 * t) * np.minimum(1.0, t / 0.3)    # in/s^2
    controllers = {"hinf": loopshape(EQ_6_17).discrete,
                   "direct": control.ss([], [], [], [[1.0, 0.0]], dt=T)}
    # a 5 Hz, 5%-damped structure whose specimen carries a tenth of the stiffness: stable with
    # either controller at every delay of CASES (spectral radius 0.9982-0.9989)
    p = Partition(1.0, 2 * 0.05 * np.sqrt(1000.0), 900.0, 0.01, 0.5, 100.0)
    refs = {c: _loop_here(p, EQ_6_17, controllers[c[1]], a_g, c[0]) for c in CASES}
    return p, controllers, t, a_g, refs


def _close(got, ref, tol=1e-8):
    return np.max(np.abs(got - ref)) <= tol * np.max(np.abs(ref))


@pytest.mark.parametrize("c", CASES)
def test_the_sampled_prediction_is_the_loop_integrated_here(case, c):
    """The prediction's loop matrix (what the stability limit and the predicted errors are
    computed from), driven by the ground motion, gives the loop integrated here."""
    p, controllers, t, a_g, refs = case
    loop = SampledLoop(Model(EQ_6_17, input_delay=c[0] * T), controllers[c[1]], FS).system(p)
    y = control.forced_response(loop, T=t, U=a_g[None, :]).outputs
    ref = refs[c]
    for row in range(4):                                               # x_d, x_m, x_c, f_m
        assert _close(y[row], ref[row]), row


@pytest.mark.parametrize("backend", ["linear", "tick"])
@pytest.mark.parametrize("c", CASES)
def test_the_simulator_is_the_loop_integrated_here(case, c, backend):
    """Both back ends of the simulator (the assembled loop and the tick loop with its own
    plant stepper) give the loop integrated here, sample for sample (the record's ``x_d`` at
    tick ``k`` is the displacement of step ``k``: the one computed at tick ``k - 1``)."""
    p, controllers, t, a_g, refs = case
    r = simulate_rths(p, Model(EQ_6_17, input_delay=c[0] * T), controllers[c[1]],
                      GroundMotion(t, a_g, "sine"), backend=backend, fs=FS)
    assert r.backend.startswith(backend)
    xd, xm, xc, fm = refs[c]
    n = t.size
    assert _close(np.asarray(r.frame["x_d"])[1:n], xd[:n - 1]), "x_d"
    for name, want in (("x_m", xm), ("x_c", xc), ("f_m", fm)):
        assert _close(np.asarray(r.frame[name])[:n], want), name


@pytest.mark.parametrize("ticks", [c[0] for c in CASES])
def test_the_models_discretization_and_the_diagnosis_form_are_the_plant_integrated_here(ticks):
    """The model's exact discretization and the diagnosis's forward form, driven by a command
    with a step and a 7 Hz sine, give the plant integrated here."""
    n = 400
    u = np.sin(2 * np.pi * 7.0 * np.arange(n) * T) + (np.arange(n) > 50)
    plant = _DelayedPlant(EQ_6_17, ticks)
    ref = np.empty(n)
    for k in range(n):
        ref[k] = plant.measure(k)[0]
        plant.advance(k, u[k])
    model = Model(EQ_6_17, input_delay=ticks * T)
    dz, C = model.discrete(FS)
    s, y = np.zeros(dz.Ad.shape[0]), np.empty(n)
    for k in range(n):
        y[k] = C[0] @ s
        s = dz.Ad @ s + dz.Bd[:, 0] * u[k]
    assert _close(y, ref)
    assert _close(np.asarray(form_predict(model, u, FS)).ravel()[:n], ref)
