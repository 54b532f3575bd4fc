"""The reference structure a simulated RTHS test is measured against, and how it was computed.

**The reference structure** (:func:`reference_structure`; the method is recorded with every run:
``RthsResult.reference``, the ``reference`` entry of ``simulate --json``, the first, ``#``, line
of ``simulate --csv``). It is computed one way for each kind of partition, whatever a model
declares:

- a built-in partition (:class:`~rths_design.rths.Partition`, linear matrices): the exact
  solution for ``a_g`` held over each step (ZOH, :func:`reference_response_time`), as before;
- an OpenSees partition (:mod:`rths_design.rths.opensees`), declared linear or not: the CR step
  of the loop, at the loop's step ``T``, on ``M_t a_k + C_t v_k + R(x_k) + K_e x_k = -M_t 1
  a_g[k]``, ``x_{k+1} = x_k + T v_k + T^2 alpha a_k``, ``v_{k+1} = v_k + T alpha a_k``, ``alpha``
  of the initial tangent ``(M_t, C_t, K_t)`` (eq. (2.7)), ``R`` the model's committed restoring
  force from OpenSees. A model declared ``linear`` takes a speed path, ``R(x) = K_0 x`` on its
  probed matrices (the same recursion, compiled): the same numbers to round-off
  (``tests/test_opensees.py``: ``x_ref`` and ``E_RTHS`` of the two-floor model declared and not
  declared linear agree to 1e-9 of peak; measured 4e-14). The flag changes only the speed.

Why CR for an OpenSees model: a yielding model has no exact solution, and a reference that changed
method with the ``linear`` flag moved ``x_ref`` by 0.42% of its peak and ``E_RTHS`` by a quarter
point (the two-floor model, El Centro x 0.07, 12 s at 1024 Hz: 29.05% with the ZOH reference,
29.31% with CR), with nothing saying which had run. CR is also the integrator of the loop's
numerical substructure, and it takes ``a_g`` at the ticks as the loop does. Most of that 0.42% is
the ZOH reference's, not CR's: a held ``a_g`` lags the sampled one by half a step. Against the
exact solution for ``a_g`` linear between its samples (first-order hold, ``scipy.signal.lsim``),
CR at 1024 Hz is off by 0.019% of peak, the ZOH solution by 0.42%.

**Its accuracy** is stated with it, by step halving: the same reference at ``T/2``, ``a_g``
linear between the ticks, and ``(4/3) (x_T - x_{T/2})`` (Richardson: CR is second order)
estimates the error of ``x_ref`` against the response to that ``a_g`` (``error_peak``,
``error_rms``: per DOF, as fractions of the peak and of the RMS of ``x_ref``). ``E_RTHS`` moves by
at most about ``error_rms (1 + E_RTHS)`` when the reference does. Measured: the two-floor model
above, estimate 0.0185% / 0.0164% of peak (floors 1 / 2) against the first-order-hold solution's
0.0185% / 0.0164%; the yielding Steel01 SDOF of ``tests/test_opensees.py`` (2 Hz pulse, 4 s at
1024 Hz, peak 32 times the yield displacement), estimate 0.0065% of peak against 0.0064% from a
``T/16`` run. A ZOH reference is exact for its held ``a_g`` (its estimate is 0). The halving costs
a model not declared linear two more state determinations per tick (``error_estimate=False``
skips it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..exceptions import SimulationDiverged
from ..lti import dlsim as _dlsim
from ..lti import zoh_matrices
from ..rths.opensees import OpenSeesFailure, OpenSeesPartition
from ..rths.opensees_code import _captured
from ..rths.partition import Partition
from ..rths.sampled import cr_parameters
from .ground_motion import GroundMotion

__all__ = ["reference_response_time", "reference_structure", "reference_method", "ReferenceStructure"]

#: The reference methods (``ReferenceStructure.method``).
ZOH, CR = "zoh-exact", "cr"


@dataclass(frozen=True)
class ReferenceStructure:
    """The reference structure's response to a ground motion and how it was computed
    (module docstring).

    Attributes
    ----------
    x, v, acc : ndarray
        Displacement (in), velocity (in/s) and acceleration (in/s^2), each ``n x N``.
    method : str
        ``"zoh-exact"`` (a built-in partition) or ``"cr"`` (an OpenSees partition).
    description : str
        One line: the equation, the step and where the restoring force came from.
    step : float
        The step (s).
    error_peak, error_rms : ndarray or None
        Per DOF, the estimated error of ``x`` (step halving) as a fraction of the peak and of the
        RMS of ``x``; zeros for the exact ZOH solution; None when the estimate was not asked for.

    Examples
    --------
    >>> from rths_design.io import el_centro
    >>> from rths_design.rths import Partition
    >>> gm = el_centro()
    >>> quake = GroundMotion(gm.t[:51], gm.a_g[:51], gm.name).scaled(0.1).resample(1024.0)
    >>> ref = reference_structure(Partition.table_7_1(5.0), quake)
    >>> ref.method, ref.x.shape, ref.summary()["error_estimate"]["peak_pct"]
    ('zoh-exact', (1, 1025), {'dof1': 0.0})
    """

    x: np.ndarray
    v: np.ndarray
    acc: np.ndarray
    method: str
    description: str
    step: float
    error_peak: np.ndarray | None = None
    error_rms: np.ndarray | None = None

    def summary(self) -> dict:
        """The method and its accuracy as JSON-ready numbers (``simulate --json``'s ``reference``).

        Returns
        -------
        dict
            ``method``, ``description``, ``step_s`` and ``error_estimate``: ``by`` (``"exact"``,
            ``"step halving"`` or ``"not estimated"``), ``peak_pct`` and ``rms_pct`` per DOF
            (percent of the peak and of the RMS of ``x_ref``; None when not estimated).

        Examples
        --------
        >>> import numpy as np
        >>> r = ReferenceStructure(np.ones((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), "cr", "a test", 0.01,
        ...                        np.array([0.001]), np.array([0.002]))
        >>> r.summary()["error_estimate"]
        {'by': 'step halving', 'peak_pct': {'dof1': 0.1}, 'rms_pct': {'dof1': 0.2}}
        """
        n = self.x.shape[0]
        by = "not estimated" if self.error_peak is None else ("exact" if self.method == ZOH else "step halving")

        def pct(e):
            return {f"dof{i + 1}": None if e is None else float(100 * e[i]) for i in range(n)}
        return {"method": self.method, "description": self.description, "step_s": float(self.step),
                "error_estimate": {"by": by, "peak_pct": pct(self.error_peak), "rms_pct": pct(self.error_rms)}}

    def comment(self) -> str:
        """One line (the method and its accuracy) for a CSV's ``#`` comment.

        Returns
        -------
        str

        Examples
        --------
        >>> import numpy as np
        >>> r = ReferenceStructure(np.ones((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), "cr", "a test", 0.01,
        ...                        np.array([0.001]), np.array([0.002]))
        >>> r.comment()
        'reference: cr, a test; error of x_ref (step halving): dof1 0.1% of peak, 0.2% of RMS'
        """
        if self.error_peak is None:
            acc = "error of x_ref not estimated"
        elif self.method == ZOH:
            acc = "exact for a_g held over each step (round-off)"
        else:
            acc = "error of x_ref (step halving): " + ", ".join(
                f"dof{i + 1} {100 * p:.3g}% of peak, {100 * r:.3g}% of RMS"
                for i, (p, r) in enumerate(zip(self.error_peak, self.error_rms)))
        return f"reference: {self.method}, {self.description}; {acc}"


def reference_response_time(p: Partition, motion: GroundMotion) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``x, x', x''`` (each ``n x N``) of the reference structure for ``a_g`` held over each step.

    Parameters
    ----------
    p : Partition
        Its totals ``M_t, C_t, K_t`` are the reference structure.
    motion : GroundMotion
        Ground acceleration (in/s^2), used at its own sampling (no resampling here).

    Returns
    -------
    x, v, acc : ndarray
        Relative displacement (in), velocity (in/s) and acceleration (in/s^2), each
        ``n x len(motion.t)``.

    Examples
    --------
    >>> import numpy as np
    >>> from rths_design.io import el_centro
    >>> from rths_design.rths import Partition
    >>> gm = el_centro()
    >>> quake = GroundMotion(gm.t[:51], gm.a_g[:51], gm.name).scaled(0.1).resample(1024.0)
    >>> x, v, acc = reference_response_time(Partition.table_7_1(5.0), quake)
    >>> x.shape, round(float(np.abs(x).max()), 5)
    ((1, 1025), 0.00373)
    """
    n = p.dofs
    Mi = np.linalg.inv(p.Mt)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ p.Kt, -Mi @ p.Ct]])
    B = np.vstack([np.zeros((n, 1)), -np.ones((n, 1))])
    Ad, Bd = zoh_matrices(A, B, motion.dt)
    X = _dlsim(Ad, Bd, np.eye(2 * n), np.zeros((2 * n, 1)), motion.a_g[None, :])
    x, v = X[:n], X[n:]
    acc = -Mi @ (p.Kt @ x + p.Ct @ v) - motion.a_g[None, :]
    return x, v, acc


def reference_structure(p: Partition, motion: GroundMotion, *, error_estimate: bool = True) -> ReferenceStructure:
    """The reference structure of a run, by the one method of its kind of partition (module
    docstring), with its error estimated by step halving.

    Parameters
    ----------
    p : Partition
        A built-in partition (the exact ZOH solution) or an
        :class:`~rths_design.rths.opensees.OpenSeesPartition` (CR at the step, ``R(x)`` from
        OpenSees; a model declared linear on its matrices, the same numbers). Its totals
        ``M_t, C_t, K_t`` (and the model) are the reference structure.
    motion : GroundMotion
        Ground acceleration (in/s^2) at the loop's step (no resampling here).
    error_estimate : bool
        Estimate the error by step halving (for a model not declared linear, OpenSees determines
        its state twice more per tick; for one declared linear, two more products a tick).

    Returns
    -------
    ReferenceStructure

    Raises
    ------
    SimulationDiverged
        OpenSees could not determine the state, or the reference diverged (the time is given).

    Examples
    --------
    Table 7.1's 5 Hz numerical substructure as an OpenSees model: CR at 1024 Hz, its error
    estimated by halving the step (0.03% of peak); the built-in partition's exact ZOH reference
    peaks 0.45% lower (a held ``a_g`` lags half a step):

    >>> from rths_design.io import el_centro
    >>> from rths_design.rths import Partition
    >>> from rths_design.rths.opensees import OpenSeesModel, opensees_partition
    >>> b = Partition.table_7_1(5.0)
    >>> def build(ops):
    ...     ops.model("basic", "-ndm", 1, "-ndf", 1)
    ...     ops.node(0, 0.0); ops.node(1, 0.0); ops.fix(0, 1); ops.mass(1, float(b.Mn[0, 0]))
    ...     ops.uniaxialMaterial("Elastic", 1, float(b.Kn[0, 0]))
    ...     ops.element("zeroLength", 1, 0, 1, "-mat", 1, "-dir", 1)
    ...     return {"dofs": [[1, 1]], "interface": [[1, 1]], "damping": {"matrix": b.Cn.tolist()}, "linear": True}
    >>> part = opensees_partition(OpenSeesModel(build, "sdof.py"), b.Me, b.Ce, b.Ke)
    >>> gm = el_centro()
    >>> quake = GroundMotion(gm.t[:51], gm.a_g[:51], gm.name).scaled(0.1).resample(1024.0)
    >>> ref = reference_structure(part, quake)
    >>> ref.method, round(float(abs(ref.x).max()), 6), round(ref.summary()["error_estimate"]["peak_pct"]["dof1"], 3)
    ('cr', 0.003742, 0.032)
    >>> round(float(abs(reference_structure(b, quake).x).max()), 6)
    0.003725
    """
    T = motion.dt
    n = p.dofs
    method, desc = reference_method(p, T)
    if method == ZOH:
        x, v, acc = reference_response_time(p, motion)
        zero = np.zeros(n) if error_estimate else None
        return ReferenceStructure(x, v, acc, ZOH, desc, T, zero, zero)
    x, v, acc = _cr_reference(p, motion.a_g, T, motion.t, "")
    if not error_estimate:
        return ReferenceStructure(x, v, acc, CR, desc, T)
    a_g = motion.a_g
    half = np.empty(2 * a_g.size)              # a_g at the ticks and, between them, on the line joining them
    half[0::2], half[1::2] = a_g, np.append(0.5 * (a_g[1:] + a_g[:-1]), a_g[-1])
    fine = _cr_reference(p, half, T / 2, np.repeat(motion.t, 2), " (step halving)")[0][:, ::2]
    err = 4.0 / 3.0 * (x - fine)
    peak = np.max(np.abs(err), axis=1) / np.maximum(np.max(np.abs(x), axis=1), 1e-300)
    rms = np.sqrt(np.mean(err ** 2, axis=1)) / np.maximum(np.sqrt(np.mean(x ** 2, axis=1)), 1e-300)
    return ReferenceStructure(x, v, acc, CR, desc, T, peak, rms)


def reference_method(p: Partition, dt: float) -> tuple[str, str]:
    """How :func:`reference_structure` computes the reference structure of ``p`` at the step
    ``dt``, without computing it (module docstring).

    Parameters
    ----------
    p : Partition
        A built-in or an OpenSees partition.
    dt : float
        The step (s).

    Returns
    -------
    method : str
        ``"zoh-exact"`` or ``"cr"``.
    description : str
        One line: the equation, the step and where the restoring force comes from.

    Examples
    --------
    >>> from rths_design.rths import Partition
    >>> reference_method(Partition.table_7_1(5.0), 1 / 1024)[0]
    'zoh-exact'
    """
    if not isinstance(p, OpenSeesPartition) or p.model is None:
        return ZOH, (f"exact ZOH solution of M_t x'' + C_t x' + K_t x = -M_t 1 a_g, a_g held over each step of "
                     f"T = {dt:.6g} s")
    how = ("declared linear: R(x) = K_0 x on its probed matrices, the same numbers as OpenSees' to round-off"
           if p.linear else "R(x) committed each tick")
    return CR, (f"CR step at T = {dt:.6g} s of M_t x'' + C_t x' + R(x) + K_e x = -M_t 1 a_g, a_g at the ticks, alpha "
                f"of the initial tangent (M_t, C_t, K_t), R from OpenSees, {p.model.source} ({how})")


def _cr_reference(p: OpenSeesPartition, a_g: np.ndarray, T: float, t: np.ndarray, what: str):
    """``x, v, a`` of ``M_t a + C_t v + R(x) + K_e x = -M_t 1 a_g`` by the loop's CR step:
    ``a_k`` from the equation at ``x_k, v_k``, then ``x_{k+1} = x_k + T v_k + T^2 alpha a_k``,
    ``v_{k+1} = v_k + T alpha a_k``; ``R`` from OpenSees (the model rebuilt before and after), or
    ``K_0 x`` for a model declared linear (the same recursion as one compiled linear system)."""
    n = p.dofs
    N = a_g.size
    Mi = np.linalg.inv(p.Mt)
    alpha = cr_parameters(p.Mt, p.Ct, p.Kt, T)
    Ta, T2a = T * alpha, T * T * alpha
    if p.linear:                           # the speed path: s = [x; v], a = -Mi (K_t x + C_t v) - a_g
        I, Z = np.eye(n), np.zeros((n, n))
        Ca = np.hstack([-Mi @ p.Kt, -Mi @ p.Ct])
        Da = -np.ones((n, 1))
        A = np.block([[I, T * I], [Z, I]]) + np.vstack([T2a, Ta]) @ Ca
        B = np.vstack([T2a, Ta]) @ Da
        Y = _dlsim(A, B, np.vstack([np.eye(2 * n), Ca]), np.vstack([np.zeros((2 * n, 1)), Da]), a_g[None, :])
        if not np.isfinite(Y).all():
            k = int(np.flatnonzero(~np.isfinite(Y).all(axis=0))[0])
            raise SimulationDiverged(float(t[k]), f"the reference structure{what} diverged")
        return Y[:n], Y[n:2 * n], Y[2 * n:]
    model, Ke, Ct = p.model, p.Ke, p.Ct
    X, V, A = (np.empty((n, N)) for _ in range(3))
    x, v = np.zeros(n), np.zeros(n)
    with _captured():
        model.reset()
        try:
            for k in range(N):
                try:
                    R = model.restoring(x) + Ke @ x
                except OpenSeesFailure as exc:
                    raise SimulationDiverged(float(t[k]), f"the reference structure{what}: {exc}") from None
                a = -Mi @ (Ct @ v + R) - a_g[k]
                X[:, k], V[:, k], A[:, k] = x, v, a
                x, v = x + T * v + T2a @ a, v + Ta @ a
                if not np.isfinite(x).all():
                    raise SimulationDiverged(float(t[k]), f"the reference structure{what} diverged")
        finally:
            model.reset()
    return X, V, A
