#!/usr/bin/env bash
# make test: every pytest unit test, then every rostest in test/rostest/, test/robustness/live/
# and test/multihost/.
# Fails on any failure, on pytest collecting no test (exit 5) and on a rostest that ran no test.
set -uo pipefail
cd "$(dirname "$0")/.."
# shellcheck disable=SC1091
source tools/env.sh
mkdir -p build/test_results
results="$PWD/build/test_results/run-$$"
status=0
start=$(date +%s)

if [ -z "${SKIP_LINT:-}" ]; then
  tools/lint.sh || status=1
fi

if [ -z "${SKIP_PYTEST:-}" ]; then
echo "== pytest (test/unit, test/robustness/core)"
python -m pytest -q -p no:cacheprovider --junitxml=build/test_results/pytest.xml test/unit test/robustness/core
rc=$?
if [ $rc -ne 0 ]; then
  [ $rc -eq 5 ] && echo "pytest collected no tests: that is a failure"
  status=1
fi
fi

shopt -s nullglob
# test/multihost: the stack across network namespaces (needs root for ip netns, as CI runs)
tests=(test/rostest/*.test test/robustness/live/*.test test/multihost/*.test)
if [ -n "${ROSTESTS:-}" ]; then tests=($ROSTESTS); fi
passed=0; failed=0; failed_names=()
for t in "${tests[@]}"; do
  name=$(basename "$t")
  log="build/test_results/rostest-${name%.test}.log"
  t0=$(date +%s)
  # results per run: two sessions running the same test must not overwrite each other
  timeout --kill-after=10 300 rostest --text --results-base-dir "$results" "$t" > "$log" 2>&1
  rc=$?
  n=$(grep -a -E '^ \* TESTS: [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+' || echo 0)
  # --text prints a RESULT per test node and a SUCCESS summary even when one of them failed
  if [ $rc -eq 0 ] && grep -aq 'RESULT: SUCCESS' "$log" && ! grep -aq 'RESULT: FAIL' "$log" \
      && [ "${n:-0}" -gt 0 ]; then
    echo "rostest $name: ok ($n tests, $(( $(date +%s) - t0 )) s)"
    passed=$((passed + 1))
  else
    echo "rostest $name: FAILED (exit $rc, ${n:-0} tests; log $log)"
    grep -a -E 'FAIL|ERROR|Error|Traceback|AssertionError' "$log" | head -20 | sed 's/^/    /'
    failed=$((failed + 1)); failed_names+=("$name"); status=1
  fi
done
echo "rostest: $passed passed, $failed failed${failed_names:+ (${failed_names[*]})}"
echo "tests finished in $(( $(date +%s) - start )) s"
exit $status
