"""Pre-compensator ``W`` with ``G W = Gd R``: the first step of seed Sec. 6.2.

The seed asks for ``W = G^-1 Gd`` (step 1 of Sec. 6.2) and notes that it is
non-causal. **Decision**: we use the exact inverse made proper by a roll-off,

    W(s) = G(s)^-1 Gd(s) R(s),    R(s) = (w_r / (s + w_r))^k,

with the smallest ``k`` that makes every entry of ``W`` proper and ``w_r``
chosen by the caller (``rolloff_hz``). The shaped plant is then exactly
``G W = Gd R``: the target loop up to a roll-off far above the tracking band,
rather than a magnitude-only fit (MATLAB loopsyn's approach), so the phase of
the loop is known exactly in the band where tracking matters. It needs a
stable plant whose zeros (transmission zeros for MIMO) are off the imaginary
axis:

- Right half-plane zeros (for MIMO: roots of ``det G``, the transmission
  zeros) cannot be inverted. They are reflected into the left half-plane in
  ``det G`` only: ``W = adj(G) Gd R / det_mp(G)``, so that
  ``G W = B Gd R`` with the *scalar* all-pass ``B = det G / det_mp G``
  (``|B| = 1``, ``B(0) = 1``). The loop stays decoupled and only gains the
  phase lag that is inherent to the plant. (The identified two-floor plant of
  seed eq. (8.4) has such a zero near 3.3 kHz, far above the loop's band.)

The rational algebra is done with ``s`` scaled by ``w_r`` so that the
coefficients of products of several 4th-order plant entries stay near unity;
coefficients below ``1e-12`` of a polynomial's largest are treated as
rounding and stripped. The realization is minimal to that tolerance.

A multi-channel plant given in state space (a physical or coupled model, eight
states and ten decades between its pressure and displacement units) is inverted
in state space instead, where no polynomial of its entries is formed (:func:`_state_space_inverse`,
the inverse of Silverman's structure algorithm): with relative degrees ``r_i``
of the outputs and the decoupling matrix ``E`` (rows ``C_i A^(r_i - 1) B``),
``u = E^-1 (y_F^(r) - C* x + sum a (y_F^(j) - C_i A^j x))`` drives a copy of
the plant so that its output is ``y_F = Gd R w``; the error terms place the
copy's tracking error at ``-w_r`` (its modes are uncontrollable from ``w`` and
removed). Its poles are then the plant's transmission zeros; when one is in
the right half-plane, ``E`` is singular, or ``G W`` misses ``Gd R`` by more than
``1e-8`` (relative, :func:`shaping_error`: a small Markov parameter taken for the
relative degree), the rational path above is taken. A single-channel plant
always takes the rational path (its one polynomial division is exact), whatever
form it is given in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import permutations

import control
import numpy as np

from ..exceptions import InputError, NumericalError, ParameterError
from ..lti import balance, frequency_response
from ..polynomial import degree, is_zero, strip
from ..validation import as_statespace
from ._checks import describe_mode

__all__ = ["Precompensator", "inverse_precompensator", "rolloff"]

_STRIP = 1e-12
_MAX_CHANNELS = 3
#: Highest relative degree of a plant the inverse is formed for (an actuator has 3-5).
_MAX_RELATIVE_DEGREE = 16
#: The state-space inverse is kept only when ``G W`` meets ``Gd R`` to this (relative).
_STATE_SPACE_ACCURACY = 1e-8


@dataclass(frozen=True)
class Precompensator:
    """Result of :func:`inverse_precompensator`.

    Attributes
    ----------
    W : control.StateSpace
        The pre-compensator (``m x m``), stable and proper.
    shaped : control.StateSpace
        ``Gd R`` (times the all-pass ``B`` for reflected zeros): what ``G W`` equals.
    rolloff_hz : float
        Roll-off frequency ``w_r / (2 pi)``.
    rolloff_order : int
        ``k``, the number of roll-off poles.
    reflected_zeros : tuple of complex
        Right half-plane (transmission) zeros of the plant that were reflected, rad/s.

    Examples
    --------
    Obtained from :func:`inverse_precompensator`; a plant with a right half-plane zero at
    1000 rad/s and the target loop of eq. (6.16):

    >>> import control
    >>> s = control.tf('s')
    >>> Gd = control.tf([2.39e5], [1, 628.32, 3.95e3])                 # seed eq. (6.16)
    >>> pre = inverse_precompensator(1e4 * (1 - s / 1000) / (s + 100) ** 2, Gd, 200.0)
    >>> [round(z.real, 3) for z in pre.reflected_zeros], pre.rolloff_order, pre.W.nstates
    ([1000.0], 0, 3)
    """

    W: control.StateSpace
    shaped: control.StateSpace
    rolloff_hz: float
    rolloff_order: int
    reflected_zeros: tuple


def rolloff(rolloff_hz: float, order: int) -> control.TransferFunction:
    """``R(s) = (w_r / (s + w_r))^order`` with unit DC gain.

    Parameters
    ----------
    rolloff_hz : float
        Corner ``w_r / (2 pi)`` (Hz) of each pole.
    order : int
        Number of poles ``k``; 0 gives ``R = 1``.

    Returns
    -------
    control.TransferFunction
        ``R(s)``.

    Examples
    --------
    >>> R = rolloff(100.0, 2)
    >>> float(R.dcgain())
    1.0
    >>> R4 = rolloff(400.0, 2)                # its lag at 25 Hz: 2 atan(25 / 400)
    >>> round(float(np.degrees(np.angle(complex(R4(2j * math.pi * 25.0))))), 2)
    -7.15
    """
    w = 2 * math.pi * float(rolloff_hz)
    return control.tf([w ** order], np.poly(np.full(order, -w)).real) if order else control.tf(1, 1)


def _scaled(p, w0: float) -> np.ndarray:
    """Coefficients of ``p(w0 x)`` in ``x`` (descending)."""
    p = strip(p)
    n = p.size - 1
    return p * w0 ** np.arange(n, -1, -1.0)


def _clean(p) -> np.ndarray:
    p = strip(p)
    big = np.max(np.abs(p)) if p.size else 0.0
    if big == 0.0:
        return np.zeros(1)
    p = p / big
    keep = np.flatnonzero(np.abs(p) > _STRIP)
    return p[keep[0]:] * big if keep.size else np.zeros(1)


def _normalize(num, den):
    num, den = _clean(num), _clean(den)
    lead = den[0]
    return num / lead, den / lead


def _prod(polys) -> np.ndarray:
    out = np.ones(1)
    for q in polys:
        out = np.polymul(out, q)
    return out


def _common_denominator(entries):
    """``(N, D)`` with ``entries[i][j] = N[i][j] / D``; ``D`` is the product of the distinct dens."""
    dens: list[np.ndarray] = []
    for row in entries:
        for _, d in row:
            if not any(d.shape == e.shape and np.array_equal(d, e) for e in dens):
                dens.append(d)
    N = [[np.polymul(n, _prod(e for e in dens if not (e.shape == d.shape and np.array_equal(e, d))))
          for n, d in row] for row in entries]
    return N, _prod(dens)


def _poly_det(M) -> np.ndarray:
    """Determinant of a small polynomial matrix (Leibniz formula)."""
    n = len(M)
    total = np.zeros(1)
    for perm in permutations(range(n)):
        inversions = sum(perm[i] > perm[j] for i in range(n) for j in range(i + 1, n))
        term = np.array([(-1.0) ** inversions])
        for i in range(n):
            term = np.polymul(term, M[i][perm[i]])
        total = np.polyadd(total, term)
    return total


def _minor(M, i, j):
    return [[M[r][c] for c in range(len(M)) if c != j] for r in range(len(M)) if r != i]


def _exact_div(a, b, what: str) -> np.ndarray:
    q, r = np.polydiv(a, b)
    if np.linalg.norm(r) > 1e-8 * max(np.linalg.norm(a), 1e-300):
        raise NumericalError(f"the plant's common denominator does not divide {what} to "
                             "working precision: the inverse cannot be formed accurately")
    return q


def _inverse(Ge):
    """``G^-1 = P / q``: a polynomial matrix over one scalar polynomial (scaled ``s``).

    With ``G = N / D`` (common denominator), ``G^-1 = D adj(N) / det(N)``;
    ``det N`` is divisible by ``D^(m-1)`` and each cofactor by ``D^(m-2)``,
    which leaves ``q = det(N) / D^(m-1)``, whose roots are the transmission
    zeros of ``G``.
    """
    m = len(Ge)
    N, D = _common_denominator(Ge)
    if m == 1:
        return [[D]], N[0][0]
    q = _exact_div(_poly_det(N), _prod([D] * (m - 1)), "the determinant")
    P = [[None] * m for _ in range(m)]
    for i in range(m):
        for j in range(m):
            cof = (-1.0) ** (i + j) * _poly_det(_minor(N, j, i))
            P[i][j] = cof if m == 2 else _exact_div(cof, _prod([D] * (m - 2)), "a cofactor")
    return P, q


def _entries(sys, w0):
    """Entries of ``sys`` as scaled ``(num, den)`` pairs, each entry realized on its own.

    (A MIMO state-space converted as a whole gets one common denominator per
    column, which multiplies the degrees in the determinant; each entry is
    therefore converted separately and its cancelled modes removed.)
    """
    out = []
    for r in range(sys.noutputs):
        row = []
        for c in range(sys.ninputs):
            if isinstance(sys, control.TransferFunction):
                row.append(_normalize(_scaled(sys.num[r][c], w0), _scaled(sys.den[r][c], w0)))
                continue
            # time scaled (s -> w0 x) before the polynomials are formed; the modes an entry
            # does not see are removed only when that leaves its response (a fit with a pole
            # five decades above the others loses real modes to minreal's tolerance)
            sub = control.ss(sys.A / w0, sys.B[:, [c]] / w0, sys.C[[r], :], sys.D[[r], [c]])
            e = control.tf(sub)
            if sub.nstates:
                small = control.tf(control.minreal(sub, tol=1e-8, verbose=False))
                x = 1j * np.logspace(-3, 2, 60)
                ref = frequency_response(sub, x.imag / (2 * math.pi))[0, 0]
                got = np.polyval(small.num[0][0], x) / np.polyval(small.den[0][0], x)
                if np.max(np.abs(got - ref)) <= 1e-9 * max(np.max(np.abs(ref)), 1e-300):
                    e = small
            row.append(_normalize(e.num[0][0], e.den[0][0]))
        out.append(row)
    return out


def inverse_precompensator(G, Gd, rolloff_hz: float, *, extra_order: int = 0) -> Precompensator:
    """``W = G^-1 Gd R`` made proper by a roll-off (module docstring for the method).

    Parameters
    ----------
    G : LTI
        Square, stable, continuous plant (``m x m``, at most 3 channels).
    Gd : LTI
        Target loop shape, ``m x m`` (diagonal for decoupling, seed eq. (8.5)).
    rolloff_hz : float
        Roll-off frequency of ``R`` (Hz).
    extra_order : int
        Roll-off poles beyond the minimum (``W`` then rolls off itself).

    Returns
    -------
    Precompensator

    Raises
    ------
    InputError
        Non-square or unstable plant, (transmission) zeros on the imaginary
        axis, or a singular plant.
    NumericalError
        The inverse cannot be formed to working precision.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> Gd = control.tf([2.39e5], [1, 628.32, 3.95e3])                 # seed eq. (6.16)
    >>> pre = inverse_precompensator(G, Gd, 200.0)
    >>> pre.rolloff_order, pre.W.nstates
    (2, 4)
    """
    P = as_statespace(G, "G", square=True)
    T = as_statespace(Gd, "Gd", square=True)
    m = P.ninputs
    if T.ninputs != m:
        raise ParameterError("Gd", f"must be {m}x{m} like the plant, got {T.noutputs}x{T.ninputs}")
    if m > _MAX_CHANNELS:
        raise ParameterError("G", f"the exact-inverse pre-compensator supports up to "
                                  f"{_MAX_CHANNELS} channels, got {m}")
    if not (isinstance(rolloff_hz, (int, float)) and math.isfinite(rolloff_hz) and rolloff_hz > 0):
        raise ParameterError("rolloff_hz", f"must be a positive number of Hz, got {rolloff_hz!r}")
    if not (isinstance(extra_order, int) and 0 <= extra_order <= 8):
        raise ParameterError("extra_order", f"must be an integer 0-8, got {extra_order!r}")
    rel = _plant_relative_degree(G, P)
    if rel > _MAX_RELATIVE_DEGREE:
        raise InputError(f"the plant has relative degree {rel}: the inverse pre-compensator needs as many "
                         f"roll-off poles and supports at most {_MAX_RELATIVE_DEGREE}")
    poles = P.poles()
    if poles.size and np.max(poles.real) >= 0:
        bad = poles[np.argmax(poles.real)]
        raise InputError(f"the plant has a pole at {describe_mode(bad)}: the inverse "
                         "pre-compensator would cancel it (stabilize the actuator first)")
    if isinstance(G, control.StateSpace) and m > 1:
        pre = _state_space_inverse(P, T, float(rolloff_hz), extra_order)
        if pre is not None:
            err = shaping_error(P, pre)
            if err <= _STATE_SPACE_ACCURACY:
                return pre
            try:                                      # the more accurate of the two
                other = _rational_inverse(G, Gd, P, T, float(rolloff_hz), extra_order)
            except (InputError, NumericalError):
                return pre
            return other if shaping_error(P, other) < err else pre
    return _rational_inverse(G, Gd, P, T, float(rolloff_hz), extra_order)


def _rational_inverse(G, Gd, P: control.StateSpace, T: control.StateSpace, rolloff_hz: float,
                      extra_order: int) -> Precompensator:
    """The rational path of the module docstring (polynomial entries, exact division)."""
    m = P.ninputs
    w0 = 2 * math.pi * float(rolloff_hz)
    Ge = _entries(G if isinstance(G, control.TransferFunction) else P, w0)
    Gde = _entries(Gd if isinstance(Gd, control.TransferFunction) else T, w0)
    P_inv, q = _inverse(Ge)
    q = _clean(q)
    if not np.any(q):
        raise InputError("the plant is singular (its determinant is identically zero)")
    z = np.roots(q) if q.size > 1 else np.zeros(0)
    _refuse_axis_zeros(z, w0, mimo=m > 1)
    reflected = [complex(v) * w0 for v in z if v.real > 0]
    if reflected:
        q = _reflect(q, z)
    Nd, Dd = _common_denominator(Gde)
    num = [[_prod_sum(P_inv[i], [Nd[k][j] for k in range(m)]) for j in range(m)] for i in range(m)]
    den = np.polymul(q, Dd)
    k = max(0, max(_clean(n).size for row in num for n in row) - den.size) + extra_order
    den = _clean(np.polymul(den, np.real(np.poly(np.full(k, -1.0)))))
    lead = den[0]
    W_hat = control.ss(control.tf([[_clean(n) / lead for n in row] for row in num],
                                  [[den / lead] * m for _ in range(m)]))
    if W_hat.nstates:
        W_hat = control.minreal(W_hat, tol=1e-9, verbose=False)
    W = balance(control.ss(w0 * W_hat.A, w0 * W_hat.B, W_hat.C, W_hat.D))
    wp = W.poles()
    if wp.size and np.max(wp.real) >= 0:   # reflection guarantees this; keep the promise checked
        raise NumericalError(f"the pre-compensator has an unstable pole at "
                             f"{describe_mode(wp[np.argmax(wp.real)])}")
    R = control.ss(rolloff(rolloff_hz, k))
    R_m = control.append(*([R] * m)) if m > 1 else R
    shaped = control.ss(control.series(R_m, T))
    if reflected:
        B = control.ss(_allpass(reflected))
        shaped = control.ss(control.series(shaped, control.append(*([B] * m)) if m > 1 else B))
    return Precompensator(W=W, shaped=shaped, rolloff_hz=float(rolloff_hz), rolloff_order=k,
                          reflected_zeros=tuple(reflected))


def shaping_error(P: control.StateSpace, pre: Precompensator) -> float:
    """Largest ``|G W - Gd R|`` over ``0.01 Hz - 10 rolloff_hz``, relative to ``max |Gd R|``."""
    f = np.logspace(-2, math.log10(pre.rolloff_hz * 10), 200)
    G = frequency_response(P, f).transpose(2, 0, 1)
    W = frequency_response(pre.W, f).transpose(2, 0, 1)
    S = frequency_response(pre.shaped, f).transpose(2, 0, 1)
    return float(np.max(np.abs(G @ W - S)) / np.max(np.abs(S)))


def _prod_sum(row, col) -> np.ndarray:
    """Polynomial dot product ``sum_k row[k] col[k]``."""
    total = np.zeros(1)
    for a, b in zip(row, col):
        total = np.polyadd(total, np.polymul(a, b))
    return total



def _reflect(num, z) -> np.ndarray:
    """``num`` with its right half-plane roots ``z`` mirrored: same |num(jw)|, same num(0)."""
    rhp = z.real > 0
    zm = np.where(rhp, -z.conj(), z)
    gain = num[0] * np.prod(-z[rhp]) / np.prod(-zm[rhp])
    return np.real(np.poly(zm) * gain)


def _allpass(zeros) -> control.TransferFunction:
    """``B(s) = prod (z - s) / (conj(z) + s)`` for right half-plane zeros: |B| = 1, B(0) = 1."""
    num = np.real(np.poly(zeros)) * (-1) ** len(zeros)
    den = np.real(np.poly([-np.conj(z) for z in zeros]))
    return control.tf(num * den[-1] / num[-1], den)


def _refuse_axis_zeros(z, w0, mimo: bool = False) -> None:
    if z.size and np.min(np.abs(z.real)) < 1e-9 * max(1.0, np.max(np.abs(z))):
        bad = z[np.argmin(np.abs(z.real))] * w0
        kind = "transmission zero" if mimo else "zero"
        raise InputError(f"the plant has a {kind} on the imaginary axis at {describe_mode(bad)}: "
                         "no stable inverse pre-compensator exists")


def _state_space_inverse(P: control.StateSpace, T: control.StateSpace, rolloff_hz: float,
                         extra_order: int) -> Precompensator | None:
    """``W = G^-1 Gd R`` realized in state space (module docstring), or None when the
    structure does not allow it (a singular decoupling matrix, right half-plane transmission
    zeros): the caller then takes the rational path."""
    m = P.ninputs
    w0 = 2 * math.pi * rolloff_hz
    P = balance(control.ss(P.A / w0, P.B / w0, P.C, P.D))       # time scaled by w0: s -> s / w0
    A, B, C = P.A, P.B, P.C
    n = A.shape[0]
    r, E, Cstar = np.zeros(m, dtype=int), np.zeros((m, m)), np.zeros((m, n))
    for i in range(m):
        structure = _markov_structure(P, i)
        if structure is None:
            return None
        r[i], E[i], Cstar[i] = structure
    if np.linalg.cond(E) > 1e10:
        return None
    Tm = balance(control.ss(T.A / w0, T.B / w0, T.C, T.D))
    rel_T = min(_relative_degree(Tm, i) for i in range(m))
    k = max(0, int(r.max()) - rel_T) + extra_order
    R = control.ss(rolloff(1.0 / (2 * math.pi), k))                # R at w0 = 1 in scaled time
    F = control.ss(control.series(control.append(*([R] * m)) if m > 1 else R, Tm))
    AF, BF, CF, DF = F.A, F.B, F.C, F.D
    nF = AF.shape[0]
    MF, Mx, N = np.zeros((m, nF)), np.zeros((m, n)), np.zeros((m, m))
    for i in range(m):
        ri = int(r[i])
        coef = [math.comb(ri, j) for j in range(ri)]              # (s + 1)^r_i, scaled time
        cf, cx = CF[i].copy(), C[i].copy()
        for j in range(ri):
            MF[i] += coef[j] * cf
            Mx[i] -= coef[j] * cx
            if j == ri - 1:
                N[i] = cf @ BF
            cf, cx = cf @ AF, cx @ A
        MF[i] += cf
        Mx[i] -= Cstar[i] if ri else C[i]
        if ri == 0:
            N[i] = DF[i]
    Ei = np.linalg.inv(E)
    AW = np.block([[AF, np.zeros((nF, n))], [B @ Ei @ MF, A + B @ Ei @ Mx]])
    BW = np.vstack([BF, B @ Ei @ N])
    W = control.ss(AW, BW, np.hstack([Ei @ MF, Ei @ Mx]), Ei @ N)
    W = control.minreal(W, tol=1e-9, verbose=False) if W.nstates else W
    wp = W.poles()
    if wp.size and np.max(wp.real) >= -1e-9:
        return None
    W = balance(control.ss(w0 * W.A, w0 * W.B, W.C, W.D))
    Rk = control.ss(rolloff(rolloff_hz, k))
    shaped = control.ss(control.series(control.append(*([Rk] * m)) if m > 1 else Rk, T))
    return Precompensator(W=W, shaped=shaped, rolloff_hz=rolloff_hz, rolloff_order=k, reflected_zeros=())


def _plant_relative_degree(G, P: control.StateSpace) -> int:
    """The largest relative degree of the plant's outputs (from the polynomials of a transfer
    function: exact; from the Markov parameters of a state space)."""
    if isinstance(G, control.TransferFunction):
        rels = [min((degree(G.den[r][c]) - degree(G.num[r][c]) for c in range(G.ninputs)
                     if not is_zero(G.num[r][c])), default=0) for r in range(G.noutputs)]
        return max(rels)
    return max(_relative_degree(P, i) for i in range(P.noutputs))


def _markov_structure(S: control.StateSpace, i: int):
    """``(r, e, c)`` of output ``i``: its relative degree ``r``, the first non-zero Markov row
    ``e = C_i A^(r-1) B`` (``D_i`` for ``r = 0``) and ``c = C_i A^r``; None when every Markov
    parameter vanishes. A row counts as non-zero above ``1e-10 |C_i| |B| |A|^(j-1)`` (relative
    to how the powers of ``A`` grow)."""
    A, B, C, D = S.A, S.B, S.C, S.D
    if np.linalg.norm(D[i]) > 1e-12 * max(1.0, np.linalg.norm(D)):
        return 0, D[i], C[i]
    scale = max(1.0, float(np.linalg.norm(A, 2))) if A.size else 1.0
    row = C[i]
    for j in range(1, A.shape[0] + 1):
        e = row @ B
        if np.linalg.norm(e) > 1e-10 * np.linalg.norm(C[i]) * np.linalg.norm(B) * scale ** (j - 1):
            return j, e, row @ A
        row = row @ A
    return None


def _relative_degree(S: control.StateSpace, i: int) -> int:
    """Relative degree of output ``i`` of ``S`` (the smallest over its inputs; the number of
    states when every Markov parameter vanishes)."""
    structure = _markov_structure(S, i)
    return S.nstates if structure is None else structure[0]
