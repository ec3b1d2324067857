#!/usr/bin/env bash
# README command (1): installs the missing Debian packages (tools/setup.sh), builds what changed (tools/build.sh)
# and runs the main demo on its defaults (tools/run_demo.sh). Arguments go to run_demo.sh.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$repo/tools/setup.sh"
bash "$repo/tools/build.sh"
exec bash "$repo/tools/run_demo.sh" "$@"
