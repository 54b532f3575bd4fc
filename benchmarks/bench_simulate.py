"""Speed of the RTHS simulator (run by hand: ``python benchmarks/bench_simulate.py``).

Real-time factor (simulated seconds per wall second) for 40 s of El Centro at
1024 Hz (the record, then free vibration): the SDOF Table 7.1 partition at
5 Hz with the 10-state H-infinity controller on the linear back end (the
assembled loop, its recursion compiled) and on the tick back end (a plain Python
loop, the reference for the ratio); the two-floor MIMO case with its 32-state
controller on both back ends, and with the Bouc-Wen MR damper: the assembled
loop with the damper stepped beside it ("linear+damper", one numba-compiled kernel at a fixed
voltage) against the tick loop (plain Python around the compiled damper step).
"""

from pathlib import Path

from _timing import best_of

from rths_design.io import el_centro, load_system
from rths_design.plants import TABLE_9_1
from rths_design.rths import Partition
from rths_design.simulate import simulate_rths
from rths_design.synthesis import loopshape

EX = Path(__file__).resolve().parents[1] / "examples"



def main():
    gm = el_centro().scaled(0.1).resample(1024.0, 40.0)
    dur = float(gm.t[-1])
    G = load_system(EX / "frame_eq6_17.toml")
    K = loopshape(G).discrete
    p = Partition.table_7_1(5.0)
    lin = best_of(lambda: simulate_rths(p, G, K, gm))
    tick = best_of(lambda: simulate_rths(p, G, K, gm, backend="tick"), repeat=1)
    print(f"SDOF, {K.nstates}-state controller: linear back end {dur / lin:.0f}x real time, tick back end "
          f"{dur / tick:.0f}x (ratio {tick / lin:.0f})")
    G2 = load_system(EX / "two_floor_eq8_4.toml")
    K2 = loopshape(G2, load_system(EX / "target_eq8_5.toml", "target")).discrete
    p2 = Partition.table_8_3(1)
    lin = best_of(lambda: simulate_rths(p2, G2, K2, gm))
    tick = best_of(lambda: simulate_rths(p2, G2, K2, gm, backend="tick"), repeat=1)
    first = best_of(lambda: simulate_rths(p2, G2, K2, gm, damper=TABLE_9_1, damper_volts=3.0), repeat=1)
    damp = best_of(lambda: simulate_rths(p2, G2, K2, gm, damper=TABLE_9_1, damper_volts=3.0))
    damp_tick = best_of(lambda: simulate_rths(p2, G2, K2, gm, damper=TABLE_9_1, damper_volts=3.0,
                                              backend="tick"), repeat=1)
    print(f"two floors, {K2.nstates}-state controller: linear {dur / lin:.0f}x, tick {dur / tick:.0f}x; "
          f"with the Bouc-Wen damper: linear+damper {dur / damp:.0f}x, tick {dur / damp_tick:.0f}x "
          f"(ratio {damp_tick / damp:.1f}); the first linear+damper run {first:.2f} s (numba: compiling or "
          f"loading its cache)")


if __name__ == "__main__":
    main()
