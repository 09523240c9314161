#!/usr/bin/env bash
# scripts/identity_check.py, the check that two builds are the same science, tells the same
# build from itself and from one whose stores differ in a single value: the build against
# itself is IDENTICAL (exit 0); against a wrapper that runs the same build and then changes one
# sample's ψ6 by one unit in its last place, the check names the store, the table and the row,
# and exits 1.
#   identity_check_test.sh SPINSHEAR_BINARY SOURCE_DIR
set -euo pipefail
bin=$1
src=$2
fail() { echo "FAIL: $*" >&2; exit 1; }

work=$(mktemp -d /tmp/spinshear-identity-test-XXXXXX)
trap 'rm -rf "$work"' EXIT

python3 "$src/scripts/identity_check.py" "$bin" "$bin" --no-reference --work "$work/same" \
  > "$work/same.txt" || fail "the build against itself: exit $? ($(tail -1 "$work/same.txt"))"
grep -q '^identity: IDENTICAL$' "$work/same.txt" || fail "no IDENTICAL line: $(tail -3 "$work/same.txt")"
grep -q 'samples: .* rows identical' "$work/same.txt" || fail "the samples were not compared"

# The wrapper: the same build, then one stored value moved by one ulp (after `run --dir DIR`).
cat > "$work/altered" <<WRAPPER
#!/usr/bin/env bash
"$bin" "\$@"
rc=\$?
if [ "\$1" = run ]; then
  dir=""
  while [ \$# -gt 0 ]; do [ "\$1" = --dir ] && dir=\$2; shift; done
  store=\$(ls "\$dir"/runs/*/run.sqlite | head -1)
  python3 - "\$store" <<'PY'
import math, sqlite3, sys
db = sqlite3.connect(sys.argv[1])
step, value = db.execute("SELECT step, psi6_local FROM samples ORDER BY step LIMIT 1").fetchone()
db.execute("UPDATE sample_rows SET psi6_local = ? WHERE step = ?", (math.nextafter(value, 2.0), step))
db.commit()
PY
fi
exit \$rc
WRAPPER
chmod +x "$work/altered"
set +e
python3 "$src/scripts/identity_check.py" "$bin" "$work/altered" --no-reference \
  --work "$work/altered-run" > "$work/altered.txt"
rc=$?
set -e
[ "$rc" -eq 1 ] || fail "one altered value: exit $rc, expected 1 ($(tail -1 "$work/altered.txt"))"
grep -q '^identity: 1 DIFFERENCES$' "$work/altered.txt" || fail "$(tail -3 "$work/altered.txt")"
grep -q ': samples: .* contents differ' "$work/altered.txt" || fail "the samples table is not named"
grep -q 'first differing row' "$work/altered.txt" || fail "the differing row is not shown"
echo "identity_check: IDENTICAL for one build, 1 difference named for one altered value"
