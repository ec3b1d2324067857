#!/usr/bin/env bash
# Builds the workspace into <repo>/build (devel space <repo>/devel): configures once (Release), then builds
# incrementally. Extra arguments go to `cmake --build`, e.g. `tools/build.sh --target tests`.
# Environment: KT_JOBS (default 2) parallel jobs; KT_BUILD_TYPE (default Release) for the first configure.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$repo/build"
# Debian's ROS Python modules (catkin_pkg, genmsg, ...) live in /usr/bin/python3's dist-packages; a pyenv or venv
# python3 first on PATH would be picked up by catkin and fail, so Debian's tools come first.
export PATH="/usr/bin:$PATH"

if [ -f "$build/CMakeCache.txt" ]; then
  configured_src=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt")
  if [ "$configured_src" != "$repo" ]; then
    echo "build.sh: $build was configured for '$configured_src', not '$repo': remove $build and $repo/devel" >&2
    exit 1
  fi
fi

# Configure when there is no build system yet (fresh clone, or an earlier configure that failed). Afterwards the
# generated Makefiles re-run cmake by themselves when a CMakeLists.txt or package.xml changes.
if [ ! -f "$build/Makefile" ]; then
  cmake -S "$repo" -B "$build" \
    -DCMAKE_BUILD_TYPE="${KT_BUILD_TYPE:-Release}" \
    -DPYTHON_EXECUTABLE=/usr/bin/python3 \
    -DCATKIN_DEVEL_PREFIX="$repo/devel"
fi

cmake --build "$build" -j "${KT_JOBS:-2}" "$@"
