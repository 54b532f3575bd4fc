"""How a tracking design holds up: its NCF margin, its sampled loop over a plant set, the margins
of each loop (what every default design prints and records; :mod:`rths_design.design.defaults`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from ..delays import delayed_discrete
from ..lti import frequency_response, tracking_loop
from ..plants.model import linear_parts
from ..uncertainty.plant_set import PlantSet, perturbation_set

__all__ = ["Robustness", "robustness", "loop_margins", "margin_text", "DEFAULT_SET_LABEL"]


@dataclass(frozen=True)
class Robustness:
    """How a design holds up (:func:`robustness`).

    Attributes
    ----------
    margin : float
        Final-loop NCF margin ``b(G, H Fs)``.
    set_label : str
        The plant set checked.
    members : int
    worst_spectral_radius : float
        Largest spectral radius of the sampled tracking loop over the set (< 1: stable on all).
    worst_member : str
    loops : tuple of dict
        Per loop: ``gain_margin_db`` (the smallest, either direction; ``inf`` if the phase never
        crosses -180 deg), ``phase_margin_deg`` (the smallest), ``crossover_hz``.

    Examples
    --------
    Made by :func:`robustness`; the seed's design on eq. (6.17) goes unstable at +15% gain:

    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])
    >>> r = robustness(G, loopshape(G))
    >>> r.lines()[0].split(": ")[-1]
    'worst spectral radius 1.00197 (UNSTABLE on gain x 1.150, poles -5%)'
    >>> sorted(r.as_dict())[:3]
    ['loop_margins', 'ncf_margin', 'plant_set']
    """

    margin: float
    set_label: str
    members: int
    worst_spectral_radius: float
    worst_member: str
    loops: tuple

    def as_dict(self) -> dict:
        """Plain numbers for the design record (``inf`` as None)."""
        fin = lambda x: float(x) if np.isfinite(x) else None  # noqa: E731
        return {"ncf_margin": self.margin, "plant_set": self.set_label, "set_members": self.members,
                "set_worst_spectral_radius": self.worst_spectral_radius, "set_worst_member": self.worst_member,
                "loop_margins": [{k: fin(v) for k, v in d.items()} for d in self.loops]}

    def lines(self) -> list:
        """Lines for the output."""
        out = [f"  robustness: NCF margin b(G, H Fs) {self.margin:.4f}; sampled tracking loop over "
               f"{self.set_label} ({self.members} plants): worst spectral radius "
               f"{self.worst_spectral_radius:.5f} ("
               + ("stable on all)" if self.worst_spectral_radius < 1 else f"UNSTABLE on {self.worst_member})")]
        out += [f"  loop {i + 1}: {margin_text(d)}" for i, d in enumerate(self.loops)]
        return out


def margin_text(margins: dict) -> str:
    """A loop's margins in words (:func:`loop_margins`): a margin that does not exist is said, not
    printed as ``inf`` at ``nan`` Hz.

    Parameters
    ----------
    margins : dict
        ``gain_margin_db``, ``phase_margin_deg``, ``crossover_hz`` of one loop.

    Returns
    -------
    str

    Examples
    --------
    >>> margin_text({"gain_margin_db": 1.31, "phase_margin_deg": 10.4, "crossover_hz": 31.7})
    'gain margin 1.31 dB, phase margin 10.4 deg at 31.7 Hz'
    >>> margin_text({"gain_margin_db": math.inf, "phase_margin_deg": math.inf, "crossover_hz": math.nan})
    'gain margin none (no -180 deg crossing), phase margin none (no gain crossover: |loop| never crosses 1)'
    """
    gm, pm, wc = margins["gain_margin_db"], margins["phase_margin_deg"], margins["crossover_hz"]
    gain = f"{gm:.2f} dB" if math.isfinite(gm) else "none (no -180 deg crossing)"
    phase = f"{pm:.1f} deg at {wc:.3g} Hz" if math.isfinite(pm) and math.isfinite(wc) else \
        "none (no gain crossover: |loop| never crosses 1)"
    return f"gain margin {gain}, phase margin {phase}"


def loop_margins(plant, controller) -> tuple:
    """Loop-at-a-time gain and phase margins of the sampled tracking loop.

    The loop is broken at each plant input in turn with the others closed:
    ``l_i = L_ii - L_i,o (I + L_oo)^-1 L_o,i`` with ``L = -K_m P_d`` on the unit circle
    (``P_d`` the plant behind a zero-order hold with its delays, ``K_m`` the controller's
    feedback columns), on 6000 log-spaced frequencies from 0.01 Hz to the Nyquist rate.

    Parameters
    ----------
    plant : control.LTI or Model
        Continuous plant (a Model's delays included).
    controller : control.StateSpace
        Discrete controller ``[x_d; x_m] -> x_c``.

    Returns
    -------
    tuple of dict
        Per loop: ``gain_margin_db`` (smallest distance, dB, of ``|l|`` from 1 where the phase
        crosses -180 deg; ``inf`` if it never does), ``phase_margin_deg`` (smallest ``180 +
        angle(l)`` where ``|l|`` crosses 1; ``inf`` if it never does), ``crossover_hz`` (the
        gain crossover of that phase margin).

    Examples
    --------
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> d = loop_margins(G, loopshape(G).discrete)[0]
    >>> round(d["gain_margin_db"], 2), round(d["phase_margin_deg"], 1), round(float(d["crossover_hz"]), 1)
    (1.31, 10.4, 31.7)
    """
    K = control.ss(controller)
    fs = 1.0 / K.dt
    P, delays = linear_parts(plant)
    m = P.ninputs
    f = np.geomspace(0.01, 0.5 * fs * (1 - 1e-6), 6000)
    Pd = frequency_response(delayed_discrete(P, delays, fs), f).transpose(2, 0, 1)        # (F, m, m)
    Kf = frequency_response(K[:, m:], f).transpose(2, 0, 1)                            # (F, m, m)
    L = -Kf @ Pd
    out = []
    for i in range(m):
        o = [j for j in range(m) if j != i]
        li = L[:, i, i]
        if o:
            inner = np.linalg.solve(np.eye(m - 1)[None] + L[:, o][:, :, o], L[:, o][:, :, [i]])
            li = li - (L[:, [i]][:, :, o] @ inner)[:, 0, 0]
        out.append(_margins(f, li))
    return tuple(out)


def _margins(f, ratio) -> dict:
    """Gain and phase margins of one return ratio sampled on ``f``."""
    mag, ph = np.abs(ratio), np.unwrap(np.angle(ratio))
    gm, pm, wc = math.inf, math.inf, math.nan
    k180 = np.floor((ph + np.pi) / (2 * np.pi))          # which -180 + 360 k band the phase is in
    for j in np.flatnonzero(np.diff(k180) != 0):
        a = ph[j] - (2 * np.pi * max(k180[j], k180[j + 1]) - np.pi)
        b = ph[j + 1] - (2 * np.pi * max(k180[j], k180[j + 1]) - np.pi)
        t = a / (a - b) if a != b else 0.0
        g = mag[j] + t * (mag[j + 1] - mag[j])
        if g > 0:
            gm = min(gm, abs(20 * math.log10(g)))
    for j in np.flatnonzero(np.diff(np.sign(mag - 1.0)) != 0):
        t = (1.0 - mag[j]) / (mag[j + 1] - mag[j])
        p = ph[j] + t * (ph[j + 1] - ph[j])
        margin = math.degrees((p + np.pi) % (2 * np.pi))
        margin = min(margin, 360 - margin) if margin > 180 else margin
        if margin < pm:
            pm, wc = margin, f[j] + t * (f[j + 1] - f[j])
    return {"gain_margin_db": gm, "phase_margin_deg": pm, "crossover_hz": wc}


def robustness(plant, design, plant_set: PlantSet | None = None, set_label: str | None = None) -> Robustness:
    """NCF margin, the worst sampled tracking loop over a plant set, the loop margins.

    Parameters
    ----------
    plant : control.LTI or Model
        The nominal plant (its delays apply to every member).
    design : LoopShapingDesign
        The design (its ``plant_margin`` and ``discrete`` controller).
    plant_set : PlantSet, optional
        Default :func:`~rths_design.uncertainty.perturbation_set` of the nominal.
    set_label : str, optional
        How the set is named in the output.

    Returns
    -------
    Robustness

    Examples
    --------
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> r = robustness(G, loopshape(G))
    >>> round(r.margin, 4), r.members, r.worst_spectral_radius < 1, r.worst_member
    (0.0726, 60, False, 'gain x 1.150, poles -5%')
    """
    P, delays = linear_parts(plant)
    if plant_set is None:
        plant_set = perturbation_set(P)
        set_label = set_label or DEFAULT_SET_LABEL
    K = control.ss(design.discrete)
    rho = _set_radii(plant_set, delays, K)
    w = int(np.argmax(rho))
    return Robustness(margin=float(design.plant_margin), set_label=set_label or "the given set",
                      members=len(plant_set.plants), worst_spectral_radius=float(rho[w]),
                      worst_member=plant_set.labels[w], loops=loop_margins(plant, K))


#: How the default set is named in the output.
DEFAULT_SET_LABEL = "the default set (+/-15% gain, +/-5% pole and zero frequencies)"


def _set_radii(plant_set: PlantSet, delays, K) -> np.ndarray:
    """Spectral radius of the sampled tracking loop of every member (the nominal's delays): the
    loop :func:`~rths_design.synthesis.loopshape` verifies on the nominal."""
    fs = 1.0 / K.dt
    out = np.empty(len(plant_set.plants))
    for i, G in enumerate(plant_set.plants):
        A = tracking_loop(delayed_discrete(G, delays, fs), K).A
        out[i] = np.max(np.abs(np.linalg.eigvals(A))) if A.size else 0.0
    return out
