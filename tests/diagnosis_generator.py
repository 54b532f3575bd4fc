"""Records with a hidden effect, for the diagnosis tests (the diagnoser sees only the records
and the nominal model).

The base is the Table 4.1 actuator with its spring specimen (eq. 4.6). Commands: band-limited
white noise (0.5-30 Hz) at two RMS amplitudes, 0.01 and 0.05 in, 3 s each at 1024 Hz, seeded.
Delay, Coulomb friction and flow saturation are injected with the *nonlinear actuator model*
(input delay, friction force, spool stroke limit), not with the diagnoser's own forms; the other
effects with the augmentations of ``rths_design.plants.effect_forms``. Every record gets white
sensor noise of ``NOISE`` in (declared in the model), or more for ``sensor_noise``.
"""

import numpy as np

from rths_design.diagnose import Measured
from rths_design.identify.excitation import band_limited_noise
from rths_design.plants import TABLE_4_1, Model, predict
from rths_design.plants.actuator import NonlinearOptions
from rths_design.plants.actuator_nonlinear import simulate_actuator

FS = 1024.0
DURATION = 3.0
AMPLITUDES = (0.01, 0.05)
NOISE = 2e-5
#: effect -> (small, large) injected sizes
SIZES = {
    "time_delay": (1e-3, 3e-3),                      # s (actuator model's input delay)
    "coulomb_friction": (3.0, 10.0),                 # lbf (actuator model's friction force)
    "flow_saturation": (0.3, 0.15),                  # mA spool stroke limit (smaller = stronger)
    "deadband": (5e-4, 1.5e-3),                      # in
    "unmodeled_zero": ((4.0, 5.0), (3.0, 5.0)),      # Hz: zero, pole
    "unmodeled_mode": ((40.0, 0.08, 0.05), (40.0, 0.2, 0.05)),
    "specimen_damping": (5.0, 15.0),                 # lb-s/in added to 17.45
    "specimen_mass": (0.02, 0.06),                   # lb-s^2/in added to 0.06
    "stiffness_nonlinearity": (3.0, 10.0),           # in^-2
    "sensor_noise": (5 * NOISE, 15 * NOISE),         # in RMS
}


def nominal_model() -> Model:
    return Model(TABLE_4_1.transfer_function(), TABLE_4_1, {}, NOISE)


def make_records(effect, size=None, seed=0, *, extra=None):
    """``(nominal model, records)`` with ``effect`` (or None, or "quadratic_sensor": outside the
    library) at ``size``; ``extra`` adds a second ``(effect, size)``."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(DURATION * FS)) / FS
    hidden = [(effect, size)] + ([extra] if extra else [])
    opts, aug, noise = {}, {}, NOISE
    for name, s in hidden:
        if name is None:
            continue
        if name == "time_delay":
            opts["input_delay"] = s
        elif name == "coulomb_friction":
            opts["coulomb_force"] = s
        elif name == "flow_saturation":
            opts["spool_limit"] = s
        elif name == "sensor_noise":
            noise = s
        elif name == "quadratic_sensor":
            pass
        else:
            aug[name] = s if isinstance(s, tuple) else (s,)
    records = []
    for i, a in enumerate(AMPLITUDES):
        x_c = band_limited_noise(FS, DURATION, (0.5, 30.0), a, seed=int(rng.integers(1 << 30)))
        if opts:
            model = TABLE_4_1.with_parameters(nonlinear=NonlinearOptions(**opts))
            x_m = simulate_actuator(model, t, x_c).x_m
            if aug:
                raise ValueError("combine an actuator-model effect only with another one")
        else:
            x_m = predict(Model(TABLE_4_1.transfer_function(), TABLE_4_1, aug), x_c, FS)
        if effect == "quadratic_sensor":
            x_m = x_m + size * x_m ** 2          # an even distortion: outside the library
        x_m = x_m + noise * rng.standard_normal(t.size)
        records.append(Measured(x_c, x_m, FS, f"wn {a:g} in"))
    return nominal_model(), records
