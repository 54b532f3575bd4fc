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

__all__ = ["Record", "MAX_RECORD_VALUE"]

#: Largest magnitude of a record's sample in its unit: squares and sums over a record stay
#: finite in double precision (the readers and the diagnosis refuse larger ones).
MAX_RECORD_VALUE = 1e100


@dataclass(frozen=True)
class Record:
    """A measured (or simulated) test record.

    Attributes
    ----------
    path : str
        Where the record came from: its file, or a label such as
        ``"<white-noise test of actuator 1>"`` for a synthetic one (used in messages).
    t : ndarray
        Time (s), uniformly spaced.
    columns : dict of str -> ndarray
        Every column but ``t``: ``x_c`` command and ``x_m`` measured displacement
        (in), optional ``f_m``; ``x_c1, x_c2, ..., x_m1, ...`` for several actuators.
    sample_rate : float, optional
        The rate (Hz) the reader found or was declared (else :attr:`fs` takes the first step).
    meta : dict
        What the reader read: rows, rate and where it came from, duration, the source and unit
        of every channel (:func:`rths_design.io.records.describe`).

    Examples
    --------
    Built from arrays (the readers of :mod:`rths_design.io.records` and
    :func:`~rths_design.identify.white_noise_test` return the same type):

    >>> import numpy as np
    >>> t = np.arange(4) / 1024
    >>> r = Record("<two actuators>", t, {"x_c1": np.ones(4), "x_c2": np.zeros(4),
    ...                                   "x_m1": np.ones(4), "x_m2": np.zeros(4)})
    >>> r.fs, r.actuators, r.commands().shape, r.measured()[:, 0].tolist()
    (1024.0, 2, (2, 4), [1.0, 0.0])
    """

    path: str
    t: np.ndarray
    columns: dict = field(default_factory=dict)
    sample_rate: float | None = None
    meta: dict = field(default_factory=dict)

    @property
    def fs(self) -> float:
        """Sample rate (Hz): the one the reader found or was told, else from the first step."""
        if self.sample_rate is not None:
            return float(self.sample_rate)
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
