"""The seed's continuous-time RTHS analysis (Sec. 7.2, 8.3): transfer functions, E_SS, stability.

The hybrid loop in the Laplace domain: the numerical substructure
``N(s) x_d + E(s) x_m = -M_t i a_g`` with ``N = M_n s^2 + C_n s + K_n`` and
``E = M_e s^2 + C_e s + K_e``; the plant ``x_m = G(s) x_c``; the controller
``x_c = K_d x_d + K_m x_m``. A discrete controller is evaluated at
``z = exp(s T)`` and the plant is taken without a hold (the seed: "the transfer
function calculations are performed in the continuous-time domain"); the
numerical integrator is not modelled. This is the timing convention
"continuous: plant without hold, controller at z = e^(sT), exact numerical
substructure".

Stability is decided by the argument principle on the determinant of the
loop's system matrix (plant states, command and numerical displacement),
which is analytic in the right half-plane when the plant and the controller
are stable: its winding number along the imaginary axis counts the
closed-loop poles in the right half-plane (the numerical part may itself be
unstable, as Table 7.1's ``C_n < 0`` above 10.2 Hz; that needs no special
case). The frequency grid is refined until no step turns the phase by more
than 0.3 rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from ..exceptions import InputError, NumericalError, ParameterError
from ..lti import frequency_response, tracking_response
from ..plants.model import linear_parts
from .partition import Partition

__all__ = ["TIMING", "rths_response", "reference_response", "system_error", "SystemErrorIndex",
           "continuous_unstable_poles"]

TIMING = "continuous: plant without hold, controller at z = e^(sT), exact numerical substructure"


def _check(partition, plant, controller):
    if not isinstance(partition, Partition):
        raise ParameterError("partition", f"expected a Partition, not {type(partition).__name__}")
    P, delays = linear_parts(plant)
    C = control.ss(controller)
    n = partition.dofs
    if P.dt not in (0, None) or (P.ninputs, P.noutputs) != (n, n):
        raise ParameterError("plant", f"must be a continuous {n} x {n} plant x_c -> x_m")
    if (C.ninputs, C.noutputs) != (2 * n, n):
        raise ParameterError("controller", f"must map [x_d; x_m] ({2 * n} inputs) to x_c ({n})")
    return P, C, delays


def rths_response(partition: Partition, plant, controller, f_hz) -> np.ndarray:
    """``x_d / a_g`` of the hybrid loop (seed Figs. 7.4, 8.10), shape ``(n, len(f))``.

    Parameters
    ----------
    partition : Partition
        Numerical and experimental parts (``n`` degrees of freedom).
    plant : control.LTI
        Continuous plant ``x_c -> x_m``, ``n x n`` (taken without a hold).
    controller : control.LTI
        Controller ``[x_d; x_m] -> x_c`` (``2n`` inputs, ``n`` outputs); a discrete one is
        evaluated at ``z = exp(s T)``.
    f_hz : array_like
        Frequencies (Hz).

    Returns
    -------
    ndarray of complex
        ``x_d / a_g`` (in per in/s^2, i.e. s^2) for a unit ground acceleration on every DOF,
        shape ``(n, len(f_hz))``.

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> import numpy as np
    >>> H = rths_response(Partition.table_7_1(5.0), G, K, [1.0, 5.0, 10.0])
    >>> H.shape, np.round(np.abs(H), 5).tolist()                      # seed Fig. 7.4
    ((1, 3), [[0.00109, 0.02766, 0.00034]])
    """
    P, C, delays = _check(partition, plant, controller)
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    s = 2j * np.pi * f
    T = tracking_response(P, C, f, hold=False, delays=delays).transpose(2, 0, 1)
    p = partition
    Nm = p.Mn[None] * (s ** 2)[:, None, None] + p.Cn[None] * s[:, None, None] + p.Kn[None]
    Em = p.Me[None] * (s ** 2)[:, None, None] + p.Ce[None] * s[:, None, None] + p.Ke[None]
    rhs = -(p.Mt @ np.ones(p.dofs))
    return np.linalg.solve(Nm + Em @ T, np.broadcast_to(rhs[:, None], (f.size, p.dofs, 1)))[..., 0].T


def reference_response(partition: Partition, f_hz) -> np.ndarray:
    """``x / a_g`` of the reference structure, shape ``(n, len(f))``.

    Parameters
    ----------
    partition : Partition
        Its totals ``M_t, C_t, K_t`` are the reference structure.
    f_hz : array_like
        Frequencies (Hz).

    Returns
    -------
    ndarray of complex
        ``x / a_g`` (s^2), shape ``(n, len(f_hz))``.

    Examples
    --------
    At resonance an SDOF reference peaks at ``1 / (2 zeta w^2)``:

    >>> import numpy as np
    >>> X = reference_response(Partition.table_7_1(5.0), [1.0, 5.0, 10.0])
    >>> np.round(np.abs(X), 5).tolist(), round(1 / (2 * 0.02 * (2 * np.pi * 5.0) ** 2), 5)
    ([[0.00106, 0.02533, 0.00034]], 0.02533)
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    s = 2j * np.pi * f
    p = partition
    Z = p.Mt[None] * (s ** 2)[:, None, None] + p.Ct[None] * s[:, None, None] + p.Kt[None]
    rhs = -(p.Mt @ np.ones(p.dofs))
    return np.linalg.solve(Z, np.broadcast_to(rhs[:, None], (f.size, p.dofs, 1)))[..., 0].T


@dataclass(frozen=True)
class SystemErrorIndex:
    """Normalized maximum system gain error of seed eq. (7.1).

    Attributes
    ----------
    e_ss : float
        ``sqrt((M_RTHS / M_REF - 1)^2 + (w_RTHS / w - 1)^2)``.
    peak_rths, peak_ref : float
        Peak magnitudes of ``x_d/a_g`` and ``x/a_g`` (s^2).
    f_rths_hz, f_ref_hz : float
        Frequencies of the peaks.

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> e = system_error(Partition.table_7_1(5.0), G, K)
    >>> round(e.e_ss, 3), round(e.f_rths_hz, 2), round(e.f_ref_hz, 2)    # seed Fig. 7.5
    (0.15, 4.97, 5.0)
    """

    e_ss: float
    peak_rths: float
    peak_ref: float
    f_rths_hz: float
    f_ref_hz: float


def _peak(fun, f0: float, span: float = 4.0, points: int = 4000) -> tuple[float, float]:
    f = np.geomspace(f0 / span, f0 * span, points)
    mag = np.abs(fun(f))
    i = int(np.argmax(mag))
    lo, hi = f[max(i - 1, 0)], f[min(i + 1, f.size - 1)]
    g = np.linspace(lo, hi, 401)          # local refinement of the peak
    mg = np.abs(fun(g))
    j = int(np.argmax(mg))
    return float(mg[j]), float(g[j])


def system_error(partition: Partition, plant, controller, *, response=None) -> SystemErrorIndex:
    """Seed eq. (7.1) for an SDOF partition (continuous analysis unless ``response`` is given).

    ``response`` may be a callable ``f_hz -> x_d/a_g`` (e.g. of the sampled loop).

    Parameters
    ----------
    partition : Partition
        One degree of freedom; the peaks are searched from a quarter to four times its
        reference frequency.
    plant, controller : control.LTI
        As for :func:`rths_response` (unused when ``response`` is given).
    response : callable, optional
        ``f_hz -> x_d / a_g`` (1-D) replacing the continuous :func:`rths_response`, e.g.
        :func:`~rths_design.rths.analysis.sampled_response` of the sampled loop.

    Returns
    -------
    SystemErrorIndex
        ``E_SS`` and the two peaks.

    Raises
    ------
    ParameterError
        If the partition has more than one degree of freedom.

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> p = Partition.table_7_1(5.0)
    >>> round(system_error(p, G, K).e_ss, 3)                          # seed Fig. 7.5 (E_SS at 5 Hz)
    0.15

    The same index of the sampled loop (:func:`~rths_design.rths.analysis.sampled_response`):

    >>> from rths_design.rths import sampled_response
    >>> round(system_error(p, G, K, response=lambda f: sampled_response(p, G, K, f)[0]).e_ss, 3)
    0.376
    """
    if partition.dofs != 1:
        raise ParameterError("partition", "E_SS (eq. (7.1)) is defined for one degree of freedom")
    f0 = partition.frequencies_hz[0]
    fun = response or (lambda f: rths_response(partition, plant, controller, f)[0])
    m_r, f_r = _peak(fun, f0)
    m_0, f_00 = _peak(lambda f: reference_response(partition, f)[0], f0)
    e = math.sqrt((m_r / m_0 - 1) ** 2 + (f_r / f0 - 1) ** 2)
    return SystemErrorIndex(e_ss=e, peak_rths=m_r, peak_ref=m_0, f_rths_hz=f_r, f_ref_hz=f_00)


def _system_matrix_logdet(partition, P, C, w, delays, plant_poles, strict):
    """Phase of ``det M(jw)`` (unwrapping left to the caller) of the loop's system matrix

    .. code-block:: text

        M = [ Z_n   Z_e C     0          ]      Z = M s^2 + C s + K (numerical, experimental)
            [ 0     sI - A   -B e^(-s tau) ]
            [ -K_d  -K_m C    I          ]

    by its Schur complement on the plant block: ``det M = det(sI - A) det S`` with
    ``S = [[Z_n, Z_e G], [-K_d, I - K_m G]]`` and ``G = C (sI - A)^-1 B e^(-s tau)`` (``strict``:
    the plant without its feedthrough, as ``M`` has none). **Decision**: the ``2n x 2n``
    complement and ``det(sI - A) = prod(s - lambda_i)`` replace the ``(2n + n_x)``-square
    determinant at every point (the same phase, a third of the time)."""
    p = partition
    n = p.dofs
    s = 1j * w
    f = w / (2 * np.pi)
    Kf = frequency_response(C, f).transpose(2, 0, 1)                  # z = e^(jwT) if discrete
    Kd, Km = Kf[:, :, :n], Kf[:, :, n:]
    G = frequency_response(strict, f).transpose(2, 0, 1) * np.exp(-s[:, None, None] * np.asarray(delays)[None, None, :])
    s3 = s[:, None, None]
    Ze = p.Me * s3 ** 2 + p.Ce * s3 + p.Ke
    S = np.empty((w.size, 2 * n, 2 * n), dtype=complex)
    S[:, :n, :n] = p.Mn * s3 ** 2 + p.Cn * s3 + p.Kn
    S[:, :n, n:] = Ze @ G
    S[:, n:, :n] = -Kd
    S[:, n:, n:] = np.eye(n) - Km @ G
    sign, _ = np.linalg.slogdet(S)
    phase = np.angle(sign)
    if plant_poles.size:
        phase = phase + np.sum(np.angle(s[:, None] - plant_poles[None, :]), axis=1)
    return phase


def continuous_unstable_poles(partition: Partition, plant, controller, *,
                              max_refinements: int = 12) -> int:
    """Number of closed-loop poles of the continuous hybrid loop in the right half-plane.

    Parameters
    ----------
    partition : Partition
        Numerical and experimental parts.
    plant : control.LTI
        Continuous, stable plant ``x_c -> x_m`` (``n x n``).
    controller : control.LTI
        Stable controller ``[x_d; x_m] -> x_c``, continuous or discrete (at ``z = exp(s T)``).
    max_refinements : int
        Rounds of frequency-grid refinement before giving up.

    Returns
    -------
    int
        Closed-loop poles in the right half-plane (0: stable).

    Raises
    ------
    InputError
        If the plant or the controller is unstable (the argument principle then
        needs their own right half-plane poles; use the sampled analysis).
    NumericalError
        If the winding number does not settle on an integer.

    Examples
    --------
    The inverse compensator (alpha = 15 samples) is stable to about 8 Hz in this analysis:

    >>> import control
    >>> from rths_design.synthesis.compensators import inverse_compensator
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = inverse_compensator(15)
    >>> [continuous_unstable_poles(Partition.table_7_1(f), G, K) for f in (8.0, 9.0)]  # seed: stable 8, unstable 9
    [0, 2]
    """
    P, C, delays = _check(partition, plant, controller)
    plant_poles = np.linalg.eigvals(P.A) if P.nstates else np.zeros(0, dtype=complex)
    if P.nstates and np.max(plant_poles.real) >= 0:
        raise InputError("the continuous analysis needs a stable plant")
    strict = control.ss(P.A, P.B, P.C, np.zeros((P.noutputs, P.ninputs)))
    if C.nstates:
        ev = np.linalg.eigvals(C.A)
        if (C.dt not in (0, None) and np.max(np.abs(ev)) >= 1) or \
                (C.dt in (0, None) and np.max(ev.real) >= 0):
            raise InputError("the continuous analysis needs a stable controller (its poles would "
                             "be closed-loop poles of every loop); use the sampled analysis")
    n, nx = partition.dofs, P.nstates
    order = 2 * n + nx
    scale = max(partition.frequencies_hz) * 2 * np.pi
    a = scale
    poles = np.abs(plant_poles) if nx else np.array([scale])
    w_hi = 200.0 * max(scale, float(np.max(poles)))
    if C.dt not in (0, None):
        w_hi = max(w_hi, 40.0 * np.pi / C.dt)
    w = np.concatenate(([0.0], np.geomspace(1e-3 * scale, w_hi, 6000)))

    def phase(wv):
        return _system_matrix_logdet(partition, P, C, wv, delays, plant_poles, strict) - order * np.angle(1j * wv + a)

    ph = phase(w)
    for _ in range(max_refinements):
        jump = np.abs(np.angle(np.exp(1j * np.diff(ph))))
        bad = np.flatnonzero(jump > 0.3)
        if bad.size == 0:
            break
        mid = 0.5 * (w[bad] + w[bad + 1])
        w = np.concatenate((w, mid))
        ph = np.concatenate((ph, phase(mid)))
        idx = np.argsort(w)
        w, ph = w[idx], ph[idx]
    else:
        raise NumericalError("the phase of the characteristic determinant could not be resolved "
                             "(a closed-loop pole sits on the imaginary axis)")
    total = np.sum(np.angle(np.exp(1j * np.diff(ph))))
    # the tail: the normalized determinant tends to a constant beyond w_hi
    z = -total / np.pi
    k = int(round(z))
    if abs(z - k) > 0.1 or k < 0:
        raise NumericalError(f"winding number {z:.3f} is not a non-negative integer")
    return k
