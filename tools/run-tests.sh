#!/usr/bin/env bash
# Runs every test: the Release build, then the same suite under ASan+UBSan.
#   tools/run-tests.sh [--no-sanitize] [ctest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=1
args=()
for a in "$@"; do
  case "$a" in
    --no-sanitize) sanitize=0 ;;
    -h|--help) sed -n '2,3p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$a") ;;
  esac
done
jobs=$(nproc)
echo "== repository checks (format, layering) =="
tools/check-format.sh
tools/check-layering.py
echo "== tests (Release build) =="
ctest --test-dir build --output-on-failure -j"$jobs" "${args[@]}"
if ((sanitize)); then
  echo "== tests under ASan+UBSan =="
  tools/setup.sh --sanitize
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure -j"$jobs" -LE no-sanitize "${args[@]}"
fi
