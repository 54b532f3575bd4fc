"""One call that predicts an RTHS test before it runs: what ``rths-design analyze`` prints.

For a plant, a controller (continuous, discrete, or loaded from a controller
file) and a :class:`~rths_design.rths.PartitionSpec`:

- each shown partition: reference modes and damping, stability by the sampled
  and the continuous analyses, E_SS of eq. (7.1) and ``delta_t_max`` (SDOF);
- the stability-limit search over the family's sweep, by each method;
- E_SS along the sweep (SDOF, continuous analysis; seed Fig. 7.5).

Each answer carries its timing convention.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control
import numpy as np

from ..exceptions import InputError, NumericalError, ParameterError
from ..lti import frequency_response
from ..parallel import executor_width, map_ordered
from .continuous import TIMING as CONTINUOUS_TIMING
from .continuous import system_error
from .partition import Partition, PartitionSpec
from .sampled import MAX_DELAY_SAMPLES, check_delay_samples
from .sampled import TIMING as SAMPLED_TIMING
from .sampled import sampled_rths_loop
from .sensitivity import max_allowable_delay
from .sweep import StabilitySweep, is_stable, stability_sweep

__all__ = ["Analysis", "analyze", "sampled_response", "MAX_DELAY_SAMPLES"]

METHODS = ("sampled", "continuous")


@dataclass(frozen=True)
class Analysis:
    """Result of :func:`analyze` (see :meth:`as_dict` for the JSON layout).

    Attributes
    ----------
    shown : list of dict
        One record per shown partition.
    sweeps : dict
        ``method -> StabilitySweep``.
    e_ss_sweep : dict
        ``{"values": [...], "e_ss": [... or None]}`` (SDOF families, continuous).
    timing : dict
        ``method -> timing convention``.

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> from rths_design.rths import Partition, PartitionFamily, PartitionSpec
    >>> import numpy as np
    >>> spec = PartitionSpec(path="", family="table_7_1", parameter="reference frequency (Hz)",
    ...                      member=PartitionFamily("table_7_1"), sweep=np.zeros(0),
    ...                      shown=(("Table 7.1 at 5 Hz", Partition.table_7_1(5.0)),))
    >>> a = analyze(G, K, spec, methods=("continuous",))              # no sweep: nothing in a.sweeps
    >>> rec = a.shown[0]
    >>> rec["continuous"], round(rec["e_ss"], 3), round(rec["max_allowable_delay_s"] * 1e3, 2)
    ({'stable': True, 'unstable_poles': 0}, 0.15, 1.3)
    >>> list(a.timing), a.sweeps
    (['continuous'], {})
    """

    shown: list
    sweeps: dict
    e_ss_sweep: dict = field(default_factory=dict)
    timing: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"shown": self.shown, "sweeps": {k: v.as_dict() for k, v in self.sweeps.items()},
                "e_ss_sweep": self.e_ss_sweep, "timing": self.timing}

    def report_lines(self) -> list:
        """The lines ``rths-design analyze`` prints: timing, each shown partition, each limit."""
        lines = [f"  timing: {text}" for text in self.timing.values()]
        for rec in self.shown:
            if "frequencies_hz" not in rec:
                lines.append(f"  {rec['label']}: {rec['note']}")
                continue
            modes = ", ".join(f"{x:.3g}" for x in rec["frequencies_hz"])
            parts = [f"  {rec['label']}: reference modes {modes} Hz"]
            for m in self.timing:
                v = rec.get(m)
                if v is None:
                    continue
                if v["stable"] is None:
                    parts.append(f"{m}: n/a ({v['note']})")
                elif m == "sampled":
                    parts.append(f"sampled {'stable' if v['stable'] else 'UNSTABLE'} "
                                 f"(spectral radius {v['spectral_radius']:.6f})")
                else:
                    parts.append(f"continuous {'stable' if v['stable'] else 'UNSTABLE'}"
                                 + ("" if v["stable"] else f" ({v['unstable_poles']} RHP poles)"))
            if "max_allowable_delay_s" in rec:
                parts.append(f"delta_t_max {rec['max_allowable_delay_s'] * 1e3:.3g} ms")
            for key, lab in (("e_ss", "E_SS"), ("e_ss_sampled", "E_SS sampled")):
                if key in rec:
                    parts.append(f"{lab} {rec[key]:.3g}")
            lines.append("; ".join(parts))
        for m, sw in self.sweeps.items():
            if sw.limit is None:
                lines.append(f"  {m} limit over {sw.parameter}: unstable already at {sw.values[0]:g}")
            elif sw.first_unstable is None:
                lines.append(f"  {m} limit over {sw.parameter}: stable over the whole sweep "
                             f"({sw.values[0]:g} to {sw.values[-1]:g})")
            else:
                lo, hi = _distinct(sw.limit, sw.first_unstable)
                lines.append(f"  {m} limit over {sw.parameter}: stable to {lo}, unstable from {hi}")
        return lines


def _distinct(a: float, b: float) -> tuple[str, str]:
    """``a`` and ``b`` with 4 significant digits, or as many more as it takes to tell them apart
    (a bracket printed as "stable to 19.84, unstable from 19.84" hides its width)."""
    for digits in range(4, 18):
        sa, sb = f"{a:.{digits}g}", f"{b:.{digits}g}"
        if sa != sb:
            break
    return sa, sb


def sampled_response(partition: Partition, plant, controller, f_hz, *, integrator="cr",
                     delay_samples=0) -> np.ndarray:
    """``x_d / a_g`` of the sampled loop, shape ``(n, len(f))``.

    Parameters
    ----------
    partition : Partition
        Numerical and experimental parts (``n`` degrees of freedom).
    plant : control.LTI
        Continuous plant ``x_c -> x_m`` (behind a zero-order hold).
    controller : control.LTI
        Discrete controller ``[x_d; x_m] -> x_c``; its rate is the loop rate.
    f_hz : array_like
        Frequencies (Hz), below Nyquist.
    integrator : {"cr", "newmark"}
        Integrator of the numerical substructure.
    delay_samples : int
        Extra command delay in ticks.

    Returns
    -------
    ndarray of complex
        ``x_d / a_g`` (s^2) of :func:`~rths_design.rths.sampled.sampled_rths_loop`, shape
        ``(n, len(f_hz))`` (meaningful for a stable loop).

    Examples
    --------
    The sampled counterpart of :func:`~rths_design.rths.continuous.rths_response`:

    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> import numpy as np
    >>> H = sampled_response(Partition.table_7_1(5.0), G, K, [1.0, 5.0, 10.0])
    >>> H.shape, np.round(np.abs(H), 5).tolist()
    ((1, 3), [[0.00109, 0.01554, 0.00034]])
    """
    K = control.ss(controller)
    loop = sampled_rths_loop(partition, plant, K, 1.0 / K.dt, integrator=integrator,
                             delay_samples=delay_samples)
    return frequency_response(loop, f_hz)[:partition.dofs, 0, :]


def _verdict(method, partition, plant, controller, integrator, delay):
    try:
        ok, measure = is_stable(partition, plant, controller, method=method, integrator=integrator,
                                delay_samples=delay)
    except (InputError, NumericalError) as exc:
        return {"stable": None, "note": " ".join(str(exc).split())}
    key = "spectral_radius" if method == "sampled" else "unstable_poles"
    return {"stable": bool(ok), key: measure if method == "sampled" else int(measure)}


class _SweepError:
    """``value -> E_SS`` of the family's member (picklable, for an executor)."""

    def __init__(self, plant, controller, member):
        self.plant, self.controller, self.member = plant, controller, member

    def __call__(self, value: float) -> float:
        return system_error(self.member(float(value)), self.plant, self.controller).e_ss


def analyze(plant, controller, spec: PartitionSpec, *, methods=METHODS, integrator: str = "cr",
            delay_samples: int = 0, executor=None) -> Analysis:
    """Predict stability and accuracy of every partition the spec names (module docstring).

    Parameters
    ----------
    plant : control.LTI
        Continuous plant ``x_c -> x_m``.
    controller : control.LTI
        Controller ``[x_d; x_m] -> x_c``; discrete when the sampled analysis is asked for.
    spec : PartitionSpec
        The shown partitions and the family's sweep (:func:`rths_design.io.read_partition`).
    methods : tuple of str
        Any of ``"sampled"`` and ``"continuous"`` (default both; the continuous analysis is
        dropped when ``delay_samples`` is given).
    integrator : {"cr", "newmark"}
        Integrator of the sampled analysis.
    delay_samples : int
        Extra command delay in ticks (sampled analysis).
    executor : concurrent.futures.Executor or dask.distributed.Client, optional
        Evaluates the sweeps' values and E_SS along the sweep (:func:`rths_design.parallel.map_ordered`).

    Returns
    -------
    Analysis
        Per shown partition: modes, damping, each method's verdict, and for one DOF
        ``delta_t_max`` and E_SS (eq. (7.1)); per method the stability sweep; E_SS along the sweep.

    Raises
    ------
    ParameterError
        For an unknown method or integrator, a ``delay_samples`` that is not an integer
        0-:data:`MAX_DELAY_SAMPLES`, or the sampled analysis of a continuous controller: the
        arguments are checked before any partition (a partition the analysis cannot take is
        reported as ``n/a`` in its record; a bad argument is the caller's and raises).

    Examples
    --------
    >>> import control
    >>> from rths_design.synthesis import loopshape
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])     # seed eq. (6.17)
    >>> K = loopshape(G).discrete                                     # the seed's H-infinity design
    >>> import numpy as np
    >>> from rths_design.rths import PartitionFamily, PartitionSpec
    >>> spec = PartitionSpec(path="", family="table_7_1", parameter="reference frequency (Hz)",
    ...                      member=PartitionFamily("table_7_1"), sweep=np.array([1.0, 10.0, 20.0]),
    ...                      shown=(("Table 7.1 at 5 Hz", Partition.table_7_1(5.0)),))
    >>> a = analyze(G, K, spec, methods=("sampled",))
    >>> a.sweeps["sampled"].limit                                     # lab: stable to 25 Hz
    16.40625
    >>> print(a.report_lines()[-1])
      sampled limit over reference frequency (Hz): stable to 16.41, unstable from 16.56
    """
    for m in methods:
        if m not in METHODS:
            raise ParameterError("methods", f"each must be 'sampled' or 'continuous', got {m!r}")
    if integrator not in SAMPLED_TIMING:
        raise ParameterError("integrator", f"must be 'cr' or 'newmark', got {integrator!r}")
    check_delay_samples(delay_samples)
    K = control.ss(controller)
    discrete = K.dt not in (0, None)
    if "sampled" in methods and not discrete:
        raise ParameterError("controller", "the sampled analysis needs a discrete controller "
                                           "(a controller file, or tustin())")
    if delay_samples and "continuous" in methods:
        methods = tuple(m for m in methods if m != "continuous")   # no sample delay there
    shown = []
    for label, p in spec.shown:
        rec = {"label": label, "frequencies_hz": p.frequencies_hz, "damping_ratios": p.damping_ratios}
        for m in methods:
            rec[m] = _verdict(m, p, plant, K, integrator, delay_samples)
        if p.dofs == 1:
            rec["max_allowable_delay_s"] = max_allowable_delay(p)
            if rec.get("continuous", {}).get("stable"):
                rec["e_ss"] = system_error(p, plant, K).e_ss
            if rec.get("sampled", {}).get("stable"):
                fun = lambda f, p=p: sampled_response(p, plant, K, f, integrator=integrator,  # noqa: E731
                                                      delay_samples=delay_samples)[0]
                rec["e_ss_sampled"] = system_error(p, plant, K, response=fun).e_ss
        shown.append(rec)
    sweeps: dict[str, StabilitySweep] = {}
    e_ss_sweep = {}
    if spec.sweep.size:
        for m in methods:
            try:
                sweeps[m] = stability_sweep(plant, K, spec.sweep, spec.member, method=m,
                                            parameter=spec.parameter, integrator=integrator,
                                            delay_samples=delay_samples, executor=executor)
            except (InputError, NumericalError) as exc:
                if m == "sampled":
                    raise
                shown.append({"label": "continuous sweep skipped", "note": " ".join(str(exc).split())})
        if spec.member(float(spec.sweep[0])).dofs == 1 and "continuous" in sweeps:
            vals = [float(x) for x in spec.sweep]
            ok = sweeps["continuous"].stable
            es = iter(map_ordered(_SweepError(plant, K, spec.member), [x for x, s in zip(vals, ok) if s], executor,
                                  chunksize=max(1, len(vals) // (4 * executor_width(executor)))))
            e_ss_sweep = {"values": vals, "e_ss": [next(es) if s else None for s in ok]}
    timing = {m: (SAMPLED_TIMING[integrator] if m == "sampled" else CONTINUOUS_TIMING) for m in methods}
    return Analysis(shown=shown, sweeps=sweeps, e_ss_sweep=e_ss_sweep, timing=timing)
