#!/usr/bin/env bash
# Long benchmarks, kept out of the test command. Prints:
#  - criterion: a fill from empty to stall at rtol 1e-8 (model/benches/actuator.rs), the
#    vehicle maneuvers, an FMU doStep; a 3-parameter fit of a 60 s log (fit/benches/fit.rs);
#    the bridge's decode+MCAP throughput;
#  - the wall time of every `vbs analyze` call and of `vbs figures`, median of N runs of the
#    whole process (start-up included), measured with `date +%s%N` around each run.
# Numbers on shared machines are noisy: compare medians within one run of this script.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${N:-21}
cargo build --release -p vbs-cli >/dev/null 2>&1
cargo bench -p vbs-model --bench actuator -- --noplot 2>/dev/null | grep -E "^fill|time:"
cargo bench -p vbs-model --bench maneuvers -- --noplot 2>&1 | grep -E "steps,|^maneuver|time:"
cargo xtask fmu >/dev/null
cargo bench -p vbs-fmu --bench dostep 2>/dev/null | tail -3
cargo bench -p vbs-fit --bench fit 2>/dev/null | grep -A3 "^3-parameter"
cargo bench -p vbs-bridge --bench record 2>/dev/null | grep -E "msg/s|messages" | tail -2 || true
"$(./scripts/python-env.sh)" tests/fmu/bench_fmpy.py target/fmu
vbs=./target/release/vbs
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
median_ms() {
  local times=()
  for _ in $(seq "$N"); do
    local t0 t1; t0=$(date +%s%N); "$@" >/dev/null 2>&1; t1=$(date +%s%N)
    times+=($(( (t1 - t0) / 1000 )))
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {printf "%.1f", a[int((NR+1)/2)]/1000}'
}
printf '\n%-70s %s\n' "command (median of $N runs, whole process)" "wall ms"
while IFS= read -r cmd; do
  # shellcheck disable=SC2086
  printf '%-70s %s\n' "vbs $cmd" "$(median_ms $vbs $cmd)"
done <<EOF2
analyze fill-limit --json
analyze force --depth-limit 30 --pressure-limit 9e5 --json
analyze vent-time --vent-ratio 1e-4 --json
analyze efficiency --json
analyze cabs --depth 30 --fill 0.8 --cabs-pressure 350e5 --json
analyze size --neutral-volume 2e-4 --tank-volume 2.5e-4 --json
figures --out $tmp/figures --quiet
EOF2
