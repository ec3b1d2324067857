#!/usr/bin/env bash
# demo_friction.launch end to end: on a master of its own (a free port) and a temporary output folder it must end by
# itself and leave the tracking report and the picture, which test_friction_demo_output checks (every goal a row,
# the summary, at least MIN_WITHIN goals within 0.5 mm, maneuvers used; the limb, the trail and the goals drawn).
# Usage: friction_demo.sh DEVEL_PREFIX CHECKER    (ctest registers it; exit status 0 = passed)
set -euo pipefail

devel=$1
checker=$2
goals=12       # demo_friction.launch's count
min_within=10  # measured: 12 of 12
export PATH=/usr/bin:$PATH
tmp=$(mktemp -d /tmp/kt_friction_demo.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
fail() {
  echo "friction_demo: FAILED: $*" >&2
  tail -n 40 "$tmp/demo.log" >&2
  exit 1
}

set +u
# shellcheck disable=SC1091
source "$devel/setup.bash"
set -u
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("localhost", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port ROS_HOSTNAME=localhost ROS_HOME=$tmp/ros_home
timeout 200 roslaunch -p "$port" kt_bringup demo_friction.launch output_dir:="$tmp/out" \
  >"$tmp/demo.log" 2>&1 || fail "roslaunch failed or did not end within 200 s"
[ -f "$tmp/out/tracking_report.csv" ] || fail "no tracking_report.csv"
[ -f "$tmp/out/limb_snapshot.png" ] || fail "no limb_snapshot.png"
echo "friction_demo: $(tail -n 1 "$tmp/out/tracking_report.csv")"
"$checker" "$tmp/out/tracking_report.csv" "$tmp/out/limb_snapshot.png" $goals $min_within || fail "the output's checks"
echo "friction_demo: passed"
