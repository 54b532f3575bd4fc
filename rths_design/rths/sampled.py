"""The sampled-data RTHS loop as one discrete linear system, and its stability limit.

Timing convention ("CR next-step", the one of the seed's lab loop at 1024 Hz):
at tick ``k`` (time ``k T``)

1. the plant's displacement ``x_m[k]`` and the specimen force
   ``f_m[k] = K_e x_m + C_e x_m' + M_e x_m''`` are measured (derivatives at
   ``t = kT-``, i.e. with the command held over the previous step);
2. the numerical substructure ``M_n x'' + C_n x' + K_n x = -M_t a_g - f_m``
   takes its acceleration ``a_k`` by equilibrium (seed eq. 2.8);
3. the explicit CR algorithm (Chen & Ricles 2008; seed eqs. 2.6-2.7) gives the
   next-step displacement ``x_{k+1}``, which is the controller's ``x_d``;
4. the controller computes ``x_c[k]`` from ``x_d = x_{k+1}`` and ``x_m[k]``;
5. ``x_c[k]`` is held by a zero-order hold over ``[kT, (k+1)T)`` (the plant is
   discretized exactly, :func:`rths_design.synthesis.zoh`).

An optional extra loop delay of ``delay_samples`` ticks is placed on the
command. The whole loop is one matrix ``Phi``: the loop is stable exactly when
its spectral radius is below one. The ground acceleration ``a_g[k]`` is the
input; outputs are ``x_d = x_{k+1}``, ``x_m``, ``x_c`` and ``f_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import control
import numpy as np

from ..exceptions import InputError, ParameterError
from ..synthesis.discretize import check_rate
from .partition import SdofPartition

__all__ = ["sampled_rths_loop", "SampledStability", "sampled_stability", "cr_parameters"]


def cr_parameters(M: float, C: float, K: float, dt: float) -> float:
    """CR integration constant ``alpha_1 = alpha_2 = 4 M / (4 M + 2 dt C + dt^2 K)`` (eq. 2.7)."""
    return 4.0 * M / (4.0 * M + 2.0 * dt * C + dt * dt * K)


def _as_discrete_controller(K, fs: float) -> control.StateSpace:
    C = control.ss(K)
    if C.dt in (0, None):
        raise ParameterError("controller", "must be discrete-time at fs (export it or use tustin)")
    if C.dt is not True and not math.isclose(C.dt, 1.0 / fs, rel_tol=1e-9):
        raise ParameterError("controller", f"runs at {1 / C.dt:g} Hz, not at fs = {fs:g} Hz")
    if (C.ninputs, C.noutputs) != (2, 1):
        raise ParameterError("controller", f"must map [x_d, x_m] to x_c (2 inputs, 1 output), "
                                           f"got {C.ninputs} -> {C.noutputs}")
    return C


def sampled_rths_loop(partition: SdofPartition, plant, controller, fs: float = 1024.0, *,
                      cr_basis: str = "numerical", delay_samples: int = 0) -> control.StateSpace:
    """Discrete state-space of the RTHS loop (module docstring for the timing).

    Parameters
    ----------
    partition : SdofPartition
        Numerical and experimental parts.
    plant : LTI
        Continuous SISO plant ``x_c -> x_m``, strictly proper (``D = 0``).
    controller : control.StateSpace
        Discrete controller ``[x_d, x_m] -> x_c`` at ``fs`` (interfaces.md section 2).
    fs : float
        Loop rate (Hz).
    cr_basis : {"numerical", "total"}
        Matrices in the CR constants of eq. (2.7): the numerical model the
        computer integrates (default) or the whole reference structure.
    delay_samples : int
        Extra pure delay on the command, in ticks.

    Returns
    -------
    control.StateSpace
        ``dt = 1/fs``, input ``a_g``, outputs ``x_d, x_m, x_c, f_m``.
    """
    fs = check_rate(fs)
    T = 1.0 / fs
    if not isinstance(partition, SdofPartition):
        raise ParameterError("partition", f"expected an SdofPartition, not {type(partition).__name__}")
    P = control.ss(plant)
    if P.dt not in (0, None) or (P.ninputs, P.noutputs) != (1, 1):
        raise ParameterError("plant", "must be a continuous SISO system x_c -> x_m")
    if np.any(P.D != 0):
        raise ParameterError("plant", "must be strictly proper (an actuator has no direct feedthrough)")
    if cr_basis not in ("numerical", "total"):
        raise ParameterError("cr_basis", f"must be 'numerical' or 'total', got {cr_basis!r}")
    if not (isinstance(delay_samples, int) and 0 <= delay_samples <= 1000):
        raise ParameterError("delay_samples", f"must be an integer 0-1000, got {delay_samples!r}")
    Kc = _as_discrete_controller(controller, fs)
    p = partition
    Mn, Cn, Kn = p.Mn, p.Cn, p.Kn
    M, C, Kk = (Mn, Cn, Kn) if cr_basis == "numerical" else (p.Mt, p.Ct, p.Kt)
    alpha = cr_parameters(M, C, Kk, T)
    Pz = control.sample_system(P, T, method="zoh")
    A, B, Cp = P.A, P.B, P.C
    n, nk, d = P.nstates, Kc.nstates, delay_samples
    # state z = [x_p (n), u_prev (1), x (1), v (1), x_k (nk), delay line (d)]
    iu, ix, iv, ik, idl = n, n + 1, n + 2, n + 3, n + 3 + nk
    N = idl + d
    # f_m as a row over z (derivatives at kT- with the held command u_prev)
    fm = np.zeros(N)
    fm[:n] = (p.Ke * Cp + p.Ce * Cp @ A + p.Me * Cp @ A @ A).ravel()
    fm[iu] = (p.Ce * Cp @ B + p.Me * Cp @ A @ B).item()
    xm = np.zeros(N)
    xm[:n] = Cp.ravel()
    # a_k = (-Mt a_g - f_m - Cn v - Kn x) / Mn
    acc = -fm.copy()
    acc[iv] -= Cn
    acc[ix] -= Kn
    acc /= Mn
    acc_g = -p.Mt / Mn
    xnext = alpha * T * T * acc
    xnext[ix] += 1.0
    xnext[iv] += T
    xnext_g = alpha * T * T * acc_g
    vnext = alpha * T * acc
    vnext[iv] += 1.0
    vnext_g = alpha * T * acc_g
    Bd, Bm = Kc.B[:, [0]], Kc.B[:, [1]]
    Dd, Dm = float(Kc.D[0, 0]), float(Kc.D[0, 1])
    xc = Dd * xnext + Dm * xm
    xc[ik:ik + nk] += Kc.C.ravel()
    xc_g = Dd * xnext_g
    Phi = np.zeros((N, N))
    Gam = np.zeros((N, 1))
    applied, applied_g = (xc, xc_g) if d == 0 else (np.eye(N)[idl + d - 1], 0.0)
    Phi[:n] = Pz.A @ np.eye(N)[:n] + Pz.B @ applied[None, :]
    Gam[:n, 0] = Pz.B.ravel() * applied_g
    Phi[iu] = applied
    Gam[iu, 0] = applied_g
    Phi[ix], Gam[ix, 0] = xnext, xnext_g
    Phi[iv], Gam[iv, 0] = vnext, vnext_g
    Phi[ik:ik + nk] = Kc.A @ np.eye(N)[ik:ik + nk] + Bd @ xnext[None, :] + Bm @ xm[None, :]
    Gam[ik:ik + nk, 0] = Bd.ravel() * xnext_g
    if d:
        Phi[idl] = xc
        Gam[idl, 0] = xc_g
        for j in range(1, d):
            Phi[idl + j, idl + j - 1] = 1.0
    Cout = np.vstack([xnext, xm, xc, fm])
    Dout = np.array([[xnext_g], [0.0], [xc_g], [0.0]])
    return control.ss(Phi, Gam, Cout, Dout, T, inputs=["a_g"], outputs=["x_d", "x_m", "x_c", "f_m"])


@dataclass(frozen=True)
class SampledStability:
    """Stability of the sampled RTHS loop over a sweep of reference frequencies.

    Attributes
    ----------
    frequencies_hz : ndarray
        Reference frequencies evaluated.
    spectral_radius : ndarray
        Largest closed-loop pole magnitude at each frequency (< 1: stable).
    stable : ndarray of bool
    limit_hz : float or None
        Highest frequency of the stable run that starts at the first frequency
        (None if the first is already unstable).
    first_unstable_hz : float or None
        First unstable frequency of the sweep (None if all are stable).
    timing : str
        The timing convention (module docstring).
    """

    frequencies_hz: np.ndarray
    spectral_radius: np.ndarray
    stable: np.ndarray
    limit_hz: float | None
    first_unstable_hz: float | None
    timing: str = "CR next-step x_d, ZOH command, f_m at kT-"


def sampled_stability(plant, controller, frequencies_hz, fs: float = 1024.0, *,
                      partition=SdofPartition.table_7_1, cr_basis: str = "numerical",
                      delay_samples: int = 0) -> SampledStability:
    """Spectral radius of the sampled loop for each reference frequency of a partition family.

    ``partition`` maps a frequency (Hz) to an :class:`SdofPartition`; the
    default is the seed's Table 7.1 matrix.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. 6.17
    >>> K = control.ss([], [], [], [[1.0, 0.0]], 1 / 1024)            # no outer loop
    >>> sampled_stability(G, K, [1.0]).stable.tolist()                # seed: unstable at 1 Hz
    [False]
    """
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=float))
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise InputError("frequencies_hz must be positive finite numbers")
    rho = np.empty(f.size)
    for i, fi in enumerate(f):
        loop = sampled_rths_loop(partition(float(fi)), plant, controller, fs, cr_basis=cr_basis,
                                 delay_samples=delay_samples)
        rho[i] = np.max(np.abs(np.linalg.eigvals(loop.A)))
    stable = rho < 1.0
    if stable.all():
        first_bad = None
    else:
        first_bad = float(f[np.argmin(stable)])
    limit = None if not stable[0] else float(f[:np.argmin(stable)][-1] if not stable.all() else f[-1])
    return SampledStability(frequencies_hz=f, spectral_radius=rho, stable=stable, limit_hz=limit,
                            first_unstable_hz=first_bad)
