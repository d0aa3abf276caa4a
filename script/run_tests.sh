#!/usr/bin/env bash
# The whole test suite: static checks, unit tests (pytest, no ROS master) and integration tests (rostest, real
# nodes over a real master). Installs and builds what it needs first (script/env.sh).
# Usage: bash script/run_tests.sh [--unit | --rostest [NAME.test...] | --integration]   Exit status non-zero on any failure.
set -uo pipefail
case "${1:-}" in -h|--help) sed -n '2,/^set /p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0;; esac
source "$(dirname "${BASH_SOURCE[0]}")/env.sh" || exit 1
cd "$QC_ROOT"

failed=0 passed=0
failures=()
record() {  # record NAME STATUS
  if [ "$2" -eq 0 ]; then passed=$((passed + 1)); else failed=$((failed + 1)); failures+=("$1"); fi
}

mode=${1:-all}
if [ "$mode" = all ] || [ "$mode" = --unit ]; then
  echo "== ruff"
  ruff check . $(grep -l "^#!/usr/bin/env python3" script/* test/nodes/* 2>/dev/null); record ruff $?
  echo "== mypy"
  # Files and strictness: [tool.mypy] in pyproject.toml; the cache goes to the workspace, outside the checkout.
  mypy --cache-dir "$QC_WS/mypy_cache"; record mypy $?
  echo "== catkin_lint"
  catkin_lint -W1 --offline "$QC_ROOT" 2>&1 | grep -v "rosdep"; record catkin_lint "${PIPESTATUS[0]}"
  echo "== pytest (unit tests)"
  python3 -m pytest test/unit -p no:cacheprovider; status=$?
  [ $status -eq 5 ] && echo "pytest collected no test" ; record pytest $status
fi

if [ "$mode" = all ] || [ "$mode" = --rostest ]; then
  shift || true
  if [ $# -gt 0 ]; then tests=("$@"); else tests=(test/rostest/*.test); fi
  for t in "${tests[@]}"; do
    name=$(basename "$t")
    echo "== rostest $name"
    start=$(date +%s)
    rostest --text quad_control "$name" > "$QC_WS/rostest-$name.log" 2>&1; status=$?
    # With --text, rostest's exit status does not reflect its tests ("overall test result is not accurate"):
    # the summary decides.
    if [ $status -eq 0 ] && { grep -q 'RESULT: FAIL' "$QC_WS/rostest-$name.log" ||
                              ! grep -q 'RESULT: SUCCESS' "$QC_WS/rostest-$name.log"; }; then
      status=1
    fi
    # A skipped test case passes unittest's run silently: it fails the suite here as in pytest (test/conftest.py).
    if grep -qE '^OK \(.*skipped=[0-9]+|\.\.\. skipped' "$QC_WS/rostest-$name.log"; then
      echo "   skipped test cases in $name (they fail the suite):"
      grep -E '\.\.\. skipped' "$QC_WS/rostest-$name.log"
      status=1
    fi
    grep -E '^\[(ROSTEST|ROSUNIT|testcase)\]|SUMMARY|RESULT|\* TESTS|ERRORS|FAILURES|Ran [0-9]+ test' \
      "$QC_WS/rostest-$name.log" | tail -n 30
    [ $status -ne 0 ] && tail -n 60 "$QC_WS/rostest-$name.log"
    echo "   ($name: $(( $(date +%s) - start )) s, exit $status)"
    record "rostest $name" $status
  done
fi

if [ "$mode" = all ] || [ "$mode" = --integration ]; then
  echo "== pytest (whole-mission runs through roslaunch)"
  python3 -m pytest test/integration -p no:cacheprovider -rA; record "mission runs" $?
fi

echo
[ ${#failures[@]} -gt 0 ] && printf 'failed: %s\n' "${failures[@]}"
echo "suites: $passed passed, $failed failed"
[ $failed -eq 0 ]
