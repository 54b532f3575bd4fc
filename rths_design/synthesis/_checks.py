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
    """A pole in the words a lab engineer reads: value, Hz and stability side.

    Parameters
    ----------
    lam : complex
        The pole (rad/s).

    Returns
    -------
    str
        ``"s = re+imj (f Hz, side)"``, with ``f = |lam| / (2 pi)``.

    Examples
    --------
    >>> describe_mode(-3 + 4j)
    's = -3+4j (0.796 Hz, stable)'
    >>> describe_mode(2j * np.pi * 10)
    's = 0+62.83j (10 Hz, on the imaginary axis)'
    """
    lam = complex(lam)
    side = "unstable" if lam.real > 0 else ("on the imaginary axis" if lam.real == 0 else "stable")
    return f"s = {lam.real:.4g}{lam.imag:+.4g}j ({abs(lam) / (2 * np.pi):.3g} Hz, {side})"


def hidden_modes(A, B, C, *, tol: float = 1e-9) -> tuple[list[complex], list[complex]]:
    """Eigenvalues of ``A`` that are uncontrollable from ``B`` / unobservable from ``C``.

    PBH test: ``lam`` is uncontrollable when the smallest singular value of
    ``[A - lam I, B]`` is below ``tol`` times the norm of ``[A, B]``.

    Parameters
    ----------
    A, B, C : array_like
        State-space matrices (``n x n``, ``n x m``, ``p x n``).
    tol : float
        Relative threshold of the PBH singular value.

    Returns
    -------
    uncontrollable, unobservable : list of complex
        The hidden eigenvalues of ``A`` of each kind.

    Examples
    --------
    >>> A = np.diag([-1.0, 2.0])
    >>> hidden_modes(A, [[1.0], [0.0]], [[1.0, 1.0]])     # the mode at 2 is not reached
    ([(2+0j)], [])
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

    Parameters
    ----------
    G : control.StateSpace
        The system to check (continuous).
    name : str
        How the message names it (e.g. ``"the shaped plant W2 G W1"``).
    margin : float
        Hidden modes with real part ``>= -margin`` are refused (0: unstable or on the axis).

    Returns
    -------
    None
        When both assumptions hold.

    Raises
    ------
    InputError
        Naming the failed assumption and the offending mode.

    Examples
    --------
    >>> import control
    >>> check_assumptions(control.ss(control.tf([1], [1, 1])), "G") is None
    True
    >>> P = control.ss(np.diag([-1.0, 2.0]), [[1.0], [0.0]], [[1.0, 1.0]], 0)
    >>> check_assumptions(P, "the plant")                    # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    rths_design.exceptions.InputError: the plant is not stabilizable: the mode at s = 2+0j (0.318 Hz, unstable) ...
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
