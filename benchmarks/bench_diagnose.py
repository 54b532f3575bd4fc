"""Speed of the diagnosis (run by hand: ``python benchmarks/bench_diagnose.py``).

Reports: the virtual rig making three 60 s records at 1024 Hz (white noise 0.5-30 Hz at 0.01,
0.03 and 0.05 in RMS, 2 ms of input delay, 2e-5 in sensor noise, 16-bit converter); one
diagnosis of the three against the nominal Table 4.1 model (noise floor not declared), its
rounds and the time per candidate fitted (and each candidate's own fit and score, serial); the
same diagnosis on 2 x 3 s records (the campaign's case) for comparison; both also with the
candidates on a 2-process pool. One run each (figures only; the issue's target is 20 s on 2
cores for the three 60 s records).
"""

import json
import time
from concurrent.futures import ProcessPoolExecutor

from rths_design.design import limit_blas_threads
from rths_design.diagnose import diagnose
from rths_design.diagnose.campaign import rig_records
from rths_design.diagnose.workflow import FIT_SAMPLES, _candidate_fit
from rths_design.plants import EFFECTS, TABLE_4_1, Model
from rths_design.simulate.rig import RigOptions


def main():
    o = RigOptions(input_delay=2e-3, noise_rms=2e-5, lsb=2.0 / 2 ** 16)
    nominal = Model(TABLE_4_1.transfer_function(), TABLE_4_1, {}, None)
    rig_records(o, 0, amplitudes=(0.01,), duration=1.0)                                   # compile the rig's kernel
    diagnose(nominal, rig_records(o, 0, duration=1.0))          # and the forms'
    for duration, amps in ((60.0, (0.01, 0.03, 0.05)), (3.0, (0.01, 0.05))):
        t0 = time.perf_counter()
        recs = rig_records(o, 0, amplitudes=amps, duration=duration)
        t_rig = time.perf_counter() - t0
        t0 = time.perf_counter()
        d = diagnose(nominal, recs)
        t_diag = time.perf_counter() - t0
        n_cand = sum(len(r) for r in d.rounds)
        print(f"{len(amps)} x {duration:g} s records: rig {t_rig:.2f} s ({len(amps) * duration / t_rig:.0f}x real "
              f"time); diagnosis {t_diag:.1f} s, verdict {[e['effect'] for e in d.effects]}, {len(d.rounds)} "
              f"round(s), {n_cand} candidates fitted: {t_diag / max(n_cand, 1):.2f} s per candidate")
        with ProcessPoolExecutor(2, initializer=limit_blas_threads, initargs=(1,)) as pool:
            diagnose(nominal, rig_records(o, 0, duration=1.0), executor=pool)     # warm the workers
            t0 = time.perf_counter()
            d2 = diagnose(nominal, recs, executor=pool)
            t_par = time.perf_counter() - t0
        same = json.dumps(d2.as_dict()) == json.dumps(d.as_dict())
        print(f"  the same with the candidates on 2 processes: {t_par:.1f} s (the same result, bit for bit: {same})")
        if duration == 60.0:
            _per_candidate(nominal, recs)


def _per_candidate(nominal, recs):
    """The first round's fit and held-out score of each candidate on the three 60 s records (serial)."""
    fit_idx = [slice(0, min(r.x_m.size // 2, FIT_SAMPLES)) for r in recs]
    times = []
    for name in EFFECTS:
        if name == "sensor_noise":
            continue
        t0 = time.perf_counter()
        _candidate_fit((nominal, name, recs, fit_idx))
        times.append((time.perf_counter() - t0, name))
    print("  per candidate (fit on 3 x 8 s, scored on 3 x 30 s): " + ", ".join(f"{n} {t:.2f} s" for t, n in
                                                                              sorted(times, reverse=True)))


if __name__ == "__main__":
    main()
