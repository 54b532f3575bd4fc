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
    """One constant-voltage test: time, displacement, velocity, voltage and measured force."""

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
    nrmse : ndarray
        ``RMS(F_model - F) / RMS(F)`` per test.
    cost : float
    """

    params: BoucWenParameters
    nrmse: np.ndarray
    cost: float


def fit_bouc_wen(tests, p0: BoucWenParameters = TABLE_9_1, *, fixed=("n", "A", "x0"), substeps: int = 4,
                 max_nfev: int = 200) -> BoucWenFit:
    """Fit the Bouc-Wen model of seed eqs. (9.1)-(9.4) to constant-voltage tests."""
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
