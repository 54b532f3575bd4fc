"""Parametric uncertainty of the actuator + specimen model (seed Sec. 4.2, Figs. 4.4-4.10).

Each named physical parameter of eq. (4.6) is scaled by a factor drawn
uniformly from ``[max(1 - b, floor), 1 + b]`` (``floor = 0.01`` by default,
so a parameter never reaches zero). Realizations are evaluated as stacked
polynomial coefficients (:func:`rths_design.plants.actuator.eq_4_6_coefficients`):
frequency responses by one vectorized Horner evaluation per chunk, stability
by the eigenvalues of stacked companion matrices. Nothing loops over
python-control calls.

Decisions
---------
- **Worst case**: the realization with the largest peak magnitude on the
  frequency grid (seed Sec. 4.2). An unstable realization has an infinite
  peak: the maximum system gain (MSG) of a set that holds one is reported as
  unstable (``None`` in JSON), not as a large number.
- **Nested sets** (so the performance degradation curve is non-decreasing,
  as the seed expects): ``n`` samples are drawn for every bound, and the set
  for bound ``b`` is the union of the samples of all bounds ``<= b`` (each
  lies inside ``b``'s interval because the intervals are nested). The set
  for ``b`` is therefore denser near the nominal than a single uniform draw;
  the MSG, an extreme value, is what the curve reports.
- **Corners**: the interval ends (all ``2^p`` corners for up to 8 parameters)
  are added to every set, so that a monotonic effect is caught at its
  extreme rather than approached by chance.
- **Seeding**: one ``numpy.random.SeedSequence(seed)`` is spawned per chunk,
  so a result does not depend on the chunk schedule or on the executor.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass

import numpy as np

from ..exceptions import ParameterError
from ..lti import zoh_matrices
from ..parallel import executor_width, map_ordered
from ..plants.actuator import ACTUATOR_KEYS, SPECIMEN_KEYS, ActuatorModel, eq_4_6_coefficients

__all__ = ["PARAMETER_NAMES", "scale_interval", "sample_factors", "Realizations", "realize",
           "peaks_and_stability", "PdcResult", "performance_degradation_curve", "step_responses",
           "DEFAULT_FLOOR", "default_grid"]

PARAMETER_NAMES = ACTUATOR_KEYS + SPECIMEN_KEYS
#: Smallest scale factor of a parameter (the "small" of ``max(1 - b, small)``).
DEFAULT_FLOOR = 0.01
#: Realizations evaluated per chunk (bounds the memory: chunk x grid complex numbers).
DEFAULT_CHUNK = 2000


def default_grid(points: int = 2000) -> np.ndarray:
    """Frequency grid (Hz): 0.1 Hz to 1 kHz, log-spaced (peaks use its range exactly).

    Parameters
    ----------
    points : int
        Number of frequencies.

    Returns
    -------
    ndarray
        ``points`` frequencies (Hz), from 0.1 to 1000.

    Examples
    --------
    >>> default_grid(5).tolist()
    [0.1, 1.0, 10.0, 100.0, 1000.0]
    >>> default_grid().shape
    (2000,)
    """
    return np.geomspace(0.1, 1000.0, points)


def _names(names) -> tuple[str, ...]:
    if isinstance(names, str):
        names = (names,)
    names = tuple(names)
    if not names:
        raise ParameterError("params", "name at least one parameter")
    for n in names:
        if n not in PARAMETER_NAMES:
            raise ParameterError("params", f"unknown parameter {n!r}; choose from {', '.join(PARAMETER_NAMES)}")
    if len(set(names)) != len(names):
        raise ParameterError("params", "names must be distinct")
    return names


def _bound(b, name="bound") -> float:
    if isinstance(b, bool) or not isinstance(b, (int, float)) or not math.isfinite(b) or b < 0:
        raise ParameterError(name, f"must be a number >= 0, got {b!r}")
    return float(b)


def scale_interval(bound: float, floor: float = DEFAULT_FLOOR) -> tuple[float, float]:
    """``(max(1 - b, floor), 1 + b)``: the range of a parameter's scale factor.

    Parameters
    ----------
    bound : float
        Normalized uncertainty bound ``b >= 0`` (0.5: the parameter varies by +/- 50%).
    floor : float
        Smallest scale factor (default :data:`DEFAULT_FLOOR`, so a parameter never reaches zero).

    Returns
    -------
    tuple of float
        ``(low, high)``, the interval of the scale factor.

    Examples
    --------
    >>> scale_interval(0.5)
    (0.5, 1.5)
    >>> scale_interval(1.5)                 # the lower end is floored
    (0.01, 2.5)
    """
    b = _bound(bound)
    return max(1.0 - b, floor), 1.0 + b


def sample_factors(rng: np.random.Generator, n: int, p: int, bound: float,
                   floor: float = DEFAULT_FLOOR) -> np.ndarray:
    """``n x p`` scale factors, each uniform in :func:`scale_interval`.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of the draw (seed it for a reproducible set).
    n : int
        Number of realizations.
    p : int
        Number of parameters.
    bound : float
        Normalized uncertainty bound ``b >= 0``.
    floor : float
        Smallest scale factor.

    Returns
    -------
    ndarray
        ``n x p`` factors in ``[max(1 - b, floor), 1 + b)``.

    Examples
    --------
    >>> F = sample_factors(np.random.default_rng(0), 3, 2, 0.2)
    >>> F.shape, bool(np.all((F >= 0.8) & (F <= 1.2)))
    ((3, 2), True)
    >>> F[0].round(3).tolist()
    [1.055, 0.908]
    """
    lo, hi = scale_interval(bound, floor)
    return lo + (hi - lo) * rng.random((n, p))


def corner_factors(p: int, bound: float, floor: float = DEFAULT_FLOOR) -> np.ndarray:
    """The ``2^p`` corners of the scale box (``p <= 8``; otherwise the two diagonal ends)."""
    lo, hi = scale_interval(bound, floor)
    if p <= 8:
        return np.array(list(itertools.product((lo, hi), repeat=p)), dtype=float)
    return np.array([[lo] * p, [hi] * p])


@dataclass(frozen=True)
class Realizations:
    """A set of plants of eq. (4.6) with scaled parameters.

    Attributes
    ----------
    names : tuple of str
        The uncertain parameters.
    factors : ndarray
        ``N x p`` scale factors (realization ``i`` scales parameter ``j`` by ``factors[i, j]``).
    num, den : ndarray
        ``N x 1`` and ``N x 5`` monic coefficients.

    Examples
    --------
    A set is made by :func:`realize`; here the specimen stiffness ``k`` and the oil bulk
    modulus ``beta_e`` of Table 4.1, nominal and scaled by 1.2 and 0.8:

    >>> from rths_design.plants import TABLE_4_1
    >>> r = realize(TABLE_4_1, ["k", "beta_e"], [[1.0, 1.0], [1.2, 0.8]])
    >>> len(r), r.names, r.num.shape, r.den.shape
    (2, ('k', 'beta_e'), (2, 1), (2, 5))
    >>> r.stable().tolist(), r.peak(default_grid()).round(3).tolist()
    ([True, True], [1.368, 1.565])
    """

    names: tuple
    factors: np.ndarray
    num: np.ndarray
    den: np.ndarray

    def __len__(self) -> int:
        return self.factors.shape[0]

    def zoh(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every realization discretized exactly at ``dt`` (zero-order hold), stacked.

        The controllable canonical form of each plant (constant numerator, eq. (4.6)) through
        one batched :func:`~rths_design.lti.zoh_matrices` call.

        Returns
        -------
        Ad : ndarray
            ``N x n x n``.
        Bd, C : ndarray
            ``N x n`` (input and output vectors; the plants are strictly proper).
        """
        d = self.den / self.den[:, :1]
        n = d.shape[1] - 1
        N = len(self)
        A = np.zeros((N, n, n))
        A[:, 0, :] = -d[:, 1:]
        A[:, np.arange(1, n), np.arange(n - 1)] = 1.0
        B = np.zeros((N, n, 1))
        B[:, 0, 0] = 1.0
        Ad, Bd = zoh_matrices(A, B, dt)
        C = np.zeros((N, n))
        C[:, n - 1] = self.num[:, 0] / self.den[:, 0]
        return Ad, Bd[..., 0], C

    def frequency_response(self, f_hz) -> np.ndarray:
        """``N x len(f)`` complex responses: one matrix product of the coefficients with the
        powers of ``s`` on the grid."""
        s = 2j * np.pi * np.asarray(f_hz, dtype=float)
        n = self.den.shape[1] - 1
        powers = s[None, :] ** np.arange(n, -1, -1)[:, None]
        return self.num[:, :1] / (self.den @ powers)

    def _den_squared(self, f_hz) -> np.ndarray:
        """``|den(j w)|^2`` in real arithmetic: even and odd parts as two matrix products."""
        w = 2 * np.pi * np.asarray(f_hz, dtype=float)
        n = self.den.shape[1] - 1
        k = np.arange(n, -1, -1)[:, None]               # power of s of each column
        jk = np.power(1j + 0.0, k)                      # j^k: the factor of w^k
        wk = w[None, :] ** k
        re = self.den @ (jk.real * wk)
        im = self.den @ (jk.imag * wk)
        re *= re
        im *= im
        re += im
        return re

    def magnitude(self, f_hz) -> np.ndarray:
        """``N x len(f)`` magnitudes (real arithmetic; the numerator is a constant)."""
        return np.abs(self.num[:, :1]) / np.sqrt(self._den_squared(f_hz))

    def peak(self, f_hz) -> np.ndarray:
        """Largest magnitude over ``[min(f_hz), max(f_hz)]``, per realization (exact).

        ``|den(jw)|^2 = R(x)^2 + x I(x)^2`` is a polynomial in ``x = w^2``; its
        minimum over the band is at an end or at a real root of its derivative,
        found for all realizations at once from stacked companion matrices. No
        grid point can miss a sharp resonance.
        """
        f = np.asarray(f_hz, dtype=float)
        x_lo, x_hi = (2 * np.pi * f.min()) ** 2, (2 * np.pi * f.max()) ** 2
        d = self.den[:, ::-1]                       # ascending powers of s
        n = d.shape[1] - 1
        sign = lambda m: (-1.0) ** m                # noqa: E731
        Rc = np.stack([sign(m) * d[:, 2 * m] for m in range(n // 2 + 1)], axis=1)
        Ic = np.stack([sign(m) * d[:, 2 * m + 1] for m in range((n - 1) // 2 + 1)], axis=1)
        P = np.zeros((d.shape[0], n + 1))           # ascending powers of x
        for a in range(Rc.shape[1]):
            for b in range(Rc.shape[1]):
                P[:, a + b] += Rc[:, a] * Rc[:, b]
        for a in range(Ic.shape[1]):
            for b in range(Ic.shape[1]):
                P[:, a + b + 1] += Ic[:, a] * Ic[:, b]
        dP = P[:, 1:] * np.arange(1, n + 1)[None, :]          # derivative, ascending
        roots = _companion_roots(dP[:, ::-1])                 # descending for the companion
        xs = np.where((np.abs(roots.imag) <= 1e-9 * np.abs(roots)) & (roots.real > x_lo)
                      & (roots.real < x_hi), roots.real, x_lo)
        cand = np.concatenate([xs, np.full((xs.shape[0], 1), x_lo), np.full((xs.shape[0], 1), x_hi)], axis=1)
        vals = np.zeros_like(cand)
        for k in range(n, -1, -1):                           # Horner in x
            vals = vals * cand + P[:, k:k + 1]
        return np.abs(self.num[:, 0]) / np.sqrt(np.min(vals, axis=1))

    def poles(self) -> np.ndarray:
        """``N x 4`` poles from stacked companion matrices."""
        return _companion_roots(self.den)

    def stable(self) -> np.ndarray:
        """All poles in the open left half-plane (Routh-Hurwitz for 4th order, else eigenvalues)."""
        if self.den.shape[1] == 5:
            a = self.den / self.den[:, :1]
            a1, a2, a3, a4 = a[:, 1], a[:, 2], a[:, 3], a[:, 4]
            return ((a1 > 0) & (a2 > 0) & (a3 > 0) & (a4 > 0) & (a1 * a2 > a3)
                    & (a1 * a2 * a3 > a3 * a3 + a1 * a1 * a4))
        return np.all(self.poles().real < 0, axis=1)

    def system(self, i: int):
        """Realization ``i`` as a python-control transfer function."""
        import control
        return control.tf(self.num[i], self.den[i], inputs=["x_c"], outputs=["x_m"])


def _companion_roots(den: np.ndarray) -> np.ndarray:
    d = den / den[:, :1]
    n = d.shape[1] - 1
    C = np.zeros((d.shape[0], n, n))
    C[:, 0, :] = -d[:, 1:]
    C[:, np.arange(1, n), np.arange(n - 1)] = 1.0
    return np.linalg.eigvals(C)


def realize(model: ActuatorModel, names, factors: np.ndarray) -> Realizations:
    """Plants of eq. (4.6) with ``names`` scaled by ``factors`` (``N x p``).

    Parameters
    ----------
    model : ActuatorModel
        Nominal physical model (seed Table 4.1; inch, pound-force, second, mA, psi).
    names : str or sequence of str
        Parameters to scale (from :data:`PARAMETER_NAMES`), distinct.
    factors : array_like
        ``N x p`` positive scale factors, one column per name (a single row may be 1-D).

    Returns
    -------
    Realizations
        The ``N`` plants as stacked monic coefficients.

    Examples
    --------
    The inner-loop gain ``Kp`` of Table 4.1 doubled and tripled: the numerator and the
    constant denominator term of eq. (4.6) scale with it (both in units of 1e9 here):

    >>> from rths_design.plants import TABLE_4_1
    >>> r = realize(TABLE_4_1, "Kp", [[1.0], [2.0], [3.0]])
    >>> (r.num[:, 0] / 1e9).round(3).tolist(), (r.den[:, -1] / 1e9).round(3).tolist()
    ([4.375, 8.751, 13.126], [4.375, 8.751, 13.126])
    >>> r.stable().tolist()
    [True, True, False]
    """
    names = _names(names)
    factors = np.atleast_2d(np.asarray(factors, dtype=float))
    if factors.shape[1] != len(names):
        raise ParameterError("factors", f"must have {len(names)} columns, got {factors.shape[1]}")
    if not np.all(np.isfinite(factors)) or np.any(factors <= 0):
        raise ParameterError("factors", "scale factors must be finite and positive")
    params = {k: np.full(factors.shape[0], v) for k, v in model.parameters().items()}
    for j, n in enumerate(names):
        params[n] = params[n] * factors[:, j]
    num, den = eq_4_6_coefficients(params)
    return Realizations(names=names, factors=factors, num=num, den=den)


def peaks_and_stability(r: Realizations, f_hz, chunk: int = DEFAULT_CHUNK) -> tuple[np.ndarray, np.ndarray]:
    """Peak magnitude over the grid's range (``inf`` where unstable) and stability, by chunks.

    Parameters
    ----------
    r : Realizations
        The set (e.g. from :func:`realize`).
    f_hz : array_like
        Frequency grid (Hz); only its range ``[min, max]`` is used (the peak is exact, see
        :meth:`Realizations.peak`).
    chunk : int
        Realizations evaluated at once (bounds the memory).

    Returns
    -------
    peaks : ndarray
        Largest ``|x_m / x_c|`` of each realization over the band, ``inf`` where unstable.
    stable : ndarray of bool
        Whether each realization is stable.

    Examples
    --------
    >>> from rths_design.plants import TABLE_4_1
    >>> r = realize(TABLE_4_1, "Kp", [[1.0], [2.0], [3.0]])
    >>> peaks, stable = peaks_and_stability(r, default_grid())
    >>> peaks.round(3).tolist(), stable.tolist()
    ([1.368, 12.948, inf], [True, True, False])
    """
    f = np.asarray(f_hz, dtype=float)
    peaks = np.empty(len(r))
    stable = np.empty(len(r), dtype=bool)
    for a in range(0, len(r), chunk):
        part = Realizations(r.names, r.factors[a:a + chunk], r.num[a:a + chunk], r.den[a:a + chunk])
        st = part.stable()
        pk = part.peak(f)
        peaks[a:a + chunk] = np.where(st, pk, np.inf)
        stable[a:a + chunk] = st
    return peaks, stable


def _chunk_job(args):
    model, names, bound, floor, n, seed_seq, f = args
    rng = np.random.default_rng(seed_seq)
    fac = sample_factors(rng, n, len(names), bound, floor)
    r = realize(model, names, fac)
    pk, st = peaks_and_stability(r, f)
    i = int(np.argmax(pk))
    return pk[i], bool(st.all()), fac[i]


@dataclass(frozen=True)
class PdcResult:
    """Performance degradation curve of seed Fig. 4.7 (interfaces.md section 4's ``pdc`` JSON).

    Attributes
    ----------
    names : tuple of str
        The uncertain parameter(s).
    bounds : ndarray
        Normalized uncertainty bounds ``b``.
    msg : ndarray
        Maximum system gain per bound (``inf`` where a realization is unstable).
    unstable : ndarray of bool
        Whether the set of each bound holds an unstable realization.
    unstable_from : float or None
        First bound whose set holds an unstable realization.
    worst_factors : ndarray
        Scale factors of the worst realization per bound (``len(bounds) x p``).
    nominal_peak : float
        Peak magnitude of the nominal plant over the grid.
    samples_per_bound : int
        Monte Carlo samples drawn for each bound (corners not counted).

    Examples
    --------
    Obtained from :func:`performance_degradation_curve`; the inner-loop gain ``Kp`` of
    Table 4.1 (Fig. 4.7):

    >>> from rths_design.plants import TABLE_4_1
    >>> r = performance_degradation_curve(TABLE_4_1, "Kp", [0.5, 1.0, 2.0], samples=100, seed=0)
    >>> r.msg.round(3).tolist(), r.unstable_from
    ([2.878, 12.948, inf], 2.0)
    >>> round(r.nominal_peak, 3), r.as_dict()["msg"][-1] is None
    (1.368, True)
    """

    names: tuple
    bounds: np.ndarray
    msg: np.ndarray
    unstable: np.ndarray
    unstable_from: float | None
    worst_factors: np.ndarray
    nominal_peak: float
    samples_per_bound: int

    def as_dict(self) -> dict:
        """The JSON of interfaces.md section 4 (``msg`` is null where unstable)."""
        return {"param": ",".join(self.names), "bounds": self.bounds.tolist(),
                "msg": [None if not np.isfinite(m) else float(m) for m in self.msg],
                "unstable": self.unstable.tolist(), "unstable_from": self.unstable_from}


def performance_degradation_curve(model: ActuatorModel, names, bounds, samples: int = 1000, *,
                                  seed: int = 0, floor: float = DEFAULT_FLOOR, f_hz=None,
                                  chunk: int = DEFAULT_CHUNK,
                                  executor: Executor | None = None,
                                  progress: bool | Callable = False) -> PdcResult:
    """MSG against the uncertainty bound (seed Fig. 4.7), nested so it never decreases.

    Parameters
    ----------
    model : ActuatorModel
        Nominal physical model (seed Table 4.1).
    names : str or sequence of str
        Parameters to perturb together (Table 4.1 names).
    bounds : sequence of float
        Increasing normalized bounds ``b >= 0``.
    samples : int
        Monte Carlo samples drawn for each bound (corners are added).
    seed : int
        Seed of the draw (the same seed gives the same curve on any executor).
    floor : float
        Smallest scale factor.
    f_hz : array_like, optional
        Grid for the peaks (default :func:`default_grid`).
    chunk : int
        Realizations per work item (bounds memory to ``chunk x len(f)`` complex numbers).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Runs the chunks (:func:`rths_design.parallel.map_ordered`: a ``ProcessPoolExecutor``, a
        dask client or its executor), several chunks a task (about eight tasks a worker), each
        chunk computed after the other, so a worker holds one chunk's arrays at a time.
    progress : bool or callable
        A bar on stderr over the chunks, or ``progress(done, total)``.

    Returns
    -------
    PdcResult
        The MSG per bound, where the curve turns unstable, and the worst realizations.

    Examples
    --------
    >>> from rths_design.plants import TABLE_4_1
    >>> r = performance_degradation_curve(TABLE_4_1, "k", [0.0, 0.5, 1.0], samples=200, seed=1)
    >>> bool(r.msg[0] < r.msg[1] <= r.msg[2]), r.unstable_from
    (True, None)
    """
    names = _names(names)
    b = np.asarray([_bound(x, "bounds") for x in np.atleast_1d(bounds)], dtype=float)
    if b.size == 0 or np.any(np.diff(b) <= 0):
        raise ParameterError("bounds", "must be a non-empty increasing sequence")
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1 or samples > 10 ** 8:
        raise ParameterError("samples", f"must be an integer 1-1e8, got {samples!r}")
    if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
        raise ParameterError("chunk", f"must be a positive integer, got {chunk!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ParameterError("seed", f"must be an integer >= 0, got {seed!r}")
    f = default_grid() if f_hz is None else np.asarray(f_hz, dtype=float)
    nominal = realize(model, names, np.ones((1, len(names))))
    nominal_peak = float(peaks_and_stability(nominal, f)[0][0])
    jobs, owners = [], []
    root = np.random.SeedSequence(seed)
    per_bound = root.spawn(b.size)
    for k, bk in enumerate(b):
        counts = [min(chunk, samples - a) for a in range(0, samples, chunk)]
        for seq, cnt in zip(per_bound[k].spawn(len(counts)), counts):
            jobs.append((model, names, float(bk), floor, cnt, seq, f))
            owners.append(k)
    # a task holds several chunks (run one after the other: the memory stays one chunk's), about
    # eight tasks a worker, so a scheduler's per-task cost (ms on dask) stays small against the work
    per_task = max(1, len(jobs) // (8 * executor_width(executor)))
    results = map_ordered(_chunk_job, jobs, executor, chunksize=per_task, progress=progress, desc="PDC",
                          unit="task")
    msg = np.full(b.size, -np.inf)
    all_stable = np.ones(b.size, dtype=bool)
    worst = np.ones((b.size, len(names)))
    for k_owner, (pk, st, fac) in zip(owners, results):
        if pk > msg[k_owner]:
            msg[k_owner], worst[k_owner] = pk, fac
        all_stable[k_owner] &= st
    for k, bk in enumerate(b):            # corners of every bound
        corners = realize(model, names, corner_factors(len(names), bk, floor))
        pk, st = peaks_and_stability(corners, f)
        i = int(np.argmax(pk))
        if pk[i] > msg[k]:
            msg[k], worst[k] = pk[i], corners.factors[i]
        all_stable[k] &= bool(st.all())
    # nesting: the set of bound k is the union of the sets of bounds <= k
    for k in range(1, b.size):
        if msg[k - 1] > msg[k]:
            msg[k], worst[k] = msg[k - 1], worst[k - 1]
        all_stable[k] &= all_stable[k - 1]
    unstable = ~all_stable
    first = float(b[np.argmax(unstable)]) if unstable.any() else None
    return PdcResult(names=names, bounds=b, msg=msg, unstable=unstable, unstable_from=first,
                     worst_factors=worst, nominal_peak=nominal_peak, samples_per_bound=samples)


def step_responses(r: Realizations, t) -> np.ndarray:
    """Unit-step responses ``N x len(t)`` of the realizations (exact ZOH of each, stacked).

    ``t`` must be uniformly spaced from 0. Unstable realizations grow, as they should.

    Parameters
    ----------
    r : Realizations
        The set (e.g. from :func:`realize`).
    t : array_like
        Time (s), uniformly spaced, starting at 0.

    Returns
    -------
    ndarray
        ``N x len(t)`` responses ``x_m`` (in) to a unit step of ``x_c`` (1 in) at ``t = 0``.

    Examples
    --------
    Fig. 4.10's kind of plot, for ``k`` of Table 4.1 nominal and scaled by 1.2 (with
    ``beta_e`` by 0.8):

    >>> from rths_design.plants import TABLE_4_1
    >>> r = realize(TABLE_4_1, ["k", "beta_e"], [[1.0, 1.0], [1.2, 0.8]])
    >>> y = step_responses(r, np.arange(0, 0.1, 1 / 1024))
    >>> y.shape, y[:, 0].tolist(), y[:, -1].round(4).tolist()
    ((2, 103), [0.0, 0.0], [1.0003, 1.0016])
    """
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or t[0] != 0 or not np.allclose(np.diff(t), t[1] - t[0]):
        raise ParameterError("t", "must be uniformly spaced and start at 0")
    Ad, Bd, C = r.zoh(t[1] - t[0])
    x = np.zeros_like(Bd)
    y = np.empty((len(r), t.size))
    for i in range(t.size):
        y[:, i] = np.einsum("kj,kj->k", C, x)
        x = np.einsum("kij,kj->ki", Ad, x) + Bd
    return y
