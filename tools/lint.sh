#!/usr/bin/env bash
# make lint: ruff (pyflakes, bugbear, import order) on every Python file of the repository,
# configured in pyproject.toml. Exits non-zero on any finding.
set -uo pipefail
cd "$(dirname "$0")/.."
# shellcheck disable=SC1091
source tools/env.sh
echo "== lint (ruff)"
ruff check --quiet src bench test scripts tools && echo "lint: clean"
