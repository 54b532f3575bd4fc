"""Speed of the uncertainty tools (run by hand: ``python benchmarks/bench_uncertainty.py``).

Reports: peaks and stability of 10,000 realizations of the 4th-order eq. (4.6)
model (exact peak over the band; vectorized, chunked), the full 10,000 x 2,000
magnitude grid, the same work done by a loop
over python-control's ``frequency_response`` (timed on 100 realizations and
scaled), their ratio, the peak memory of the vectorized run (tracemalloc),
one full PDC (21 bounds x 1000 samples), and the covering-weight fit for 200
samples. Figures only, never asserts.
"""

import tracemalloc

import control
import numpy as np
from _timing import best_of

from rths_design.plants import TABLE_4_1
from rths_design.uncertainty import (
    Realizations,
    cover,
    peaks_and_stability,
    performance_degradation_curve,
    realize,
    relative_deviation,
    sample_factors,
)
from rths_design.uncertainty.parametric import default_grid


def main():
    f = default_grid(2000)
    r = realize(TABLE_4_1, ("m", "k", "Kp"), sample_factors(np.random.default_rng(0), 10000, 3, 0.5))
    t_vec = best_of(lambda: peaks_and_stability(r, f))
    tracemalloc.start()
    peaks_and_stability(r, f)
    peak_mem = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    w = 2 * np.pi * f

    def loop(count):
        for i in range(count):
            G = r.system(i)
            mag = control.frequency_response(G, w).magnitude
            np.max(mag)
            np.all(G.poles().real < 0)

    t_loop = best_of(lambda: loop(100), repeat=1) * len(r) / 100
    chunks = [Realizations(r.names, r.factors[a:a + 2000], r.num[a:a + 2000], r.den[a:a + 2000])
              for a in range(0, len(r), 2000)]
    t_mag = best_of(lambda: [np.max(c.magnitude(f), axis=1) for c in chunks])
    print(f"10,000 realizations over 0.1-1000 Hz: exact peaks + stability {t_vec:.3f} s "
          f"(peak memory {peak_mem / 2 ** 20:.1f} MiB); the full 10,000 x 2,000 magnitude grid "
          f"{t_mag:.3f} s; python-control loop (2,000 frequencies each) {t_loop:.1f} s (from 100); "
          f"ratios {t_loop / t_vec:.0f}x and {t_loop / t_mag:.0f}x")
    b = np.round(np.arange(0, 2.01, 0.1), 2)
    t = best_of(lambda: performance_degradation_curve(TABLE_4_1, "Kp", b, samples=1000, seed=0), repeat=1)
    print(f"PDC, 21 bounds x 1000 samples (+ corners): {t:.2f} s")
    rk = realize(TABLE_4_1, "Kp", sample_factors(np.random.default_rng(0), 200, 1, 0.5))
    fc = np.geomspace(0.1, 200, 200)
    env = relative_deviation(realize(TABLE_4_1, "Kp", np.ones((1, 1))).frequency_response(fc)[0],
                             rk.frequency_response(fc))
    for order in (2, 3):
        t = best_of(lambda: cover(fc, env, order=order), repeat=1)
        print(f"covering weight, 200 samples, order {order}: {t:.2f} s, excess "
              f"{cover(fc, env, order=order).excess_db:.2f} dB")


if __name__ == "__main__":
    main()
