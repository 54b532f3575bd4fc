"""Sets of plants for the RTHS-aware robust design (read from uncertainty files by
:func:`rths_design.io.read_uncertainty`).

Three kinds of set (interfaces.md section 7a):

- ``kp_family``: the identified plant at other inner-loop gains (seed eq. (4.6):
  only the numerator and the constant denominator term move with ``Kp``;
  :func:`~rths_design.plants.kp_family`), ``points`` members
  evenly spaced over ``kp_ratio`` (the seed's Table 7.2 spans 0.83-1.17). It is
  a one-parameter family, so the robust design may also choose the member the
  controller is designed on.
- ``plants``: other system files (e.g. the MR damper plant at 0 V and at 3 V of
  eq. (9.5)), relative to the uncertainty file.
- ``parametric``: Monte Carlo realizations of a physical model (Table 4.1
  parameters scaled uniformly within ``bound``, seeded; seed Sec. 4.2).

The file also holds the required limits (``[requirements]``: ``nominal``,
``set``, ``delay``) and the constraints (``[constraints]``) of the design.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..exceptions import ParameterError
from ..plants.families import KpFamily

__all__ = ["PlantSet", "kp_set"]


@dataclass(frozen=True)
class PlantSet:
    """Members of an uncertainty set, with what the design must reach on them.

    Attributes
    ----------
    labels, plants : tuple
        Names of the members and the members themselves (continuous LTI plants
        ``x_c -> x_m``, in/in), in the same order.
    design_family : callable or None
        One-parameter family the controller may be designed on (``kp_family``).
    design_range : tuple or None
        ``(low, high)`` range of the family's parameter (the ``Kp`` ratio) for that choice.
    extra_delay_samples : tuple of int
        Extra loop delays applied to the nominal plant as further scenarios.
    requirements : dict
        ``nominal``, ``set``, ``delay`` -> required limit (family unit), where given.
    constraints : dict
        Keyword arguments of :class:`~rths_design.design.DesignConstraints`.
    description : str
        Free text from the uncertainty file.

    Examples
    --------
    Usually read from an uncertainty file (:func:`rths_design.io.read_uncertainty`) or made by
    :func:`kp_set`; it can also be written directly:

    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> s = PlantSet(labels=("nominal",), plants=(G,), requirements={"set": 10.0})
    >>> s.labels, s.design_family, s.extra_delay_samples
    (('nominal',), None, ())
    >>> kp_set(G, points=3).design_range
    (0.83, 1.17)
    """

    labels: tuple
    plants: tuple
    design_family: object = None
    design_range: tuple | None = None
    extra_delay_samples: tuple = ()
    requirements: dict = field(default_factory=dict)
    constraints: dict = field(default_factory=dict)
    description: str = ""


def kp_set(plant, low: float = 0.83, high: float = 1.17, points: int = 5, *,
           design_point: bool = True) -> PlantSet:
    """The ``Kp`` family at ``points`` ratios from ``low`` to ``high`` (the nominal excluded).

    Parameters
    ----------
    plant : LTI
        Identified plant of the eq. (4.6) form (e.g. eq. (6.17)) at the nominal inner-loop gain.
    low, high : float
        Smallest and largest ratio ``Kp / Kp_nominal`` (Table 7.2 spans 0.83-1.17).
    points : int
        Ratios evenly spaced from ``low`` to ``high`` (2-200); a ratio of 1 is left out.
    design_point : bool
        Let the robust design choose the member it designs on (sets ``design_family`` and
        ``design_range``).

    Returns
    -------
    PlantSet
        Members labelled ``"Kp x 0.830"``, ... (no requirements or constraints).

    Examples
    --------
    >>> import control
    >>> s = kp_set(control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9]))
    >>> s.labels
    ('Kp x 0.830', 'Kp x 0.915', 'Kp x 1.085', 'Kp x 1.170')
    >>> [round(float(P.dcgain()), 4) for P in s.plants]            # nominal: 0.9168
    [0.9015, 0.9098, 0.9228, 0.928]
    """
    if not (0 < low < high) or not np.isfinite(high):
        raise ParameterError("kp_ratio", f"needs 0 < low < high, got [{low}, {high}]")
    if not (isinstance(points, int) and 2 <= points <= 200):
        raise ParameterError("points", f"must be an integer 2-200, got {points!r}")
    fam = KpFamily(plant)
    ratios = [r for r in np.linspace(low, high, points) if abs(r - 1.0) > 1e-9]
    return PlantSet(labels=tuple(f"Kp x {r:.3f}" for r in ratios), plants=tuple(fam(r) for r in ratios),
                    design_family=fam if design_point else None,
                    design_range=(float(low), float(high)) if design_point else None)
