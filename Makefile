# The workspace's commands. Every target runs `make setup` first, which is idempotent.
#   make demo    the main job: the whole experiment in simulation (record, check, train, deploy, score)
#   make demo-offline  learning from the fixture demonstrations only, compared with reactive control
#   make test    every test: lint, the pytest suites, the rostests; ends with `N passed, N failed`
SHELL := /bin/bash
ENV := tools/env.sh

.PHONY: setup build demo demo-offline test lint bench clean

setup:
	@tools/setup.sh

build: setup

demo: setup
	@$(ENV) python -m acrl_lfd.cli.sim_experiment --out out/demo

demo-offline: setup
	@$(ENV) python -m acrl_lfd.cli.offline_experiment --out out/demo_offline

test: setup
	@$(ENV) python tools/run_tests.py

lint: setup
	@$(ENV) python tools/run_tests.py --lint-only

bench: setup
	@set -e; for script in tests/bench/bench_*.py; do \
	  echo "== $$script"; $(ENV) python "$$script"; done

clean:
	rm -rf build devel install
