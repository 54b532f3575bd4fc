"""Servo-hydraulic actuator with specimen: physical parameters and linear model.

Seed Sec. 4.1 (after Merritt 1967; Carrion & Spencer 2007). With the inner-loop
proportional controller ``i_c = Kp (x_c - x_m)`` (eq. (4.4)), the servo-valve
``tau_v x_v' = -x_v + k_v i_c`` (eq. (4.1)), the linearized valve flow
``Q_L = K_q' x_v - K_c' p_L`` (eq. (4.2)), the continuity equation
``Q_L = A x_m' + C_l p_L + V_t/(4 beta_e) p_L'`` (eq. (4.3)) and the piston plus
specimen ``A p_L = m x_m'' + c x_m' + k x_m`` (eq. (4.5)), the transfer function
from command to measured displacement is eq. (4.6).

Conventions (decisions written down, see the seed's remark under eq. (4.5)):

* ``Kq`` is the *product* ``K_q' k_v`` (Table 4.1 gives it in in^3/s/mA), so
  the spool state is expressed in valve-current units (mA): ``x_v`` here is
  the physical spool displacement divided by ``k_v``.
* ``Kc`` is the valve flow-pressure gain ``K_c'`` and ``Cl`` the piston
  leakage; eq. (4.6) uses their sum ``Kc + Cl``, the **total flow-pressure
  coefficient** (:attr:`ActuatorModel.Kc_total`).
* The transfer function is returned with a monic denominator (divided by the
  leading coefficient), the form in which identified plants such as eq. (6.14)
  are written.

Units are the user's; the seed uses inch, pound-force, second, mA, psi.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import control
import numpy as np

from ..delays import MAX_DELAY_S
from ..exceptions import ParameterError

__all__ = ["ActuatorModel", "NonlinearOptions", "ACTUATOR_KEYS", "SPECIMEN_KEYS", "NONLINEAR_KEYS",
           "eq_4_6_coefficients", "TABLE_4_1"]

#: Keys of the ``[actuator]`` table (interfaces.md section 1, seed Table 4.1).
ACTUATOR_KEYS = ("Kp", "tau_v", "Kq", "Kc", "A", "Cl", "Vt", "beta_e")
#: Keys of the ``[specimen]`` table: mass, damping, stiffness of piston plus specimen.
SPECIMEN_KEYS = ("m", "c", "k")
#: Keys of the optional ``[nonlinear]`` table (docs/interfaces.md).
NONLINEAR_KEYS = ("supply_pressure", "spool_limit", "coulomb_force", "friction_velocity",
                  "input_delay")

_POSITIVE = {"Kp", "tau_v", "Kq", "A", "Vt", "beta_e", "m"}
_NONNEGATIVE = {"Kc", "Cl", "c", "k"}


def _check_number(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise ParameterError(name, f"must be a number, not {type(value).__name__}")
    try:
        x = float(value)
    except OverflowError:
        raise ParameterError(name, "is too large to be a float") from None
    if not math.isfinite(x):
        raise ParameterError(name, f"must be finite, got {x}")
    return x


@dataclass(frozen=True)
class NonlinearOptions:
    """Options of the nonlinear actuator model; all off by default.

    Parameters
    ----------
    supply_pressure : float or None
        Supply pressure ``P_s`` (psi). When given, the valve flow follows the
        square-root law of eq. (4.2), ``Kq x_v sqrt((P_s - sgn(x_v) p_L)/P_s)``,
        normalised so that ``Kq`` stays the no-load flow gain; the flow-pressure
        term ``-Kc p_L`` is kept as the valve's null flow-pressure coefficient.
    spool_limit : float or None
        Spool stroke limit in valve-current units (mA): the spool stops at
        ``+/- spool_limit``, which caps the flow at ``Kq * spool_limit`` (the
        valve's rated flow). None means no limit.
    coulomb_force : float
        Coulomb friction force ``F_c`` (lbf) on the piston, modelled as
        ``F_c tanh(v / friction_velocity)`` (a smooth sign function, so that a
        fixed-step integrator stays well posed).
    friction_velocity : float
        Velocity scale of the smoothed sign (in/s). Smaller is closer to ideal
        Coulomb friction but stiffer: the integrator checks its step against
        the slope ``F_c / friction_velocity``.
    input_delay : float
        Pure delay (s) between the command and the servo-valve (computation,
        communication, D/A). The command before ``t0`` is taken as zero. Any
        value, not only whole samples: the integrator splits each tick at the
        instant the delayed held command switches. At most
        :data:`rths_design.delays.MAX_DELAY_S` (1 s), the limit of every input delay.

    Raises
    ------
    ParameterError
        A value that is not a finite number, a non-positive ``supply_pressure``,
        ``spool_limit`` or ``friction_velocity``, a negative
        ``coulomb_force``, or an ``input_delay`` outside ``[0, MAX_DELAY_S]``.

    Examples
    --------
    A delay of two samples shifts the response of the Table 4.1 actuator by
    two samples:

    >>> import numpy as np
    >>> from rths_design.plants import TABLE_4_1, simulate_actuator
    >>> opt = NonlinearOptions(input_delay=2 / 1024)
    >>> opt.any, NonlinearOptions().any
    (True, False)
    >>> t = np.arange(512) / 1024
    >>> late = simulate_actuator(TABLE_4_1.with_parameters(nonlinear=opt), t, np.full(t.size, 0.1))
    >>> now = simulate_actuator(TABLE_4_1, t, np.full(t.size, 0.1))
    >>> bool(np.allclose(late.x_m[2:], now.x_m[:-2]))
    True

    A spool limit stops the spool state at ``+/- spool_limit`` (mA):

    >>> lim = TABLE_4_1.with_parameters(nonlinear=NonlinearOptions(spool_limit=0.01))
    >>> float(np.max(np.abs(simulate_actuator(lim, t, np.full(t.size, 0.1)).states[:, 0])))
    0.01
    """

    supply_pressure: float | None = None
    spool_limit: float | None = None
    coulomb_force: float = 0.0
    friction_velocity: float = 1e-2
    input_delay: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if v is None and f.name in ("supply_pressure", "spool_limit"):
                continue
            x = _check_number(f.name, v)
            if f.name in ("supply_pressure", "spool_limit", "friction_velocity") and x <= 0:
                raise ParameterError(f.name, f"must be positive, got {x}")
            if f.name in ("coulomb_force", "input_delay") and x < 0:
                raise ParameterError(f.name, f"must be non-negative, got {x}")
            if f.name == "input_delay" and x > MAX_DELAY_S:
                raise ParameterError(f.name, f"must be between 0 and {MAX_DELAY_S:g} s, got {x:g}")
            object.__setattr__(self, f.name, x)

    @property
    def any(self) -> bool:
        """True when at least one nonlinear effect or the delay is switched on."""
        return (self.supply_pressure is not None or self.spool_limit is not None
                or self.coulomb_force > 0 or self.input_delay > 0)


def eq_4_6_coefficients(p: dict) -> tuple[np.ndarray, np.ndarray]:
    """Eq. (4.6) coefficients for parameters that may be arrays (one plant per element).

    ``p`` maps the Table 4.1 names (:data:`ACTUATOR_KEYS` + :data:`SPECIMEN_KEYS`)
    to numbers or equally shaped arrays. Eliminating ``x_v`` and ``p_L`` from
    eqs. (4.1)-(4.5), with ``K = Kc + Cl`` and ``V = Vt / (4 beta_e)``:

    ``G(s) = Kp Kq A / ((tau_v s + 1) [A^2 s + (K + V s)(m s^2 + c s + k)] + Kp Kq A)``,

    which is eq. (4.6) multiplied through by ``K``. Returns ``num`` with shape
    ``(..., 1)`` and ``den`` with shape ``(..., 5)`` (descending powers of s),
    divided by the leading denominator coefficient (monic), so that many
    realizations are evaluated with one vectorized polynomial evaluation.

    Parameters
    ----------
    p : dict of str -> float or ndarray
        The eleven parameters of :class:`ActuatorModel` under their Table 4.1
        names, in its units (mA/in, s, in^3/s/mA, in^3/s/psi, in^2, in^3/s/psi,
        in^3, psi, lb-s^2/in, lb-s/in, lb/in). Either all numbers or all arrays
        of one shape: the values are stacked, not broadcast, so a mix of
        numbers and arrays is refused by numpy. Other keys are ignored.

    Returns
    -------
    num : ndarray
        ``(..., 1)`` numerator (the constant ``Kp Kq A`` over the leading
        denominator coefficient).
    den : ndarray
        ``(..., 5)`` monic denominator, descending powers of s.

    Examples
    --------
    >>> num, den = eq_4_6_coefficients(TABLE_4_1.parameters())
    >>> den.shape, bool(abs(num[0] / den[-1] - 1) < 1e-5)
    ((5,), True)

    Three plants at once, the Table 4.1 actuator at ``Kp = 2, 3, 4`` mA/in:

    >>> import numpy as np
    >>> p = {k: np.full(3, v) for k, v in TABLE_4_1.parameters().items()}
    >>> p["Kp"] = np.array([2.0, 3.0, 4.0])
    >>> num, den = eq_4_6_coefficients(p)
    >>> num.shape, den.shape, (num[:, 0] / den[:, -1]).round(5).tolist()     # DC gains
    ((3, 1), (3, 5), [0.99999, 0.99999, 0.99999])
    """
    a = {k: np.asarray(p[k], dtype=float) for k in ACTUATOR_KEYS + SPECIMEN_KEYS}
    tau, m, c, k, A = a["tau_v"], a["m"], a["c"], a["k"], a["A"]
    K = a["Kc"] + a["Cl"]                       # total flow-pressure coefficient
    V = a["Vt"] / (4.0 * a["beta_e"])           # eqs. (4.2)-(4.3): compressibility
    gain = a["Kp"] * a["Kq"] * A                # eq. (4.4) closes the loop
    # inner = A^2 s + (V s + K)(m s^2 + c s + k), then times the valve (tau s + 1), eq. (4.1)
    i3, i2, i1, i0 = V * m, V * c + K * m, V * k + K * c + A * A, K * k
    den = np.stack([tau * i3, tau * i2 + i3, tau * i1 + i2, tau * i0 + i1, i0 + gain], axis=-1)
    lead = den[..., :1]
    return (gain[..., None] if gain.ndim else gain[None]) / lead, den / lead


@dataclass(frozen=True)
class ActuatorModel:
    """Physical servo-hydraulic actuator and specimen (seed Table 4.1 names).

    Parameters
    ----------
    Kp : float
        Inner-loop proportional gain (mA/in).
    tau_v : float
        Servo-valve time constant (s).
    Kq : float
        Valve flow gain including the valve gain, ``K_q' k_v`` (in^3/s/mA).
    Kc : float
        Valve flow-pressure gain ``K_c'`` (in^3/s/psi).
    A : float
        Piston area (in^2).
    Cl : float
        Piston leakage coefficient (in^3/s/psi).
    Vt : float
        Total volume of fluid under compression (in^3).
    beta_e : float
        Effective bulk modulus (psi).
    m, c, k : float
        Mass (lb-s^2/in), viscous damping (lb-s/in) and stiffness (lb/in) of
        the piston plus specimen.
    nonlinear : NonlinearOptions
        Options used only by the nonlinear model
        (:class:`rths_design.plants.NonlinearActuator`).

    Raises
    ------
    ParameterError
        A parameter that is not a finite number, or outside its physical range
        (``Kp, tau_v, Kq, A, Vt, beta_e, m`` positive; ``Kc, Cl, c, k``
        non-negative; ``Kc + Cl`` positive).

    Examples
    --------
    >>> G = TABLE_4_1.transfer_function()
    >>> abs(float(control.dcgain(G)) - 1.0) < 1e-5
    True
    >>> sorted(round(f, 1) for f in TABLE_4_1.natural_frequencies_hz())
    [30.8, 54.5]
    """

    Kp: float
    tau_v: float
    Kq: float
    Kc: float
    A: float
    Cl: float
    Vt: float
    beta_e: float
    m: float
    c: float
    k: float
    nonlinear: NonlinearOptions = NonlinearOptions()

    def __post_init__(self):
        for name in ACTUATOR_KEYS + SPECIMEN_KEYS:
            x = _check_number(name, getattr(self, name))
            if name in _POSITIVE and x <= 0:
                raise ParameterError(name, f"must be positive, got {x}")
            if name in _NONNEGATIVE and x < 0:
                raise ParameterError(name, f"must be non-negative, got {x}")
            object.__setattr__(self, name, x)
        if self.Kc + self.Cl <= 0:
            raise ParameterError("Kc", "Kc + Cl (total flow-pressure coefficient) must be positive")
        if not isinstance(self.nonlinear, NonlinearOptions):
            raise ParameterError("nonlinear", "must be a NonlinearOptions instance")

    # -- derived quantities ---------------------------------------------------
    @property
    def Kc_total(self) -> float:
        """Total flow-pressure coefficient ``Kc + Cl`` used in eq. (4.6)."""
        return self.Kc + self.Cl

    @property
    def compliance(self) -> float:
        """Fluid compliance ``V_t / (4 beta_e)`` (in^3/psi) of eq. (4.3)."""
        return self.Vt / (4.0 * self.beta_e)

    def parameters(self) -> dict[str, float]:
        """The eleven physical parameters as a dict (file key -> value)."""
        return {name: getattr(self, name) for name in ACTUATOR_KEYS + SPECIMEN_KEYS}

    def with_parameters(self, **changes) -> "ActuatorModel":
        """A copy with some parameters changed (validated like the original).

        Examples
        --------
        >>> TABLE_4_1.with_parameters(Kp=3.5).Kp
        3.5
        """
        unknown = set(changes) - set(ACTUATOR_KEYS + SPECIMEN_KEYS + ("nonlinear",))
        if unknown:
            raise ParameterError(sorted(unknown)[0], "is not an actuator or specimen parameter")
        return replace(self, **changes)

    # -- linear model -----------------------------------------------------------
    def polynomials(self) -> tuple[np.ndarray, np.ndarray]:
        """Numerator and denominator of eq. (4.6), derived from eqs. (4.1)-(4.5).

        Eliminating ``x_v`` and ``p_L`` from the Laplace transforms of
        eqs. (4.1)-(4.5) gives, with ``K = Kc + Cl`` and ``V = V_t/(4 beta_e)``,

        ``G(s) = Kp Kq A / ((tau_v s + 1) [A^2 s + (K + V s)(m s^2 + c s + k)] + Kp Kq A)``,

        which is eq. (4.6) multiplied through by ``K``. The coefficients are
        computed by polynomial products here, not typed in; they are returned
        divided by the leading denominator coefficient (monic denominator).
        """
        num, den = eq_4_6_coefficients(self.parameters())
        return num, den

    def transfer_function(self) -> control.TransferFunction:
        """Linear plant ``x_m / x_c`` of eq. (4.6) as a python-control system."""
        num, den = self.polynomials()
        return control.tf(num, den, inputs=["x_c"], outputs=["x_m"])

    def state_space(self) -> control.StateSpace:
        """Linear model with physical states ``[x_v, p_L, x_m, v]``.

        Input ``x_c``; outputs ``x_m`` (in) and the piston force ``A p_L`` (lbf).
        This is the linearization of :class:`NonlinearActuator` with every
        option off; its first output has the transfer function of eq. (4.6).
        """
        a = 1.0 / self.compliance
        A = np.array([
            [-1.0 / self.tau_v, 0.0, -self.Kp / self.tau_v, 0.0],
            [a * self.Kq, -a * self.Kc_total, 0.0, -a * self.A],
            [0.0, 0.0, 0.0, 1.0],
            [0.0, self.A / self.m, -self.k / self.m, -self.c / self.m],
        ])
        B = np.array([[self.Kp / self.tau_v], [0.0], [0.0], [0.0]])
        C = np.array([[0.0, 0.0, 1.0, 0.0], [0.0, self.A, 0.0, 0.0]])
        D = np.zeros((2, 1))
        return control.ss(A, B, C, D, inputs=["x_c"], outputs=["x_m", "f_p"],
                          states=["x_v", "p_L", "x_m", "v"])

    def poles(self) -> np.ndarray:
        """Poles of eq. (4.6) (rad/s), sorted by natural frequency."""
        p = np.roots(self.polynomials()[1])
        return p[np.argsort(np.abs(p), kind="stable")]

    def natural_frequencies_hz(self) -> list[float]:
        """Natural frequencies (Hz) of the complex pole pairs of eq. (4.6)."""
        p = self.poles()
        return [float(abs(z)) / (2 * math.pi) for z in p if z.imag > 0]

    def is_stable(self) -> bool:
        """True when every pole of eq. (4.6) is in the open left half-plane."""
        return bool(np.all(self.poles().real < 0))


#: Seed Table 4.1 (spring specimen, Kp = 3): the nominal identified parameters.
TABLE_4_1 = ActuatorModel(Kp=3.0, tau_v=4.52e-3, Kq=38.97, Kc=2.53e-6, A=0.86, Cl=1e-6,
                          Vt=32.33, beta_e=95387.0, m=0.06, c=17.45, k=200.32)
