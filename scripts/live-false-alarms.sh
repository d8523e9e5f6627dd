#!/usr/bin/env bash
# The live model's false-alarm rate (issue 25): N honest identification runs of the virtual
# prototype (data/identification_plan.toml, seeds 1..N, the true parameters), each recorded
# with `record --live --params data/demo_platform.toml`; counts the divergence warnings.
# Prints one JSON line: {"runs": N, "runs_with_alarms": k, "alarms": total, "vehicle_s": S}.
# Usage: scripts/live-false-alarms.sh [N=20] [SPEED=10]   (builds vbs-bridge first)
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-20}
speed=${2:-10}
cargo build --release -q -p vbs-bridge
bin=target/release/vbs-bridge
dur=$(awk -F= '/t_s/ {gsub(/ /, "", $2); t=$2} END {print t + 20}' data/identification_plan.toml)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
runs_with=0
alarms=0
for seed in $(seq 1 "$n"); do
  "$bin" sim-vehicle --pty --quiet --speed "$speed" --seed "$seed" > "$tmp/pty" &
  sim=$!
  for _ in $(seq 50); do [ -s "$tmp/pty" ] && break; sleep 0.1; done
  "$bin" record --port "$(head -1 "$tmp/pty")" --out "$tmp/run$seed.mcap" --quiet \
    --speed "$speed" --duration "$dur" --script data/identification_plan.toml \
    --params data/demo_platform.toml --live 127.0.0.1:0 > "$tmp/summary$seed.json" 2> "$tmp/err$seed" || true
  kill "$sim" 2>/dev/null || true
  wait "$sim" 2>/dev/null || true
  # The model ran: its residuals are in the log.
  grep -q '/vbs/residual' "$tmp/run$seed.mcap" || { echo "run $seed: no /vbs/residual in the log" >&2; exit 1; }
  k=$(grep -c "divergence" "$tmp/err$seed" || true)
  if [ "$k" -gt 0 ]; then
    runs_with=$((runs_with + 1))
    grep "divergence" "$tmp/err$seed" | sed "s/^/seed $seed: /" >&2
  fi
  alarms=$((alarms + k))
  echo "run $seed of $n: $k alarm(s)" >&2
done
echo "{\"runs\": $n, \"runs_with_alarms\": $runs_with, \"alarms\": $alarms, \"vehicle_s\": $dur, \"speed\": $speed}"
