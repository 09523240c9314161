#!/usr/bin/env bash
# The README's demo command builds the spinshear executable alone, not the test suite (the test
# command builds that): scripts/demo.sh runs here on a copy of the scripts with `cmake` and
# `setup.sh` replaced by stand-ins that record how they were called, and the "built" binary by
# one that records the demo's commands.
#   demo_test.sh SOURCE_DIR
set -euo pipefail
src=$1
fail() { echo "FAIL: $*" >&2; exit 1; }
work=$(mktemp -d /tmp/spinshear-demo-test-XXXXXX)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/clone/scripts" "$work/clone/campaigns" "$work/path"
cp "$src/scripts/demo.sh" "$src/scripts/build.sh" "$work/clone/scripts/"
cp "$src/campaigns/demo.toml" "$work/clone/campaigns/"
cat >"$work/clone/scripts/setup.sh" <<'SH'
#!/usr/bin/env bash
echo setup >>"$DEMO_TEST_LOG"
SH
cat >"$work/path/cmake" <<'SH'
#!/usr/bin/env bash
echo "cmake $*" >>"$DEMO_TEST_LOG"
if [[ $1 == --build ]]; then
  mkdir -p build/release/bin
  cat >build/release/bin/spinshear <<'BIN'
#!/usr/bin/env bash
echo "spinshear $*" >>"$DEMO_TEST_LOG"
if [[ $1 == tables ]]; then mkdir -p "$4"; fi
BIN
  chmod +x build/release/bin/spinshear
fi
SH
chmod +x "$work/clone/scripts/"*.sh "$work/path/cmake"
export DEMO_TEST_LOG=$work/log
PATH=$work/path:$PATH "$work/clone/scripts/demo.sh" >"$work/out" 2>&1 || fail "demo.sh failed: $(cat "$work/out")"
cat "$work/log"
builds=$(grep -c '^cmake --build' "$work/log") || true
[[ $builds -eq 1 ]] || fail "demo.sh ran $builds builds, not one"
grep -qx "cmake --build --preset release -j [0-9]* --target spinshear" "$work/log" ||
  fail "demo.sh's build is not the spinshear target alone: $(grep '^cmake --build' "$work/log")"
grep -q '^cmake --preset release$' "$work/log" || fail "demo.sh did not configure the release preset"
[[ $(head -n1 "$work/log") == setup ]] || fail "demo.sh did not set up first"
for command in plan run status tables; do
  grep -q "^spinshear $command " "$work/log" || fail "demo.sh did not run spinshear $command"
done
echo "demo.sh builds the spinshear target alone, then runs plan, run, status and tables"
