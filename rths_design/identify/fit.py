"""Rational transfer-function fits with fixed numbers of poles and zeros, phase included.

For measured responses ``H_k`` at ``w_k`` the model is
``G(s) = exp(-s tau) N(s) / D(s)``, ``D`` monic of degree ``poles`` and ``N``
of degree ``zeros``.

1. **Linear start** (Sanathanan & Koerner 1963): iterate the linearized
   least-squares problem ``N(jw) - H D(jw) ~ 0`` weighted by ``1/|D_prev|``
   (the first pass is Levy's), in frequency scaled by the band's geometric
   mean so that the powers stay near unity.
2. **Nonlinear refinement**: weighted least squares on the relative error
   ``(G - H) / (H eps)`` (``eps`` the FRF's relative standard error from its
   coherence; 1 without one), with ``D`` a product of second-order sections
   ``s^2 + e^a s + e^b`` (and one ``s + e^c`` for an odd count), so every
   iterate is stable; the numerator is free (zeros may be non-minimum phase).
   The Jacobian is analytic (``dG = -G dq/q`` for a section ``q``): finite
   differences cost one residual per parameter an iteration, 3x the time of
   a 10-pole fit that runs to the 2,000-evaluation cap
   (benchmarks/bench_identify.py).
3. **Delay** (optional): a grid search of ``tau`` with the linear start at
   each point (gradient fits from ``tau = 0`` get stuck in the phase's
   wraps), then ``tau`` refined with the rest in step 2.

Optional: a fixed DC gain (``N(0)/D(0) = g``), a frequency band, and for MIMO
responses either entry-by-entry fits (as eq. (8.4)) or one common denominator.
Reported fit quality: weighted chi-square per degree of freedom, maximum
magnitude error (relative) and phase error (degrees) in the band.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.optimize

from ..exceptions import InputError, NumericalError, ParameterError
from ..lti import frequency_response
from ..validation import check_rate
from .frf import Frf

__all__ = ["FitResult", "fit_rational", "fit_frf"]


@dataclass(frozen=True)
class FitResult:
    """A fitted transfer function and its quality in the band.

    Attributes
    ----------
    G : control.TransferFunction
        The fit without its delay (SISO or MIMO). :func:`fit_rational` given
        ``E`` responses returns them as one ``E x 1`` column over the common
        denominator.
    delay_s : float
        Fitted input delay (s; 0 when not fitted).
    f_hz : ndarray
        The band used (Hz): the frequencies actually fitted.
    chi2_dof : float
        Weighted chi-square per degree of freedom (about 1 for a fit at the noise level).
    max_magnitude_error : float
        ``max | |G| / |H| - 1 |`` in the band.
    max_phase_error_deg : float
        ``max |angle(G / H)|`` in the band (delay included).

    Examples
    --------
    :func:`fit_frf` returns one; here from a synthetic white-noise test of the
    plant of eq. (6.14) with a 1 ms input delay:

    >>> import control
    >>> from rths_design.identify import frf_from_records, white_noise_test
    >>> G = control.tf([2.59e9], [1, 6.12e2, 2.82e5, 4.59e7, 2.60e9])      # eq. (6.14)
    >>> frf = frf_from_records([white_noise_test(G, duration=8.0, seed=1, delay_s=1e-3)])
    >>> fit = fit_frf(frf, 4, band_hz=(1.0, 60.0), delay_max_s=2e-3)
    >>> round(fit.delay_s * 1e3, 2), round(fit.chi2_dof, 2), fit.f_hz.size       # ms
    (0.98, 0.54, 60)
    >>> fit.response([10.0]).shape
    (1, 1, 1)
    """

    G: control.TransferFunction
    delay_s: float
    f_hz: np.ndarray
    chi2_dof: float
    max_magnitude_error: float
    max_phase_error_deg: float

    def response(self, f_hz) -> np.ndarray:
        """``G(j w) exp(-j w tau)`` at frequencies ``f_hz`` (Hz), shape ``(p, m, len(f))``."""
        return frequency_response(self.G, f_hz) * np.exp(-2j * np.pi * np.asarray(f_hz) * self.delay_s)


def _count(name, v, limit=24):
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not 0 <= int(v) <= limit:
        raise ParameterError(name, f"must be an integer 0-{limit}, got {v!r}")
    return int(v)


def _sk(x, Hs, ws, npoles, nz, dc, iterations=12):
    """Sanathanan-Koerner on scaled points ``x = j w / w0``; shared monic denominator."""
    D = np.ones_like(x)
    a = np.zeros(npoles)
    bs = [np.zeros(nz + 1) for _ in Hs]
    Vd = x[:, None] ** np.arange(npoles)[None, :]          # a_0 .. a_{np-1}
    Vn = x[:, None] ** np.arange(nz + 1)[None, :]          # b_0 .. b_nz
    xn = x ** npoles
    for _ in range(iterations):
        rows, rhs = [], []
        ne = len(Hs)
        for e, (H, w) in enumerate(zip(Hs, ws)):
            scale = (w / np.abs(D))[:, None]
            # unknowns: [a (np), b_e (nz+1) for each entry]
            blocks = [np.zeros((x.size, nz + 1)) for _ in range(ne)]
            if dc is not None:      # b_0 = g_e a_0: move b_0 into the a_0 column
                blocks[e] = Vn[:, 1:].copy()
                Ad = -H[:, None] * Vd
                Ad[:, 0] += dc[e]
                row = np.hstack([Ad] + [blk if i == e else np.zeros((x.size, nz)) for i, blk in
                                        enumerate(blocks)])
            else:
                blocks[e] = Vn
                row = np.hstack([-H[:, None] * Vd] + blocks)
            rows.append(row * scale)
            rhs.append(H * xn * scale[:, 0])
        M = np.vstack(rows)
        r = np.concatenate(rhs)
        Mr = np.vstack([M.real, M.imag])
        rr = np.concatenate([r.real, r.imag])
        sol, *_ = np.linalg.lstsq(Mr, rr, rcond=None)
        a = sol[:npoles]
        nb = nz if dc is not None else nz + 1
        bs = []
        for e in range(ne):
            b = sol[npoles + e * nb: npoles + (e + 1) * nb]
            bs.append(np.concatenate([[dc[e] * a[0] if npoles else dc[e]], b]) if dc is not None else b)
        D = np.polyval(np.concatenate([[1.0], a[::-1]]), x)
    return a, bs


def _sections_from_roots(roots):
    """Stable second-order sections ``(c1, c0)`` (and a first-order ``c0``) from roots."""
    r = np.where(roots.real > 0, -roots.conj(), roots)     # reflect unstable roots for the start
    r = np.where(np.abs(r.real) < 1e-6 * np.abs(r) + 1e-12, r - 1e-3 * np.abs(r) - 1e-9, r)
    cplx = [z for z in r if z.imag > 1e-9 * abs(z)]
    real = sorted([z.real for z in r if abs(z.imag) <= 1e-9 * abs(z)])
    quads = [(-2 * z.real, abs(z) ** 2) for z in cplx]
    while len(real) >= 2:
        p1, p2 = real.pop(0), real.pop(0)
        quads.append((-(p1 + p2), p1 * p2))
    first = -real[0] if real else None
    return quads, first


def _section_coefficients(theta):
    """``e^theta`` clipped to ``e^+/-60`` (no overflow in a trial step), and its derivative (0 where clipped)."""
    th = np.asarray(theta, dtype=float)
    e = np.exp(np.clip(th, -60.0, 60.0))
    return e, e * (np.abs(th) < 60.0)


def _den_from_params(theta, nq, has_first):
    e, _ = _section_coefficients(theta)
    D = np.ones(1)
    for i in range(nq):         # np.convolve is np.polymul without its poly1d overhead (monic: nothing to trim)
        D = np.convolve(D, [1.0, e[2 * i], e[2 * i + 1]])
    if has_first:
        D = np.convolve(D, [1.0, e[2 * nq]])
    return D


def fit_rational(f_hz, H, poles, zeros=0, *, weights=None, dc_gain=None, delay_max_s: float = 0.0,
                 delay_step_s: float = 5e-5, band_hz=None) -> FitResult:
    """Fit ``exp(-s tau) N(s)/D(s)`` to one or several responses sharing ``D`` (module docstring).

    Parameters
    ----------
    f_hz : array_like
        Frequencies (Hz).
    H : array_like
        ``(F,)`` response, or ``(E, F)`` responses fitted with one common denominator.
    poles, zeros : int
        Numbers of poles and zeros.
    weights : array_like, optional
        Relative standard errors ``eps`` (same shape as ``H``); residuals are ``(G - H)/(H eps)``.
    dc_gain : float or sequence, optional
        Fix ``G(0)`` (one value per response).
    delay_max_s : float
        Fit an input delay in ``[0, delay_max_s]`` (0: no delay).
    delay_step_s : float
        Grid step of the delay search (s).
    band_hz : (lo, hi), optional
        Fit only the frequencies with ``lo <= f <= hi`` (Hz).

    Returns
    -------
    FitResult
        ``G`` is a SISO transfer function, or a list of them (one per
        response, sharing the denominator) when ``H`` holds several responses.

    Examples
    --------
    >>> import numpy as np, control
    >>> G = control.tf([2.59e9], [1, 612, 2.82e5, 4.59e7, 2.60e9])      # seed eq. (6.14)
    >>> f = np.geomspace(1, 100, 200)
    >>> H = G(2j * np.pi * f)
    >>> fit = fit_rational(f, H, 4)
    >>> bool(np.allclose(np.sort_complex(fit.G.poles()), np.sort_complex(G.poles()), rtol=1e-6))
    True
    """
    f = np.asarray(f_hz, dtype=float)
    Hs = np.atleast_2d(np.asarray(H, dtype=complex))
    npoles, nz = _count("poles", poles), _count("zeros", zeros)
    if npoles == 0:
        raise ParameterError("poles", "fit at least one pole")
    if nz > npoles:
        raise ParameterError("zeros", f"{nz} zeros with {npoles} poles is improper")
    if f.ndim != 1 or Hs.shape[1] != f.size or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise InputError("frequencies must be positive and match the responses")
    if not np.all(np.isfinite(Hs)) or np.any(Hs == 0):
        raise InputError("the responses must be finite and nonzero")
    if band_hz is not None:
        lo, hi = band_hz
        k = (f >= lo) & (f <= hi)
        f, Hs = f[k], Hs[:, k]
        if weights is not None:
            weights = np.atleast_2d(weights)[:, k]
    E = Hs.shape[0]
    nparams = npoles + E * (nz + 1 - (dc_gain is not None)) + (delay_max_s > 0)
    if 2 * f.size * E <= nparams:
        raise InputError(f"{f.size} frequency points are too few for {npoles} poles and {nz} zeros "
                         f"(need more than {nparams // 2 // E + 1})")
    eps = np.ones_like(Hs.real) if weights is None else np.atleast_2d(np.asarray(weights, dtype=float))
    if eps.shape != Hs.shape or not np.all(np.isfinite(eps)) or np.any(eps <= 0):
        raise ParameterError("weights", "must be positive finite relative errors, one per point")
    dc = None if dc_gain is None else np.broadcast_to(np.asarray(dc_gain, dtype=float), (E,)).copy()
    w = 2 * np.pi * f
    w0 = math.sqrt(w[0] * w[-1])
    x = 1j * w / w0
    ws = [1.0 / (np.abs(Hs[e]) * eps[e]) for e in range(E)]

    def sk_at(tau):
        Hd = Hs * np.exp(1j * w * tau)[None, :]
        a, bs = _sk(x, list(Hd), ws, npoles, nz, dc)
        D = np.polyval(np.concatenate([[1.0], a[::-1]]), x)
        res = sum(np.sum(np.abs((np.polyval(b[::-1], x) / D - Hd[e]) * ws[e]) ** 2) for e, b in enumerate(bs))
        return res, a, bs

    if delay_max_s > 0:
        grid = np.arange(0.0, delay_max_s + 0.5 * delay_step_s, delay_step_s)
        scores = [sk_at(t)[0] for t in grid]
        tau0 = float(grid[int(np.argmin(scores))])
    else:
        tau0 = 0.0
    _, a, bs = sk_at(tau0)
    quads, first = _sections_from_roots(np.roots(np.concatenate([[1.0], a[::-1]])))
    nq, has_first = len(quads), first is not None
    theta0 = [v for c1, c0 in quads for v in (math.log(c1), math.log(c0))] + ([math.log(first)] if has_first else [])
    # numerators, re-solved for the stable denominator (linear given D)
    Ds = np.polyval(_den_from_params(theta0, nq, has_first), x)
    num0 = []
    for e in range(E):
        Hd = Hs[e] * np.exp(1j * w * tau0)
        V = x[:, None] ** np.arange(nz + 1)[None, :] / Ds[:, None] * ws[e][:, None]
        if dc is not None:
            b0 = dc[e] * np.polyval(_den_from_params(theta0, nq, has_first), 0.0)
            rhs = (Hd - b0 / Ds) * ws[e]
            sol, *_ = np.linalg.lstsq(np.vstack([V[:, 1:].real, V[:, 1:].imag]),
                                      np.concatenate([rhs.real, rhs.imag]), rcond=None)
            num0.append(sol)
        else:
            rhs = Hd * ws[e]
            sol, *_ = np.linalg.lstsq(np.vstack([V.real, V.imag]), np.concatenate([rhs.real, rhs.imag]),
                                      rcond=None)
            num0.append(sol)
    nb = len(num0[0])
    p0 = np.concatenate([theta0] + num0 + ([[tau0]] if delay_max_s > 0 else []))
    nth = len(theta0)

    def model(p):
        """``(G, D coefficients, D(x), exp(-j w tau))`` at the parameters ``p``."""
        Dc = _den_from_params(p[:nth], nq, has_first)
        Dv = np.polyval(Dc, x)
        z = np.exp(-1j * w * (p[-1] if delay_max_s > 0 else 0.0))
        out = []
        for e in range(E):
            b = p[nth + e * nb: nth + (e + 1) * nb]
            if dc is not None:
                b = np.concatenate([[dc[e] * Dc[-1]], b])
            out.append(np.polyval(b[::-1], x) / Dv * z)
        return np.array(out), Dc, Dv, z

    def resid(p):
        r = (model(p)[0] - Hs) / (Hs * eps)
        return np.concatenate([r.real.ravel(), r.imag.ravel()])

    def jac(p):
        """Analytic Jacobian of ``resid`` (columns: section parameters, numerators, delay)."""
        G, Dc, Dv, z = model(p)
        ex, ev = _section_coefficients(p[:nth])
        inv_D = z / Dv
        dG = np.zeros((E, x.size, p.size), dtype=complex)
        for i in range(nq):                                 # dG = -G dq / q for the section q
            q = x * x + ex[2 * i] * x + ex[2 * i + 1]
            dG[:, :, 2 * i] = -G * (ev[2 * i] * x / q)[None, :]
            dG[:, :, 2 * i + 1] = -G * (ev[2 * i + 1] / q)[None, :]
        if has_first:
            dG[:, :, 2 * nq] = -G * (ev[2 * nq] / (x + ex[2 * nq]))[None, :]
        if dc is not None:          # b_0 = g D(0), and D(0) is the product of the constant terms
            for k in [2 * i + 1 for i in range(nq)] + ([2 * nq] if has_first else []):
                if ev[k]:
                    dG[:, :, k] += (dc * Dc[-1])[:, None] * inv_D[None, :]
        k0 = 1 if dc is not None else 0
        for e in range(E):
            for j in range(nb):
                dG[e, :, nth + e * nb + j] = x ** (j + k0) * inv_D
        if delay_max_s > 0:
            dG[:, :, -1] = -1j * w[None, :] * G
        J = dG / (Hs * eps)[:, :, None]
        return np.concatenate([J.real.reshape(-1, p.size), J.imag.reshape(-1, p.size)])

    lb = np.full(p0.size, -np.inf)
    ub = np.full(p0.size, np.inf)
    if delay_max_s > 0:
        lb[-1], ub[-1] = 0.0, delay_max_s
        p0[-1] = min(max(p0[-1], 0.0), delay_max_s)
    sol = scipy.optimize.least_squares(resid, p0, jac=jac, bounds=(lb, ub), method="trf", x_scale="jac",
                                       max_nfev=2000, xtol=1e-12, ftol=1e-12)
    if not np.all(np.isfinite(sol.x)):
        raise NumericalError("the nonlinear fit diverged")
    Gm, Dc = model(sol.x)[:2]
    tau = float(sol.x[-1]) if delay_max_s > 0 else 0.0
    # back to s: coefficients of x = s / w0
    nd = Dc.size - 1
    den = Dc / w0 ** np.arange(nd, -1, -1)
    nums = []
    for e in range(E):
        b = sol.x[nth + e * nb: nth + (e + 1) * nb]
        if dc is not None:
            b = np.concatenate([[dc[e] * Dc[-1]], b])
        bd = b[::-1]
        nums.append(bd / w0 ** np.arange(bd.size - 1, -1, -1))
    lead = den[0]
    dof = max(1, 2 * Hs.size - sol.x.size)
    chi2 = float(np.sum(sol.fun ** 2) / dof)
    ratio = Gm / Hs
    if E == 1:
        G = control.tf(nums[0] / lead, den / lead)
    else:                                       # one column of E entries over the common denominator
        G = control.tf([[n / lead] for n in nums], [[den / lead] for _ in nums])
    return FitResult(G=G, delay_s=tau, f_hz=f, chi2_dof=chi2,
                     max_magnitude_error=float(np.max(np.abs(np.abs(ratio) - 1))),
                     max_phase_error_deg=float(np.degrees(np.max(np.abs(np.angle(ratio))))))


def fit_frf(frf: Frf, poles, zeros=0, *, band_hz=None, common_denominator: bool = False,
            use_coherence: bool = True, dc_gain=None, delay_max_s: float = 0.0,
            hold_fs: float | None = None) -> FitResult:
    """Fit an estimated FRF: SISO, MIMO entry by entry (``poles``/``zeros`` may be ``p x m``
    arrays), or MIMO with one common denominator.

    The weights are the FRF's relative standard errors (from its coherence)
    when ``use_coherence``; bins with infinite error are dropped.

    A record of a D/A-driven actuator measures the continuous plant behind the
    converter's zero-order hold: in band, ``H(f) = G(j w) h(j w)`` with
    ``h(s) = (1 - exp(-s T)) / (s T)`` (half a sample of delay and a sinc
    roll-off). Every later stage puts that hold back (the ZOH discretization of
    the sampled loop, the simulator, :func:`~rths_design.plants.predict`), so a
    fit that absorbed it would count it twice. ``hold_fs`` divides ``h`` out of
    the FRF first (``T = 1 / hold_fs``), leaving the continuous ``G``. The
    aliased images the division ignores are ``|G(j(w_s - w))| / |G(j w)|`` of
    the response, below 1e-4 in band for the seed's fourth-order plants at
    1024 Hz (their roll-off is 80 dB a decade).

    Parameters
    ----------
    frf : Frf
        The estimate (:func:`~rths_design.identify.estimate_frf` and friends).
    poles, zeros : int or array_like of int
        Numbers of poles and zeros; for MIMO one count for all entries or a
        ``p x m`` array of them (one count only with ``common_denominator``).
    band_hz : (lo, hi), optional
        Fit only ``lo <= f <= hi`` (Hz), ``0 < lo < hi``.
    common_denominator : bool
        MIMO: fit every entry with one shared denominator instead of entry by
        entry (each entry its own transfer function, as eq. (8.4)).
    use_coherence : bool
        Weight by the FRF's relative standard errors; else every bin equally.
    dc_gain : float, optional
        Fix ``G(0)`` (SISO only; refused for MIMO fits).
    delay_max_s : float
        Fit an input delay in ``[0, delay_max_s]`` (s); SISO or common
        denominator (refused entry by entry).
    hold_fs : float, optional
        The rate (Hz) of the zero-order hold the commands went through (the
        record's rate for a command updated every tick): divided out before the
        fit. ``None`` for records without a hold (a continuous command, or
        :func:`~rths_design.identify.white_noise_test`'s exact periodic responses).

    Returns
    -------
    FitResult
        ``G`` a SISO or ``p x m`` transfer function; for entry-by-entry fits
        ``chi2_dof`` is the mean and the errors the largest over the entries.

    Raises
    ------
    InputError
        Fewer than 3 usable bins, or too few points for the parameter count.
    ParameterError
        A bad band, or several pole or zero counts with ``common_denominator``.

    Examples
    --------
    The plant of eq. (6.14) from a synthetic 8 s white-noise test:

    >>> import control, numpy as np
    >>> from rths_design.identify import frf_from_records, white_noise_test
    >>> G = control.tf([2.59e9], [1, 6.12e2, 2.82e5, 4.59e7, 2.60e9])      # eq. (6.14)
    >>> frf = frf_from_records([white_noise_test(G, duration=8.0, seed=1)])
    >>> fit = fit_frf(frf, 4, band_hz=(1.0, 60.0))
    >>> np.sort(np.abs(fit.G.poles()) / (2 * np.pi)).round(1).tolist()       # Hz; true 19.1, 67.7
    [19.1, 19.1, 67.8, 67.8]
    >>> round(float(fit.G.dcgain()), 3), round(fit.max_phase_error_deg, 1)
    (0.994, 0.9)

    A 2 x 2 plant, one pole per entry, with one common denominator:

    >>> den = [0.01, 1.0]
    >>> G2 = control.tf([[[1.0], [0.5]], [[0.5], [2.0]]], [[den, den], [den, den]])
    >>> recs = [white_noise_test(G2, duration=8.0, seed=s, actuator=j) for j, s in ((0, 1), (1, 2))]
    >>> frf2 = frf_from_records(recs)
    >>> fit2 = fit_frf(frf2, 1, band_hz=(1.0, 50.0), common_denominator=True)
    >>> np.round(fit2.G.dcgain(), 2).tolist()
    [[1.0, 0.5], [0.5, 2.0]]
    """
    f, H, err = frf.f_hz, frf.H, frf.std_error
    if band_hz is not None:
        lo, hi = band_hz
        if not 0 < lo < hi:
            raise ParameterError("band_hz", f"must satisfy 0 < lo < hi, got {band_hz}")
        frf = frf.band(lo, hi)
        f, H, err = frf.f_hz, frf.H, frf.std_error
    if hold_fs is not None:
        hold_fs = check_rate(hold_fs, "hold_fs")
        if f[-1] > hold_fs / 2 * (1 + 1e-9):
            raise ParameterError("hold_fs", f"{hold_fs:g} Hz puts the FRF's {f[-1]:g} Hz above its Nyquist frequency")
        sT = 2j * np.pi * f / hold_fs
        H = H / ((1.0 - np.exp(-sT)) / sT)
    p, m = H.shape[:2]
    eps = np.where(np.isfinite(err), err, np.nan) if use_coherence else np.ones_like(err)
    keep = np.all(np.isfinite(eps), axis=(0, 1)) & np.all(eps > 0, axis=(0, 1)) & np.all(H != 0, axis=(0, 1))
    if keep.sum() < 3:
        raise InputError("fewer than 3 usable frequency bins (coherence too low or the band too narrow)")
    f, H, eps = f[keep], H[..., keep], eps[..., keep]
    P = np.broadcast_to(np.asarray(poles), (p, m))
    Z = np.broadcast_to(np.asarray(zeros), (p, m))
    if p == m == 1:
        return fit_rational(f, H[0, 0], int(P[0, 0]), int(Z[0, 0]), weights=eps[0, 0], dc_gain=dc_gain,
                            delay_max_s=delay_max_s)
    if dc_gain is not None:
        raise ParameterError("dc_gain", "is fitted for SISO plants only")
    if common_denominator:
        if len(set(P.ravel().tolist())) != 1 or len(set(Z.ravel().tolist())) != 1:
            raise ParameterError("poles", "a common denominator needs one pole and one zero count")
        r = fit_rational(f, H.reshape(p * m, -1), int(P[0, 0]), int(Z[0, 0]),
                         weights=eps.reshape(p * m, -1), delay_max_s=delay_max_s)
        nums = [[r.G.num[i * m + j][0] for j in range(m)] for i in range(p)]
        dens = [[r.G.den[i * m + j][0] for j in range(m)] for i in range(p)]
        return FitResult(G=control.tf(nums, dens), delay_s=r.delay_s, f_hz=f, chi2_dof=r.chi2_dof,
                         max_magnitude_error=r.max_magnitude_error,
                         max_phase_error_deg=r.max_phase_error_deg)
    if delay_max_s:
        raise ParameterError("delay_max_s", "an input delay is fitted for SISO plants or with common_denominator")
    fits = [[fit_rational(f, H[i, j], int(P[i, j]), int(Z[i, j]), weights=eps[i, j])
             for j in range(m)] for i in range(p)]
    nums = [[fits[i][j].G.num[0][0] for j in range(m)] for i in range(p)]
    dens = [[fits[i][j].G.den[0][0] for j in range(m)] for i in range(p)]
    flat = [x for row in fits for x in row]
    return FitResult(G=control.tf(nums, dens), delay_s=0.0, f_hz=f,
                     chi2_dof=float(np.mean([x.chi2_dof for x in flat])),
                     max_magnitude_error=max(x.max_magnitude_error for x in flat),
                     max_phase_error_deg=max(x.max_phase_error_deg for x in flat))
