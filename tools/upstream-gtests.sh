#!/usr/bin/env bash
# make upstream-gtests: ROSPlan master's own gtest suites (KnowledgeBaseTests, ProblemInterfaceTests,
# PlannerInterfaceTests, ParsingInterfaceTests, PlanDispatchTests) built outside the repository from
# master's test sources and run through rostest against this stack's nodes; the table of results goes
# to build/bench/upstream-gtests.md and .json (docs/rosplan-compatibility.md explains each failure).
# Not part of make test: it needs ROSPlan's sources and two Debian packages for the C++ build only
# (libgtest-dev, libroslib-dev for ros/package.h), none of which the project depends on.
#
#   ROSPLAN_SRC=<a ROSPlan checkout>   take the test sources from there, else
#   ROSPLAN_GIT=<git dir> ROSPLAN_REF=<commit>   from that repository (default: the local mirror, HEAD)
#   MODES="cold warm"   cold: master's .test files unchanged (the test starts with the nodes and
#                       waits 1 s for a service, as upstream's do); warm: the same .test with the
#                       test node started once the services its suite names are up (30 s at most)
#   SUITES="KnowledgeBaseTests ..."   a subset (the table keeps the other suites' last results)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
out="$root/build/upstream-gtests"
modes=${MODES:-cold warm}
suites=${SUITES:-KnowledgeBaseTests ProblemInterfaceTests PlannerInterfaceTests ParsingInterfaceTests PlanDispatchTests}

[ -f build/ws/devel/setup.bash ] || { echo "upstream-gtests: no build/ws/devel: run make build first"; exit 1; }
for need in /usr/include/gtest/gtest.h /usr/include/ros/package.h; do
  [ -f "$need" ] || { echo "upstream-gtests: $need missing: apt-get install -y libgtest-dev libroslib-dev"; exit 1; }
done
# shellcheck disable=SC1091
source tools/env.sh

# suite -> package, .test file, source
declare -A pkg_of=([KnowledgeBaseTests]=rosplan_knowledge_base [ProblemInterfaceTests]=rosplan_planning_system
  [PlannerInterfaceTests]=rosplan_planning_system [ParsingInterfaceTests]=rosplan_planning_system
  [PlanDispatchTests]=rosplan_planning_system)
declare -A test_of=([KnowledgeBaseTests]=knowledge_base.test [ProblemInterfaceTests]=problem_interface.test
  [PlannerInterfaceTests]=planner_interface.test [ParsingInterfaceTests]=parsing_interface.test
  [PlanDispatchTests]=plan_dispatch.test)

# 1. master's test directories, into overlay packages of the same names. The tests find their PDDL
# files by ros::package::getPath("rosplan_planning_system") + "/test/pddl/...", and rostest finds
# the gtest binary as the .test's pkg/type, so each overlay is a package directory holding this
# repository's package.xml and launch/ (links) beside master's test/ and the built binary; it comes
# first on ROS_PACKAGE_PATH, where the first package of a name wins. Its node executables are
# still the workspace's (build/ws/devel/lib/<pkg>), the only ones roslaunch finds.
rm -rf "$out/pkgs"
mkdir -p "$out/pkgs" "$out/bin" "$out/stub" "$out/logs" build/bench
rm -rf "$out/results"
if [ -n "${ROSPLAN_SRC:-}" ]; then
  for p in rosplan_knowledge_base rosplan_planning_system; do
    mkdir -p "$out/pkgs/$p"; cp -r "$ROSPLAN_SRC/$p/test" "$out/pkgs/$p/"
  done
  source_desc="$ROSPLAN_SRC"
else
  git_dir=${ROSPLAN_GIT:-/work/.mirror/KCL-Planning+ROSPlan/repo}
  ref=${ROSPLAN_REF:-HEAD}
  [ -d "$git_dir" ] || { echo "upstream-gtests: no ROSPlan repository at $git_dir: set ROSPLAN_SRC or ROSPLAN_GIT"; exit 1; }
  # git archive names blobs it cannot read outside the two paths (a mirror without ROSPlan's large
  # binaries) on stderr without failing: the check below is on the files the suites need
  git -C "$git_dir" archive "$ref" rosplan_knowledge_base/test rosplan_planning_system/test 2> "$out/logs/export.log" \
    | tar -x -C "$out/pkgs"
  source_desc="ROSPlan $(git -C "$git_dir" rev-parse "$ref")"
fi
for s in $suites; do
  [ -f "$out/pkgs/${pkg_of[$s]}/test/src/$s.cpp" ] && [ -f "$out/pkgs/${pkg_of[$s]}/test/launch/${test_of[$s]}" ] || {
    echo "upstream-gtests: $s's source or ${test_of[$s]} not in $source_desc"; exit 1; }
done
for p in rosplan_knowledge_base rosplan_planning_system; do
  ln -sfn "$root/upstream/$p/package.xml" "$out/pkgs/$p/package.xml"
  ln -sfn "$root/upstream/$p/launch" "$out/pkgs/$p/launch"
done
export ROS_PACKAGE_PATH="$out/pkgs:$ROS_PACKAGE_PATH"
[ "$(rospack find rosplan_planning_system)" = "$out/pkgs/rosplan_planning_system" ] || {
  echo "upstream-gtests: rospack does not find the overlay first"; exit 1; }

# 2. the gtest executables. The suites include upstream's implementation headers (KnowledgeBase.h,
# PlannerInterface.h, ...) only for what those pull in (std_srvs/Empty, std_msgs/String, streams):
# the stack under test is this project's, so each such header is a stub that includes just those.
# Message headers come from this workspace's devel space (upstream/rosplan_*_msgs).
grep -ho '#include "rosplan_\(knowledge_base\|planning_system\)/[^"]*"' \
    "$out"/pkgs/*/test/src/{KnowledgeBaseTests,ProblemInterfaceTests,PlannerInterfaceTests,ParsingInterfaceTests,PlanDispatchTests}.cpp \
  | sed 's/#include "\(.*\)"/\1/' | sort -u | while read -r header; do
  mkdir -p "$out/stub/$(dirname "$header")"
  printf '%s\n' "// stub for upstream's $header: what the gtest suites use from it" \
    '#include <fstream>' '#include <sstream>' '#include <std_msgs/String.h>' '#include <std_srvs/Empty.h>' \
    > "$out/stub/$header"
done
build_one() {
  local suite=$1 src="$out/pkgs/${pkg_of[$1]}/test/src/$1.cpp" bin="$out/bin/$1"
  if [ ! -x "$bin" ] || [ "$src" -nt "$bin" ] || [ "$(cat "$bin.src" 2>/dev/null)" != "$(sha1sum < "$src")" ]; then
    g++ -std=c++17 -O1 -pthread -I"$out/stub" -I"$root/build/ws/devel/include" "$src" -o "$bin" \
      -lgtest -lroslib -lroscpp -lrosconsole -lroscpp_serialization -lrostime -lcpp_common -lxmlrpcpp \
      > "$out/logs/$suite.build.log" 2>&1 || { echo "upstream-gtests: $suite did not build ($out/logs/$suite.build.log)"; return 1; }
    sha1sum < "$src" > "$bin.src"
  fi
}
pids=()
for s in $suites; do build_one "$s" & pids+=($!); if [ ${#pids[@]} -ge 2 ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi; done
for p in "${pids[@]}"; do wait "$p"; done
for s in $suites; do [ -x "$out/bin/$s" ] || exit 1; ln -sfn "$out/bin/$s" "$out/pkgs/${pkg_of[$s]}/$s"; done
echo "upstream-gtests: built $(echo "$suites" | wc -w) suites from $source_desc into $out/bin"

# 3. each suite's .test through rostest. warm: the same file with a launch-prefix on the <test>
# that waits for the services the suite's source names (tools/wait_for_ros_services.py)
for s in $suites; do
  pkgdir="$out/pkgs/${pkg_of[$s]}"
  cold="$pkgdir/test/launch/${test_of[$s]}"
  for mode in $modes; do
    file=$cold
    if [ "$mode" = warm ]; then
      file="${cold%.test}.warm.test"
      # the service names the suite's source gives its clients (std::string srv_name... = "/...")
      services=$(grep -ho 'srv_name[0-9]* = "/[^"]*"' "$pkgdir/test/src/$s.cpp" | sed 's/.*"\(.*\)"/\1/' | sort -u | tr '\n' ' ')
      sed "s#<test #<test launch-prefix=\"$root/.venv/bin/python $root/tools/wait_for_ros_services.py 30 $services--\" #" "$cold" > "$file"
    fi
    # a test that hangs until the .test's time-limit takes the nodes down with it, failing every
    # test after it: the suite runs again without the tests that hung (gtest_filter), at most 3 times
    excluded="" logs=""
    rm -f "$out/logs/$s.$mode".[0-9].log
    for pass in 1 2 3; do
      run_file=$file
      if [ -n "$excluded" ]; then
        run_file="${file%.test}.without.test"
        sed "s#<test #<test args=\"--gtest_filter=-$excluded\" #" "$file" > "$run_file"
      fi
      log="$out/logs/$s.$mode.$pass.log"
      t0=$(date +%s)
      timeout --kill-after=10 240 rostest --text --results-base-dir "$out/results/$mode" "$run_file" > "$log" 2>&1 || true
      echo "upstream-gtests: $s ($mode${excluded:+, without $excluded}): $(grep -a -cE '^\[       OK \]' "$log") passed," \
        "$(grep -a -cE '^\[  FAILED  \] [A-Za-z]+\.[A-Za-z0-9_]+ \(' "$log") failed, $(( $(date +%s) - t0 )) s (log $log)"
      hung=$(python3 tools/upstream_gtests_report.py --unfinished "$log")
      [ -n "$hung" ] || break
      excluded="${excluded:+$excluded:}$s.$hung"
    done
  done
done

# the table: every suite's latest logs, those of a run of a subset (SUITES) and the others' from
# before, each suite's own logs all from one run (they are removed before it runs again)
runs=()
for s in KnowledgeBaseTests ProblemInterfaceTests PlannerInterfaceTests ParsingInterfaceTests PlanDispatchTests; do
  for mode in cold warm; do
    logs=$(ls "$out/logs/$s.$mode".[0-9].log 2>/dev/null | sort | paste -sd, -)
    [ -z "$logs" ] || runs+=("$s:$mode:$logs")
  done
done

python3 tools/upstream_gtests_report.py --source "$source_desc" --sources "$out/pkgs" \
  --md build/bench/upstream-gtests.md --json build/bench/upstream-gtests.json "${runs[@]}"
