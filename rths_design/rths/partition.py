"""Substructure partitions of a reference structure (seed Ch. 3, Table 7.1).

A single-degree-of-freedom reference structure ``M_t x'' + C_t x' + K_t x =
-M_t a_g`` is split into a numerical part (``M_n, C_n, K_n``, integrated by the
computer) and an experimental part (``M_e, C_e, K_e``, the specimen behind the
actuator), with ``M_t = M_n + M_e`` and so on (seed eq. 3.1). Units are the
user's; the seed's are lb-s^2/in, lb-s/in, lb/in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..exceptions import ParameterError

__all__ = ["SdofPartition", "TABLE_7_1"]


def _positive(name, value, *, zero_ok=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(name, f"must be a finite number, got {value!r}")
    if value < 0 or (value == 0 and not zero_ok):
        raise ParameterError(name, f"must be {'>= 0' if zero_ok else '> 0'}, got {value}")
    return float(value)


@dataclass(frozen=True)
class SdofPartition:
    """Numerical and experimental parts of an SDOF reference structure.

    Attributes
    ----------
    Mn, Cn, Kn : float
        Numerical mass, damping, stiffness.
    Me, Ce, Ke : float
        Experimental (specimen) mass, damping, stiffness.

    Examples
    --------
    >>> p = SdofPartition.table_7_1(25.0)
    >>> round(p.Mt, 4), round(p.frequency_hz, 6), round(p.damping_ratio, 6)
    (0.352, 25.0, 0.02)
    """

    Mn: float
    Cn: float
    Kn: float
    Me: float
    Ce: float
    Ke: float

    def __post_init__(self):
        for name in ("Mn", "Kn", "Me", "Ke"):
            _positive(name, getattr(self, name), zero_ok=name in ("Me", "Ke"))
        for name in ("Cn", "Ce"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ParameterError(name, f"must be a finite number, got {v!r}")

    @property
    def Mt(self) -> float:
        return self.Mn + self.Me

    @property
    def Ct(self) -> float:
        return self.Cn + self.Ce

    @property
    def Kt(self) -> float:
        return self.Kn + self.Ke

    @property
    def frequency_hz(self) -> float:
        """Natural frequency of the reference structure."""
        return math.sqrt(self.Kt / self.Mt) / (2 * math.pi)

    @property
    def damping_ratio(self) -> float:
        """Damping ratio of the reference structure."""
        return self.Ct / (2 * math.sqrt(self.Kt * self.Mt))

    @classmethod
    def table_7_1(cls, frequency_hz: float, *, Me: float = 8.55e-2, Ke: float = 8.6e3,
                  Ce: float = 5.42, stiffness_ratio: float = 0.01, damping_ratio: float = 0.02,
                  subtract_experimental: bool = True) -> "SdofPartition":
        """The seed's worst-case test matrix (Table 7.1) at a reference frequency.

        ``K_n = 0.01 K_e``, ``K_t = K_e + K_n``, ``M_t = K_t / w^2``,
        ``C_t = 2 (0.02) sqrt(M_t K_t)``; ``M_n = M_t - M_e`` and
        ``C_n = C_t - C_e`` (``subtract_experimental=False`` gives the seed's
        "light dashed" variant of Fig. 7.11 with ``M_n = M_t``, ``C_n = C_t``).
        """
        f = _positive("frequency_hz", frequency_hz)
        Kn = stiffness_ratio * Ke
        Kt = Ke + Kn
        Mt = Kt / (2 * math.pi * f) ** 2
        Ct = 2 * damping_ratio * math.sqrt(Mt * Kt)
        if subtract_experimental:
            Mn, Cn = Mt - Me, Ct - Ce
        else:
            Mn, Cn = Mt, Ct
        if Mn <= 0:
            raise ParameterError("frequency_hz", f"at {f:g} Hz the reference mass M_t = {Mt:.4g} "
                                                 f"is below the specimen mass M_e = {Me:.4g}")
        return cls(Mn=Mn, Cn=Cn, Kn=Kn, Me=Me, Ce=Ce, Ke=Ke)


#: Table 7.1's experimental properties (lb-s^2/in, lb-s/in, lb/in).
TABLE_7_1 = {"Me": 8.55e-2, "Ce": 5.42, "Ke": 8.6e3}
