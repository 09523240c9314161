#!/usr/bin/env bash
# The benchmark table of docs/engine.md: builds spinshear (release), then runs spinshear on 1
# and 2 threads, LAMMPS serial and LAMMPS on 2 MPI ranks from the same states, N = 1e3 … 1e6
# at ν = 0.1, 0.7, 0.8, and prints the rates and ratios with the machine and its load.
# Installs LAMMPS and MPI from Debian if missing.
# Usage: bench/compare_lammps.sh [seconds per case]   (default 2; the table takes ~5 min)
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v lmp >/dev/null || ! command -v mpirun >/dev/null; then
  sudo_cmd=(); [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get -o DPkg::Lock::Timeout=600 update -q
  "${sudo_cmd[@]}" apt-get install -y -q -o DPkg::Lock::Timeout=600 --no-install-recommends \
    lammps openmpi-bin
fi
scripts/build.sh release
mpirun_command="mpirun -np 2 --oversubscribe"
[[ $(id -u) -eq 0 ]] && mpirun_command+=" --allow-run-as-root"
build/release/bench/compare_lammps "${1:-2}" "$(mktemp -d)" lmp "$mpirun_command"
