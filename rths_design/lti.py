"""Small facts about linear plants that every command reports.

Frequency responses are evaluated vectorized over the whole frequency grid
(``numpy.polyval`` on the coefficient arrays), never in a Python loop over
python-control calls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg
from numba import njit

from .exceptions import InputError

__all__ = ["frequency_response", "equivalent_delay", "ModalSummary", "modal_summary",
           "tracking_loop", "tracking_response", "band_gain", "balance", "dlsim", "zoh_matrices"]


def frequency_response(G: control.LTI, f_hz) -> np.ndarray:
    """Complex response ``G(j 2 pi f)``, shape ``(outputs, inputs, len(f))``.

    A discrete-time system (``dt > 0``) is evaluated at ``z = exp(j 2 pi f dt)``.

    Parameters
    ----------
    G : control.TransferFunction or control.StateSpace
        The system, continuous or discrete, SISO or MIMO.
    f_hz : float or array_like
        Frequencies (Hz).

    Returns
    -------
    ndarray
        Complex, ``(outputs, inputs, len(f))``.

    Raises
    ------
    InputError
        ``G`` is neither a TransferFunction nor a StateSpace.

    Examples
    --------
    >>> import control
    >>> H = frequency_response(control.tf([1], [1, 1]), [0.0])
    >>> complex(H[0, 0, 0])
    (1+0j)
    >>> frequency_response(control.tf([1], [1, 1]), 1 / (2 * np.pi)).round(4).tolist()    # s = j
    [[[(0.5-0.5j)]]]
    >>> Gd = control.sample_system(control.tf([1], [1, 1]), 0.1)                         # z = exp(j 2 pi f dt)
    >>> frequency_response(Gd, [0.0, 1.0]).round(4).tolist()
    [[[(1+0j), (-0.0257-0.1577j)]]]
    """
    f = np.atleast_1d(np.asarray(f_hz, dtype=float))
    s = 2j * np.pi * f
    if G.dt not in (0, None) and G.dt is not True:
        s = np.exp(s * G.dt)
    if isinstance(G, control.TransferFunction):
        out = np.empty((G.noutputs, G.ninputs, f.size), dtype=complex)
        for r in range(G.noutputs):
            for c in range(G.ninputs):
                out[r, c] = np.polyval(G.num[r][c], s) / np.polyval(G.den[r][c], s)
        return out
    if isinstance(G, control.StateSpace):
        if G.nstates <= _SS_BATCHED_STATES:
            return _ss_response(G, s)
        return np.asarray(G(s), dtype=complex).reshape(G.noutputs, G.ninputs, f.size)
    raise InputError(f"expected a TransferFunction or StateSpace, not {type(G).__name__}")


#: Most states evaluated by :func:`_ss_response`; larger systems go to python-control (SLICOT
#: ``tb05ad``, one point a call).
_SS_BATCHED_STATES = 64
#: Points evaluated at once (memory: ``n x _SS_CHUNK x inputs`` complex numbers).
_SS_CHUNK = 4096


def _ss_response(G: control.StateSpace, s: np.ndarray) -> np.ndarray:
    """``C (sI - A)^-1 B + D`` at every ``s``: ``A = Q T Q^H`` (complex Schur form, once), then the
    triangular systems ``(sI - T) X = Q^H B`` by back substitution vectorized over the points.

    **Decision**: python-control evaluates a state space one point at a time (a SLICOT call
    each, about 11 us), and batched LU solves cost ``O(n^3)`` a point; the predictions evaluate
    the same plant and controller (4 and 10 states) at thousands of points in every sweep step.
    The unitary reduction and the triangular solve are backward stable, as the LU solve is.
    Measured: a 10-state controller on 6001 points 24 ms (LU) -> 2.4 ms; against python-control on
    300 random stable systems of 1-39 states, the error relative to each system's largest response
    is 5e-14 in the median and 4e-11 at worst (batched LU: 8e-14 and 3e-10). A point-wise relative
    error grows only where the response itself nears a zero, as every method's does. A point on
    a pole (a zero pivot) takes python-control's value."""
    A, B, C, D = (np.asarray(M, dtype=float) for M in (G.A, G.B, G.C, G.D))
    p, m, n = C.shape[0], B.shape[1], A.shape[0]
    out = np.empty((p, m, s.size), dtype=complex)
    if n == 0:
        out[:] = D[:, :, None]
        return out
    T, Q = scipy.linalg.schur(A, output="complex")
    QB = Q.conj().T @ B                                                  # (n, m)
    CQ = C @ Q                                                           # (p, n)
    diag = np.diag(T)
    with np.errstate(divide="ignore", invalid="ignore"):
        for i in range(0, s.size, _SS_CHUNK):
            sk = s[i:i + _SS_CHUNK]
            X = np.empty((n, sk.size, m), dtype=complex)
            for r in range(n - 1, -1, -1):                            # back substitution
                rhs = QB[r] + np.tensordot(T[r, r + 1:], X[r + 1:], axes=(0, 0)) if r < n - 1 else \
                    np.broadcast_to(QB[r], (sk.size, m))
                X[r] = rhs / (sk - diag[r])[:, None]
            out[:, :, i:i + sk.size] = np.tensordot(CQ, X, axes=(1, 0)).transpose(0, 2, 1) + D[:, :, None]
    bad = ~np.all(np.isfinite(out), axis=(0, 1))
    if bad.any():                                                        # on a pole: SLICOT's verdict
        out[:, :, bad] = np.asarray(G(s[bad]), dtype=complex).reshape(p, m, -1)
    return out


def equivalent_delay(G: control.LTI, band_hz=(1.0, 10.0), points: int = 200) -> float:
    """Equivalent time delay (s) of a SISO plant over a frequency band.

    The least-squares slope through the origin of the unwrapped phase against
    angular frequency, ``tau = -sum(phi w) / sum(w^2)``: the pure delay whose
    phase best matches the plant's in the band. The seed reads the delay off
    the phase slope in the same way (Sec. 4.2, "the delay is a measure of the
    slope of the phase response").

    Parameters
    ----------
    G : control.TransferFunction or control.StateSpace
        SISO plant.
    band_hz : (lo, hi)
        Band (Hz), ``0 < lo < hi``.
    points : int
        Number of evenly spaced frequencies in the band.

    Returns
    -------
    float
        The delay (s). A constant phase offset in the band (e.g. a pole far
        below it) also enters the slope through the origin.

    Raises
    ------
    InputError
        A bad band or a system that is not SISO.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])   # seed eq. (6.17)
    >>> round(equivalent_delay(G, (1, 10)) * 1e3, 1)                   # ms
    12.5
    >>> round(equivalent_delay(control.tf(*control.pade(0.01, 5))) * 1e3, 4)   # a 10 ms delay
    10.0
    """
    lo, hi = band_hz
    if not (0 < lo < hi and math.isfinite(hi)):
        raise InputError(f"band must satisfy 0 < lo < hi, got {band_hz}")
    f = np.linspace(lo, hi, points)
    H = frequency_response(G, np.concatenate(([0.0] if lo > 0 else [], f)))
    if H.shape[:2] != (1, 1):
        raise InputError("equivalent_delay needs a SISO system")
    phase = np.unwrap(np.angle(H[0, 0]))[1:]
    w = 2 * np.pi * f
    return float(-np.sum(phase * w) / np.sum(w * w))


@dataclass(frozen=True)
class ModalSummary:
    """Poles of a plant, in the units a lab reads.

    Attributes
    ----------
    poles : ndarray
        Poles (rad/s) sorted by natural frequency.
    natural_frequencies_hz : ndarray
        ``|p| / 2 pi`` of each pole.
    damping_ratios : ndarray
        ``-Re(p)/|p|`` (1 for a real stable pole).
    stable : bool
        All poles in the open left half-plane.
    dc_gain : ndarray
        ``G(0)`` (outputs x inputs); ``inf`` where a pole sits at the origin.
    order : int
        Number of states of a minimal realization of each entry, summed.

    Examples
    --------
    :func:`modal_summary` returns one; for the plant of eq. (6.14):

    >>> import control
    >>> s = modal_summary(control.tf([2.59e9], [1, 6.12e2, 2.82e5, 4.59e7, 2.60e9]))
    >>> s.natural_frequencies_hz.round(2).tolist(), s.damping_ratios.round(3).tolist()
    ([19.08, 19.08, 67.7, 67.7], [0.929, 0.929, 0.458, 0.458])
    >>> s.stable, s.dc_gain.round(4).tolist(), s.order
    (True, [[0.9962]], 4)
    """

    poles: np.ndarray
    natural_frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    stable: bool
    dc_gain: np.ndarray
    order: int


def modal_summary(G: control.LTI) -> ModalSummary:
    """Poles, natural frequencies, damping, stability and DC gain of a plant.

    Parameters
    ----------
    G : control.TransferFunction or control.StateSpace
        The plant, SISO or MIMO (a transfer function contributes the poles of
        every entry's denominator).

    Returns
    -------
    ModalSummary
        A pole at the origin has damping ratio -1 and an infinite DC gain.

    Raises
    ------
    InputError
        ``G`` is neither a TransferFunction nor a StateSpace.

    Examples
    --------
    >>> import control
    >>> s = modal_summary(control.tf([1.0], [1.0, 0.0]))                  # an integrator
    >>> s.stable, s.dc_gain.tolist(), s.damping_ratios.tolist()
    (False, [[inf]], [-1.0])
    """
    if isinstance(G, control.TransferFunction):
        poles = np.concatenate([np.roots(G.den[r][c]) for r in range(G.noutputs)
                                for c in range(G.ninputs)] or [np.zeros(0)])
        order = int(sum(len(np.trim_zeros(G.den[r][c], "f")) - 1 for r in range(G.noutputs)
                        for c in range(G.ninputs)))
    elif isinstance(G, control.StateSpace):
        poles = np.linalg.eigvals(G.A) if G.nstates else np.zeros(0, dtype=complex)
        order = G.nstates
    else:
        raise InputError(f"expected a TransferFunction or StateSpace, not {type(G).__name__}")
    poles = poles[np.argsort(np.abs(poles), kind="stable")].astype(complex)
    mag = np.abs(poles)
    with np.errstate(divide="ignore", invalid="ignore"):
        zeta = np.where(mag > 0, -poles.real / mag, -1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        dc = frequency_response(G, [0.0])[:, :, 0]
    dc = np.where(np.isfinite(dc), dc.real, np.inf)
    return ModalSummary(poles=poles, natural_frequencies_hz=mag / (2 * np.pi), damping_ratios=zeta,
                        stable=bool(np.all(poles.real < 0)), dc_gain=dc, order=order)


def tracking_loop(G: control.LTI, K: control.LTI, *, with_command: bool = False) -> control.StateSpace:
    """Closed loop ``x_d -> x_m`` of a plant with a two-input tracking controller.

    ``K`` maps ``[x_d; x_m]`` to ``x_c`` (the controller-file convention of
    interfaces.md section 2, feedback sign inside ``K``); ``x_m = G x_c``. Both
    must share the time base (continuous, or the same ``dt``). The result's
    poles are the loop's poles: it is realized without cancellation.

    Parameters
    ----------
    G : control.LTI
        Plant ``x_c -> x_m`` (``p x m``).
    K : control.LTI
        Controller ``[x_d; x_m] -> x_c``.
    with_command : bool
        Also output the command: outputs ``[x_m; x_c]`` instead of ``x_m``.

    Returns
    -------
    control.StateSpace
        States ``[plant; controller]``, inputs ``x_d``.

    Examples
    --------
    >>> import control
    >>> G = control.tf([1], [1, 1])
    >>> K = control.ss([], [], [], [[10.0, -10.0]])      # x_c = 10 (x_d - x_m)
    >>> T = tracking_loop(G, K)
    >>> round(float(T.dcgain()), 4), T.poles().round(4).tolist()
    (0.9091, [(-11+0j)])
    """
    P, C = control.ss(G), control.ss(K)
    m, p = P.ninputs, P.noutputs
    if (C.ninputs, C.noutputs) != (2 * p, m):
        raise InputError(f"the controller must map {2 * p} inputs [x_d; x_m] to {m} outputs x_c, "
                         f"got {C.ninputs} -> {C.noutputs}")
    if (P.dt or 0) != (C.dt or 0):
        raise InputError(f"plant (dt = {P.dt}) and controller (dt = {C.dt}) differ in time base")
    Bd, Bm = C.B[:, :p], C.B[:, p:]
    Dd, Dm = C.D[:, :p], C.D[:, p:]
    try:
        E = np.linalg.inv(np.eye(p) - P.D @ Dm)
    except np.linalg.LinAlgError:
        raise InputError("the loop is ill-posed (I - D_G D_m is singular)") from None
    n, nk = P.nstates, C.nstates
    # x_m = E (C x + D Ck xk + D Dd x_d); x_c = Ck xk + Dd x_d + Dm x_m
    Cm = E @ np.hstack([P.C, P.D @ C.C])
    Dmd = E @ P.D @ Dd
    Cc = np.hstack([np.zeros((m, n)), C.C]) + Dm @ Cm
    Dc = Dd + Dm @ Dmd
    A = np.block([[P.A, np.zeros((n, nk))], [np.zeros((nk, n)), C.A]]) + np.vstack([P.B @ Cc, Bm @ Cm])
    B = np.vstack([P.B @ Dc, Bd + Bm @ Dmd])
    if with_command:
        Cm, Dmd = np.vstack([Cm, Cc]), np.vstack([Dmd, Dc])
    return control.ss(A, B, Cm, Dmd, P.dt if P.dt else 0)


def balance(sys: control.StateSpace) -> control.StateSpace:
    """The same system after a diagonal state scaling that balances ``[A B; C 0]`` (SLICOT tb01id).

    Realizations built from polynomials (companion forms, products of
    several 4th-order plants) can have ``cond(A)`` near 1e14; discretizing or
    evaluating them then loses digits. A diagonal similarity (MATLAB: ssbal)
    changes no transfer function; every synthesized controller is balanced
    before it is discretized. ``B`` and ``C`` take part in the balancing so
    that no input or output direction is scaled away.

    Parameters
    ----------
    sys : control.StateSpace
        The system (anything ``control.ss`` accepts), continuous or discrete.

    Returns
    -------
    control.StateSpace
        Scaled ``A``, ``B``, ``C``; the same ``D``, ``dt`` and signal names.

    Examples
    --------
    >>> import control
    >>> S = control.ss([[-1.0, 1e6], [0.0, -2.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    >>> B = balance(S)
    >>> float(abs(B.A).max()) < 1e4, round(float(B.dcgain()), 6) == round(float(S.dcgain()), 6)
    (True, True)
    >>> B.A.round(3).tolist()
    [[-1.0, 100.0], [0.0, -2.0]]
    """
    import slycot

    S = control.ss(sys)
    n, m, p = S.nstates, S.ninputs, S.noutputs
    if n == 0:
        return S
    # Fortran-ordered copies: the SLICOT routine works in place
    A, B, C = (np.array(M, dtype=float, order="F", copy=True) for M in (S.A, S.B, S.C))
    _, A, B, C, _ = slycot.tb01id(n, m, p, 0.0, A, B, C, job="A")
    return control.ss(A, B, C, S.D, S.dt, inputs=S.input_labels, outputs=S.output_labels)


def tracking_response(G: control.LTI, K: control.LTI, f_hz, *, hold: bool = True, delays=None) -> np.ndarray:
    """Tracking response ``x_m / x_d`` of a plant under a two-input controller, ``(m, m, N)``.

    ``T = (I - G K_m)^-1 G K_d`` frequency by frequency (better conditioned than
    evaluating an assembled closed-loop realization). ``G`` is continuous. A
    continuous ``K`` is evaluated at ``s = j 2 pi f``. A discrete ``K`` (time
    step ``T_s``) is evaluated at ``z = exp(j 2 pi f T_s)`` and the plant either
    behind a zero-order hold at that rate (``hold=True``: the sampled loop) or
    as it is (``hold=False``: the seed's continuous-time analysis, Sec. 7.2).

    Parameters
    ----------
    G : control.LTI
        Continuous plant ``x_c -> x_m`` (``p x m``).
    K : control.LTI
        Controller ``[x_d; x_m] -> x_c`` (``m x 2p``), continuous or discrete.
    f_hz : array_like
        Frequencies (Hz).
    hold : bool
        For a discrete ``K``: sample the plant behind a zero-order hold.

    Returns
    -------
    ndarray
        Complex ``T``, ``(p, p, len(f))``: ``x_m`` over ``x_d``.

    Raises
    ------
    InputError
        A discrete plant, or a controller of the wrong size.

    Examples
    --------
    >>> import control
    >>> G = control.tf([1], [1, 1])
    >>> K = control.ss([], [], [], [[10.0, -10.0]])
    >>> round(float(abs(tracking_response(G, K, [0.0])[0, 0, 0])), 4)
    0.9091

    The same gain in a 100 Hz controller, at 5 Hz with and without the hold (magnitude, phase in degrees):

    >>> Kd = control.ss([], [], [], [[10.0, -10.0]], 0.01)
    >>> [(round(float(abs(T)), 4), round(float(np.degrees(np.angle(T))), 2))
    ...  for T in (tracking_response(G, Kd, [5.0], hold=h)[0, 0, 0] for h in (True, False))]
    [(0.316, -78.92), (0.3004, -70.7)]
    """
    P, C = control.ss(G), control.ss(K)
    m = P.ninputs
    if P.dt not in (0, None) and P.dt != C.dt:
        raise InputError("the plant must be continuous-time, or sampled at the controller's rate")
    if (C.ninputs, C.noutputs) != (2 * P.noutputs, m):
        raise InputError(f"the controller must map {2 * P.noutputs} inputs [x_d; x_m] to {m} outputs "
                         f"x_c, got {C.ninputs} -> {C.noutputs}")
    discrete = C.dt not in (0, None)
    if discrete and hold and P.dt in (0, None):
        P = control.sample_system(P, C.dt, method="zoh")
    Gf = frequency_response(P, f_hz)
    if delays is not None and np.any(delays):
        if P.dt not in (0, None):
            raise InputError("delays go with a continuous plant (sample a delayed plant exactly instead)")
        f = np.atleast_1d(np.asarray(f_hz, dtype=float))
        Gf = Gf * np.exp(-2j * np.pi * np.asarray(delays, dtype=float)[None, :, None] * f[None, None, :])
    Gf = Gf.transpose(2, 0, 1)
    Kf = frequency_response(C, f_hz).transpose(2, 0, 1)
    p = Gf.shape[1]
    Kd, Km = Kf[:, :, :p], Kf[:, :, p:]
    return np.linalg.solve(np.eye(p) - Gf @ Km, Gf @ Kd).transpose(1, 2, 0)


def band_gain(sys: control.StateSpace, band_lo_hz: float, points: int = 200) -> float:
    """Largest gain (largest singular value for MIMO) of a discrete system from ``band_lo_hz`` to
    just below Nyquist, on a linear grid of ``points`` up to ``0.499 fs``.

    What a controller's column passes above the band: from ``x_m`` the sensor's noise
    (:func:`rths_design.design.hf_command_gain`), from ``x_d`` the command's own content
    (:func:`rths_design.synthesis.feedforward_gain`).

    Parameters
    ----------
    sys : control.StateSpace
        Discrete (``dt > 0``).
    band_lo_hz : float
        Lower end of the band (Hz), clipped to ``0.49 fs``.
    points : int
        Frequencies of the grid.

    Returns
    -------
    float

    Examples
    --------
    >>> import control
    >>> round(band_gain(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], 1 / 100), 10.0), 4)   # 1/(z - 0.5): at 10 Hz
    1.5059
    """
    S = control.ss(sys)
    fs = 1.0 / S.dt
    f = np.linspace(min(band_lo_hz, 0.49 * fs), 0.499 * fs, points)
    H = np.asarray(S(np.exp(2j * np.pi * f / fs))).reshape(S.noutputs, S.ninputs, f.size)
    return float(max(np.linalg.svd(H[:, :, k], compute_uv=False)[0] for k in range(f.size)))


def dlsim(A, B, C, D, u):
    """``x[k+1] = A x + B u, y = C x + D u`` from rest for inputs ``u`` (``m x N``).

    The plain recursion, compiled (numba): the same arithmetic as python-control's
    forced response, at about 50 ns per step for a 20-state loop. An unstable system
    overflows silently (the caller checks).

    Parameters
    ----------
    A, B, C, D : array_like
        Discrete realization (``n x n``, ``n x m``, ``p x n``, ``p x m``); ``n = 0``
        (empty ``A``) is a static gain ``D``.
    u : array_like
        ``(m, N)`` inputs (a 1-D array is one input).

    Returns
    -------
    ndarray
        ``(p, N)`` outputs, ``y[:, k]`` before the state update of step ``k``.

    Examples
    --------
    >>> import numpy as np
    >>> dlsim(np.array([[0.5]]), np.array([[1.0]]), np.array([[1.0]]), np.zeros((1, 1)), np.ones((1, 3)))
    array([[0. , 1. , 1.5]])
    """
    A, B, C, D = (np.ascontiguousarray(np.atleast_2d(np.asarray(M, dtype=float))) for M in (A, B, C, D))
    u = np.ascontiguousarray(np.atleast_2d(np.asarray(u, dtype=float)))
    if A.size == 0:
        return D @ u
    return _recursion(A, B, C, D, u)


@njit(cache=True)
def _affine(P, Q, x, u, k, out):
    """``out = P x + Q u[:, k]`` as plain loops (the arithmetic order of python-control's)."""
    for i in range(out.size):
        acc = 0.0
        for j in range(x.size):
            acc += P[i, j] * x[j]
        for j in range(Q.shape[1]):
            acc += Q[i, j] * u[j, k]
        out[i] = acc


@njit(cache=True)
def _recursion(A, B, C, D, u):
    n = A.shape[0]
    N = u.shape[1]
    x = np.zeros(n)
    xn = np.zeros(n)
    yk = np.zeros(C.shape[0])
    y = np.empty((C.shape[0], N))
    for k in range(N):
        _affine(C, D, x, u, k, yk)
        y[:, k] = yk
        _affine(A, B, x, u, k, xn)
        x[:] = xn
    return y


def zoh_matrices(A, B, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretization ``(Ad, Bd)`` of ``x' = A x + B u`` over ``dt``.

    The one matrix-exponential discretization of the toolbox, batched: ``A`` may be
    ``(..., n, n)`` and ``B`` ``(..., n, m)``, and one :func:`scipy.linalg.expm` call of the
    augmented matrix ``[[A, B], [0, 0]] dt`` handles the whole stack.

    Parameters
    ----------
    A : array_like
        ``(..., n, n)``.
    B : array_like
        ``(..., n, m)`` (the same leading axes as ``A``).
    dt : float
        Hold interval (s).

    Returns
    -------
    Ad, Bd : ndarray
        ``expm(A dt)`` and ``int_0^dt expm(A s) ds B``, with the leading axes of ``A``.

    Examples
    --------
    >>> import numpy as np
    >>> Ad, Bd = zoh_matrices([[-1.0]], [[1.0]], 0.5)
    >>> round(float(Ad[0, 0]), 6), round(float(Bd[0, 0]), 6)
    (0.606531, 0.393469)
    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    n, m = A.shape[-1], B.shape[-1]
    M = np.zeros(A.shape[:-2] + (n + m, n + m))
    M[..., :n, :n] = A
    M[..., :n, n:] = B
    E = scipy.linalg.expm(M * dt)
    return E[..., :n, :n], E[..., :n, n:]
