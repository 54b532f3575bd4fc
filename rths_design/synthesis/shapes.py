"""The loop shapes of seed Sec. 6.2-6.3: the target loop ``Gd`` and the feedback filter ``Fs``.

- :func:`seed_target`: eq. (6.16) (and its diagonal form for several actuators);
- :func:`target_loop`: the same shape with every corner free (the robust design's knobs);
- :func:`butterworth`: the unity-gain Butterworth low-pass ``Fs`` (seed: 2nd order at 50 Hz);
- :func:`lowpass2`: a second-order low-pass with free damping (a knob of the robust design).
"""

from __future__ import annotations

import math

import control
import scipy.signal

from ..exceptions import ParameterError
from ..validation import check_rate

__all__ = ["seed_target", "target_loop", "butterworth", "lowpass2", "SEED_TARGET"]

#: Seed eq. (6.16): ``Gd = 2.39e5 / (s^2 + 628.32 s + 3.95e3)``.
SEED_TARGET = (2.39e5, (1.0, 628.32, 3.95e3))


def seed_target(bandwidth_hz: float | None = None, channels: int = 1) -> control.TransferFunction:
    """Target loop of seed eq. (6.16), optionally moved to another bandwidth.

    Eq. (6.16) is ``2.39e5 / (s^2 + 628.32 s + 3.95e3)``: a leaky integrator
    ``2 pi f_b / (s + 2 pi f_l)`` with ``f_l = 1.0 Hz`` times a pole at
    ``f_r = 100 Hz`` (``628.32 = 2 pi 100``), where ``f_b = 2.39e5 / (628.32 * 2 pi)
    = 60.5 Hz`` is the frequency at which the integrator alone has unit gain.
    **Decision**: ``bandwidth_hz`` sets ``f_b`` (the numerator) and keeps the
    two poles, so the shape (slopes, phase at crossover) is the seed's and only
    the loop gain moves. ``channels > 1`` gives eq. (6.16) on the diagonal (the form of eq. (8.5), whose printed numerator is
    2.37e5: pass its file, ``examples/target_eq8_5.toml``, for the seed's exact target).

    Parameters
    ----------
    bandwidth_hz : float or None
        ``f_b`` (Hz); None keeps eq. (6.16)'s numerator (``f_b = 60.5 Hz``).
    channels : int
        Number of actuators: ``channels x channels`` diagonal target.

    Returns
    -------
    control.TransferFunction
        ``Gd(s)``, continuous.

    Examples
    --------
    >>> Gd = seed_target()
    >>> round(float(Gd.dcgain()), 2)
    60.51
    >>> round(float(seed_target(30.0).dcgain()), 2)       # f_b / f_l with f_l = 1.0005 Hz
    29.98
    >>> Gd2 = seed_target(channels=2)                       # eq. (8.5)
    >>> (Gd2.noutputs, Gd2.ninputs), Gd2.num[0][1].tolist()
    ((2, 2), [0.0])
    """
    num, den = SEED_TARGET
    if bandwidth_hz is not None:
        f_b = check_rate(bandwidth_hz, "bandwidth_hz")
        num = 2 * math.pi * f_b * den[1]
    if not (isinstance(channels, int) and channels >= 1):
        raise ParameterError("channels", f"must be a positive integer, got {channels!r}")
    if channels == 1:
        return control.tf([num], list(den))
    nums = [[[num] if i == j else [0.0] for j in range(channels)] for i in range(channels)]
    dens = [[list(den) if i == j else [1.0] for j in range(channels)] for i in range(channels)]
    return control.tf(nums, dens)


def target_loop(bandwidth_hz: float, low_hz: float = 1.0, high_hz: float = 100.0,
                channels: int = 1) -> control.TransferFunction:
    """The eq. (6.16) shape with all three corners free: ``2 pi f_b (w_l + w_r) / ((s + w_l)(s + w_r))``.

    ``w_l = 2 pi low_hz`` is the leaky integrator's corner, ``w_r = 2 pi high_hz``
    the roll-off pole, and ``bandwidth_hz`` the unit-gain frequency of the
    integrator part (the :func:`seed_target` convention: eq. (6.16) is close to
    ``target_loop(60.5, 1.01, 99.0)``). The knobs of the robust design.

    Parameters
    ----------
    bandwidth_hz : float
        ``f_b`` (Hz), the unit-gain frequency of the integrator part.
    low_hz : float
        Corner of the leaky integrator (Hz).
    high_hz : float
        Roll-off pole (Hz).
    channels : int
        Number of actuators: ``channels x channels`` diagonal target.

    Returns
    -------
    control.TransferFunction
        ``Gd(s)``, continuous, with DC gain ``2 pi f_b (w_l + w_r) / (w_l w_r)``.

    Examples
    --------
    >>> Gd = target_loop(60.5, 1.0101, 98.99)
    >>> [round(float(c), 1) for c in Gd.den[0][0]]         # eq. (6.16): s^2 + 628.32 s + 3.95e3
    [1.0, 628.3, 3947.4]
    """
    f_b = check_rate(bandwidth_hz, "bandwidth_hz")
    wl = 2 * math.pi * check_rate(low_hz, "low_hz")
    wr = 2 * math.pi * check_rate(high_hz, "high_hz")
    if not (isinstance(channels, int) and channels >= 1):
        raise ParameterError("channels", f"must be a positive integer, got {channels!r}")
    num, den = 2 * math.pi * f_b * (wl + wr), [1.0, wl + wr, wl * wr]
    if channels == 1:
        return control.tf([num], den)
    nums = [[[num] if i == j else [0.0] for j in range(channels)] for i in range(channels)]
    dens = [[den if i == j else [1.0] for j in range(channels)] for i in range(channels)]
    return control.tf(nums, dens)


def lowpass2(cutoff_hz: float, damping: float, channels: int = 1) -> control.StateSpace:
    """Unity-gain second-order low-pass ``w^2 / (s^2 + 2 zeta w s + w^2)`` (``zeta = 1/sqrt 2``:
    the 2nd-order Butterworth).

    Parameters
    ----------
    cutoff_hz : float
        Natural frequency ``w / (2 pi)`` (Hz).
    damping : float
        Damping ratio ``zeta``, in ``(0, 5]``.
    channels : int
        Copies on the diagonal (one per actuator).

    Returns
    -------
    control.StateSpace
        The filter, ``2 * channels`` states.

    Examples
    --------
    >>> Fs = lowpass2(50.0, 2 ** -0.5)
    >>> round(abs(complex(Fs(2j * math.pi * 50.0))), 6)
    0.707107
    >>> round(abs(complex(lowpass2(50.0, 0.5)(2j * math.pi * 50.0))), 6)     # 1 / (2 zeta)
    1.0
    """
    wc = 2 * math.pi * check_rate(cutoff_hz, "filter_cutoff_hz")
    if not (isinstance(damping, (int, float)) and math.isfinite(damping) and 0 < damping <= 5):
        raise ParameterError("filter_damping", f"must be a number in (0, 5], got {damping!r}")
    one = control.ss(control.tf([wc * wc], [1.0, 2 * damping * wc, wc * wc]))
    return control.append(*([one] * channels)) if channels > 1 else one


def butterworth(cutoff_hz: float, order: int = 2, channels: int = 1) -> control.StateSpace:
    """Unity-gain analog Butterworth low-pass ``Fs`` (``channels`` copies on the diagonal).

    Parameters
    ----------
    cutoff_hz : float
        -3 dB frequency (Hz); seed Sec. 6.3 uses 50 Hz.
    order : int
        Filter order (1-8).
    channels : int
        Copies on the diagonal (one per actuator).

    Returns
    -------
    control.StateSpace
        The filter, ``order * channels`` states.

    Examples
    --------
    >>> Fs = butterworth(50.0)
    >>> round(float(Fs.dcgain()), 12), round(abs(complex(Fs(2j * math.pi * 50.0))), 6)
    (1.0, 0.707107)
    >>> F4 = butterworth(50.0, order=4)
    >>> F4.nstates, round(abs(complex(F4(2j * math.pi * 100.0))), 4)        # 1 / sqrt(1 + 2^8)
    (4, 0.0624)
    """
    wc = 2 * math.pi * check_rate(cutoff_hz, "filter_cutoff_hz")
    if not (isinstance(order, int) and 1 <= order <= 8):
        raise ParameterError("filter_order", f"must be an integer 1-8, got {order!r}")
    b, a = scipy.signal.butter(order, wc, analog=True)
    one = control.ss(control.tf(b, a))
    return control.append(*([one] * channels)) if channels > 1 else one
