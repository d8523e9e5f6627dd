#!/usr/bin/env bash
# The pool path soaked: N identification runs (default 20) recorded from the virtual prototype
# with varied seeds, --speed 1-8, both starts (floating, at rest at 1 m) and three kinds of
# vehicle (the params file, data/virtual_pool_vehicle.sets, a vehicle drawn 5-20 % off), each
# fitted with `vbs fit`'s defaults. Prints a table; exits 1 if any run did not fit within 3 % of
# the vehicle's values. Options after N go to scripts/soak.py (--jobs, --speeds, --seed0,
# --only, --tolerance, --out DIR to keep the files, --json).
#   ./scripts/soak.sh            # 20 runs
#   ./scripts/soak.sh 50 --out out/soak
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet -p vbs-cli -p vbs-bridge
python=$(./scripts/python-env.sh)
exec "$python" scripts/soak.py "$@"
