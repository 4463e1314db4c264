# The README's two commands: `make run` (main job) and `make test` (test suite).
SHELL := /bin/bash
OUT ?= results
ENV := source scripts/env.sh &&

.PHONY: setup run test lint bench clean

setup:
	@bash scripts/setup.sh

run: setup
	@$(ENV) python -m ethd_tools.cli smoke && python -m ethd_tools.cli experiment --headless --all --out $(OUT)

test: setup
	@$(ENV) ruff check . && python -m pytest -q

lint: setup
	@$(ENV) ruff check .

bench: setup
	@$(ENV) python -m ethd_tools.cli bench

clean:
	rm -rf build install log
