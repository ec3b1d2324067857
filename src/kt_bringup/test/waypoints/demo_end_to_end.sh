#!/usr/bin/env bash
# README command (1)'s demo end to end: tools/run_demo.sh on a master of its own (a free port) and a temporary
# output folder; it must end by itself and leave the tracking report (every goal reached, mean error < 20 mm) and a
# PNG picture of the limb.
# Usage: demo_end_to_end.sh DEVEL_PREFIX REPO    (ctest registers it; exit status 0 = passed)
set -euo pipefail

devel=$1
repo=$2
export PATH=/usr/bin:$PATH
tmp=$(mktemp -d /tmp/kt_demo_e2e.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() {
  echo "demo_end_to_end: FAILED: $*" >&2
  tail -n 40 "$tmp/demo.log" >&2
  exit 1
}

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("localhost", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port ROS_HOSTNAME=localhost
# The demo as README command (1) runs it: the default variant, the snapshot on.
KT_DEMO_OUTPUT=$tmp/out timeout 300 bash "$repo/tools/run_demo.sh" \
  >"$tmp/demo.log" 2>&1 || fail "run_demo.sh failed or did not end within 300 s"

report=$tmp/out/tracking_report.csv
[ -f "$report" ] || fail "no $report"
summary=$(tail -n 1 "$report")
echo "demo_end_to_end: $summary"
python3 - "$summary" <<'PY' || fail "bad summary: $summary"
import re, sys
m = re.match(r"# goals (\d+), reached (\d+), error mean ([\d.]+) mm, std ([\d.]+) mm, max ([\d.]+) mm$", sys.argv[1])
assert m and int(m[1]) > 0 and m[1] == m[2] and float(m[3]) < 20.0, sys.argv[1]
PY
png=$tmp/out/limb_snapshot.png
[ -f "$png" ] || fail "no $png"
[ "$(head -c 8 "$png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "$png is not a PNG"
echo "demo_end_to_end: $(wc -c <"$png") bytes of PNG"
echo "demo_end_to_end: passed"
