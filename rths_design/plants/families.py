"""Plant families: the identified plant moved along one physical parameter.

- :func:`kp_family` / :class:`KpFamily`: an eq. (4.6)-form plant at another
  inner-loop proportional gain ``Kp`` (seed Sec. 4.2, Table 7.2): only the
  numerator and the constant denominator term of eq. (4.6) move with ``Kp``.
"""

from __future__ import annotations

import control
import numpy as np

from ..exceptions import ParameterError

__all__ = ["kp_family", "KpFamily"]


def kp_family(G, kp: float, kp_nominal: float) -> control.TransferFunction:
    """The plant at inner-loop gain ``kp`` from an identified eq. (4.6)-form plant at ``kp_nominal``.

    Eq. (4.6): only the numerator and the constant denominator term depend on
    ``Kp`` (both by ``Kp Kq A``), so ``num -> num kp/kp0`` and
    ``den[-1] -> den[-1] + num (kp/kp0 - 1)``.

    Parameters
    ----------
    G : control.TransferFunction or control.StateSpace
        SISO plant ``x_c -> x_m`` of the eq. (4.6) form (a constant numerator),
        identified at the inner-loop gain ``kp_nominal``.
    kp : float
        The inner-loop proportional gain wanted (mA/in).
    kp_nominal : float
        The gain at which ``G`` was identified (mA/in; 3 for the seed's plants).
        Only the ratio ``kp / kp_nominal`` matters.

    Returns
    -------
    control.TransferFunction
        The plant at ``kp``; its denominator keeps the leading coefficient of ``G``.

    Raises
    ------
    ParameterError
        ``G`` has a numerator that is not a constant.

    Examples
    --------
    The plant of eq. (6.17), identified at ``Kp = 3``, at ``Kp = 2`` (the Kp
    variation of Table 7.2):

    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # eq. (6.17)
    >>> G2 = kp_family(G, 2.0, 3.0)
    >>> round(float(G2.num[0][0][0]) / 1e9, 4), round(float(G2.den[0][0][-1]) / 1e9, 4)
    (3.0133, 3.4233)
    >>> round(float(G2.dcgain()), 4)
    0.8802
    """
    T = control.tf(G)
    num = np.asarray(T.num[0][0], dtype=float)
    den = np.asarray(T.den[0][0], dtype=float).copy()
    if num.size != 1:
        raise ParameterError("G", "needs the eq. (4.6) form (constant numerator)")
    ratio = kp / kp_nominal
    den[-1] = den[-1] + num[0] * (ratio - 1.0)
    return control.tf(num * ratio, den)


class KpFamily:
    """``ratio -> plant``: an eq. (4.6)-form plant at ``Kp = ratio Kp_nominal`` (picklable).

    Calling the family with ``ratio`` returns :func:`kp_family` ``(plant, ratio, 1)``,
    a ``control.TransferFunction``; being a class (not a closure), it can be
    handed to worker processes.

    Parameters
    ----------
    plant : control.TransferFunction or control.StateSpace
        SISO plant of the eq. (4.6) form (a constant numerator) at the nominal
        inner-loop gain ``Kp_nominal``; a :class:`ParameterError` otherwise.

    Attributes
    ----------
    plant : control.TransferFunction
        The nominal plant.

    Examples
    --------
    >>> import control
    >>> fam = KpFamily(control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9]))     # eq. (6.17)
    >>> round(float(fam(0.83).dcgain()), 4)
    0.9015
    """

    def __init__(self, plant):
        kp_family(plant, 1.0, 1.0)                     # refuses a plant not of eq. (4.6) form
        self.plant = control.tf(plant)

    def __call__(self, ratio: float):
        return kp_family(self.plant, float(ratio), 1.0)
