#!/usr/bin/env bash
# make bench-<name>: runs bench/<name>.py, which writes build/bench/<name>.json and prints a table.
set -euo pipefail
cd "$(dirname "$0")/.."
name="${1//-/_}"   # make bench-fleet-live runs bench/fleet_live.py
# shellcheck disable=SC1091
source tools/env.sh
if [ ! -f "bench/$name.py" ]; then
  echo "no benchmark '$name' (have: $(cd bench && ls *.py 2>/dev/null | sed 's/\.py$//' | tr '\n' ' '))"
  exit 2
fi
mkdir -p build/bench
# BENCH_ARGS: extra options for the benchmark (make bench-sim BENCH_ARGS=--profile)
python "bench/$name.py" --out "build/bench/$name.json" ${BENCH_ARGS:-}
echo "wrote build/bench/$name.json"
