# warpsph: `make demo` and `make test` set everything up from python3 alone.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.warpsph-installed
DEMO_CASE ?= cases/bubble_hysing_tc1.toml
DEMO_OUT ?= out/demo
export OPENBLAS_NUM_THREADS ?= 1

.PHONY: setup demo test validate sweeps charts figures bench bench-gpu clean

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
	@echo "Demo outputs in $(DEMO_OUT)/: pictures png/frame_*.png and the movie png/run.mp4 (and .gif), plots over the"
	@echo "benchmark plots/*.png, metrics.csv, run.pvd (open in ParaView) and frames/*.vtp"

test: $(STAMP)
	$(BIN)/python -m pytest -q

# the slow physics validations (about an hour on one CPU core)
validate: $(STAMP)
	$(BIN)/python -m pytest -q -m slow -s

# The CPU points of docs/validation.md's tables: one sweep per case into out/sweep_CASE, which keeps the rows already in
# docs/data/CASE/sweep.csv (the GPU points, from benchmarks/gpu.sh sweeps) and writes the merged table back there.
# Finished points are skipped, so this resumes. About 30 minutes on one core.
SWEEPS := couette:cases/couette.toml:dx=0.05,0.025,0.0125 \
	poiseuille:cases/poiseuille.toml:dx=5e-5,2.5e-5 \
	taylor_green:cases/taylor_green.toml:dx=0.04,0.02,0.01 \
	tc1:cases/bubble_hysing_tc1.toml:dx=1/20,1/40 \
	tc2:cases/bubble_hysing_tc2.toml:dx=1/20,1/40 \
	rt:cases/rayleigh_taylor.toml:dx=0.02,0.01 \
	drop:cases/oscillating_drop.toml:dx=0.02,0.2/15 \
	static_drop:cases/static_drop.toml:dx=0.025,0.0125 \
	tank_at_rest:cases/tank_at_rest.toml:dx=0.02 \
	dam_break:cases/dam_break.toml:dx=0.00584,0.00292,0.00146 \
	standing_wave:cases/standing_wave.toml:dx=0.02,0.01,0.005
sweeps: $(STAMP)
	@set -e; for s in $(SWEEPS); do \
		name=$${s%%:*}; rest=$${s#*:}; case=$${rest%%:*}; grid=$${rest#*:}; \
		mkdir -p out/sweep_$$name docs/data/$$name; \
		[ -f out/sweep_$$name/sweep.csv ] || [ ! -f docs/data/$$name/sweep.csv ] || cp docs/data/$$name/sweep.csv out/sweep_$$name/; \
		$(BIN)/warpsph sweep $$case --out out/sweep_$$name --grid $$grid --workers 1; \
		cp out/sweep_$$name/sweep.csv docs/data/$$name/sweep.csv; \
	done
	$(BIN)/python benchmarks/tables.py

# the speed-accuracy charts of docs/validation.md and the README, drawn from docs/data
charts: $(STAMP)
	@for d in docs/data/*/; do [ ! -f $$d/sweep.csv ] || $(BIN)/warpsph plot $$d --out docs/img/$$(basename $$d) || exit 1; done

# every picture of the README and the docs: the charts, and runs of the cases drawn by warpsph render and plot
# (about 8 minutes on one core)
FIG := out/figures
figures: charts
	$(BIN)/warpsph run cases/bubble_hysing_tc1.toml --out $(FIG)/tc1 --overwrite --quiet --png --png-every 60
	cp $(FIG)/tc1/png/frame_00060.png docs/img/demo_bubble.png
	$(BIN)/warpsph plot $(FIG)/tc1
	cp $(FIG)/tc1/plots/bubble_metrics.png $(FIG)/tc1/plots/bubble_shape.png docs/img/tc1/
	$(BIN)/warpsph run cases/rayleigh_taylor.toml --out $(FIG)/rt --overwrite --quiet --output-every 0.5
	$(BIN)/warpsph plot $(FIG)/rt
	cp $(FIG)/rt/plots/rt_snapshots.png docs/img/rt/
	$(BIN)/warpsph run cases/dam_break.toml --out $(FIG)/dam_break --overwrite --quiet
	$(BIN)/warpsph render $(FIG)/dam_break --frames 10,20,30,40
	mkdir -p docs/img/dam_break
	for k in 10 20 30 40; do cp $(FIG)/dam_break/png/frame_000$${k}.png docs/img/dam_break/frame_T$${k%0}.png; done
	@# the front at every resolution of make sweeps and with air (benchmarks/free_surface.py), when they have run
	@[ ! -d out/sweep_dam_break ] || $(BIN)/warpsph plot out/sweep_dam_break/dx=* $$(ls -d out/dam_break_models/water_air/*/ 2>/dev/null) --out $(FIG)/dam_break_compare
	@[ ! -f $(FIG)/dam_break_compare/compare_front.png ] || cp $(FIG)/dam_break_compare/compare_front.png docs/img/dam_break/front.png
	@for c in couette poiseuille; do \
		$(BIN)/warpsph run cases/$$c.toml --out $(FIG)/$$c --overwrite --quiet && $(BIN)/warpsph plot $(FIG)/$$c && \
		cp $(FIG)/$$c/plots/profiles.png docs/img/$$c/; done

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_step.py

# on the GPU machine (set up as ../shared/device/README.md says): the CUDA tests, the GPU points and the step timings
bench-gpu:
	bash benchmarks/gpu.sh tests sweeps bench

clean:
	rm -rf out .pytest_cache
