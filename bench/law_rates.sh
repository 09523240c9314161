#!/usr/bin/env bash
# The speed table of docs/engine.md for the contact laws and disk sizes: spinshear on one
# thread for each law and size distribution on the reference scene, its cost per particle-step
# against the seed's, LAMMPS serial and on two MPI ranks (mpirun -np 2) on the same state with the
# same law where LAMMPS has it, and the end-to-end rate of `spinshear simulate` at its defaults for
# each (the six commands take most of the time: about 10 CPU minutes).
# Usage: bench/law_rates.sh [seconds per case]   (default 3)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh release
build/release/bench/law_rates "${1:-3}" "$(mktemp -d)" lmp build/release/bin/spinshear
