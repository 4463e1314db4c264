# The README's two commands: `make run` (main job) and `make test` (test suite, then the docs).
SHELL := /bin/bash
OUT ?= results
# where `make docs` builds the site (not committed)
SITE ?= site
ENV := source scripts/env.sh &&

.PHONY: setup run run-2d test docs docs-figures lint bench bench-realtime sweeps soak-faults bags clean

setup:
	@bash scripts/setup.sh

# the four paper experiments through the node graph (lockstep), recorded, analysed, plotted,
# and checked step by step against the headless runner; then the paper profile the same way
# (OUT/paper_profile), the side-by-side table OUT/metrics_table.md, and the two named sweeps
# (headless): the finger radius and the approach speed, each a table and a figure
run: setup
	@$(ENV) python -m ethd_tools.cli experiment --all --out $(OUT) --compare-headless && \
	python -m ethd_tools.cli experiment --profile paper --all --out $(OUT)/paper_profile --compare-headless && \
	python -m ethd_tools.cli report --paper-profile $(OUT)/paper_profile --default-profile $(OUT) --out $(OUT)/metrics_table.md && \
	python -m ethd_tools.cli sweep --named finger_radius --out $(OUT)/sweep_finger_radius && \
	python -m ethd_tools.cli sweep --named approach_speed --out $(OUT)/sweep_approach_speed

# the contact-in-2-D experiments (slide along a wall, outside and inside a disc, into a corner;
# both laws) through the node graph, checked against the headless runner: OUT/contact2d
run-2d: setup
	@$(ENV) python -m ethd_tools.cli experiment --group 2d --out $(OUT)/contact2d --compare-headless

# the test files of src/ethd_tools/test that start no ROS graph (no node talks to another):
# they run in one pytest process with the packages' own tests; a file not listed here (a new
# one too) gets a pytest process of its own
NO_GRAPH_TESTS := test_bags.py test_docs.py test_experiments.py test_rerun.py test_safety.py \
  test_sample_bags.py test_setup.py test_soak_faults.py test_structure.py

# pytest-xdist workers of the one process (unit tests, headless runs: no timing in them)
TEST_WORKERS ?= 2

# the docs first (a broken link or a reference to a removed parameter fails; test_docs.py reads
# that site), the four paper runs headless (read by every file that needs them), the packages'
# tests and the files above, then each graph test file in a pytest process of its own: its own
# ROS domain (conftest.py) and a fresh rclpy, so that no file's processes or DDS state reach
# the next one; the seconds each took are printed after it
test: setup docs
	@$(ENV) ruff check . && runs=$$(mktemp -d) && \
	python -m ethd_tools.cli experiment --headless --all --out "$$runs" > /dev/null && \
	export ETHD_TEST_PAPER_RUNS="$$runs" ETHD_TEST_SITE="$(abspath $(SITE))" && fail=0 && \
	{ python -m pytest -q -n $(TEST_WORKERS) $(filter-out src/ethd_tools/test,$(wildcard src/*/test)) \
	  $(addprefix src/ethd_tools/test/,$(NO_GRAPH_TESTS)) || fail=1; } && \
	for f in src/ethd_tools/test/test_*.py; do \
	  case " $(NO_GRAPH_TESTS) " in *" $${f##*/} "*) continue;; esac; \
	  s=$$SECONDS; python -m pytest -q "$$f" || fail=1; echo "$$f: $$((SECONDS - s)) s"; done; \
	rm -rf "$$runs"; exit $${fail:-1}

# the documentation site into SITE (site/), warnings as errors; its Reference pages are
# generated from the code on every build (scripts/gen_reference.py, via scripts/mkdocs_hooks.py)
docs: setup
	@$(ENV) NO_MKDOCS_2_WARNING=1 mkdocs build --strict --site-dir "$(abspath $(SITE))" && \
	echo "docs: built $(SITE)/index.html"

# the paper-layout figures in docs/figures/ from the sample bags (the figures `make run` writes
# per scenario, and its comparison.png), and a screenshot of `ethd view` replaying one (Xvfb)
docs-figures: setup
	@$(ENV) tmp=$$(mktemp -d) && python -m ethd_tools.cli analyze bags/fig*/bag --out "$$tmp" \
	  > /dev/null && for d in "$$tmp"/fig*/; do cp "$$d/figure.png" "docs/figures/$$(basename "$$d").png"; \
	done && cp "$$tmp/comparison.png" docs/figures/ && rm -rf "$$tmp" && \
	xvfb-run -a -s "-screen 0 1400x900x24" python -m ethd_tools.cli view bags/fig12_smooth/bag \
	  --screenshot docs/figures/view_fig12_smooth.png --screenshot-at 1.6 && \
	rm -f docs/figures/view_fig12_smooth.png.json && ls docs/figures

lint: setup
	@$(ENV) ruff check .

bench: setup
	@$(ENV) python -m ethd_tools.cli bench

bench-realtime: setup
	@$(ENV) python -m ethd_tools.cli bench --realtime

# the sweeps not in `make run` (headless, both cores for a few minutes): the radius estimate
# (figs 10-11 with R_f estimated), the K_e x B_e stability map and the delay margin
sweeps: setup
	@$(ENV) python -m ethd_tools.cli sweep --named radius_estimate --out $(OUT)/radius_estimate && \
	python -m ethd_tools.cli sweep --named zwidth --out $(OUT)/zwidth && \
	python -m ethd_tools.cli sweep --named delay_margin --out $(OUT)/delay_margin

# the fault soak (real time, 10 minutes; an idle machine): OUT/soak_faults/soak_faults.{md,json,png};
# DEPLOYMENT=composed or separate soaks that graph instead of the estimator apart
DEPLOYMENT ?= estimator-apart
soak-faults: setup
	@$(ENV) python -m ethd_tools.cli soak --faults --minutes 10 --deployment $(DEPLOYMENT) \
	  --out $(OUT)/soak_faults

# regenerate the sample bags in bags/ from lockstep graph runs
bags: setup
	@bash scripts/make_bags.sh

clean:
	rm -rf build install log site
