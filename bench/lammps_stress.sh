#!/usr/bin/env bash
# The long comparison of docs/engine.md (LAMMPS): a sheared spring state of two disk sizes at
# nu = 0.8, mu = 0.3, its stresses and temperature in spinshear and in LAMMPS gran/hooke/history
# from the same state, with block errors; exits 1 when one lies outside 2 sigma + 5 %.
# Usage: bench/lammps_stress.sh [box, default 60] [window strain, default 10]
# (L = 60, strain 10: about 2 minutes of LAMMPS and 20 s of spinshear on one core.)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh release
build/release/bench/lammps_stress "${1:-60}" "${2:-10}" "$(mktemp -d)" lmp
