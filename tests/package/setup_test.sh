#!/usr/bin/env bash
# scripts/setup.sh as an ordinary user (the user nobody, via setpriv, when the suite runs as
# root; the current user otherwise): with every package installed it succeeds without root;
# with a package missing (a name no archive has, passed as an extra package) it changes
# nothing, names the package and what to ask an administrator for, and exits non-zero.
#   setup_test.sh SOURCE_DIR
set -euo pipefail
setup=$(cd "$1" && pwd)/scripts/setup.sh
fail() { echo "FAIL: $*" >&2; exit 1; }
work=$(mktemp -d /tmp/spinshear-setup-test-XXXXXX)
chmod 755 "$work"
trap 'rm -rf "$work"' EXIT

as_user=()
if [[ $(id -u) -eq 0 ]]; then
  as_user=(setpriv --reuid=nobody --regid=nogroup --clear-groups)
elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
  # This user could install through sudo; the ordinary user without it is nobody.
  as_user=(sudo -n setpriv --reuid=nobody --regid=nogroup --clear-groups)
fi
run_setup() {
  (cd "$work" && env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin "${as_user[@]}" bash "$setup" "$@")
}
echo "as $(cd "$work" && env -i PATH=/usr/bin:/bin "${as_user[@]}" id -un)"

run_setup >"$work/ok.out" 2>"$work/ok.err" ||
  fail "setup.sh failed as an ordinary user with everything installed: $(cat "$work/ok.err")"
grep -q "packages present" "$work/ok.err" || fail "setup.sh did not say that all is present: $(cat "$work/ok.err")"
echo "everything installed: $(cat "$work/ok.err")"

fake=spinshear-test-package-that-no-archive-has
if run_setup "$fake" >"$work/missing.out" 2>"$work/missing.err"; then
  fail "setup.sh succeeded although $fake is missing"
fi
grep -q "not root" "$work/missing.err" || fail "no word on root: $(cat "$work/missing.err")"
grep -q "administrator" "$work/missing.err" || fail "no advice: $(cat "$work/missing.err")"
grep -q "apt-get install --no-install-recommends $fake\$" "$work/missing.err" ||
  fail "the advice does not name exactly the missing package: $(cat "$work/missing.err")"
! grep -q "installing" "$work/missing.err" || fail "setup.sh tried to install without root"
echo "one package missing: exit non-zero with the advice"
cat "$work/missing.err"
