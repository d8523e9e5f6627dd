"""VbsController.fmu wired to VbsVehicle.fmu by name reproduces `vbs simulate`'s closed loop
(issue 23, "As an FMU"; run by fmu/tests/python.rs).

The scenario is data/hold_pool.toml (the demo platform from floating: 1.0 m, 2.0 m, 1.5 m,
then +10 deg at 1.5 m), cut to DURATION. Both FMUs get the demo platform through the start
values `cargo xtask start-values` prints (here from START_DIR, written by the Rust test with
the same function): its shared pump, the selector an Int32 from controller to vehicle. The
master is Gauss-Seidel at the controller's period (0.05 s, vbs simulate's control rate): at
each communication point the vehicle's outputs (depth, pitch, q, fore.current, aft.current)
go to the controller's inputs of the same names, the controller's command (fore.voltage,
fore.vent_ratio, aft.voltage, aft.vent_ratio, selector) to the vehicle's inputs of the same
names, then both step. Depth within 1e-4 m and pitch within 0.01 deg of `vbs simulate` at
every point (issue 23's numbers), FMI 2.0 and FMI 3.0 alike; the FMI 3.0 loop equals the FMI
2.0 one to 1e-9.

usage: check_controller.py FMU_DIR VBS_BINARY WORK_DIR START_DIR
"""
import csv
import json
import math
import os
import subprocess
import sys
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

fmu_dir, vbs, work, start_dir = sys.argv[1:5]
os.makedirs(work, exist_ok=True)
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
DURATION = float(os.environ.get("VBS_HOLD_DURATION", "600"))
DT = 0.05
failures = []

# data/hold_pool.toml's setpoints (its first DURATION seconds: vbs simulate refuses a
# --duration that cuts setpoints off, so the scenario is written with those that fall in it).
SETPOINTS = [(0.0, 1.0, 0.0), (150.0, 2.0, 0.0), (300.0, 1.5, 0.0), (450.0, 1.5, 10.0)]
with open(os.path.join(root, "data", "hold_pool.toml")) as fh:
    pool = fh.read()
for t, z, th in SETPOINTS:
    assert f"t_s = {t:<6}".replace(" ", "") in pool.replace(" ", "") and f"depth_m = {z}" in pool, \
        f"data/hold_pool.toml no longer has the setpoint ({t}, {z}, {th}) this test mirrors"
scenario = os.path.join(work, "hold.toml")
with open(scenario, "w") as fh:
    fh.write(f'params = "{os.path.join(os.path.abspath(root), "data", "demo_platform.toml")}"\n'
             f'initial_depth = "float"\nduration = {DURATION}\nsetpoints = [\n' +
             "".join(f"  {{ t_s = {t}, depth_m = {z}, pitch_deg = {th} }},\n" for t, z, th in SETPOINTS
                     if t < DURATION) + "]\n")

# vbs simulate's closed loop of the same scenario, sampled at the control period.
ref_csv = os.path.join(work, "hold.csv")
report = json.loads(subprocess.run(
    [vbs, "simulate", "--scenario", scenario, "--output-interval", str(DT), "--out", ref_csv, "--quiet",
     "--json"], check=True, capture_output=True, text=True).stdout)
with open(ref_csv) as fh:
    ref = {round(float(r["t_s"]) / DT): (float(r["depth_m"]), float(r["pitch_deg"]))
           for r in csv.DictReader(fh)}


def setpoint(t):
    sp = SETPOINTS[0]
    for s in SETPOINTS:
        if s[0] <= t:
            sp = s
    return sp[1], math.radians(sp[2])


def load(name, version):
    path = os.path.join(fmu_dir, "fmi3" if version == 3 else "", name + ".fmu")
    md = read_model_description(path)
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    types = {v.name: v.type for v in md.modelVariables}
    cls = FMU3Slave if version == 3 else FMU2Slave
    fmu = cls(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=name, instanceName=name)
    return fmu, vrs, types


def setter(fmu, version, ty):
    if version == 3:
        return {"Float64": fmu.setFloat64, "Int32": fmu.setInt32, "Boolean": fmu.setBoolean}[ty]
    return {"Real": fmu.setReal, "Integer": fmu.setInteger, "Boolean": fmu.setBoolean}[ty]


def getter(fmu, version, ty):
    if version == 3:
        return {"Float64": fmu.getFloat64, "Int32": fmu.getInt32, "Boolean": fmu.getBoolean}[ty]
    return {"Real": fmu.getReal, "Integer": fmu.getInteger, "Boolean": fmu.getBoolean}[ty]


def start(name, version, values):
    fmu, vrs, types = load(name, version)
    fmu.instantiate()
    if version == 3:
        fmu.enterInitializationMode(startTime=0.0)
    else:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    for k, x in values.items():
        setter(fmu, version, types[k])([vrs[k]], [x])
    fmu.exitInitializationMode()
    return fmu, vrs, types


def loop(version):
    with open(os.path.join(start_dir, "VbsVehicle.json")) as fh:
        vehicle_start = json.load(fh)
    with open(os.path.join(start_dir, "VbsController.json")) as fh:
        controller_start = json.load(fh)
    vehicle_start["initial_floating"] = True
    veh, vv, vt = start("VbsVehicle", version, vehicle_start)
    ctl, cv, ct = start("VbsController", version, controller_start)
    measured = ["depth", "pitch", "q", "fore.current", "aft.current"]
    command = ["fore.voltage", "fore.vent_ratio", "aft.voltage", "aft.vent_ratio"]
    get_real = getter(veh, version, vt["depth"])
    set_ctl = setter(ctl, version, ct["depth"])
    get_cmd = getter(ctl, version, ct["fore.voltage"])
    get_sel = getter(ctl, version, ct["selector"])
    set_veh = setter(veh, version, vt["fore.voltage"])
    set_sel = setter(veh, version, vt["selector"])
    step = (lambda f, t: f.doStep(t, DT)) if version == 3 else (lambda f, t: f.doStep(t, DT))
    rows = []
    n = round(DURATION / DT)
    selectors = set()
    for k in range(n + 1):
        t = k * DT
        y = get_real([vv[m] for m in measured])
        z_sp, th_sp = setpoint(t)
        set_ctl([cv[m] for m in measured] + [cv["depth_setpoint"], cv["pitch_setpoint"]], y + [z_sp, th_sp])
        u = get_cmd([cv[c] for c in command])
        sel = get_sel([cv["selector"]])
        selectors.add(sel[0])
        set_veh([vv[c] for c in command], u)
        set_sel([vv["selector"]], sel)
        rows.append((t, y[0], math.degrees(y[1])))
        if k == n:
            break
        step(ctl, t)
        step(veh, t)
    energy = getter(veh, version, vt["fore.energy"])([vv["fore.energy"], vv["aft.energy"]])
    for f in (veh, ctl):
        f.terminate()
        f.freeInstance()
    return rows, selectors, sum(energy)


results = {}
for version in (2, 3):
    t0 = time.perf_counter()
    rows, selectors, energy = loop(version)
    wall = time.perf_counter() - t0
    results[version] = rows
    worst_z = worst_th = 0.0
    for t, z, th in rows:
        key = round(t / DT)
        if key not in ref:
            failures.append(f"FMI {version}: no vbs simulate row at t = {t}")
            break
        zr, thr = ref[key]
        worst_z, worst_th = max(worst_z, abs(z - zr)), max(worst_th, abs(th - thr))
    print(f"FMI {version}.0: VbsController + VbsVehicle, {DURATION:g} s of data/hold_pool.toml at {DT} s steps "
          f"({len(rows)} points, {wall:.1f} s wall): worst |dZ| = {worst_z:.2e} m, |dtheta| = {worst_th:.2e} deg "
          f"against vbs simulate; selector took {sorted(selectors)}; pump energy {energy:.3f} J "
          f"(vbs simulate {report['energy_j']:.3f} J)")
    if worst_z > 1e-4 or worst_th > 0.01:
        failures.append(f"FMI {version}: the FMU loop differs from vbs simulate: |dZ| {worst_z:e} m, |dtheta| {worst_th:e} deg")
    if selectors != {0, 1}:
        failures.append(f"FMI {version}: the shared pump's selector should have fed both tanks: {selectors}")
    if abs(energy - report["energy_j"]) > 1e-3 * max(1.0, report["energy_j"]):
        failures.append(f"FMI {version}: pump energy {energy} J against vbs simulate's {report['energy_j']} J")
d = max(max(abs(a[1] - b[1]), abs(a[2] - b[2])) for a, b in zip(results[2], results[3]))
print(f"FMI 3.0 loop against the FMI 2.0 one: worst difference {d:.1e}")
if d > 1e-9:
    failures.append(f"the FMI 3.0 loop differs from the FMI 2.0 one by {d:e}")
# The hold itself: the vehicle reached each setpoint it had time for.
final_z = results[2][-1][1]
if abs(final_z - setpoint(DURATION)[0]) > 0.05:
    failures.append(f"the vehicle did not hold its last setpoint: {final_z} m")

if failures:
    print("FAILURES:\n" + "\n".join(failures))
    sys.exit(1)
print("controller FMU: all checks passed")
