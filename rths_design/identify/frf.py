"""Frequency response functions from input/output records (seed Secs. 4.2, 6.3, 8.1).

Welch-averaged cross and auto spectra (scipy.signal.csd, Hann window, 50%
overlap) give

- ``H1 = S_yu / S_uu`` (noise on the output; the default),
- ``H2 = S_yy / S_uy`` (noise on the input),
- ``Hv`` = magnitude ``sqrt(|H1| |H2|)`` with the phase of ``H1``,

the ordinary coherence ``g^2 = |S_uy|^2 / (S_uu S_yy)`` and the standard error
of the magnitude, ``sqrt(1 - g^2) / (|g| sqrt(2 n_d))`` relative (Bendat &
Piersol, *Random Data*, 4th ed., Table 9.6), with ``n_d`` the number of
averages.

Decision: the default segment is the largest power of two with at least 16
averages (``N / 8`` samples at 50% overlap), at least 64 samples; the
resolution is then ``fs / nperseg``.

MIMO: :func:`frf_from_experiments` takes one record per excited actuator
(the seed's Sec. 8.1 procedure; the excited input is the one with the largest
RMS command) and fills that column; :func:`estimate_frf` with several inputs
solves ``H = S_yu S_uu^-1`` bin by bin and refuses bins where ``S_uu`` is
ill-conditioned (correlated inputs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.signal

from ..exceptions import InputError, ParameterError

__all__ = ["Frf", "estimate_frf", "frf_from_experiments", "frf_from_records", "default_segment"]

#: Largest condition number of the input cross-spectral matrix accepted in a bin.
MAX_INPUT_CONDITION = 1e6


@dataclass(frozen=True)
class Frf:
    """An estimated frequency response.

    Attributes
    ----------
    f_hz : ndarray
        Frequencies (Hz).
    H : ndarray
        ``(outputs, inputs, len(f))`` complex response.
    coherence : ndarray
        Same shape: ordinary (SISO entries) or multiple coherence (simultaneous inputs).
    std_error : ndarray
        Relative standard error of ``|H|`` per entry and bin (``inf`` where the
        coherence is zero).
    estimator : str
        ``"H1"``, ``"H2"`` or ``"Hv"`` (module docstring).
    averages : int
        Number of Welch segments averaged, ``n_d`` (the smallest over the
        records for :func:`frf_from_experiments`).

    Examples
    --------
    :func:`estimate_frf` returns one (the DC bin is dropped):

    >>> import numpy as np, scipy.signal
    >>> u = np.random.default_rng(0).standard_normal(8192)
    >>> frf = estimate_frf(u, scipy.signal.lfilter([0.5], [1.0, -0.5], u), 100.0)
    >>> frf.H.shape, frf.averages, frf.f_hz[:2].tolist()
    ((1, 1, 512), 15, [0.09765625, 0.1953125])
    >>> b = frf.band(1.0, 10.0)
    >>> b.f_hz.size, round(float(b.f_hz[0]), 3)
    (92, 1.074)
    """

    f_hz: np.ndarray
    H: np.ndarray
    coherence: np.ndarray
    std_error: np.ndarray
    estimator: str
    averages: int

    def band(self, lo: float, hi: float) -> "Frf":
        """The bins with ``lo <= f <= hi`` (Hz); an :class:`InputError` when fewer than 3."""
        k = (self.f_hz >= lo) & (self.f_hz <= hi)
        if k.sum() < 3:
            raise InputError(f"the band {lo:g}-{hi:g} Hz holds fewer than 3 frequency bins")
        return Frf(self.f_hz[k], self.H[..., k], self.coherence[..., k], self.std_error[..., k],
                   self.estimator, self.averages)


def default_segment(n: int) -> int:
    """Largest power of two ``<= n / 8`` (at least 16 averages at 50% overlap), at least 64.

    Parameters
    ----------
    n : int
        Number of samples of the record.

    Returns
    -------
    int
        Welch segment length (samples); the frequency resolution is ``fs / nperseg``.

    Examples
    --------
    >>> default_segment(8192), default_segment(60 * 1024), default_segment(100)
    (1024, 4096, 64)
    """
    return max(64, 2 ** int(np.floor(np.log2(max(n / 8, 1)))))


def _check_signals(u, y, fs):
    u = np.atleast_2d(np.asarray(u, dtype=float))
    y = np.atleast_2d(np.asarray(y, dtype=float))
    if u.shape[1] != y.shape[1]:
        raise InputError(f"inputs and outputs differ in length ({u.shape[1]} and {y.shape[1]} samples)")
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        raise InputError("the records hold NaN or infinite samples")
    if not (isinstance(fs, (int, float)) and np.isfinite(fs) and fs > 0):
        raise ParameterError("fs", f"must be a positive sampling rate, got {fs!r}")
    if np.any(np.std(u, axis=1) == 0):
        raise InputError("an input is constant: it excites nothing, so no FRF can be estimated")
    return u, y


def _spectra(a, b, fs, nperseg):
    f, S = scipy.signal.csd(a, b, fs=fs, window="hann", nperseg=nperseg, noverlap=nperseg // 2,
                            detrend="constant", scaling="density")
    return f, S


def estimate_frf(u, y, fs: float, *, nperseg: int | None = None, estimator: str = "H1") -> Frf:
    """FRF of outputs ``y`` (``p x N``) to inputs ``u`` (``m x N``) (module docstring).

    Parameters
    ----------
    u : array_like
        Inputs, ``(N,)`` or ``(m, N)`` (e.g. the commands ``x_c``, in); none constant.
    y : array_like
        Outputs, ``(N,)`` or ``(p, N)`` (e.g. the measured ``x_m``, in).
    fs : float
        Sampling rate (Hz).
    nperseg : int, optional
        Welch segment length, 8 to ``N`` samples (default :func:`default_segment`).
    estimator : {"H1", "H2", "Hv"}
        The estimator; several inputs take ``"H1"`` only.

    Returns
    -------
    Frf
        ``H`` of shape ``(p, m, F)`` at the Welch frequencies without DC,
        ``f_hz = fs / nperseg, 2 fs / nperseg, ...``; coherence and standard
        error of the same shape.

    Raises
    ------
    InputError
        Inputs and outputs of different lengths, non-finite samples, a constant
        input, or simultaneous inputs correlated in a bin (condition number of
        ``S_uu`` above :data:`MAX_INPUT_CONDITION`).
    ParameterError
        A bad ``fs``, ``nperseg`` or ``estimator``.

    Examples
    --------
    >>> import numpy as np, scipy.signal
    >>> rng = np.random.default_rng(0)
    >>> u = rng.standard_normal(8192)
    >>> y = scipy.signal.lfilter([0.5], [1.0, -0.5], u)        # DC gain 1
    >>> frf = estimate_frf(u, y, 100.0)
    >>> round(float(abs(frf.H[0, 0, 1])), 2), bool(frf.coherence[0, 0, 1] > 0.99)
    (1.0, True)

    Two independent inputs at once (``H = S_yu S_uu^-1``), the 2 x 2 response in the first bin:

    >>> u2 = rng.standard_normal((2, 8192))
    >>> y2 = np.vstack([scipy.signal.lfilter([0.5], [1, -0.5], u2[0]) + 0.2 * u2[1], u2[1] - 0.3 * u2[0]])
    >>> np.round(estimate_frf(u2, y2, 100.0).H[:, :, 0].real, 2).tolist()
    [[1.0, 0.2], [-0.3, 1.0]]
    """
    u, y = _check_signals(u, y, fs)
    n = u.shape[1]
    seg = default_segment(n) if nperseg is None else int(nperseg)
    if seg < 8 or seg > n:
        raise ParameterError("nperseg", f"must be 8..{n} samples, got {nperseg}")
    if estimator not in ("H1", "H2", "Hv"):
        raise ParameterError("estimator", f"must be 'H1', 'H2' or 'Hv', got {estimator!r}")
    averages = max(1, 2 * n // seg - 1)
    m, p = u.shape[0], y.shape[0]
    f, _ = _spectra(u[0], u[0], fs, seg)
    Suu = np.empty((m, m, f.size), dtype=complex)
    Syu = np.empty((p, m, f.size), dtype=complex)
    Syy = np.empty((p, f.size))
    for i in range(m):
        for j in range(m):
            Suu[i, j] = _spectra(u[i], u[j], fs, seg)[1]       # csd(a, b) = E[conj(A) B]
        for k in range(p):
            Syu[k, i] = _spectra(u[i], y[k], fs, seg)[1]
    for k in range(p):
        Syy[k] = _spectra(y[k], y[k], fs, seg)[1].real
    keep = f > 0
    f, Suu, Syu, Syy = f[keep], Suu[..., keep], Syu[..., keep], Syy[:, keep]
    if m == 1:
        suu = Suu[0, 0].real
        H1 = Syu[:, 0, :] / suu
        coh = np.abs(Syu[:, 0, :]) ** 2 / (suu[None, :] * Syy)
        if estimator == "H1":
            H = H1
        else:
            H2 = Syy / np.conj(Syu[:, 0, :])
            H = H2 if estimator == "H2" else np.sqrt(np.abs(H1) * np.abs(H2)) * np.exp(1j * np.angle(H1))
        H = H[:, None, :]
        coh = np.clip(coh, 0.0, 1.0)[:, None, :]
    else:
        if estimator != "H1":
            raise ParameterError("estimator", "simultaneous inputs use the H1 estimator")
        A = Suu.transpose(2, 0, 1)                              # (F, m, m): E[U_i^* U_j]
        cond = np.linalg.cond(A)
        bad = np.flatnonzero(cond > MAX_INPUT_CONDITION)
        if bad.size:
            raise InputError(f"the inputs are correlated at {f[bad[0]]:.4g} Hz (condition number "
                             f"{cond[bad[0]]:.2g}): excite the actuators one at a time or with "
                             "independent signals")
        B = Syu.transpose(2, 0, 1)                              # (F, p, m): E[U_i^* Y_k]
        # B = H A^T  =>  H^T = A^-1 B^T
        Hf = np.linalg.solve(A, B.transpose(0, 2, 1)).transpose(0, 2, 1)   # (F, p, m)
        H = Hf.transpose(1, 2, 0)
        # multiple coherence of each output: (H E[U U^H] H^H) / S_yy, E[U_i U_j^*] = A[j, i]
        pred = np.real(np.einsum("fki,fji,fkj->fk", Hf, A, np.conj(Hf)))
        coh_out = pred / Syy.T
        coh = np.clip(np.repeat(coh_out.T[:, None, :], m, axis=1), 0.0, 1.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        err = np.sqrt(1 - coh) / (np.sqrt(coh) * np.sqrt(2 * averages))
    err = np.where(np.isfinite(err), err, np.inf)
    return Frf(f_hz=f, H=H, coherence=coh, std_error=err, estimator=estimator, averages=averages)


def frf_from_experiments(records, *, nperseg: int | None = None, estimator: str = "H1") -> Frf:
    """MIMO FRF from one record per excited actuator (seed Sec. 8.1).

    Each record holds every command and measurement; the actuator with the
    largest RMS command is the one excited, and its column of ``H`` comes from
    that record (``H1`` or ``H2`` per entry, ordinary coherence).

    Parameters
    ----------
    records : iterable of Record
        One record per actuator, each with every ``x_c1..x_cn`` and ``x_m1..x_mn``
        column, all at the same sampling rate and of the same length.
    nperseg : int, optional
        Welch segment length (default :func:`default_segment`).
    estimator : {"H1", "H2", "Hv"}
        The SISO estimator used for each entry.

    Returns
    -------
    Frf
        ``H`` of shape ``(n, n, F)``: column ``j`` from the record exciting actuator ``j + 1``.

    Raises
    ------
    InputError
        No records, records of different actuators, rates or lengths, an
        actuator excited in two records, or one excited in none.

    Examples
    --------
    A 2 x 2 plant (DC gains 1, 0.5, 0.5, 2; 100 rad/s poles), one synthetic test per actuator:

    >>> import control, numpy as np
    >>> from rths_design.identify import white_noise_test
    >>> den = [0.01, 1.0]
    >>> G = control.tf([[[1.0], [0.5]], [[0.5], [2.0]]], [[den, den], [den, den]])
    >>> recs = [white_noise_test(G, duration=8.0, seed=s, actuator=j) for j, s in ((0, 1), (1, 2))]
    >>> frf = frf_from_experiments(recs)
    >>> frf.H.shape, np.round(np.abs(frf.H[:, :, 0]), 2).tolist()       # the 1 Hz bin
    ((2, 2, 512), [[0.99, 0.49], [0.49, 1.98]])
    """
    records = list(records)
    if not records:
        raise InputError("give at least one record")
    n = records[0].actuators
    fs = records[0].fs
    cols = {}
    for r in records:
        if r.actuators != n or abs(r.fs - fs) > 1e-9 * fs:
            raise InputError(f"{r.path}: every record needs the same actuators and sample rate")
        uc = r.commands()
        j = int(np.argmax(np.std(uc, axis=1)))
        if j in cols:
            raise InputError(f"{r.path}: actuator {j + 1} is excited in two records")
        cols[j] = estimate_frf(uc[j], r.measured(), fs, nperseg=nperseg, estimator=estimator)
    missing = sorted(set(range(n)) - set(cols))
    if missing:
        raise InputError(f"no record excites actuator {missing[0] + 1}: one record per actuator is needed")
    f = cols[0].f_hz
    for c in cols.values():
        if c.f_hz.size != f.size:
            raise InputError("the records differ in length: give the same nperseg")
    H = np.concatenate([cols[j].H for j in range(n)], axis=1)
    coh = np.concatenate([cols[j].coherence for j in range(n)], axis=1)
    err = np.concatenate([cols[j].std_error for j in range(n)], axis=1)
    return Frf(f_hz=f, H=H, coherence=coh, std_error=err, estimator=estimator,
               averages=min(c.averages for c in cols.values()))


def frf_from_records(records, *, nperseg: int | None = None, estimator: str = "H1") -> Frf:
    """The FRF of a test, SISO or MIMO, chosen by the records (what ``rths-design identify`` does).

    Parameters
    ----------
    records : sequence of Record
        One record of one actuator (SISO), or one record per excited actuator (MIMO,
        :func:`frf_from_experiments`).
    nperseg : int, optional
        Welch segment length (default :func:`default_segment`).
    estimator : {"H1", "H2", "Hv"}
        For SISO; MIMO entries are ``H1`` or ``H2``.

    Returns
    -------
    Frf

    Raises
    ------
    InputError
        Several records of one actuator, or records that do not fit together.

    Examples
    --------
    >>> import control
    >>> from rths_design.identify import white_noise_test
    >>> G = control.tf([2.59e9], [1, 6.12e2, 2.82e5, 4.59e7, 2.60e9])      # seed eq. (6.14)
    >>> frf = frf_from_records([white_noise_test(G, duration=8.0, seed=1)])
    >>> frf.H.shape[:2], frf.estimator
    ((1, 1), 'H1')
    """
    records = list(records)
    if not records:
        raise InputError("give at least one record")
    if records[0].actuators == 1:
        if len(records) != 1:
            raise InputError("a single-actuator fit takes one record")
        r = records[0]
        return estimate_frf(r.commands()[0], r.measured(), r.fs, nperseg=nperseg, estimator=estimator)
    return frf_from_experiments(records, nperseg=nperseg, estimator=estimator)
