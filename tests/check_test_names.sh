#!/bin/sh
# Every doctest case must run under ctest. doctest_discover_tests turns each case name into a
# CMake list element, so a ';' in a name splits it into fragments that match no case, and the
# ctest test "passes" with no case run (ten tests went unrun so, found 2026-12-18). This test
# lists the cases of each executable given and fails on any name with a ';'.
status=0
count=0
for exe in "$@"; do
  [ -n "$exe" ] || continue  # an optional suite that is not built
  count=$((count + 1))
  bad=$("$exe" --list-test-cases --no-version 2>&1 | grep ';')
  if [ -n "$bad" ]; then
    echo "$exe: test case names with ';' (rename them, e.g. with ','):"
    echo "$bad"
    status=1
  fi
  n=$("$exe" --list-test-cases --no-version 2>&1 | grep -c .)
  if [ "$n" -lt 3 ]; then echo "$exe: could not list its test cases"; status=1; fi
done
[ $status -eq 0 ] && echo "no test case name contains ';' in $count executables"
exit $status
