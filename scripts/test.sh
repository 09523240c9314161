#!/usr/bin/env bash
# The README's test command: sets up, builds (warnings as errors) and runs the whole suite,
# including tests/package: the version in stores and tables, the install into a temporary
# prefix, the Debian package and setup.sh without root (ctest -R package, ~20 s). It first checks
# that the tree is formatted by .clang-format.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/check-format.sh   # clang-format --dry-run -Werror over the tree
scripts/build.sh ci
ctest --preset ci -j "$(nproc)" "$@"
