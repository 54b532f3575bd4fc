"""Numerical substructures built in OpenSees (the ``opensees`` package's openseespy interface).

A lab's numerical substructure is an OpenSees model. The partition file (docs/interfaces.md
section 6a, ``family = "opensees"``) names a Python file with a function ``build(ops)`` that
receives the ``opensees.openseespy`` module, builds the model with it and returns what the loop
needs to know::

    def build(ops):
        ops.model("basic", "-ndm", 2, "-ndf", 3)
        ...                                     # nodes, masses, elements, supports
        return {"dofs": [[2, 1], [3, 1]],       # the DOFs that carry mass, in this order
                "interface": [[2, 1], [3, 1]],  # the DOFs the actuators drive, actuator order
                "damping": {"rayleigh": [a_M, b_K]},   # or {"matrix": [[...]]}; default none
                "linear": True}                 # optional: the model is linear

Keys: ``dofs`` (``[node, dof]`` pairs: every DOF with mass, along the ground motion),
``interface`` (``[node, dof]`` pairs among ``dofs``: where the actuators impose ``x_c`` and the
measured forces ``f_m`` act, one per actuator), optional ``mass`` (one per DOF; default the
model's nodal masses), ``damping`` (``{"rayleigh": [a_M, b_K]}`` on the mass and the initial
stiffness, ``{"ratios": [z_1, z_2]}`` for Rayleigh damping with these ratios in the first two
modes of the mass and the initial stiffness, or ``{"matrix": [[...]]}``, lb-s/in), ``ground``
(the ground motion's influence on each DOF; only 1 is accepted, see below), ``linear`` (default
false; a speed path that changes no number, see the decisions), ``post_yield`` (a displacement
of the mass DOFs past yield, in: the prediction is then bracketed, see below), ``system`` (the linear system of the static condensation, one of
:data:`SYSTEMS`; default ``"BandGeneral"``, LU for any tangent; ``"BandSPD"``, Cholesky on half
the band and faster, is for a model whose tangent stays symmetric positive
definite: hardening materials, no softening, no nonsymmetric element; a tick whose tangent is
not fails with the divergence verdict) and ``record`` (``{label: Tcl expression}``:
numbers OpenSees reports each tick of a run, e.g. ``"lindex [eleResponse 5 localForce] 2"`` for an
element end moment; :meth:`OpenSeesModel.record` and :meth:`~OpenSeesModel.recorded` collect them,
and the Sec. 9.3 phases return them in ``PhaseResult.records``).

**The step** (explicit, as the CR integrator of :mod:`rths_design.rths.sampled`): each tick the
loop needs the numerical substructure's restoring force ``R(x)`` at the displacement the
integrator reached. The mass DOFs' displacements are imposed by single-point constraints under
OpenSees' Transformation handler: one load pattern per mass DOF holds a unit ``sp`` scaled by the
pattern's Constant time series, whose factor is an OpenSees parameter set to the DOF's displacement
each tick (``updateParameter``), so the constraints and the analysis are built once and no tick
changes the domain (re-creating the patterns each tick re-numbered the model and re-sized its
system, most of a tick's time on the Sec. 9.3 frame). A static analysis with no load solves
every massless DOF (rotations, panel zones: the static
condensation, with OpenSees' own element state determination and Newton iterations for a
nonlinear model); the reactions at the imposed DOFs are ``R(x)``, and the state is committed
(the hysteresis advances one tick). Then

    M a_k = F_k - C v_k - R(x_k),   x_{k+1} = x_k + T v_k + T^2 alpha a_k,   v_{k+1} = v_k + T alpha a_k,

``alpha`` of the initial tangent ``(M, C, K_0)`` (CR), ``F_k = -M_t 1 a_g - f_m`` at the interface.
A static analysis that fails (no convergence, a singular structure) raises
:class:`OpenSeesFailure` with OpenSees' message; the simulator turns it into the divergence
verdict at that time.

**Decisions.**

- The integrator is ours, not OpenSees': the same explicit step and timing as the prediction's
  ("CR next-step x_d, ZOH command, f_m at kT-"), so that a linear OpenSees model reproduces the
  built-in partition to round-off. OpenSees' transient integrators are not used: their timing of
  the measured force is not the prediction's. An implicit Newmark step would need the state
  determination iterated without committing inside the tick; it is refused for a model not
  declared linear (a linear one runs Newmark on its extracted matrices).
- The reference structure that ``E_RTHS`` is measured against is, for every OpenSees model and
  whatever it declares, the CR step above at the loop's step on the whole structure (``R(x) +
  K_e x``, ``alpha`` of ``(M_t, C_t, K_t)``), ``R`` from OpenSees, its error estimated by step
  halving and reported with the run (:mod:`rths_design.simulate.indices` gives the reasons and
  the measured accuracy: 0.019% of peak on the linear two-floor model at 1024 Hz). ``linear`` is
  a speed path only: the loop (the linear back end) and the reference then run on the model's
  matrices, the same numbers as stepping OpenSees to round-off (measured 4e-14 of peak).
- Damping is the builder's declaration (Rayleigh or a matrix), applied with the velocities on
  our side: the static condensation has no velocities.
- The displacements are imposed as constraints, not set with ``setNodeDisp``: a set displacement
  reaches the elements only after the first iteration of the next analysis (which then finds its
  stale residual converged), so the massless DOFs lagged a tick behind (measured: a two-spring
  chain condensed to 58 instead of 33 lb/in). The constraint route is exact (the chain, and
  Steel01 behind an elastic spring against the toolbox's own bilinear spring, to round-off).
  Loads of the model's own patterns are not applied (the analysis' load factor stays 0).
- Every DOF with mass moves with the ground (influence 1): a vertical or rotational DOF with
  mass would need another influence vector, which the built-in reference and prediction do not
  carry. Make such DOFs massless (they are condensed) or declare them ``ground = 1``.
- The prediction (:mod:`rths_design.rths.sampled`) analyses the model linearized at its initial
  tangent: ``K_0`` is measured here by imposing small displacements on the fresh model
  (central differences, then the model is rebuilt), so a nonlinear model's prediction is that of
  its elastic state; it is labelled so. With ``post_yield`` the model is also linearized at the
  tangent it has there (a monotonic static push, then forward differences that continue it), and
  the prediction is a bracket: the initial tangent's limit and the post-yield tangent's, each
  labelled (a yielded structure is softer; which bound is the lower depends on the partition).
- The builder is Python code: it runs with the user's rights. The partition reader refuses it
  unless told to trust it (``read_partition(..., trust_code=True)``, ``--trust-model-code``).
  Trusted is not unchecked (:mod:`rths_design.rths.opensees_code`): a ``.py`` file only, every
  failure one line naming the file, and a time limit (:data:`BUILD_TIME_LIMIT_S`) on running it
  and on each build, so an endless loop ends in a message instead of a hang.
- OpenSees prints its warnings on the process's standard streams; they are captured while the
  model is built and stepped, and the last ``WARNING``/``ERROR`` line is quoted in the message
  of a failure.
"""

from __future__ import annotations

import math

import numpy as np

from ..exceptions import InputError, NumericalError, ParameterError
from .opensees_code import (BUILD_TIME_LIMIT_S, _captured, _last_message, _line_of_builder, _raised, _time_limit,
                            _TimeLimit, load_builder)
from .partition import rayleigh

__all__ = ["OpenSeesModel", "OpenSeesPartition", "OpenSeesFailure", "load_builder", "opensees_partition",
           "BUILD_TIME_LIMIT_S"]

#: Relative displacement of the stiffness probe (of the largest of 1 in and the model's scale).
PROBE = 1e-6
_KEYS = {"dofs", "interface", "mass", "damping", "ground", "linear", "record", "post_yield", "system"}
#: The linear systems a model may name for its static condensation (``system``).
SYSTEMS = ("BandGeneral", "BandSPD", "ProfileSPD", "SparseGeneral", "UmfPack", "FullGeneral")
#: The static condensation's convergence: the displacement increment's norm (in) below
#: ``DISP_TOL``, or (in a run, not while the tangents are probed) the unbalance's norm below
#: ``FORCE_TOL`` times the largest entry of the initial stiffness (lbf/in): the unbalance that
#: would move a mass DOF 1e-8 in. The second test ends a tick whose first Newton correction
#: already balances it (every tick of a linear model) after one factorization instead of two
#: (``tests/test_opensees.py`` bounds what it changes in R(x) on the Sec. 9.3 frame).
DISP_TOL, FORCE_TOL = 1e-10, 1e-8
#: Increments of the static push to the post-yield state.
PUSH_STEPS = 50
#: First tags of the load patterns, time series and parameters that impose the mass DOFs'
#: displacements (one each per DOF; high, so that they do not meet a model's own).
_PATTERN, _SERIES, _PARAM = 970001, 970001, 970001


class OpenSeesFailure(NumericalError):
    """OpenSees could not determine the state at a displacement (the message is OpenSees')."""


def _ops():
    try:
        import opensees.openseespy as ops
    except ImportError as exc:            # pragma: no cover - a dependency
        raise InputError(f"an OpenSees partition needs the opensees package ({exc})") from None
    return ops


def _pairs(value, key: str, source: str) -> list:
    if not isinstance(value, (list, tuple)) or not value:
        raise InputError(f"{source}: {key} must be a non-empty list of [node, dof] pairs")
    out = []
    for item in value:
        if not (isinstance(item, (list, tuple)) and len(item) == 2
                and all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in item)
                and item[1] >= 1):
            raise InputError(f"{source}: {key} must hold [node, dof] pairs of integers (dof from 1), got {item!r}")
        out.append((int(item[0]), int(item[1])))
    if len(set(out)) != len(out):
        raise InputError(f"{source}: {key} lists a DOF twice")
    return out


class OpenSeesModel:
    """An OpenSees numerical substructure: its builder, matrices and restoring force.

    Building validates the builder's answer, measures the initial tangent and leaves a fresh
    model ready to step. Only one OpenSees model exists in a process at a time (the openseespy
    interface is one domain): :meth:`reset` rebuilds it.

    Parameters
    ----------
    builder : callable
        ``builder(ops) -> dict`` (module docstring).
    source : str
        Name of the model in messages (its file).

    Attributes
    ----------
    dofs, interface : tuple of (node, dof)
    interface_index : tuple of int
        Positions of the interface DOFs among ``dofs``.
    M, C, K0 : ndarray
        Mass, damping and initial tangent stiffness of the mass DOFs (massless DOFs condensed).
    linear : bool
        As declared by the builder.
    K_post : ndarray or None
        The tangent at the builder's ``post_yield`` displacement (None without it).
    record_labels : tuple of str
        The builder's ``record`` labels.

    Examples
    --------
    Two springs in series from the ground (100 and 50 lb/in), the middle node massless: OpenSees
    condenses it, and the tip's stiffness is the series value, 100 x 50 / 150:

    >>> def build(ops):
    ...     ops.model("basic", "-ndm", 1, "-ndf", 1)
    ...     for tag in (0, 1, 2):
    ...         ops.node(tag, 0.0)
    ...     ops.fix(0, 1)
    ...     ops.mass(2, 0.5)
    ...     ops.uniaxialMaterial("Elastic", 1, 100.0)
    ...     ops.uniaxialMaterial("Elastic", 2, 50.0)
    ...     ops.element("zeroLength", 1, 0, 1, "-mat", 1, "-dir", 1)
    ...     ops.element("zeroLength", 2, 1, 2, "-mat", 2, "-dir", 1)
    ...     return {"dofs": [[2, 1]], "interface": [[2, 1]], "linear": True}
    >>> m = OpenSeesModel(build, "two springs")
    >>> round(float(m.K0[0, 0]), 9), float(m.M[0, 0]), round(float(m.restoring([0.3])[0]), 9)
    (33.333333333, 0.5, 10.0)
    """

    def __init__(self, builder, source: str = "OpenSees model"):
        if not callable(builder):
            raise ParameterError("builder", "must be a callable build(ops)")
        self.builder, self.source = builder, str(source)
        self._script = {}
        info = self._build()
        self.dofs = tuple(_pairs(info.get("dofs"), "dofs", self.source))
        self.interface = tuple(_pairs(info.get("interface"), "interface", self.source))
        missing = [d for d in self.interface if d not in self.dofs]
        if missing:
            raise InputError(f"{self.source}: interface DOF {list(missing[0])} is not among the mass DOFs (dofs)")
        self.interface_index = tuple(self.dofs.index(d) for d in self.interface)
        n = len(self.dofs)
        ops = _ops()
        if "mass" in info:
            m = np.asarray(info["mass"], dtype=float) if _numbers(info["mass"]) else None
            if m is None or m.shape != (n,):
                raise InputError(f"{self.source}: mass must be {n} numbers (one per DOF)")
        else:
            m = np.empty(n)
            for i, (node, dof) in enumerate(self.dofs):
                try:
                    with _captured():
                        m[i] = float(ops.nodeMass(node, dof))
                except Exception:
                    raise InputError(f"{self.source}: no mass can be read at node {node} DOF {dof} "
                                     "(does the node exist?)") from None
        if not np.all(np.isfinite(m)) or np.any(m <= 0):
            bad = self.dofs[int(np.flatnonzero(~(np.isfinite(m) & (m > 0)))[0])]
            raise InputError(f"{self.source}: DOF {list(bad)} has no positive mass (every DOF in dofs carries mass; "
                             "massless DOFs are condensed)")
        ground = info.get("ground", [1.0] * n)
        if not _numbers(ground) or len(ground) != n or any(float(g) != 1.0 for g in ground):
            raise InputError(f"{self.source}: ground must be 1 for each of the {n} DOFs (every DOF with mass "
                             "moves with the ground motion)")
        record = info.get("record", {})
        if not isinstance(record, dict) or not all(isinstance(k, str) and isinstance(v, str) and v.strip()
                                                   for k, v in record.items()):
            raise InputError(f"{self.source}: record must map labels to Tcl expressions (strings)")
        self.record_labels = tuple(record)
        self._record_exprs = tuple(record.values())
        self._recording = None
        linear = info.get("linear", False)
        if not isinstance(linear, bool):
            raise InputError(f"{self.source}: linear must be true or false")
        self.linear = linear
        self.M = np.diag(m)
        self._damping_spec = info.get("damping")
        post = info.get("post_yield")
        if post is not None and (not _numbers(post) or len(post) != n or not any(float(v) for v in post)):
            raise InputError(f"{self.source}: post_yield must be {n} displacements (in), not all zero")
        self._system = info.get("system", "BandGeneral")
        if self._system not in SYSTEMS:
            raise InputError(f"{self.source}: system must be one of {', '.join(SYSTEMS)}, got {self._system!r}")
        self._tol_force = None
        self._fix_and_setup()
        self.K0 = self._probe_stiffness()
        self.post_yield = None if post is None else np.asarray(post, dtype=float)
        self.K_post = None if post is None else self._post_yield_tangent(self.post_yield)
        self.C = self._damping(self._damping_spec, n)
        self._tol_force = FORCE_TOL * max(float(np.max(np.abs(self.K0))), 1e-300)
        self.reset()
        self._check_records()

    # -- building -----------------------------------------------------------------------------------
    def _build(self) -> dict:
        ops = _ops()
        with _captured() as out, _time_limit(self.source, "building the model"):
            try:
                ops.wipe()
                info = self.builder(ops)
            except (InputError, KeyboardInterrupt, _TimeLimit):
                raise
            except BaseException as exc:   # sys.exit, GeneratorExit too: the user's code, named
                msg = (_last_message(out()) if isinstance(exc, Exception) else "") or _raised(exc)
                where = _line_of_builder(exc, self.builder)
                raise InputError(f"{self.source}{where}: building the model failed: {msg}") from None
        if not isinstance(info, dict):
            raise InputError(f"{self.source}: build(ops) must return a dict with dofs and interface, got "
                             f"{type(info).__name__}")
        unknown = set(info) - _KEYS
        if unknown:
            raise InputError(f"{self.source}: build(ops) returned the unknown key {sorted(unknown)[0]!r} "
                             f"(expected {', '.join(sorted(_KEYS))})")
        return info

    def _fix_and_setup(self) -> None:
        """Check the mass DOFs exist and set up the static analysis that condenses the rest."""
        ops = _ops()
        by_node: dict = {}
        for node, dof in self.dofs:
            by_node.setdefault(node, set()).add(dof)
        with _captured() as out:
            try:
                ndf = {node: len(np.atleast_1d(ops.nodeDisp(node))) for node in by_node}
                for node, held in by_node.items():
                    if max(held) > ndf[node]:
                        raise InputError(f"{self.source}: node {node} has {ndf[node]} DOFs, dofs names DOF "
                                         f"{max(held)}")
                for i, (node, dof) in enumerate(self.dofs):     # x_i = factor of series i x unit sp
                    ops.timeSeries("Constant", _SERIES + i, "-factor", 0.0)
                    ops.pattern("Plain", _PATTERN + i, _SERIES + i)
                    ops.sp(node, dof, 1.0)
                    ops.eval(f"parameter {_PARAM + i} loadPattern {_PATTERN + i} randomProcessDiscretizer factor")
                ops.constraints("Transformation")
                ops.numberer("RCM")
                ops.system(self._system)
                if self._tol_force is None:                      # probing: the increment test alone
                    ops.test("NormDispIncr", DISP_TOL, 50)
                else:
                    ops.test("NormDispOrUnbalance", DISP_TOL, self._tol_force, 50)
                if self.linear and self._tol_force is not None:  # a run of a declared-linear model:
                    ops.algorithm("Linear", "-factorOnce")       # one solve a tick, factored once
                else:
                    ops.algorithm("Newton")
                ops.integrator("LoadControl", 0.0)
                ops.analysis("Static")
            except InputError:
                raise
            except Exception as exc:
                raise InputError(f"{self.source}: the mass DOFs cannot be held: "
                                 f"{_last_message(out()) or exc}") from None

    def reset(self) -> None:
        """Rebuild the model: every element back to its initial state, zero displacement."""
        self._build()
        self._fix_and_setup()

    # -- state determination ------------------------------------------------------------------------
    def restoring(self, x) -> np.ndarray:
        """``R(x)``: the restoring force (lbf) at the mass DOFs' displacements ``x`` (in), committed.

        One Tcl script per call (the parameters, the static analysis, the reactions): the
        interpreter's round trip, not OpenSees, is what a tick costs in Python; numbers cross it
        as round-trip decimal strings (``repr``), so nothing is lost.

        Raises
        ------
        OpenSeesFailure
            The static condensation did not converge (OpenSees' message).
        """
        recording = self._recording is not None
        script = self._script.get(recording)
        if script is None:                  # %r: the displacements (Tcl's braces and a record's % kept)
            sets = " ".join(f"updateParameter {_PARAM + i} %r;" for i in range(len(self.dofs)))
            reads = " ".join(f"[nodeReaction {node} {dof}]" for node, dof in self.dofs)
            extra = " ".join(f"[{e}]".replace("%", "%%") for e in self._record_exprs) if recording else ""
            script = f"{sets} set _rths_ok [analyze 1]; reactions; list $_rths_ok {reads} {extra}"
            self._script[recording] = script
        out = _ops().eval(script % tuple(np.asarray(x, dtype=float).tolist())).split()
        if int(out[0]) != 0:
            hint = "" if not self._system.endswith("SPD") else (
                f"; the model's system {self._system} needs a symmetric positive definite tangent")
            raise OpenSeesFailure(f"{self.source}: the static condensation at the tick's displacement failed "
                                  f"(analyze returned {out[0]}{hint})")
        n = len(self.dofs)
        if recording:
            self._recording.append([float(v) for v in out[1 + n:1 + n + len(self._record_exprs)]])
        return np.array(out[1:1 + n], dtype=float)

    def record(self, on: bool = True) -> None:
        """Start (``on``) or stop recording the builder's ``record`` expressions at each
        :meth:`restoring` call; :meth:`recorded` returns what was recorded."""
        self._recording = [] if on else None

    def recorded(self) -> dict:
        """``label -> values`` of the last recording (one value per :meth:`restoring` call)."""
        rows = np.asarray(self._recording or [], dtype=float).reshape(-1, len(self._record_exprs))
        return {label: rows[:, i] for i, label in enumerate(self.record_labels)}

    def _check_records(self) -> None:
        """Each ``record`` expression must evaluate to one number on the fresh model."""
        ops = _ops()
        for label, expr in zip(self.record_labels, self._record_exprs):
            try:
                with _captured():
                    value = ops.eval(expr)
                float(value)
            except Exception:
                raise InputError(f"{self.source}: record {label!r}: {expr!r} does not give one number") from None

    def _probe_stiffness(self) -> np.ndarray:
        n = len(self.dofs)
        h = PROBE
        K = np.empty((n, n))
        with _captured() as out:
            try:
                for j in range(n):
                    e = np.zeros(n)
                    e[j] = h
                    K[:, j] = (self.restoring(e) - self.restoring(-e)) / (2 * h)
                self.restoring(np.zeros(n))
            except OpenSeesFailure as exc:
                msg = _last_message(out())
                raise InputError(f"{exc}{': ' + msg if msg else ''}") from None
        if not np.all(np.isfinite(K)):
            raise InputError(f"{self.source}: the initial stiffness is not finite")
        K = 0.5 * (K + K.T)
        eig = np.linalg.eigvalsh(K)
        if not eig[0] > 1e-9 * max(float(np.max(np.abs(eig))), 1e-300):
            raise InputError(f"{self.source}: the initial stiffness at the mass DOFs is not positive definite "
                             f"(smallest eigenvalue {eig[0]:.3g} lb/in): a mechanism, a missing support, or a mass "
                             "DOF on a node no element attaches to (the reactions there miss the forces)")
        return K

    def _post_yield_tangent(self, target: np.ndarray) -> np.ndarray:
        """The tangent at ``target`` reached by a monotonic static push (:data:`PUSH_STEPS`
        committed increments), by forward differences that continue the push: column ``j`` is
        ``(R(x* + h s_j e_j) - R(x*)) / (h s_j)``, ``s_j`` the sign of the push on DOF ``j``; the model
        is rebuilt and pushed again for each column, and rebuilt at the end."""
        n = len(self.dofs)
        h = PROBE * max(1.0, float(np.max(np.abs(target))))
        K = np.empty((n, n))
        with _captured() as out:
            try:
                for j in range(n):
                    self.reset()
                    for a in np.linspace(0.0, 1.0, PUSH_STEPS + 1)[1:]:
                        base = self.restoring(a * target)
                    sj = 1.0 if target[j] >= 0 else -1.0
                    e = np.zeros(n)
                    e[j] = h * sj
                    K[:, j] = (self.restoring(target + e) - base) / (h * sj)
            except OpenSeesFailure as exc:
                msg = _last_message(out())
                raise InputError(f"{exc}{': ' + msg if msg else ''} (pushing to post_yield)") from None
            finally:
                self.reset()
        if not np.all(np.isfinite(K)):
            raise InputError(f"{self.source}: the post-yield tangent is not finite")
        return 0.5 * (K + K.T)

    def _damping(self, spec, n: int) -> np.ndarray:
        if spec is None:
            return np.zeros((n, n))
        kinds = ("rayleigh", "ratios", "matrix")
        if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in kinds:
            raise InputError(f"{self.source}: damping must be {{'rayleigh': [a_M, b_K]}}, {{'ratios': [z_1, z_2]}} "
                             "or {'matrix': [[...]]}")
        kind, val = next(iter(spec.items()))
        if kind in ("rayleigh", "ratios"):
            if not _numbers(val) or len(val) != 2 or (kind == "ratios" and not all(0 <= z < 1 for z in val)):
                raise InputError(f"{self.source}: damping {kind} must be two numbers"
                                 + (" in [0, 1)" if kind == "ratios" else " [a_M, b_K]"))
            if kind == "ratios":              # Rayleigh with these ratios in the first two modes of (M, K_0)
                if n == 1:
                    return 2 * float(val[0]) * np.sqrt(self.K0 * self.M)
                return rayleigh(self.M, self.K0, tuple(float(z) for z in val))
            a, b = (float(v) for v in val)
            return a * self.M + b * self.K0
        try:
            C = np.asarray(val, dtype=float)
        except (TypeError, ValueError):
            C = None
        if C is None or C.shape != (n, n) or not np.all(np.isfinite(C)) or not np.allclose(C, C.T, atol=0):
            raise InputError(f"{self.source}: damping matrix must be a symmetric {n}x{n} matrix of numbers")
        return C


def _numbers(v) -> bool:
    return isinstance(v, (list, tuple)) and all(
        isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool) and math.isfinite(x)
        for x in v)


# the partition of an OpenSees model lives beside it (module size)
from .opensees_partition import OpenSeesPartition, opensees_partition  # noqa: E402
