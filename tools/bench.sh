#!/usr/bin/env bash
# make bench-<name>: runs bench/<name>.py, which writes build/bench/<name>.json and prints a table.
set -euo pipefail
cd "$(dirname "$0")/.."
name="$1"
# shellcheck disable=SC1091
source tools/env.sh
if [ ! -f "bench/$name.py" ]; then
  echo "no benchmark '$name' (have: $(cd bench && ls *.py 2>/dev/null | sed 's/\.py$//' | tr '\n' ' '))"
  exit 2
fi
mkdir -p build/bench
python "bench/$name.py" --out "build/bench/$name.json"
echo "wrote build/bench/$name.json"
