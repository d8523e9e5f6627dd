#!/usr/bin/env bash
# Creates (or refreshes) the project's Python venv in .venv with tests/requirements.txt, and
# installs the Debian packages the tests need: socat (pty peers), libclang-dev (the Rust `fmi`
# importer's and `sundials-sys`'s bindings are generated at build time) and libsundials-dev
# (SUNDIALS CVODE, the yardstick of tests/bench/cvode). Idempotent; quiet when everything is
# already there. Prints the venv's python path on stdout.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv
req=tests/requirements.txt
stamp=$venv/.requirements.sha256
want=$(sha256sum "$req" | cut -d' ' -f1)
if [ ! -x "$venv/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setting up $venv (Python test dependencies)..." >&2
  python3 -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --upgrade pip >&2
  "$venv/bin/python" -m pip install --quiet -r "$req" >&2
  echo "$want" > "$stamp"
fi
missing=()
command -v socat >/dev/null 2>&1 || missing+=(socat)
ls /usr/lib/llvm-*/lib/libclang.so >/dev/null 2>&1 || missing+=(libclang-dev)
[ -f /usr/include/cvode/cvode.h ] || missing+=(libsundials-dev)
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing ${missing[*]}..." >&2
  if [ "$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi
  $SUDO apt-get update -qq >&2 && $SUDO apt-get install -y -qq "${missing[@]}" >&2
fi
echo "$PWD/$venv/bin/python"
