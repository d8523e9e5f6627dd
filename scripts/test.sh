#!/usr/bin/env bash
# Sets up and runs every test of the project (the README's test command; CI runs it).
# Installs what the tests need itself: a Python venv in .venv (tests/requirements.txt: fmpy,
# libcosimpy, pymavlink, mcap) and socat, through scripts/python-env.sh.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n== %s\n' "$*" >&2; }

step "setup: Python venv and socat"
VBS_PYTHON=$(./scripts/python-env.sh)
export VBS_PYTHON

step "format"
cargo fmt --all --check

step "lints"
cargo clippy --workspace --all-targets --release -- -D warnings

step "FMUs: cargo xtask fmu (target/fmu/*.fmu, modelDescription/)"
cargo xtask fmu >/dev/null

step "tests"
cargo test --workspace --release

step "end-to-end: vbs figures on the built-in defaults"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
./target/release/vbs figures --out "$out" --quiet >/dev/null
n=$(ls "$out"/*.png | wc -l)
[ "$n" -ge 10 ] || { echo "expected at least 10 figures, found $n" >&2; exit 1; }
echo "all tests passed" >&2
