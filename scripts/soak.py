#!/usr/bin/env python3
"""The pool path soaked: N identification runs recorded from the virtual prototype, each fitted.

Each run starts a virtual prototype (`vbs-bridge sim-vehicle --pty`) with its own seed, speed,
start and vehicle, records the identification plan from it (`vbs-bridge record`, the plan's
default options), and fits the log (`vbs fit`, default options). A run passes when the fit
exits 0 and every fitted parameter is within the tolerance (default 3 %) of the vehicle's true
value. Prints a table (run, options, frames, drops, fit exit, RMSE, the worst parameter's error)
and exits 1 if any run did not pass, 2 for bad usage.

The runs vary, deterministically from their index:
  - the vehicle: the params file itself (the fit starts at the truth), data/virtual_pool_vehicle.sets
    (5-20 % off the file), or a vehicle drawn 5-20 % off the file per parameter;
  - the start: floating (the pool session's start) or at rest at 1 m (neutral fills);
  - --speed 1, 2, 4, 8 (or --speeds); seeds from --seed0.
Runs go two at a time (--jobs). Usage: scripts/soak.py [N] [--jobs J] [--out DIR] [--keep].
"""
import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_FREE = [
    "actuator.nozzle_efficiency",
    "vehicle.enclosure.buoyancy",
    "vehicle.enclosure.x",
    "actuator.motor_torque_constant",
    "actuator.motor_resistance",
    "actuator.pump_displacement",
]
# The demo platform's values of the default free parameters (data/demo_platform.toml), read
# from `vbs params` in main().
FILE_VALUES = {}


def read_sets(path):
    out = {}
    for line in open(path):
        line = line.strip()
        if line and not line.startswith("#"):
            k, v = line.split("=", 1)
            out[k.strip()] = float(v)
    return out


def plan_runs(n, seed0, speeds):
    """The runs' options, from their index alone."""
    pool = read_sets(ROOT / "data/virtual_pool_vehicle.sets")
    runs = []
    for i in range(n):
        rng = random.Random(1000 + i)
        kind = ["file", "pool", "drawn"][i % 3]
        if kind == "file":
            truth = {}
        elif kind == "pool":
            truth = dict(pool)
        else:
            truth = {}
            for k, v in FILE_VALUES.items():
                if k == "vehicle.enclosure.buoyancy":
                    # The trim: a few tenths of a percent decide whether it floats or sinks;
                    # drawn within the range the identification plan is made for.
                    truth[k] = round(v * (1 + rng.uniform(-0.006, 0.002)), 4)
                else:
                    sign = rng.choice([-1, 1])
                    truth[k] = float("%.4g" % (v * (1 + sign * rng.uniform(0.05, 0.20))))
        start = "float" if (i // 3) % 2 == 0 else "1.0"
        runs.append({
            "run": i,
            "seed": seed0 + i,
            "speed": speeds[i % len(speeds)],
            "start": start,
            "vehicle": kind,
            "truth": truth,
        })
    return runs


def run_one(r, bridge, vbs, work, tol, refit=False):
    d = work / f"run{r['run']:03d}"
    d.mkdir(parents=True, exist_ok=True)
    if refit:
        return fit_one(r, vbs, d, d / "run.mcap", tol, json.loads((d / "row.json").read_text()))
    row = record_one(r, bridge, d)
    (d / "row.json").write_text(json.dumps(row))
    return fit_one(r, vbs, d, d / "run.mcap", tol, row)


def record_one(r, bridge, d):
    sets = [a for k, v in r["truth"].items() for a in ("--set", f"{k}={v!r}")]
    sim = subprocess.Popen(
        [bridge, "sim-vehicle", "--pty", "--quiet", "--speed", str(r["speed"]),
         "--seed", str(r["seed"]), "--initial-depth", r["start"], *sets],
        stdout=subprocess.PIPE, stderr=open(d / "sim.err", "w"), text=True)
    row = dict(r)
    try:
        pty = sim.stdout.readline().strip()
        if not pty:
            row.update(error="the virtual prototype did not start (see sim.err)")
            return row
        log = d / "run.mcap"
        t0 = time.time()
        rec = subprocess.run(
            [bridge, "record", "--port", pty, "--speed", str(r["speed"]), "--duration", "62",
             "--script", str(ROOT / "data/identification_plan.toml"), "--out", str(log), "--quiet"],
            capture_output=True, text=True, timeout=62 / r["speed"] + 120)
        row["record_s"] = time.time() - t0
        row["record_exit"] = rec.returncode
        (d / "record.err").write_text(rec.stderr)
        try:
            summary = json.loads(rec.stdout)
        except json.JSONDecodeError:
            summary = {}
        row["frames"] = summary.get("frames")
        row["drops"] = ((summary.get("frames_lost") or 0) + (summary.get("crc_errors") or 0)
                        + (summary.get("out_of_order_messages") or 0))
        row["acked"] = (summary.get("commands") or {}).get("acked")
    finally:
        sim.terminate()
        try:
            sim.wait(timeout=5)
        except subprocess.TimeoutExpired:
            sim.kill()
    return row


def fit_one(r, vbs, d, log, tol, row):
    row = dict(row)
    if not log.exists():
        return row
    fit = subprocess.run([vbs, "fit", str(log), "--json", "--quiet", "--plot", str(d / "fit.png")],
                         capture_output=True, text=True, timeout=600)
    row["fit_exit"] = fit.returncode
    (d / "fit.err").write_text(fit.stderr)
    (d / "fit.json").write_text(fit.stdout)
    try:
        res = json.loads(fit.stdout)
    except json.JSONDecodeError:
        row["error"] = (fit.stderr.strip().splitlines() or ["no JSON"])[-1]
        return row
    truth = {k: r["truth"].get(k, FILE_VALUES[k]) for k in DEFAULT_FREE}
    worst, worst_key, outside = 0.0, None, []
    for k, t in truth.items():
        p = (res.get("parameters") or {}).get(k)
        if p is None or p.get("value") is None:
            continue
        err = abs(p["value"] / t - 1)
        if err > worst:
            worst, worst_key = err, k
        ci = p.get("ci95")
        if ci and not (ci[0] <= t <= ci[1]):
            outside.append(k.split(".")[-1])
    row["worst"] = worst
    row["worst_key"] = worst_key
    row["outside_ci"] = outside
    row["rmse"] = res.get("rmse")
    row["warnings"] = res.get("warnings", [])
    row["passed"] = (fit.returncode == 0 and worst <= tol and row.get("record_exit") == 0)
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="?", type=int, default=20, help="number of runs (default 20)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed0", type=int, default=100)
    ap.add_argument("--speeds", default="1,2,4,8", help="speeds to cycle through (default 1,2,4,8)")
    ap.add_argument("--only", help="run only these indices (comma-separated)")
    ap.add_argument("--tolerance", type=float, default=0.03)
    ap.add_argument("--out", help="keep every run's files in this folder")
    ap.add_argument("--json", action="store_true", help="print the rows as JSON on stdout")
    ap.add_argument("--refit", action="store_true",
                    help="fit again the recordings kept in --out (no new recording)")
    a = ap.parse_args()
    if a.refit and not a.out:
        print("soak: --refit needs --out DIR (the folder of an earlier soak's recordings)", file=sys.stderr)
        return 2
    if a.n < 1 or a.jobs < 1:
        print("soak: N and --jobs must be at least 1", file=sys.stderr)
        return 2
    try:
        speeds = [float(s) for s in a.speeds.split(",")]
        assert all(s > 0 for s in speeds)
    except (ValueError, AssertionError):
        print(f"soak: --speeds {a.speeds}: expected positive numbers, comma-separated", file=sys.stderr)
        return 2
    bridge = os.environ.get("VBS_BRIDGE", str(ROOT / "target/release/vbs-bridge"))
    vbs = os.environ.get("VBS", str(ROOT / "target/release/vbs"))
    for b in (bridge, vbs):
        if not Path(b).exists():
            print(f"soak: {b} not found: build with cargo build --release", file=sys.stderr)
            return 2
    values = json.loads(subprocess.run(
        [vbs, "params", "--params", str(ROOT / "data/demo_platform.toml"), "--json"],
        capture_output=True, text=True, check=True).stdout)
    FILE_VALUES.update({k: values[k][0] for k in DEFAULT_FREE})
    runs = plan_runs(a.n, a.seed0, speeds)
    if a.only:
        keep = {int(x) for x in a.only.split(",")}
        runs = [r for r in runs if r["run"] in keep]
    work = Path(a.out) if a.out else Path(tempfile.mkdtemp(prefix="vbs-soak-"))
    work.mkdir(parents=True, exist_ok=True)
    print(f"soak: {len(runs)} runs, {a.jobs} at a time, files in {work}", file=sys.stderr)
    rows = []
    with ThreadPoolExecutor(a.jobs) as ex:
        futs = [ex.submit(run_one, r, bridge, vbs, work, a.tolerance, a.refit) for r in runs]
        for f in futs:
            row = f.result()
            rows.append(row)
            print(line(row), file=sys.stderr, flush=True)
    passed = sum(1 for r in rows if r.get("passed"))
    print("\n" + header())
    for r in rows:
        print(line(r))
    print(f"\n{passed} of {len(rows)} runs fitted within {a.tolerance:.0%} of the vehicle's values")
    if a.json:
        print(json.dumps(rows, indent=1))
    if not a.out:
        shutil.rmtree(work, ignore_errors=True)
    return 0 if passed == len(rows) else 1


def header():
    return (f"{'run':>3} {'vehicle':7} {'start':5} {'speed':>5} {'seed':>4} {'frames':>6} {'drops':>5} "
            f"{'acked':>5} {'fit':>3} {'rmse depth mm':>13} {'pitch mrad':>10} {'current mA':>10} "
            f"{'worst error':>11}  parameter / note")


def line(r):
    rm = r.get("rmse") or {}
    f = lambda x, s: f"{x * s:.2f}" if isinstance(x, (int, float)) else "-"
    worst = f"{r['worst'] * 100:.2f} %" if r.get("worst") is not None else "-"
    note = r.get("worst_key") or r.get("error") or ""
    if r.get("outside_ci"):
        note += f" (truth outside the interval: {', '.join(r['outside_ci'])})"
    if not r.get("passed"):
        note += "  FAILED" + (f": {r['warnings'][0][:100]}" if r.get("warnings") else "")
    return (f"{r['run']:>3} {r['vehicle']:7} {r['start']:5} {r['speed']:>5g} {r['seed']:>4} "
            f"{r.get('frames') or '-':>6} {r.get('drops') if r.get('drops') is not None else '-':>5} "
            f"{r.get('acked') if r.get('acked') is not None else '-':>5} {r.get('fit_exit', '-'):>3} "
            f"{f(rm.get('depth_m'), 1e3):>13} {f(rm.get('pitch_rad'), 1e3):>10} "
            f"{f(rm.get('current_a'), 1e3):>10} {worst:>11}  {note}")


if __name__ == "__main__":
    sys.exit(main())
