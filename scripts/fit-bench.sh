#!/usr/bin/env bash
# The joint fit's benchmark (issue 24): three 60 s identification runs of the pool vehicle
# (data/virtual_pool_vehicle.sets) with three trims, simulated by `vbs simulate`, fitted
# jointly with `vbs fit`'s defaults (the default free set, the trim per run) from the file's
# values; the baseline the fit of the first run alone, on the same machine in the same run.
# Prints each wall time (the best of N, default 3) and the ratio joint / one.
#   ./scripts/fit-bench.sh [N]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-3}
cargo build --release --quiet -p vbs-cli
vbs=target/release/vbs
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
sets=()
while IFS= read -r line; do
  case "$line" in ''|'#'*) continue ;; esac
  case "$line" in vehicle.enclosure.buoyancy=*|vehicle.enclosure.x=*) continue ;; esac
  sets+=(--set "$line")
done < data/virtual_pool_vehicle.sets
k=0
for trim in "10.45 0.335" "10.43 0.331" "10.47 0.338"; do
  set -- $trim
  "$vbs" simulate --params data/demo_platform.toml --scenario data/identification_scenario.toml \
    "${sets[@]}" --set vehicle.enclosure.buoyancy="$1" --set vehicle.enclosure.x="$2" \
    --out "$dir/run$k.mcap" --output-interval 0.05 --quiet > /dev/null
  k=$((k + 1))
done
best() { # best wall time [s] of $n runs of the command
  local b=""
  for _ in $(seq "$n"); do
    local t0 t1 t
    t0=$(date +%s.%N)
    "$@" > /dev/null
    t1=$(date +%s.%N)
    t=$(echo "$t1 - $t0" | bc)
    if [ -z "$b" ] || [ "$(echo "$t < $b" | bc)" = 1 ]; then b=$t; fi
  done
  echo "$b"
}
common=(--params data/demo_platform.toml --no-plot --json --quiet)
one=$(best "$vbs" fit "$dir/run0.mcap" "${common[@]}")
joint=$(best "$vbs" fit "$dir/run0.mcap" "$dir/run1.mcap" "$dir/run2.mcap" "${common[@]}")
"$vbs" fit "$dir/run0.mcap" "$dir/run1.mcap" "$dir/run2.mcap" "${common[@]}" \
  | python3 -c 'import json,sys; r=json.load(sys.stdin); print("joint fit: %d simulations, %d iterations, %d starts" % (r["simulations"], r["iterations"], r["starts"]))'
echo "cores: $(nproc), load average: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "one run:    ${one} s"
echo "three runs: ${joint} s (target: under 2 s)"
echo "ratio three / one: $(echo "scale=2; $joint / $one" | bc)"
