#!/usr/bin/env bash
# The main job on the built-in defaults: build, then draw every figure of the thesis this
# model makes into out/figures (PNG + SVG + CSV each) and print a few design analyses.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p vbs-cli
vbs=./target/release/vbs
out=${1:-out/figures}
"$vbs" figures --out "$out" >/dev/null
echo "== fill limit at 18 V, surface (eq. 14)"
"$vbs" analyze fill-limit --json
echo "== efficiency of a fill at the nominal voltage (eqs. 15-16)"
"$vbs" analyze efficiency --curve-points 0 --json
echo "== figures written to $out"
