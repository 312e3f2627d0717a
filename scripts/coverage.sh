#!/usr/bin/env bash
# Line coverage of include/liekit by the test suite (GCC + gcov + lcov).
# HTML report: build/coverage/html/index.html
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
jobs="$(nproc 2>/dev/null || echo 2)"
build="$root/build/coverage"

"$root/scripts/install-deps.sh"
cmake --preset coverage
cmake --build --preset coverage -j "$jobs"

lcov --quiet --zerocounters --directory "$build"
# Coverage is collected even when a test fails; the exit status is kept.
status=0
ctest --preset coverage -j "$jobs" || status=$?

# Debian's lcov 1.16 prints harmless "Subroutine ... redefined" perl warnings:
# keep geninfo's stderr in a log and show it only when the capture fails.
if ! lcov --quiet --capture --directory "$build" --output-file "$build/all.info" \
     2>"$build/lcov-capture.log"; then
  cat "$build/lcov-capture.log" >&2
  exit 1
fi
lcov --quiet --extract "$build/all.info" "$root/include/liekit/*" \
     --output-file "$build/liekit.info"
rm -rf "$build/html"
genhtml --quiet --output-directory "$build/html" --title "liekit" "$build/liekit.info"

echo
echo "== coverage of include/liekit"
lcov --summary "$build/liekit.info"
echo "HTML report: $build/html/index.html"
exit "$status"
