#!/usr/bin/env bash
# A session bag that rviz can show, end to end, on a master of its own (a free port):
#   1. record.launch + waypoint_player: K goals; the bag holds what rviz needs (/tf, /tf_static, kt/tip_pose,
#      kt/markers, kt/ik_markers, kt/ik_result, joint_states) beside the goals, commands and states;
#   2. the tendons as joints in that bag: joint_states names the URDF's tendon joints (robot_description) in tendon
#      order and its efforts are kt/limb_state's tensions of the same stamp; kt/tendon_command_joint_states the same
#      for kt/tendon_command;
#   3. replay.launch exit_at_end:=true (the goals into a fresh limb) ends by itself, without "REQUIRED process has
#      died", after every goal was commanded;
#   4. replay.launch watch:=true exit_at_end:=true: a listener receives the limb's tf (limb_base -> limb_tip), the
#      mount on /tf_static, the markers, the tip pose and joint_states from the bag alone, and the launch ends by
#      itself as in 3.
# Usage: watchable_bag.sh DEVEL_PREFIX    (ctest registers it; exit status 0 = passed)
set -euo pipefail

devel=$1
export PATH=/usr/bin:$PATH
set +u
# shellcheck disable=SC1091
source "$devel/setup.bash"
set -u
K=4

tmp=$(mktemp -d /tmp/kt_watchable_bag.XXXXXX)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() {
  echo "watchable_bag: FAILED: $*" >&2
  for log in "$tmp"/*.log; do echo "---- $log" >&2; tail -n 30 "$log" >&2; done
  exit 1
}

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("localhost", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://localhost:$port ROS_HOSTNAME=localhost ROS_HOME=$tmp/ros_home
roscore -p "$port" >"$tmp/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do rosnode list >/dev/null 2>&1 && break; sleep 0.2; done
rosnode list >/dev/null 2>&1 || fail "no master on port $port"

# 1. Record a session.
roslaunch kt_bringup record.launch bag:="$tmp/session.bag" >"$tmp/record.log" 2>&1 &
record=$!
pids+=($record)
rosrun kt_bringup waypoint_player _shape:=circle _count:=$K _loops:=1 _rate:=4 _start_delay:=2 \
  >"$tmp/player.log" 2>&1 || fail "waypoint_player failed"
sleep 2  # the last goal's command, state and result
rosparam get /robot_description >"$tmp/robot_description.yaml" || fail "no robot_description"
kill -INT $record
wait $record || true
[ -f "$tmp/session.bag" ] || fail "record.launch wrote no $tmp/session.bag"

# 1 and 2: what the bag holds.
python3 - "$tmp/session.bag" "$tmp/robot_description.yaml" $K <<'PY' || fail "the bag is not watchable"
import sys, yaml, rosbag
import xml.etree.ElementTree as ET
bag_path, description_path, K = sys.argv[1], sys.argv[2], int(sys.argv[3])
bag = rosbag.Bag(bag_path)
counts = {t: i.message_count for t, i in bag.get_type_and_topic_info().topics.items()}
needed = ["/tf", "/tf_static", "/kt/tip_pose", "/kt/markers", "/kt/ik_markers", "/kt/ik_result", "/joint_states",
          "/kt/tendon_command_joint_states", "/kt/goal", "/kt/tendon_command", "/kt/limb_state"]
missing = [t for t in needed if counts.get(t, 0) == 0]
assert not missing, f"no messages on {missing} (the bag has {counts})"
assert counts["/kt/ik_result"] == K, f"{counts['/kt/ik_result']} ik_results for {K} goals"
tip_tf = sum(1 for _, m, _ in bag.read_messages(topics=["/tf"])
             for t in m.transforms if (t.header.frame_id, t.child_frame_id) == ("limb_base", "limb_tip"))
assert tip_tf > 0, "no limb_base -> limb_tip on /tf"
# The URDF's tendon joints in tendon order: the prismatic joints below limb_base, by their angle about +x from +y.
import math
robot = ET.fromstring(yaml.safe_load(open(description_path)))
joints = []
for j in robot.findall("joint"):
    if j.get("type") == "prismatic" and j.find("parent").get("link") == "limb_base":
        _, y, z = (float(v) for v in j.find("origin").get("xyz").split())
        joints.append((math.atan2(z, y) % (2 * math.pi), j.get("name")))
urdf_names = [name for _, name in sorted(joints)]
assert len(urdf_names) == 4, f"robot_description has tendon joints {urdf_names}"
def by_stamp(topic, tensions):
    return {m.header.stamp.to_nsec(): tensions(m) for _, m, _ in bag.read_messages(topics=[topic])}
for joint_topic, topic, tensions in (("/joint_states", "/kt/limb_state", lambda m: list(m.tension)),
                                     ("/kt/tendon_command_joint_states", "/kt/tendon_command",
                                      lambda m: list(m.tension))):
    reference = by_stamp(topic, tensions)
    n = 0
    for _, m, _ in bag.read_messages(topics=[joint_topic]):
        assert list(m.name) == urdf_names, f"{joint_topic} names {list(m.name)}, the URDF {urdf_names}"
        assert not m.position and not m.velocity, f"{joint_topic} has positions or velocities"
        stamp = m.header.stamp.to_nsec()
        # The recorder subscribes to one topic after the other: what came before its first state is not paired.
        if stamp < min(reference):
            continue
        assert stamp in reference, f"{joint_topic} at {stamp} ns: no {topic} of that stamp"
        assert list(m.effort) == reference[stamp], f"{joint_topic} {list(m.effort)} != {topic} {reference[stamp]}"
        n += 1
    assert n >= K, f"only {n} {joint_topic} messages could be paired with {topic}"
    print(f"watchable_bag: {n} {joint_topic} messages equal {topic} (names {urdf_names})")
nonzero = [m.effort for _, m, _ in bag.read_messages(topics=["/kt/tendon_command_joint_states"]) if any(m.effort)]
assert nonzero, "every commanded tension is 0: the comparison shows nothing"
print("watchable_bag: the bag holds " + ", ".join(f"{t} {counts[t]}" for t in needed))
PY

# Runs replay.launch with $@ and exit_at_end:=true; it must end by itself (within 120 s), with status 0 and no
# "REQUIRED process" line.
replay_to_end() {
  local log=$1 status=0
  shift
  timeout -s INT 120 roslaunch kt_bringup replay.launch bag:="$tmp/session.bag" exit_at_end:=true end_delay:=1.0 \
    "$@" >"$log" 2>&1 || status=$?
  [ $status = 0 ] || fail "replay.launch $* exit_at_end:=true: status $status (124: it did not end by itself)"
  ! grep -q "REQUIRED process" "$log" || fail "replay.launch $*: $(grep "REQUIRED process" "$log")"
  grep -q "play_to_end: the bag has been played" "$log" || fail "replay.launch $*: did not end at the bag's end"
}

# 3. The goals into a fresh limb, ending by itself.
replay_to_end "$tmp/replay_goals.log" record:="$tmp/replay.bag"
python3 - "$tmp/replay.bag" $K <<'PY' || fail "the replay did not command every goal"
import sys, rosbag
counts = {t: i.message_count for t, i in rosbag.Bag(sys.argv[1]).get_type_and_topic_info().topics.items()}
K = int(sys.argv[2])
assert counts.get("/kt/goal") == K and counts.get("/kt/tendon_command") == K, counts
print(f"watchable_bag: replay with exit_at_end ended by itself after commanding all {K} goals")
PY

# 4. Watch the bag: a listener of what rviz shows, then the replay of the whole bag.
python3 - "$tmp/watched.json" "$tmp/listener.ready" "$tmp/listener.stop" >"$tmp/listener.log" 2>&1 <<'PY' &
import json, os, sys, time, rospy
from tf2_msgs.msg import TFMessage
out, ready, stop = sys.argv[1:4]
counts = {}
frames = set()
def count(topic):
    def callback(msg):
        counts[topic] = counts.get(topic, 0) + 1
        if isinstance(msg, TFMessage):
            frames.update((t.header.frame_id, t.child_frame_id) for t in msg.transforms)
    return callback
rospy.init_node("kt_bag_watcher", anonymous=True, disable_signals=True)
subscribers = [rospy.Subscriber("/tf", TFMessage, count("/tf")), rospy.Subscriber("/tf_static", TFMessage, count("/tf_static"))]
subscribers += [rospy.Subscriber(t, rospy.AnyMsg, count(t)) for t in ("/kt/markers", "/kt/tip_pose", "/joint_states")]
open(ready, "w").close()
deadline = time.time() + 200
while not os.path.exists(stop) and time.time() < deadline:
    time.sleep(0.1)
json.dump({"counts": counts, "frames": sorted(frames)}, open(out, "w"))
PY
listener=$!
pids+=($listener)
for _ in $(seq 150); do [ -f "$tmp/listener.ready" ] && break; sleep 0.2; done
[ -f "$tmp/listener.ready" ] || fail "the listener did not start"
sleep 1  # its subscriptions registered
replay_to_end "$tmp/replay_watch.log" watch:=true
! grep -q "process\[limb_sim_node" "$tmp/replay_watch.log" || fail "watch:=true started limb_sim_node"
touch "$tmp/listener.stop"
wait $listener || fail "the listener failed"
python3 - "$tmp/watched.json" <<'PY' || fail "the watched replay did not deliver tf and the markers"
import json, sys
seen = json.load(open(sys.argv[1]))
counts, frames = seen["counts"], {tuple(f) for f in seen["frames"]}
for topic in ("/tf", "/tf_static", "/kt/markers", "/kt/tip_pose", "/joint_states"):
    assert counts.get(topic, 0) > 0, f"nothing on {topic} during the replay ({counts})"
assert ("limb_base", "limb_tip") in frames and ("world", "limb_base") in frames, f"tf frames {frames}"
print(f"watchable_bag: the watched replay delivered {counts}")
PY
echo "watchable_bag: passed"
