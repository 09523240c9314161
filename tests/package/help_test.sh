#!/usr/bin/env bash
# `spinshear help` and the man pages show the texts the rest of the project keeps, never a copy:
# `help campaign-keys` is the "File reference" of docs/campaigns.md (cut here independently)
# and names every key the campaign reader accepts (its own "allowed:" lists); `help units` is
# the units paragraphs of docs/schema.md and docs/analysis.md; `help COMMAND` is
# `COMMAND --help`; every command and nested command of the --help texts has a man page that
# renders and lists every option of its --help, in UTF-8 (ν, §).
#   help_test.sh SPINSHEAR_BINARY SOURCE_DIR MAN_DIR
set -euo pipefail
bin=$1
src=$2
man_dir=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
work=$(mktemp -d /tmp/spinshear-help-test-XXXXXX)
trap 'rm -rf "$work"' EXIT

"$bin" help >"$work/index.txt" || fail "spinshear help failed"
grep -q "^  campaign-keys " "$work/index.txt" || fail "spinshear help does not list campaign-keys"
grep -q "^  units " "$work/index.txt" || fail "spinshear help does not list units"

# campaign-keys: exactly the doc's section, from its heading to the next section's.
"$bin" help campaign-keys >"$work/keys.txt"
awk '/^## File reference$/ {on = 1} /^## Expansion$/ {on = 0} on' "$src/docs/campaigns.md" \
  | sed -e :a -e '/^\n*$/{$d;N;ba' -e '}' >"$work/section.txt"
head -n "$(wc -l <"$work/section.txt")" "$work/keys.txt" | diff -u "$work/section.txt" - ||
  fail "help campaign-keys is not the 'File reference' section of docs/campaigns.md"
grep -q "^(spinshear help campaign-keys: from docs/campaigns.md" "$work/keys.txt" ||
  fail "help campaign-keys does not name its source"

# ... and it documents every key the reader accepts in [scene] and in an override's set.
cat >"$work/unknown.toml" <<'TOML'
[campaign]
seed = 1
[scene]
no_such_key = 1
[grid]
nu = [0.5]
mu = [0.3]
gamma_dot = [1e-3]
[[override]]
where = { nu = 0.5 }
set = { mu = 0.2 }
TOML
if "$bin" plan "$work/unknown.toml" --rate 1e8 >/dev/null 2>"$work/plan.err"; then
  fail "plan accepted an unknown key"
fi
keys=$(grep -o '(allowed: [^)]*)\|an override may set: [^)]*)' "$work/plan.err" |
  sed -e 's/(allowed: //' -e 's/an override may set: //' -e 's/)$//' | tr ',' '\n' | tr -d ' ' |
  sort -u)
[[ $(wc -l <<<"$keys") -ge 20 ]] || fail "could not read the reader's key lists from: $(cat "$work/plan.err")"
for key in $keys; do
  grep -q "\`$key\`" "$work/keys.txt" || fail "help campaign-keys does not document '$key'"
done
echo "help campaign-keys: the docs' section, documenting all $(wc -l <<<"$keys") keys the reader accepts"

# units: the docs' paragraphs, word for word.
"$bin" help units >"$work/units.txt"
for para in "Units are the reduced units" "**Bagnold units (§6).**"; do
  for file in "$src/docs/schema.md" "$src/docs/analysis.md"; do
    grep -qF "$para" "$file" || continue
    awk -v p="$para" 'index($0, p) == 1 {on = 1} on && /^$/ {exit} on' "$file" >"$work/para.txt"
    grep -qxFf "$work/para.txt" "$work/units.txt" ||
      fail "help units lacks the paragraph '$para' of $file"
    [[ $(grep -cxFf "$work/para.txt" "$work/units.txt") -ge $(wc -l <"$work/para.txt") ]] ||
      fail "help units differs from the paragraph '$para' of $file"
  done
done

# A command's help is its --help; an unknown topic is an error that lists the topics.
diff <("$bin" help simulate) <("$bin" simulate --help) >/dev/null || fail "help simulate != simulate --help"
diff <("$bin" help report cost) <("$bin" report cost --help) >/dev/null ||
  fail "help report cost != report cost --help"
if "$bin" help no-such-topic >/dev/null 2>"$work/bad.err"; then fail "help accepted no-such-topic"; fi
grep -q "campaign-keys, units" "$work/bad.err" || fail "the error does not list the topics: $(cat "$work/bad.err")"

# Man pages: one per command, found in the --help texts themselves.
commands_of() {
  "$bin" "$@" --help | awk '/^Subcommands:/ {on = 1; next} on && /^  [a-z]/ {print $1} on && !/^ / {on = 0}'
}
pages=(spinshear)
for c in $(commands_of); do
  pages+=("spinshear-$c")
  for n in $(commands_of "$c"); do pages+=("spinshear-$c-$n"); done
done
for page in "${pages[@]}"; do
  file=$man_dir/$page.1.gz
  [[ -f $file ]] || fail "no man page $file"
  words=${page#spinshear}; words=${words//-/ }
  [[ $page == spinshear-run-one ]] && words=" run-one"
  MANWIDTH=200 man -l "$file" 2>"$work/man.err" >"$work/man.txt" || fail "man -l $file failed"
  [[ ! -s $work/man.err ]] || fail "man -l $file warns: $(cat "$work/man.err")"
  # shellcheck disable=SC2086
  for option in $("$bin" $words --help | grep -o -- '--[a-z][a-z0-9-]*' | sort -u); do
    grep -qF -- "$option" "$work/man.txt" || fail "$page(1) lacks $option"
  done
done
# In UTF-8: the help texts' symbols reach the pages (help2man's C locale made them "??").
zcat "$man_dir/spinshear-simulate.1.gz" | grep -q "area fraction ν" ||
  fail "spinshear-simulate(1) lacks 'area fraction ν': $(zcat "$man_dir/spinshear-simulate.1.gz" | grep -m1 'area fraction')"
LC_ALL=C.UTF-8 MANWIDTH=200 man -l "$man_dir/spinshear-simulate.1.gz" 2>/dev/null | grep -q "§4" ||
  fail "man spinshear-simulate does not show §4"
for page in "${pages[@]}"; do
  ! zcat "$man_dir/$page.1.gz" | grep -q '??' || fail "$page(1) has '??' for a character"
done
echo "man pages: ${pages[*]}"
