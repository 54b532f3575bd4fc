"""The assumption checks of the synthesis routines.

Public functions coerce every system argument once with
:func:`rths_design.validation.as_statespace`, and call :func:`check_assumptions` before a Riccati
equation is solved, so that a failing theorem assumption is reported by name
(ROC.jl's ``hinfassumptions`` habit) instead of as a solver failure.
"""

from __future__ import annotations

import control  # noqa: F401 - type annotations
import numpy as np

from ..exceptions import InputError

__all__ = ["check_assumptions", "hidden_modes", "describe_mode"]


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
