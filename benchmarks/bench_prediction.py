"""Speed of the RTHS prediction (run by hand: ``python benchmarks/bench_prediction.py``).

Reports: one continuous-analysis verdict (argument principle) and one sampled
verdict (spectral radius) on Table 7.1 for the SISO H-infinity design; a
79-frequency Table 7.1 sweep by each method (with the limit bisection); the
two-floor mass sweep; and the whole ``rths-design analyze`` command on the
bundled Table 7.1 partition. Best of several runs; figures only.
"""

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from _timing import best_of

from rths_design.io import load_system, save_controller
from rths_design.rths import Partition, continuous_unstable_poles, is_stable, stability_sweep
from rths_design.synthesis import loopshape

EX = Path(__file__).resolve().parents[1] / "examples"



def main():
    G = load_system(EX / "frame_eq6_17.toml")
    d = loopshape(G)
    p = Partition.table_7_1(8.0)
    print(f"continuous verdict, one partition: "
          f"{best_of(lambda: continuous_unstable_poles(p, G, d.discrete)) * 1e3:.0f} ms")
    print(f"sampled verdict, one partition: {best_of(lambda: is_stable(p, G, d.discrete)) * 1e3:.1f} ms")
    sweep = np.arange(1.0, 40.5, 0.5)
    for m in ("sampled", "continuous"):
        t = best_of(lambda: stability_sweep(G, d.discrete, sweep, method=m), repeat=1)
        print(f"Table 7.1 sweep, {sweep.size} frequencies + bisection, {m}: {t:.2f} s")
    G2 = load_system(EX / "two_floor_eq8_4.toml")
    d2 = loopshape(G2, load_system(EX / "target_eq8_5.toml", "target"))
    masses = np.arange(8000.0, 999.0, -250.0)
    t = best_of(lambda: stability_sweep(G2, d2.discrete, masses, lambda m: Partition.two_floor(m, m)),
                repeat=1)
    print(f"two-floor mass sweep, {masses.size} masses + bisection, sampled: {t:.2f} s")
    with tempfile.TemporaryDirectory() as tmp:
        k = Path(tmp) / "k.json"
        save_controller(k, d.discrete, kind="hinf-loopshaping", fs=d.fs)
        argv = [sys.executable, "-m", "rths_design", "analyze", str(EX / "frame_eq6_17.toml"),
                "--controller", str(k), "--partition", str(EX / "partition_table7_1.toml")]
        t = best_of(lambda: subprocess.run(argv, check=True, capture_output=True), repeat=1)
    print(f"rths-design analyze on partition_table7_1.toml (both methods, E_SS sweep): {t:.1f} s")


if __name__ == "__main__":
    main()
