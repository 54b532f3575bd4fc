"""Ground motions as the simulator takes them: a uniformly sampled ``a_g`` in in/s^2.

The readers (the bundled 1940 El Centro NS record, PEER NGA ``.AT2`` and
two-column CSV files) are in :mod:`rths_design.io.ground_motion`.
Accelerations are kept in in/s^2 (the seed's units; 1 g = 386.089 in/s^2).
:meth:`GroundMotion.resample` interpolates linearly to the loop rate and
:meth:`GroundMotion.scaled` multiplies by an intensity factor (the seed scales
El Centro by 0.02-3, Sec. 7.3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..exceptions import ParameterError
from ..validation import check_rate

__all__ = ["GroundMotion", "G_IN_S2"]

#: Standard gravity in in/s^2.
G_IN_S2 = 386.08858267716535


@dataclass(frozen=True)
class GroundMotion:
    """A uniformly sampled ground acceleration ``a_g`` (in/s^2).

    Parameters
    ----------
    t : ndarray
        Time (s), uniformly sampled, starting at 0.
    a_g : ndarray
        Ground acceleration (in/s^2), same length as ``t``.
    name : str
        A name for reports (the scaling factor is appended by :meth:`scaled`).

    Examples
    --------
    A short pulse, scaled and resampled:

    >>> import numpy as np
    >>> g = GroundMotion(np.arange(3) * 0.01, np.array([0.0, 386.0, -193.0]), "pulse")
    >>> g.dt, g.pga, g.scaled(2).name, g.scaled(2).pga
    (0.01, 386.0, 'pulse x 2', 772.0)
    >>> np.round(g.resample(200.0).a_g, 1).tolist()                  # linear interpolation
    [0.0, 193.0, 386.0, 96.5, -193.0]

    The first second of El Centro at a tenth of its intensity (seed Sec. 7.3), at 1024 Hz:

    >>> from rths_design.io import el_centro
    >>> gm = el_centro()
    >>> quake = GroundMotion(gm.t[:51], gm.a_g[:51], gm.name).scaled(0.1)
    >>> quake.name, round(quake.pga, 3), quake.resample(1024.0).t.size
    ('El Centro 1940 NS x 0.1', 3.153, 1025)
    >>> float(quake.resample(1024.0, duration=1.5).a_g[-1])           # zero after the record's end
    0.0
    """

    t: np.ndarray
    a_g: np.ndarray
    name: str = ""

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0])

    @property
    def pga(self) -> float:
        """Peak ground acceleration (in/s^2)."""
        return float(np.max(np.abs(self.a_g)))

    def scaled(self, factor: float) -> "GroundMotion":
        if isinstance(factor, bool) or not isinstance(factor, (int, float)) or not math.isfinite(factor):
            raise ParameterError("factor", f"must be a finite number, got {factor!r}")
        return GroundMotion(self.t, self.a_g * float(factor), f"{self.name} x {factor:g}")

    def resample(self, fs: float, duration: float | None = None) -> "GroundMotion":
        """Linear interpolation to ``fs`` (Hz); zero after the record's end up to ``duration``."""
        fs = check_rate(fs)
        end = self.t[-1] if duration is None else float(duration)
        t = np.arange(int(math.floor(end * fs + 1e-9)) + 1) / fs
        a = np.interp(t, self.t, self.a_g, right=0.0)
        return GroundMotion(t, a, self.name)
