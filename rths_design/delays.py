"""Pure input delays of a plant: exact in the sampled loop, stated where a rational form is needed.

A plant ``x_m = G(s) e^{-s tau_j} x_c`` (one delay per input, MATLAB's ``InputDelay``) behind a
zero-order hold at ``fs`` is discretized **exactly** for any fraction of a tick by the modified
z-transform: with ``tau = (i + phi) T``, the held input seen by the plant switches from
``u[k - i - 1]`` to ``u[k - i]`` at ``phi T`` inside the tick, so

``x[k+1] = e^{A T} x[k] + B_old u[k - i - 1] + B_new u[k - i]``,
``B_old = e^{A (1 - phi) T} Gamma(phi T) B``, ``B_new = Gamma((1 - phi) T) B``

(:func:`delayed_zoh`; the state carries the last ``i + 1`` commands of each input). The held
input at ``kT-`` (what the plant's derivatives see just before the new command) is
``u[k - i - 1]``. Where a rational form is needed (the continuous H-infinity synthesis),
:func:`pade` gives the Pade approximant, stated with its order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from .exceptions import ParameterError
from .lti import zoh_matrices
from .validation import check_rate

__all__ = ["split_delay", "DelayedZoh", "delayed_zoh", "delayed_discrete", "delay_response", "pade", "as_delays",
           "MAX_DELAY_S"]

#: Longest input delay accepted (s).
MAX_DELAY_S = 1.0


def as_delays(delays, m: int, name: str = "input_delay") -> np.ndarray:
    """``delays`` as ``m`` non-negative finite seconds (a scalar applies to every input).

    Parameters
    ----------
    delays : float, sequence or None
        One delay, or one per input (s); None is no delay.
    m : int
        Number of inputs.
    name : str
        For the message.

    Returns
    -------
    ndarray
        ``(m,)`` delays (s).

    Examples
    --------
    >>> as_delays(0.003, 2).tolist(), as_delays(None, 1).tolist()
    ([0.003, 0.003], [0.0])
    """
    if delays is None:
        return np.zeros(m)
    d = np.atleast_1d(np.asarray(delays, dtype=float)).ravel()
    if d.size == 1:
        d = np.full(m, float(d[0]))
    if d.size != m:
        raise ParameterError(name, f"needs one delay per input ({m}), got {d.size}")
    if not np.all(np.isfinite(d)) or np.any(d < 0) or np.any(d > MAX_DELAY_S):
        raise ParameterError(name, f"must be between 0 and {MAX_DELAY_S:g} s, got {d.tolist()}")
    return d


def split_delay(tau: float, fs: float) -> tuple[int, float]:
    """Whole ticks ``i`` and the fraction ``phi`` in ``[0, 1)`` of ``tau = (i + phi) / fs``.

    Parameters
    ----------
    tau : float
        Delay (s).
    fs : float
        Sample rate (Hz).

    Returns
    -------
    i : int
        Whole samples.
    phi : float
        The fraction of a sample (a fraction within 1e-9 of a whole sample is taken as whole).

    Examples
    --------
    >>> split_delay(0.003, 1024.0)
    (3, 0.072)
    """
    x = float(tau) * check_rate(fs)
    i = int(math.floor(x + 1e-9))
    phi = x - i
    return i, (0.0 if abs(phi) < 1e-9 else round(phi, 12))


@dataclass(frozen=True)
class DelayedZoh:
    """The exactly discretized delayed plant: ``s[k+1] = Ad s[k] + Bd u[k]``, ``s = [x; w]``.

    Attributes
    ----------
    Ad, Bd : ndarray
        The augmented transition and input matrices.
    H : ndarray
        ``m x len(s)``: the held input at ``kT-`` per input, ``u_j[k - i_j - 1]``.
    nx : int
        States of the plant itself (the first ``nx`` of ``s``; the rest hold past commands).
    delays : ndarray
        The delays (s) per input.
    """

    Ad: np.ndarray
    Bd: np.ndarray
    H: np.ndarray
    nx: int
    delays: np.ndarray

    def output(self, C) -> np.ndarray:
        """``C`` (on the plant's states) extended to the augmented state."""
        C = np.atleast_2d(np.asarray(C, dtype=float))
        return np.hstack([C, np.zeros((C.shape[0], self.Ad.shape[0] - self.nx))])


def delayed_zoh(A, B, delays, fs: float) -> DelayedZoh:
    """Exact zero-order-hold discretization of ``x' = A x + B u(t - tau)`` (module docstring).

    Parameters
    ----------
    A, B : array_like
        Continuous plant matrices (``nx x nx``, ``nx x m``).
    delays : float or sequence
        Delay (s) of each input (a scalar for all), any fraction of a tick.
    fs : float
        Sample rate (Hz) of the hold.

    Returns
    -------
    DelayedZoh
        With no delay, ``s = [x; u[k-1]]``: the plain ZOH plus the held command.

    Examples
    --------
    A unit-gain first-order lag with a 1.5-sample delay answers a step 2 ticks later, with
    the exact partial response in between:

    >>> import numpy as np
    >>> dz = delayed_zoh([[-100.0]], [[100.0]], 1.5 / 1000, 1000.0)
    >>> s, y = np.zeros(dz.Ad.shape[0]), []
    >>> for k in range(4):
    ...     y.append(round(float(s[0]), 6))
    ...     s = dz.Ad @ s + dz.Bd @ [1.0]
    >>> y
    [0.0, 0.0, 0.048771, 0.139292]
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.atleast_2d(np.asarray(B, dtype=float))
    nx, m = A.shape[0], B.shape[1]
    fs = check_rate(fs)
    T = 1.0 / fs
    d = as_delays(delays, m)
    parts = [split_delay(tau, fs) for tau in d]
    offsets, start = [], nx
    for i, _ in parts:
        offsets.append(start)
        start += i + 1
    ns = start
    E, G_all = zoh_matrices(A, B, T)          # one expm: the plain ZOH, bit for bit python-control's
    Ad = np.zeros((ns, ns))
    Bd = np.zeros((ns, m))
    H = np.zeros((m, ns))
    Ad[:nx, :nx] = E
    for j, ((i, phi), off) in enumerate(zip(parts, offsets)):
        b = B[:, j:j + 1]
        if phi == 0.0:
            b_new, b_old = G_all[:, j], np.zeros(nx)
        else:
            A1, G1 = zoh_matrices(A, b, phi * T)
            A2, G2 = zoh_matrices(A, b, (1.0 - phi) * T)
            b_new, b_old = G2[:, 0], (A2 @ G1)[:, 0]
        # w_j = (u_j[k-1], ..., u_j[k-1-i]); the new input is u_j[k-i], the old u_j[k-1-i]
        if i == 0:
            Bd[:nx, j] += b_new
        else:
            Ad[:nx, off + i - 1] += b_new
        Ad[:nx, off + i] += b_old
        Bd[off, j] = 1.0
        for lag in range(1, i + 1):
            Ad[off + lag, off + lag - 1] = 1.0
        H[j, off + i] = 1.0
    return DelayedZoh(Ad=Ad, Bd=Bd, H=H, nx=nx, delays=d)


def delayed_discrete(G, delays, fs: float) -> control.StateSpace:
    """The delayed plant as a discrete ``control.StateSpace`` at ``fs`` (outputs ``y = C x``).

    Parameters
    ----------
    G : control.LTI
        Continuous, strictly proper plant.
    delays : float or sequence
        Delay (s) per input.
    fs : float
        Sample rate (Hz).

    Returns
    -------
    control.StateSpace
        ``dt = 1/fs``; its states are the plant's then the delay lines'.

    Examples
    --------
    >>> import control
    >>> Gz = delayed_discrete(control.tf([100.0], [1.0, 100.0]), 0.003, 1024.0)
    >>> Gz.nstates, round(float(Gz.dcgain()), 9)
    (5, 1.0)
    """
    P = control.ss(G)
    if np.any(P.D != 0):
        raise ParameterError("plant", "must be strictly proper (an actuator has no direct feedthrough)")
    dz = delayed_zoh(P.A, P.B, delays, fs)
    return control.ss(dz.Ad, dz.Bd, dz.output(P.C), np.zeros((P.noutputs, P.ninputs)), 1.0 / fs,
                      inputs=list(P.input_labels), outputs=list(P.output_labels))


def delay_response(f_hz, delays) -> np.ndarray:
    """``e^{-j 2 pi f tau_j}``, shape ``(m, len(f))``: the delays' factor on each input column.

    Parameters
    ----------
    f_hz : array_like
        Frequencies (Hz).
    delays : sequence of float
        Delay (s) per input.

    Returns
    -------
    ndarray
        Complex, ``(m, len(f))``.

    Examples
    --------
    >>> round(float(np.angle(delay_response([100.0], [0.0025])[0, 0])), 6)    # -90 deg
    -1.570796
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    d = np.atleast_1d(np.asarray(delays, dtype=float))
    return np.exp(-2j * np.pi * d[:, None] * f[None, :])


def pade(tau: float, order: int) -> control.TransferFunction:
    """The ``order``-th Pade approximant of ``e^{-s tau}`` (numerator and denominator of ``order``).

    Parameters
    ----------
    tau : float
        Delay (s), >= 0.
    order : int
        1-10.

    Returns
    -------
    control.TransferFunction
        All-pass, unit DC gain (``1`` for ``tau = 0``).

    Examples
    --------
    >>> P = pade(0.003, 4)
    >>> round(float(abs(P(2j * np.pi * 50.0))), 12), round(float(P.dcgain()), 12)
    (1.0, 1.0)
    """
    if not (isinstance(order, int) and 1 <= order <= 10):
        raise ParameterError("order", f"must be an integer 1-10, got {order!r}")
    if tau == 0:
        return control.tf([1.0], [1.0])
    num, den = control.pade(float(tau), order)
    return control.tf(num, den)
