"""Validation of values entering the library: sampling rates and linear systems.

One place for the checks that every stage repeats where its inputs enter (the
python-control ``_ssmatrix`` / scipy ``abcd_normalize`` habit): a value is
checked once, copied, and a failure is a :class:`~rths_design.exceptions.ParameterError`
naming the argument and what is wrong.

Rates against the plant (:func:`check_plant_rate`, the one check every command with a plant and
a rate calls): a rate in the wrong unit (``--fs 1.024`` for 1024 Hz, a time column in ms read as
seconds) is a valid positive number, and what follows from it (a "bandwidth" equal to the Nyquist
rate, a closed loop of zeros, a margin at ``nan`` Hz) is meaningless. **Decision** on "far":

- a loop rate or a record's rate below **twice** the plant's -3 dB bandwidth
  (:func:`plant_bandwidth_hz`) is refused: sampled that slowly the plant's band lies beyond the
  Nyquist rate, which no controller or record can use;
- a record's rate :data:`RECORD_RATE_RATIO_MAX` (1e4) times that bandwidth or more is refused
  too: a lab's DAQ often runs 2-50 times faster than the loop and the loop 20-100 times faster
  than the plant's band (eq. (6.17): 20.9 Hz at 1024 Hz), so ratios up to about 5000 are real
  records, and 1e4 or more is a time column in s read as ms (a 1024 Hz record read at 1.024 MHz
  is 49,000 times eq. (6.17)'s bandwidth). A loop rate has no such ceiling here (the stages
  bound the samples they make themselves).
"""

from __future__ import annotations

import math

import control
import numpy as np

from .exceptions import ParameterError
from .lti import frequency_response

__all__ = ["check_rate", "as_statespace", "RATE_LIMITS_HZ", "plant_bandwidth_hz", "check_plant_rate",
           "RECORD_RATE_RATIO_MAX"]


#: Rates and frequencies accepted anywhere (Hz): beyond them a loop's matrices lose every digit.
RATE_LIMITS_HZ = (1e-6, 1e9)


def check_rate(fs, name: str = "fs") -> float:
    """``fs`` as a positive finite float (Hz), or a :class:`ParameterError`.

    Parameters
    ----------
    fs : float
        A sampling rate or a frequency (Hz).
    name : str
        The argument's name, for the message.

    Returns
    -------
    float
        ``fs`` as a float.

    Raises
    ------
    ParameterError
        If ``fs`` is not a positive finite number (booleans are refused) within
        :data:`RATE_LIMITS_HZ`.

    Examples
    --------
    >>> check_rate(1024)
    1024.0
    >>> check_rate(-1.0, "fs")
    Traceback (most recent call last):
    ...
    rths_design.exceptions.ParameterError: fs: must be a positive sampling rate in Hz, got -1.0
    """
    if isinstance(fs, bool) or not isinstance(fs, (int, float, np.integer, np.floating)) \
            or not math.isfinite(fs) or fs <= 0:
        raise ParameterError(name, f"must be a positive sampling rate in Hz, got {fs!r}")
    if not RATE_LIMITS_HZ[0] <= fs <= RATE_LIMITS_HZ[1]:
        raise ParameterError(name, f"{float(fs):.6g} Hz is outside {RATE_LIMITS_HZ[0]:g} - {RATE_LIMITS_HZ[1]:g} Hz")
    return float(fs)


def as_statespace(G, name: str, *, square: bool = False) -> control.StateSpace:
    """``G`` as a continuous-time, finite ``StateSpace`` (a copy), or a clear error.

    Parameters
    ----------
    G : control.TransferFunction, control.StateSpace, float or ndarray
        The system; a number or an array is a static gain.
    name : str
        The argument's name, for the message.
    square : bool
        Also require as many inputs as outputs.

    Returns
    -------
    control.StateSpace
        A continuous-time realization with finite matrices.

    Raises
    ------
    ParameterError
        If ``G`` is not a continuous-time LTI system, has no realization, holds
        non-finite numbers, or is not square when ``square`` is set.

    Examples
    --------
    >>> import control
    >>> as_statespace(control.tf([1], [1, 1]), "G").nstates
    1
    >>> as_statespace(2.0, "gain").D.tolist()
    [[2.0]]
    """
    if isinstance(G, (int, float, np.ndarray)) and not isinstance(G, bool):
        G = control.ss([], [], [], np.atleast_2d(np.asarray(G, dtype=float)))
    if not isinstance(G, (control.TransferFunction, control.StateSpace)):
        raise ParameterError(name, f"expected a control.TransferFunction or StateSpace, "
                                   f"not {type(G).__name__}")
    if G.dt not in (0, None):
        raise ParameterError(name, f"must be continuous-time (dt = 0), got dt = {G.dt}")
    try:
        S = control.ss(G)
    except Exception as exc:  # python-control raises several types for improper systems
        raise ParameterError(name, f"has no state-space realization ({exc})") from None
    for label, M in (("A", S.A), ("B", S.B), ("C", S.C), ("D", S.D)):
        if not np.all(np.isfinite(M)):
            raise ParameterError(name, f"its {label} matrix holds non-finite numbers")
    if square and S.ninputs != S.noutputs:
        raise ParameterError(name, f"must be square, got {S.noutputs} outputs x {S.ninputs} inputs")
    return S


#: A record's rate this many times the plant's bandwidth or more is a unit slip (module docstring).
RECORD_RATE_RATIO_MAX = 1e4
#: Where :func:`plant_bandwidth_hz` looks for the -3 dB point (Hz), independent of any rate.
_BANDWIDTH_GRID_HZ = (1e-4, 1e8, 2400)


def plant_bandwidth_hz(G, entry: str = "widest") -> float | None:
    """The widest (or narrowest) -3 dB bandwidth of the diagonal entries of a plant (Hz), whatever the rate.

    For each diagonal entry, the lowest frequency where ``|G_ii(j 2 pi f)|`` falls below
    ``|G_ii(0)| / sqrt(2)``, found on a log grid from 1e-4 Hz to 1e8 Hz and refined by bisection
    to 1e-9 relative. (:func:`~rths_design.design.plant_features` reports the narrowest entry's on
    its own grid up to the Nyquist rate; here the grid does not depend on a rate, so a rate can
    be checked against it.)

    Parameters
    ----------
    G : control.TransferFunction or control.StateSpace
        Continuous plant (a model's rational part: delays do not change a magnitude).
    entry : {"widest", "narrowest"}
        Which diagonal entry's bandwidth (the same for one actuator).

    Returns
    -------
    float or None
        That entry's bandwidth; ``inf`` if an entry never falls 3 dB (a static gain); None
        if no diagonal entry has a finite non-zero DC gain (an integrator, a high-pass: no -3 dB
        bandwidth to compare a rate with).

    Examples
    --------
    >>> import control
    >>> round(plant_bandwidth_hz(control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])), 2)   # eq. (6.17)
    20.93
    >>> round(plant_bandwidth_hz(control.tf([1], [1 / (2 * math.pi), 1])), 6)     # a 1 Hz first-order lag
    1.0
    >>> plant_bandwidth_hz(control.tf([1], [1, 0])) is None                       # an integrator
    True
    """
    S = as_statespace(G, "plant")
    f = np.geomspace(*_BANDWIDTH_GRID_HZ)
    widest = None
    for i in range(min(S.ninputs, S.noutputs)):
        Gi = S[i, i]
        with np.errstate(all="ignore"):
            try:
                dc = abs(complex(frequency_response(Gi, [0.0])[0, 0, 0]))
            except (ArithmeticError, ValueError, np.linalg.LinAlgError):
                continue                                    # a pole at s = 0
        if not math.isfinite(dc) or dc == 0.0:
            continue
        level = dc / math.sqrt(2)
        below = np.flatnonzero(np.abs(frequency_response(Gi, f)[0, 0]) < level)
        if not below.size:
            bw = math.inf
        elif below[0] == 0:
            bw = float(f[0])
        else:
            lo, hi = math.log(f[below[0] - 1]), math.log(f[below[0]])
            while hi - lo > 1e-9:
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if abs(frequency_response(Gi, [math.exp(mid)])[0, 0, 0]) >= level else (lo, mid)
            bw = math.exp(hi)
        widest = bw if widest is None else (max if entry == "widest" else min)(widest, bw)
    return widest


def check_plant_rate(fs, plant, name: str = "fs", *, record: bool = False, source: str = "the plant") -> float:
    """``fs`` (Hz) checked against the plant's bandwidth: a rate in the wrong unit refused by name.

    The one check of the module docstring: refused below twice :func:`plant_bandwidth_hz` (the
    narrowest actuator's) and, for a record (``record=True``), at :data:`RECORD_RATE_RATIO_MAX`
    times the widest actuator's or more. A plant without a
    -3 dB bandwidth (an integrator, a static gain) bounds nothing.

    Parameters
    ----------
    fs : float
        A loop rate or a record's sample rate (Hz).
    plant : control.TransferFunction or control.StateSpace
        The continuous plant the rate is used with (a model's rational part).
    name : str
        What the rate is called in the message (``"--fs"``, a record's file).
    record : bool
        ``fs`` is a record's rate: also refuse the implausibly high ratio.
    source : str
        How the plant is called in the message (``"the plant"``, ``"the model"``).

    Returns
    -------
    float
        ``fs`` as a float (:func:`check_rate`).

    Raises
    ------
    ParameterError
        ``fs`` is not a rate (:func:`check_rate`), or is too far from the plant's bandwidth; the
        message names the likely slip.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17): 20.9 Hz
    >>> check_plant_rate(1024, G, "--fs")
    1024.0
    >>> try:
    ...     check_plant_rate(1.024, G, "--fs")
    ... except ParameterError as exc:
    ...     print(*str(exc).split("; "), sep="\\n")
    --fs: 1.024 Hz is below twice the plant's 20.9 Hz bandwidth (41.9 Hz)
    the rate is in Hz (1.024 kHz would be 1024)
    >>> check_plant_rate(51200, G, "r.csv", record=True)              # a fast DAQ: a real record
    51200.0
    >>> try:
    ...     check_plant_rate(1.024e6, G, "r.csv", record=True, source="the model")
    ... except ParameterError as exc:
    ...     print(*str(exc).split("; "), sep="\\n")
    r.csv: a sample rate of 1.024e+06 Hz is 48,921 times the model's 20.9 Hz bandwidth (at most 10,000 for a record)
    the rate is in Hz (a time column in seconds read as ms?)
    """
    fs = check_rate(fs, name)
    # too slow against the narrowest actuator's band, too fast against the widest one's: a MIMO
    # plant whose fast channel the loop rate does not resolve is a design question, not a slip
    bw = plant_bandwidth_hz(plant, "narrowest")
    if bw is None or not math.isfinite(bw):
        return fs
    what = "a sample rate of " if record else ""
    if fs < 2 * bw:
        hint = f"{fs:g} kHz would be {fs * 1e3:g}" if 2 * bw <= fs * 1e3 <= RATE_LIMITS_HZ[1] else "a rate in kHz?"
        hint += ", or a time column in ms read as seconds?" if record else ""
        raise ParameterError(name, f"{what}{fs:g} Hz is below twice {source}'s {bw:.3g} Hz bandwidth "
                                   f"({2 * bw:.3g} Hz); the rate is in Hz ({hint})")
    bw = plant_bandwidth_hz(plant, "widest") if record else bw
    if record and bw is not None and math.isfinite(bw) and fs >= RECORD_RATE_RATIO_MAX * bw:
        raise ParameterError(name, f"{what}{fs:g} Hz is {fs / bw:,.0f} times {source}'s {bw:.3g} Hz bandwidth "
                                   f"(at most {RECORD_RATE_RATIO_MAX:,.0f} for a record); the rate is in Hz "
                                   "(a time column in seconds read as ms?)")
    return fs
