"""Realizations of a discrete controller for finite-precision targets, and their rounding error.

A controller leaves the toolbox as matrices ``(A, B, C, D)``; a real-time target runs
``x_c = C s + D u``, ``s <- A s + B u`` in double or single precision. The transfer function is
the same in every realization, the rounding error is not. :func:`realize` offers three:

- ``"balanced"`` (the square-root method on the Gramians ``W_c = A W_c A' + B B'``,
  ``W_o = A' W_o A + C' C``: ``T' W_o T = T^-1 W_c T^-T = diag(hsv)``), the classical
  minimum-roundoff-noise form up to scaling (Mullis and Roberts 1976, Thiele 1986); only for a
  stable controller whose transformation is conditioned below :data:`MAX_CONDITION`;
- ``"schur"``, the real Schur form ``Z' A Z`` (orthogonal ``Z``: exact conditioning 1), for
  any controller;
- ``"as-designed"``, the controller file's own matrices.

**Decision**: the block-diagonal modal form is not offered: the eigenvector matrices of the
seed's H-infinity controllers are conditioned at 6.6e7 (eq. (6.17), 10 states) and 7.3e8 (eq. (8.4),
32 states, two nearly equal poles per actuator), so a modal transformation would itself lose
seven to nine digits. ``"auto"`` (the default) takes the form whose predicted single-precision
error (:func:`rounding_error`) is smallest over two reference inputs: seeded unit white noise
on every input, and a tracking chirp (``x_d`` sweeping 0.1-20 Hz, ``x_m = 0.9 x_d`` three
samples late), on which ``x_c`` is the small difference of large terms.
Its ``deviation`` from the designed matrices (both in double) is reported, not used: on the
tracking chirp it is of the order of the designed matrices' own predicted double-precision
error (eq. (8.4): a largest difference of 5.3e-13 of the largest command; the designed matrices'
predicted RMS error 1.1e-12 of the RMS command), so the designed matrices are no exact reference
at that level.

The prediction of :func:`rounding_error` has two parts, relative to the RMS of the outputs:

1. **coefficient and input rounding**, exact: the realization with its matrices and inputs
   rounded to the precision, simulated in double, against the exact one;
2. **arithmetic rounding**, statistical: each computed entry (a state update or an output, a
   sum of ``L = n + m`` products) carries an error of variance ``L (u^2 / 3) t^2``, with ``u``
   the unit roundoff (``2^-24`` single, ``2^-53`` double) and ``t`` the sum of the magnitudes of
   its terms (the worst partial sum); a state update's error reaches the outputs through the
   observability Gramian, ``sum_i W_o[i, i] var(e_i)``.

Measured on the seed's eq. (6.17) and eq. (8.4) designs (1e5 steps, random and chirp inputs), the
single-precision error of compiled C code is 0.16-0.5 of this prediction: it is an estimate
that errs on the safe side, not a rigorous bound.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np
import scipy.linalg
from numba import njit

from ..exceptions import NumericalError, ParameterError
from ..lti import dlsim, frequency_response

__all__ = ["Realization", "realize", "rounding_error", "REALIZATIONS", "UNIT_ROUNDOFF", "MAX_CONDITION"]

#: The forms :func:`realize` offers (``"auto"`` picks one of them).
REALIZATIONS = ("balanced", "schur", "as-designed")
#: Unit roundoff of IEEE round-to-nearest arithmetic.
UNIT_ROUNDOFF = {"double": 2.0 ** -53, "float": 2.0 ** -24}
#: A balancing transformation conditioned above this loses more than half the digits of double.
MAX_CONDITION = 1e8
#: Samples and seed of the reference inputs of ``"auto"``.
REFERENCE_SAMPLES, REFERENCE_SEED = 16384, 0
#: The realization must keep the designed frequency response to this relative error (checked).
MATCH_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Realization:
    """A realization of a discrete controller and what rounding does to it.

    Attributes
    ----------
    system : control.StateSpace
        The controller in the chosen form: same ``dt``, signals and transfer function.
    form : str
        One of :data:`REALIZATIONS`.
    float_error, double_error : float
        Predicted relative RMS error of the outputs in single and double precision on the
        reference inputs (the larger of the two; :func:`rounding_error`).
    candidates : dict
        Form -> predicted single-precision error, for every form tried (``None`` where a form
        does not exist for this controller, with the reason in ``notes``).
    condition : float
        Condition number of the similarity transformation from the designed matrices (1 for
        ``"schur"`` and ``"as-designed"``).
    response_error : float
        Largest relative difference of the frequency response from the designed one (checked
        against :data:`MATCH_TOLERANCE`).
    deviation : float
        Largest difference of its outputs from the designed matrices' on the reference inputs,
        both run in double, relative to the largest output (the transformation's own rounding).
    notes : dict
        Form -> why it was not available.

    Examples
    --------
    >>> import control
    >>> K = control.ss([[0.9, 0.05], [0.0, 0.5]], [[1.0, -1.0], [0.5, 0.2]], [[1.0, 0.0]], [[0.0, 0.0]], 1 / 1024)
    >>> r = realize(K, "schur")
    >>> r.form, r.condition, r.response_error < 1e-12
    ('schur', 1.0, True)
    """

    system: control.StateSpace
    form: str
    float_error: float
    double_error: float
    candidates: dict
    condition: float
    response_error: float
    deviation: float = 0.0
    notes: dict = field(default_factory=dict)

    def describe(self) -> str:
        """One line: the form and the predicted errors."""
        others = ", ".join(f"{k} {v:.2g}" for k, v in self.candidates.items() if k != self.form and v is not None)
        return (f"realization {self.form} (predicted relative rounding error of x_c: {self.double_error:.2g} "
                f"in double, {self.float_error:.2g} in float" + (f"; float in the other forms: {others}" if others
                                                                  else "") + ")")


def _matrices(K):
    return tuple(np.atleast_2d(np.asarray(M, dtype=float)) for M in (K.A, K.B, K.C, K.D))


@njit(cache=True)
def _term_magnitudes(A, B, C, D, u):
    """Mean square over the run of each state update's and each output's sum of term magnitudes."""
    n, m, p, N = A.shape[0], B.shape[1], C.shape[0], u.shape[1]
    x = np.zeros(n)
    xn = np.zeros(n)
    ts = np.zeros(n)
    ty = np.zeros(p)
    for k in range(N):
        for i in range(p):
            acc = 0.0
            for j in range(n):
                acc += abs(C[i, j] * x[j])
            for j in range(m):
                acc += abs(D[i, j] * u[j, k])
            ty[i] += acc * acc
        for i in range(n):
            acc = 0.0
            mag = 0.0
            for j in range(n):
                acc += A[i, j] * x[j]
                mag += abs(A[i, j] * x[j])
            for j in range(m):
                acc += B[i, j] * u[j, k]
                mag += abs(B[i, j] * u[j, k])
            xn[i] = acc
            ts[i] += mag * mag
        for i in range(n):
            x[i] = xn[i]
    return ts / N, ty / N


def rounding_error(K: control.StateSpace, u, precision: str = "float") -> float:
    """Predicted relative RMS error of ``K``'s outputs for inputs ``u`` in finite precision.

    The two parts of the module docstring: coefficient and input rounding (exact, simulated)
    and arithmetic rounding (statistical, through the observability Gramian).

    Parameters
    ----------
    K : control.StateSpace
        A discrete, stable or unstable realization (for an unstable one the Gramian term is
        infinite and so is the prediction).
    u : array_like
        ``(inputs, N)`` input sequence.
    precision : {"float", "double"}

    Returns
    -------
    float
        ``sqrt(sum e^2 / sum y^2)`` predicted, ``y`` the exact outputs.

    Raises
    ------
    ParameterError
        An unknown precision, or inputs of the wrong shape.

    Examples
    --------
    A first-order filter ``0.999``: single precision loses about six digits of seven.

    >>> import control
    >>> K = control.ss([[0.999]], [[1.0, -1.0]], [[0.001]], [[0.0, 0.0]], 1 / 1024)
    >>> u = np.random.default_rng(0).standard_normal((2, 4096))
    >>> 1e-7 < rounding_error(K, u, "float") < 1e-5, rounding_error(K, u, "double") < 1e-14
    (True, True)
    """
    if precision not in UNIT_ROUNDOFF:
        raise ParameterError("precision", f"must be 'float' or 'double', got {precision!r}")
    A, B, C, D = _matrices(K)
    u = np.ascontiguousarray(np.atleast_2d(np.asarray(u, dtype=float)))
    if u.shape[0] != D.shape[1]:
        raise ParameterError("u", f"must have one row per controller input ({D.shape[1]}), got {u.shape[0]}")
    y = dlsim(A, B, C, D, u)
    ref = float(np.sum(y ** 2))
    if not ref > 0:
        return 0.0
    cast = np.float32 if precision == "float" else np.float64
    rq = [np.asarray(M, dtype=cast).astype(float) for M in (A, B, C, D)]
    coef = float(np.sum((dlsim(*rq, np.asarray(u, dtype=cast).astype(float)) - y) ** 2))
    uu = UNIT_ROUNDOFF[precision]
    n, m = (A.shape[0] if K.nstates else 0), D.shape[1]
    L = n + m
    N = u.shape[1]
    if n:
        if np.max(np.abs(np.linalg.eigvals(A))) >= 1.0:
            return float("inf")
        ts, ty = _term_magnitudes(A, B, C, D, u)
        Wo = scipy.linalg.solve_discrete_lyapunov(A.T, C.T @ C)
        state = float(np.sum(np.diag(Wo) * ts))
    else:
        ty = np.mean((np.abs(D) @ np.abs(u)) ** 2, axis=1)
        state = 0.0
    arith = N * L * uu ** 2 / 3.0 * (state + float(np.sum(ty)))
    return float(np.sqrt((coef + arith) / ref))


def _reference_inputs(m: int, dt: float) -> list:
    """Seeded unit white noise on every input, and a tracking chirp: ``x_d`` sweeping 0.1-20 Hz,
    ``x_m = 0.9 x_d`` three samples late (``x_c`` the small difference of large terms)."""
    rng = np.random.default_rng(REFERENCE_SEED)
    white = rng.standard_normal((m, REFERENCE_SAMPLES))
    p = m // 2
    t = np.arange(REFERENCE_SAMPLES) * dt
    sweep = np.sin(2 * np.pi * (0.1 * t + (20.0 - 0.1) / (2 * t[-1]) * t ** 2))
    track = np.zeros_like(white)
    for i in range(p):
        track[i] = sweep / (i + 1)
        track[p + i, 3:] = 0.9 * track[i, :-3]
    return [white, track]


def _balanced(A, B, C):
    """Square-root balancing: ``(T, Ti, hsv)`` with ``x = T z``; None where it does not apply."""
    if np.max(np.abs(np.linalg.eigvals(A))) >= 1.0:
        return None, "the controller is not stable (no Gramians)"
    Wc = scipy.linalg.solve_discrete_lyapunov(A, B @ B.T)
    Wo = scipy.linalg.solve_discrete_lyapunov(A.T, C.T @ C)
    factors = []
    for W in (Wc, Wo):
        w, V = np.linalg.eigh(0.5 * (W + W.T))
        if not w.max() > 0:
            return None, "the controller has no input or no output (a Gramian is zero)"
        factors.append(V * np.sqrt(np.maximum(w, 1e-30 * w.max())))   # rounding can make the least < 0
    Lc, Lo = factors
    U, s, Vt = np.linalg.svd(Lo.T @ Lc)
    T = Lc @ Vt.T / np.sqrt(s)
    Ti = (U / np.sqrt(s)).T @ Lo.T
    cond = float(np.linalg.cond(T))
    if not cond < MAX_CONDITION:
        return None, f"the balancing transformation is conditioned at {cond:.2g} (over {MAX_CONDITION:.0g})"
    return (T, Ti, cond), None


def _forms(K):
    A, B, C, D = _matrices(K)
    out = {"as-designed": ((A, B, C, D), 1.0)}
    notes = {}
    if K.nstates == 0:
        notes.update({"balanced": "the controller has no state", "schur": "the controller has no state"})
        return out, notes
    bal, why = _balanced(A, B, C)
    if bal is None:
        notes["balanced"] = why
    else:
        T, Ti, cond = bal
        out["balanced"] = ((Ti @ A @ T, Ti @ B, C @ T, D), cond)
    _, Z = scipy.linalg.schur(A, output="real")
    out["schur"] = ((Z.T @ A @ Z, Z.T @ B, C @ Z, D), 1.0)
    return out, notes


def realize(K: control.StateSpace, form: str = "auto") -> Realization:
    """The controller in a form for finite-precision targets (module docstring), checked.

    Parameters
    ----------
    K : control.StateSpace
        Discrete controller (``dt > 0``).
    form : {"auto", "balanced", "schur", "as-designed"}
        ``"auto"``: the smallest predicted single-precision error of the forms available.

    Returns
    -------
    Realization

    Raises
    ------
    ParameterError
        A continuous ``K``, an unknown form, or a form this controller does not have
        (``"balanced"`` for an unstable or non-minimal one).
    NumericalError
        The realization's frequency response departs from ``K``'s by more than
        :data:`MATCH_TOLERANCE` (it is checked on 200 frequencies between 0 and Nyquist).

    Examples
    --------
    The eq. (1.7) inverse compensator (one state): every form is the same system.

    >>> from rths_design.synthesis import inverse_compensator
    >>> r = realize(inverse_compensator(15))
    >>> r.form in REALIZATIONS, r.response_error < 1e-12, r.float_error < 1e-5
    (True, True, True)
    """
    if K.dt in (0, None) or K.dt is True:
        raise ParameterError("K", "must be a discrete-time controller")
    if form != "auto" and form not in REALIZATIONS:
        raise ParameterError("form", f"must be 'auto' or one of {', '.join(REALIZATIONS)}, got {form!r}")
    forms, notes = _forms(K)
    if form != "auto" and form not in forms:
        raise ParameterError("form", f"{form!r} does not exist for this controller: {notes[form]}")
    inputs = _reference_inputs(K.ninputs, float(K.dt))

    def system(mats):
        return control.ss(*mats, K.dt, inputs=list(K.input_labels), outputs=list(K.output_labels), name=K.name)

    def predicted(sys, precision):
        return max(rounding_error(sys, u, precision) for u in inputs)

    candidates = {f: None for f in REALIZATIONS}
    systems = {f: system(forms[f][0]) for f in (forms if form == "auto" else [form])}
    for f, sys in systems.items():
        candidates[f] = predicted(sys, "float")
    chosen = form if form != "auto" else min(systems, key=lambda f: (candidates[f], REALIZATIONS.index(f)))
    S = systems[chosen]
    deviation = max(float(np.max(np.abs(dlsim(*forms[chosen][0], u) - y0)) / max(float(np.max(np.abs(y0))), 1e-300))
                    for u, y0 in ((u, dlsim(*forms["as-designed"][0], u)) for u in inputs))
    f_hz = (np.arange(200) + 0.5) / 200 * 0.5 / float(K.dt)       # inside (0, Nyquist): off poles at z = +-1
    H0, H1 = frequency_response(K, f_hz), frequency_response(S, f_hz)
    ok = np.isfinite(H0) & np.isfinite(H1)
    err = float(np.max(np.abs(H1 - H0)[ok]) / max(float(np.max(np.abs(H0[ok]))), 1e-300)) if ok.any() else 0.0
    if not err <= MATCH_TOLERANCE:
        raise NumericalError(f"the {chosen} realization departs from the controller by {err:.2g} (relative) in "
                             f"its frequency response; choose another form")
    return Realization(S, chosen, candidates[chosen], predicted(S, "double"), candidates, forms[chosen][1], err,
                       deviation,
                       {k: v for k, v in notes.items()})
