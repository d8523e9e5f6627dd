#!/usr/bin/env python3
"""vbs simulate against SciPy's Radau on the notional vehicle's three maneuvers, in one run on one
machine (scripts/bench.sh runs it; the machine is shared and noisy, so both sides are timed here,
interleaved, and only their ratio is reported as the result).

For each maneuver:
- the reference: `vbs simulate --rtol 1e-10` (its final state; SciPy's own equations agree with
  it, shown by SciPy's error falling with its tolerance);
- SciPy (tests/bench/scipy_vehicle.py, our equations on floats) at rtol 1e-6 and 1e-8: its time
  (`solve_ivp` alone, median of REPEAT runs) and its final state's error;
- vbs at rtols from 1e-3 to 1e-10, four a decade: `solver.wall_time_s` (the integration alone,
  median of N runs of the command) and the final state's error;
- equal accuracy (the issue's rule): vbs at the loosest rtol at which its final state is as
  accurate as SciPy's at rtol 1e-6 -- and at every tighter rtol of the grid too, so that a lucky
  loose tolerance does not count -- against SciPy at 1e-6; and both at rtol 1e-8.

The error of a final state is the largest over depth, pitch, fills, x, u, w and q of
|value - reference| / (scale + |reference|), the scales those of the integrators' absolute
tolerances (1 m, 1 rad, a whole tank, 0.1 m/s, 0.1 rad/s).

    compare.py VBS PYTHON [--n 11] [--repeat 3]
"""

import argparse
import json
import math
import pathlib
import statistics
import subprocess

HERE = pathlib.Path(__file__).resolve().parent
SCALES = {"depth_m": 1.0, "pitch_deg": math.degrees(1.0), "fill_fore": 1.0, "fill_aft": 1.0,
          "x_m": 1.0, "u_m_s": 0.1, "w_m_s": 0.1, "q_rad_s": 0.1}
GRID = [10 ** (-k / 4) for k in range(12, 41)]


def error(final, ref):
    return max(abs(final[k] - ref[k]) / (SCALES[k] + abs(ref[k])) for k in SCALES)


def vbs_run(vbs, scenario, rtol, n):
    times, out = [], None
    for _ in range(n):
        out = json.loads(subprocess.run([vbs, "simulate", "--scenario", scenario, "--rtol", repr(rtol),
                                         "--json", "--quiet"], check=True, capture_output=True).stdout)
        times.append(out["solver"]["wall_time_s"])
    return out, statistics.median(times)


def scipy_run(python, scenario, rtol, repeat):
    out = subprocess.run([python, str(HERE / "scipy_vehicle.py"), scenario, "--rtol", repr(rtol),
                          "--repeat", str(repeat)], check=True, capture_output=True).stdout
    return json.loads(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("vbs")
    ap.add_argument("python")
    ap.add_argument("--n", type=int, default=11)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    rows = []
    for scenario in ["pitch", "pitch_depth", "depth"]:
        ref = vbs_run(args.vbs, scenario, 1e-10, 1)[0]["final"]
        sp = {r: scipy_run(args.python, scenario, r, args.repeat) for r in (1e-6, 1e-8)}
        grid = []
        for r in GRID:
            out, t = vbs_run(args.vbs, scenario, r, args.n)
            grid.append((r, error(out["final"], ref), t, out["solver"]["steps"]))
        target = error(sp[1e-6]["final"], ref)
        # The loosest rtol from which on every tighter one is as accurate as SciPy at 1e-6.
        chosen = None
        for i in range(len(grid)):
            if all(e <= target for _, e, _, _ in grid[i:]):
                chosen = grid[i]
                break
        at8 = min(grid, key=lambda g: abs(math.log(g[0] / 1e-8)))
        print(f"\n{scenario}: reference vbs rtol 1e-10")
        for r in (1e-6, 1e-8):
            s = sp[r]
            print(f"  SciPy Radau rtol {r:.0e}: {s['wall_time_s'] * 1e3:9.2f} ms (median of {args.repeat}), "
                  f"error {error(s['final'], ref):.1e}, {s['steps']} steps, {s['rhs_evaluations']} rhs, "
                  f"{s['jacobians']} Jacobians, {s['segments']} segments")
        print(f"  vbs simulate (solver.wall_time_s, median of {args.n} runs):")
        for r, e, t, steps in grid:
            mark = " <- as accurate as SciPy at 1e-6" if chosen and r == chosen[0] else ""
            print(f"    rtol {r:7.1e}: {t * 1e3:7.3f} ms, error {e:.1e}, {steps} steps{mark}")
        if chosen is None:
            print("  vbs is nowhere on the grid as accurate as SciPy at 1e-6")
            continue
        eq = sp[1e-6]["wall_time_s"] / chosen[2]
        r8 = sp[1e-8]["wall_time_s"] / at8[2]
        rows.append((scenario, chosen[0], chosen[1], target, eq, r8))
    print(f"\n{'maneuver':12} {'vbs rtol':>9} {'vbs error':>10} {'SciPy error':>12} {'equal accuracy':>15} {'both 1e-8':>10}")
    for scenario, r, e, target, eq, r8 in rows:
        print(f"{scenario:12} {r:9.1e} {e:10.1e} {target:12.1e} {eq:14.0f}x {r8:9.0f}x")


if __name__ == "__main__":
    main()
