"""Test signals and exact synthetic records for planning and checking identification.

:func:`band_limited_noise` draws seeded random-phase white noise with a flat
spectrum in a band (a periodic multisine over the record, so its samples are
those of a continuous band-limited signal). :func:`periodic_response` gives
the steady-state response of a *continuous* plant (with an optional input
delay) to that periodic signal by multiplying its DFT by ``G(j w)``: exact,
with no hold or integrator error. Real actuators are driven through a D/A
hold, which adds ``T/2`` of delay (0.49 ms at 1024 Hz): fit a delay when
identifying from such records.
"""

from __future__ import annotations

import numpy as np

from ..exceptions import ParameterError
from ..lti import frequency_response
from ..records import Record

__all__ = ["band_limited_noise", "periodic_response", "white_noise_test"]


def band_limited_noise(fs: float, duration: float, band_hz=(0.0, 100.0), rms: float = 1.0,
                       seed: int = 0) -> np.ndarray:
    """Seeded random-phase noise with a flat spectrum in ``band_hz`` (periodic over the record).

    Every DFT bin with ``lo < f <= hi`` gets unit magnitude and a random
    phase, every other bin zero; the inverse DFT is scaled to ``rms``.

    Parameters
    ----------
    fs : float
        Sampling rate (Hz).
    duration : float
        Length (s); ``round(fs duration)`` samples, at least 16.
    band_hz : (lo, hi)
        Band (Hz); ``lo`` itself and DC are excluded.
    rms : float
        Standard deviation of the signal (the command's unit, e.g. in).
    seed : int
        Seed of the phases (:func:`numpy.random.default_rng`).

    Returns
    -------
    ndarray
        ``(N,)`` signal, zero mean.

    Raises
    ------
    ParameterError
        Fewer than 16 samples, or a band that holds no frequency bin.

    Examples
    --------
    >>> u = band_limited_noise(1024.0, 4.0, (0.0, 50.0), rms=0.05, seed=3)
    >>> U = np.abs(np.fft.rfft(u))
    >>> f = np.fft.rfftfreq(u.size, 1 / 1024)
    >>> u.shape, round(float(np.std(u)), 6), bool(np.all(U[f > 50] < 1e-9))
    ((4096,), 0.05, True)
    >>> bool(np.allclose(U[(f > 0) & (f <= 50)], U[1]))                     # flat in the band
    True
    """
    n = int(round(fs * duration))
    if n < 16:
        raise ParameterError("duration", f"gives {n} samples (at least 16)")
    lo, hi = band_hz
    f = np.fft.rfftfreq(n, 1.0 / fs)
    keep = (f > max(lo, 0.0)) & (f <= hi)
    if not keep.any():
        raise ParameterError("band_hz", f"holds no frequency bin of a {duration:g} s record")
    rng = np.random.default_rng(seed)
    U = np.zeros(f.size, dtype=complex)
    U[keep] = np.exp(2j * np.pi * rng.random(int(keep.sum())))
    u = np.fft.irfft(U, n)
    return u * (rms / np.std(u))


def periodic_response(G, u, fs: float, delay_s: float = 0.0) -> np.ndarray:
    """Steady-state outputs ``(p, N)`` of continuous ``G`` to periodic inputs ``u`` (``(m, N)``).

    ``Y(f) = G(j 2 pi f) exp(-j 2 pi f delay_s) U(f)`` on the DFT grid of the
    record, transformed back: exact for a ``u`` that is periodic over the
    record (as :func:`band_limited_noise` is), with no hold or integrator error.

    Parameters
    ----------
    G : control.TransferFunction or control.StateSpace
        Continuous plant with ``m`` inputs and ``p`` outputs.
    u : array_like
        ``(N,)`` or ``(m, N)`` inputs, one period.
    fs : float
        Sampling rate (Hz).
    delay_s : float
        Input delay (s), any value (not only whole samples).

    Returns
    -------
    ndarray
        ``(p, N)`` outputs.

    Raises
    ------
    ParameterError
        ``u`` holds a number of signals other than the plant's inputs.

    Examples
    --------
    >>> import control
    >>> u = band_limited_noise(1024.0, 4.0, (0.0, 50.0), seed=3)
    >>> y = periodic_response(control.tf([1.0], [0.01, 1.0]), u, 1024.0)
    >>> y.shape, round(float(np.std(y) / np.std(u)), 4)
    ((1, 4096), 0.6322)
    >>> late = periodic_response(control.tf([1.0], [1.0]), u, 1024.0, delay_s=2 / 1024)
    >>> bool(np.allclose(late[0], np.roll(u, 2)))                           # two samples of delay
    True
    """
    u = np.atleast_2d(np.asarray(u, dtype=float))
    n = u.shape[1]
    f = np.fft.rfftfreq(n, 1.0 / fs)
    H = frequency_response(G, f) * np.exp(-2j * np.pi * f * delay_s)
    if H.shape[1] != u.shape[0]:
        raise ParameterError("u", f"the plant has {H.shape[1]} inputs, got {u.shape[0]} signals")
    Y = np.einsum("pmf,mf->pf", H, np.fft.rfft(u, axis=1))
    return np.fft.irfft(Y, n, axis=1)


def white_noise_test(G, fs: float = 1024.0, duration: float = 60.0, band_hz=(0.0, 100.0),
                     rms: float = 0.05, noise: float = 0.02, delay_s: float = 0.0, seed: int = 0,
                     actuator: int = 0) -> Record:
    """A synthetic white-noise test of ``G`` (the seed's identification test, Sec. 4.2).

    The command of ``actuator`` is band-limited noise of RMS ``rms``; every
    output gets seeded white measurement noise of ``noise`` times its RMS.

    Parameters
    ----------
    G : control.TransferFunction or control.StateSpace
        Continuous plant ``x_c -> x_m`` (SISO or MIMO).
    fs : float
        Sampling rate (Hz).
    duration : float
        Length of the record (s).
    band_hz : (lo, hi)
        Band of the command (Hz).
    rms : float
        RMS of the command (in).
    noise : float
        RMS of the measurement noise as a fraction of each output's standard deviation.
    delay_s : float
        Input delay of the plant (s).
    seed : int
        Seed of the command (``seed``) and of the noise (``seed + 1``).
    actuator : int
        Index (from 0) of the excited input; the others are held at zero.

    Returns
    -------
    Record
        Columns ``x_c``, ``x_m`` (SISO) or ``x_c1..x_cm``, ``x_m1..x_mp``,
        time from 0; ``path`` names the test.

    Examples
    --------
    >>> import control
    >>> r = white_noise_test(control.tf([1.0], [0.01, 1.0]), duration=4.0, seed=1)
    >>> r.path, sorted(r.columns), r.t.size, r.fs
    ('<white-noise test of actuator 1>', ['x_c', 'x_m'], 4096, 1024.0)
    >>> round(float(np.std(r.columns["x_c"])), 4)                         # in
    0.05
    """
    m = G.ninputs
    t = np.arange(int(round(fs * duration))) / fs
    u = np.zeros((m, t.size))
    u[actuator] = band_limited_noise(fs, duration, band_hz, rms, seed)
    y = periodic_response(G, u, fs, delay_s)
    rng = np.random.default_rng(seed + 1)
    y = y + noise * np.std(y, axis=1, keepdims=True) * rng.standard_normal(y.shape)
    if m == 1:
        cols = {"x_c": u[0], "x_m": y[0]}
    else:
        cols = {f"x_c{i + 1}": u[i] for i in range(m)} | {f"x_m{i + 1}": y[i] for i in range(y.shape[0])}
    return Record(path=f"<white-noise test of actuator {actuator + 1}>", t=t, columns=cols)
