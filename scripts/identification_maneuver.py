#!/usr/bin/env python3
"""Writes the identification maneuver of the pool prototype in both of its forms from one list:
data/identification_plan.toml (a `vbs-bridge record --script` plan of servo outputs) and
data/identification_scenario.toml (the same timed inputs as a `vbs simulate` scenario), so the
two never drift apart. Run it after changing ACTIONS:

    python3 scripts/identification_maneuver.py

The maneuver (60 s, data/demo_platform.toml's shared pump): from floating at rest at the
surface with both tanks at the params' initial fill (0.4), the pump runs steady at full
throttle while the selector switches it between the tanks every 0.5 s until the vehicle is a
little heavy (it dives from the surface at a nearly fixed pitch, as the thesis' operator flew
it); then, between about 0.5 and 2.5 m in the 3.35 m pool, pump pulses at four throttles into
either tank across the tank pressures and vent pulses at three openings on either tank, which
excite every parameter of `vbs fit`'s default free set (vent nozzle efficiency, buoyancy trim,
motor and pump constants); last, both vents open and the vehicle rises again.
"""
import os

SUPPLY_V = 11.1  # data/demo_platform.toml actuator.supply_voltage
VENT_MAX = 3e-4  # actuator.vent_ratio_max
DURATION = 60.0

# (t_s, {output: value}): pump throttle 0-1, selector 1 fore / 0 aft, vent openings 0-1.
# The dive from the surface: full throttle, the selector switched every 0.5 s, until a little
# heavy (12.5 s for the pool vehicle of data/virtual_pool_vehicle.sets; a vehicle that pumps
# less needs longer). It must leave the surface decisively: stopped at 12.2 s, as this plan
# first did, the correlation of buoyancy and pump displacement in the fit went from 0.95 to
# 0.99 for a stop 20 ms earlier (a recorder's command latency), the vehicle lingering near
# neutral at the surface and the dive's timing, and so the fit, hanging on the last drop of
# water; stopped at 12.5 s it is 0.93-0.94 for any stop within 0.1 s of that.
PUMP_STOP = 12.5
ACTIONS = [(1.0, {"selector": 1.0, "pump": 1.0})]
t, fore = 1.5, False
while t < PUMP_STOP - 0.05:
    ACTIONS.append((round(t, 2), {"selector": 1.0 if fore else 0.0}))
    fore = not fore
    t += 0.5
# Then pump pulses (throttles 0.4-1.0) alternating with vent pulses (openings 0.5-1.0) that
# take the water out again, on either tank; last, both vents open and it rises.
ACTIONS += [
    (PUMP_STOP, {"pump": 0.0}),
    (18.0, {"vent_fore": 1.0}),
    (19.4, {"vent_fore": 0.0}),
    (20.0, {"selector": 1.0, "pump": 0.6}),
    (21.5, {"pump": 0.0}),
    (23.0, {"vent_aft": 0.5}),
    (25.8, {"vent_aft": 0.0}),
    (26.0, {"selector": 0.0, "pump": 0.8}),
    (27.2, {"pump": 0.0}),
    (29.0, {"vent_fore": 0.5}),
    (31.8, {"vent_fore": 0.0}),
    (32.0, {"selector": 1.0, "pump": 0.4}),
    (34.0, {"pump": 0.0}),
    (35.5, {"vent_aft": 0.7}),
    (37.6, {"vent_aft": 0.0}),
    (38.5, {"selector": 0.0, "pump": 1.0}),
    (39.3, {"pump": 0.0}),
    (40.5, {"vent_fore": 0.7}),
    (42.6, {"vent_fore": 0.0}),
    (43.0, {"selector": 1.0, "pump": 0.8}),
    (44.0, {"pump": 0.0}),
    (44.5, {"vent_fore": 1.0, "vent_aft": 1.0}),
    (52.5, {"vent_fore": 0.0, "vent_aft": 0.0}),
]

HEADER = """# The identification maneuver of the pool prototype (data/demo_platform.toml), {form}.
# Written by scripts/identification_maneuver.py (edit ACTIONS there, not this file); the same
# maneuver as {other}.
# 60 s from floating at rest at the surface with both tanks at the params' initial fill: the
# pump at full throttle switched between the tanks every 0.5 s until the vehicle dives from the
# surface at a nearly fixed pitch; pump pulses at four throttles into either tank and vent
# pulses at three openings on either tank between about 0.5 and 2.5 m in the 3.35 m pool;
# both vents open at the end, and it rises towards the surface again. It excites every parameter of `vbs fit`'s
# default free set (vent nozzle efficiency, buoyancy trim, motor and pump constants).
"""


def fmt(x):
    return repr(round(x, 12))


def plan():
    out = [HEADER.format(form="as a bridge plan (`vbs-bridge record --script`)",
                         other="identification_scenario.toml (for `vbs simulate`)")]
    for t, change in ACTIONS:
        for output in ["selector", "pump", "vent_fore", "vent_aft"]:
            if output in change:
                out.append(f"[[command]]\nt_s = {fmt(t)}\noutput = \"{output}\"\nvalue = {fmt(change[output])}\n")
    return "\n".join(out)


def scenario():
    out = [HEADER.format(form="as a scenario (`vbs simulate --params data/demo_platform.toml --scenario`)",
                         other="identification_plan.toml (for the bridge)"),
           "# Throttle x gives x * supply_voltage (11.1 V) on the selected tank; a vent opening x gives a\n"
           "# vent ratio x * vent_ratio_max (3e-4).",
           'initial_depth = "float"',
           f"duration = {fmt(DURATION)}",
           'pump = { voltage = 0.0, tank = "aft" }',
           "fore = { vent_ratio = 0.0 }",
           "aft = { vent_ratio = 0.0 }",
           ""]
    state = {"selector": 0.0, "pump": 0.0}
    for t, change in ACTIONS:
        out.append(f"[[step]]\nt_s = {fmt(t)}")
        if "selector" in change or "pump" in change:
            state.update({k: change[k] for k in ("selector", "pump") if k in change})
            tank = "fore" if state["selector"] >= 0.5 else "aft"
            out.append(f"pump = {{ voltage = {fmt(state['pump'] * SUPPLY_V)}, tank = \"{tank}\" }}")
        for side in ("fore", "aft"):
            if f"vent_{side}" in change:
                out.append(f"{side} = {{ vent_ratio = {fmt(change[f'vent_{side}'] * VENT_MAX)} }}")
        out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data")
    for name, text in [("identification_plan.toml", plan()), ("identification_scenario.toml", scenario())]:
        with open(os.path.join(data, name), "w") as f:
            f.write(text)
        print(os.path.normpath(os.path.join(data, name)))
