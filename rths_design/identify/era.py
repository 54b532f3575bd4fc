"""Eigensystem realization (Juang & Pappa 1985) and modal comparison (seed Sec. 8.2, Table 8.2).

From Markov parameters ``Y_k`` (impulse response samples, ``p x m`` each) or
free-decay records (``Y_k = C A^k x_0``, then ``m = 1``), the block Hankel
matrices ``H(0)`` and ``H(1)`` give, with the rank-``n`` SVD
``H(0) = U S V^T``, the realization ``A = S^-1/2 U^T H(1) V S^-1/2``,
``C = [I 0] U S^1/2``. Continuous eigenvalues are ``ln(z) / dt``; mode
shapes are ``C`` times the eigenvectors, normalized. The order is given, or
chosen at the largest drop of consecutive singular values (an even count for
oscillatory modes). The modal assurance criterion is
``|phi_1^H phi_2|^2 / ((phi_1^H phi_1)(phi_2^H phi_2))`` (seed eq. (8.6)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import InputError, ParameterError

__all__ = ["EraResult", "era", "mac", "modal_frequencies", "markov_from_frf"]


@dataclass(frozen=True)
class EraResult:
    """Identified modes, sorted by frequency (one entry per oscillatory pair or real pole).

    Attributes
    ----------
    frequencies_hz, damping_ratios : ndarray
        Natural frequency (Hz) and damping ratio of each mode, from the
        continuous eigenvalues ``ln(z) / dt``.
    shapes : ndarray
        ``(outputs, modes)`` real mode shapes (largest entry +1).
    singular_values : ndarray
        Of ``H(0)``, for the order choice.
    order : int
        Order ``n`` of the realization (states).
    A, C : ndarray
        The discrete realization (``n x n`` and ``outputs x n``).

    Examples
    --------
    :func:`era` returns one; from the free decay of the two-floor frame
    (eq. (8.9) stiffness in lb/in, floor masses 0.18 and 0.16 lb-s^2/in):

    >>> import numpy as np, scipy.linalg
    >>> K = np.array([[79900.0, -49700.0], [-49700.0, 35700.0]])
    >>> M = np.diag([0.18, 0.16])
    >>> Ac = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), np.zeros((2, 2))]])
    >>> Ad = scipy.linalg.expm(Ac / 2048)
    >>> x, Y = np.array([0.01, 0.02, 0.0, 0.0]), []
    >>> for _ in range(60):
    ...     Y.append(x[:2].copy())
    ...     x = Ad @ x
    >>> r = era(np.array(Y), 1 / 2048, order=4)
    >>> r.frequencies_hz.round(2).tolist(), r.shapes.round(2).tolist()     # Table 8.2 (lab): 24.68, 129.03
    ([22.81, 127.97], [[0.65, 1.0], [1.0, -0.73]])
    >>> r.order, r.A.shape, r.C.shape
    (4, (4, 4), (2, 4))
    """

    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    shapes: np.ndarray
    singular_values: np.ndarray
    order: int
    A: np.ndarray
    C: np.ndarray


def mac(phi1, phi2) -> float:
    """Modal assurance criterion of two mode shapes (seed eq. (8.6)).

    Parameters
    ----------
    phi1, phi2 : array_like
        Two mode shapes of the same, nonzero length (real or complex).

    Returns
    -------
    float
        ``|phi_1^H phi_2|^2 / ((phi_1^H phi_1)(phi_2^H phi_2))``, in ``[0, 1]``:
        1 for proportional shapes (whatever the scale or sign), 0 for orthogonal ones.

    Raises
    ------
    ParameterError
        Shapes of different or zero length.

    Examples
    --------
    >>> mac([1.0, 2.0], [2.0, 4.0]), round(mac([1.0, 0.0], [0.0, 1.0]), 12)
    (1.0, 0.0)
    >>> mac([1.0, 2.0], [-1.0, -2.0]), round(mac([1.0, 1.0], [1.0, 0.0]), 6)
    (1.0, 0.5)
    """
    a = np.asarray(phi1, dtype=complex).ravel()
    b = np.asarray(phi2, dtype=complex).ravel()
    if a.size != b.size or a.size == 0:
        raise ParameterError("phi2", "mode shapes must have the same, nonzero length")
    return float(abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real))


def modal_frequencies(M, K) -> tuple[np.ndarray, np.ndarray]:
    """Undamped frequencies (Hz) and mass-normalized shapes of ``M x'' + K x = 0``.

    Parameters
    ----------
    M : array_like
        ``n x n`` symmetric positive definite mass matrix (lb-s^2/in).
    K : array_like
        ``n x n`` symmetric stiffness matrix (lb/in).

    Returns
    -------
    f_hz : ndarray
        ``(n,)`` natural frequencies (Hz), ascending.
    V : ndarray
        ``n x n`` mode shapes (columns), ``V^T M V = I``.

    Examples
    --------
    The two-floor frame of eq. (8.9) (lb/in) with floor masses 0.18 and 0.16 lb-s^2/in:

    >>> import numpy as np
    >>> M = np.diag([0.18, 0.16])
    >>> f, V = modal_frequencies(M, [[79900.0, -49700.0], [-49700.0, 35700.0]])
    >>> f.round(2).tolist(), bool(np.allclose(V.T @ M @ V, np.eye(2)))
    ([22.81, 127.97], True)
    """
    import scipy.linalg
    w2, V = scipy.linalg.eigh(np.atleast_2d(K), np.atleast_2d(M))
    return np.sqrt(w2) / (2 * np.pi), V


def era(Y, dt: float, order: int | None = None, *, rows: int | None = None,
        cols: int | None = None) -> EraResult:
    """ERA on ``Y`` of shape ``(K, p, m)`` (Markov parameters) or ``(K, p)`` (free decay).

    Parameters
    ----------
    Y : array_like
        ``(K, p, m)`` Markov parameters ``Y_k`` (impulse response samples, e.g.
        from :func:`markov_from_frf`), or ``(K, p)`` free-decay samples of ``p``
        outputs.
    dt : float
        Sample interval (s).
    order : int, optional
        Order of the realization (twice the number of oscillatory modes); by
        default at the largest drop of consecutive singular values of ``H(0)``
        among the first 60.
    rows, cols : int, optional
        Block rows and columns of the Hankel matrices (default ``(K - 1) // 2``
        and ``K - 1 - rows``); ``rows + cols + 1 <= K``.

    Returns
    -------
    EraResult
        Modes sorted by frequency, the singular values and the realization.

    Raises
    ------
    InputError
        Non-finite or wrongly shaped ``Y``, or too few samples for the Hankel matrices.
    ParameterError
        A bad ``dt`` or ``order``.

    Examples
    --------
    >>> import numpy as np
    >>> dt, w, z = 0.01, 2 * np.pi * 3.0, 0.02
    >>> k = np.arange(100)
    >>> y = np.exp(-z * w * k * dt) * np.cos(w * np.sqrt(1 - z * z) * k * dt)
    >>> r = era(y[:, None], dt, order=2)
    >>> round(float(r.frequencies_hz[0]), 4), round(float(r.damping_ratios[0]), 4)
    (3.0, 0.02)
    """
    Y = np.asarray(Y, dtype=float)
    if Y.ndim == 2:
        Y = Y[:, :, None]
    if Y.ndim != 3 or not np.all(np.isfinite(Y)):
        raise InputError("Y must be (samples, outputs[, inputs]) finite numbers")
    if not (isinstance(dt, (int, float)) and np.isfinite(dt) and dt > 0):
        raise ParameterError("dt", f"must be a positive time step, got {dt!r}")
    K, p, m = Y.shape
    r = rows or max(2, (K - 1) // 2)
    c = cols or max(2, K - 1 - r)
    if r + c + 1 > K or r * p < 2 or c * m < 2:
        raise InputError(f"{K} samples are too few for the Hankel matrices ({r} x {c} blocks)")
    lag = np.arange(r)[:, None] + np.arange(c)[None, :]          # block (i, j) holds Y[i + j]
    H0 = Y[lag].transpose(0, 2, 1, 3).reshape(r * p, c * m)
    H1 = Y[lag + 1].transpose(0, 2, 1, 3).reshape(r * p, c * m)
    U, s, Vt = np.linalg.svd(H0, full_matrices=False)
    if order is None:
        ratio = s[:-1] / np.maximum(s[1:], 1e-300)
        order = int(np.argmax(ratio[: min(60, ratio.size)]) + 1)
    if not (isinstance(order, int) and 1 <= order <= s.size) or s[order - 1] <= 0:
        raise ParameterError("order", f"must be 1-{s.size} with a nonzero singular value, got {order!r}")
    Un, sn, Vn = U[:, :order], s[:order], Vt[:order].T
    Si = np.diag(sn ** -0.5)
    A = Si @ Un.T @ H1 @ Vn @ Si
    C = (Un @ np.diag(sn ** 0.5))[:p]
    z, V = np.linalg.eig(A)
    lam = np.log(z.astype(complex)) / dt
    keep = lam.imag >= 0
    lam, V = lam[keep], V[:, keep]
    wn = np.abs(lam)
    zeta = -lam.real / np.where(wn > 0, wn, 1.0)
    phi = C @ V
    shapes = np.empty((p, lam.size))
    for k in range(lam.size):
        ph = phi[:, k]
        ph = ph * np.exp(-1j * np.angle(ph[np.argmax(np.abs(ph))]))   # rotate to real
        re = ph.real
        shapes[:, k] = re / re[np.argmax(np.abs(re))]
    idx = np.argsort(wn)
    return EraResult(frequencies_hz=wn[idx] / (2 * np.pi), damping_ratios=zeta[idx], shapes=shapes[:, idx],
                     singular_values=s, order=order, A=A, C=C)


def markov_from_frf(f_hz, H) -> tuple[np.ndarray, float]:
    """Markov parameters ``(K, p, m)`` and their time step from an FRF on a uniform grid.

    ``f_hz`` must be ``df, 2 df, ..., F df`` (the grid of a Welch estimate
    without its DC bin); the DC value is taken from the first bin, the
    two-sided spectrum is inverted (``numpy.fft.irfft``) and the time step is
    ``1 / (2 F df)``. The result feeds :func:`era` (seed Sec. 8.2).

    Parameters
    ----------
    f_hz : array_like
        ``(F,)`` frequencies (Hz), ``df, 2 df, ..., F df`` with ``F >= 4``.
    H : array_like
        ``(F,)`` SISO or ``(p, m, F)`` complex response (as :attr:`Frf.H`).

    Returns
    -------
    Y : ndarray
        ``(2 F, p, m)`` Markov parameters (impulse response samples).
    dt : float
        Their time step (s), ``1 / (2 F df)``.

    Raises
    ------
    InputError
        A frequency grid that is not ``df, 2 df, ..., F df``.

    Examples
    --------
    A pure delay of three samples at 1024 Hz is an impulse at ``k = 3``:

    >>> import numpy as np
    >>> f = np.arange(1, 513) * 1.0                                 # df = 1 Hz, F = 512
    >>> Y, dt = markov_from_frf(f, np.exp(-2j * np.pi * f * 3 / 1024))
    >>> Y.shape, float(dt), int(np.argmax(Y[:, 0, 0])), round(float(Y[3, 0, 0]), 4)
    ((1024, 1, 1), 0.0009765625, 3, 1.0)
    """
    f = np.asarray(f_hz, dtype=float)
    H = np.asarray(H, dtype=complex)
    if H.ndim == 1:
        H = H[None, None, :]
    df = f[0]
    if f.ndim != 1 or f.size < 4 or df <= 0 or not np.allclose(f, df * np.arange(1, f.size + 1), rtol=1e-9):
        raise InputError("the FRF grid must be df, 2 df, ..., F df")
    full = np.concatenate([H[..., :1].real, H], axis=-1)        # bins 0 .. F
    n = 2 * f.size
    h = np.fft.irfft(full, n, axis=-1)                          # (p, m, n)
    dt = 1.0 / (n * df)
    return np.moveaxis(h, -1, 0), dt
