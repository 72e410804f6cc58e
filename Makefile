# warpsph: `make demo` and `make test` set everything up from python3 alone.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.warpsph-installed
DEMO_CASE ?= cases/bubble_hysing_tc1.toml
DEMO_OUT ?= out/demo
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: setup demo test validate bench charts clean

# (Re)create the venv when it is missing or broken, reinstall when pyproject.toml changes.
$(STAMP): pyproject.toml
	@if ! $(BIN)/python -c "import sys" >/dev/null 2>&1; then \
		echo "creating $(VENV)"; rm -rf $(VENV); $(PY) -m venv $(VENV); fi
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	@touch $(STAMP)

setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/warpsph run $(DEMO_CASE) --out $(DEMO_OUT) --overwrite --png --png-every 10
	$(BIN)/warpsph plot $(DEMO_OUT)
	@echo ""
	@echo "Demo outputs in $(DEMO_OUT)/: metrics.csv, run.pvd (open in ParaView), frames/*.vtp, png/*.png, plots/*.png"

test: $(STAMP)
	$(BIN)/python -m pytest -q

validate: $(STAMP)
	$(BIN)/python -m pytest -q -m slow -s

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_step.py

# The README's speed-accuracy charts: sweeps (points already complete in the folder are skipped, so this
# resumes) and their plots. `make charts GPU=cuda` adds the TC1 1/160 and 1/320 points on the GPU. The folder name
# carries the formulation (h = 1.3 dx, 2026-12-24; before it the density-invariance term of 2026-12-13 night), so older sweeps are not mixed in.
charts: $(STAMP)
	$(BIN)/warpsph sweep cases/couette.toml --out out/sweep_couette --grid dx=0.05,0.025,0.0125
	$(BIN)/warpsph sweep cases/bubble_hysing_tc1.toml --out out/sweep_tc1_h13 --grid dx=1/40,1/80
	@if [ -n "$(GPU)" ]; then $(BIN)/warpsph sweep cases/bubble_hysing_tc1.toml --out out/sweep_tc1_h13 --grid dx=1/160,1/320 --device $(GPU); fi
	$(BIN)/warpsph sweep cases/poiseuille.toml --out out/sweep_poiseuille --grid dx=5e-5,2.5e-5,1.25e-5
	$(BIN)/warpsph plot out/sweep_couette
	$(BIN)/warpsph plot out/sweep_poiseuille
	$(BIN)/warpsph plot out/sweep_tc1_h13
	cp out/sweep_couette/speed_accuracy.png docs/img/speed_accuracy_couette.png
	cp out/sweep_poiseuille/speed_accuracy.png docs/img/speed_accuracy_poiseuille.png
	cp out/sweep_tc1_h13/speed_accuracy.png docs/img/speed_accuracy_tc1.png

clean:
	rm -rf out .pytest_cache
