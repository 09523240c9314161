#!/usr/bin/env bash
# The code version a result cites: `spinshear --version` names the project version and the
# git commit of the tree it was built from (with -dirty for uncommitted changes, checked here
# independently with git describe), and the same string is every run's runs.code_version in a
# campaign database and the `# code_version:` line of every CSV table.
#   version_test.sh SPINSHEAR_BINARY PROJECT_VERSION SOURCE_DIR
set -euo pipefail
bin=$1
project_version=$2
src=$3
fail() { echo "FAIL: $*" >&2; exit 1; }

work=$(mktemp -d /tmp/spinshear-version-test-XXXXXX)
trap 'rm -rf "$work"' EXIT

if git -C "$src" rev-parse --git-dir >/dev/null 2>&1; then
  described=$(git -C "$src" --no-optional-locks describe --always --dirty --abbrev=12 --exclude='*')
  expected="$project_version+g$described"
else
  expected="$project_version+nogit"  # built from a tree without git (a source tarball)
fi
printed=$("$bin" --version)
[[ $printed == "spinshear $expected" ]] ||
  fail "--version printed '$printed', the tree is 'spinshear $expected' (rebuild after a commit or an edit)"
echo "--version: $printed"

cp "$src/tests/package/tiny.toml" "$work/"
cd "$work"
"$bin" run tiny.toml --dir camp >run.log 2>&1 || { cat run.log >&2; fail "the tiny campaign failed"; }
stored=$(sqlite3 camp/campaign.sqlite "SELECT group_concat(DISTINCT code_version) FROM runs")
[[ $stored == "$expected" ]] || fail "runs.code_version is '$stored', expected '$expected'"
for store in camp/runs/*/run.sqlite; do
  [[ $(sqlite3 "$store" "SELECT code_version FROM runs") == "$expected" ]] ||
    fail "$store: runs.code_version is not '$expected'"
done
echo "runs.code_version of $(sqlite3 camp/campaign.sqlite 'SELECT count(*) FROM runs') runs: $stored"

"$bin" tables camp/campaign.sqlite --out tables >tables.log 2>&1 ||
  { cat tables.log >&2; fail "spinshear tables failed"; }
count=0
for csv in tables/*.csv; do
  [[ $(sed -n 2p "$csv") == "# code_version: $expected" ]] ||
    fail "$csv: line 2 is '$(sed -n 2p "$csv")', expected '# code_version: $expected'"
  count=$((count + 1))
done
((count > 0)) || fail "spinshear tables wrote no CSV"
echo "every one of $count CSV tables carries '# code_version: $expected'"
