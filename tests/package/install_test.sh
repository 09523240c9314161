#!/usr/bin/env bash
# `cmake --install` into a temporary prefix, then the installed copy on its own: the files of
# the install (executable, every ready campaign, the docs, the man pages that `man` finds), no path into the
# source or build tree inside the executable, and a campaign run end to end (run, status,
# tables) by the installed binary in a folder outside the clone, its stores and CSV tables
# naming the installed binary's version. The campaign is tests/package/tiny.toml (two runs,
# under a second; the demo takes ~10 s of engine time), and every installed campaign is planned.
#   install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }

work=$(mktemp -d /tmp/spinshear-install-test-XXXXXX)
trap 'rm -rf "$work"' EXIT
[[ $work != "$src"* ]] || fail "the temporary folder $work is inside the clone"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" >"$work/install.log" ||
  { cat "$work/install.log" >&2; fail "cmake --install failed"; }

bin=$prefix/bin/spinshear
[[ -x $bin ]] || fail "no executable $bin"
for campaign in "$src"/campaigns/*.toml; do
  installed=$prefix/share/spinshear/campaigns/$(basename "$campaign")
  cmp -s "$campaign" "$installed" || fail "$installed is missing or differs from $campaign"
done
cmp -s "$src/README.md" "$prefix/share/doc/spinshear/README.md" || fail "README.md not installed"
while IFS= read -r -d '' doc; do  # every file of docs/, its folders (the figures) included
  relative=${doc#"$src"/docs/}
  cmp -s "$doc" "$prefix/share/doc/spinshear/docs/$relative" ||
    fail "docs/$relative not installed in share/doc/spinshear/docs"
done < <(find "$src/docs" -type f -print0)
for page in "$build"/apps/man/*.1.gz; do
  cmp -s "$page" "$prefix/share/man/man1/$(basename "$page")" ||
    fail "man page $(basename "$page") not installed in share/man/man1"
done
# (Into a file: `man | grep -q` fails under pipefail when grep stops reading early.)
MANWIDTH=100 man -M "$prefix/share/man" spinshear-simulate >"$work/man.txt" 2>&1 ||
  fail "man -M PREFIX/share/man spinshear-simulate failed: $(head -3 "$work/man.txt")"
grep -q -- "--gamma-dot" "$work/man.txt" || fail "man -M PREFIX/share/man spinshear-simulate shows no options"
echo "installed: $(cd "$prefix" && find . -type f | sort | tr '\n' ' ')"

# Nothing in the executable points back into the clone or the build folder.
if strings "$bin" | grep -F -e "$src" -e "$build" >"$work/paths.txt"; then
  fail "the installed executable names the source or build tree: $(head -3 "$work/paths.txt")"
fi

# Run from a folder outside the clone with only the installed copy on PATH.
mkdir "$work/user"
cp "$src/tests/package/tiny.toml" "$work/user/"
cd "$work/user"
export PATH=$prefix/bin:/usr/bin:/bin
[[ $(command -v spinshear) == "$bin" ]] || fail "PATH does not find the installed spinshear"
version=$(spinshear --version)
echo "installed $version"

# The Python module, in Debian's layout for python3 modules under the prefix (found through
# PYTHONPATH for a prefix other than /usr), of the same version as the executable.
site=$prefix/lib/python3/dist-packages
[[ -f $site/spinshear/__init__.py ]] && compgen -G "$site/spinshear/_core*.so" >/dev/null ||
  fail "no Python module in $site/spinshear: $(ls "$site/spinshear" 2>&1)"
module=$(PYTHONPATH=$site /usr/bin/python3 -c \
  'import spinshear; print(spinshear.__file__); print("spinshear " + spinshear.__version__)') ||
  fail "the installed Python module does not import"
[[ $(sed -n 1p <<<"$module") == "$site/spinshear/__init__.py" ]] ||
  fail "python3 imported $(sed -n 1p <<<"$module"), not the installed module"
[[ $(sed -n 2p <<<"$module") == "$version" ]] ||
  fail "the installed module is $(sed -n 2p <<<"$module"), the executable $version"
echo "the installed Python module: $(sed -n 2p <<<"$module")"
for campaign in "$prefix"/share/spinshear/campaigns/*.toml; do
  [[ $campaign == *-model.toml ]] && continue # the accuracy model, read by plan --tolerance
  spinshear plan "$campaign" --summary --rate 1e8 >"$work/plan.log" 2>&1 ||
    { cat "$work/plan.log" >&2; fail "the installed spinshear cannot plan $campaign"; }
done
# The installed model sits next to the installed campaigns, where plan --tolerance looks.
spinshear plan "$prefix/share/spinshear/campaigns/paper-2011-fast.toml" --tolerance 5% --summary \
  --rate 1e8 >"$work/plan.log" 2>&1 ||
  { cat "$work/plan.log" >&2; fail "the installed spinshear cannot plan to a tolerance"; }
# A campaign of the user's own, with no model beside it: plan --tolerance finds the installed one.
spinshear plan tiny.toml --tolerance 5% --rate 1e8 >"$work/plan.log" 2>"$work/plan.err" ||
  { cat "$work/plan.log" "$work/plan.err" >&2; fail "plan --tolerance without --model failed"; }
grep -qF "by the accuracy model $prefix/share/spinshear/campaigns/accuracy-model.toml" "$work/plan.log" ||
  fail "plan --tolerance did not use the installed model: $(head -3 "$work/plan.log")"
spinshear run tiny.toml --dir camp >"$work/run.log" 2>&1 ||
  { cat "$work/run.log" >&2; fail "the installed spinshear could not run tiny.toml"; }
spinshear status camp >"$work/status.log" 2>&1 ||
  { cat "$work/status.log" >&2; fail "spinshear status failed"; }
spinshear tables camp/campaign.sqlite --out tables >"$work/tables.log" 2>&1 ||
  { cat "$work/tables.log" >&2; fail "spinshear tables failed"; }
[[ $(sqlite3 camp/campaign.sqlite "SELECT count(*) FROM runs WHERE status = 'complete'") == 2 ]] ||
  fail "the campaign database does not hold the two complete runs"
[[ "spinshear $(sqlite3 camp/campaign.sqlite "SELECT group_concat(DISTINCT code_version) FROM runs")" == "$version" ]] ||
  fail "runs.code_version is not the installed binary's '$version'"
grep -qx "# code_version: ${version#spinshear }" tables/runs.csv || fail "runs.csv does not name '$version'"
echo "the installed copy ran tiny.toml in $work/user: 2 complete runs, $(ls tables | wc -l) tables"
