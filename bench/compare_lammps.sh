#!/usr/bin/env bash
# Installs LAMMPS from Debian if missing, builds spinshear, runs the reference scene in both
# codes from the same state on one core each, and prints both rates and the ratio.
# Usage: bench/compare_lammps.sh [steps]   (default 20000)
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v lmp >/dev/null; then
  sudo_cmd=(); [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=600 update -q
  "${sudo_cmd[@]}" apt-get install -y -q -o DPkg::Lock::Timeout=600 --no-install-recommends lammps
fi
scripts/setup.sh
scripts/build.sh release
build/release/bench/compare_lammps "${1:-20000}" "$(mktemp -d)" lmp
