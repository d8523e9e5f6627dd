#!/usr/bin/env bash
# The main job, end to end on the built-in defaults, as the pool team and the simulation
# engineers would chain it:
#   1. the virtual prototype (`vbs-bridge sim-vehicle`) on a pseudo-terminal — a pool vehicle
#      whose nozzle, trim and motor differ from data/demo_platform.toml by 5-20 %
#      (data/virtual_pool_vehicle.sets);
#   2. `vbs-bridge record` runs the identification plan (data/identification_plan.toml, 60 s)
#      against it and logs everything to out/demo/pool.mcap;
#   3. `vbs fit` identifies the parameters from that log (values, 95 % intervals, plots);
#   4. VbsActuator.fmu runs in fmpy with the identified values (scripts/demo_fmu.py);
#   5. `vbs figures` draws the thesis' figures.
# The virtual prototype runs 10x real time (--speed 10), so the whole chain takes well under
# two minutes once built. Sets up its own Python venv (fmpy) on first use.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/demo}
mkdir -p "$out"
echo "== building (release), packing the FMUs" >&2
cargo build --release --quiet -p vbs-cli -p vbs-bridge
cargo xtask fmu >/dev/null
python=$(./scripts/python-env.sh)
vbs=./target/release/vbs
bridge=./target/release/vbs-bridge
t0=$(date +%s)

# The pool vehicle's true values (data/virtual_pool_vehicle.sets), as --set overrides.
truth=()
while IFS= read -r line; do
  case "$line" in ''|'#'*) ;; *) truth+=(--set "$line") ;; esac
done < data/virtual_pool_vehicle.sets
echo "== 1. virtual prototype on a pty (10x real time, seed 1)" >&2
"$bridge" sim-vehicle --pty --quiet --speed 10 --seed 1 "${truth[@]}" > "$out/sim-vehicle.out" &
sim=$!
trap 'kill $sim 2>/dev/null || true' EXIT
for _ in $(seq 50); do [ -s "$out/sim-vehicle.out" ] && break; sleep 0.1; done
pty=$(head -1 "$out/sim-vehicle.out")
echo "   $pty" >&2

echo "== 2. record the identification plan (60 s of vehicle time)" >&2
"$bridge" record --port "$pty" --speed 10 --duration 61 --script data/identification_plan.toml \
  --out "$out/pool.mcap" --quiet > "$out/record.json"
kill $sim 2>/dev/null || true
"$python" -c "import json,sys; r=json.load(open(sys.argv[1])); print('   %d frames, %d/%d commands acked, %d CRC errors -> %s' % (r['frames'], r['commands']['acked'], r['commands']['total'], r['crc_errors'], r['out']))" "$out/record.json" >&2

echo "== 3. identify the parameters from the log" >&2
"$vbs" fit "$out/pool.mcap" --plot "$out/pool_fit.png" --json --quiet > "$out/fit.json"
"$python" - "$out/fit.json" "${truth[@]}" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
truth = dict(a.split("=") for a in sys.argv[2:] if a != "--set")
print(f"   {'parameter':34} {'file':>11} {'fitted':>11} {'95 % interval':>27} {'true':>11}")
for k, e in r["parameters"].items():
    lo, hi = e["ci95"] if e["ci95"] else (float("nan"), float("nan"))
    print(f"   {k:34} {e['initial']:11.5g} {e['value']:11.5g}   [{lo:11.5g}, {hi:11.5g}] {float(truth[k]):11.5g}")
print(f"   rmse: depth {r['rmse']['depth_m']*1e3:.2f} mm, pitch {r['rmse']['pitch_rad']*1e3:.2f} mrad, current {r['rmse']['current_a']*1e3:.1f} mA;"
      f" {r['iterations']} iterations, {r['simulations']} simulations; plot {r['residual_plot']}")
for w in r["warnings"]:
    print("   warning:", w)
PY

echo "== 4. the identified actuator as an FMU in fmpy" >&2
"$python" scripts/demo_fmu.py target/fmu/VbsActuator.fmu data/demo_platform.toml "$out/fit.json" "$out" | sed 's/^/   /' >&2

echo "== 5. the thesis' figures" >&2
"$vbs" figures --out "$out/figures" --quiet >/dev/null
echo "   $(ls "$out/figures"/*.png | wc -l) figures (PNG, SVG, CSV each) in $out/figures" >&2
echo "== done in $(( $(date +%s) - t0 )) s after the build; everything is in $out" >&2
