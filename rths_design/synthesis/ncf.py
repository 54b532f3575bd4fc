"""Normalized coprime factor (McFarlane-Glover) robust stabilization.

Seed Sec. 6.1, eqs. (6.2)-(6.11); McFarlane & Glover (1990, 1992); Zhou &
Doyle (1998), Ch. 18 (general ``D``); Skogestad & Postlethwaite (2005),
Sec. 9.4, eqs. (9.66)-(9.70). MATLAB: ``ncfsyn``; Julia
RobustAndOptimalControl: ``glover_mcfarlane``.

Feedback convention
-------------------
Every controller returned here is for **negative feedback**, ``u = -K y``, the
convention of ``control.feedback(G, K)``. (The central controller of the
seed's eq. (6.9) and of Skogestad & Postlethwaite is written for positive
feedback; it is negated once, in :func:`ncfsyn`.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from ..exceptions import NumericalError, ParameterError
from ..lti import balance
from ..riccati import care
from ..validation import as_statespace
from ._checks import check_assumptions

__all__ = ["NcfResult", "NormalizedCoprimeFactors", "ncfsyn", "ncf_factors", "ncf_margin",
           "four_block"]

#: Default ratio ``gamma / gamma_min`` (MATLAB ncfsyn and Skogestad & Postlethwaite use 1.1).
DEFAULT_GAMMA_FACTOR = 1.1


@dataclass(frozen=True)
class NormalizedCoprimeFactors:
    """Normalized left coprime factorization ``G = M~^-1 N~`` and its Riccati data.

    Attributes
    ----------
    NM : control.StateSpace
        ``[N~, M~]`` of seed eq. (6.3) (inputs: the plant's inputs, then its outputs).
    X, Z : ndarray
        Stabilizing solutions of the control (6.10) and filter (6.4) Riccati equations.
    residual_X, residual_Z : float
        Their relative residuals.
    hankel_norm : float
        ``||[N~, M~]||_H``, the largest Hankel singular value.
    gamma_min : float
        ``1 / epsilon_max`` from eq. (6.7), computed as ``sqrt(1 + rho(X Z))``.
    epsilon_max : float
        ``sqrt(1 - ||[N~, M~]||_H^2)``, the largest achievable NCF stability margin.

    Examples
    --------
    Obtained from :func:`ncf_factors`; the target loop of seed eq. (6.16):

    >>> import control
    >>> f = ncf_factors(control.tf([2.39e5], [1, 628.32, 3.95e3]))
    >>> (f.NM.noutputs, f.NM.ninputs), f.X.shape, bool(max(f.residual_X, f.residual_Z) < 1e-12)
    ((1, 2), (2, 2), True)
    >>> round(f.hankel_norm, 4), round(f.epsilon_max, 4)
    (0.7972, 0.6037)
    """

    NM: control.StateSpace
    X: np.ndarray
    Z: np.ndarray
    residual_X: float
    residual_Z: float
    hankel_norm: float
    gamma_min: float
    epsilon_max: float


@dataclass(frozen=True)
class NcfResult:
    """Result of :func:`ncfsyn`.

    Attributes
    ----------
    K : control.StateSpace
        The final controller ``W1 K_inf W2`` for the plant ``G``, negative feedback.
    K_inf : control.StateSpace
        The central controller for the shaped plant ``Gs``, negative feedback.
    shaped : control.StateSpace
        The shaped plant ``Gs = W2 G W1`` (minimal realization).
    gamma : float
        The tolerance used, ``gamma > gamma_min``.
    gamma_min, epsilon_max : float
        ``1 / epsilon_max`` and the largest NCF margin of ``Gs`` (seed eq. (6.7)).
    margin : float
        Achieved NCF stability margin ``b(Gs, K_inf) = 1 / ||4-block||_inf``;
        ``1 / gamma <= margin <= epsilon_max`` up to the norm computation's tolerance.
    factors : NormalizedCoprimeFactors
        The factorization, Riccati solutions and residuals.
    closed_loop_poles : ndarray
        Poles of the loop ``(Gs, K_inf)`` (all in the open left half-plane).

    Examples
    --------
    Obtained from :func:`ncfsyn`; Skogestad & Postlethwaite Example 9.3:

    >>> import control
    >>> s = control.tf('s')
    >>> res = ncfsyn(200 / ((10 * s + 1) * (0.05 * s + 1) ** 2), W1=(s + 2) / s)
    >>> res.order, round(res.gamma / res.gamma_min, 6), round(res.margin, 4), round(res.epsilon_max, 4)
    (5, 1.1, 0.3925, 0.4276)
    >>> bool(np.all(res.closed_loop_poles.real < 0))
    True
    """

    K: control.StateSpace
    K_inf: control.StateSpace
    shaped: control.StateSpace
    gamma: float
    gamma_min: float
    epsilon_max: float
    margin: float
    factors: NormalizedCoprimeFactors
    closed_loop_poles: np.ndarray

    @property
    def order(self) -> int:
        """Number of states of the final controller ``K``."""
        return self.K.nstates


def _inv_sqrt(R):
    w, V = np.linalg.eigh(R)
    return (V / np.sqrt(w)) @ V.T


def ncf_factors(G) -> NormalizedCoprimeFactors:
    """Normalized left coprime factorization of ``G`` and ``gamma_min`` (seed eqs. (6.3)-(6.7)).

    ``gamma_min`` is computed twice, as ``sqrt(1 + rho(X Z))`` (Skogestad &
    Postlethwaite eq. (9.66)) and from the Hankel norm of ``[N~, M~]``
    (seed eq. (6.7)); a disagreement beyond 1e-6 (relative) is a numerical error.

    Parameters
    ----------
    G : control.StateSpace or control.TransferFunction
        Continuous-time plant; ``(A, B)`` stabilizable, ``(C, A)`` detectable.

    Returns
    -------
    NormalizedCoprimeFactors
        ``[N~, M~]``, the Riccati solutions and residuals, ``gamma_min`` and ``epsilon_max``.

    Raises
    ------
    InputError
        A hidden unstable mode (not stabilizable or not detectable).
    NumericalError
        A Riccati equation fails, or the two values of ``gamma_min`` disagree.

    Examples
    --------
    >>> import control
    >>> f = ncf_factors(control.tf([2.39e5], [1, 628.32, 3.95e3]))   # seed eq. (6.16)
    >>> round(f.gamma_min, 3), round(f.epsilon_max, 3)
    (1.657, 0.604)
    """
    S = as_statespace(G, "G")
    check_assumptions(S, "the shaped plant")
    A, B, C, D = S.A, S.B, S.C, S.D
    p, m = D.shape
    R = np.eye(p) + D @ D.T
    Sm = np.eye(m) + D.T @ D
    Ar = A - B @ np.linalg.solve(Sm, D.T @ C)
    if A.size:
        X, res_x = care(Ar, B, C.T @ np.linalg.solve(R, C), Sm, "control Riccati equation (6.10)")
        Z, res_z = care(Ar.T, C.T, B @ np.linalg.solve(Sm, B.T), R, "filter Riccati equation (6.4)")
    else:  # a static gain: nothing to solve, epsilon_max = 1
        X = Z = np.zeros((0, 0))
        res_x = res_z = 0.0
    rho = float(np.max(np.linalg.eigvals(X @ Z).real)) if A.size else 0.0
    gamma_min = math.sqrt(1.0 + max(rho, 0.0))
    # Seed eq. (6.3): [N~, M~] = [A + H C, [B + H D, H]; R^-1/2 C, R^-1/2 [D, I]]
    H = -(Z @ C.T + B @ D.T) @ np.linalg.inv(R)
    Ri = _inv_sqrt(R)
    NM = control.ss(A + H @ C, np.hstack([B + H @ D, H]), Ri @ C, Ri @ np.hstack([D, np.eye(p)]))
    if A.size:
        hsv = _hankel_singular_values(NM)
        hankel = float(hsv[0])
    else:
        hankel = 0.0
    if hankel >= 1.0:
        raise NumericalError(f"Hankel norm of the normalized coprime factors is {hankel:.6g} >= 1")
    eps = math.sqrt(1.0 - hankel ** 2)
    if abs(1.0 / eps - gamma_min) > 1e-6 * gamma_min:
        raise NumericalError(f"gamma_min from the Riccati solutions ({gamma_min:.8g}) and from the "
                             f"Hankel norm ({1 / eps:.8g}) disagree")
    return NormalizedCoprimeFactors(NM=NM, X=X, Z=Z, residual_X=res_x, residual_Z=res_z,
                                    hankel_norm=hankel, gamma_min=gamma_min, epsilon_max=eps)


def _hankel_singular_values(sys: control.StateSpace) -> np.ndarray:
    """Hankel singular values of a stable system, largest first (SLICOT ab13ad).

    (The eigenvalues of the product of the two Gramians lose digits when a
    mode is nearly uncontrollable; SLICOT's square-root method does not. If
    SLICOT returns non-finite values, a square-root method on symmetric
    eigen-factors of the Gramians is used.)
    """
    hsv = np.real(np.asarray(control.hsvd(sys)))
    if not np.all(np.isfinite(hsv)):      # SLICOT can fail on nearly uncontrollable modes
        A, B, C = sys.A, sys.B, sys.C
        factors = []
        for a, q in ((A, B @ B.T), (A.T, C.T @ C)):
            W = scipy.linalg.solve_continuous_lyapunov(a, -q)
            w, V = np.linalg.eigh(0.5 * (W + W.T))
            factors.append(V * np.sqrt(np.clip(w, 0.0, None)))
        hsv = np.linalg.svd(factors[1].T @ factors[0], compute_uv=False)
    if not np.all(np.isfinite(hsv)):
        raise NumericalError("Hankel singular values of the coprime factors are not finite")
    return np.sort(hsv)[::-1]


def four_block(G, K) -> control.StateSpace:
    """The loop ``[I; K] (I + G K)^-1 [I, G]`` of ``G`` with ``u = -K y``.

    Inputs are ``[w1 (output disturbance, p); w2 (input disturbance, m)]`` and
    outputs ``[y; -K y]``; its A matrix holds the closed-loop poles, so the
    loop is internally stable exactly when this system is stable. Its H-inf
    norm is ``1 / b(G, K)`` (Vinnicombe 2001; Skogestad & Postlethwaite Sec. 9.4).

    Parameters
    ----------
    G : LTI
        Continuous plant, ``p`` outputs by ``m`` inputs.
    K : LTI
        Controller for negative feedback, ``m`` outputs by ``p`` inputs.

    Returns
    -------
    control.StateSpace
        The closed loop, ``p + m`` inputs and outputs, with the states of ``G`` and ``K``.

    Raises
    ------
    ParameterError
        ``K`` does not fit ``G``.
    NumericalError
        The loop is ill-posed (``I - D_G D_K`` singular).

    Examples
    --------
    >>> import control
    >>> loop = four_block(control.tf([1], [1, 1]), control.tf([1], [1]))
    >>> (loop.ninputs, loop.noutputs), loop.poles().tolist()      # 1/(s+1) with K = 1
    ((2, 2), [(-2+0j)])
    """
    P = as_statespace(G, "G")
    Kn = as_statespace(K, "K")
    if (Kn.ninputs, Kn.noutputs) != (P.noutputs, P.ninputs):
        raise ParameterError("K", f"must have {P.noutputs} inputs and {P.ninputs} outputs to close "
                                  f"the loop, got {Kn.ninputs} and {Kn.noutputs}")
    A, B, C, D = P.A, P.B, P.C, P.D
    Ak, Bk, Ck, Dk = Kn.A, Kn.B, -Kn.C, -Kn.D      # positive-feedback form of K
    p, m = D.shape
    n, nk = A.shape[0], Ak.shape[0]
    try:
        E = np.linalg.inv(np.eye(p) - D @ Dk)
    except np.linalg.LinAlgError:
        raise NumericalError("the loop is ill-posed: I - D_G D_K is singular") from None
    # y = E (C x + D Ck xk + w1 + D w2);  u = Ck xk + Dk y + w2
    Cy = E @ np.hstack([C, D @ Ck])
    Dy = E @ np.hstack([np.eye(p), D])
    Cu = np.hstack([np.zeros((m, n)), Ck]) + Dk @ Cy
    Du = Dk @ Dy + np.hstack([np.zeros((m, p)), np.eye(m)])
    Acl = np.block([[A, np.zeros((n, nk))], [np.zeros((nk, n)), Ak]]) \
        + np.vstack([B @ Cu, Bk @ Cy])
    Bcl = np.vstack([B @ Du, Bk @ Dy])
    Cout = np.vstack([Cy, Cu])
    Dout = np.vstack([Dy, Du - np.hstack([np.zeros((m, p)), np.eye(m)])])
    return control.ss(Acl, Bcl, Cout, Dout)


def ncf_margin(G, K) -> float:
    """Achieved NCF stability margin ``b(G, K)`` of ``G`` with ``u = -K y``; 0 if unstable.

    Parameters
    ----------
    G : LTI
        Continuous plant.
    K : LTI
        Controller for negative feedback (``control.feedback(G, K)``).

    Returns
    -------
    float
        ``1 / ||four_block(G, K)||_inf`` (between 0 and 1), or 0.0 when the loop is not
        internally stable.

    Examples
    --------
    >>> import control
    >>> round(ncf_margin(control.tf([1], [1, 1]), control.tf([1], [1])), 4)
    0.7071
    >>> ncf_margin(control.tf([1], [1, -1]), control.tf([0.5], [1]))      # too little gain: unstable
    0.0
    >>> round(ncf_margin(control.tf([1], [1, -1]), control.tf([2], [1])), 4)
    0.3162
    """
    loop = four_block(G, K)
    if loop.nstates and np.max(np.linalg.eigvals(loop.A).real) >= 0:
        return 0.0
    return 1.0 / hinf_norm(loop)


def hinf_norm(sys: control.StateSpace) -> float:
    """H-infinity norm of a stable continuous system (SLICOT ab13dd through python-control)."""
    if sys.nstates == 0:
        return float(np.linalg.norm(sys.D, 2))
    value = control.norm(sys, p="inf", tol=1e-10, print_warning=False, method="slycot")
    if not np.isfinite(value):
        raise NumericalError("H-infinity norm of a system expected to be stable is infinite")
    return float(value)


def _weight(W, name: str, size: int, side: str) -> control.StateSpace:
    """A square ``size x size`` shaping weight, or a clear error naming it."""
    w = as_statespace(W, name, square=True)
    if w.noutputs != size:
        raise ParameterError(name, f"must be {size}x{size} (the plant has {size} {side}), "
                                   f"got {w.noutputs}x{w.ninputs}")
    return w


def ncfsyn(G, W1=None, W2=None, gamma=None, *, gamma_factor: float = DEFAULT_GAMMA_FACTOR,
           minreal_tol: float = 1e-8) -> NcfResult:
    """McFarlane-Glover loop-shaping controller (seed eqs. (6.3)-(6.11); MATLAB ``ncfsyn``).

    The shaped plant ``Gs = W2 G W1`` is realized minimally, checked for
    stabilizability and detectability, factorized (:func:`ncf_factors`), and the
    central controller of seed eq. (6.9) (Skogestad & Postlethwaite eqs.
    (9.67)-(9.70), general ``D``) is built for ``gamma``. The result is verified
    before it is returned: the loop ``(Gs, K_inf)`` is internally stable, and the
    achieved margin satisfies ``margin >= 1/gamma`` (to 1e-6).

    Parameters
    ----------
    G : control.TransferFunction or control.StateSpace
        Continuous plant, ``p`` outputs by ``m`` inputs.
    W1, W2 : LTI or None
        Pre-weight (``m x m``, at the plant input) and post-weight (``p x p``).
    gamma : float or None
        H-inf tolerance, ``> gamma_min``; default ``gamma_factor * gamma_min``.
    gamma_factor : float
        Used when ``gamma`` is None (default 1.1, as MATLAB's ncfsyn).
    minreal_tol : float
        Tolerance for removing cancelled modes of ``W2 G W1``.

    Returns
    -------
    NcfResult
        ``K = W1 K_inf W2`` for **negative feedback** (``control.feedback(G, K)``).

    Raises
    ------
    InputError
        Shape mismatch, a non-stabilizable or non-detectable shaped plant (named),
        or ``gamma <= gamma_min``.
    NumericalError
        A Riccati equation fails or a verification does not hold.

    References
    ----------
    McFarlane & Glover (1992), IEEE TAC 37(6); Skogestad & Postlethwaite (2005),
    *Multivariable Feedback Control*, Example 9.3.

    Examples
    --------
    Skogestad & Postlethwaite Example 9.3:

    >>> import control
    >>> s = control.tf('s')
    >>> G = 200 / ((10 * s + 1) * (0.05 * s + 1) ** 2)
    >>> res = ncfsyn(G, W1=(s + 2) / s)
    >>> round(res.gamma_min, 2), res.margin >= 1 / res.gamma
    (2.34, True)
    """
    P = as_statespace(G, "G")
    p, m = P.noutputs, P.ninputs
    w1 = None if W1 is None else _weight(W1, "W1", m, "inputs")
    w2 = None if W2 is None else _weight(W2, "W2", p, "outputs")
    Gs = P
    if w1 is not None:
        Gs = control.series(w1, Gs)
    if w2 is not None:
        Gs = control.series(Gs, w2)
    check_assumptions(Gs, "the shaped plant W2 G W1")
    Gs = _minimal(Gs, minreal_tol)
    factors = ncf_factors(Gs)
    g = _choose_gamma(gamma, gamma_factor, factors.gamma_min)
    K_inf = central_controller(Gs, factors, g)
    loop = four_block(Gs, K_inf)
    poles = np.linalg.eigvals(loop.A) if loop.nstates else np.zeros(0)
    if poles.size and np.max(poles.real) >= 0:
        raise NumericalError(f"the central controller does not stabilize the shaped plant "
                             f"(closed-loop pole at {poles[np.argmax(poles.real)]:.4g})")
    margin = 1.0 / hinf_norm(loop)
    if margin < (1.0 - 1e-6) / g:
        raise NumericalError(f"achieved NCF margin {margin:.6g} is below 1/gamma = {1 / g:.6g}")
    K = K_inf
    if w2 is not None:
        K = control.series(w2, K)
    if w1 is not None:
        K = control.series(K, w1)
    K = balance(control.ss(K.A, K.B, K.C, K.D))
    return NcfResult(K=K, K_inf=K_inf, shaped=Gs, gamma=g, gamma_min=factors.gamma_min,
                     epsilon_max=factors.epsilon_max, margin=margin, factors=factors,
                     closed_loop_poles=np.sort_complex(poles))


def _choose_gamma(gamma, factor, gamma_min) -> float:
    if gamma is None:
        if not (isinstance(factor, (int, float)) and math.isfinite(factor) and 1.0 < factor <= 1e6):
            raise ParameterError("gamma_factor", f"must be a number in (1, 1e6], got {factor!r}")
        return float(factor) * gamma_min
    if not (isinstance(gamma, (int, float)) and math.isfinite(gamma)):
        raise ParameterError("gamma", f"must be a finite number, got {gamma!r}")
    if gamma <= gamma_min * (1.0 + 1e-6):
        raise ParameterError("gamma", f"must exceed gamma_min = {gamma_min:.6g} (the optimal "
                                      f"controller is not a proper state-space system), got {gamma}")
    if gamma > 1e6 * gamma_min:
        raise ParameterError("gamma", f"must be at most 1e6 gamma_min = {1e6 * gamma_min:.6g} (an NCF margin "
                                      f"below 1e-6 gamma_min^-1 is no design), got {gamma:g}")
    return float(gamma)


def central_controller(Gs: control.StateSpace, f: NormalizedCoprimeFactors,
                       gamma: float) -> control.StateSpace:
    """Central controller of seed eq. (6.9) for ``gamma``, returned for negative feedback."""
    A, B, C, D = Gs.A, Gs.B, Gs.C, Gs.D
    p, m = D.shape
    if A.size == 0:   # static plant: the central controller is the static gain D'
        return control.ss([], [], [], D.T)
    X, Z = f.X, f.Z
    Sm = np.eye(m) + D.T @ D
    F = -np.linalg.solve(Sm, D.T @ C + B.T @ X)
    L = (1.0 - gamma ** 2) * np.eye(A.shape[0]) + X @ Z
    # L's eigenvalues are eig(X Z) - (gamma^2 - 1) <= gamma_min^2 - gamma^2 < 0 in exact
    # arithmetic; a value near zero means gamma is numerically at gamma_min
    if np.min(np.abs(np.linalg.eigvals(L))) < 1e-9 * gamma ** 2:
        raise NumericalError(f"gamma = {gamma:.6g} is too close to gamma_min = {f.gamma_min:.6g}: "
                             "the controller formula is singular")
    LtZC = np.linalg.solve(L.T, Z @ C.T)
    Ak = A + B @ F + gamma ** 2 * LtZC @ (C + D @ F)
    Bk = gamma ** 2 * LtZC
    Ck = B.T @ X
    Dk = -D.T
    return control.ss(Ak, Bk, -Ck, -Dk)   # negate: positive-feedback formula -> u = -K y


def _minimal(S: control.StateSpace, tol: float) -> control.StateSpace:
    if S.nstates == 0:
        return S
    M = control.minreal(balance(S), tol=tol, verbose=False)
    return balance(control.ss(M.A, M.B, M.C, M.D))
