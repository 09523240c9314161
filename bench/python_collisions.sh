#!/usr/bin/env bash
# The collision read of the Python module against the read_sql recipe (docs/python.md): builds
# the release tree and runs bench/python_collisions.py on Debian's /usr/bin/python3.
# Usage: bench/python_collisions.sh DB | --make DIR   (see bench/python_collisions.py)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh release >&2
PYTHONPATH=$PWD/build/release/python exec /usr/bin/python3 bench/python_collisions.py "$@"
