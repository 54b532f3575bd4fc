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
    """Seeded random-phase noise with a flat spectrum in ``band_hz`` (periodic over the record)."""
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
    """Steady-state outputs ``(p, N)`` of continuous ``G`` to periodic inputs ``u`` (``(m, N)``)."""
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
