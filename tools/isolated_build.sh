#!/usr/bin/env bash
# Builds each package of src/ alone, as a CMake project of its own, in dependency order (catkin_make_isolated), from a
# clean build-isolated/ folder, and runs the workspace from the install space only: the check that no package uses
# a target, header or file of another that the other does not export or install.
#
# Usage: tools/isolated_build.sh [--install] [--run] [--junit FILE]
#        tools/isolated_build.sh --prefix DIR [--junit FILE]
#   (no option)   build only: build-isolated/{build,devel}/<package>
#   --install     and install every package into one install space, build-isolated/install
#   --run         --install, then run from that install space (below)
#   --prefix DIR  no build: run from the install space DIR (e.g. a `DESTDIR=... cmake --install build` of the merged
#                 build: DIR is then $DESTDIR/usr/local)
#   --junit FILE  write every step as a testcase of a JUnit XML file (isolated_build, libraries, bringup_goal, kt_ik,
#                 kt_forward), a failed step as <failure> with the end of its log; steps not run (no build) fail too
# The run, in a clean environment (env -i: PATH=/usr/bin:/bin, HOME, only <install>/setup.bash sourced, so no devel
# space and no source tree on ROS_PACKAGE_PATH), on a ROS master of its own on a free port:
#   libraries     every program and library under <install>/lib finds the shared libraries it links (ldd)
#   bringup_goal  roslaunch kt_bringup bringup.launch, one goal on kt/goal, kt/ik_result must say REACHED
#   kt_ik         rosrun kt_inverse kt_ik on a goal line: the tip it gives within 1e-6 m of the goal, and its shipped
#                 models are the install space's share/kt_inverse/models
#   kt_forward    rosrun kt_cosserat_sim kt_forward on a tension line: a finite tip
# Testing is off in the isolated build (-DCATKIN_ENABLE_TESTING=OFF): the tests run in the merged build.
# Environment: KT_JOBS (default 2) parallel jobs per package. Exit status: 0 when every step passed, 1 when one
# failed, 2 on a bad argument.
set -uo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
space="$repo/build-isolated"

usage() {
  sed -n 's/^# \{0,1\}//; 6,13p' "${BASH_SOURCE[0]}" >&2
  exit 2
}

install=0 run=0 prefix="" junit=""
while [ $# -gt 0 ]; do
  case "$1" in
    --install) install=1 ;;
    --run) install=1 run=1 ;;
    --prefix)
      [ $# -ge 2 ] && [ -n "$2" ] || { echo "isolated_build.sh: --prefix needs a folder" >&2; usage; }
      prefix=$(realpath -m -- "$2") run=1
      shift ;;
    --junit)
      [ $# -ge 2 ] && [ -n "$2" ] || { echo "isolated_build.sh: --junit needs a file" >&2; usage; }
      [ ! -d "$2" ] || { echo "isolated_build.sh: --junit $2 is a folder" >&2; exit 2; }
      junit=$(realpath -m -- "$2")
      shift ;;
    -h | --help) usage ;;
    *) echo "isolated_build.sh: unknown argument '$1'" >&2; usage ;;
  esac
  shift
done
if [ -n "$prefix" ] && [ "$install" = 1 ]; then
  echo "isolated_build.sh: --prefix runs an existing install space: no --install or --run with it" >&2
  usage
fi

logs=$(mktemp -d /tmp/kt_isolated.XXXXXX)
names=() results=() seconds=() messages=()
# record NAME RC SECONDS LOG: one step's outcome; its log's end becomes the failure text.
record() {
  names+=("$1") seconds+=("$3")
  if [ "$2" = 0 ]; then
    results+=(pass) messages+=("")
    echo "isolated_build.sh: $1 passed (${3} s)"
  else
    results+=(fail) messages+=("$(tail -c 4000 "$4" 2>/dev/null)")
    echo "isolated_build.sh: $1 FAILED (${3} s), log $4:" >&2
    tail -n 30 "$4" >&2
  fi
}

# The workspace as someone else sees it: no sourced setup, Debian's tools first, nothing of this shell.
clean_env=(env -i "PATH=/usr/bin:/bin" "HOME=${HOME:-/tmp}" "LANG=C.UTF-8")

if [ -z "$prefix" ]; then
  prefix="$space/install"
  mode=()
  [ "$install" = 1 ] && mode=(--install)
  rm -rf "$space"
  mkdir -p "$space"
  start=$SECONDS
  "${clean_env[@]}" catkin_make_isolated -C "$space" --source "$repo/src" --build "$space/build" \
    --devel "$space/devel" --install-space "$prefix" "${mode[@]}" -j"${KT_JOBS:-2}" \
    --cmake-args -DCMAKE_BUILD_TYPE=Release -DCATKIN_ENABLE_TESTING=OFF -DPYTHON_EXECUTABLE=/usr/bin/python3 \
    >"$logs/isolated_build.log" 2>&1
  build_rc=$?
  record isolated_build "$build_rc" $((SECONDS - start)) "$logs/isolated_build.log"
  if [ "$build_rc" != 0 ] && [ "$run" = 1 ]; then
    for step in libraries bringup_goal kt_ik kt_forward; do
      echo "not run: the isolated build failed" >"$logs/$step.log"
      record "$step" 1 0 "$logs/$step.log"
    done
    run=0
  fi
fi

# in_install_space SCRIPT: runs SCRIPT (bash, -e) with only the install space's setup.bash sourced, 180 s at most.
in_install_space() {
  timeout -k 10 180 "${clean_env[@]}" "ROS_HOSTNAME=localhost" "ROS_HOME=$logs/ros_home" "KT_PREFIX=$prefix" \
    bash ${KT_TRACE:+-x} -c 'set -e; trap exit INT TERM
             [ -f "$KT_PREFIX/setup.bash" ] || { echo "no $KT_PREFIX/setup.bash: not an install space"; exit 1; }
             set +u; source "$KT_PREFIX/setup.bash"; '"$1"
}

bringup_goal='
port=$(python3 -c "import socket; s = socket.socket(); s.bind((\"localhost\", 0)); print(s.getsockname()[1])")
export ROS_MASTER_URI=http://localhost:$port
echo "ROS_PACKAGE_PATH=$ROS_PACKAGE_PATH, master on port $port"
setsid roslaunch -p "$port" kt_bringup bringup.launch >"$ROS_HOME/roslaunch.log" 2>&1 &
launch=$!
# roslaunch (its own process group: setsid) is stopped whatever happens; the exit status stays the check'"'"'s.
trap "status=\$?; set +e; kill -INT -- -$launch 2>/dev/null && sleep 3; kill -KILL -- -$launch 2>/dev/null
      tail -n 40 \"$ROS_HOME/roslaunch.log\"; exit \$status" EXIT
# while_launched COMMAND...: COMMAND'"'"'s status, or a failure as soon as roslaunch ends before it.
while_launched() {
  "$@" &
  local pid=$!
  while kill -0 $pid 2>/dev/null; do
    kill -0 $launch 2>/dev/null || { kill $pid; echo "roslaunch ended"; return 1; }
    sleep 0.5
  done
  wait $pid
}
# A goal before the first limb state is refused: wait for the limb, listen for the result, then send the goal.
while_launched timeout 60 bash -c "until rostopic list >/dev/null 2>&1; do sleep 0.5; done"
while_launched timeout 90 rostopic echo -n 1 /kt/limb_state/header >/dev/null
timeout 60 rostopic echo -n 1 /kt/ik_result >"$ROS_HOME/ik_result.yaml" &
listener=$!
while_launched timeout 30 bash -c "until rostopic info /kt/ik_result 2>/dev/null | grep -q rostopic_; do sleep 0.5; done"
rostopic pub -1 /kt/goal geometry_msgs/PointStamped \
  "{header: {frame_id: limb_base}, point: {x: 0.212509, y: 0.070823, z: 0.177035}}"
wait $listener
grep -E "^(status|error|message):" "$ROS_HOME/ik_result.yaml"
grep -qx "status: 0" "$ROS_HOME/ik_result.yaml"
'

kt_ik='
echo "0.212509 0.070823 0.177035" | rosrun kt_inverse kt_ik | tee "$ROS_HOME/kt_ik.txt"
awk "NF != 7 { exit 1 }
     { d = (\$5 - 0.212509)^2 + (\$6 - 0.070823)^2 + (\$7 - 0.177035)^2; if (!(d < 1e-12)) exit 1 }" \
  "$ROS_HOME/kt_ik.txt"
# An unknown model name lists the folder of the shipped models: the install space'"'"'s, not the source tree'"'"'s.
if rosrun kt_inverse kt_ik --model no_such_model </dev/null >"$ROS_HOME/models.txt" 2>&1; then exit 1; fi
cat "$ROS_HOME/models.txt"
grep -qF "the models in $KT_PREFIX/share/kt_inverse/models are: " "$ROS_HOME/models.txt"
'

libraries='
# Every program and library of the install space finds the shared libraries it links (an uninstalled one does not).
missing=0
while IFS= read -r -d "" file; do
  deps=$(ldd "$file" 2>/dev/null) || continue  # not a dynamic ELF file
  if grep -q "not found" <<<"$deps"; then echo "$file:"; grep "not found" <<<"$deps"; missing=1; fi
done < <(find "$KT_PREFIX/lib" -type f \( -name "*.so*" -o -perm -u+x \) -print0)
[ "$missing" = 0 ]
'

kt_forward='
echo "1 0 0 0" | rosrun kt_cosserat_sim kt_forward | tee "$ROS_HOME/kt_forward.txt"
awk "NF != 3 { exit 1 } { for (i = 1; i <= 3; ++i) if (\$i !~ /^-?[0-9.]+(e[-+]?[0-9]+)?$/) exit 1 }" \
  "$ROS_HOME/kt_forward.txt"
'

if [ "$run" = 1 ]; then
  mkdir -p "$logs/ros_home"
  for step in libraries bringup_goal kt_ik kt_forward; do
    start=$SECONDS
    in_install_space "${!step}" >"$logs/$step.log" 2>&1
    record "$step" $? $((SECONDS - start)) "$logs/$step.log"
  done
fi

failed=0
for r in "${results[@]}"; do [ "$r" = pass ] || failed=$((failed + 1)); done

if [ -n "$junit" ]; then
  mkdir -p "$(dirname "$junit")"
  # Only printable ASCII, tab and newline survive into the XML, escaped.
  xml() { LC_ALL=C tr -cd '\11\12\40-\176' | sed 's/&/\&amp;/g; s/</\&lt;/g; s/>/\&gt;/g; s/"/\&quot;/g'; }
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo "<testsuite name=\"isolated_install\" tests=\"${#names[@]}\" failures=\"$failed\" errors=\"0\">"
    for i in "${!names[@]}"; do
      echo -n "  <testcase classname=\"isolated_install\" name=\"${names[$i]}\" time=\"${seconds[$i]}\""
      if [ "${results[$i]}" = pass ]; then
        echo "/>"
      else
        echo ">"
        message=$(printf '%s' "${messages[$i]}" | tail -n 1 | xml)
        echo "    <failure message=\"$message\">$(printf '%s' "${messages[$i]}" | xml)</failure>"
        echo "  </testcase>"
      fi
    done
    echo "</testsuite>"
  } >"$junit.tmp" && mv -f "$junit.tmp" "$junit"
fi

echo "isolated_build.sh: $((${#names[@]} - failed)) steps passed, $failed failed (logs in $logs)"
[ "$failed" = 0 ]
