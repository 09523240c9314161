#!/usr/bin/env bash
# Configures and builds one CMake preset (default: release): every target, or only the targets
# named after the preset (the demo builds `spinshear` alone: the test command builds the rest).
#   scripts/build.sh [PRESET [TARGET...]]
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}
shift || true
targets=()
for target in "$@"; do targets+=(--target "$target"); done
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)" "${targets[@]}"
