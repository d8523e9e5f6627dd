"""Wall time of fmpy's simulate_fmu for VbsVehicle, maneuver 1 at 1 ms and 10 ms
communication steps (inputs as step changes), median of 3 runs. Run by scripts/bench.sh.

usage: bench_fmpy.py FMU_DIR
"""
import statistics
import sys
import time

import numpy as np
from fmpy import simulate_fmu

fmu = sys.argv[1] + "/VbsVehicle.fmu"
names = ["fore.voltage", "fore.vent_ratio", "aft.voltage", "aft.vent_ratio"]
signal = np.array([(0.0, 18.0, 0.0, 0.0, 7.8e-5), (29.2, 18.0, 0.0, 0.0, 7.8e-5), (29.2, 0.0, 0.0, 0.0, 7.8e-5),
                   (60.0, 0.0, 0.0, 0.0, 7.8e-5)],
                  dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
for dt in (0.001, 0.01):
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        simulate_fmu(fmu, stop_time=60.0, output_interval=dt, input=signal, output=["depth", "pitch"])
        times.append(time.perf_counter() - t0)
    t = statistics.median(times)
    print(f"fmpy simulate_fmu, {dt * 1e3:g} ms steps: {t:.3f} s wall ({60.0 / t:.0f}x real time, "
          f"{t / (60.0 / dt) * 1e6:.1f} us per step)")
