"""Non-parametric multiplicative uncertainty (seed eqs. (4.7)-(4.8), Figs. 4.11-4.12).

``G_R = G_nom (1 + Delta B)`` with a weight ``B(s)`` and any stable ``Delta``
with ``||Delta||_inf <= 1``; the bounds of eq. (4.8) are ``G_nom (1 +/- B)``.

:func:`makeweight` builds ``B`` from its DC gain, the frequency where its
magnitude crosses 1 and its high-frequency gain (MATLAB: makeweight), as a
first-order weight or the ``n``-th power of a first-order section with the
``n``-th roots of the gains (so the three gains hold exactly for every
order). :func:`random_realizations` draws seeded realizations
``G_nom (1 + delta A(s) B)`` with a real ``|delta| <= 1`` and a first-order
all-pass ``A`` of random corner frequency, so ``||Delta||_inf = |delta| <= 1``
and every realization is stable when ``G_nom`` and ``B`` are.
"""

from __future__ import annotations

import math

import control
import numpy as np

from ..exceptions import ParameterError
from ..lti import frequency_response

__all__ = ["makeweight", "multiplicative_bounds", "random_realizations"]


def _pos(name, v):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise ParameterError(name, f"must be a positive number, got {v!r}")
    return float(v)


def makeweight(dc: float, crossover_hz: float, hf: float, order: int = 1) -> control.TransferFunction:
    """``B(s)`` with ``|B(0)| = dc``, ``|B(j 2 pi f_c)| = 1``, ``|B(inf)| = hf``.

    Needs ``dc < 1 < hf`` (uncertainty growing with frequency) or ``dc > 1 > hf``.

    Parameters
    ----------
    dc : float
        ``|B(0)|``, the relative uncertainty at low frequency (0.01: 1%).
    crossover_hz : float
        Frequency (Hz) at which ``|B|`` crosses 1 (100% uncertainty).
    hf : float
        ``|B(j inf)|``, the high-frequency gain.
    order : int
        Number of first-order sections (1-8); each carries the ``order``-th roots of the gains.

    Returns
    -------
    control.TransferFunction
        The stable, minimum-phase weight ``B(s)`` of eq. (4.7).

    Examples
    --------
    Seed Sec. 4.2's example:

    >>> B = makeweight(0.01, 100.0, 1.5)
    >>> import numpy as np
    >>> [round(abs(complex(B(x))), 4) for x in (0.0, 2j * np.pi * 100, 1e9j)]
    [0.01, 1.0, 1.5]
    >>> B2 = makeweight(0.1, 50.0, 2.0, order=2)
    >>> [round(abs(complex(B2(x))), 6) for x in (0.0, 2j * np.pi * 50, 1e9j)], len(B2.poles())
    ([0.1, 1.0, 2.0], 2)
    """
    dc, hf, fc = _pos("dc", dc), _pos("hf", hf), _pos("crossover_hz", crossover_hz)
    if not ((dc < 1 < hf) or (dc > 1 > hf)):
        raise ParameterError("dc", f"the weight must cross 1: need dc < 1 < hf or dc > 1 > hf, "
                                   f"got dc = {dc}, hf = {hf}")
    if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 8:
        raise ParameterError("order", f"must be an integer 1-8, got {order!r}")
    g0, ginf = dc ** (1.0 / order), hf ** (1.0 / order)
    wc = 2 * math.pi * fc
    a = wc * math.sqrt((ginf ** 2 - 1) / (1 - g0 ** 2))
    section = control.tf([ginf, g0 * a], [1.0, a])
    B = section
    for _ in range(order - 1):
        B = B * section
    return B


def multiplicative_bounds(G, B, f_hz) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(G_nom, G_nom (1 + B), G_nom (1 - B))`` responses at ``f_hz`` (SISO), eq. (4.8).

    ``B`` enters as a complex response, so ``|G_nom (1 + B)|`` is not ``|G_nom| (1 + |B|)``
    where the phase of ``B`` is not zero (below: 1.83 rather than 2 times ``|G_nom|`` at
    the crossover of ``B``).

    Parameters
    ----------
    G : LTI
        Nominal SISO plant ``x_c -> x_m``.
    B : LTI
        Multiplicative weight (e.g. from :func:`makeweight`).
    f_hz : array_like
        Frequencies (Hz).

    Returns
    -------
    nominal, upper, lower : ndarray
        Complex responses ``G_nom``, ``G_nom (1 + B)`` and ``G_nom (1 - B)``, one per frequency.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> g, up, lo = multiplicative_bounds(G, makeweight(0.01, 100.0, 1.5), [1.0, 100.0])
    >>> np.abs(g).round(4).tolist(), np.abs(up).round(4).tolist(), np.abs(lo).round(4).tolist()
    ([0.9159, 0.0385], [0.9252, 0.0704], [0.9067, 0.0312])
    """
    g = frequency_response(G, f_hz)[0, 0]
    b = frequency_response(B, f_hz)[0, 0]
    return g, g * (1 + b), g * (1 - b)


def random_realizations(G, B, count: int, *, seed: int = 0, corner_hz=(1.0, 1000.0)) -> list:
    """Seeded stable realizations ``G (1 + delta A B)``, ``|delta| <= 1``, ``A`` an all-pass.

    Returns python-control systems (for plotting and step responses; counts of
    a few dozen). ``corner_hz`` bounds the log-uniform all-pass corner.

    Parameters
    ----------
    G : LTI
        Stable nominal SISO plant.
    B : LTI
        Stable multiplicative weight (e.g. from :func:`makeweight`).
    count : int
        Number of realizations (1-10000).
    seed : int
        Seed of the draw of ``delta`` and the all-pass corners.
    corner_hz : tuple of float
        ``(low, high)`` range (Hz) of the log-uniform corner of the all-pass ``A``.

    Returns
    -------
    list of control.TransferFunction
        ``count`` stable realizations ``G (1 + delta A B)`` (Figs. 4.11-4.12).

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> rs = random_realizations(G, makeweight(0.01, 100.0, 1.5), 3, seed=0)
    >>> [bool(np.all(P.poles().real < 0)) for P in rs]
    [True, True, True]
    >>> [round(float(P.dcgain()), 4) for P in rs]             # G(0) = 0.9168, within 1%
    [0.9193, 0.9084, 0.9226]
    """
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= 10000:
        raise ParameterError("count", f"must be an integer 1-10000, got {count!r}")
    rng = np.random.default_rng(seed)
    lo, hi = (_pos("corner_hz", x) for x in corner_hz)
    out = []
    for _ in range(count):
        delta = rng.uniform(-1.0, 1.0)
        a = 2 * math.pi * math.exp(rng.uniform(math.log(lo), math.log(hi)))
        allpass = control.tf([-1.0, a], [1.0, a])
        out.append(control.tf(G) * (1 + delta * allpass * control.tf(B)))
    return out
