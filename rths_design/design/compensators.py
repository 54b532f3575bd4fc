"""The linear compensators of seed Sec. 1.2 as exported designs, with their chirp tracking error.

:func:`compensator_design` is what ``rths-design design --method
inverse|model-based|none`` exports: the discrete two-input controller of
:mod:`rths_design.synthesis.compensators` and its design record, including the
E_T of seed eq. (6.15) for the seed's chirp (0.3 in, 0-10 Hz over 20 s, the
plant behind a zero-order hold; :func:`~rths_design.simulate.simulate_tracking`).
"""

from __future__ import annotations

from dataclasses import dataclass

import control

from ..exceptions import InputError
from ..plants.model import linear_parts
from ..signals import chirp
from ..simulate.tracking import simulate_tracking
from ..synthesis.compensators import inverse_compensator, model_based_compensator, no_compensation
from ..validation import check_rate

__all__ = ["CompensatorDesign", "compensator_design", "COMPENSATOR_METHODS"]

#: The exportable linear compensators: method -> needs ``alpha``.
COMPENSATOR_METHODS = {"inverse": True, "model-based": True, "none": False}


@dataclass(frozen=True)
class CompensatorDesign:
    """An exportable linear compensator.

    Attributes
    ----------
    K : control.StateSpace
        Discrete ``[x_d; x_m] -> x_c`` at ``fs``.
    kind : str
        ``"inverse"``, ``"model-based"`` or ``"none"``.
    design : dict
        ``alpha`` (when used), ``fs``, ``chirp_tracking_error_pct`` and ``order``.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])          # seed eq. (6.17)
    >>> d = compensator_design(G, "model-based", alpha=17)
    >>> d.kind, d.K.nstates, sorted(d.design)
    ('model-based', 4, ['alpha', 'chirp_tracking_error_pct', 'fs', 'order'])
    >>> round(d.e_t, 2), round(compensator_design(G, "none").e_t, 2)        # seed Table 6.3: lab 7.57, 44.07
    (9.39, 44.92)
    """

    K: control.StateSpace
    kind: str
    design: dict

    @property
    def e_t(self) -> float:
        """The chirp tracking error (eq. (6.15)), percent."""
        return self.design["chirp_tracking_error_pct"]


def compensator_design(plant, method: str, *, alpha: float | None = None, fs: float = 1024.0) -> CompensatorDesign:
    """Build the ``method`` compensator for a SISO ``plant`` and measure its chirp E_T.

    Parameters
    ----------
    plant : control.LTI
        Continuous SISO plant ``x_c -> x_m`` (the model-based compensator inverts its poles).
    method : {"inverse", "model-based", "none"}
        Seed eq. (1.7) with ``alpha`` in samples; eq. (1.10); ``x_c = x_d``.
    alpha : float, optional
        Required by ``inverse`` and ``model-based`` (the seed's optima: 15-18, 16-17).
    fs : float
        Loop rate (Hz).

    Returns
    -------
    CompensatorDesign

    Raises
    ------
    InputError
        An unknown method, a missing ``alpha``, or a plant that is not SISO.

    Examples
    --------
    >>> import control
    >>> G = control.tf([4.52e9], [1, 577, 2.68e5, 6.28e7, 4.93e9])          # seed eq. (6.17)
    >>> d = compensator_design(G, "inverse", alpha=15)
    >>> d.K.nstates, round(d.e_t, 2)                                        # seed Table 6.3
    (1, 7.47)
    """
    if method not in COMPENSATOR_METHODS:
        raise InputError(f"method must be one of {', '.join(COMPENSATOR_METHODS)}, got {method!r}")
    P = linear_parts(plant)[0]
    if P.ninputs != 1 or P.noutputs != 1:
        raise InputError(f"the {method} compensator is for one actuator; the plant is {P.noutputs}x{P.ninputs}")
    fs = check_rate(fs)
    if COMPENSATOR_METHODS[method] and alpha is None:
        raise InputError(f"the {method} compensator needs alpha (the seed's optima: inverse 15-18 samples, "
                         "model-based 16-17)")
    if method == "none":
        K, design = no_compensation(fs), {}
    elif method == "inverse":
        K, design = inverse_compensator(alpha, fs), {"alpha": alpha}
    else:
        K, design = model_based_compensator(P, alpha, fs), {"alpha": alpha}
    t, x_d = chirp(fs=fs)
    e_t = simulate_tracking(plant, K, t, x_d).e_t
    design.update({"fs": fs, "chirp_tracking_error_pct": e_t, "order": K.nstates})
    return CompensatorDesign(K=K, kind=method, design=design)
