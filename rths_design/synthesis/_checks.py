"""Validation of systems entering the synthesis routines, and the assumption checks.

One validation point per routine: public functions call :func:`as_statespace`
on every system argument once, and :func:`check_assumptions` before a Riccati
equation is solved, so that a failing theorem assumption is reported by name
(ROC.jl's ``hinfassumptions`` habit) instead of as a solver failure.
"""

from __future__ import annotations

import control
import numpy as np

from ..exceptions import InputError, ParameterError

__all__ = ["as_statespace", "check_assumptions", "hidden_modes", "describe_mode"]


def as_statespace(G, name: str, *, square: bool = False) -> control.StateSpace:
    """``G`` as a continuous-time, finite ``StateSpace`` (a copy), or a clear error."""
    if isinstance(G, (int, float, np.ndarray)) and not isinstance(G, bool):
        G = control.ss([], [], [], np.atleast_2d(np.asarray(G, dtype=float)))
    if not isinstance(G, (control.TransferFunction, control.StateSpace)):
        raise ParameterError(name, f"expected a control.TransferFunction or StateSpace, "
                                   f"not {type(G).__name__}")
    if G.dt not in (0, None):
        raise ParameterError(name, f"must be continuous-time (dt = 0), got dt = {G.dt}")
    try:
        S = control.ss(G)
    except Exception as exc:  # python-control raises several types for improper systems
        raise ParameterError(name, f"has no state-space realization ({exc})") from None
    for label, M in (("A", S.A), ("B", S.B), ("C", S.C), ("D", S.D)):
        if not np.all(np.isfinite(M)):
            raise ParameterError(name, f"its {label} matrix holds non-finite numbers")
    if square and S.ninputs != S.noutputs:
        raise ParameterError(name, f"must be square, got {S.noutputs} outputs x {S.ninputs} inputs")
    return S


def describe_mode(lam: complex) -> str:
    """A pole in the words a lab engineer reads: value, Hz and stability side."""
    lam = complex(lam)
    side = "unstable" if lam.real > 0 else ("on the imaginary axis" if lam.real == 0 else "stable")
    return f"s = {lam.real:.4g}{lam.imag:+.4g}j ({abs(lam) / (2 * np.pi):.3g} Hz, {side})"


def hidden_modes(A, B, C, *, tol: float = 1e-9) -> tuple[list[complex], list[complex]]:
    """Eigenvalues of ``A`` that are uncontrollable from ``B`` / unobservable from ``C``.

    PBH test: ``lam`` is uncontrollable when the smallest singular value of
    ``[A - lam I, B]`` is below ``tol`` times the norm of ``[A, B]``.
    """
    A = np.atleast_2d(A)
    n = A.shape[0]
    if n == 0:
        return [], []
    scale_b = max(np.linalg.norm(np.hstack([A, B])), 1.0)
    scale_c = max(np.linalg.norm(np.vstack([A, C])), 1.0)
    unctrl, unobs = [], []
    for lam in np.linalg.eigvals(A):
        M = A - lam * np.eye(n)
        if np.linalg.svd(np.hstack([M, B]), compute_uv=False)[-1] < tol * scale_b:
            unctrl.append(complex(lam))
        if np.linalg.svd(np.vstack([M, C]), compute_uv=False)[-1] < tol * scale_c:
            unobs.append(complex(lam))
    return unctrl, unobs


def check_assumptions(G: control.StateSpace, name: str, *, margin: float = 0.0) -> None:
    """Refuse ``G`` unless ``(A, B)`` is stabilizable and ``(C, A)`` detectable.

    A hidden mode with real part ``>= -margin`` (unstable, or on the imaginary
    axis) makes the normalized coprime factor problem unsolvable: no controller
    acting through ``B`` and measuring through ``C`` can move it. The message
    names the mode and which assumption fails.

    Raises
    ------
    InputError
        Naming the failed assumption and the offending mode.
    """
    unctrl, unobs = hidden_modes(G.A, G.B, G.C)
    bad_c = [lam for lam in unctrl if lam.real >= -margin]
    bad_o = [lam for lam in unobs if lam.real >= -margin]
    if bad_c:
        raise InputError(f"{name} is not stabilizable: the mode at {describe_mode(bad_c[0])} "
                         "cannot be reached from the input (a weight or pre-compensator may "
                         "cancel an unstable plant pole)")
    if bad_o:
        raise InputError(f"{name} is not detectable: the mode at {describe_mode(bad_o[0])} "
                         "is not seen at the output")
