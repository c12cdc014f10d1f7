#!/usr/bin/env bash
# make lint: ruff (pyflakes, bugbear, import order) on every Python file of the repository, then
# mypy --strict on the packages pyproject.toml lists under [tool.mypy]. Both are configured in
# pyproject.toml. Exits non-zero on any finding of either.
set -uo pipefail
cd "$(dirname "$0")/.."
# shellcheck disable=SC1091
source tools/env.sh
status=0
echo "== lint (ruff)"
ruff check --quiet src bench test scripts tools && echo "lint: clean" || status=1
echo "== types (mypy --strict)"
mypy || status=1
exit $status
