#!/usr/bin/env bash
# The crash test at length: SIGKILLs at random moments of `simulate --db`, of `run` (the
# runner and its children) and of `merge`, each followed by a rerun, ending with stores equal
# row for row to an uninterrupted run (tests/schema/crash_test.cpp; the suite runs 2 seeds).
#   bench/crash_test.sh [SEEDS] [KILLS]   SEEDS seeds (default 4), KILLS kills per command and
#                                         seed (default 2): at least 3 x SEEDS x KILLS kills
# Prints the kills survived and the rows compared. Needs a build: scripts/build.sh ci.
set -euo pipefail
cd "$(dirname "$0")/.."
seeds=${1:-4}
kills=${2:-2}
binary=build/ci/tests/schema/schema_tests
[[ -x $binary ]] || { echo "crash_test: build first (scripts/build.sh ci): no $binary" >&2; exit 2; }
started=$(date +%s)
SPINSHEAR_CRASH_SEEDS=$seeds SPINSHEAR_CRASH_KILLS=$kills "$binary" --gtest_filter='Crash.*' \
  >/tmp/spinshear-crash-test.log 2>&1 || {
  cat /tmp/spinshear-crash-test.log >&2
  echo "crash_test: FAILED (log above)" >&2
  exit 1
}
grep "^crash test:" /tmp/spinshear-crash-test.log
echo "crash_test: passed in $(($(date +%s) - started)) s"
