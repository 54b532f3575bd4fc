"""Bouc-Wen parameters from force-displacement records at several voltages (seed Sec. 9.1).

The seed identifies Table 9.1 from 2.5 Hz, 0.2 in sine tests at 0, 1, 2 and
3 V "by a nonlinear constrained optimization routine". Here: bounded
nonlinear least squares (scipy ``least_squares``, trust-region reflective) on
the force residuals normalized by each record's RMS force, all records at
once; every parameter but ``x0`` is fitted in logarithms (so it stays
positive). Held by default: ``n`` (poorly identified; the seed fixes it to an
integer) and ``A``: the model is invariant under ``z -> z / s`` with
``alpha, beta, gamma -> s alpha, s beta, s gamma`` and ``A -> A / s`` (for
``n = 2``), so one of them must fix the scale of ``z`` or the fit drifts along
that flat direction. ``x0`` is held too: ``k1 (x - x0)`` only adds the
constant ``-k1 x0``, which trades against ``k1`` in the same way (release it
with ``fixed=("n", "A")`` for records with a static offset). Logarithmic
parameters are bounded to 20 e-folds of their start. The Jacobian is a forward difference
whose perturbed parameter sets are integrated together in one compiled
pass of :func:`~rths_design.plants.mr_damper.simulate_damper`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.optimize

from ..exceptions import InputError, NumericalError
from ..plants.mr_damper import _NAMES, TABLE_9_1, BoucWenParameters, simulate_damper

__all__ = ["BoucWenTest", "BoucWenFit", "fit_bouc_wen", "sine_tests"]

_LINEAR = {"x0"}


@dataclass(frozen=True)
class BoucWenTest:
    """One constant-voltage test: time, displacement, velocity, voltage and measured force.

    Attributes
    ----------
    t : ndarray
        ``(N,)`` sample times (s); every test of one fit shares them.
    x : ndarray
        ``(N,)`` imposed displacement (in).
    xd : ndarray
        ``(N,)`` velocity (in/s).
    volts : float
        The constant command voltage (V).
    force : ndarray
        ``(N,)`` measured damper force (lbf).

    Examples
    --------
    :func:`sine_tests` simulates the seed's; one is also built from measured arrays:

    >>> tests = sine_tests(TABLE_9_1, np.random.default_rng(0))
    >>> r = tests[3]
    >>> r.volts, r.t.size, round(float(r.x.max()), 3), round(float(r.force.max()), 1)    # V, -, in, lbf
    (3.0, 410, 0.2, 252.3)
    >>> BoucWenTest(r.t, r.x, r.xd, 3.0, r.force).volts
    3.0
    """

    t: np.ndarray
    x: np.ndarray
    xd: np.ndarray
    volts: float
    force: np.ndarray


def sine_tests(p: BoucWenParameters, rng: np.random.Generator, *, freq_hz: float = 2.5,
               amplitude: float = 0.2, volts=(0.0, 1.0, 2.0, 3.0), fs: float = 256.0,
               duration: float = 1.6, noise: float = 0.005) -> list:
    """The seed's identification tests (Sec. 9.1: 2.5 Hz, 0.2 in sines at 0-3 V) simulated with
    ``p``, the force plus white noise of ``noise`` times its RMS drawn from ``rng``.

    Parameters
    ----------
    p : BoucWenParameters
        The damper simulated (e.g. :data:`~rths_design.plants.TABLE_9_1`).
    rng : numpy.random.Generator
        Source of the force noise (seed it for a repeatable test).
    freq_hz : float
        Frequency of the displacement sine (Hz).
    amplitude : float
        Its amplitude (in).
    volts : sequence of float
        One test per constant voltage (V).
    fs : float
        Sampling rate (Hz).
    duration : float
        Length of each test (s).
    noise : float
        RMS of the force noise as a fraction of the force's standard deviation.

    Returns
    -------
    list of BoucWenTest
        One per voltage, in the order of ``volts``, sharing one time vector.

    Examples
    --------
    >>> tests = sine_tests(TABLE_9_1, np.random.default_rng(0))
    >>> [t.volts for t in tests], tests[0].t.size
    ([0.0, 1.0, 2.0, 3.0], 410)
    """
    t = np.arange(0, duration, 1 / fs)
    w = 2 * np.pi * freq_hz
    x, xd = amplitude * np.sin(w * t), amplitude * w * np.cos(w * t)
    tests = []
    for v in volts:
        F = simulate_damper(p, t, x, xd, v)
        tests.append(BoucWenTest(t, x, xd, float(v), F + noise * np.std(F) * rng.standard_normal(t.size)))
    return tests


@dataclass(frozen=True)
class BoucWenFit:
    """Result of :func:`fit_bouc_wen`.

    Attributes
    ----------
    params : BoucWenParameters
        The fitted parameters (the held ones as given in ``p0``).
    nrmse : ndarray
        ``RMS(F_model - F) / RMS(F)`` per test.
    cost : float
        Final least-squares cost, half the sum of the squared normalized residuals.

    Examples
    --------
    :func:`fit_bouc_wen` returns one; here two parameters are released from a
    start 10-20% off and recovered (seed Table 9.1: 10.97 and 3.72):

    >>> from dataclasses import fields
    >>> tests = sine_tests(TABLE_9_1, np.random.default_rng(0))
    >>> fixed = [f.name for f in fields(TABLE_9_1) if f.name not in ("alpha_a", "c0a")]
    >>> fit = fit_bouc_wen(tests, TABLE_9_1.with_(alpha_a=9.0, c0a=4.5), fixed=fixed)
    >>> round(fit.params.alpha_a, 2), round(fit.params.c0a, 2), fit.nrmse.round(3).tolist()
    (10.96, 3.73, [0.005, 0.005, 0.005, 0.005])
    """

    params: BoucWenParameters
    nrmse: np.ndarray
    cost: float


def fit_bouc_wen(tests, p0: BoucWenParameters = TABLE_9_1, *, fixed=("n", "A", "x0"), substeps: int = 4,
                 max_nfev: int = 200) -> BoucWenFit:
    """Fit the Bouc-Wen model of seed eqs. (9.1)-(9.4) to constant-voltage tests.

    Bounded nonlinear least squares on the force residuals normalized by each
    test's RMS force (module docstring): what the seed does for Table 9.1.

    Parameters
    ----------
    tests : iterable of BoucWenTest
        Constant-voltage tests sharing one time vector, none with a constant force.
    p0 : BoucWenParameters
        Start, and the values of the held parameters; every parameter fitted in
        logarithms (all but ``x0``) must be positive.
    fixed : iterable of str
        Names of the parameters held at ``p0`` (the Table 9.1 field names); by
        default ``n``, ``A`` and ``x0`` (module docstring: why).
    substeps : int
        RK4 substeps per sample of :func:`~rths_design.plants.mr_damper.simulate_damper`.
    max_nfev : int
        Largest number of residual evaluations of ``scipy.optimize.least_squares``.

    Returns
    -------
    BoucWenFit
        The parameters, the force NRMSE per test and the final cost.

    Raises
    ------
    InputError
        No tests, tests with different time vectors or non-finite samples, a
        constant force, or a non-positive start of a logarithmic parameter.
    NumericalError
        The fit diverged.

    Examples
    --------
    Recover ``c1b`` from a start 30% off, the rest held (seed Table 9.1: 82.14 lb-s/in/V):

    >>> from dataclasses import fields
    >>> tests = sine_tests(TABLE_9_1, np.random.default_rng(1))
    >>> fixed = [f.name for f in fields(TABLE_9_1) if f.name != "c1b"]
    >>> fit = fit_bouc_wen(tests, TABLE_9_1.with_(c1b=0.7 * 82.14), fixed=fixed)
    >>> round(fit.params.c1b, 1), bool(fit.nrmse.max() < 0.01)
    (82.2, True)
    """
    tests = list(tests)
    if not tests:
        raise InputError("give at least one test")
    t = tests[0].t
    for k, r in enumerate(tests):
        if r.t.shape != t.shape or not np.allclose(r.t, t):
            raise InputError(f"test {k}: all tests need the same time vector")
        for name in ("x", "xd", "force"):
            a = getattr(r, name)
            if a.shape != t.shape or not np.all(np.isfinite(a)):
                raise InputError(f"test {k}: {name} must be finite and match t")
        if np.std(r.force) == 0:
            raise InputError(f"test {k}: the force is constant")
    X = np.stack([r.x for r in tests])
    XD = np.stack([r.xd for r in tests])
    V = np.stack([np.full(t.size, float(r.volts)) for r in tests])
    Fm = np.stack([r.force for r in tests])
    rms = np.sqrt(np.mean(Fm ** 2, axis=1))
    names = [n for n in _NAMES if n not in set(fixed)]
    base = p0.as_array()
    idx = [_NAMES.index(n) for n in names]
    logs = np.array([n not in _LINEAR for n in names])
    if np.any(base[idx][logs] <= 0):
        raise InputError("the starting parameters must be positive (except x0)")
    q0 = np.where(logs, np.log(np.abs(base[idx]) + 1e-300), base[idx])
    nt = len(tests)

    def params_of(q):
        P = base.copy()
        P[idx] = np.where(logs, np.exp(q), q)
        return P

    def forces(Q):
        """Forces for several parameter vectors at once: (len(Q), tests, N)."""
        P = np.repeat(np.stack([params_of(q) for q in Q]), nt, axis=0)
        k = len(Q)
        F = simulate_damper(P, t, np.tile(X, (k, 1)), np.tile(XD, (k, 1)), np.tile(V, (k, 1)),
                            substeps=substeps)
        return F.reshape(k, nt, t.size)

    def resid_from(F):
        return ((F - Fm) / rms[:, None]).ravel()

    def fun(q):
        return resid_from(forces([q])[0])

    def jac(q):
        h = 1e-6 * np.maximum(1.0, np.abs(q))
        Q = [q] + [q + h[i] * np.eye(q.size)[i] for i in range(q.size)]
        F = forces(Q)
        r0 = resid_from(F[0])
        return np.column_stack([(resid_from(F[i + 1]) - r0) / h[i] for i in range(q.size)])

    lb = np.where(logs, q0 - 20.0, -np.inf)
    ub = np.where(logs, q0 + 20.0, np.inf)
    sol = scipy.optimize.least_squares(fun, q0, jac=jac, bounds=(lb, ub), method="trf",
                                       max_nfev=max_nfev, xtol=1e-10, ftol=1e-12)
    if not np.all(np.isfinite(sol.x)):
        raise NumericalError("the Bouc-Wen fit diverged")
    p = BoucWenParameters.from_array(params_of(sol.x))
    F = forces([sol.x])[0]
    nrmse = np.sqrt(np.mean((F - Fm) ** 2, axis=1)) / rms
    return BoucWenFit(params=p, nrmse=nrmse, cost=float(sol.cost))
