# rosplan_multirobot — set up, build, test, demo, benchmarks. Every target is idempotent.
SHELL := /bin/bash
.DEFAULT_GOAL := help
.PHONY: help setup build test unit rostest lint demo clean

help:
	@echo "make demo    install, build, run the default scenario headless"
	@echo "make test    install, build, run every pytest and rostest"
	@echo "make setup | build | unit | rostest | lint | bench-<name> | upstream-gtests | clean"

setup:
	@tools/setup.sh

build: setup
	@tools/build.sh

test: build
	@tools/run-tests.sh

unit: build
	@source tools/env.sh && python -m pytest -q -p no:cacheprovider test/unit

rostest: build
	@SKIP_PYTEST=1 SKIP_LINT=1 tools/run-tests.sh

lint: setup
	@tools/lint.sh

demo: build
	@tools/demo.sh

bench-%: build
	@tools/bench.sh $*

# ROSPlan master's own gtest suites against this stack (not part of make test: needs ROSPlan's
# sources, libgtest-dev and libroslib-dev): build/bench/upstream-gtests.md
.PHONY: upstream-gtests
upstream-gtests: build
	@tools/upstream-gtests.sh

# docs/benchmarks.md from build/bench/ (stdlib only: no setup or build needed)
.PHONY: bench-doc
bench-doc:
	@/usr/bin/python3 tools/benchmarks_doc.py

clean:
	rm -rf build
