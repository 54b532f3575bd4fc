"""Semi-active control with an MR damper: the clipped-optimal LQG of seed Sec. 9.2, and Phase I of
the validation of Sec. 9.3 (everything numerical).

The structure ``M x'' + C x' + K x = -M 1 a_g + Lambda f`` (eq. 9.6; the
damper between the ground and floor 1, ``Lambda = [-1, 0, ..]^T``) in state
space ``z = [x, x']`` (eq. 9.7). The LQR gain minimizes
``int (x' Q x + r f^2) dt`` (eq. 9.9 with the floor displacements as the
regulated outputs; **decision**: the seed does not print its weights) and the
Kalman filter (eqs. 9.11-9.14) estimates ``z`` from the absolute floor
accelerations and the measured damper force, for a ground-acceleration
intensity ``U`` and sensor noise ``W`` in the ratio ``gamma = U / W``. The
desired force ``f_d = -K z_hat`` is turned into a voltage by the clipped-
optimal law ``v = V_max H((f_d - f_m) f_m)`` (eq. 9.15; Dyke 1996). Everything
runs at the loop rate: the estimator is discretized exactly (ZOH), the
structure is advanced exactly over each step with the ground acceleration
and the damper force held, and the Bouc-Wen damper (eqs. 9.1-9.4) is
sub-stepped with the floor-1 motion interpolated.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np
import scipy.linalg

from ..exceptions import ParameterError, SimulationDiverged
from ..plants.mr_damper import BoucWenParameters, DamperState
from .ground_motion import GroundMotion

__all__ = ["ClippedOptimalLQG", "PhaseOneResult", "semi_active_phase_one", "PhaseResult", "semi_active_rths"]


def _structure(M, C, K):
    M, C, K = (np.atleast_2d(np.asarray(a, dtype=float)) for a in (M, C, K))
    n = M.shape[0]
    Mi = np.linalg.inv(M)
    lam = np.zeros((n, 1))
    lam[0, 0] = -1.0                                   # the damper resists floor 1's motion
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
    Bf = np.vstack([np.zeros((n, 1)), Mi @ lam])
    G = np.vstack([np.zeros((n, 1)), -np.ones((n, 1))])
    # absolute accelerations y = x'' + a_g = -Mi K x - Mi C x' + Mi Lambda f  (eq. 9.8)
    Cy = np.hstack([-Mi @ K, -Mi @ C])
    Dy = Mi @ lam
    return A, Bf, G, Cy, Dy, n


@dataclass
class ClippedOptimalLQG:
    """The clipped-optimal LQG controller, stepped at ``fs`` (module docstring).

    Parameters
    ----------
    M, C, K : array_like
        Structure (the full structure: numerical and physical parts together).
    fs : float
        Loop rate (Hz).
    q : float
        Weight of the floor displacements (in^-2) against ``r`` (lbf^-2).
    r : float
    gamma : float
        ``U / W``: ground-acceleration intensity over sensor noise (Kalman filter).
    v_max : float
        Voltage that saturates the damper (V).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    fs: float = 1024.0
    q: float = 1.0
    r: float = 3e-8
    gamma: float = 25.0
    v_max: float = 3.0

    def __post_init__(self):
        A, Bf, G, Cy, Dy, n = _structure(self.M, self.C, self.K)
        for name in ("q", "r", "gamma", "v_max", "fs"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ParameterError(name, f"must be a positive number, got {v!r}")
        Qz = np.zeros((2 * n, 2 * n))
        Qz[:n, :n] = self.q * np.eye(n)
        P = scipy.linalg.solve_continuous_are(A, Bf, Qz, np.array([[self.r]]))
        self.Kgain = (Bf.T @ P) / self.r                       # f = -K z  (eq. 9.10)
        W = np.eye(n)
        U = np.array([[self.gamma]])
        S = scipy.linalg.solve_continuous_are(A.T, Cy.T, G @ U @ G.T, W)
        L = S @ Cy.T @ np.linalg.inv(W)                        # eq. 9.13
        Ae = A - L @ Cy
        Be = np.hstack([L, Bf - L @ Dy])                       # inputs [y_m, f_m] (eq. 9.12)
        est = control.sample_system(control.ss(Ae, Be, np.eye(2 * n), np.zeros((2 * n, n + 1))),
                                    1.0 / self.fs, method="zoh")
        self._Ad, self._Bd = est.A, est.B
        self.n = n
        self.reset()

    def reset(self) -> None:
        self.z = np.zeros(2 * self.n)

    def step(self, acc, f_m: float) -> float:
        """Voltage for measured absolute accelerations ``acc`` and damper force ``f_m``."""
        f_d = float(-(self.Kgain @ self.z)[0])
        volts = self.v_max if (f_d - f_m) * f_m > 0 else 0.0        # eq. 9.15
        self.z = self._Ad @ self.z + self._Bd @ np.concatenate([np.atleast_1d(acc), [f_m]])
        return volts


@dataclass(frozen=True)
class PhaseOneResult:
    """Floor displacements with and without the damper, and the damper's voltage and force."""

    t: np.ndarray
    x_controlled: np.ndarray
    x_uncontrolled: np.ndarray
    volts: np.ndarray
    force: np.ndarray

    def rms_ratio(self) -> np.ndarray:
        """RMS of each floor's controlled displacement over the uncontrolled one (seed Table 9.4)."""
        return np.sqrt(np.mean(self.x_controlled ** 2, axis=1) / np.mean(self.x_uncontrolled ** 2, axis=1))

    def peak_ratio(self) -> np.ndarray:
        return np.max(np.abs(self.x_controlled), axis=1) / np.max(np.abs(self.x_uncontrolled), axis=1)


def semi_active_phase_one(M, C, K, damper: BoucWenParameters, motion: GroundMotion, fs: float = 1024.0,
                          controller: ClippedOptimalLQG | None = None) -> PhaseOneResult:
    """Seed Sec. 9.3, Phase I: the structure, the Bouc-Wen damper and the clipped-optimal LQG, all
    numerical; the uncontrolled structure (no damper) for comparison."""
    A, Bf, G, Cy, Dy, n = _structure(M, C, K)
    gm = motion.resample(fs)
    dt = 1.0 / fs
    Bfull = np.hstack([G, Bf])
    E = scipy.linalg.expm(np.block([[A, Bfull], [np.zeros((2, 2 * n + 2))]]) * dt)
    Ad, Bd = E[:2 * n, :2 * n], E[:2 * n, 2 * n:]
    ctrl = controller or ClippedOptimalLQG(M, C, K, fs)
    ctrl.reset()
    N = gm.t.size
    z = np.zeros(2 * n)
    zu = np.zeros(2 * n)
    dmp = DamperState(damper)
    xc, xu = np.empty((n, N)), np.empty((n, N))
    volts_h, force_h = np.empty(N), np.empty(N)
    volts = 0.0
    f = dmp.force(0.0, 0.0)
    for k in range(N):
        ag = gm.a_g[k]
        acc = Cy @ z + Dy[:, 0] * f
        volts = ctrl.step(acc, f)
        xc[:, k], xu[:, k] = z[:n], zu[:n]
        volts_h[k], force_h[k] = volts, f
        z_new = Ad @ z + Bd @ np.array([ag, f])
        dmp.step(float(z[0]), float(z_new[0]), float(z[n]), float(z_new[n]), volts, dt)
        z = z_new
        f = dmp.force(float(z[0]), float(z[n]))
        zu = Ad @ zu + Bd @ np.array([ag, 0.0])
        if not np.all(np.isfinite(z)):
            raise SimulationDiverged(float(gm.t[k]), "the controlled structure diverged")
    return PhaseOneResult(t=gm.t, x_controlled=xc, x_uncontrolled=xu, volts=volts_h, force=force_h)


@dataclass(frozen=True)
class PhaseResult:
    """One hybrid phase of seed Sec. 9.3 against Phase I (the all-numerical reference).

    ``rths`` is the loop's result; ``phase_one`` the Phase I run with the same structure, damper,
    LQG and ground motion, whose controlled displacements are the reference of the RTHS errors
    (seed Table 9.3: "Phase I displacement responses are herein used as the reference") and whose
    uncontrolled displacements are the denominators of the mitigation ratios (Table 9.4).
    """

    phase: int
    rths: object
    phase_one: PhaseOneResult
    actuated: tuple

    def _x(self) -> np.ndarray:
        n = self.phase_one.x_controlled.shape[0]
        f = self.rths.frame
        return np.vstack([f[f"x_d{'' if n == 1 else i + 1}"].to_numpy() for i in range(n)])

    def rms_ratio(self) -> np.ndarray:
        """RMS of each floor's hybrid displacement over the uncontrolled one (Table 9.4)."""
        return np.sqrt(np.mean(self._x() ** 2, axis=1) / np.mean(self.phase_one.x_uncontrolled ** 2, axis=1))

    def peak_ratio(self) -> np.ndarray:
        return np.max(np.abs(self._x()), axis=1) / np.max(np.abs(self.phase_one.x_uncontrolled), axis=1)

    def e_rths(self) -> np.ndarray:
        """Normalized RMS of (Phase I - hybrid) floor displacement, percent (Table 9.3)."""
        ref = self.phase_one.x_controlled
        return 100 * np.sqrt(np.mean((ref - self._x()) ** 2, axis=1) / np.mean(ref ** 2, axis=1))

    def e_tracking(self) -> np.ndarray:
        """``E_T`` of each actuator, percent (Table 9.3)."""
        return np.array([self.rths.metrics[f"dof{i + 1}"]["E_T"] for i in self.actuated])


def semi_active_rths(structure, phase: int, plant, controller, damper: BoucWenParameters, motion: GroundMotion,
                     *, lqg: ClippedOptimalLQG | None = None, **options) -> PhaseResult:
    """Seed Sec. 9.3, Phase II or III: the MR damper (and in Phase III the frame) tested physically.

    Parameters
    ----------
    structure : Partition
        The reference structure with its Ch. 8 split (e.g. ``Partition.table_8_3(c)``): its
        totals are the structure of Phases I and II; its split is used as is in Phase III.
    phase : {2, 3}
        2: the whole structure numerical, the damper the only physical part, driven by one
        actuator at floor 1 (``plant`` SISO, e.g. ``G_off`` of eq. 9.5). 3: the frame and the
        damper physical, one actuator per floor (``plant`` ``n x n``).
    plant, controller
        As for :func:`~rths_design.simulate.simulate_rths`.
    lqg : ClippedOptimalLQG, optional
        Default: designed on the structure's totals at the controller's rate.
    **options
        Passed to :func:`~rths_design.simulate.simulate_rths` (noise, delay, ...).

    Notes
    -----
    **Decision** for Phase III: the seed identifies the two-actuator plant with the damper
    installed (Fig. 9.12) but does not print it; pass the plant you have (the study uses eq. 8.4
    and says so).
    """
    from ..rths.partition import Partition
    from .loop import simulate_rths

    if not isinstance(structure, Partition):
        raise ParameterError("structure", "expected a Partition")
    if phase not in (2, 3):
        raise ParameterError("phase", f"must be 2 or 3, got {phase!r}")
    p = structure
    if phase == 2:
        z = np.zeros_like(p.Mt)
        part = Partition(p.Mt, p.Ct, p.Kt, z, z, z, label=f"{p.label} Phase II".strip())
        actuated = (0,)
    else:
        part = p
        actuated = tuple(range(p.dofs))
    fs = controller.fs if hasattr(controller, "fs") and not isinstance(controller, control.LTI) \
        else 1.0 / control.ss(controller).dt
    ctrl = lqg or ClippedOptimalLQG(p.Mt, p.Ct, p.Kt, fs)
    one = semi_active_phase_one(p.Mt, p.Ct, p.Kt, damper, motion, fs=fs, controller=ctrl)
    r = simulate_rths(part, plant, controller, motion, damper=damper, semi_active=ctrl,
                      actuated=None if phase == 3 else list(actuated), **options)
    return PhaseResult(phase=phase, rths=r, phase_one=one, actuated=actuated)
