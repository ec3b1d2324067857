#!/usr/bin/env bash
# Installs every Debian package the workspace needs (the list is tools/debian-packages.txt, nothing else).
#
# Idempotent and fast when there is nothing to do: dpkg-query checks the list first, and apt-get (update and
# install) runs only when at least one package is missing. Needs root for the install itself; run as another user
# it goes through sudo when sudo exists. `setup.sh --list` only prints the list, one package a line.
# Afterwards it selects OpenBLAS (OpenMP build) for libblas.so.3 / liblapack.so.3 (update-alternatives, idempotent).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
list="$repo/tools/debian-packages.txt"

mapfile -t packages < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' "$list" | grep -v '^$')
if [ "${#packages[@]}" -eq 0 ]; then
  echo "setup.sh: no packages listed in $list" >&2
  exit 1
fi
if [ "${1:-}" = --list ]; then
  printf '%s\n' "${packages[@]}"
  exit 0
fi

# One dpkg-query call for the whole list; packages it does not know print nothing (their error goes to /dev/null).
declare -A state=()
while read -r name status; do
  state[$name]=$status
done < <(dpkg-query -W -f='${Package} ${db:Status-Status}\n' "${packages[@]}" 2>/dev/null || true)

missing=()
for p in "${packages[@]}"; do
  [ "${state[$p]:-}" = installed ] || missing+=("$p")
done

as_root=(env DEBIAN_FRONTEND=noninteractive)
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    as_root=(sudo env DEBIAN_FRONTEND=noninteractive)
  else
    as_root=()
  fi
fi

# libtorch calls BLAS through libblas.so.3 / liblapack.so.3, Debian's alternatives that default to the reference
# BLAS (about 10x slower for the trainer). Select OpenBLAS's OpenMP build (libopenblas0-openmp; the pthread build
# oversubscribes the cores together with libtorch's own threads). Only calls update-alternatives when the current
# choice differs, so a second run changes nothing.
select_openblas() {
  local alt name want current
  for name in libblas.so.3 liblapack.so.3; do
    for alt in /var/lib/dpkg/alternatives/"$name"-*; do
      [ -e "$alt" ] || continue
      alt=$(basename "$alt")
      want=$(update-alternatives --list "$alt" 2>/dev/null | grep '/openblas-openmp/' | head -n 1 || true)
      if [ -z "$want" ]; then
        echo "setup.sh: no OpenBLAS-openmp candidate for $alt (is libopenblas0-openmp installed?)" >&2
        return 1
      fi
      current=$(update-alternatives --query "$alt" | sed -n 's/^Value: //p')
      [ "$current" = "$want" ] && continue
      if [ "$(id -u)" -ne 0 ] && [ "${#as_root[@]}" -eq 0 ]; then
        echo "setup.sh: not root and no sudo: run as root: update-alternatives --set $alt $want" >&2
        return 1
      fi
      "${as_root[@]}" update-alternatives --set "$alt" "$want"
    done
  done
}

if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup.sh: all ${#packages[@]} Debian packages already installed"
  select_openblas
  exit 0
fi

echo "setup.sh: installing ${#missing[@]} missing Debian package(s): ${missing[*]}"
if [ "${#as_root[@]}" -eq 0 ]; then
  echo "setup.sh: not root and no sudo: install these as root: ${missing[*]}" >&2
  exit 1
fi
"${as_root[@]}" apt-get update
"${as_root[@]}" apt-get install -y "${missing[@]}"
select_openblas
echo "setup.sh: done"
