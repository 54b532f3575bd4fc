"""Validation of values entering the library: sampling rates and linear systems.

One place for the checks that every stage repeats where its inputs enter (the
python-control ``_ssmatrix`` / scipy ``abcd_normalize`` habit): a value is
checked once, copied, and a failure is a :class:`~rths_design.exceptions.ParameterError`
naming the argument and what is wrong.
"""

from __future__ import annotations

import math

import control
import numpy as np

from .exceptions import ParameterError

__all__ = ["check_rate", "as_statespace", "RATE_LIMITS_HZ"]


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
