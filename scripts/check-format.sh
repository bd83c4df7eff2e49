#!/usr/bin/env bash
# Checks that every C++ source follows the repository's .clang-format
# (clang-format from Debian 12, version 14). `scripts/check-format.sh fix`
# rewrites the files instead.
set -euo pipefail
cd "$(dirname "$0")/.."
# Tracked files and new ones not yet added (so that a new file is formatted
# before its first commit, not found by CI after it).
mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.cpp' '*.h')
if [ "${1:-}" = fix ]; then
    clang-format -i "${files[@]}"
    exit 0
fi
if ! clang-format --dry-run --Werror "${files[@]}" 2>/tmp/radsim-format.$$; then
    head -n 20 /tmp/radsim-format.$$ >&2
    rm -f /tmp/radsim-format.$$
    echo "check-format: files differ from .clang-format; run: bash scripts/check-format.sh fix" >&2
    exit 1
fi
rm -f /tmp/radsim-format.$$
echo "check-format: ${#files[@]} files follow .clang-format"
