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

:func:`perturbation_set` is the set a default design is checked on when none is given: any
plant with its gain and its pole and zero frequencies moved (seeded draws and the corners).

The file also holds the required limits (``[requirements]``: ``nominal``,
``set``, ``delay``) and the constraints (``[constraints]``) of the design.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import product

import control
import numpy as np

from ..exceptions import InputError, ParameterError
from ..lti import balance
from ..plants.families import KpFamily
from ..validation import as_statespace

__all__ = ["PlantSet", "kp_set", "perturbation_set"]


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


def perturbation_set(plant, gain: float = 0.15, frequency: float = 0.05, draws: int = 56,
                     seed: int = 0) -> PlantSet:
    """``plant`` with its gain and its pole and zero frequencies moved: the corners and seeded draws.

    **Decision** (what "+/-15% gain, +/-5% on pole and zero frequencies" means for any plant):

    - SISO: in zero-pole-gain form, every pole and every zero is scaled by its own
      ``1 + d``, ``d`` uniform in ``[-frequency, frequency]`` (one ``d`` for a complex pair, so
      its damping ratio stays), and the gain is set so that the DC gain is the nominal's times
      ``g``, uniform in ``[1 - gain, 1 + gain]``.
    - MIMO: in modal form ``G(s) = D + sum R_i / (s - p_i)``, every pole is scaled by its
      ``1 + d_i`` and its residue with it (each mode's DC contribution stays), and column ``j``
      (input ``j``) is scaled by its own ``g_j``; the transmission zeros move with them.
    - The corners come first: ``g`` at both ends with all poles (and, SISO, all zeros) at
      either end, 4 or 8 members; then ``draws`` seeded members. The nominal is not a member.

    Parameters
    ----------
    plant : LTI
        Continuous, stable, square plant with a finite non-zero DC gain (SISO) or a
        diagonalizable ``A`` (MIMO).
    gain : float
        Relative gain range, in ``[0, 0.9]``.
    frequency : float
        Relative range of the pole and zero frequencies, in ``[0, 0.5]``.
    draws : int
        Seeded members after the corners (0-10000).
    seed : int
        Seed of the draws.

    Returns
    -------
    PlantSet
        Members labelled by their corner or draw; no requirements or constraints.

    Raises
    ------
    ParameterError
        A range or count out of bounds.
    InputError
        A plant that is unstable, has no finite non-zero DC gain (SISO) or a defective ``A``.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> s = perturbation_set(G, draws=2)
    >>> s.labels[0], len(s.plants)
    ('gain x 0.850, poles -5%', 6)
    >>> round(float(s.plants[0].dcgain() / G.dcgain()), 6)
    0.85
    >>> [round(float(abs(p)) / (2 * 3.141592653589793), 2) for p in sorted(s.plants[0].poles(), key=abs)][::2]
    [25.68, 60.06]
    """
    for name, v, hi in (("gain", gain, 0.9), ("frequency", frequency, 0.5)):
        if not (isinstance(v, (int, float)) and np.isfinite(v) and 0 <= v <= hi):
            raise ParameterError(name, f"must be a number in [0, {hi}], got {v!r}")
    if not (isinstance(draws, int) and 0 <= draws <= 10000):
        raise ParameterError("draws", f"must be an integer 0-10000, got {draws!r}")
    P = balance(as_statespace(plant, "plant", square=True))
    if P.nstates and np.max(P.poles().real) >= 0:
        raise InputError("the plant is not stable: no perturbation set around it")
    rng = np.random.default_rng(seed)
    make = _siso_member(plant, P) if P.ninputs == 1 else _mimo_member(P)
    npole, nzero = make.counts
    labels, plants = [], []
    zsigns = (-1, 1) if nzero else (0,)
    for g, sp, sz in product((1 - gain, 1 + gain), (-1, 1), zsigns):
        labels.append(f"gain x {g:.3f}, poles {sp * 100 * frequency:+.0f}%"
                      + (f", zeros {sz * 100 * frequency:+.0f}%" if nzero else ""))
        plants.append(make(np.full(P.ninputs, g), np.full(npole, sp * frequency), np.full(nzero, sz * frequency)))
    for k in range(draws):
        g = rng.uniform(1 - gain, 1 + gain, P.ninputs)
        plants.append(make(g, rng.uniform(-frequency, frequency, npole), rng.uniform(-frequency, frequency, nzero)))
        labels.append(f"draw {k + 1}")
    return PlantSet(labels=tuple(labels), plants=tuple(plants))


def _canonical(roots: np.ndarray) -> np.ndarray:
    """The order that sorts ``roots`` by decreasing modulus, a pair's positive imaginary part
    first, then by real part (rounded to 1e-9 of the largest root): the draws are assigned to the
    roots in this order, which LAPACK's (CPU- and library-dependent) order of eigenvalues must not
    change. It is the order ``np.roots`` gives the seed's plants."""
    if roots.size == 0:
        return np.arange(0)
    scale = max(float(np.max(np.abs(roots))), 1e-300)
    key = [(-round(abs(r) / scale, 9), -round(r.imag / scale, 9), round(r.real / scale, 9)) for r in roots]
    return np.array(sorted(range(roots.size), key=key.__getitem__), dtype=int)


def _groups(roots: np.ndarray) -> list:
    """Indices of ``roots`` grouped as they move together: a complex pair, or one real root."""
    left, out = list(range(roots.size)), []
    while left:
        i = left.pop(0)
        if abs(roots[i].imag) > 1e-9 * max(1.0, abs(roots[i])):
            j = min(left, key=lambda k: abs(roots[k] - np.conj(roots[i])))
            left.remove(j)
            out.append((i, j))
        else:
            out.append((i,))
    return out


class _siso_member:
    """Members of a SISO set from the zero-pole form of the plant: a transfer function's own
    roots, or a state space's eigenvalues and transmission zeros (no polynomial conversion)."""

    def __init__(self, plant, P):
        if isinstance(plant, control.TransferFunction):
            num, den = np.trim_zeros(plant.num[0][0], "f"), plant.den[0][0]
            self.z, self.p = np.roots(num), np.roots(den)
        else:
            self.p = np.linalg.eigvals(P.A)
            self.z = P.zeros()
            self.z = self.z[np.isfinite(self.z)]
        self.z, self.p = self.z[_canonical(self.z)], self.p[_canonical(self.p)]
        dc = complex(np.asarray(control.ss(P).dcgain()).ravel()[0])
        if not np.isfinite(dc) or dc == 0 or np.any(np.abs(self.z) < 1e-12):
            raise InputError("the plant has no finite non-zero DC gain: no perturbation set around it")
        self.dc = dc.real
        self.gz, self.gp = _groups(self.z), _groups(self.p)
        self.counts = (len(self.gp), len(self.gz))

    def __call__(self, g, dp, dz):
        p, z = self.p.copy(), self.z.copy()
        for d, grp in zip(dp, self.gp):
            p[list(grp)] *= 1 + d
        for d, grp in zip(dz, self.gz):
            z[list(grp)] *= 1 + d
        num, den = np.atleast_1d(np.real(np.poly(z))), np.atleast_1d(np.real(np.poly(p)))
        k = g[0] * self.dc * den[-1] / num[-1]
        return control.tf(k * num, den)


class _mimo_member:
    """Members of a MIMO set from the modal form of the balanced plant."""

    def __init__(self, P):
        lam, V = np.linalg.eig(P.A)
        order = _canonical(lam)
        lam, V = lam[order], V[:, order]
        if np.linalg.cond(V) > 1e10:
            raise InputError("the plant's A is (nearly) defective: no modal perturbation set around it")
        self.P, self.lam, self.V, self.Vi = P, lam, V, np.linalg.inv(V)
        self.gp = _groups(lam)
        self.counts = (len(self.gp), 0)

    def __call__(self, g, dp, dz):
        scale = np.ones(self.lam.size)
        for d, grp in zip(dp, self.gp):
            scale[list(grp)] = 1 + d
        A = np.real(self.V @ np.diag(self.lam * scale) @ self.Vi)
        B = np.real(self.V @ np.diag(scale) @ self.Vi) @ self.P.B * g[None, :]
        return control.ss(A, B, self.P.C, self.P.D * g[None, :])
