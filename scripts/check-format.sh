#!/usr/bin/env bash
# Checks that every C++ file of the repository is formatted by .clang-format (part of the test
# command). To format the tree instead: scripts/check-format.sh --fix
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h')
if [[ ${1:-} == --fix ]]; then
  clang-format -i "${files[@]}"
  exit 0
fi
if ! clang-format --dry-run -Werror "${files[@]}" 2>/tmp/spinshear-format.$$; then
  grep -E '^[^ ].*: (error|warning):' /tmp/spinshear-format.$$ | cut -d: -f1 | sort -u |
    sed 's/^/  not formatted: /' >&2
  rm -f /tmp/spinshear-format.$$
  echo "check-format: run scripts/check-format.sh --fix (clang-format $(clang-format --version | grep -o '[0-9][0-9.]*' | head -1))" >&2
  exit 1
fi
rm -f /tmp/spinshear-format.$$
echo "check-format: ${#files[@]} files formatted" >&2
