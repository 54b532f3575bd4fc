"""Hysteretic story springs: bilinear and trilinear kinematic hardening (seed Sec. 9.3's beam models).

A multi-linear kinematic hardening spring is a parallel set (Iwan 1966) of
one elastic spring and elastic-perfectly-plastic elements: the element ``i``
of stiffness ``k_i`` yields at ``|f_i| = F_i``. A bilinear spring with initial
stiffness ``k0``, yield force ``Fy`` and post-yield ratio ``a`` is an elastic
``a k0`` plus one element ``(1 - a) k0`` yielding at ``(1 - a) Fy``; a
trilinear spring adds a second element. :class:`HystereticSpring` is
stepped with the displacement (it keeps the elements' plastic offsets).
"""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import ParameterError

__all__ = ["HystereticSpring"]


class HystereticSpring:
    """Multi-linear kinematic hardening spring: ``force(x)`` advances it to displacement ``x``.

    The force is ``k_elastic x`` plus, for each elastic-perfectly-plastic
    element ``i``, ``k_i (x - x_p,i)`` with its plastic offset ``x_p,i`` moved so
    that the element force stays within ``+/- F_i``. The constructors
    :meth:`bilinear` and :meth:`trilinear` take the usual story-spring
    parameters instead.

    Parameters
    ----------
    k_elastic : float
        Stiffness of the always-elastic spring (lb/in), ``>= 0``; the
        post-yield stiffness once every element has yielded.
    stiffnesses : array_like
        Stiffness ``k_i`` (lb/in) of each elastic-perfectly-plastic element, positive.
    yield_forces : array_like
        Yield force ``F_i`` (lbf) of each element, positive, one per stiffness.

    Raises
    ------
    ParameterError
        A negative or non-finite ``k_elastic``, or element stiffnesses and yield
        forces that are not positive, finite and one each.

    Examples
    --------
    >>> s = HystereticSpring.bilinear(k0=100.0, fy=10.0, ratio=0.1)
    >>> [round(s.force(x), 3) for x in (0.05, 0.2, 0.1)]      # elastic, yielded, unloading
    [5.0, 11.0, 1.0]

    The same spring from its elements, and a trilinear one (yield at 5 and 10 lbf):

    >>> s = HystereticSpring(10.0, [90.0], [9.0])
    >>> s.initial_stiffness, [round(s.force(x), 3) for x in (0.05, 0.2, 0.1)]
    (100.0, [5.0, 11.0, 1.0])
    >>> t = HystereticSpring.trilinear(k0=100.0, fy1=5.0, fy2=10.0)
    >>> [round(t.force(x), 3) for x in (0.05, 0.15, 0.3)]
    [5.0, 10.0, 10.3]
    """

    def __init__(self, k_elastic: float, stiffnesses, yield_forces):
        for name, v in (("k_elastic", k_elastic),):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ParameterError(name, f"must be a number >= 0, got {v!r}")
        k = np.asarray(stiffnesses, dtype=float)
        f = np.asarray(yield_forces, dtype=float)
        if k.shape != f.shape or k.ndim != 1 or np.any(k <= 0) or np.any(f <= 0) or not np.all(np.isfinite(k + f)):
            raise ParameterError("stiffnesses", "need positive element stiffnesses and yield forces, one each")
        self.ke, self.k, self.fy = float(k_elastic), k, f
        self.reset()

    @classmethod
    def bilinear(cls, k0: float, fy: float, ratio: float = 0.02) -> "HystereticSpring":
        """Initial stiffness ``k0`` (lb/in), yield force ``fy`` (lbf), post-yield stiffness ``ratio k0``.

        A :class:`ParameterError` unless ``0 <= ratio < 1``.
        """
        if not (0 <= ratio < 1):
            raise ParameterError("ratio", f"must be in [0, 1), got {ratio}")
        return cls(ratio * k0, [(1 - ratio) * k0], [(1 - ratio) * fy])

    @classmethod
    def trilinear(cls, k0: float, fy1: float, fy2: float, ratio1: float = 0.5,
                  ratio2: float = 0.02) -> "HystereticSpring":
        """Stiffness ``k0`` to ``fy1``, then ``ratio1 k0`` to ``fy2``, then ``ratio2 k0``.

        Stiffness in lb/in, forces in lbf; a :class:`ParameterError` unless
        ``0 <= ratio2 < ratio1 < 1`` and ``0 < fy1 < fy2``.
        """
        if not (0 <= ratio2 < ratio1 < 1) or not (0 < fy1 < fy2):
            raise ParameterError("ratio1", "need 0 <= ratio2 < ratio1 < 1 and 0 < fy1 < fy2")
        x1 = fy1 / k0
        x2 = x1 + (fy2 - fy1) / (ratio1 * k0)
        ka = (1 - ratio1) * k0                      # yields at x1
        kb = (ratio1 - ratio2) * k0                 # yields at x2
        return cls(ratio2 * k0, [ka, kb], [ka * x1, kb * x2])

    @property
    def initial_stiffness(self) -> float:
        """Stiffness before any element yields (lb/in): ``k_elastic + sum(k_i)``."""
        return self.ke + float(np.sum(self.k))

    def reset(self) -> None:
        """Back to the virgin state (every plastic offset zero)."""
        self.plastic = np.zeros_like(self.k)

    def force(self, x: float) -> float:
        """Advance to displacement ``x`` (in) and return the spring force (lbf).

        The spring keeps its plastic offsets, so successive calls trace the
        hysteresis loop; the path from the previous ``x`` is taken as monotonic
        (one return-mapping step per element).
        """
        x = float(x)
        trial = self.k * (x - self.plastic)
        over = np.abs(trial) > self.fy
        self.plastic = np.where(over, x - np.sign(trial) * self.fy / self.k, self.plastic)
        return self.ke * x + float(np.sum(self.k * (x - self.plastic)))
