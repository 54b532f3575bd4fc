"""Speed of the foundation pieces (run by hand: ``python benchmarks/bench_foundation.py``).

Reports: loading a system file, parsing an expression, and the real-time factor
(simulated seconds per wall second) of the nonlinear actuator at 1024 Hz with
its automatic substeps and with 16 substeps. Figures only, never asserts.
"""

import functools
from pathlib import Path

import numpy as np
from _timing import best_of

from rths_design.io import load_system, parse_rational
from rths_design.plants import TABLE_4_1, NonlinearOptions, simulate_actuator

EX = Path(__file__).resolve().parents[1] / "examples"


best_of = functools.partial(best_of, repeat=5)


def main():
    print(f"load two_floor_eq8_4.toml: {best_of(lambda: load_system(EX / 'two_floor_eq8_4.toml')) * 1e3:.2f} ms")
    expr = "2.59e9 / (s^4 + 6.12e2 s^3 + 2.82e5 s^2 + 4.59e7 s + 2.60e9)"
    print(f"parse eq. 6.14 expression: {best_of(lambda: parse_rational(expr)) * 1e6:.0f} us")
    fs, seconds = 1024.0, 10.0
    t = np.arange(int(fs * seconds)) / fs
    u = 0.05 * np.random.default_rng(0).standard_normal(t.size)
    full = TABLE_4_1.with_parameters(nonlinear=NonlinearOptions(supply_pressure=3000.0, spool_limit=0.05,
                                                               coulomb_force=15.0, friction_velocity=0.05,
                                                               input_delay=2e-3))
    for label, model, sub in (("linear options off, auto substeps", TABLE_4_1, None),
                              ("linear options off, 16 substeps", TABLE_4_1, 16),
                              ("all options on, auto substeps", full, None)):
        wall = best_of(lambda: simulate_actuator(model, t, u, substeps=sub), repeat=2)
        used = simulate_actuator(model, t[:4], u[:4], substeps=sub).substeps
        print(f"nonlinear actuator, {label} ({used}/tick): real-time factor {seconds / wall:.0f}x")


if __name__ == "__main__":
    main()
