"""Substructure partitions of a reference structure (seed Ch. 3, Tables 7.1 and 8.3).

A reference structure ``M_t x'' + C_t x' + K_t x = -M_t i a_g`` is split into a
numerical part (``M_n, C_n, K_n``, integrated by the computer) and an
experimental part (``M_e, C_e, K_e``, the specimen behind the actuators), with
``M_t = M_n + M_e`` and so on (seed eq. (3.1)); ``i`` is the influence vector of
the ground motion (ones). One actuator drives each degree of freedom. Units
are the user's; the seed's are lb-s^2/in, lb-s/in, lb/in (masses given in kg
by Table 8.3 are converted with 1 lb-s^2/in = 175.127 kg).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
import scipy.linalg

from ..exceptions import ParameterError
from ..validation import RATE_LIMITS_HZ

__all__ = ["Partition", "PartitionFamily", "PartitionSpec", "TABLE_7_1", "TABLE_8_3_KG", "EQ_8_9_LB_PER_IN",
           "KG_PER_LB_S2_PER_IN", "rayleigh"]

#: 1 lb-s^2/in in kg (4.448222 N / 0.0254 m per s^2).
KG_PER_LB_S2_PER_IN = 4.4482216152605 / 0.0254
#: Table 7.1's experimental properties (lb-s^2/in, lb-s/in, lb/in).
TABLE_7_1 = {"Me": 8.55e-2, "Ce": 5.42, "Ke": 8.6e3}
#: Seed eq. (8.9): condensed static stiffness of the two-floor frame, lb/in.
EQ_8_9_LB_PER_IN = ((79.9e3, -49.7e3), (-49.7e3, 35.7e3))
#: Table 8.3 floor masses (kg), configurations 1-4.
TABLE_8_3_KG = {1: (8000.0, 8000.0), 2: (4000.0, 4000.0), 3: (4000.0, 2000.0), 4: (2000.0, 2000.0)}


def _matrix(name, value, n=None) -> np.ndarray:
    try:
        a = np.atleast_2d(np.asarray(value, dtype=float))
    except (TypeError, ValueError):
        raise ParameterError(name, f"must be a number or a square matrix, got {value!r}") from None
    if a.ndim != 2 or a.shape[0] != a.shape[1] or (n is not None and a.shape[0] != n):
        raise ParameterError(name, f"must be {n or 'a square'} x {n or ''} matrix, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ParameterError(name, "holds non-finite numbers")
    if not np.allclose(a, a.T, rtol=1e-12, atol=0):
        raise ParameterError(name, "must be symmetric")
    a = 0.5 * (a + a.T)
    a.setflags(write=False)
    return a


def rayleigh(M, K, ratios, modes=(0, 1)):
    """Rayleigh damping ``a0 M + a1 K`` with the given ratios in two modes (0-based).

    For one degree of freedom, stiffness-and-mass proportional damping is not
    unique: ``C = 2 zeta sqrt(K M)`` is returned.

    Parameters
    ----------
    M, K : array_like
        Mass (lb-s^2/in) and stiffness (lb/in) matrices, ``n x n`` (scalars for one DOF).
    ratios : sequence of float
        Damping ratios of the two modes (one value suffices for one DOF).
    modes : tuple of int
        The two modes (0-based, in order of increasing frequency) given ``ratios``.

    Returns
    -------
    ndarray
        The damping matrix ``C`` (lb-s/in), ``n x n``.

    Examples
    --------
    The frame of seed Sec. 8.3 (eq. (8.9) stiffness, 7.5% / 1% in its own modes):

    >>> import numpy as np
    >>> M = np.diag([0.18, 0.16])
    >>> np.round(rayleigh(M, EQ_8_9_LB_PER_IN, (0.075, 0.01)), 3)
    array([[3.21 , 0.43 ],
           [0.43 , 3.159]])
    >>> rayleigh(2.0, 800.0, (0.05,))                # one DOF: 2 (0.05) sqrt(800 x 2)
    array([[4.]])
    """
    M, K = np.atleast_2d(M), np.atleast_2d(K)
    w = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True))
    if M.shape[0] == 1:
        return 2 * ratios[0] * np.sqrt(K * M)
    i, j = modes
    A = 0.5 * np.array([[1 / w[i], w[i]], [1 / w[j], w[j]]])
    a0, a1 = np.linalg.solve(A, np.asarray(ratios, dtype=float))
    return a0 * M + a1 * K


@dataclass(frozen=True)
class Partition:
    """Numerical and experimental parts of a reference structure (``n`` degrees of freedom).

    Attributes
    ----------
    Mn, Cn, Kn, Me, Ce, Ke : ndarray
        ``n x n`` symmetric matrices (scalars are accepted for one DOF).
    label : str
        A name for reports (e.g. "Table 7.1 at 25 Hz").

    Examples
    --------
    >>> p = Partition.table_7_1(25.0)
    >>> round(float(p.Mt[0, 0]), 4), round(p.frequencies_hz[0], 6), round(p.damping_ratios[0], 6)
    (0.352, 25.0, 0.02)
    >>> [round(f, 2) for f in Partition.table_8_3(1).frequencies_hz]    # seed Table 8.4
    [1.38, 7.93]
    """

    Mn: np.ndarray
    Cn: np.ndarray
    Kn: np.ndarray
    Me: np.ndarray
    Ce: np.ndarray
    Ke: np.ndarray
    label: str = ""
    _n: int = field(default=0, repr=False, compare=False)

    def __post_init__(self):
        n = _matrix("Mn", self.Mn).shape[0]
        for name in ("Mn", "Cn", "Kn", "Me", "Ce", "Ke"):
            object.__setattr__(self, name, _matrix(name, getattr(self, name), n))
        object.__setattr__(self, "_n", n)
        if np.min(np.linalg.eigvalsh(self.Mn)) <= 0:
            raise ParameterError("Mn", "the numerical mass must be positive definite")
        for name in ("Me", "Kn", "Ke"):
            if np.min(np.linalg.eigvalsh(getattr(self, name))) < -1e-12 * max(1.0, np.abs(getattr(self, name)).max()):
                raise ParameterError(name, "must be positive semi-definite")
        if np.min(np.linalg.eigvalsh(self.Kt)) <= 0:
            raise ParameterError("Kn", "the reference stiffness Kn + Ke must be positive definite")

    @property
    def dofs(self) -> int:
        return self._n

    @property
    def Mt(self) -> np.ndarray:
        return self.Mn + self.Me

    @property
    def Ct(self) -> np.ndarray:
        return self.Cn + self.Ce

    @property
    def Kt(self) -> np.ndarray:
        return self.Kn + self.Ke

    @property
    def frequencies_hz(self) -> list[float]:
        """Undamped natural frequencies of the reference structure."""
        w2 = scipy.linalg.eigh(self.Kt, self.Mt, eigvals_only=True)
        return [float(math.sqrt(x) / (2 * math.pi)) for x in w2]

    @property
    def damping_ratios(self) -> list[float]:
        """Modal damping ratios of the reference structure (classical damping assumed)."""
        w2, V = scipy.linalg.eigh(self.Kt, self.Mt)
        c = np.diag(V.T @ self.Ct @ V)
        return [float(ci / (2 * math.sqrt(wi))) for ci, wi in zip(c, w2)]

    @classmethod
    def sdof(cls, Mn, Cn, Kn, Me, Ce, Ke, label: str = "") -> "Partition":
        """A single-degree-of-freedom partition from six numbers."""
        return cls(Mn, Cn, Kn, Me, Ce, Ke, label=label)

    @classmethod
    def table_7_1(cls, frequency_hz: float, *, Me: float = TABLE_7_1["Me"], Ke: float = TABLE_7_1["Ke"],
                  Ce: float = TABLE_7_1["Ce"], stiffness_ratio: float = 0.01, damping_ratio: float = 0.02,
                  subtract_experimental: bool = True) -> "Partition":
        """The seed's worst-case test matrix (Table 7.1) at a reference frequency.

        ``K_n = 0.01 K_e``, ``K_t = K_e + K_n``, ``M_t = K_t / w^2``,
        ``C_t = 2 (0.02) sqrt(M_t K_t)``; ``M_n = M_t - M_e`` and
        ``C_n = C_t - C_e`` (``subtract_experimental=False`` gives the seed's
        "light dashed" variant of Fig. 7.11 with ``M_n = M_t``, ``C_n = C_t``).
        Above 10.2 Hz ``C_n < 0``: the numerical part alone is then unstable,
        which the analyses handle.
        """
        f = _positive("frequency_hz", frequency_hz)
        if not RATE_LIMITS_HZ[0] <= f <= RATE_LIMITS_HZ[1]:      # (2 pi f)^2 must neither under- nor overflow
            raise ParameterError("frequency_hz", f"must be within {RATE_LIMITS_HZ[0]:g} - {RATE_LIMITS_HZ[1]:g} Hz, "
                                                 f"got {f:g}")
        Kn = stiffness_ratio * Ke
        Kt = Ke + Kn
        Mt = Kt / (2 * math.pi * f) ** 2
        Ct = 2 * damping_ratio * math.sqrt(Mt * Kt)
        Mn, Cn = (Mt - Me, Ct - Ce) if subtract_experimental else (Mt, Ct)
        if Mn <= 0:
            raise ParameterError("frequency_hz", f"at {f:g} Hz the reference mass M_t = {Mt:.4g} "
                                                 f"is below the specimen mass M_e = {Me:.4g}")
        return cls(Mn, Cn, Kn, Me, Ce, Ke, label=f"Table 7.1 at {f:g} Hz")

    @classmethod
    def two_floor(cls, m1_kg: float, m2_kg: float, *, Ks=EQ_8_9_LB_PER_IN,
                  frame_mass=(0.18, 0.16), frame_damping=(0.075, 0.01),
                  damping_ratio: float = 0.02, stiffness_ratio: float = 0.01) -> "Partition":
        """Seed Sec. 8.3: the two-floor frame partition for floor masses in kg (Table 8.3).

        Reference: masses ``m1, m2`` (kg, converted), stiffness ``(1 + 0.01) K_s``
        with ``K_s`` of eq. (8.9), Rayleigh damping 2% in both modes. The frame
        (experimental): ``K_s``, masses 0.18 / 0.16 lb-s^2/in and Rayleigh
        damping 7.5% / 1% in its own modes; its mass and damping are subtracted
        from the numerical part; the numerical stiffness is ``0.01 K_s``. With
        this reading Table 8.4's modes are reproduced to 0.5%.
        """
        m = np.array([_positive("m1_kg", m1_kg), _positive("m2_kg", m2_kg)]) / KG_PER_LB_S2_PER_IN
        Ke = np.asarray(Ks, dtype=float)
        Kn = stiffness_ratio * Ke
        Mt = np.diag(m)
        Kt = Ke + Kn
        Ct = rayleigh(Mt, Kt, (damping_ratio, damping_ratio))
        Me = np.diag(np.asarray(frame_mass, dtype=float))
        Ce = rayleigh(Me, Ke, frame_damping)
        return cls(Mt - Me, Ct - Ce, Kn, Me, Ce, Ke,
                   label=f"two-floor frame, {m1_kg:g} / {m2_kg:g} kg")

    @classmethod
    def table_8_3(cls, config: int) -> "Partition":
        """Configurations 1-4 of seed Table 8.3."""
        if config not in TABLE_8_3_KG:
            raise ParameterError("config", f"must be 1, 2, 3 or 4 (Table 8.3), got {config!r}")
        p = cls.two_floor(*TABLE_8_3_KG[config])
        object.__setattr__(p, "label", f"Table 8.3 configuration {config}")
        return p


def _positive(name, value):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real) or not math.isfinite(value) \
            or value <= 0:
        raise ParameterError(name, f"must be a positive number, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class PartitionSpec:
    """What a partition file asks for (returned by :func:`rths_design.io.read_partition`).

    Attributes
    ----------
    path : str
        The file read.
    family : str
        ``"table_7_1"``, ``"two_floor"`` or ``"explicit"``.
    parameter : str
        The swept quantity with its unit ("reference frequency (Hz)", "mass per floor (kg)").
    member : callable or None
        ``value -> Partition`` for the family (None for an explicit partition).
    sweep : ndarray
        Values of the stability-limit search (may be empty).
    shown : tuple of (str, Partition)
        Partitions to report in detail.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from rths_design.io import read_partition
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "t71.toml"
    >>> _ = p.write_text('[partition]\\nfamily = "table_7_1"\\nsweep = {start = 1, stop = 3, step = 1}\\n')
    >>> spec = read_partition(p)
    >>> spec.family, spec.parameter, spec.sweep.tolist()
    ('table_7_1', 'reference frequency (Hz)', [1.0, 2.0, 3.0])
    >>> round(spec.member(2.0).frequencies_hz[0], 6), spec.shown[0][0]
    (2.0, 'Table 7.1 at 1 Hz')
    """

    path: str
    family: str
    parameter: str
    member: "Callable[[float], Partition] | None"
    sweep: np.ndarray
    shown: tuple
    fs: float | None = None


class PartitionFamily:
    """``value -> Partition`` for a named family with fixed options (picklable, for executors).

    Parameters
    ----------
    name : {"table_7_1", "two_floor"}
        ``"table_7_1"``: :meth:`Partition.table_7_1` at a reference frequency (Hz);
        ``"two_floor"``: :meth:`Partition.two_floor` with the same mass (kg) on both floors.
    options : dict, optional
        Keyword arguments of that constructor held fixed (e.g. ``{"stiffness_ratio": 0.02}``).

    Examples
    --------
    >>> fam = PartitionFamily("two_floor", {})
    >>> fam(2000.0).dofs, fam.parameter
    (2, 'mass per floor (kg)')
    """

    PARAMETERS = {"table_7_1": "reference frequency (Hz)", "two_floor": "mass per floor (kg)"}

    def __init__(self, name: str, options: dict | None = None):
        if name not in self.PARAMETERS:
            raise ParameterError("family", f"must be one of {sorted(self.PARAMETERS)}, got {name!r}")
        self.name, self.options = name, dict(options or {})
        self.parameter = self.PARAMETERS[name]

    def __call__(self, value: float) -> Partition:
        if self.name == "table_7_1":
            return Partition.table_7_1(value, **self.options)
        return Partition.two_floor(value, value, **self.options)

    def __repr__(self) -> str:
        return f"PartitionFamily({self.name!r}, {self.options!r})"
