#!/usr/bin/env bash
# Sets up and runs every test of the project (the README's test command; CI runs it).
# Installs what the tests need itself: a Python venv in .venv (tests/requirements.txt: fmpy,
# libcosimpy, pymavlink, mcap) and socat, through scripts/python-env.sh; Foxglove's MCAP reader
# for node (tests/node, npm ci), through scripts/node-env.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n== %s\n' "$*" >&2; }

step "setup: Python venv and socat; npm packages (tests/node)"
VBS_PYTHON=$(./scripts/python-env.sh)
VBS_NODE=$(./scripts/node-env.sh)
export VBS_PYTHON VBS_NODE

step "format"
cargo fmt --all --check

step "lints"
cargo clippy --workspace --all-targets --release -- -D warnings

step "FMUs: cargo xtask fmu (target/fmu/*.fmu, modelDescription/)"
cargo xtask fmu >/dev/null

step "tests"
cargo test --workspace --release

step "soak: 6 identification recordings of the virtual prototype, each fitted (scripts/soak.sh 6)"
# Three vehicles (the params file, data/virtual_pool_vehicle.sets, one drawn 5-20 % off), both
# starts (floating, at rest at 1 m), --speed 8 and 4: every run within 3 % of the vehicle's values.
"$VBS_PYTHON" scripts/soak.py 6 --speeds 8,4 --seed0 700

step "end-to-end: the main job (scripts/demo.sh) on the built-in defaults"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
./scripts/demo.sh "$out" 2>"$out/demo.log" || { cat "$out/demo.log" >&2; exit 1; }
n=$(ls "$out"/figures/*.png | wc -l)
[ "$n" -ge 10 ] || { echo "expected at least 10 figures, found $n" >&2; exit 1; }
# The identified values against the virtual prototype's truth (data/virtual_pool_vehicle.sets,
# which demo.sh gives it): within 3 %.
"$VBS_PYTHON" - "$out/fit.json" data/virtual_pool_vehicle.sets <<'PY' || { cat "$out/demo.log" >&2; exit 1; }
import json, sys
truth = {k.strip(): float(v) for k, v in (l.split("=") for l in open(sys.argv[2])
                                           if l.strip() and not l.startswith("#"))}
r = json.load(open(sys.argv[1]))
bad = [f"{k}: {r['parameters'][k]['value']} (true {t})" for k, t in truth.items()
       if abs(r["parameters"][k]["value"] / t - 1) > 0.03]
assert r["converged"] and not bad, bad or r["warnings"]
print("demo: identified within 3 % of the truth", file=sys.stderr)
PY
echo "all tests passed" >&2
