"""One interface for every outer-loop controller the simulator runs.

A controller runs at a fixed rate ``fs``: ``reset()``, then
``step(x_d, x_m) -> x_c`` once per tick, with ``x_d`` the desired and
``x_m`` the measured displacement of each actuator (floats for one
actuator, arrays for several). Linear controllers also expose their discrete
state-space (``linear``) for analysis and for the controller file of
interfaces.md section 2; adaptive ones record their parameter history.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import control
import numpy as np

from ..exceptions import ParameterError
from ..validation import check_rate

__all__ = ["Controller", "LinearController"]


class Controller(ABC):
    """Base class: ``fs``, ``reset``, ``step``, and optional ``linear`` / ``history``."""

    #: Short name used in reports and controller files.
    kind = "controller"

    def __init__(self, fs: float):
        self.fs = check_rate(fs)
        self.dt = 1.0 / self.fs
        self._history: dict[str, list] = {}

    @abstractmethod
    def reset(self) -> None:
        """Return to the initial state (called before a run)."""

    @abstractmethod
    def step(self, x_d, x_m):
        """One tick: the command ``x_c`` for the desired ``x_d`` and the measured ``x_m``."""

    @property
    def linear(self) -> control.StateSpace | None:
        """The discrete state-space ``[x_d; x_m] -> x_c`` of a linear controller, else None."""
        return None

    def _record(self, **values) -> None:
        for k, v in values.items():
            self._history.setdefault(k, []).append(float(v))

    @property
    def history(self) -> dict:
        """Recorded parameter histories (adaptive controllers), as arrays."""
        return {k: np.asarray(v) for k, v in self._history.items()}


class LinearController(Controller):
    """A discrete two-input state-space controller run tick by tick.

    Examples
    --------
    >>> import control
    >>> c = LinearController(control.ss([], [], [], [[1.0, 0.0]], 1 / 1024))
    >>> c.step(0.3, 0.0)
    0.3
    """

    kind = "linear"

    def __init__(self, K: control.StateSpace, kind: str | None = None):
        K = control.ss(K)
        if K.dt in (0, None) or K.dt is True:
            raise ParameterError("K", "must be discrete-time with a sample time")
        if K.ninputs != 2 * K.noutputs:
            raise ParameterError("K", f"must map [x_d; x_m] ({2 * K.noutputs} inputs) to x_c, "
                                      f"got {K.ninputs} inputs")
        super().__init__(1.0 / K.dt)
        self.K = K
        self.n = K.noutputs
        if kind:
            self.kind = kind
        self.reset()

    def reset(self) -> None:
        self.x = np.zeros(self.K.nstates)
        self._history = {}

    def step(self, x_d, x_m):
        u = np.concatenate([np.atleast_1d(np.asarray(x_d, dtype=float)),
                            np.atleast_1d(np.asarray(x_m, dtype=float))])
        y = self.K.C @ self.x + self.K.D @ u
        self.x = self.K.A @ self.x + self.K.B @ u
        return float(y[0]) if self.n == 1 else y

    @property
    def linear(self) -> control.StateSpace:
        return self.K
