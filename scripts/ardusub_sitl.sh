#!/usr/bin/env bash
# ArduSub SITL flying the VBS vehicle: the real firmware with `vbs-bridge sitl-physics` as its
# physics, and a pty to record from.
#
#   ARDUSUB=PATH/build/sitl/bin/ardusub scripts/ardusub_sitl.sh [sitl-physics options]
#
# (ArduSub SITL built with ../shared/tools/build_ardusub.sh.) Starts, in a fresh work folder:
#   - vbs-bridge sitl-physics on udp 127.0.0.1:9002 (+10 per SITL_INSTANCE), joining ArduSub's
#     SERIAL1 (tcp 5762) as the MAVLink component that sends the pump's current, with the
#     options given (--params, --set, --initial-depth, --initial-fill, --seed, --noise, ...);
#   - ArduSub with --model JSON, its home at sea level (the water barometer's surface:
#     --home LAT,LON,0,HDG), ArduSub's stock defaults (Tools/autotest/default_params/sub.parm),
#     data/ardusub_vbs.parm (the pool vehicle's) and data/ardusub_sitl.parm (what SITL needs);
#   - socat between ArduSub's SERIAL0 (tcp 5760) and a pseudo-terminal.
# Prints the pty's path as the first line of stdout (record from it: `vbs-bridge record --port
# PATH --out run.mcap ...`), then waits; Ctrl-C (or SIGTERM) stops everything it started.
# Environment: VBS_BRIDGE (default target/release/vbs-bridge, built if missing),
# SITL_INSTANCE (default 0: ports 5760/5762/9002), SITL_SPEEDUP (default 1; record with
# --speed the same), SITL_HOME (default -35.363261,149.165230,0,0), SITL_WORK (default a new
# temporary folder: ArduSub's eeprom, logs and the processes' output, kept at the end),
# VBS_LUA_FAILSAFE=1 (install data/vbs_gcs_failsafe.lua, the VBS's GCS failsafe, with
# SCR_ENABLE 1; default 0: ArduSub's own failsafe only, which leaves the pump running).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/.." && pwd)"
ARDUSUB="${ARDUSUB:?set ARDUSUB to ArduSub SITL (PATH/build/sitl/bin/ardusub, from ../shared/tools/build_ardusub.sh)}"
[ -x "$ARDUSUB" ] || { echo "ardusub_sitl.sh: ARDUSUB=$ARDUSUB is not an executable" >&2; exit 2; }
command -v socat >/dev/null || { echo "ardusub_sitl.sh: needs socat (apt-get install socat)" >&2; exit 2; }
AP="$(cd "$(dirname "$ARDUSUB")/../../.." && pwd)"
STOCK="$AP/Tools/autotest/default_params/sub.parm"
[ -f "$STOCK" ] || { echo "ardusub_sitl.sh: no $STOCK (ARDUSUB is not in an ArduPilot tree?)" >&2; exit 2; }
BRIDGE="${VBS_BRIDGE:-$ROOT/target/release/vbs-bridge}"
if [ ! -x "$BRIDGE" ]; then
  (cd "$ROOT" && cargo build --release -q -p vbs-bridge) >&2
fi
I="${SITL_INSTANCE:-0}"
SPEEDUP="${SITL_SPEEDUP:-1}"
HOME_AT="${SITL_HOME:--35.363261,149.165230,0,0}"
P0=$((5760 + 10 * I)); P1=$((5762 + 10 * I)); PJ=$((9002 + 10 * I))
for p in $P0 $P1; do
  if (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
    echo "ardusub_sitl.sh: tcp port $p is taken (another SITL running? give SITL_INSTANCE=1 for ports 5770/5772/9012)" >&2
    exit 2
  fi
done
WORK="${SITL_WORK:-$(mktemp -d -t vbs-ardusub-XXXXXX)}"
mkdir -p "$WORK"
DEFAULTS="$STOCK,$ROOT/data/ardusub_vbs.parm,$ROOT/data/ardusub_sitl.parm"
if [ "${VBS_LUA_FAILSAFE:-0}" = 1 ]; then
  mkdir -p "$WORK/scripts"
  cp "$ROOT/data/vbs_gcs_failsafe.lua" "$WORK/scripts/"
  printf 'SCR_ENABLE 1\n' >"$WORK/lua.parm"
  DEFAULTS="$DEFAULTS,$WORK/lua.parm"
fi
PIDS=()
stop() {
  trap - INT TERM EXIT
  # ArduSub first, while the physics still answers: SITL sees its SIGTERM between frames, and
  # blocked waiting for a physics that is gone it never would (then SIGKILL after 3 s).
  if [ "${#PIDS[@]}" -gt 1 ]; then
    kill "${PIDS[1]}" 2>/dev/null || true
    for _ in $(seq 30); do kill -0 "${PIDS[1]}" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "${PIDS[1]}" 2>/dev/null || true
  fi
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${PIDS[@]}"; do wait "$p" 2>/dev/null || true; done
}
trap stop EXIT
trap 'exit 0' INT TERM

"$BRIDGE" sitl-physics --listen "127.0.0.1:$PJ" --mavlink "127.0.0.1:$P1" "$@" \
  2> >(tee "$WORK/sitl-physics.log" >&2) &
PIDS+=($!)
sleep 0.3
kill -0 "${PIDS[0]}" 2>/dev/null || { echo "ardusub_sitl.sh: sitl-physics did not start (see above)" >&2; exit 2; }
(cd "$WORK" && exec "$ARDUSUB" --model JSON:127.0.0.1 --speedup "$SPEEDUP" --home "$HOME_AT" \
  -I "$I" --serial0 tcp:0:wait --serial1 tcp:2 \
  --defaults "$DEFAULTS" \
  >"$WORK/ardusub.log" 2>&1) &
PIDS+=($!)
# socat connects once ArduSub listens (it waits for this connection before it runs).
socat "PTY,link=$WORK/pty,rawer" "TCP:127.0.0.1:$P0,retry=200,interval=0.1" 2>"$WORK/socat.log" &
PIDS+=($!)
for _ in $(seq 300); do
  [ -e "$WORK/pty" ] && break
  kill -0 "${PIDS[1]}" 2>/dev/null || { echo "ardusub_sitl.sh: ArduSub stopped: $(tail -5 "$WORK/ardusub.log")" >&2; exit 1; }
  sleep 0.1
done
[ -e "$WORK/pty" ] || { echo "ardusub_sitl.sh: socat made no pty: $(cat "$WORK/socat.log")" >&2; exit 1; }
readlink -f "$WORK/pty"
echo "ardusub_sitl.sh: ArduSub SITL (instance $I, speedup $SPEEDUP) on $(readlink -f "$WORK/pty"), physics on udp $PJ, work folder $WORK; Ctrl-C stops" >&2
wait "${PIDS[@]}"
