"""Covering weights (MATLAB: ucover): a stable minimum-phase ``W`` of a given order whose
magnitude covers the relative deviation of a set of frequency responses, as tightly as its order
allows.

Given the nominal ``G`` and samples ``G_i`` on a grid ``w_k``, the target is
``R(w) = max_i |G_i(jw) / G(jw) - 1|``. For poles ``p_1 < .. < p_n`` the squared
magnitude is ``|W(jw)|^2 = F(x) = sum_i z_i b_i(x)``, ``x = w^2``, with the
basis ``b_i = prod_{j<=i} x/(x + p_j^2) prod_{j>i} p_j^2/(x + p_j^2)``
(low-pass, band-pass, ..., high-pass; each in [0, 1]), linear in ``z``. The covering fit is then one linear
program (cvxpy + Clarabel): minimize ``t`` subject to
``R_k^2 <= F(x_k) <= t R_k^2`` on the grid and ``F > 0`` (above a tiny floor)
on a grid extended two decades beyond the band, so that ``10 log10(t)`` is
the smallest excess in decibels over the envelope for those poles. The
constraint rows are divided by ``R_k^2`` and the columns equilibrated, so the
program is well scaled over many decades. The poles are placed by a
derivative-free search on their logarithms around log-spaced starting values
(the program is re-solved with the same compiled problem; parameters are
cvxpy ``Parameter`` objects). ``W`` is the stable minimum-phase spectral
factor of ``F``; it is checked on the grid before it is returned, and scaled
to touch the envelope exactly (this removes solver rounding).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

from ..exceptions import NumericalError, ParameterError

__all__ = ["CoveringWeight", "relative_deviation", "cover"]


@dataclass(frozen=True)
class CoveringWeight:
    """Result of :func:`cover`.

    Attributes
    ----------
    W : control.TransferFunction
        Stable, minimum-phase weight.
    f_hz : ndarray
        The grid.
    target : ndarray
        ``R(f)``, the envelope of relative deviations.
    excess_db : float
        ``max_f 20 log10(|W| / R)``: the largest margin above the envelope.
    min_ratio : float
        ``min_f |W| / R`` (1: covering, touching).
    order : int
        Number of poles of ``W``.

    Examples
    --------
    Obtained from :func:`cover`; here a first-order weight over the ``Kp`` family of
    Table 7.2 (0.83-1.17) around eq. (6.17):

    >>> import control
    >>> from rths_design.lti import frequency_response
    >>> from rths_design.uncertainty import kp_set
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> f = np.geomspace(1.0, 200.0, 40)
    >>> samples = [frequency_response(P, f)[0, 0] for P in kp_set(G).plants]
    >>> cw = cover(f, relative_deviation(frequency_response(G, f)[0, 0], samples), order=1)
    >>> cw.order, cw.min_ratio, round(cw.excess_db, 2)
    (1, 1.0, 3.63)
    >>> cw.W.den[0][0].round(2).tolist()                 # a pole near 10 Hz
    [1.0, 62.43]
    """

    W: control.TransferFunction
    f_hz: np.ndarray
    target: np.ndarray
    excess_db: float
    min_ratio: float
    order: int


def relative_deviation(nominal, samples) -> np.ndarray:
    """``max_i |G_i / G - 1|`` per frequency (``nominal``: ``(F,)``; ``samples``: ``(N, F)``).

    Parameters
    ----------
    nominal : array_like
        Complex response of the nominal plant, ``F`` frequencies (nonzero).
    samples : array_like
        Complex responses of the set, ``N x F`` (one row per member; a single row may be 1-D).

    Returns
    -------
    ndarray
        ``R(f)``, the ``F`` largest relative deviations (the target of :func:`cover`).

    Examples
    --------
    >>> relative_deviation([1.0, 2.0], [[1.1, 2.0], [0.8, 2.5j]]).round(4).tolist()
    [0.2, 1.6008]
    """
    g = np.asarray(nominal, dtype=complex)
    S = np.atleast_2d(np.asarray(samples, dtype=complex))
    if S.shape[1] != g.size:
        raise ParameterError("samples", f"must have {g.size} frequencies per row, got {S.shape[1]}")
    if np.any(g == 0) or not np.all(np.isfinite(S)) or not np.all(np.isfinite(g)):
        raise ParameterError("nominal", "responses must be finite and the nominal nonzero")
    return np.max(np.abs(S / g[None, :] - 1.0), axis=0)


class _Poles:
    """Real poles ``p`` and damped pairs ``(w_n, zeta)`` of a weight, sorted by frequency."""

    def __init__(self, real=(), pairs=()):
        fac = [(float(p), 1, 0.0) for p in real] + [(float(w), 2, float(z)) for w, z in pairs]
        self.factors = sorted(fac, key=lambda f: f[0])

    @property
    def degree(self) -> int:
        return sum(d for _, d, _ in self.factors)

    def denominator_s(self) -> np.ndarray:
        """``D(s)``: stable, monic."""
        D = np.ones(1)
        for w, d, z in self.factors:
            D = np.polymul(D, [1.0, w] if d == 1 else [1.0, 2 * z * w, w * w])
        return D

    def denominator_x(self) -> np.ndarray:
        """``|D(jw)|^2`` as a polynomial in ``x = w^2``."""
        D = np.ones(1)
        for w, d, z in self.factors:
            q = [1.0, w * w] if d == 1 else [1.0, (4 * z * z - 2) * w * w, w ** 4]
            D = np.polymul(D, q)
        return D

    def _pieces(self, x):
        """Per factor: its squared denominator and numerators of degree 0..d (bounded shapes)."""
        out = []
        for w, d, z in self.factors:
            w2 = w * w
            if d == 1:
                q = x + w2
                out.append((q, [np.full_like(x, w2), x]))
            else:
                q = (w2 - x) ** 2 + 4 * z * z * w2 * x
                out.append((q, [np.full_like(x, w2 * w2), 4 * z * z * w2 * x, x * x]))
        return out

    def basis(self, x) -> np.ndarray:
        """Columns ``b_i``, ``i = 0..degree``: the numerator of degree ``i`` taken as high-pass
        shapes for the lowest factors and low-pass shapes for the rest (a staircase), so that
        ``|W|^2 = sum z_i b_i`` needs no cancellation between large coefficients."""
        pieces = self._pieces(x)
        cols = []
        for i in range(self.degree + 1):
            col, used = np.ones_like(x), 0
            for q, nums in pieces:
                d = len(nums) - 1
                m = min(max(i - used, 0), d)
                col = col * nums[m] / q
                used += d
            cols.append(col)
        return np.column_stack(cols)

    def numerator_x(self, coef) -> np.ndarray:
        """``N(x)`` with ``|W|^2 = N(x) / denominator_x(x)`` for basis coefficients ``coef``."""
        N = np.zeros(1)
        for i, c in enumerate(coef):
            term, used = np.ones(1), 0
            for w, d, z in self.factors:
                w2 = w * w
                m = min(max(i - used, 0), d)
                if d == 1:
                    term = np.polymul(term, [w2] if m == 0 else [1.0, 0.0])
                else:
                    term = np.polymul(term, [[w2 * w2], [4 * z * z * w2, 0.0], [1.0, 0.0, 0.0]][m])
                used += d
            N = np.polyadd(N, c * term)
        return N


class _Program:
    """The linear program for fixed poles, compiled once (cvxpy parameters)."""

    def __init__(self, x, R, xe, floor, n):
        import cvxpy as cp
        self.cp = cp
        self.x, self.R, self.xe, self.floor = x, R, xe, floor
        self.A = cp.Parameter((x.size, n + 1))      # rows of basis / R^2, each scaled to max 1
        self.a = cp.Parameter(x.size, nonneg=True)  # the matching row scales
        self.E = cp.Parameter((xe.size, n + 1))
        self.e = cp.Parameter(xe.size, nonneg=True)
        self.z = cp.Variable(n + 1)
        self.t = cp.Variable()
        cons = [self.A @ self.z >= self.a, self.A @ self.z <= cp.multiply(self.a, self.t),
                self.E @ self.z >= self.e]
        self.prob = cp.Problem(cp.Minimize(self.t), cons)

    @staticmethod
    def _rows(M):
        m = np.maximum(np.max(np.abs(M), axis=1), 1e-300)
        return M / m[:, None], 1.0 / m

    def solve(self, poles: _Poles):
        """``(max/min of |W|^2 / R^2, coefficients)`` for these poles, or ``(inf, None)``."""
        Bx, Be = poles.basis(self.x), poles.basis(self.xe)
        B = Bx / self.R[:, None] ** 2
        scale = np.maximum(np.max(np.abs(B), axis=0), 1e-300)
        self.A.value, self.a.value = self._rows(B / scale)
        self.E.value, self.e.value = self._rows(Be / self.floor[:, None] / scale)
        try:
            self.prob.solve(solver=self.cp.CLARABEL)
        except self.cp.error.SolverError:
            return math.inf, None
        if self.prob.status not in ("optimal", "optimal_inaccurate") or self.z.value is None:
            return math.inf, None
        coef = self.z.value / scale
        F, Fe = Bx @ coef, Be @ coef
        if np.any(F <= 0) or np.any(Fe <= 0):
            return math.inf, None
        ratio = F / self.R ** 2
        return float(ratio.max() / ratio.min()), coef


def _spectral_factor(poles: _Poles, coef) -> control.TransferFunction:
    """Stable minimum-phase ``W`` with ``|W(jw)|^2 = N(w^2) / |D(jw)|^2``."""
    Npoly = np.trim_zeros(poles.numerator_x(coef), "f")
    deg = Npoly.size - 1
    spoly = np.zeros(2 * deg + 1)               # x = -s^2: s^(2i) carries N_i (-1)^i
    for i in range(deg + 1):
        spoly[2 * deg - 2 * i] = Npoly[deg - i] * (-1) ** i
    roots = np.roots(spoly) if deg else np.zeros(0)
    lhp = roots[roots.real < 0]
    if lhp.size != deg:
        raise NumericalError("the fitted magnitude touches zero on the imaginary axis")
    num = np.real(np.poly(lhp)) if deg else np.ones(1)
    den = poles.denominator_s()
    w0 = poles.factors[0][0]
    F0 = np.polyval(Npoly, w0 * w0) / np.polyval(poles.denominator_x(), w0 * w0)
    gain = math.sqrt(F0) / abs(np.polyval(num, 1j * w0) / np.polyval(den, 1j * w0))
    return control.tf(num * gain, den)


def cover(f_hz, target, order: int = 2, *, search: bool = True,
          resonant: bool = True) -> CoveringWeight:
    """A stable minimum-phase order-``order`` weight with ``|W(j 2 pi f)| >= target(f)``.

    Parameters
    ----------
    f_hz : array_like
        Grid (Hz), positive and increasing.
    target : array_like
        Envelope ``R(f) > 0`` (e.g. :func:`relative_deviation`).
    order : int
        Number of poles (1-8).
    search : bool
        Place the poles by a derivative-free search (default); otherwise keep
        them at their starting values.
    resonant : bool
        Also try structures with damped pole pairs (``zeta`` in 0.02-1; the
        envelope of a resonant plant has peaks that real poles cannot follow)
        and keep the tightest.

    Returns
    -------
    CoveringWeight
        ``W`` scaled to touch the envelope (``min_ratio = 1``) and its excess over it.

    Raises
    ------
    NumericalError
        When no weight of this order covers the target, or the spectral factor fails.

    Examples
    --------
    >>> import numpy as np
    >>> f = np.geomspace(0.1, 1000, 120)
    >>> R = np.abs(0.01 + 1j * f / 50) / np.abs(1 + 1j * f / 200)   # a first-order shape
    >>> cw = cover(f, R, order=1)
    >>> cw.min_ratio >= 1.0, cw.excess_db < 0.1
    (True, True)
    """
    f = np.asarray(f_hz, dtype=float)
    R = np.asarray(target, dtype=float)
    if f.ndim != 1 or f.size < 3 or np.any(f <= 0) or np.any(np.diff(f) <= 0) or not np.all(np.isfinite(f)):
        raise ParameterError("f_hz", "must be at least 3 positive increasing frequencies")
    if R.shape != f.shape or not np.all(np.isfinite(R)) or np.any(R <= 0):
        raise ParameterError("target", "must be positive finite numbers, one per frequency")
    if isinstance(order, bool) or not isinstance(order, int) or not 1 <= order <= 8:
        raise ParameterError("order", f"must be an integer 1-8, got {order!r}")
    w = 2 * np.pi * f
    x = w ** 2
    xe = np.concatenate([[0.0], np.geomspace(x[0] * 1e-4, x[-1] * 1e4, 200)])
    floor = np.where(xe < x[0], R[0] ** 2, R[-1] ** 2) * 1e-8
    prog = _Program(x, R, xe, floor, order)
    best = (math.inf, None, None)
    for pairs in range(0, (order if resonant else 0) // 2 + 1):
        nreal = order - 2 * pairs
        lo, hi = math.log(w[0]), math.log(w[-1])
        real0 = np.linspace(lo, hi, nreal + 2)[1:-1]
        # damped pairs start at the envelope's largest values, zeta 0.2
        peaks = np.argsort(R)[::-1]
        pair0 = [v for i in peaks[:pairs] for v in (math.log(w[i]), math.log(0.2 / 0.8))]

        def unpack(v, nreal=nreal, pairs=pairs):
            real = np.exp(v[:nreal])
            pr = [(math.exp(v[nreal + 2 * k]), 0.02 + 0.98 / (1 + math.exp(-v[nreal + 2 * k + 1])))
                  for k in range(pairs)]
            return _Poles(real, pr)

        def cost(v, unpack=unpack):
            t_, _ = prog.solve(unpack(v))
            return math.log(t_) if math.isfinite(t_) else 1e3

        v0 = np.concatenate([real0, pair0])
        v, fv = v0, cost(v0)
        if search:
            res = scipy.optimize.minimize(cost, v0, method="Nelder-Mead",
                                          options={"xatol": 1e-3, "fatol": 1e-5,
                                                   "maxfev": 200 * order})
            if res.fun < fv:
                v, fv = res.x, res.fun
        if fv < best[0]:
            t_, coef = prog.solve(unpack(v))
            if coef is not None:
                best = (fv, unpack(v), coef)
    _, poles, coef = best
    if coef is None:
        raise NumericalError(f"no order-{order} weight covers the target")
    W = _spectral_factor(poles, coef)
    mag = np.abs(np.polyval(W.num[0][0], 1j * w) / np.polyval(W.den[0][0], 1j * w))
    ratio = mag / R
    W = W * (1.0 / ratio.min())                     # touch the envelope exactly
    ratio = ratio / ratio.min()
    if np.any(np.roots(W.den[0][0]).real >= 0) or np.any(np.roots(W.num[0][0]).real > 0):
        raise NumericalError("the spectral factor is not stable and minimum phase")
    return CoveringWeight(W=W, f_hz=f, target=R, excess_db=float(20 * np.log10(ratio.max())),
                          min_ratio=float(ratio.min()), order=order)
