#!/usr/bin/env bash
# Installs the npm packages the tests use (tests/node: Foxglove's MCAP reader @mcap/core, its
# WebSocket client @foxglove/ws-protocol over ws; pinned
# with its dependencies by tests/node/package-lock.json) with `npm ci`. Idempotent; quiet when
# they are already there (a stamp of the lockfile in node_modules). Needs node >= 20 and npm.
# Prints the node binary's path on stdout.
set -euo pipefail
cd "$(dirname "$0")/../tests/node"
command -v node >/dev/null 2>&1 || { echo "node-env.sh: node (>= 20) is not installed" >&2; exit 1; }
command -v npm >/dev/null 2>&1 || { echo "node-env.sh: npm is not installed" >&2; exit 1; }
node -e 'process.exit(Number(process.versions.node.split(".")[0]) >= 20 ? 0 : 1)' || {
  echo "node-env.sh: node $(node --version) is too old (>= 20 needed)" >&2; exit 1; }
stamp=node_modules/.vbs-lock.sha256
want=$(sha256sum package-lock.json | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "installing tests/node (npm ci: @mcap/core, @foxglove/ws-protocol, ws)..." >&2
  npm ci --no-audit --no-fund --loglevel=error >&2
  echo "$want" > "$stamp"
fi
command -v node
