"""fmpy drives the FMUs (docs/interfaces.md §4 conformance, run by fmu/tests/python.rs).

1. `fmpy validate` finds no problems in any of the four FMI 2.0 FMUs.
2. VbsVehicle through fmpy's simulate_fmu, the three Fig. 14 maneuvers and a dive from floating
   and surfacing (initial_floating) as input step changes,
   at 1 ms, 100 ms and the default output interval, agrees with `vbs simulate` of a scenario
   file with the same timed inputs: depth and pitch to 1e-6 relative, with floors of 1e-6 m
   and 1e-5 deg.
3. A state serialized by fmpy and deserialized into a fresh fmpy instance (another process
   than the Rust tests) continues bit for bit.

usage: check_fmpy.py FMU_DIR VBS_BINARY WORK_DIR
"""
import csv
import os
import subprocess
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu, extract
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

fmu_dir, vbs, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
failures = []

for name in ["VbsActuator", "VbsHull", "VbsVehicle", "VbsController"]:
    problems = validate_fmu(os.path.join(fmu_dir, name + ".fmu"))
    if problems:
        failures.append(f"fmpy validate {name}: {problems}")
    else:
        print(f"fmpy validate {name}: no problems")

# The maneuvers as timed inputs on a 100 ms grid (both intervals then see the same steps);
# the stall cuts of vbs simulate (29.16 s; 52.23 s) happen at the next 100 ms point.
MANEUVERS = {
    "pitch": [(0.0, {"fore.voltage": 18.0, "aft.vent_ratio": 7.8e-5}), (29.2, {"fore.voltage": 0.0})],
    "pitch_depth": [(0.0, {"fore.voltage": 12.0})],
    "depth": [(0.0, {"fore.voltage": 14.0, "aft.voltage": 14.0}), (52.3, {"fore.voltage": 0.0, "aft.voltage": 0.0})],
}
# Across the free surface: VbsVehicle started floating (initial_floating, both tanks at 0.2:
# light) dives with both pumps on, then surfaces with both vents open (as fmu/tests/surface.rs
# does through the Rust importer).
FLOATING = {
    "float_dive_surface": [(0.0, {}), (1.0, {"fore.voltage": 14.0, "aft.voltage": 14.0}),
                           (12.0, {"fore.voltage": 0.0, "aft.voltage": 0.0}),
                           (25.0, {"fore.vent_ratio": 7.8e-5, "aft.vent_ratio": 7.8e-5}),
                           (30.0, {"fore.vent_ratio": 0.0, "aft.vent_ratio": 0.0})],
}
FLOATING_START = {"initial_floating": True, "fore.initial_fill": 0.2, "aft.initial_fill": 0.2}
INPUTS = ["fore.voltage", "fore.vent_ratio", "aft.voltage", "aft.vent_ratio"]
DURATION = 60.0


def scenario_file(name, steps):
    path = os.path.join(work, f"{name}.toml")
    side = lambda k: k.split(".")
    start = ['initial_depth = "float"', "initial_fill = 0.2"] if name in FLOATING else ["initial_depth = 5.0"]
    lines = start + [f"duration = {DURATION}"]
    first = {}
    for k, v in steps[0][1].items():
        s, f = side(k)
        first.setdefault(s, {})[("voltage" if f == "voltage" else "vent_ratio")] = v
    for s, d in first.items():
        lines.append(f"{s} = {{ " + ", ".join(f"{f} = {v!r}" for f, v in d.items()) + " }")
    for t, change in steps[1:]:
        lines.append("[[step]]")
        lines.append(f"t_s = {t!r}")
        per = {}
        for k, v in change.items():
            s, f = side(k)
            per.setdefault(s, {})[f] = v
        for s, d in per.items():
            lines.append(f"{s} = {{ " + ", ".join(f"{f} = {v!r}" for f, v in d.items()) + " }")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return path


def reference(name, steps):
    out = os.path.join(work, f"{name}.csv")
    subprocess.run([vbs, "simulate", "--scenario", scenario_file(name, steps), "--output-interval", "0.001",
                    "--out", out, "--quiet", "--json"], check=True, stdout=subprocess.DEVNULL)
    with open(out) as fh:
        rows = list(csv.DictReader(fh))
    return {round(float(r["t_s"]) * 1000): (float(r["depth_m"]), float(r["pitch_deg"])) for r in rows}


def input_signal(steps):
    # Step changes: each change at t appears twice, old value then new value (fmpy's rule).
    values = {k: 0.0 for k in INPUTS}
    rows = [tuple([0.0] + [values[k] for k in INPUTS])]
    rows = []
    for t, change in steps:
        if t > 0.0:
            rows.append(tuple([t] + [values[k] for k in INPUTS]))
        values.update(change)
        rows.append(tuple([t] + [values[k] for k in INPUTS]))
    rows.append(tuple([DURATION] + [values[k] for k in INPUTS]))
    return np.array(rows, dtype=[("time", np.float64)] + [(k, np.float64) for k in INPUTS])


vehicle = os.path.join(fmu_dir, "VbsVehicle.fmu")
for name, steps in list(MANEUVERS.items()) + list(FLOATING.items()):
    ref = reference(name, steps)
    start = FLOATING_START if name in FLOATING else {}
    for interval in [0.001, 0.1, None]:
        r = simulate_fmu(vehicle, stop_time=DURATION, output_interval=interval, input=input_signal(steps),
                         output=["depth", "pitch"], start_values=start)
        worst_z = worst_th = 0.0
        for row in r:
            key = round(row["time"] * 1000)
            if key not in ref:
                failures.append(f"{name} @ {interval}: no reference row at t = {row['time']}")
                break
            z, th = ref[key]
            dz = abs(row["depth"] - z)
            dth = abs(np.degrees(row["pitch"]) - th)
            if dz > max(1e-6 * abs(z), 1e-6) or dth > max(1e-6 * abs(th), 1e-5):
                failures.append(f"{name} @ {interval} s: t = {row['time']}: depth {row['depth']} vs {z}, "
                                f"pitch {np.degrees(row['pitch'])} vs {th} deg")
                break
            worst_z, worst_th = max(worst_z, dz), max(worst_th, dth)
        print(f"{name}: output interval {interval}: {len(r)} rows, worst |dZ| = {worst_z:.2e} m, "
              f"|dtheta| = {worst_th:.2e} deg against vbs simulate")
        if name in FLOATING and not (min(r["depth"]) < 0.1 and max(r["depth"]) > 1.0):
            failures.append(f"{name}: expected a float, a dive past 1 m and a surfacing: depth "
                            f"{min(r['depth'])}..{max(r['depth'])}")

# Serialize with fmpy, deserialize into a fresh instance, continue: bit for bit.
md = read_model_description(vehicle)
vrs = {v.name: v.valueReference for v in md.modelVariables}
outs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
unzipdir = extract(vehicle)


def started(name):
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier="VbsVehicle", instanceName=name)
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    return fmu


a = started("a")
a.setReal([vrs["fore.voltage"]], [18.0])
for k in range(50):
    a.doStep(k * 0.2, 0.2)
state = a.getFMUstate()
blob = a.serializeFMUstate(state)
a.doStep(10.0, 3.0)
expected = a.getReal(outs)
b = started("b")
b.setFMUstate(b.deSerializeFMUstate(blob))
b.doStep(10.0, 3.0)
got = b.getReal(outs)
if [x.hex() for x in expected] != [x.hex() for x in got]:
    failures.append(f"deserialized state continued differently: {expected} vs {got}")
else:
    print(f"serialized state: {len(blob)} bytes, restored into a fresh instance, bit-identical")
for f in (a, b):
    f.terminate()
    f.freeInstance()

if failures:
    print("FAILURES:\n" + "\n".join(failures))
    sys.exit(1)
print("fmpy: all checks passed")
