"""fmpy sees the FMUs' limits as they are declared (docs/interfaces.md §4, run by
fmu/tests/python.rs).

1. Every declared min and max of every input and parameter is accepted by fmi2SetReal, and
   the double just beyond it is refused (fmi2Error, which fmpy raises).
2. Every start value is written with at most 15 significant digits and is the value the FMU
   reports before anything is set.
3. simulate_fmu with a vent command at the declared max (1.0, the valve beyond fully open) and
   a pump voltage beyond the supply (30 V) gives, bit for bit, the result of the fully open
   valve (vent_ratio_max, 3e-4) and of the supply's voltage (18 V, the notional vehicle's).

usage: check_limits.py FMU_DIR VBS_BINARY WORK_DIR
"""
import math
import os
import sys

from fmpy import calloc, extract, free, read_model_description, simulate_fmu
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

fmu_dir = sys.argv[1]
failures = []


def significant(text):
    """The significant digits of a number as written."""
    mantissa = text.lower().split("e")[0]
    return len("".join(c for c in mantissa if c.isdigit()).strip("0"))


# The refusals below are expected: a logger that keeps them quiet.
quiet = fmi2CallbackFunctions()
quiet.logger = fmi2CallbackLoggerTYPE(lambda *args: None)
quiet.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
quiet.freeMemory = fmi2CallbackFreeMemoryTYPE(free)


def refused(call):
    try:
        call()
    except Exception:
        return True
    return False


for name in ["VbsActuator", "VbsHull", "VbsVehicle"]:
    path = os.path.join(fmu_dir, name + ".fmu")
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier=name,
                    instanceName="limits")
    fmu.instantiate(callbacks=quiet)
    settable = [v for v in md.modelVariables if v.type == "Real" and v.causality != "output"]
    # The start values, read in Initialization Mode (fmi2GetReal is not allowed before).
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    with_start = [v for v in settable if v.start is not None]
    values = fmu.getReal([v.valueReference for v in with_start])
    for v, got in zip(with_start, values):
        if significant(v.start) > 15:
            failures.append(f"{name} {v.name}: start {v.start} has more than 15 significant digits")
        if got != float(v.start):
            failures.append(f"{name} {v.name}: starts at {got!r}, declared {v.start}")
    starts = len(with_start)
    fmu.reset()
    bounds = 0
    for v in settable:
        vr = [v.valueReference]
        for bound, away in [(v.min, -math.inf), (v.max, math.inf)]:
            if bound is None:
                continue
            bounds += 1
            x = float(bound)
            if refused(lambda: fmu.setReal(vr, [x])):
                failures.append(f"{name} {v.name} = {bound}: its declared bound is refused")
                fmu.reset()
            beyond = math.nextafter(x, away)
            if not refused(lambda: fmu.setReal(vr, [beyond])):
                failures.append(f"{name} {v.name} = {beyond!r}: beyond its declared bound {bound}, accepted")
            else:
                fmu.reset()  # an error terminates the instance; Reset restores the start values
            if v.start is not None:
                fmu.setReal(vr, [float(v.start)])
    fmu.freeInstance()
    print(f"{name}: {bounds} declared bounds accepted and the doubles beyond them refused; "
          f"{starts} start values as written")


def same(path, a, b, outputs):
    ra = simulate_fmu(path, stop_time=20.0, output_interval=0.5, start_values=a, output=outputs)
    rb = simulate_fmu(path, stop_time=20.0, output_interval=0.5, start_values=b, output=outputs)
    for o in outputs:
        if [x.hex() for x in ra[o]] != [x.hex() for x in rb[o]]:
            failures.append(f"{os.path.basename(path)} {a} vs {b}: {o} differs")
            return
    print(f"{os.path.basename(path)}: {a} runs as {b}, bit for bit ({len(ra)} rows)")


same(os.path.join(fmu_dir, "VbsActuator.fmu"), {"vent_ratio": 1.0}, {"vent_ratio": 3e-4},
     ["water_volume", "tank_pressure"])
same(os.path.join(fmu_dir, "VbsVehicle.fmu"), {"fore.voltage": 30.0, "aft.vent_ratio": 0.5},
     {"fore.voltage": 18.0, "aft.vent_ratio": 3e-4}, ["depth", "pitch", "fore.current"])

if failures:
    print("FAILURES:\n" + "\n".join(failures))
    sys.exit(1)
print("fmpy: the declared limits hold")
