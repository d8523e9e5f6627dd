"""The demo's FMU step: the pool prototype's actuator as identified, in fmpy.

Reads the fitted parameters (`vbs fit --json` output) and the params file, sets every
`[actuator]` value of VbsActuator.fmu from the file with the fitted ones over them, and runs
one fill of the fore tank at the supply voltage at 2 m, with the file's values and with the
fitted ones: how much water the identified pump moves in 1.5 s, against what the file
predicted. Writes both runs as CSV.

usage: demo_fmu.py FMU PARAMS.toml FIT.json OUT_DIR
"""
import csv
import json
import os
import sys
import tomllib

import numpy as np
from fmpy import read_model_description, simulate_fmu

fmu, params_file, fit_file, out = sys.argv[1:5]
os.makedirs(out, exist_ok=True)
with open(params_file, "rb") as f:
    params = tomllib.load(f)
with open(fit_file) as f:
    fit = json.load(f)

FMU_KEYS = {"tank_volume", "tank_area", "precharge", "pressure_limit", "initial_fill", "nominal_voltage",
            "tubing_area", "nozzle_efficiency", "vent_ratio_max", "pump_displacement",
            "volumetric_efficiency", "motor_torque_constant", "motor_speed_constant", "motor_resistance",
            "motor_inductance", "inertia", "viscous_damping"}
base = {k: v[0] for k, v in params["actuator"].items() if k in FMU_KEYS}
# The environment's values that the FMU has as parameters (rho, g, p_atm; a pool's floor is the
# vehicle's, not the actuator's).
names = {v.name for v in read_model_description(fmu).modelVariables}
base.update({k: v[0] for k, v in params["environment"].items() if k in names})
supply = params["actuator"]["supply_voltage"][0]
fitted = dict(base)
for name, e in fit["parameters"].items():
    section, _, key = name.partition(".")
    if section == "actuator" and key in FMU_KEYS:
        fitted[key] = e["value"]
# From about the neutral fill, as the pool runs start.
for p in (base, fitted):
    p["initial_fill"] = 0.8
inputs = [("time", "f8"), ("voltage", "f8"), ("vent_ratio", "f8"), ("depth", "f8")]
signals = np.array([(0.0, supply, 0.0, 2.0), (1.5, 0.0, 0.0, 2.0), (3.0, 0.0, 0.0, 2.0)], dtype=inputs)
rows = {}
for label, p in (("file", base), ("fitted", fitted)):
    r = simulate_fmu(fmu, start_values=p, input=signals, stop_time=3.0, output_interval=0.01,
                     output=["water_volume", "current", "tank_pressure", "pump_speed"])
    path = os.path.join(out, f"fmu_fill_{label}.csv")
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "water_volume_m3", "current_a", "tank_pressure_pa", "pump_speed_rad_s"])
        for row in r:
            w.writerow([f"{x:.9g}" for x in row])
    moved = (r["water_volume"][-1] - r["water_volume"][0]) * 1e6
    rows[label] = moved
    print(f"VbsActuator in fmpy, {label} parameters: {moved:.2f} ml pumped in 1.5 s at {supply} V "
          f"(peak tank pressure {r['tank_pressure'].max() / 1e5:.2f} bar) -> {path}")
print(f"the identified pump moves {100 * (rows['fitted'] / rows['file'] - 1):+.1f} % against the file's")
