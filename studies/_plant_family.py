"""A seeded family of actuator plants that are not the seed's: the test bench of the default design.

Three kinds, each drawn from its own generator (none from the design's own forms):

- ``physical``: the Table 4.1 servo-hydraulic actuator (eq. 4.6) with every parameter redrawn
  around an open-loop bandwidth drawn log-uniformly in 5-100 Hz (``_actuator``); fourth order.
- ``fitted``: a rational model of 2 to 8 poles fitted (:func:`rths_design.identify.fit_rational`)
  to a physical actuator's response, as a lab's identification gives: the fit is the plant. The
  low orders fit the actuator up to twice its bandwidth; from 5 poles the truth adds a 2-6 ms
  valve lag, from 6 a lightly damped specimen mode (10-200 Hz, 2-8% damping, 5-30% of the
  response), fitted up to 0.4 fs.
- ``coupled``: two physical actuators on a two-degree-of-freedom specimen whose coupling spring
  is 5-50% of the stiffer side: the 8-state linearization of eqs. (4.1)-(4.5) per actuator with
  the shared mechanics, 2 x 2.

Every plant gets a pure input delay drawn in 0-10 ms (one per actuator) and a loop rate from
512, 1024, 2048 or 4096 Hz. A draw whose plant is unstable, or whose fit misses its data by
more than 10% in magnitude, is drawn again (counted in ``rejected``).
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

from rths_design.identify import fit_rational
from rths_design.plants import TABLE_4_1, ActuatorModel, Model

#: Loop rates (Hz) the family draws from.
RATES = (512.0, 1024.0, 2048.0, 4096.0)
#: Open-loop bandwidth range (Hz) and pure delay range (s).
BANDWIDTH_HZ, DELAY_S = (5.0, 100.0), (0.0, 0.01)
#: Orders of the fitted plants.
FIT_ORDERS = (2, 3, 4, 5, 6, 7, 8)
#: The largest magnitude misfit a fitted plant may keep.
FIT_TOLERANCE = 0.10


@dataclass(frozen=True)
class FamilyPlant:
    """One plant of the family: a name, the model (delays included), the loop rate, its kind."""

    name: str
    model: Model
    fs: float
    kind: str
    note: str


def _actuator(rng, f_open_hz: float) -> ActuatorModel:
    """Table 4.1 redrawn around an open-loop bandwidth: the hydraulic loop gain ``Kp Kq / A`` at
    ``f_open_hz``, the valve 2-6 times faster, the oil column's resonance 2.5-6 times above it
    (which sets the moving mass), the specimen's spring resonance 0.05-0.5 of the oil column's
    and its damping ratio 0.5-4 (Table 4.1: 2.8, 0.15 and 2.5)."""
    a = TABLE_4_1
    A = a.A * rng.uniform(0.5, 2.0)
    Kq = a.Kq * rng.uniform(0.5, 2.0)
    beta, Vt = a.beta_e * rng.uniform(0.5, 1.5), a.Vt * rng.uniform(0.5, 1.5)
    w_h = 2 * np.pi * f_open_hz * rng.uniform(2.5, 6.0)
    m = 4 * beta * A * A / (Vt * w_h * w_h)
    k = m * (w_h * rng.uniform(0.05, 0.5)) ** 2
    c = rng.uniform(0.5, 4.0) * 2 * np.sqrt(k * m)
    return a.with_parameters(Kp=2 * np.pi * f_open_hz * A / Kq, Kq=Kq, A=A,
                             tau_v=1.0 / (2 * np.pi * f_open_hz * rng.uniform(2.0, 6.0)),
                             m=m, k=k, c=c, beta_e=beta, Vt=Vt)


def _stable(G) -> bool:
    return bool(np.all(np.real(control.ss(G).poles()) < 0))


def _physical(rng):
    f = float(np.exp(rng.uniform(*np.log(BANDWIDTH_HZ))))
    act = _actuator(rng, f)
    G = act.transfer_function()
    return (G if _stable(G) else None), f"eq. (4.6), open-loop gain at {f:.1f} Hz"


def _fitted(rng, fs: float, order: int):
    """A rational fit of ``order`` poles to a richer truth, over the band a lab would fit: the
    truth is the actuator alone for the low orders (fitted up to twice its bandwidth), with a
    valve lag from 5 poles and a specimen mode from 6 (fitted up to 0.4 fs)."""
    f = float(np.exp(rng.uniform(*np.log(BANDWIDTH_HZ))))
    truth = _actuator(rng, f).transfer_function()
    hi = 0.4 * fs
    if order < 4:
        hi = min(hi, 2.0 * f)
    extra = ""
    if order >= 5:
        tau = rng.uniform(0.002, 0.006) / (2 * np.pi)
        truth = truth * control.tf([1.0], [tau, 1.0])
        extra += f", a {1 / (2 * np.pi * tau):.0f} Hz lag"
    if order >= 6:
        fm = float(np.exp(rng.uniform(np.log(10.0), np.log(200.0))))
        zm, share = rng.uniform(0.02, 0.08), rng.uniform(0.05, 0.3)
        wm = 2 * np.pi * fm
        truth = truth * (control.tf([share * wm * wm], [1.0, 2 * zm * wm, wm * wm]) + (1 - share))
        extra += f", a {fm:.0f} Hz mode ({100 * share:.0f}%)"
    if not _stable(truth):
        return None, ""
    fq = np.geomspace(0.5, hi, 300)
    H = np.asarray(truth(2j * np.pi * fq), dtype=complex).ravel()
    fit = fit_rational(fq, H, order, 0 if order < 6 else int(rng.integers(0, 3)))
    if not _stable(fit.G) or fit.max_magnitude_error > FIT_TOLERANCE:
        return None, ""
    return fit.G, (f"{order}-pole fit (0.5-{hi:.0f} Hz) of eq. (4.6) at {f:.1f} Hz{extra}, "
                   f"max error {100 * fit.max_magnitude_error:.1f}%")


def _coupled(rng):
    f1, f2 = (float(np.exp(rng.uniform(*np.log(BANDWIDTH_HZ)))) for _ in range(2))
    a1, a2 = _actuator(rng, f1), _actuator(rng, f2)
    kc = rng.uniform(0.05, 0.5) * max(a1.k, a2.k)
    S1, S2 = a1.state_space(), a2.state_space()
    A = np.zeros((8, 8))
    A[:4, :4], A[4:, 4:] = S1.A, S2.A
    # the coupling spring between the two pistons (states x_m at 2 and 6, velocities at 3 and 7)
    A[3, 2] -= kc / a1.m
    A[3, 6] += kc / a1.m
    A[7, 6] -= kc / a2.m
    A[7, 2] += kc / a2.m
    B = np.zeros((8, 2))
    B[:4, 0], B[4:, 1] = S1.B[:, 0], S2.B[:, 0]
    C = np.zeros((2, 8))
    C[0, 2] = C[1, 6] = 1.0
    G = control.ss(A, B, C, np.zeros((2, 2)))
    return (G if _stable(G) else None), f"two eq. (4.6) actuators at {f1:.1f} / {f2:.1f} Hz, coupling {kc:.0f} lb/in"


def plant_family(size: int = 32, seed: int = 2026) -> tuple[list, int]:
    """``(plants, rejected)``: ``size`` plants, kinds in turn (physical, fitted, coupled), seeded."""
    rng = np.random.default_rng(seed)
    plants, rejected = [], 0
    kinds = ("physical", "fitted", "coupled")
    while len(plants) < size:
        kind = kinds[len(plants) % 3]
        fs = float(rng.choice(RATES))
        if kind == "physical":
            G, note = _physical(rng)
        elif kind == "fitted":
            G, note = _fitted(rng, fs, FIT_ORDERS[(len(plants) // 3) % len(FIT_ORDERS)])
        else:
            G, note = _coupled(rng)
        if G is None:
            rejected += 1
            continue
        m = control.ss(G).ninputs
        delay = rng.uniform(*DELAY_S, size=m)
        plants.append(FamilyPlant(f"P{len(plants) + 1:02d}", Model(G, input_delay=delay if m > 1 else delay[0]),
                                  fs, kind, note))
    return plants, rejected
