#!/bin/sh
# ctest "mavlink output decoded by node-mavlink": ftimud --simulate with
# daemon.mavlink enabled, its output decoded by the npm package node-mavlink
# (an independent MAVLink implementation), then checked by check.mjs.
#   run.sh FTIMUD WORK_DIR
# node-mavlink and its runtime dependencies are vendored in vendor/node_modules
# (README.md: versions, licences, how to refresh them): no npm, no network. Needs
# Node.js; without it the test is skipped (exit 77, ctest's SKIP_RETURN_CODE) with
# a message naming what is missing.
set -u
fail() { echo "FAIL: $*" >&2; exit 1; }
skip() { echo "SKIP: $*" >&2; exit 77; }
[ $# -eq 2 ] || fail "usage: run.sh FTIMUD WORK_DIR"
ftimud=$1
work=$2
src=$(cd "$(dirname "$0")" && pwd)
vendor=$src/vendor/node_modules
# CI sets FTIMU_REQUIRE_NODE_MAVLINK=1: there a missing node fails instead of skipping.
missing() { [ -n "${FTIMU_REQUIRE_NODE_MAVLINK:-}" ] && fail "$*"; skip "$*"; }
command -v node >/dev/null 2>&1 ||
  missing "node (Node.js) is not installed (Debian 12: apt-get install nodejs, or tools/bootstrap test)"
rate=60          # Hz: not a divisor of the 200 Hz samples, so the schedule is tested
heartbeat_rate=2
sysid=42
compid=1

[ -x "$ftimud" ] || fail "no ftimud executable at $ftimud"

want=$(node -p "require('$src/package.json').dependencies['node-mavlink']")
have=$(node -p "try { require('$vendor/node-mavlink/package.json').version } catch { '' }")
[ -n "$have" ] || fail "the vendored node-mavlink is missing: no $vendor/node-mavlink/package.json (tests/node_mavlink/README.md says how to restore it)"
[ "$have" = "$want" ] || fail "the vendored node-mavlink is $have, package.json pins $want"

# The scripts run from WORK_DIR, where node finds the vendored packages through
# a link (a node_modules left there by an older npm install is replaced).
mkdir -p "$work" || fail "cannot create $work"
cp "$src"/*.mjs "$work/" || fail "cannot copy to $work"
[ -L "$work/node_modules" ] || rm -rf "$work/node_modules" "$work/package.json" "$work/package-lock.json"
ln -sfn "$vendor" "$work/node_modules" || fail "cannot link $work/node_modules to $vendor"
(cd "$work" && node --input-type=module -e "import 'node-mavlink'") ||
  fail "node $(node --version) cannot load the vendored node-mavlink from $vendor"
echo "node-mavlink $have (vendored, $vendor), node $(node --version)"

tmp=$(mktemp -d)
decoder=
daemon=
cleanup() {
  [ -n "$daemon" ] && kill "$daemon" 2>/dev/null
  [ -n "$decoder" ] && kill "$decoder" 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
show() { for f in "$@"; do echo "--- $f" >&2; tail -n 20 "$tmp/$f" >&2; done; }

start_decoder() {  # $1: capture file; sets $decoder, $mav_port, $native_port
  rm -f "$tmp/ports"
  node "$work/decode.mjs" --port-file "$tmp/ports" --timeout 30 >"$1" 2>"$1.err" &
  decoder=$!
  i=0
  while [ ! -s "$tmp/ports" ]; do
    i=$((i + 1))
    [ $i -gt 100 ] && fail "the decoder did not bind its ports in 10 s: $(cat "$1.err")"
    sleep 0.1
  done
  read -r mav_port native_port <"$tmp/ports"
}
stop_decoder() {
  kill -TERM "$decoder"
  wait "$decoder" || fail "the decoder failed: $(cat "$1.err")"
  decoder=
}

# 1. Negative control: a frame with a flipped byte must make the check fail.
start_decoder "$tmp/control.jsonl"
node "$work/inject.mjs" "$mav_port" || fail "inject.mjs failed"
sleep 0.5
stop_decoder "$tmp/control.jsonl"
if node "$work/check.mjs" "$tmp/control.jsonl" --integrity-only >"$tmp/control.out"; then
  cat "$tmp/control.out" >&2
  fail "a corrupted frame passed the check: CRC failures would go unnoticed"
fi
grep -q "CRC failures" "$tmp/control.out" || { cat "$tmp/control.out" >&2; fail "the corrupted frame was not reported as a CRC failure"; }
echo "negative control: a corrupted frame is reported ($(grep -c FAIL "$tmp/control.out") failed checks)"

# 2. The daemon on simulated IMUs for about 3 s, in each MAVLink version.
for version in 2 1; do
  start_decoder "$tmp/capture$version.jsonl"
  cat >"$tmp/ftimud.yaml" <<YAML
daemon:
  mode: duplex
  stats_period: 0
  outputs:
    - port: $native_port
  mavlink:
    enabled: true
    port: $mav_port
    rate: $rate
    heartbeat_rate: $heartbeat_rate
    sysid: $sysid
    compid: $compid
    version: $version
YAML
  "$ftimud" --config "$tmp/ftimud.yaml" --simulate >"$tmp/ftimud.log" 2>&1 &
  daemon=$!
  sleep 3
  kill -TERM "$daemon"
  wait "$daemon"
  code=$?
  daemon=
  [ $code -eq 0 ] || { show ftimud.log; fail "ftimud (MAVLink $version) exited with $code"; }
  sleep 0.2  # the last datagrams in flight
  stop_decoder "$tmp/capture$version.jsonl"
  grep -q "mavlink frames" "$tmp/ftimud.log" || { show ftimud.log; fail "ftimud's stats line has no mavlink counters"; }
  grep "ftimud stopped" "$tmp/ftimud.log"
  echo "MAVLink $version:"
  node "$work/check.mjs" "$tmp/capture$version.jsonl" --rate $rate --heartbeat-rate $heartbeat_rate \
    --sysid $sysid --compid $compid --version $version ||
    { show ftimud.log; fail "node-mavlink's view of the MAVLink $version output is wrong"; }
  head -n 2 "$tmp/capture$version.jsonl"
done
echo "PASS"
