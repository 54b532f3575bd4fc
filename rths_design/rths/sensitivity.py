"""Sensitivity of an SDOF hybrid system to amplitude and delay errors (seed Ch. 3).

With ``x_m = Delta (x - delta_t x')`` (eq. (3.3), small ``delta_t`` at the
fundamental frequency ``w``), the hybrid equation of motion becomes the
linearized system of eq. (3.4), whose damping holds the artificial term
``Delta delta_t (M_e w^2 - K_e)``. With the mass and stiffness ratios
``alpha = M_e/M_n`` and ``beta = K_e/K_n`` that term is
``(alpha - beta)/(1 + alpha) K_n`` per unit ``Delta delta_t`` (eq. (3.5)), and
the delay that cancels all damping, for ``Delta = 1``, is
``delta_t_max = C_t / (K_e - M_e w^2)`` (Sec. 7.1, Fig. 7.3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..exceptions import ParameterError
from .partition import Partition

__all__ = ["LinearizedHybrid", "linearized_hybrid", "max_allowable_delay", "ratios"]


def _scalar(p: Partition) -> dict:
    if p.dofs != 1:
        raise ParameterError("partition", "the Ch. 3 sensitivity formulas are for one degree of freedom")
    return {k: float(getattr(p, k)[0, 0]) for k in ("Mn", "Cn", "Kn", "Me", "Ce", "Ke", "Mt", "Ct", "Kt")}


@dataclass(frozen=True)
class LinearizedHybrid:
    """Coefficients of seed eq. (3.4): ``m x'' + c x' + k x = -M_t a_g``.

    Attributes
    ----------
    mass, damping, stiffness : float
        ``M_n + D M_e - D dt C_e``, ``C_n + D C_e + D dt (M_e w^2 - K_e)``, ``K_n + D K_e``.
    artificial_damping : float
        ``D dt (M_e w^2 - K_e)``.
    frequency_hz, damping_ratio : float
        Of the linearized system (``damping_ratio < 0``: unstable).

    Examples
    --------
    >>> h = linearized_hybrid(Partition.table_7_1(1.0), 1.0, 5e-3)     # 5 ms, below delta_t_max
    >>> h.stable, round(h.artificial_damping, 2), round(h.damping_ratio, 4)
    (True, -42.98, 0.0045)
    """

    mass: float
    damping: float
    stiffness: float
    artificial_damping: float
    frequency_hz: float
    damping_ratio: float

    @property
    def stable(self) -> bool:
        return self.mass > 0 and self.damping > 0 and self.stiffness > 0


def linearized_hybrid(p: Partition, amplitude: float = 1.0, delay_s: float = 0.0) -> LinearizedHybrid:
    """Seed eq. (3.4) for amplitude error ``Delta`` and delay ``delta_t`` at the reference frequency.

    Parameters
    ----------
    p : Partition
        A single-degree-of-freedom partition (lb-s^2/in, lb-s/in, lb/in).
    amplitude : float
        ``Delta``, the ratio of measured to desired displacement (1: no amplitude error).
    delay_s : float
        ``delta_t``, the tracking delay (s), taken small at the reference frequency ``w``.

    Returns
    -------
    LinearizedHybrid
        Mass, damping and stiffness of the linearized system, its artificial damping, natural
        frequency (Hz) and damping ratio.

    Raises
    ------
    ParameterError
        If the partition has more than one degree of freedom.

    Examples
    --------
    >>> p = Partition.table_7_1(1.0)
    >>> h = linearized_hybrid(p, 1.0, 12.5e-3)        # the inner loop's 12.5 ms alone
    >>> h.stable, round(h.damping_ratio, 3)
    (False, -0.019)
    """
    v = _scalar(p)
    w2 = v["Kt"] / v["Mt"]
    D, dt = float(amplitude), float(delay_s)
    art = D * dt * (v["Me"] * w2 - v["Ke"])
    m = v["Mn"] + D * v["Me"] - D * dt * v["Ce"]
    c = v["Cn"] + D * v["Ce"] + art
    k = v["Kn"] + D * v["Ke"]
    f = math.sqrt(k / m) / (2 * math.pi) if k > 0 and m > 0 else float("nan")
    zeta = c / (2 * math.sqrt(k * m)) if k > 0 and m > 0 else float("nan")
    return LinearizedHybrid(mass=m, damping=c, stiffness=k, artificial_damping=art, frequency_hz=f,
                            damping_ratio=zeta)


def max_allowable_delay(p: Partition) -> float:
    """``delta_t_max = C_t / (K_e - M_e w^2)`` in seconds (seed Sec. 7.1, Fig. 7.3); inf if none.

    Parameters
    ----------
    p : Partition
        A single-degree-of-freedom partition; ``w`` is its reference frequency.

    Returns
    -------
    float
        The delay (s) at which the artificial damping of eq. (3.4) cancels ``C_t`` for
        ``Delta = 1``; ``inf`` when ``K_e <= M_e w^2`` (a delay then adds damping).

    Examples
    --------
    >>> round(max_allowable_delay(Partition.table_7_1(1.0)) * 1e3, 2)     # ms, seed: about 6.4
    6.43
    >>> round(max_allowable_delay(Partition.table_7_1(25.0)) * 1e3, 3)    # seed: 0.34
    0.341
    """
    v = _scalar(p)
    w2 = v["Kt"] / v["Mt"]
    den = v["Ke"] - v["Me"] * w2
    return v["Ct"] / den if den > 0 else float("inf")


def ratios(p: Partition) -> tuple[float, float, float]:
    """``(alpha, beta, (alpha - beta)/(1 + alpha) K_n)`` of seed eq. (3.5).

    Parameters
    ----------
    p : Partition
        A single-degree-of-freedom partition with ``K_n > 0``.

    Returns
    -------
    alpha, beta : float
        ``M_e / M_n`` and ``K_e / K_n``.
    damping_per_delay : float
        ``(alpha - beta)/(1 + alpha) K_n`` (lb/in): the artificial damping (lb-s/in) per unit
        ``Delta delta_t`` (s); negative (delay removes damping) when ``beta > alpha``.

    Raises
    ------
    ParameterError
        If the partition has more than one degree of freedom or ``K_n = 0``.

    Examples
    --------
    Table 7.1 holds ``K_n = 0.01 K_e`` (``beta = 100``) and a light specimen:

    >>> a, b, c = ratios(Partition.table_7_1(1.0))
    >>> round(a, 6), b, round(c, 1)
    (0.000389, 100.0, -8596.6)
    """
    v = _scalar(p)
    if v["Kn"] == 0:
        raise ParameterError("partition", "K_n = 0 is the singular case of eq. (3.5) (beta -> inf)")
    a, b = v["Me"] / v["Mn"], v["Ke"] / v["Kn"]
    return a, b, (a - b) / (1 + a) * v["Kn"]
