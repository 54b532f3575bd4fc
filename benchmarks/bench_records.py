"""Reading large records (run by hand: ``python benchmarks/bench_records.py [--rows N]``).

Reports the read time and the peak memory of :func:`rths_design.io.read_record` for a 10-minute,
4-channel record at 4096 Hz (2.5 M rows: ``t`` and ``x_c, x_m, f_m`` plus a spare channel) as
CSV (``%.9g``, a DAQ's export) and as MATLAB v7.3 (HDF5, column-major as MATLAB writes it).
Each read runs in a fresh process, so its peak resident memory is the reader's own; the size of
the data itself (2.5 M x 5 float64 = 100 MB) is printed beside it. Figures only, never asserted.
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

READ = """
import resource, sys, time
from rths_design.io import read_record
t0 = time.perf_counter()
r = read_record(sys.argv[1])
dt = time.perf_counter() - t0
print(dt, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, r.t.size, r.fs)
"""
BASELINE = """
import resource
import rths_design.io  # noqa: F401 - the imports alone
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
"""


def _write(d: Path, n: int):
    rng = np.random.default_rng(0)
    fs = 4096.0
    t = np.arange(n) / fs
    data = np.column_stack([t] + [rng.standard_normal(n) for _ in range(4)])
    csv = d / "big.csv"
    t0 = time.perf_counter()
    np.savetxt(csv, data, fmt="%.9g", delimiter=",", header="t,x_c,x_m,f_m,spare", comments="")
    print(f"wrote {csv.stat().st_size / 1e6:.0f} MB of CSV in {time.perf_counter() - t0:.1f} s")
    import h5py
    mat = d / "big.mat"
    with h5py.File(mat, "w", userblock_size=512) as h:
        for name, col in zip(("t", "x_c", "x_m", "f_m", "spare"), data.T):
            h.create_dataset(name, data=col[None, :])
    with open(mat, "r+b") as fh:
        fh.write(b"MATLAB 7.3 MAT-file".ljust(116, b" "))
    return csv, mat, data.nbytes


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--rows", type=int, default=10 * 60 * 4096)
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        csv, mat, nbytes = _write(Path(tmp), args.rows)
        base = float(subprocess.run([sys.executable, "-c", BASELINE], capture_output=True, text=True,
                                    check=True).stdout)
        print(f"{args.rows} rows x 5 columns = {nbytes / 1e6:.0f} MB of float64; the imports alone: {base:.0f} MB")
        for path in (csv, mat):
            out = subprocess.run([sys.executable, "-c", READ, str(path)], capture_output=True, text=True, check=True)
            dt, peak, rows, fs = out.stdout.split()
            print(f"{path.suffix}: read {int(rows)} rows at {float(fs):g} Hz in {float(dt):.2f} s, "
                  f"peak memory {float(peak):.0f} MB ({float(peak) - base:.0f} MB above the imports)")


if __name__ == "__main__":
    main()
