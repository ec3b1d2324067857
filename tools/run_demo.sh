#!/usr/bin/env bash
# Runs the demo of a built workspace, headless: `roslaunch kt_bringup demo.launch` (the simulated limb and the
# inverse-kinematics node follow a goal trajectory; the launch file and what it records belong to kt_bringup) with
# its output in demo_output/ of the current directory (README command (1), run from the repository root, leaves it
# there) unless KT_DEMO_OUTPUT says otherwise: demo.launch takes it as the argument `output_dir` and writes there
# the tracking-error report (tracking_report.csv) and a picture of the limb (limb_snapshot.png); the launch ends by
# itself after one pass. Arguments go to roslaunch (e.g. `name:=value`; the tendon-sequence demo is
# `roslaunch kt_bringup tendon_demo.launch`).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export PATH="/usr/bin:$PATH"
if [ ! -f "$repo/devel/setup.bash" ]; then
  echo "run_demo.sh: no $repo/devel/setup.bash: build first (bash tools/build.sh)" >&2
  exit 1
fi
# catkin's setup.bash reads unset variables.
set +u
# shellcheck disable=SC1091
source "$repo/devel/setup.bash"
set -u
if ! rospack find kt_bringup >/dev/null 2>&1; then
  echo "run_demo.sh: package kt_bringup not found on ROS_PACKAGE_PATH ($ROS_PACKAGE_PATH)" >&2
  exit 1
fi

out="${KT_DEMO_OUTPUT:-$PWD/demo_output}"
mkdir -p "$out"
out=$(cd "$out" && pwd)
# The demo's ROS logs go beside its output rather than into ~/.ros.
export ROS_HOME="$out/ros_home"
# Nodes advertise themselves under the host name, which a fresh machine does not always resolve; the demo is local.
# (To watch it from another machine, set ROS_HOSTNAME or ROS_IP yourself.)
if [ -z "${ROS_IP:-}" ]; then
  export ROS_HOSTNAME="${ROS_HOSTNAME:-localhost}"
fi

# roslaunch exits 0 even when the demo's nodes fail, so success is judged by the demo having written its output.
started="$out/.started"
touch "$started"
echo "run_demo.sh: roslaunch kt_bringup demo.launch output_dir:=$out $*"
roslaunch kt_bringup demo.launch output_dir:="$out" "$@"
mapfile -t written < <(find "$out" -path "$ROS_HOME" -prune -o -type f -newer "$started" -print | sort)
rm -f "$started"
if [ "${#written[@]}" -eq 0 ]; then
  echo "run_demo.sh: the demo wrote nothing to $out (see the roslaunch output above)" >&2
  exit 1
fi
echo "run_demo.sh: the demo wrote, in $out:"
for f in "${written[@]}"; do
  case "$f" in
    *.png) echo "  ${f#"$out"/} ($(wc -c <"$f") bytes)" ;;
    *) echo "  ${f#"$out"/} ($(wc -l <"$f") lines)" ;;
  esac
done
if [ -f "$out/tracking_report.csv" ]; then
  echo "run_demo.sh: tracking error: $(tail -n 1 "$out/tracking_report.csv")"
fi
