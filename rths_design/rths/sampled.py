"""The sampled-data RTHS loop as one discrete linear system, and its stability.

Timing convention ("CR next-step", the one of the seed's lab loop at 1024 Hz):
at tick ``k`` (time ``k T``)

1. the plant's displacements ``x_m[k]`` and the specimen forces
   ``f_m[k] = K_e x_m + C_e x_m' + M_e x_m''`` are measured (derivatives at
   ``t = kT-``, i.e. with the command held over the previous step);
2. the numerical substructure ``M_n x'' + C_n x' + K_n x = -M_t i a_g - f_m``
   advances one step:

   - ``integrator="cr"`` (default): the explicit CR algorithm (Chen & Ricles
     2008; seed eqs. (2.6)-(2.8)) takes ``a_k`` by equilibrium at ``k`` and gives
     the next-step displacement ``x_{k+1}`` explicitly;
   - ``integrator="newmark"``: Newmark average acceleration (``gamma = 1/2``,
     ``beta = 1/4``) solves equilibrium at ``k+1`` with the force measured at
     ``k`` (the force at ``k+1`` is not measured before the command is sent);

3. ``x_{k+1}`` is the controller's ``x_d``; the controller computes ``x_c[k]``
   from ``x_d = x_{k+1}`` and ``x_m[k]``;
4. ``x_c[k]`` is held by a zero-order hold over ``[kT, (k+1)T)`` (the plant is
   discretized exactly), after an optional extra loop delay of
   ``delay_samples`` ticks.

The whole loop is one matrix ``Phi``: the loop is stable exactly when its
spectral radius is below one. The ground acceleration ``a_g[k]`` is the input;
outputs are ``x_d``, ``x_m``, ``x_c`` and ``f_m`` (one per degree of freedom).
"""

from __future__ import annotations

import math

import control
import numpy as np

from ..delays import delayed_zoh
from ..exceptions import ParameterError
from ..plants.model import linear_parts
from ..validation import check_rate
from .partition import Partition

__all__ = ["sampled_rths_loop", "SampledLoop", "cr_parameters", "spectral_radius", "TIMING", "MAX_DELAY_SAMPLES",
           "check_delay_samples"]

#: Largest extra loop delay (ticks): the sampled analysis, the simulator and ``--delay`` refuse more.
MAX_DELAY_SAMPLES = 1000


def check_delay_samples(delay_samples) -> int:
    """``delay_samples`` as a whole number of ticks ``0-MAX_DELAY_SAMPLES``.

    Parameters
    ----------
    delay_samples : int
        An extra loop delay (ticks).

    Returns
    -------
    int

    Raises
    ------
    ParameterError
        Not an integer (a bool is not one), or out of range.

    Examples
    --------
    >>> check_delay_samples(3)
    3
    """
    if isinstance(delay_samples, bool) or not isinstance(delay_samples, (int, np.integer)) \
            or not 0 <= delay_samples <= MAX_DELAY_SAMPLES:
        raise ParameterError("delay_samples", f"must be an integer 0-{MAX_DELAY_SAMPLES}, got {delay_samples!r}")
    return int(delay_samples)

#: The timing convention of this module, as reported with every answer.
TIMING = {"cr": "sampled: CR next-step x_d, ZOH command, f_m at kT-",
          "newmark": "sampled: Newmark (average acceleration) with the force measured at kT, "
                     "ZOH command, f_m at kT-"}


def cr_parameters(M, C, K, dt: float) -> np.ndarray:
    """CR integration matrix ``alpha_1 = alpha_2 = 4 (4 M + 2 dt C + dt^2 K)^-1 M`` (eq. (2.7)).

    Parameters
    ----------
    M, C, K : array_like
        Mass (lb-s^2/in), damping (lb-s/in) and stiffness (lb/in) of the integrated model,
        ``n x n`` (scalars for one DOF).
    dt : float
        Integration step (s).

    Returns
    -------
    ndarray
        ``alpha_1 = alpha_2``, ``n x n`` (dimensionless).

    Examples
    --------
    >>> round(float(cr_parameters(2.0, 3.0, 400.0, 0.01)[0, 0]), 12)    # 8 / (8 + 0.06 + 0.04)
    0.987654320988
    """
    M, C, K = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (M, C, K))
    return 4.0 * np.linalg.solve(4.0 * M + 2.0 * dt * C + dt * dt * K, M)


def _as_discrete_controller(K, fs: float, n: int) -> control.StateSpace:
    if not isinstance(K, (control.StateSpace, control.TransferFunction)):
        raise ParameterError("controller", f"expected a control.StateSpace, not {type(K).__name__}")
    C = control.ss(K)
    if C.dt in (0, None):
        raise ParameterError("controller", "must be discrete-time at fs (export it or use tustin)")
    if C.dt is not True and not math.isclose(C.dt, 1.0 / fs, rel_tol=1e-9):
        raise ParameterError("controller", f"runs at {1 / C.dt:g} Hz, not at fs = {fs:g} Hz")
    if (C.ninputs, C.noutputs) != (2 * n, n):
        raise ParameterError("controller", f"must map [x_d, x_m] to x_c ({2 * n} inputs, {n} "
                                           f"outputs), got {C.ninputs} -> {C.noutputs}")
    return C


class SampledLoop:
    """The plant and controller of a sampled RTHS loop, prepared once for many partitions.

    :func:`sampled_rths_loop` builds one loop; a stability search over a family
    of partitions (hundreds of members, many candidate controllers in the
    robust design) builds the plant's ZOH and the controller's realization once
    here and assembles only the partition-dependent rows per member.

    Parameters
    ----------
    plant : control.LTI
        Continuous plant ``x_c -> x_m``, ``n x n``, strictly proper (``D = 0``).
    controller : control.StateSpace or control.TransferFunction
        Discrete controller ``[x_d; x_m] -> x_c`` at ``fs``.
    fs : float
        Loop rate (Hz).
    integrator : {"cr", "newmark"}
        Integrator of the numerical substructure (module docstring).
    delay_samples : int
        Extra pure delay on the command, in ticks (0-1000).
    dofs : int, optional
        Degrees of freedom ``n`` (default: the plant's inputs).

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = control.ss([], [], [], [[1.0, 0.0]], 1 / 1024)            # no outer loop
    >>> loop = SampledLoop(G, K, 1024.0)
    >>> loop.radius(Partition.table_7_1(1.0)) > 1                      # seed: unstable at 1 Hz
    True

    With the seed's H-infinity controller, one prepared loop for several partitions:

    >>> from rths_design.synthesis import loopshape
    >>> hinf = SampledLoop(G, loopshape(G).discrete, 1024.0)
    >>> [round(hinf.radius(Partition.table_7_1(f)), 4) for f in (10.0, 20.0)]   # lab: stable to 25 Hz
    [0.9968, 1.0222]
    """

    def __init__(self, plant, controller, fs: float = 1024.0, *, integrator: str = "cr",
                 delay_samples: int = 0, dofs: int | None = None):
        self.fs = check_rate(fs)
        self.T = 1.0 / self.fs
        P, delays = linear_parts(plant)
        n = P.ninputs if dofs is None else dofs
        if P.dt not in (0, None) or (P.ninputs, P.noutputs) != (n, n):
            raise ParameterError("plant", f"must be a continuous {n} x {n} system x_c -> x_m "
                                          f"(one actuator per degree of freedom)")
        if np.any(P.D != 0):
            raise ParameterError("plant", "must be strictly proper (an actuator has no direct feedthrough)")
        if integrator not in TIMING:
            raise ParameterError("integrator", f"must be 'cr' or 'newmark', got {integrator!r}")
        self.n, self.integrator, self.delay = n, integrator, check_delay_samples(delay_samples)
        self.Kc = _as_discrete_controller(controller, self.fs, n)
        # the plant behind the hold, exactly with its input delays; its state s = [x_p; past commands]
        dz = delayed_zoh(P.A, P.B, delays, self.fs)
        self.delays = dz.delays
        self.PzA, self.PzB = dz.Ad, dz.Bd
        # plant output and its first two derivatives at kT-, with the held input u_h = H s
        Cp = dz.output(P.C)
        CA, CAA = dz.output(P.C @ P.A), dz.output(P.C @ P.A @ P.A)
        CB, CAB = P.C @ P.B, P.C @ P.A @ P.B
        self.Cp = Cp
        self.CpA, self.CpAA = CA + CB @ dz.H, CAA + CAB @ dz.H

    def matrices(self, partition: Partition, *, force_inputs: bool = False):
        """``(Phi, Gam, Cout, Dout)`` of the loop for ``partition`` (outputs ``x_d, x_m, x_c, f_m``).

        ``force_inputs`` adds ``n`` inputs after ``a_g``: forces added to the measured ``f_m``
        (e.g. a damper beside the specimen), and two output blocks after ``f_m``: the plant
        velocity ``x_m'`` at ``kT-`` and the numerical substructure's acceleration of the step.
        """
        if not isinstance(partition, Partition):
            raise ParameterError("partition", f"expected a Partition, not {type(partition).__name__}")
        n, T, Kc, p = self.n, self.T, self.Kc, partition
        if p.dofs != n:
            raise ParameterError("plant", f"must be a continuous {p.dofs} x {p.dofs} system x_c -> x_m "
                                          f"(one actuator per degree of freedom)")
        npl, nk, d = self.PzA.shape[0], Kc.nstates, self.delay
        na = n if self.integrator == "newmark" else 0
        # state z = [plant with its delay line, x, v, a (Newmark), x_k, loop delay line]
        sl = {}
        start = 0
        for name, size in (("p", npl), ("x", n), ("v", n), ("a", na), ("k", nk), ("d", d * n)):
            sl[name] = slice(start, start + size)
            start += size
        N = start
        E = np.eye(N)
        ones = np.ones((n, 1))
        # measured x_m and f_m as maps from z (f_m derivatives at kT- with the held command)
        xm = np.zeros((n, N))
        xm[:, sl["p"]] = self.Cp
        fm = np.zeros((n, N))
        fm[:, sl["p"]] = p.Ke @ self.Cp + p.Ce @ self.CpA + p.Me @ self.CpAA
        force = -fm                                     # F = -M_t i a_g - f_m
        force_g = -p.Mt @ ones
        if force_inputs:
            force_g = np.hstack([force_g, -np.eye(n)])
        ni = force_g.shape[1]
        X, V = E[sl["x"]], E[sl["v"]]
        if self.integrator == "cr":
            alpha = cr_parameters(p.Mn, p.Cn, p.Kn, T)
            Mi = np.linalg.inv(p.Mn)
            acc = Mi @ (force - p.Cn @ V - p.Kn @ X)
            acc_g = Mi @ force_g
            xn = X + T * V + T * T * alpha @ acc
            xn_g = T * T * alpha @ acc_g
            vn = V + T * alpha @ acc
            vn_g = T * alpha @ acc_g
        else:
            g, b = 0.5, 0.25
            Aa = E[sl["a"]]
            Kh = p.Kn + g / (b * T) * p.Cn + p.Mn / (b * T * T)
            Fh = force + p.Mn @ (X / (b * T * T) + V / (b * T) + (0.5 / b - 1) * Aa) \
                + p.Cn @ (g / (b * T) * X + (g / b - 1) * V + T * (0.5 * g / b - 1) * Aa)
            Khi = np.linalg.inv(Kh)
            xn, xn_g = Khi @ Fh, Khi @ force_g
            an = (xn - X) / (b * T * T) - V / (b * T) - (0.5 / b - 1) * Aa
            an_g = xn_g / (b * T * T)
            vn = V + T * ((1 - g) * Aa + g * an)
            vn_g = T * g * an_g
        Bd, Bm = Kc.B[:, :n], Kc.B[:, n:]
        Dd, Dm = Kc.D[:, :n], Kc.D[:, n:]
        xc = Dd @ xn + Dm @ xm
        xc[:, sl["k"]] += Kc.C
        xc_g = Dd @ xn_g
        if d:
            applied, applied_g = E[sl["d"]][(d - 1) * n:], np.zeros((n, ni))
        else:
            applied, applied_g = xc, xc_g
        Phi = np.zeros((N, N))
        Gam = np.zeros((N, ni))
        Phi[sl["p"]] = self.PzA @ E[sl["p"]] + self.PzB @ applied
        Gam[sl["p"]] = self.PzB @ applied_g
        Phi[sl["x"]], Gam[sl["x"]] = xn, xn_g
        Phi[sl["v"]], Gam[sl["v"]] = vn, vn_g
        if na:
            Phi[sl["a"]], Gam[sl["a"]] = an, an_g
        Phi[sl["k"]] = Kc.A @ E[sl["k"]] + Bd @ xn + Bm @ xm
        Gam[sl["k"]] = Bd @ xn_g
        if d:
            ds = sl["d"].start
            Phi[ds:ds + n], Gam[ds:ds + n] = xc, xc_g
            for j in range(1, d):
                Phi[ds + j * n:ds + (j + 1) * n] = E[ds + (j - 1) * n:ds + j * n]
        Cout = np.vstack([xn, xm, xc, fm])
        Dout = np.vstack([xn_g, np.zeros((n, ni)), xc_g, np.zeros((n, ni))])
        if force_inputs:
            vel = np.zeros((n, N))
            vel[:, sl["p"]] = self.CpA
            if self.integrator == "cr":
                acc_z, acc_u = acc, acc_g
            else:
                acc_z, acc_u = an, an_g
            Cout = np.vstack([Cout, vel, acc_z])
            Dout = np.vstack([Dout, np.zeros((n, ni)), acc_u])
        return Phi, Gam, Cout, Dout

    def system(self, partition: Partition) -> control.StateSpace:
        """The loop for ``partition`` as a discrete ``control.StateSpace`` (input ``a_g``)."""
        Phi, Gam, Cout, Dout = self.matrices(partition)
        suffix = [""] if self.n == 1 else [str(i + 1) for i in range(self.n)]
        outputs = [f"{s}{i}" for s in ("x_d", "x_m", "x_c", "f_m") for i in suffix]
        return control.ss(Phi, Gam, Cout, Dout, self.T, inputs=["a_g"], outputs=outputs)

    def radius(self, partition: Partition) -> float:
        """Spectral radius of the loop for ``partition`` (< 1: stable)."""
        Phi = self.matrices(partition)[0]
        return float(np.max(np.abs(np.linalg.eigvals(Phi)))) if Phi.size else 0.0


def sampled_rths_loop(partition: Partition, plant, controller, fs: float = 1024.0, *,
                      integrator: str = "cr", delay_samples: int = 0) -> control.StateSpace:
    """Discrete state-space of the RTHS loop (module docstring for the timing).

    Parameters
    ----------
    partition : Partition
        Numerical and experimental parts (``n`` degrees of freedom).
    plant : LTI
        Continuous plant ``x_c -> x_m``, ``n x n``, strictly proper (``D = 0``).
    controller : control.StateSpace
        Discrete controller ``[x_d; x_m] -> x_c`` at ``fs`` (interfaces.md section 2).
    fs : float
        Loop rate (Hz).
    integrator : {"cr", "newmark"}
        Integrator of the numerical substructure (the CR constants of eq. (2.7)
        use the numerical model's matrices, the model the computer integrates).
    delay_samples : int
        Extra pure delay on the command, in ticks.

    Returns
    -------
    control.StateSpace
        ``dt = 1/fs``, input ``a_g``, outputs ``x_d, x_m, x_c, f_m`` (each ``n``).

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> loop = sampled_rths_loop(Partition.table_7_1(5.0), G, K)
    >>> loop.nstates, loop.output_labels
    (17, ['x_d', 'x_m', 'x_c', 'f_m'])
    >>> round(spectral_radius(loop), 6)
    0.998992
    >>> late = sampled_rths_loop(Partition.table_7_1(5.0), G, K, delay_samples=1)
    >>> round(spectral_radius(late), 6)                               # one tick of latency: unstable
    1.001415
    """
    if not isinstance(partition, Partition):
        raise ParameterError("partition", f"expected a Partition, not {type(partition).__name__}")
    return SampledLoop(plant, controller, fs, integrator=integrator, delay_samples=delay_samples,
                       dofs=partition.dofs).system(partition)


def spectral_radius(loop: control.StateSpace) -> float:
    """Largest closed-loop pole magnitude of a discrete loop (< 1: stable).

    Parameters
    ----------
    loop : control.StateSpace
        A discrete system, e.g. from :func:`sampled_rths_loop`.

    Returns
    -------
    float
        ``max |eig(A)|`` (0 for a static system).

    Examples
    --------
    >>> import control
    >>> spectral_radius(control.ss([[0.5, 1.0], [0.0, -0.9]], [[0.0], [1.0]], [[1.0, 0.0]], 0, 0.01))
    0.9
    """
    return float(np.max(np.abs(np.linalg.eigvals(loop.A)))) if loop.nstates else 0.0
