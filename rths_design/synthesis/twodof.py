"""Two-degree-of-freedom tracking: the loop-shaping feedback with a model-following feedforward.

A one-degree-of-freedom loop-shaping controller (:mod:`~rths_design.synthesis.loopshape`,
``x_c = H (S x_d - Fs x_m)``) does two jobs with one transfer function: ``H`` must be large in
the tracking band for ``x_m`` to follow ``x_d``, and small above it for the LVDT's noise not to
reach the servo-valve (``|x_c / x_m| = |H Fs|``). Held to a noise gain of 10 above 100 Hz and an
NCF margin of 0.05 it cannot do both. The two-degree-of-freedom form splits them (the
model-following structure of, e.g., Skogestad and Postlethwaite (2005), Sec. 2.6.1 and 9.4, here
with the loop-shaping feedback of seed Sec. 6.2):

    x_c = beta W x_d + Kd P x_d + Km x_m,     P = (1 - beta) I + beta S^-1 Fs M,

with ``Kd = H S`` and ``Km = -H Fs`` the two columns of the one-degree-of-freedom controller,
``W = G^-1 M`` the model-based feedforward (the exact inverse of the design plant made proper by
the reference model, :func:`~.precompensator.inverse_precompensator`), and the reference model

    M(s) = L(s) R(s),   L(s) = (tau s + 1) / (s / w_r + 1),   R(s) = (w_r / (s + w_r))^k

(``tau`` a phase lead of ``lead_ms``, ``w_r = 2 pi rolloff_hz``, ``k`` the plant's relative
degree). On the design plant the feedback then sees ``Fs (M x_d - x_m) = 0``: the closed loop is

    x_m / x_d = (1 - beta) T_1 + beta M,

``T_1`` the one-degree-of-freedom closed loop (exactly; checked on the result), and the feedback
only corrects what the plant's departure from the model leaves (``x_m / x_d - M = beta S_o dG M``
to first order, ``S_o`` the output sensitivity, ``dG`` the relative plant error). ``beta`` blends
the two: ``beta = 0`` is the one-degree-of-freedom controller bit for bit. The feedback's NCF
margin ``b(G, H Fs)`` and its noise gain ``|x_c / x_m|`` are the feedback's and do not change.

**Decisions.** The feedforward inverts the plant the feedback was designed on (its linear plant;
an input delay is not inverted: ``lead_ms`` is the knob that answers it, as a phase lead in the
band, and a delay of the loop beyond the model stays the feedback's to tolerate). A plant with
right half-plane (transmission) zeros keeps them in ``M`` as the pre-compensator's all-pass. The
price is a command gain ``|x_c / x_d|`` that rises with the plant's inverse up to the roll-off:
``x_d`` comes from the numerical substructure's integration and carries little above the band,
but the gain is reported (:func:`feedforward_gain`). The Vinnicombe two-degree-of-freedom
loop-shaping prefilter (Vinnicombe 2001, Sec. 3.6; Hoyle, Hyde and Limebeer 1991) is not
implemented.
"""

from __future__ import annotations

import dataclasses
import math

import control
import numpy as np

from ..delays import delayed_discrete
from ..exceptions import NumericalError, ParameterError
from ..lti import balance, band_gain, frequency_response, tracking_loop, tracking_response
from .discretize import tustin, zoh
from .loopshape import LoopShapingDesign, _tustin_error
from .precompensator import inverse_precompensator

__all__ = ["two_degree_of_freedom", "feedforward_gain", "reference_model", "MAX_LEAD_MS"]

#: Largest phase lead of the reference model (ms): beyond ten samples at 1024 Hz a "lead" is a
#: high-pass, not a delay compensation.
MAX_LEAD_MS = 10.0
#: The realized closed loop must equal ``(1 - beta) T_1 + beta M`` to this (relative).
_IDENTITY_TOLERANCE = 1e-6


def reference_model(m: int, rolloff_hz: float, lead_ms: float) -> control.StateSpace:
    """``L(s) I_m`` of the module docstring (the roll-off ``R`` is added by the inverse).

    Parameters
    ----------
    m : int
        Channels.
    rolloff_hz : float
        The pole of ``L`` (Hz), that of the roll-off.
    lead_ms : float
        ``tau`` (ms); 0 gives ``L = 1``.

    Returns
    -------
    control.StateSpace
        ``m x m``, unit DC gain.

    Examples
    --------
    >>> L = reference_model(1, 400.0, 1.0)
    >>> round(float(L.dcgain()), 12), round(float(np.degrees(np.angle(complex(L(2j * np.pi * 20.0))))), 2)
    (1.0, 4.3)
    """
    wr = 2 * math.pi * rolloff_hz
    tau = lead_ms * 1e-3
    L = control.tf([tau, 1.0], [1.0 / wr, 1.0]) if tau > 0 else control.tf([1.0], [1.0])
    out = control.ss(L)
    for _ in range(m - 1):
        out = control.append(out, control.ss(L))
    return control.ss(out)


def _number(name: str, value, lo: float, hi: float, *, open_lo: bool = False) -> float:
    ok = isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool) \
        and math.isfinite(value) and (lo < value if open_lo else lo <= value) and value <= hi
    if not ok:
        raise ParameterError(name, f"must be a number in {'(' if open_lo else '['}{lo:g}, {hi:g}], got {value!r}")
    return float(value)


def two_degree_of_freedom(design: LoopShapingDesign, *, rolloff_hz: float = 400.0, lead_ms: float = 0.0,
                          weight: float = 1.0) -> LoopShapingDesign:
    """Add the model-following feedforward to a loop-shaping design (module docstring).

    Parameters
    ----------
    design : LoopShapingDesign
        The feedback (:func:`~.loopshape.loopshape`); its plant is the feedforward's model.
    rolloff_hz : float
        Roll-off of the reference model ``M`` (Hz), below Nyquist.
    lead_ms : float
        Phase lead of ``M`` (ms), 0 to :data:`MAX_LEAD_MS`.
    weight : float
        ``beta`` in [0, 1]; 0 returns ``design`` itself.

    Returns
    -------
    LoopShapingDesign
        The same feedback (``H``, ``Fs``, margins) with ``controller`` and ``discrete`` the
        two-degree-of-freedom controller (still ``[x_d; x_m] -> x_c``, docs/interfaces.md section
        2), verified: stable feedforward, the Tustin map, the sampled loop, the feedback column
        unchanged and the closed-loop identity of the module docstring. Its settings gain
        ``structure = "2dof"`` and the ``ff_*`` values.

    Raises
    ------
    ParameterError
        A setting out of range.
    NumericalError
        A check fails (the message says which).

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> d = loopshape(G)                                              # the seed's design
    >>> d2 = two_degree_of_freedom(d, rolloff_hz=450.0, lead_ms=2.0)
    >>> d2.order, d2.settings["structure"], d2.settings["ff_rolloff_order"]
    (22, '2dof', 4)
    >>> T1, T2 = d.closed_loop([20.0])[0, 0, 0], d2.closed_loop([20.0])[0, 0, 0]
    >>> round(float(abs(T1)), 3), round(float(np.degrees(np.angle(T1))), 2)   # sampled, 20 Hz
    (1.455, -1.33)
    >>> round(float(abs(T2)), 3), round(float(np.degrees(np.angle(T2))), 2)   # M: 1.026, +1.4 deg
    (1.077, 1.86)
    >>> d2.plant_margin == d.plant_margin, two_degree_of_freedom(d, weight=0.0) is d
    (True, True)
    """
    if not isinstance(design, LoopShapingDesign):
        raise ParameterError("design", f"expected a LoopShapingDesign, got {type(design).__name__}")
    if design.settings.get("structure") == "2dof":
        raise ParameterError("design", "already has a feedforward")
    fs = design.fs
    rolloff_hz = _number("rolloff_hz", rolloff_hz, 0.0, 0.5 * fs, open_lo=True)
    if rolloff_hz >= 0.5 * fs:
        raise ParameterError("rolloff_hz", f"must be below the Nyquist frequency {fs / 2:g} Hz, got {rolloff_hz:g}")
    lead_ms = _number("lead_ms", lead_ms, 0.0, MAX_LEAD_MS)
    weight = _number("weight", weight, 0.0, 1.0)
    if weight == 0.0:
        return design
    P = design.plant
    m = P.ninputs
    pre = inverse_precompensator(P, reference_model(m, rolloff_hz, lead_ms), rolloff_hz)
    W, M = control.ss(pre.W), control.ss(pre.shaped)
    S = np.asarray(design.settings.get("reference_scaling", np.eye(m)), dtype=float)
    FM = M if design.Fs is None else control.ss(control.series(M, design.Fs))
    Pin = control.ss(FM.A, FM.B, weight * np.linalg.solve(S, FM.C),
                     (1.0 - weight) * np.eye(m) + weight * np.linalg.solve(S, FM.D))
    for name, sys in (("feedforward", W), ("reference prefilter", Pin)):
        if sys.nstates and np.max(np.linalg.eigvals(sys.A).real) >= 0:
            raise NumericalError(f"the {name} is unstable: the design plant cannot be inverted")
    Kc = design.controller
    nk, npf, nw = Kc.nstates, Pin.nstates, W.nstates
    Bd, Bm, Dd, Dm = Kc.B[:, :m], Kc.B[:, m:], Kc.D[:, :m], Kc.D[:, m:]
    A = np.block([[Kc.A, Bd @ Pin.C, np.zeros((nk, nw))],
                  [np.zeros((npf, nk)), Pin.A, np.zeros((npf, nw))],
                  [np.zeros((nw, nk)), np.zeros((nw, npf)), W.A]])
    B = np.block([[Bd @ Pin.D, Bm], [Pin.B, np.zeros((npf, m))], [W.B, np.zeros((nw, m))]])
    C = np.hstack([Kc.C, Dd @ Pin.C, weight * W.C])
    D = np.hstack([Dd @ Pin.D + weight * W.D, Dm])
    K2 = balance(control.ss(A, B, C, D, inputs=Kc.input_labels, outputs=Kc.output_labels))
    prewarp = design.settings.get("prewarp_hz")
    Kz = control.ss(tustin(K2, fs, prewarp), inputs=Kc.input_labels, outputs=Kc.output_labels)
    terr = _tustin_error(K2, Kz, fs, prewarp)
    if terr > 1e-8:
        raise NumericalError(f"the discrete two-degree-of-freedom controller departs from the bilinear map by "
                             f"{terr:.1e} (relative): ill-conditioned realization")
    f = np.logspace(-1, math.log10(0.45 * fs), 40)
    old = frequency_response(design.discrete, f)[:, m:]
    new = frequency_response(Kz, f)[:, m:]
    if np.max(np.abs(new - old)) > 1e-8 * max(float(np.max(np.abs(old))), 1e-300):
        raise NumericalError("the feedback column of the two-degree-of-freedom controller differs from the design's")
    _check_identity(design, K2, M, weight, f)
    Pz = delayed_discrete(P, design.delays, fs) if np.any(design.delays) else zoh(P, fs)
    loop = tracking_loop(Pz, Kz)
    rho = float(np.max(np.abs(np.linalg.eigvals(loop.A)))) if loop.nstates else 0.0
    if rho >= 1.0:
        raise NumericalError(f"the sampled two-degree-of-freedom loop is unstable (spectral radius {rho:.6f})")
    settings = {**design.settings, "structure": "2dof", "ff_rolloff_hz": rolloff_hz,
                "ff_rolloff_order": pre.rolloff_order, "ff_lead_ms": lead_ms, "ff_weight": weight}
    return dataclasses.replace(design, controller=K2, discrete=Kz, tustin_error=terr,
                               discrete_spectral_radius=rho, settings=settings)


def _check_identity(design: LoopShapingDesign, K2: control.StateSpace, M: control.StateSpace, weight: float,
                    f: np.ndarray) -> None:
    """The continuous closed loop of ``K2`` equals ``(1 - beta) T_1 + beta M`` on the design plant's
    rational part (an input delay is not inverted, so the identity is the delay-free plant's)."""
    T2, T1 = (tracking_response(design.plant, K, f) for K in (K2, design.controller))
    want = (1.0 - weight) * T1 + weight * frequency_response(M, f)
    err = float(np.max(np.abs(T2 - want)) / max(float(np.max(np.abs(want))), 1e-300))
    if err > _IDENTITY_TOLERANCE:
        raise NumericalError(f"the two-degree-of-freedom loop misses (1 - beta) T_1 + beta M by {err:.1e} "
                             "(relative): the plant inverse is inaccurate")


def feedforward_gain(controller: control.StateSpace, band_lo_hz: float, points: int = 200) -> float:
    """Largest ``|x_c / x_d|`` (largest singular value for MIMO) of a discrete two-input controller
    from ``band_lo_hz`` to just below Nyquist: what the command's own content above the band
    reaches the valve with.

    Parameters
    ----------
    controller : control.StateSpace
        Discrete controller ``[x_d; x_m] -> x_c``.
    band_lo_hz : float
        Lower end of the band (Hz), clipped to ``0.49 fs``.
    points : int
        Frequencies of the linear grid up to ``0.499 fs``.

    Returns
    -------
    float
        The largest gain from the command ``x_d`` to the valve's command ``x_c`` (in/in).

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> d = loopshape(G)
    >>> round(feedforward_gain(d.discrete, 100.0), 1)                  # H S: the feedback's x_d path
    124.9
    >>> round(feedforward_gain(two_degree_of_freedom(d, rolloff_hz=450.0, lead_ms=2.0).discrete, 100.0), -2)
    80000.0
    """
    K = control.ss(controller)
    m = K.noutputs
    return band_gain(control.ss(K.A, K.B[:, :m], K.C, K.D[:, :m], K.dt), band_lo_hz, points)
