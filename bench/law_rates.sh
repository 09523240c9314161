#!/usr/bin/env bash
# The speed table of docs/engine.md for the contact laws and disk sizes: spinshear on one
# thread for each law and size distribution on the reference scene, its cost per particle-step
# against the seed's, LAMMPS serial on the same state with the same law where LAMMPS has it, and
# the end-to-end rate of `spinshear simulate` at its defaults for each.
# Usage: bench/law_rates.sh [seconds per case]   (default 3; the table takes about 8 minutes)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh release
build/release/bench/law_rates "${1:-3}" "$(mktemp -d)" lmp build/release/bin/spinshear
