"""The FMI 3.0 FMUs under fmpy (issue 26; run by fmu/tests/python.rs).

1. `fmpy validate` finds no problem in any FMI 3.0 FMU.
2. Each FMI 3.0 FMU through fmpy's simulate_fmu gives the outputs of its FMI 2.0 twin, the
   same inputs and start values, to 1e-9 (relative, floor 1e-9): the same model code behind
   both shims.
3. Early return (earlyReturnAllowed, with and without Event Mode) at every event of the
   model that returns early, at `vbs simulate`'s times of the same run (to 1e-6 s, the event
   located to the solution's accuracy). The notional vehicle floating has its centre of
   buoyancy 3.5-5 cm under water (it never crosses the surface), so for the surfacing it is
   made light (the electronics 0.25 kg lighter, both tanks empty) and rises from rest at 2 m:
   the step in which its centre of buoyancy breaks the surface (and each later crossing as it
   bobs) returns early there, the depth there 0 (to 1e-6 m). In maneuver 1 (fore pump at
   18 V, aft vent open) it returns early when the aft tank empties and at the fore pump's
   stall. In Event Mode eventHandlingNeeded is set and the outputs there are the event's.
   Continued from lastSuccessfulTime to the next communication point, the run equals, bit for
   bit at every communication point, the run without early return.
4. A state serialised at 1.5 s is deserialised into a fresh instance in another process (this
   script, run again as a child), which runs on to 3 s: its outputs equal the uninterrupted
   run's bit for bit.

5. The states are the same bytes in both standards: one serialised by the FMI 2.0 VbsVehicle
   at 1.5 s restores into the FMI 3.0 one, which runs on to 3 s bit for bit as the FMI 2.0
   one does.

usage: check_fmi3.py FMU_DIR VBS_BINARY WORK_DIR START_DIR
       check_fmi3.py --child STATE_FILE OUT_FILE   (the other process of 4)
"""
import json
import os
import subprocess
import sys

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

HERE = os.path.dirname(os.path.abspath(__file__))


def fmu_path(fmu_dir, name, version):
    return os.path.join(fmu_dir, "fmi3" if version == 3 else "", name + ".fmu")


class Vehicle3:
    """VbsVehicle (FMI 3.0) driven step by step through fmpy's FMU3Slave."""

    def __init__(self, path, name, early=False, event_mode=False, start=None):
        md = read_model_description(path)
        self.vrs = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.outputs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Float64"]
        self.fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="VbsVehicle",
                             instanceName=name)
        self.event_mode = event_mode
        self.fmu.instantiate(eventModeUsed=event_mode, earlyReturnAllowed=early)
        self.fmu.enterInitializationMode(startTime=0.0)
        for k, x in (start or {}).items():
            self.set(k, x)
        self.fmu.exitInitializationMode()
        if event_mode:
            # FMI 3.0 Co-Simulation with Event Mode: initialisation ends in Event Mode.
            self.fmu.updateDiscreteStates()
            self.fmu.enterStepMode()

    def set(self, k, x):
        setter = {"Float64": self.fmu.setFloat64, "Boolean": self.fmu.setBoolean, "Int32": self.fmu.setInt32}
        setter[self.types[k]]([self.vrs[k]], [x])

    def get(self):
        return self.fmu.getFloat64([self.vrs[k] for k in self.outputs])

    def run(self, schedule, h, k0, k1, t0=None):
        """Communication points k*h for k in k0+1..k1 (inputs of `schedule`, (k, {name: value}),
        set at their point), from t0 (default k0*h). Returns ({k: outputs at k*h}, [(time of an
        early return, depth there)])."""
        rows, early = {}, []
        t = k0 * h if t0 is None else t0
        changes = dict(schedule)
        for k in range(k0 + 1, k1 + 1):
            for name, x in changes.get(k - 1, {}).items():
                self.set(name, x)
            target = k * h
            while True:
                needed, terminate, returned, last = self.fmu.doStep(t, target - t)
                if terminate:
                    raise RuntimeError(f"terminateSimulation at {t}")
                if not returned:
                    t = target
                    break
                if not (t < last < target):
                    raise RuntimeError(f"early return at {last!r} outside the step {t}..{target}")
                at_return = self.get()
                early.append((last, at_return[self.outputs.index("depth")]))
                if self.event_mode:
                    if not needed:
                        raise RuntimeError(f"early return at {last} without eventHandlingNeeded")
                    self.fmu.enterEventMode()
                    # The event's values, readable in Event Mode.
                    if self.get() != at_return:
                        raise RuntimeError(f"the outputs in Event Mode at {last} are not the event's")
                    self.fmu.updateDiscreteStates()
                    self.fmu.enterStepMode()
                t = last
            rows[k] = self.get()
        return rows, early


def child(state_file, out_file):
    """The other process: a fresh instance, the state deserialised, on from 1.5 s to 3 s."""
    with open(state_file + ".json") as fh:
        spec = json.load(fh)
    v = Vehicle3(spec["path"], "child", start=spec["start"])
    with open(state_file, "rb") as fh:
        state = v.fmu.deserializeFMUState(fh.read())
    v.fmu.setFMUState(state)
    rows, _ = v.run([(int(k), c) for k, c in spec["schedule"]], spec["h"], spec["k0"], spec["k1"])
    with open(out_file, "w") as fh:
        json.dump({str(k): [float(x).hex() for x in r] for k, r in rows.items()}, fh)


if len(sys.argv) == 4 and sys.argv[1] == "--child":
    child(sys.argv[2], sys.argv[3])
    sys.exit(0)

fmu_dir, vbs, work = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
failures = []
NAMES = ["VbsActuator", "VbsHull", "VbsVehicle", "VbsController"]

# 1. fmpy validate.
for name in NAMES:
    problems = validate_fmu(fmu_path(fmu_dir, name, 3))
    if problems:
        failures.append(f"fmpy validate fmi3/{name}: {problems}")
    else:
        print(f"fmpy validate fmi3/{name}: no problems")

# 2. Each FMI 3.0 FMU against its FMI 2.0 twin under simulate_fmu: 20 s at 0.05 s, inputs as
# step changes.
TWIN_INPUTS = {
    "VbsActuator": {"voltage": [(0.0, 18.0), (12.0, 0.0)], "vent_ratio": [(0.0, 0.0), (14.0, 7.8e-5)],
                    "depth": [(0.0, 1.0)]},
    "VbsHull": {"fore.water_mass": [(0.0, 0.1), (5.0, 0.12)], "aft.water_mass": [(0.0, 0.1), (9.0, 0.08)]},
    "VbsVehicle": {"fore.voltage": [(0.0, 18.0)], "aft.vent_ratio": [(0.0, 7.8e-5)],
                   "aft.voltage": [(0.0, 0.0), (10.0, 12.0)], "fore.vent_ratio": [(0.0, 0.0)]},
    "VbsController": {"depth": [(0.0, 1.0), (6.0, 1.2)], "pitch": [(0.0, 0.0), (4.0, 0.02)],
                      "q": [(0.0, 0.0)], "fore.current": [(0.0, 0.0)], "aft.current": [(0.0, 0.0)],
                      "depth_setpoint": [(0.0, 1.0), (2.0, 1.5)], "pitch_setpoint": [(0.0, 0.0)]},
}
TWIN_END = 20.0


def signal(inputs):
    names = sorted(inputs)
    times = sorted({t for n in names for t, _ in inputs[n]} | {TWIN_END})
    value = lambda n, t: [x for s, x in inputs[n] if s <= t][-1]
    rows = []
    for t in times:
        if t > 0.0:
            rows.append(tuple([t] + [value(n, t - 1e-12) for n in names]))
        rows.append(tuple([t] + [value(n, t) for n in names]))
    return np.array(rows, dtype=[("time", np.float64)] + [(n, np.float64) for n in names])


for name in NAMES:
    md2 = read_model_description(fmu_path(fmu_dir, name, 2))
    outs = [v.name for v in md2.modelVariables if v.causality == "output" and v.type == "Real"]
    runs = [simulate_fmu(fmu_path(fmu_dir, name, version), stop_time=TWIN_END, output_interval=0.05,
                         input=signal(TWIN_INPUTS[name]), output=outs) for version in (2, 3)]
    if len(runs[0]) != len(runs[1]) or len(runs[0]) < 400:
        failures.append(f"{name}: {len(runs[0])} rows in FMI 2.0, {len(runs[1])} in FMI 3.0")
        continue
    worst, moved = 0.0, 0
    for o in outs:
        a, b = runs[0][o], runs[1][o]
        d = np.max(np.abs(a - b) / np.maximum(1.0, np.abs(a)))
        worst = max(worst, d)
        moved += int(np.ptp(a) > 0)
        if d > 1e-9:
            failures.append(f"{name}: {o} differs between FMI 2.0 and FMI 3.0 by {d:.2e}")
    if moved < 2:
        failures.append(f"{name}: only {moved} outputs moved in the twin run (the inputs did nothing)")
    print(f"{name}: FMI 3.0 against FMI 2.0 under simulate_fmu, {len(outs)} outputs x {len(runs[0])} rows "
          f"({moved} moving): worst relative difference {worst:.1e}")

# 3. Early return.
vehicle3 = fmu_path(fmu_dir, "VbsVehicle", 3)


def vbs_events(scenario, sets):
    path = os.path.join(work, scenario[0] + ".toml")
    with open(path, "w") as fh:
        fh.write(scenario[1])
    cmd = [vbs, "simulate", "--quiet", "--json", "--scenario", path]
    for s in sets:
        cmd += ["--set", s]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)["events"]


# Light (the electronics 0.25 kg lighter, both tanks empty) at rest at 2 m: it rises, and its
# centre of buoyancy breaks the surface (then falls back and bobs).
RISE_START = {"initial_depth": 2.0, "fore.initial_fill": 0.0, "aft.initial_fill": 0.0,
              "vehicle.electronics.mass": 0.4}
RISE = ("rise", "initial_depth = 2.0\ninitial_fill = 0.0\nduration = 12.0\n")
RISE_SETS = ["vehicle.electronics.mass=0.4"]
# Maneuver 1 (thesis Fig. 14): fore pump at 18 V, aft vent open, from rest at 5 m: the fore
# pump stalls against the tank pressure.
STALL_SCHEDULE = [(0, {"fore.voltage": 18.0, "aft.vent_ratio": 7.8e-5})]
STALL = ("stall", "initial_depth = 5.0\nduration = 40.0\nfore = { voltage = 18.0 }\naft = { vent_ratio = 7.8e-5 }\n")

RETURNING = {"surface", "stall", "empty", "pressure_limit", "voltage_cut"}
cases = [
    ("surfacing", RISE_START, [], 1.0, 12, "surface", vbs_events(RISE, RISE_SETS)),
    ("stall", {}, STALL_SCHEDULE, 1.0, 40, "stall", vbs_events(STALL, [])),
]
for label, start, schedule, h, n, kind, events in cases:
    if kind not in [e["kind"] for e in events]:
        failures.append(f"{label}: vbs simulate has no {kind} event ({events})")
        continue
    plain, none = Vehicle3(vehicle3, label, start=start).run(schedule, h, 0, n)
    if none:
        failures.append(f"{label}: early return without earlyReturnAllowed: {none}")
    # The events an FMU returns early at (fmu/src/models/model.rs, returns_early), in vbs
    # simulate's run of the same inputs.
    want = [(e["t_s"], e["kind"]) for e in events if e["kind"] in RETURNING and e["t_s"] < n * h]
    for event_mode in (False, True):
        tag = f"{label}{' (Event Mode)' if event_mode else ''}"
        rows, early = Vehicle3(vehicle3, tag, early=True, event_mode=event_mode, start=start).run(
            schedule, h, 0, n)
        got = [t for t, _ in early]
        if len(got) != len(want) or max(abs(a - b) for a, (b, _) in zip(got, want)) > 1e-6:
            failures.append(f"{tag}: early returns at {got}, vbs simulate's events at {want}")
            continue
        at = [i for i, (_, k) in enumerate(want) if k == kind][0]
        t_first, depth = early[at]
        dt = max(abs(a - b) for a, (b, _) in zip(got, want))
        print(f"{tag}: {len(early)} early returns, at vbs simulate's {', '.join(k for _, k in want)} events "
              f"(worst |dt| = {dt:.1e} s); the first {kind} at {t_first!r} s (depth there {depth:.1e} m)")
        if kind == "surface" and abs(depth) > 1e-6:
            failures.append(f"{tag}: the depth at the early return is {depth} m, not the surface")
        differ = [k for k in plain if [float(x).hex() for x in plain[k]] != [float(x).hex() for x in rows[k]]]
        if differ:
            failures.append(f"{tag}: continued after early return, the outputs differ at the points {differ}")
        else:
            print(f"{tag}: continued from each early return, all {len(rows)} communication points bit for bit "
                  f"those of the run without early return")

# 4. A state serialised at 1.5 s, restored in another process, run to 3 s.
H, K_STATE, K_END = 0.1, 15, 30
SCHEDULE = [(0, {"fore.voltage": 18.0, "aft.vent_ratio": 7.8e-5}), (20, {"aft.voltage": 12.0})]
v = Vehicle3(vehicle3, "serialise")
v.run(SCHEDULE, H, 0, K_STATE)
state_file = os.path.join(work, "state3.bin")
with open(state_file, "wb") as fh:
    fh.write(v.fmu.serializeFMUState(v.fmu.getFMUState()))
with open(state_file + ".json", "w") as fh:
    json.dump({"path": vehicle3, "start": {}, "schedule": SCHEDULE, "h": H, "k0": K_STATE, "k1": K_END}, fh)
want, _ = v.run(SCHEDULE, H, K_STATE, K_END)
out_file = os.path.join(work, "state3.out.json")
subprocess.run([sys.executable, os.path.join(HERE, "check_fmi3.py"), "--child", state_file, out_file], check=True)
with open(out_file) as fh:
    got = json.load(fh)
differ = [k for k in want if [float(x).hex() for x in want[k]] != got.get(str(k))]
if differ or len(got) != K_END - K_STATE:
    failures.append(f"state across processes: the outputs differ at the points {differ}")
else:
    print(f"state serialised at {K_STATE * H:g} s ({os.path.getsize(state_file)} bytes), restored in another "
          f"process, run to {K_END * H:g} s: {len(want[K_END])} outputs at {len(got)} points bit for bit")

# 5. The same bytes in both standards: a state serialised by the FMI 2.0 VbsVehicle at 1.5 s
# restores into the FMI 3.0 one, which runs to 3 s as the FMI 2.0 one does, bit for bit.
vehicle2 = fmu_path(fmu_dir, "VbsVehicle", 2)
md2 = read_model_description(vehicle2)
vrs2 = {x.name: x.valueReference for x in md2.modelVariables}
two = FMU2Slave(guid=md2.guid, unzipDirectory=extract(vehicle2), modelIdentifier="VbsVehicle", instanceName="two")
two.instantiate()
two.setupExperiment(startTime=0.0)
two.enterInitializationMode()
two.exitInitializationMode()
changes = dict(SCHEDULE)
for k in range(K_END):
    for name, x in changes.get(k, {}).items():
        two.setReal([vrs2[name]], [x])
    if k == K_STATE:
        bytes2 = two.serializeFMUstate(two.getFMUstate())
    two.doStep(k * H, (k + 1) * H - k * H)  # to the points Vehicle3.run steps to
outs2 = [vrs2[o] for o in v.outputs]
want2 = [float(x).hex() for x in two.getReal(outs2)]
three = Vehicle3(vehicle3, "from FMI 2.0")
three.fmu.setFMUState(three.fmu.deserializeFMUState(bytes(bytes2)))
rows3, _ = three.run(SCHEDULE, H, K_STATE, K_END)
if [float(x).hex() for x in rows3[K_END]] != want2:
    failures.append("a state of the FMI 2.0 FMU restored into the FMI 3.0 one continues differently")
else:
    print(f"a state serialised by the FMI 2.0 VbsVehicle at {K_STATE * H:g} s restored into the FMI 3.0 one: "
          f"at {K_END * H:g} s all {len(want2)} outputs bit for bit the FMI 2.0 run's")

if failures:
    print("FAILURES:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("all FMI 3.0 checks passed")
