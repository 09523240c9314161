#!/usr/bin/env bash
# The README's test command: sets up, builds (warnings as errors) and runs the whole suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh ci
ctest --preset ci -j "$(nproc)" "$@"
