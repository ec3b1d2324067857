#!/usr/bin/env bash
# Record and replay end to end, on a master of its own (a free port):
#   1. record.launch + waypoint_player: K goals at 10 Hz while recording; the bag holds all K goals (none lost);
#   2. kt_bag_report on that bag: K goals reached, small error; and its errors on a missing, a corrupt bag and a bag
#      without the topics;
#   3. replay.launch twice with the session's goals: both replays command the same tensions for the same goals
#      (within 1e-9 N), and the same as the session did.
# Usage: record_replay.sh DEVEL_PREFIX    (ctest registers it; exit status 0 = passed)
set -euo pipefail

devel=$1
export PATH=/usr/bin:$PATH
set +u
# shellcheck disable=SC1091
source "$devel/setup.bash"
set -u
# The default variant (kt_inverse::kDefaultVariant).
variant=stream
K=30
bag_report=$devel/lib/kt_bringup/kt_bag_report

tmp=$(mktemp -d /tmp/kt_record_replay.XXXXXX)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "record_replay: FAILED: $*" >&2
  for log in "$tmp"/*.log; do echo "---- $log" >&2; tail -n 30 "$log" >&2; done
  exit 1
}

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("localhost", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port ROS_HOSTNAME=localhost ROS_HOME=$tmp/ros_home
roscore -p "$port" >"$tmp/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do rosnode list >/dev/null 2>&1 && break; sleep 0.2; done
rosnode list >/dev/null 2>&1 || fail "no master on port $port"

# Stops a roslaunch with Ctrl-C (rosbag closes its bag) and waits for it.
stop() {
  kill -INT "$1"
  wait "$1" || true
}

# Waits until node $1 has come and gone (rosbag play exits at the end of the bag), at most $2 s. A failed
# `rosnode list` says nothing, and grep reads a captured list: `rosnode list | grep -q` under pipefail fails when grep
# exits at its match and rosnode gets SIGPIPE, which read as "gone" and once ended a replay early in CI.
wait_node_done() {
  local seen=0 nodes
  for _ in $(seq $(($2 * 5))); do
    if nodes=$(rosnode list 2>/dev/null); then
      if grep -qx "$1" <<<"$nodes"; then seen=1; elif [ $seen = 1 ]; then return 0; fi
    fi
    sleep 0.2
  done
  fail "node $1 did not finish within $2 s (seen: $seen)"
}

# 1. Record a session.
roslaunch kt_bringup record.launch bag:="$tmp/session.bag" variant:=$variant >"$tmp/record.log" 2>&1 &
record=$!
pids+=($record)
rosrun kt_bringup waypoint_player _shape:=circle _count:=$K _loops:=1 _rate:=10 _start_delay:=2 \
  >"$tmp/player.log" 2>&1 || fail "waypoint_player failed"
sleep 2  # the last goal's command and state
stop $record
[ -f "$tmp/session.bag" ] || fail "record.launch wrote no $tmp/session.bag"
goals=$(rosbag info --yaml --key=topics "$tmp/session.bag" | python3 -c '
import sys, yaml
print(sum(t["messages"] for t in yaml.safe_load(sys.stdin) if t["topic"] == "/kt/goal"))')
[ "$goals" = $K ] || fail "the bag holds $goals goals, $K were sent"
echo "record_replay: the bag holds all $K goals"

# 2. The offline report and its errors.
"$bag_report" "$tmp/session.bag" --csv "$tmp/session.csv" >"$tmp/report.log" 2>&1 || fail "kt_bag_report failed"
summary=$(tail -n 1 "$tmp/report.log")
echo "record_replay: kt_bag_report: $summary"
python3 - "$summary" $K <<'PY' || fail "bad summary: $summary"
import re, sys
m = re.match(r"# goals (\d+), reached (\d+), error mean ([\d.]+) mm, std ([\d.]+) mm, max ([\d.]+) mm$", sys.argv[1])
assert m and int(m[1]) == int(sys.argv[2]) and int(m[2]) == int(sys.argv[2]) and float(m[3]) < 20.0, sys.argv[1]
PY
[ -f "$tmp/session.csv" ] || fail "kt_bag_report --csv wrote nothing"
expect_error() {  # bag, words the message must contain
  local out status=0
  out=$("$bag_report" "$1" 2>&1) || status=$?
  [ $status = 1 ] || fail "kt_bag_report $1: exit $status, expected 1"
  grep -q "$2" <<<"$out" || fail "kt_bag_report $1 said '$out', expected '$2'"
}
expect_error "$tmp/missing.bag" "no such bag file"
head -c 3000 /dev/urandom >"$tmp/corrupt.bag"
expect_error "$tmp/corrupt.bag" "not a readable bag"
rosbag filter "$tmp/session.bag" "$tmp/tf_only.bag" "topic == '/tf_static'" >/dev/null 2>&1
expect_error "$tmp/tf_only.bag" "has no messages on /kt/goal /kt/tendon_command /kt/limb_state"
echo "record_replay: kt_bag_report rejects missing, corrupt and topic-less bags"

# 3. Replay the session's goals twice.
for run in 1 2; do
  roslaunch kt_bringup replay.launch bag:="$tmp/session.bag" record:="$tmp/replay$run.bag" variant:=$variant \
    >"$tmp/replay$run.log" 2>&1 &
  replay=$!
  pids+=($replay)
  wait_node_done /kt_replay 120
  sleep 2  # the last goal's command
  stop $replay
done
python3 - "$tmp/session.bag" "$tmp/replay1.bag" "$tmp/replay2.bag" $K <<'PY' || fail "the replays differ"
import sys, rosbag
def commands(path):
    by_goal = {}
    for _, m, _ in rosbag.Bag(path).read_messages(topics=["/kt/tendon_command"]):
        by_goal.setdefault(m.header.stamp.to_nsec(), []).append(list(m.tension))
    return by_goal
session, first, second = (commands(p) for p in sys.argv[1:4])
assert len(session) == int(sys.argv[4]), f"the session commanded {len(session)} goals"
for name, replay in (("replay 1", first), ("replay 2", second)):
    assert replay.keys() == session.keys(), f"{name} commanded other goals than the session"
    for stamp, tensions in session.items():
        other = replay[stamp]
        assert len(other) == len(tensions), f"{name}, goal {stamp}: {len(other)} commands, not {len(tensions)}"
        worst = max(abs(a - b) for c, d in zip(tensions, other) for a, b in zip(c, d))
        assert worst <= 1e-9, f"{name}, goal {stamp}: tensions differ by {worst} N"
print(f"record_replay: both replays commanded the session's tensions for all {len(session)} goals")
PY
echo "record_replay: passed"
