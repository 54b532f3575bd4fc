"""Linear feed-forward delay compensators of seed Sec. 1.2, as exportable controllers.

Each is returned as the discrete two-input controller of interfaces.md
section 2 (``[x_d; x_m] -> x_c`` at ``fs``); these compensators act on the
desired displacement only, so the ``x_m`` column is zero ("only the
feed-forward portion of the model based compensator is evaluated", seed Sec.
6.3). ``continuous=True`` gives the continuous form where one exists.

- :func:`no_compensation`: ``x_c = x_d`` (the inner-loop PID alone).
- :func:`inverse_compensator`: eq. (1.7), Chen (2007),
  ``x_c[k] = alpha x_d[k] - (alpha - 1) x_d[k-1]``, ``alpha`` in samples.
- :func:`model_based_compensator`: eq. (1.10), Carrion & Spencer (2007), the
  plant's poles ``p_i`` inverted and rolled off at ``alpha p_i``; Tustin at ``fs``.
"""

from __future__ import annotations

import math

import control
import numpy as np

from ..exceptions import ParameterError
from ..signals import controller_signal_names
from ..validation import as_statespace, check_rate
from .discretize import tustin

__all__ = ["no_compensation", "inverse_compensator", "model_based_compensator",
           "model_based_filter"]


def _two_input(K1: control.StateSpace, dt) -> control.StateSpace:
    """``[x_d, x_m] -> x_c`` with ``K1`` on ``x_d`` and nothing on ``x_m``."""
    names = controller_signal_names(1)
    return control.ss(K1.A, np.hstack([K1.B, np.zeros_like(K1.B)]), K1.C,
                      np.hstack([K1.D, np.zeros_like(K1.D)]), dt, inputs=names[0], outputs=names[1])


def no_compensation(fs: float = 1024.0) -> control.StateSpace:
    """``x_c = x_d``: the plant runs open loop behind its inner-loop controller.

    Parameters
    ----------
    fs : float
        Loop rate (Hz).

    Returns
    -------
    control.StateSpace
        Static discrete controller ``[x_d; x_m] -> x_c`` with sample time ``1 / fs``.

    Examples
    --------
    >>> no_compensation().D.tolist()
    [[1.0, 0.0]]
    >>> K = no_compensation(2048.0)
    >>> K.dt, K.input_labels, K.output_labels
    (0.00048828125, ['x_d', 'x_m'], ['x_c'])
    """
    return _two_input(control.ss([], [], [], [[1.0]]), 1.0 / check_rate(fs))


def inverse_compensator(alpha: float, fs: float = 1024.0) -> control.StateSpace:
    """Seed eq. (1.7): ``G_inv(z) = (alpha z - (alpha - 1)) / z``; ``alpha`` = delay / step.

    Parameters
    ----------
    alpha : float
        The plant's delay in samples (``>= 0``; the delay in seconds times ``fs``).
    fs : float
        Loop rate (Hz).

    Returns
    -------
    control.StateSpace
        Discrete controller ``[x_d; x_m] -> x_c`` (one state, ``x_d[k-1]``; zero ``x_m`` column).

    Examples
    --------
    >>> K = inverse_compensator(15)
    >>> float(K.dcgain()[0, 0]), K.nstates
    (1.0, 1)
    >>> K.D.tolist(), K.C.tolist()               # x_c = 15 x_d[k] - 14 x_d[k-1]
    ([[15.0, 0.0]], [[-14.0]])
    """
    fs = check_rate(fs)
    if isinstance(alpha, bool) or not isinstance(alpha, (int, float)) or not math.isfinite(alpha) \
            or alpha < 0:
        raise ParameterError("alpha", f"must be a number of samples >= 0, got {alpha!r}")
    a = float(alpha)
    # state s[k] = x_d[k-1]: s[k+1] = x_d[k]; x_c = a x_d - (a - 1) s
    return _two_input(control.ss([[0.0]], [[1.0]], [[-(a - 1.0)]], [[a]], 1.0 / fs), 1.0 / fs)


def model_based_filter(G, alpha: float) -> control.TransferFunction:
    """Seed eq. (1.10) in continuous time: ``alpha^n prod(s - p_i) / prod(s - alpha p_i)``.

    ``G`` is the identified SISO plant; only its poles are used (eq. (1.9)
    assumes no zeros). Unity DC gain, as printed.

    Parameters
    ----------
    G : LTI
        Identified SISO plant ``x_c -> x_m``.
    alpha : float
        Roll-off factor, ``> 1``: the inverted poles are moved ``alpha`` times further out.

    Returns
    -------
    control.TransferFunction
        The continuous filter (high-frequency gain ``alpha^n``).

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> F = model_based_filter(G, 17)
    >>> round(float(F.dcgain()), 12), np.sort_complex(F.poles()).round(1)[:2].tolist()
    (1.0, [(-3127.9+0j), (-2886.8+0j)])
    >>> np.sort_complex(control.tf(G).poles()).round(1)[:2].tolist()          # 17 times closer
    [(-184+0j), (-169.8+0j)]
    """
    P = as_statespace(G, "G")
    if (P.ninputs, P.noutputs) != (1, 1):
        raise ParameterError("G", "must be SISO for the model-based compensator")
    if isinstance(alpha, bool) or not isinstance(alpha, (int, float)) or not math.isfinite(alpha) \
            or alpha <= 1:
        raise ParameterError("alpha", f"must be a number > 1 (seed eq. (1.10)), got {alpha!r}")
    p = np.linalg.eigvals(P.A)
    n = p.size
    num = np.real(np.poly(p)) * alpha ** n
    den = np.real(np.poly(alpha * p))
    return control.tf(num, den)


def model_based_compensator(G, alpha: float, fs: float = 1024.0, *,
                            continuous: bool = False) -> control.StateSpace:
    """Seed eq. (1.10) by Tustin at ``fs`` (seed Sec. 6.3), as a two-input controller.

    Parameters
    ----------
    G : LTI
        Identified SISO plant ``x_c -> x_m`` (only its poles are used).
    alpha : float
        Roll-off factor, ``> 1`` (seed Figs. 6.4 and 6.8 tune it: 16 and 17).
    fs : float
        Loop rate (Hz).
    continuous : bool
        Return the continuous controller (``dt = 0``) instead of the Tustin one.

    Returns
    -------
    control.StateSpace
        Controller ``[x_d; x_m] -> x_c`` (zero ``x_m`` column), discrete at ``fs`` unless
        ``continuous``.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = model_based_compensator(G, 17)
    >>> K.nstates, round(float(K.dcgain()[0, 0]), 6)
    (4, 1.0)
    >>> model_based_compensator(G, 17, continuous=True).dt
    0
    """
    fs = check_rate(fs)
    F = control.ss(model_based_filter(G, alpha))
    if continuous:
        return _two_input(F, 0)
    return _two_input(tustin(F, fs), 1.0 / fs)
