"""The RTHS loop with an MR damper as its only nonlinearity, compiled (the "linear+damper" back end
of :func:`~rths_design.simulate.simulate_rths`).

The plant, controller, numerical substructure and delay line are one discrete system with the
damper force as an extra input; per tick only the Bouc-Wen damper (eqs. (9.1)-(9.4)) and one
matrix-vector product run, and with a clipped-optimal LQG (eqs. (9.10)-(9.15)) its estimator and
law as well, all in one numba kernel. It equals the tick loop to rounding (tested).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..exceptions import SimulationDiverged
from ..plants.mr_damper import DamperState, _bw_advance, _bw_force
from ..rths.sampled import SampledLoop
from .semiactive import clipped_optimal

__all__ = ["damper_loop"]


@njit(cache=True)
def _damper_kernel(Phi, forced, g1, cx, cv, pv, volts, T, sub, a_g, Ca, dag, daf, Kg, Ad, Bd, v_max, lqg):
    """The loop of :func:`damper_loop`, compiled: the states (row ``k`` at tick ``k``), the damper
    force and voltage. With ``lqg`` the clipped-optimal LQG (eqs. (9.10)-(9.15)) sets the voltage from
    the absolute accelerations ``Ca z + dag a_g + daf f + a_g`` and the force, for the next tick.
    A non-finite force ends the run (the caller reports it)."""
    N, m = forced.shape
    Z = np.full((N, m), np.nan)
    Fd = np.full(N, np.nan)
    V = np.full(N, np.nan)
    z = np.zeros(m)
    ze = np.zeros(Ad.shape[0])
    y = np.zeros(Bd.shape[1])
    dz, dy, du = 0.0, 0.0, 0.0
    xm_prev, vm_prev = 0.0, 0.0
    for k in range(N):
        xm1 = 0.0
        vm1 = 0.0
        for i in range(m):
            xm1 += cx[i] * z[i]
            vm1 += cv[i] * z[i]
        if k:
            dz, dy, du = _bw_advance(pv, dz, dy, du, xm_prev, xm1, vm_prev, vm1, volts, T, sub)
        f = _bw_force(pv, dz, dy, du, xm1, vm1)
        if not np.isfinite(f):
            break
        if lqg:
            acc = Ca @ z + dag * a_g[k] + daf * f
            for i in range(acc.size):
                y[i] = acc[i] + a_g[k]
            y[acc.size] = f
            f_d = -(Kg @ ze)
            volts = clipped_optimal(f_d, f, v_max)                   # eq. (9.15)
            ze = Ad @ ze + Bd @ y
        Z[k] = z
        Fd[k] = f
        V[k] = volts
        z = Phi @ z + forced[k] + g1 * f
        xm_prev, vm_prev = xm1, vm1
    return Z, Fd, V, ze


def damper_loop(p, plant, ctrl, gm, integrator, delay, damper, volts, limit, semi_active):
    """The loop with an MR damper as its only nonlinearity, at the tick loop's timing.

    The plant, controller, numerical substructure and delay line are one discrete system with
    the damper force as an extra input (:meth:`~rths_design.rths.sampled.SampledLoop.matrices`
    with ``force_inputs``); per tick only the damper and one matrix-vector product run, and
    the outputs are formed at the end in one product. The whole loop, with the clipped-optimal
    LQG when ``semi_active`` is given, is one compiled kernel (numba).
    """
    n = p.dofs
    T = gm.dt
    Phi, Gam, Cout, Dout = SampledLoop(plant, ctrl.K, 1.0 / T, integrator=integrator, delay_samples=delay,
                                       dofs=n).matrices(p, force_inputs=True)
    N = gm.t.size
    cx, cv, ca = Cout[n], Cout[4 * n], Cout[5 * n:6 * n]          # x_m1, x_m1' at kT-, accelerations
    da_g, da_f = Dout[5 * n:6 * n, 0], Dout[5 * n:6 * n, 1]
    g0, g1 = Gam[:, 0].copy(), Gam[:, 1].copy()
    dmp = DamperState(damper)
    a_g = gm.a_g
    forced = np.outer(a_g, g0)                                      # the ground's part of every step
    if semi_active is None:
        Kg, Ad, Bd, v_max = np.zeros(1), np.zeros((1, 1)), np.zeros((1, n + 1)), 0.0
    else:
        semi_active.reset()
        Kg, Ad, Bd, v_max = semi_active.Kgain[0], semi_active._Ad, semi_active._Bd, semi_active.v_max
    Z, Fd, V, ze = _damper_kernel(*(np.ascontiguousarray(a, dtype=float) for a in (Phi, forced, g1, cx, cv)),
                                  dmp.pv, float(volts), float(T), dmp.sub, np.ascontiguousarray(a_g, dtype=float),
                                  *(np.ascontiguousarray(a, dtype=float) for a in (ca, da_g, da_f, Kg, Ad, Bd)),
                                  float(v_max), semi_active is not None)
    if semi_active is not None:
        semi_active.z = ze
    U = np.zeros((Gam.shape[1], N))
    U[0], U[1] = a_g, Fd
    Y = Cout[:4 * n] @ Z.T + Dout[:4 * n] @ U
    xd_next, xm, xc, fm = Y[:n], Y[n:2 * n], Y[2 * n:3 * n], Y[3 * n:4 * n]
    bad = np.flatnonzero(~np.isfinite(xd_next).all(axis=0) | (np.max(np.abs(xd_next), axis=0) > limit))
    if bad.size:
        raise SimulationDiverged(float(gm.t[bad[0]]), f"response exceeded {limit:.3g} in")
    fm[0] += Fd
    xd = np.hstack([np.zeros((n, 1)), xd_next[:, :-1]])
    return xd, xc, xm, fm, V
