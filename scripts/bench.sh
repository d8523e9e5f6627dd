#!/usr/bin/env bash
# Long benchmarks, kept out of the test command. Prints:
#  - criterion: a fill from empty to stall at rtol 1e-8 (model/benches/actuator.rs), the
#    vehicle maneuvers and the pool maneuvers that cross the surface against the same inputs
#    deep under water (model/benches/maneuvers.rs), an FMU doStep; the 3-parameter and the
#    default 6-parameter fit of a 60 s log (fit/benches/fit.rs); the bridge's decode+MCAP
#    throughput;
#  - vbs simulate against SciPy's Radau on the same equations (tests/bench/compare.py: each
#    maneuver at equal accuracy, and both at rtol 1e-8), timed side by side in this run;
#  - vbs against SUNDIALS CVODE (BDF, dense direct solver) driving the model's own right-hand
#    side, Jacobian and event functions (tests/bench/cvode: the speed bench's five runs, each at
#    equal accuracy, both tolerances chosen from one grid; the counters, the ratio, and the
#    floor of the parts each step needs against the time measured), interleaved in one process;
#  - the wall time of every `vbs analyze` call and of `vbs figures`, median of N runs of the
#    whole process (start-up included), measured with `date +%s%N` around each run.
# Numbers on shared machines are noisy: compare medians within one run of this script.
#
# BASELINE=REV (a git revision, e.g. 97cd600, the code before the speed work) also builds REV in
# a worktree of its own (target/bench-baseline, its own target directory) and runs the same
# model and FMU benchmarks there right after this build's, so that docs/performance.md's "against"
# column is a ratio of one run.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${N:-21}
if [ -n "${BASELINE:-}" ]; then
  base=target/bench-baseline
  [ -d "$base" ] || git worktree add --detach "$base" "$BASELINE" >/dev/null
  git -C "$base" checkout -q --detach "$BASELINE"
  printf '%s
' "== this build ($(git rev-parse --short HEAD)) then the baseline ($BASELINE), one after the other"
  for dir in . "$base"; do
    printf '
-- %s
' "$(git -C "$dir" rev-parse --short HEAD)"
    (cd "$dir" && cargo bench -p vbs-model --bench actuator -- --noplot 2>/dev/null | grep -E "^fill|time:")
    (cd "$dir" && cargo bench -p vbs-model --bench maneuvers -- --noplot maneuver 2>&1 | grep -E "steps,|time:")
    (cd "$dir" && cargo xtask fmu >/dev/null)
    VBS_FMU="$(cd "$dir" && pwd)/target/fmu/VbsVehicle.fmu" cargo bench -p vbs-fmu --bench dostep 2>/dev/null | tail -2
  done
  printf '
%s
' "== the rest, this build"
fi
cargo build --release -p vbs-cli -p vbs-cvode-bench >/dev/null 2>&1
cargo bench -p vbs-model --bench actuator -- --noplot 2>/dev/null | grep -E "^fill|time:"
cargo bench -p vbs-model --bench maneuvers -- --noplot 2>&1 | grep -E "steps,|^maneuver|^surface|time:"
cargo xtask fmu >/dev/null
cargo bench -p vbs-fmu --bench dostep 2>/dev/null | tail -3
cargo bench -p vbs-fit --bench fit 2>/dev/null | grep -E "fit, 60 s|^  "
cargo bench -p vbs-bridge --bench record 2>/dev/null | grep -E "^record|thrpt:" | head -2 || true
"$(./scripts/python-env.sh)" tests/fmu/bench_fmpy.py target/fmu
vbs=./target/release/vbs
printf '\n%s\n' "vbs simulate against SciPy's Radau (solve_ivp) on the same equations, this machine, this run"
"$(./scripts/python-env.sh)" tests/bench/compare.py "$vbs" "$(./scripts/python-env.sh)" --n "${N_VBS:-21}"
printf '\n%s\n' "vbs against SUNDIALS CVODE on the same right-hand side, Jacobian and event functions, this machine, this run"
./target/release/cvode-bench --n "${N_CVODE:-21}"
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

# vbs sweep: the 1000-case scenario sweep of data/sweep_bench.toml (the depth maneuver, 60 s,
# each case close to the file's) at --jobs 1 and on every core: cases per second, the speed-up
# against the core count (and the cores the sweep kept busy: its CPU time over its wall time,
# which other load on the machine does not lower as it lowers the speed-up), and the cost of a
# case at --jobs 1 against one `vbs simulate` integration of the same maneuver (its
# solver.wall_time_s, median of N runs) and against the integrations inside the sweep
# (integration_s, the sum of the cases' solver.wall_time_s).
cores=$(nproc)
printf '\n%s\n' "vbs sweep data/sweep_bench.toml (1000 cases of the depth maneuver), $cores cores"
"$(./scripts/python-env.sh)" - "$vbs" "$tmp" "$cores" "$N" <<'PY'
import json, resource, statistics, subprocess, sys, time
vbs, tmp, cores, n = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])

def sweep(jobs):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run([vbs, "sweep", "data/sweep_bench.toml", "--out", f"{tmp}/sweep{jobs}.csv",
                          "--jobs", str(jobs), "--json", "--quiet"], check=True, capture_output=True).stdout
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return json.loads(out), cpu / wall

one, busy1 = sweep(1)
many, busy = sweep(cores)
sims = [json.loads(subprocess.run([vbs, "simulate", "--scenario", "depth", "--json", "--quiet"], check=True,
                                  capture_output=True).stdout)["solver"]["wall_time_s"] for _ in range(n)]
sim = statistics.median(sims)
per_case = one["wall_time_s"] / one["cases"]
inner = one["integration_s"] / one["cases"]
speedup = many["cases_per_s"] / one["cases_per_s"]
print(f"  --jobs 1: {one['cases_per_s']:8.1f} cases/s ({one['failed']} failed; {busy1:.2f} cores busy)")
print(f"  --jobs {cores}: {many['cases_per_s']:8.1f} cases/s; speed-up {speedup:.2f} on {cores} cores "
      f"({speedup / cores * 100:.0f} % of the core count; {busy:.2f} cores busy)")
print(f"  per case at --jobs 1: {per_case * 1e3:.3f} ms; one vbs simulate integration {sim * 1e3:.3f} ms "
      f"(median of {len(sims)}): {per_case / sim:.2f}x; the sweep's own integrations {inner * 1e3:.3f} ms a case: "
      f"{per_case / inner:.2f}x")
PY
