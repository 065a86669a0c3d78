#!/usr/bin/env bash
# Fails when a tracked C++ file is not formatted with the repository's .clang-format.
#   tools/check-format.sh [--fix]
# Uses clang-format-14 (what tools/setup.sh installs on Debian 12), so the check is the same on
# every machine; --fix formats the offending files in place instead.
set -euo pipefail
cd "$(dirname "$0")/.."
fix=0
case "${1:-}" in
  "") ;;
  --fix) fix=1 ;;
  -h|--help) sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) echo "check-format.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
esac
command -v clang-format-14 >/dev/null || { echo "check-format.sh: clang-format-14 is not installed (run tools/setup.sh)" >&2; exit 1; }
mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp' '*.h' '*.cc')
((${#files[@]})) || { echo "check-format.sh: no C++ file tracked" >&2; exit 1; }
if ((fix)); then
  clang-format-14 -i "${files[@]}"
  exit 0
fi
existing=()
for f in "${files[@]}"; do [[ -f "$f" ]] && existing+=("$f"); done  # skip files deleted in the work tree
out=$(clang-format-14 --dry-run -Werror "${existing[@]}" 2>&1) || true
mapfile -t bad < <(grep -oE '^[^:]+:[0-9]+:[0-9]+: error' <<<"$out" | cut -d: -f1 | sort -u)
if ((${#bad[@]})); then
  printf '%s\n' "${bad[@]}"
  echo "check-format.sh: ${#bad[@]} file(s) not formatted with .clang-format (fix: tools/check-format.sh --fix)" >&2
  exit 1
fi
echo "check-format.sh: ${#files[@]} files formatted"
