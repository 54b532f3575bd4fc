"""Test records as every stage takes them: uniformly sampled channels of one test.

A :class:`Record` holds the time vector and named columns (docs/interfaces.md
section 3: ``x_c`` command, ``x_m`` measured displacement, optional ``f_m``;
``x_c1, x_c2, ..., x_m1, ...`` for several actuators). The readers and writers
of record files are in :mod:`rths_design.io.records`; the identification
routines that synthesize records return the same type.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Record"]


@dataclass(frozen=True)
class Record:
    """A measured (or simulated) test record.

    Attributes
    ----------
    path : str
    t : ndarray
        Time (s), uniformly spaced.
    columns : dict of str -> ndarray
        Every column but ``t``.
    """

    path: str
    t: np.ndarray
    columns: dict = field(default_factory=dict)

    @property
    def fs(self) -> float:
        """Sample rate (Hz)."""
        return 1.0 / float(self.t[1] - self.t[0])

    @property
    def actuators(self) -> int:
        """Number of actuators (``x_c`` or ``x_c1..x_cn``)."""
        if "x_c" in self.columns:
            return 1
        return sum(1 for k in self.columns if k.startswith("x_c") and k[3:].isdigit())

    def commands(self) -> np.ndarray:
        """``(n, N)`` array of the commands."""
        return self._stack("x_c")

    def measured(self) -> np.ndarray:
        """``(n, N)`` array of the measured displacements."""
        return self._stack("x_m")

    def _stack(self, prefix):
        if prefix in self.columns:
            return self.columns[prefix][None, :]
        n = self.actuators
        return np.vstack([self.columns[f"{prefix}{i + 1}"] for i in range(n)])
