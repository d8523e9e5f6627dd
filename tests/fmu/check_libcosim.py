"""libcosimpy (the Open Simulation Platform's libcosim) drives the FMUs (run by
fmu/tests/python.rs): integer-nanosecond steps, values set before SetupExperiment, no stop
time.

1. VbsVehicle alone, maneuver 2 (fore pump 12 V from t = 0), agrees with `vbs simulate` at
   60 s to 1e-6 relative in depth and pitch.
2. The coupled system 2 x VbsActuator + VbsHull, connected through their variables
   (hull tank depths -> actuator depth inputs; actuator water masses -> hull inputs),
   converges to the monolithic VbsVehicle as the macro step shrinks: the error at 100, 10
   and 1 ms falls about linearly (each tenfold smaller step at least fivefold smaller error).
3. VbsController wired to VbsVehicle by name (the demo platform, from floating, the first
   segment of data/hold_pool.toml: 1.0 m level), at the controller's period: libcosim's fixed
   step algorithm hands each output on after the step (Jacobi), so the command reaches the
   vehicle one period (50 ms) late, which `vbs simulate`'s loop has not (fmpy's Gauss-Seidel
   master reproduces that one: check_controller.py). The hold still meets issue 23's first
   segment: settled within +-5 cm in 90 s, RMS depth error after settling <= 2 cm.

usage: check_libcosim.py FMU_DIR VBS_BINARY WORK_DIR START_DIR
"""
import json
import math
import os
import subprocess
import sys

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

fmu_dir, vbs, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
failures = []
NS = 1_000_000_000


def refs(execution, slave):
    return {v.name.decode(): v.reference for v in execution.slave_variables(slave)}


def run_vehicle(step_ns, duration, voltage):
    ex = CosimExecution.from_step_size(step_ns)
    s = ex.add_local_slave(CosimLocalSlave(os.path.join(fmu_dir, "VbsVehicle.fmu"), "vehicle"))
    r = refs(ex, s)
    ex.real_initial_value(s, r["fore.voltage"], voltage)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    ok = ex.simulate_until(int(duration * NS))
    if not ok:
        failures.append(f"VbsVehicle at {step_ns} ns did not run")
    return obs.last_real_values(s, [r["depth"], r["pitch"], r["fore.water_mass"]])


def run_coupled(step_ns, duration, voltage):
    ex = CosimExecution.from_step_size(step_ns)
    fore = ex.add_local_slave(CosimLocalSlave(os.path.join(fmu_dir, "VbsActuator.fmu"), "fore"))
    aft = ex.add_local_slave(CosimLocalSlave(os.path.join(fmu_dir, "VbsActuator.fmu"), "aft"))
    hull = ex.add_local_slave(CosimLocalSlave(os.path.join(fmu_dir, "VbsHull.fmu"), "hull"))
    ra, rh = refs(ex, fore), refs(ex, hull)
    for side, slave in (("fore", fore), ("aft", aft)):
        ex.connect_real_variables(hull, rh[f"{side}.depth"], slave, ra["depth"])
        ex.connect_real_variables(slave, ra["water_mass"], hull, rh[f"{side}.water_mass"])
    ex.real_initial_value(fore, ra["voltage"], voltage)
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    ok = ex.simulate_until(int(duration * NS))
    if not ok:
        failures.append(f"coupled system at {step_ns} ns did not run")
    return obs.last_real_values(hull, [rh["depth"], rh["pitch"]])


# 1. VbsVehicle alone against vbs simulate.
scenario = os.path.join(work, "pitch_depth.toml")
with open(scenario, "w") as fh:
    fh.write("initial_depth = 5.0\nduration = 60.0\nfore = { voltage = 12.0 }\n")
ref = json.loads(subprocess.run([vbs, "simulate", "--scenario", scenario, "--quiet", "--json"], check=True,
                                capture_output=True, text=True).stdout)["final"]
z, th, _ = run_vehicle(10_000_000, 60.0, 12.0)
dz, dth = abs(z - ref["depth_m"]), abs(math.degrees(th) - ref["pitch_deg"])
print(f"VbsVehicle in libcosim, 10 ms steps, 60 s: depth {z:.9f} m (vbs simulate {ref['depth_m']:.9f}), "
      f"pitch {math.degrees(th):.7f} deg (vbs simulate {ref['pitch_deg']:.7f})")
if dz > max(1e-6 * abs(ref["depth_m"]), 1e-6) or dth > max(1e-6 * abs(ref["pitch_deg"]), 1e-5):
    failures.append(f"VbsVehicle in libcosim differs from vbs simulate: dZ {dz:e} m, dtheta {dth:e} deg")

# 2. Convergence of the coupled system to the monolithic vehicle.
DURATION = 20.0
mono = run_vehicle(1_000_000, DURATION, 12.0)
errors = []
for step_ms in (100, 10, 1):
    cz, cth = run_coupled(step_ms * 1_000_000, DURATION, 12.0)
    e = max(abs(cz - mono[0]), abs(cth - mono[1]))
    errors.append(e)
    print(f"coupled 2 x VbsActuator + VbsHull, macro step {step_ms:>3} ms: depth {cz:.9f} m, pitch {cth:.9f} rad, "
          f"error against VbsVehicle {e:.3e}")
for (a, b), label in zip(zip(errors, errors[1:]), ["100 -> 10 ms", "10 -> 1 ms"]):
    if not b < a / 5:
        failures.append(f"coupling error does not fall about linearly ({label}: {a:.3e} -> {b:.3e})")

# 3. The closed loop: VbsController and VbsVehicle connected by name.
start_dir = sys.argv[4]
ex = CosimExecution.from_step_size(50_000_000)
veh = ex.add_local_slave(CosimLocalSlave(os.path.join(fmu_dir, "VbsVehicle.fmu"), "vehicle"))
ctl = ex.add_local_slave(CosimLocalSlave(os.path.join(fmu_dir, "VbsController.fmu"), "controller"))
rv, rc = refs(ex, veh), refs(ex, ctl)
for slave, r, name, extra in ((veh, rv, "VbsVehicle", {"initial_floating": True}),
                              (ctl, rc, "VbsController", {"depth_setpoint": 1.0})):
    with open(os.path.join(start_dir, name + ".json")) as fh:
        values = json.load(fh)
    values.update(extra)
    for k, x in values.items():
        if isinstance(x, bool):
            ex.boolean_initial_value(slave, r[k], x)
        else:
            ex.real_initial_value(slave, r[k], float(x))
for m in ["depth", "pitch", "q", "fore.current", "aft.current"]:
    ex.connect_real_variables(veh, rv[m], ctl, rc[m])
for m in ["fore.voltage", "fore.vent_ratio", "aft.voltage", "aft.vent_ratio"]:
    ex.connect_real_variables(ctl, rc[m], veh, rv[m])
# libcosimpy 0.0.6's connect_integer_variables calls a wrapper it does not define
# (AttributeError); the wrapper it does define is called directly.
connect_int = getattr(ex, "_CosimExecution__connect_int_variables")
if connect_int(getattr(ex, "_CosimExecution__ptr"), ctl, rc["selector"], veh, rv["selector"]) != 0:
    failures.append("libcosim could not connect the selector (Integer)")
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
depths = []
for k in range(1, 301):
    ex.simulate_until(k * NS // 2)
    depths.append((k / 2, obs.last_real_values(veh, [rv["depth"]])[0]))
outside = [t for t, z in depths if abs(z - 1.0) > 0.05]
settled = max(outside, default=0.0)
after = [z for t, z in depths if t > settled]
rms = math.sqrt(sum((z - 1.0) ** 2 for z in after) / len(after)) if after else float("inf")
print(f"VbsController + VbsVehicle in libcosim (50 ms Jacobi steps), 1.0 m from floating: settled within "
      f"5 cm at {settled:.1f} s, RMS {rms * 100:.2f} cm after, depth at 150 s {depths[-1][1]:.4f} m")
if settled > 90.0 or rms > 0.02:
    failures.append(f"the closed loop in libcosim did not hold 1.0 m: settled at {settled} s, RMS {rms} m")

if failures:
    print("FAILURES:\n" + "\n".join(failures))
    sys.exit(1)
print("libcosim: all checks passed")
