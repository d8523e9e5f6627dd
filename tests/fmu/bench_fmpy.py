"""Wall time of fmpy's simulate_fmu for VbsVehicle, FMI 2.0 and FMI 3.0 side by side:
maneuver 1 at 1 ms and 10 ms communication steps (inputs as step changes), the two versions
run alternately (so that the shared machine's load falls on both alike), median of 5 runs
each; the per-step cost and the ratio FMI 3.0 / FMI 2.0 (issue 26: within 10 %). Run by
scripts/bench.sh.

usage: bench_fmpy.py FMU_DIR
"""
import os
import statistics
import sys
import time

import numpy as np
from fmpy import simulate_fmu

fmus = {2: os.path.join(sys.argv[1], "VbsVehicle.fmu"), 3: os.path.join(sys.argv[1], "fmi3", "VbsVehicle.fmu")}
names = ["fore.voltage", "fore.vent_ratio", "aft.voltage", "aft.vent_ratio"]
signal = np.array([(0.0, 18.0, 0.0, 0.0, 7.8e-5), (29.2, 18.0, 0.0, 0.0, 7.8e-5), (29.2, 0.0, 0.0, 0.0, 7.8e-5),
                   (60.0, 0.0, 0.0, 0.0, 7.8e-5)],
                  dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
RUNS = 5
for dt in (0.001, 0.01):
    times = {2: [], 3: []}
    for _ in range(RUNS):
        for version, fmu in fmus.items():
            t0 = time.perf_counter()
            simulate_fmu(fmu, stop_time=60.0, output_interval=dt, input=signal, output=["depth", "pitch"])
            times[version].append(time.perf_counter() - t0)
    med = {v: statistics.median(t) for v, t in times.items()}
    for v in (2, 3):
        print(f"fmpy simulate_fmu, FMI {v}.0, {dt * 1e3:g} ms steps: {med[v]:.3f} s wall ({60.0 / med[v]:.0f}x real "
              f"time, {med[v] / (60.0 / dt) * 1e6:.1f} us per step)")
    print(f"  FMI 3.0 / FMI 2.0 per step at {dt * 1e3:g} ms: {med[3] / med[2]:.3f} (median of {RUNS} alternating runs)")
